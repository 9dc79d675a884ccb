//! The dense kernels of the structured solver's normal matrix.
//!
//! [`dot`] is the inner product every factorization here is built from
//! (four accumulators over contiguous row prefixes, which the compiler
//! vectorises). The dense Cholesky is not a second implementation: it is
//! the envelope factorization ([`crate::envelope::factor`]) with a full
//! envelope, which is also what the solvers use for a dense normal matrix
//! ([`crate::envelope::Envelope::dense`]). It differs from
//! `msk_mechanics::dense::cholesky` (IK, JRA, scaling) in replacing a pivot
//! that is not positive rather than failing, the interior-point treatment
//! of redundant rows; the tests below hold the two to the same factor on
//! a positive definite matrix.

use crate::envelope;

/// Factor the symmetric matrix whose lower triangle is in `a` (row-major,
/// `n x n`) in place into `L` with `L L' = a`. A pivot that is not
/// positive (a dependent or empty row) is replaced by a huge value, which
/// makes the matching unknown zero: the usual interior-point treatment of
/// redundant rows. Allocates the (all-zero) envelope starts; the solvers
/// keep theirs in an [`envelope::Envelope`].
pub fn cholesky_in_place(a: &mut [f64], n: usize) {
    envelope::factor(a, n, &vec![0; n]);
}

/// Solve `L L' x = rhs` in place with the factor from [`cholesky_in_place`].
pub fn cholesky_solve(l: &[f64], n: usize, x: &mut [f64]) {
    envelope::solve(l, n, &vec![0; n], x);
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
    use msk_test_support::matrices::random_spd;

    #[test]
    fn solves_a_random_spd_system() {
        let n = 13;
        let a = random_spd(n, 7);
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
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

    /// On a positive definite matrix no pivot is replaced, so the factor
    /// is msk-model's plain Cholesky's up to rounding (the two sum the
    /// products in different orders).
    #[test]
    fn matches_the_plain_cholesky_of_msk_model() {
        for (n, seed) in [(1, 3), (5, 11), (13, 7), (40, 5)] {
            let a = random_spd(n, seed);
            let (mut ours, mut plain) = (a.clone(), a.clone());
            cholesky_in_place(&mut ours, n);
            assert!(msk_mechanics::dense::cholesky(&mut plain, n));
            for i in 0..n {
                for j in 0..=i {
                    let (u, v) = (ours[i * n + j], plain[i * n + j]);
                    assert!(
                        (u - v).abs() <= 1e-12 * (1.0 + v.abs()),
                        "n {n} L[{i}][{j}]: {u} vs {v}"
                    );
                }
            }
        }
    }

    /// A dependent row (row 2 = row 0 + row 1) leaves a zero pivot: it is
    /// replaced, and the solve sets that unknown to (about) zero instead
    /// of failing as the plain Cholesky does.
    #[test]
    fn a_dependent_row_zeroes_its_unknown() {
        let r = [[2.0, 1.0, 0.0], [0.0, 1.0, 3.0]];
        let rows = [
            r[0],
            r[1],
            [r[0][0] + r[1][0], r[0][1] + r[1][1], r[0][2] + r[1][2]],
        ];
        let n = 3;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = (0..3).map(|k| rows[i][k] * rows[j][k]).sum();
            }
        }
        assert!(!msk_mechanics::dense::cholesky(&mut a.clone(), n));
        cholesky_in_place(&mut a, n);
        assert_eq!(a[2 * n + 2], 1e64);
        let mut x = vec![1.0, 2.0, 3.0];
        cholesky_solve(&a, n, &mut x);
        assert!(x.iter().all(|v| v.is_finite()));
        assert!(x[2].abs() < 1e-50, "{x:?}");
    }
}
