//! Small dense symmetric solves on caller-owned buffers (no allocation).
//!
//! Matrices are square, row-major, `n x n` in a slice of length `n * n`;
//! the normal-equation and Schur matrices of IK and the mass matrices JRA
//! inverts are a few dozen to a few hundred rows, where an unblocked
//! Cholesky factorisation costs little next to forming the matrix.

/// Factor the symmetric positive definite `a` in place into `L` (lower
/// triangle; the upper triangle is left as it was). Returns `false` if a
/// pivot is not positive (the matrix is not positive definite).
pub fn cholesky(a: &mut [f64], n: usize) -> bool {
    debug_assert_eq!(a.len(), n * n);
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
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

    #[test]
    fn rejects_an_indefinite_matrix() {
        let mut a = vec![1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky(&mut a, 2));
    }
}
