//! Cholesky factorization within a matrix's envelope, with the dense
//! factorization's results bit for bit (IK's step matrix).
//!
//! Row `r` of `L` is zero left of the first nonzero of row `r` of `A` (no
//! fill there), so the products with those entries add exact zeros. On a
//! full-body model many rows start at their diagonal: coordinates no
//! marker moves (the cyclist's 24 rib coordinates) have only the damping
//! on theirs. This is [`super::cholesky`] (column after
//! column, four rows at a time, each entry summed in increasing column
//! order) with every sum started at the first column where both rows can
//! be nonzero: the terms left out are products with an exact zero, the
//! terms kept are summed in the same order, so the factor equals the
//! dense one (up to the sign of zeros) for finite input.

/// First nonzero column of each row of the lower triangle of `a`
/// (row-major `n x n`; the diagonal when there is none before it).
pub fn envelope(a: &[f64], n: usize, first: &mut [usize]) {
    for (i, f) in first.iter_mut().enumerate().take(n) {
        let row = &a[i * n..i * n + i];
        *f = row.iter().position(|&v| v != 0.0).unwrap_or(i);
    }
}

/// Factor the symmetric positive definite `a` (row-major `n x n`, lower
/// triangle read) in place into `L` (lower triangle, `A = L L'`), with
/// `first` from [`envelope`] of this `a`. Returns false when a pivot is
/// not positive and finite, as the dense routine does.
pub fn cholesky(a: &mut [f64], n: usize, first: &[usize]) -> bool {
    debug_assert_eq!(a.len(), n * n);
    for j in 0..n {
        let (head, tail) = a.split_at_mut((j + 1) * n);
        let row_j = &mut head[j * n..(j + 1) * n];
        let fj = first[j];
        let mut d = row_j[j];
        for &v in &row_j[fj..j] {
            d -= v * v;
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        row_j[j] = d;
        let lj = &row_j[..j];
        let below = &first[j + 1..];
        let mut rows = tail.chunks_exact_mut(4 * n);
        let mut r = 0;
        for block in &mut rows {
            let f = below[r..r + 4].iter().copied().min().unwrap_or(j);
            r += 4;
            if f > j {
                // Every row of the block starts right of column j: its
                // entries there stay A's zeros.
                continue;
            }
            let k0 = f.max(fj);
            let (r0, rest) = block.split_at_mut(n);
            let (r1, rest) = rest.split_at_mut(n);
            let (r2, r3) = rest.split_at_mut(n);
            let (mut s0, mut s1, mut s2, mut s3) = (r0[j], r1[j], r2[j], r3[j]);
            for k in k0..j {
                let x = lj[k];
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
            let f = below[r];
            r += 1;
            if f > j {
                continue;
            }
            let mut s = row[j];
            for k in f.max(fj)..j {
                s -= row[k] * lj[k];
            }
            row[j] = s / d;
        }
    }
    true
}

/// Solve `L L' x = b` in place with the factor of [`cholesky`] and the
/// same `first`.
pub fn cholesky_solve(l: &[f64], n: usize, first: &[usize], b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in first[i]..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            if first[k] <= i {
                s -= l[k * n + i] * b[k];
            }
        }
        b[i] = s / l[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dense;

    /// A tree-like SPD matrix with exact zeros (a root coupled with
    /// every row, two branches, rows with only their diagonal, a block of
    /// four such rows): the factor and the solution equal the dense
    /// routines' bit for bit, and solve the system.
    #[test]
    fn equals_dense_bit_for_bit() {
        let n = 14;
        let mut a = vec![0.0; n * n];
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut pairs = vec![(1, 2), (2, 3), (1, 3), (4, 5), (12, 13), (12, 4)];
        // Rows 6 to 11 couple with nothing (diagonal only); the root 0
        // with every other row but those.
        for i in (1..6).chain(12..14) {
            pairs.push((i, 0));
        }
        for &(i, j) in &pairs {
            let v = rnd();
            a[i * n + j] = v;
            a[j * n + i] = v;
        }
        for i in 0..n {
            a[i * n + i] = 4.0 + rnd();
        }
        let mut first = vec![0; n];
        envelope(&a, n, &mut first);
        assert_eq!(&first[6..12], &[6, 7, 8, 9, 10, 11]);
        let (mut l_dense, mut l_env) = (a.clone(), a.clone());
        assert!(dense::cholesky(&mut l_dense, n));
        assert!(cholesky(&mut l_env, n, &first));
        for i in 0..n {
            for j in 0..=i {
                let (x, y) = (l_dense[i * n + j], l_env[i * n + j]);
                assert!(x == y && (x != 0.0 || y == 0.0), "L[{i}][{j}]: {x} vs {y}");
                assert_eq!(x.to_bits() & !(1 << 63), y.to_bits() & !(1 << 63));
            }
        }
        let b: Vec<f64> = (0..n).map(|i| 1.0 + i as f64 * 0.37).collect();
        let (mut xd, mut xe) = (b.clone(), b.clone());
        dense::cholesky_solve(&l_dense, n, &mut xd);
        cholesky_solve(&l_env, n, &first, &mut xe);
        assert_eq!(xd, xe);
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| a[i * n + j] * xe[j]).sum();
            assert!((ax - b[i]).abs() < 1e-12, "row {i}: {ax} vs {}", b[i]);
        }
    }

    /// A matrix that is not positive definite is refused.
    #[test]
    fn refuses_indefinite() {
        let mut a = vec![1.0, 2.0, 2.0, 1.0];
        let mut first = vec![0; 2];
        envelope(&a, 2, &mut first);
        assert!(!cholesky(&mut a, 2, &first));
    }
}
