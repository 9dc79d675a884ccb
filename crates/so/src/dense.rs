//! Dense Cholesky for the small normal matrices of the structured solver.
//!
//! Row-major lower triangle; the inner loops are dot products of contiguous
//! row prefixes, which the compiler vectorises. At n ~ 120 that is about
//! 0.3 Mflop per factorization, well under the cost of forming the matrix.

// Index loops mirror the algebra (several arrays share an index).
#![allow(clippy::needless_range_loop)]

/// Factor the symmetric matrix whose lower triangle is in `a` (row-major,
/// `n x n`) in place into `L` with `L L' = a`. A pivot that is not
/// positive (a dependent or empty row) is replaced by a huge value, which
/// makes the matching unknown zero: the usual interior-point treatment of
/// redundant rows.
pub fn cholesky_in_place(a: &mut [f64], n: usize) {
    for i in 0..n {
        let (done, rest) = a.split_at_mut(i * n);
        let row_i = &mut rest[..n];
        for j in 0..i {
            let row_j = &done[j * n..j * n + j + 1];
            let s = row_i[j] - dot(&row_i[..j], &row_j[..j]);
            row_i[j] = s / row_j[j];
        }
        let diag = row_i[i];
        let s = diag - dot(&row_i[..i], &row_i[..i]);
        row_i[i] = if s > 1e-14 * diag.abs().max(f64::MIN_POSITIVE) && s > 0.0 {
            s.sqrt()
        } else {
            1e64
        };
    }
}

/// Solve `L L' x = rhs` in place with the factor from [`cholesky_in_place`].
pub fn cholesky_solve(l: &[f64], n: usize, x: &mut [f64]) {
    for i in 0..n {
        let row = &l[i * n..i * n + i];
        x[i] = (x[i] - dot(row, &x[..i])) / l[i * n + i];
    }
    for i in (0..n).rev() {
        x[i] /= l[i * n + i];
        let xi = x[i];
        let row = &l[i * n..i * n + i];
        for (xk, lik) in x[..i].iter_mut().zip(row) {
            *xk -= lik * xi;
        }
    }
}

/// Dot product with four accumulators (keeps the loop vectorisable).
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let ca = a.chunks_exact(4);
    let cb = b.chunks_exact(4);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_random_spd_system() {
        let n = 13;
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let b: Vec<f64> = (0..n * n).map(|_| rnd()).collect();
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = (0..n).map(|k| b[i * n + k] * b[j * n + k]).sum::<f64>()
                    + if i == j { 0.1 } else { 0.0 };
            }
        }
        let x_true: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let mut x: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a[i * n + j] * x_true[j]).sum())
            .collect();
        let mut l = a.clone();
        cholesky_in_place(&mut l, n);
        cholesky_solve(&l, n, &mut x);
        for (u, v) in x.iter().zip(&x_true) {
            assert!((u - v).abs() < 1e-10, "{u} vs {v}");
        }
    }
}
