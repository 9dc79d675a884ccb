//! Dense helpers of the closed-loop step, on caller-sized buffers: an
//! orthonormal basis of the held rows (to project onto their null space
//! and reduce a matrix to it) and a Jacobi eigensolver for the small
//! symmetric matrices (`C C^T` by [`gram_eigen`], constraint Hessians on
//! the null space).
//!
//! [`RowBasis`]: modified Gram-Schmidt (two passes) on the rows `a_i` of
//! a `k x m` matrix `A` gives orthonormal `y_i` and an upper-triangular
//! `R` with `a_i = sum_{j <= i} R[j][i] y_j`, i.e. `A^T = Y^T R`. A row
//! whose remainder after removing the earlier directions is below `1e-12`
//! of its norm is dependent and gets no direction.

/// The factorisation; everything is sized at construction.
#[derive(Debug, Clone)]
pub struct RowBasis {
    m: usize,
    max_rows: usize,
    k: usize,
    y: Vec<f64>,
    r: Vec<f64>,
    independent: Vec<bool>,
}

impl RowBasis {
    /// Room for up to `max_rows` rows of length `m`.
    pub fn new(m: usize, max_rows: usize) -> Self {
        Self {
            m,
            max_rows,
            k: 0,
            y: vec![0.0; max_rows * m],
            r: vec![0.0; max_rows * max_rows],
            independent: vec![false; max_rows],
        }
    }

    /// Factor the first `k` rows of the row-major `a` (`k x m`).
    pub fn factor(&mut self, a: &[f64], k: usize) {
        let (m, n) = (self.m, self.max_rows);
        assert!(k <= n, "RowBasis: {k} rows for room {n}");
        self.k = k;
        for i in 0..k {
            let row = &a[i * m..(i + 1) * m];
            let norm0 = row.iter().map(|v| v * v).sum::<f64>().sqrt();
            let (done, rest) = self.y.split_at_mut(i * m);
            let v = &mut rest[..m];
            v.copy_from_slice(row);
            for j in 0..i {
                self.r[j * n + i] = 0.0;
            }
            for _pass in 0..2 {
                for j in 0..i {
                    if !self.independent[j] {
                        continue;
                    }
                    let yj = &done[j * m..(j + 1) * m];
                    let d: f64 = yj.iter().zip(v.iter()).map(|(a, b)| a * b).sum();
                    self.r[j * n + i] += d;
                    for (x, &y) in v.iter_mut().zip(yj) {
                        *x -= d * y;
                    }
                }
            }
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm > 1e-12 * norm0 && norm > 0.0 {
                v.iter_mut().for_each(|x| *x /= norm);
                self.r[i * n + i] = norm;
                self.independent[i] = true;
            } else {
                v.fill(0.0);
                self.r[i * n + i] = 0.0;
                self.independent[i] = false;
            }
        }
    }

    /// Number of independent rows.
    pub fn rank(&self) -> usize {
        self.independent[..self.k].iter().filter(|&&b| b).count()
    }

    /// Remove the row-space part of `v`: `v <- (I - Y^T Y) v`.
    pub fn project_out(&self, v: &mut [f64]) {
        let m = self.m;
        for i in 0..self.k {
            if !self.independent[i] {
                continue;
            }
            let y = &self.y[i * m..(i + 1) * m];
            let d: f64 = y.iter().zip(v.iter()).map(|(a, b)| a * b).sum();
            for (x, &yv) in v.iter_mut().zip(y) {
                *x -= d * yv;
            }
        }
    }

    /// Replace the symmetric `m x m` matrix `b` (row-major) by
    /// `P b P + alpha Y^T Y` with `P = I - Y^T Y`: positive definite exactly
    /// when `b` is on the null space, and with the same solution there.
    /// `t` is scratch of length `m`.
    pub fn reduce_matrix(&self, b: &mut [f64], alpha: f64, t: &mut [f64]) {
        let m = self.m;
        // Rows: b <- b P (each row projected), then columns: b <- P b.
        for row in 0..m {
            self.project_out(&mut b[row * m..(row + 1) * m]);
        }
        for col in 0..m {
            for (i, tv) in t.iter_mut().enumerate() {
                *tv = b[i * m + col];
            }
            self.project_out(t);
            for (i, &tv) in t.iter().enumerate() {
                b[i * m + col] = tv;
            }
        }
        for i in 0..self.k {
            if !self.independent[i] {
                continue;
            }
            let y = &self.y[i * m..(i + 1) * m];
            for (a, &ya) in y.iter().enumerate() {
                if ya != 0.0 {
                    for (bv, &yb) in b[a * m..(a + 1) * m].iter_mut().zip(y) {
                        *bv += alpha * ya * yb;
                    }
                }
            }
        }
    }
}

