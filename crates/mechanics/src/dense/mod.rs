//! Small dense symmetric solves on caller-owned buffers (no allocation).
//!
//! Matrices are square, row-major, `n x n` in a slice of length `n * n`;
//! the normal-equation and Schur matrices of IK and the mass matrices JRA
//! inverts are a few dozen to a few hundred rows, where an unblocked
//! Cholesky factorisation costs little next to forming the matrix.
//! [`envelope`] is the same factorization skipping the zeros left of each
//! row's first nonzero (IK's step on a full-body model).

pub mod envelope;

/// Factor the symmetric positive definite `a` in place into `L` (lower
/// triangle; the upper triangle is left as it was). Returns `false` if a
/// pivot is not positive (the matrix is not positive definite).
///
/// Column `j` of `L` is `(a_ij - sum_k l_ik l_jk) / l_jj` for the rows
/// below it; the sums of four rows run side by side, each over `k` in
/// increasing order as a lone sum would, so the factor is the same to the
/// bit as the plain row-by-row loop while four independent chains of
/// multiply-adds keep the core busy (IK's normal matrices of about a
/// hundred coordinates spent most of their factorisation waiting on one
/// chain's additions).
pub fn cholesky(a: &mut [f64], n: usize) -> bool {
    debug_assert_eq!(a.len(), n * n);
    for j in 0..n {
        let (head, tail) = a.split_at_mut((j + 1) * n);
        let row_j = &mut head[j * n..(j + 1) * n];
        let mut d = row_j[j];
        for &v in &row_j[..j] {
            d -= v * v;
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        row_j[j] = d;
        let lj = &row_j[..j];
        let mut rows = tail.chunks_exact_mut(4 * n);
        for block in &mut rows {
            let (r0, rest) = block.split_at_mut(n);
            let (r1, rest) = rest.split_at_mut(n);
            let (r2, r3) = rest.split_at_mut(n);
            let (mut s0, mut s1, mut s2, mut s3) = (r0[j], r1[j], r2[j], r3[j]);
            for (k, &x) in lj.iter().enumerate() {
                s0 -= r0[k] * x;
                s1 -= r1[k] * x;
                s2 -= r2[k] * x;
                s3 -= r3[k] * x;
            }
            r0[j] = s0 / d;
            r1[j] = s1 / d;
            r2[j] = s2 / d;
            r3[j] = s3 / d;
        }
        for row in rows.into_remainder().chunks_exact_mut(n) {
            let mut s = row[j];
            for (k, &x) in lj.iter().enumerate() {
                s -= row[k] * x;
            }
            row[j] = s / d;
        }
    }
    true
}

/// Solve `L L^T x = b` in place (`b` becomes `x`) with a factor from [`cholesky`].
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_spd_system() {
        // A = M M^T + I for a fixed M; x known, b = A x.
        let n = 4;
        let m = [
            1.0, 2.0, 0.5, -1.0, 0.3, 1.5, 2.0, 0.1, -0.7, 0.2, 1.1, 0.4, 0.9, -0.3, 0.6, 1.8,
        ];
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = (0..n).map(|k| m[i * n + k] * m[j * n + k]).sum::<f64>()
                    + if i == j { 1.0 } else { 0.0 };
            }
        }
        let x = [0.3, -1.2, 2.5, 0.7];
        let mut b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
            .collect();
        assert!(cholesky(&mut a, n));
        cholesky_solve(&a, n, &mut b);
        for i in 0..n {
            assert!((b[i] - x[i]).abs() < 1e-12, "{} vs {}", b[i], x[i]);
        }
    }

    // The plain row-by-row factorisation `cholesky` must equal bit for bit.
    use msk_test_support::matrices::cholesky_rows;

    #[test]
    fn interleaved_rows_factor_to_the_bit() {
        // Sizes around the four-row blocks, and one of IK's size.
        for n in [1, 2, 3, 4, 5, 7, 8, 9, 31, 117] {
            let mut a =
                msk_test_support::matrices::random_spd(n, 0x9E37_79B9_7F4A_7C15u64 ^ n as u64);
            let mut b = a.clone();
            assert!(cholesky(&mut a, n));
            assert!(cholesky_rows(&mut b, n));
            assert!(
                a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "n = {n}"
            );
        }
    }

    #[test]
    fn rejects_an_indefinite_matrix() {
        let mut a = vec![1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky(&mut a, 2));
    }
}