/// Eigen-decomposition of the symmetric `n x n` row-major `a` by cyclic
/// Jacobi rotations (the matrices here are a few dozen rows): `a` is
/// destroyed, its diagonal ends as the eigenvalues (unsorted), and column
/// `j` of `v` (row-major) as the eigenvector of `a[j][j]`.
pub fn symmetric_eigen(a: &mut [f64], n: usize, v: &mut [f64]) {
    v.fill(0.0);
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    let norm: f64 = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm == 0.0 {
        return;
    }
    for _sweep in 0..60 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * n + j] * a[i * n + j])
            .sum::<f64>()
            .sqrt();
        if off <= 1e-15 * norm {
            return;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq.abs() <= 1e-300 {
                    continue;
                }
                let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k * n + p], a[k * n + q]);
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p * n + k], a[q * n + k]);
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[k * n + p], v[k * n + q]);
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
}

/// Eigen-decomposition of the Gram matrix `A A^T` of the row-major
/// `k x m` `a` ([`symmetric_eigen`] into `values`, `k x k`, and
/// `vectors`); returns the largest eigenvalue (0 if there is none, NaN
/// never wins). The constraint rows' `C C^T`, whose eigenvalues are the
/// squared singular values of `C`.
pub fn gram_eigen(a: &[f64], k: usize, m: usize, values: &mut [f64], vectors: &mut [f64]) -> f64 {
    for i in 0..k {
        for j in 0..=i {
            let v: f64 = (0..m).map(|c| a[i * m + c] * a[j * m + c]).sum();
            values[i * k + j] = v;
            values[j * k + i] = v;
        }
    }
    symmetric_eigen(values, k, vectors);
    (0..k).map(|i| values[i * k + i]).fold(0.0f64, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dot(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }

    #[test]
    fn dependent_rows_are_skipped_and_projection_removes_the_row_space() {
        // Three rows in R^4, the third a combination of the first two.
        let a = [
            1.0, 2.0, 0.0, -1.0, //
            0.0, 1.0, 3.0, 1.0, //
            2.0, 5.0, 3.0, -1.0,
        ];
        let mut basis = RowBasis::new(4, 3);
        basis.factor(&a, 3);
        assert_eq!(basis.rank(), 2);
        // Each row projects to zero; a null-space vector is untouched.
        for i in 0..3 {
            let mut r = [a[i * 4], a[i * 4 + 1], a[i * 4 + 2], a[i * 4 + 3]];
            basis.project_out(&mut r);
            assert!(r.iter().all(|v| v.abs() < 1e-14), "{r:?}");
        }
        // (6, -3, 1, 0) . row0 = 0, . row1 = 0.
        let n = [6.0, -3.0, 1.0, 0.0];
        assert!(dot(&n, &a[0..4]).abs() < 1e-15 && dot(&n, &a[4..8]).abs() < 1e-15);
        let mut p = n;
        basis.project_out(&mut p);
        for k in 0..4 {
            assert!((p[k] - n[k]).abs() < 1e-14);
        }
    }

    #[test]
    fn reduced_matrix_is_definite_on_an_indefinite_full_matrix() {
        // b = diag(1, -1): indefinite, but positive on the null space of
        // the row (0, 1).
        let mut basis = RowBasis::new(2, 1);
        basis.factor(&[0.0, 1.0], 1);
        let mut b = [1.0, 0.5, 0.5, -1.0];
        let mut t = [0.0; 2];
        basis.reduce_matrix(&mut b, 2.0, &mut t);
        assert_eq!(b, [1.0, 0.0, 0.0, 2.0]);
    }

    #[test]
    fn jacobi_reconstructs_the_matrix() {
        let a0 = [
            4.0, 1.0, -2.0, 0.5, //
            1.0, 3.0, 0.0, 1e-9, //
            -2.0, 0.0, 1e-12, 0.0, //
            0.5, 1e-9, 0.0, -1.0,
        ];
        let mut a = a0;
        let mut v = [0.0; 16];
        symmetric_eigen(&mut a, 4, &mut v);
        for i in 0..4 {
            for j in 0..4 {
                let r: f64 = (0..4)
                    .map(|k| v[i * 4 + k] * a[k * 4 + k] * v[j * 4 + k])
                    .sum();
                assert!((r - a0[i * 4 + j]).abs() < 1e-13, "{i} {j}: {r}");
                let o: f64 = (0..4).map(|k| v[k * 4 + i] * v[k * 4 + j]).sum();
                assert!((o - f64::from(u8::from(i == j))).abs() < 1e-13);
            }
        }
    }
}
