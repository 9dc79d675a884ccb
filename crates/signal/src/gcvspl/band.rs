//! Band matrices in GCVSPL's layout and the band LDU kernels
//! (`BANDET`, `BANSOL`, `TRINV` of Woltring's package).
//!
//! GCVSPL stores an `n x n` band matrix of half width `h` as `E(-h:h, n)`:
//! entry `(l, i)` is row `i`, column `i + l`. Indices here are GCVSPL's
//! (rows 1-based, offsets signed) so the kernels read like the original and
//! keep its operation order, which is what makes our coefficients agree with
//! Simbody's to rounding.

/// A band matrix `E(-h:h, 1:n)`, column-major as in Fortran.
#[derive(Debug, Clone)]
pub(crate) struct Band {
    half: isize,
    data: Vec<f64>,
}

impl Band {
    /// A zero band matrix of half width `half` and `n` rows.
    pub(crate) fn new(half: usize, n: usize) -> Self {
        Self {
            half: half as isize,
            data: vec![0.0; (2 * half + 1) * n],
        }
    }

    #[inline]
    fn index(&self, l: isize, i: isize) -> usize {
        debug_assert!(l.abs() <= self.half && i >= 1);
        ((i - 1) * (2 * self.half + 1) + l + self.half) as usize
    }

    /// Entry `(l, i)`.
    #[inline]
    pub(crate) fn at(&self, l: isize, i: isize) -> f64 {
        self.data[self.index(l, i)]
    }

    /// Mutable entry `(l, i)`.
    #[inline]
    pub(crate) fn at_mut(&mut self, l: isize, i: isize) -> &mut f64 {
        let k = self.index(l, i);
        &mut self.data[k]
    }

    /// Entry by GCVSPL's flat 1-based index into the column-major array.
    #[inline]
    pub(crate) fn flat_mut(&mut self, jj: isize) -> &mut f64 {
        &mut self.data[(jj - 1) as usize]
    }

    /// The whole array, column-major.
    pub(crate) fn data_mut(&mut self) -> &mut [f64] {
        &mut self.data
    }
}

/// LDU factorisation in place of the band matrix `e` (half width `m`, `n`
/// rows), without pivoting (`BANDET`); the matrix is positive definite.
pub(crate) fn bandet(e: &mut Band, m: isize, n: isize) {
    if m <= 0 {
        return;
    }
    for i in 1..=n {
        let mut di = e.at(0, i);
        let mi = m.min(i - 1);
        if mi >= 1 {
            for k in 1..=mi {
                di -= e.at(-k, i) * e.at(k, i - k);
            }
            *e.at_mut(0, i) = di;
        }
        let lm = m.min(n - i);
        if lm >= 1 {
            for l in 1..=lm {
                let mut dl = e.at(-l, i + l);
                let km = (m - l).min(i - 1);
                if km >= 1 {
                    let mut du = e.at(l, i);
                    for k in 1..=km {
                        du -= e.at(-k, i) * e.at(l + k, i - k);
                        dl -= e.at(-l - k, l + i) * e.at(k, i - k);
                    }
                    *e.at_mut(l, i) = du;
                }
                *e.at_mut(-l, i + l) = dl / di;
            }
        }
    }
}

/// Solve `E c = y` with the factors from [`bandet`] (`BANSOL`, one column).
pub(crate) fn bansol(e: &Band, y: &[f64], c: &mut [f64], m: isize, n: isize) {
    // 1-based views of y and c.
    let yv = |i: isize| y[(i - 1) as usize];
    let ci = |i: isize| (i - 1) as usize;
    if m == 0 {
        for i in 1..=n {
            c[ci(i)] = yv(i) / e.at(0, i);
        }
        return;
    }
    // The M = 1 branch of BANSOL is this general one with bandwidth 1.
    c[0] = y[0];
    for i in 2..=n {
        let mi = m.min(i - 1);
        let mut d = yv(i);
        for l in 1..=mi {
            d -= e.at(-l, i) * c[ci(i - l)];
        }
        c[ci(i)] = d;
    }
    c[ci(n)] /= e.at(0, n);
    for i in (1..n).rev() {
        let mi = m.min(n - i);
        let mut d = c[ci(i)];
        for l in 1..=mi {
            d -= e.at(l, i) * c[ci(i + l)];
        }
        c[ci(i)] = d / e.at(0, i);
    }
}

/// Trace of `B E^-1` for band matrices `b` and the factored `e`, both of
/// half width `m` (`TRINV`). The central `2m + 1` bands of `E^-1` overwrite
/// `e`; its unused corners `(k, n)` and `(-k, 1)` serve as scratch.
pub(crate) fn trinv(b: &Band, e: &mut Band, m: isize, n: isize) -> f64 {
    *e.at_mut(0, n) = 1.0 / e.at(0, n);
    for i in (1..n).rev() {
        let mi = m.min(n - i);
        let mut dd = 1.0 / e.at(0, i);
        for k in 1..=mi {
            *e.at_mut(k, n) = e.at(k, i) * dd;
            *e.at_mut(-k, 1) = e.at(-k, k + i);
        }
        dd += dd;
        for j in (1..=mi).rev() {
            let mut du = 0.0;
            let mut dl = 0.0;
            for k in 1..=mi {
                du -= e.at(k, n) * e.at(j - k, i + k);
                dl -= e.at(-k, 1) * e.at(k - j, i + j);
            }
            *e.at_mut(j, i) = du;
            *e.at_mut(-j, j + i) = dl;
            dd -= e.at(j, n) * dl + e.at(-j, 1) * du;
        }
        *e.at_mut(0, i) = dd / 2.0;
    }
    let mut dd = 0.0;
    for i in 1..=n {
        let mn = -(m.min(i - 1));
        let mp = m.min(n - i);
        for k in mn..=mp {
            dd += b.at(k, i) * e.at(-k, k + i);
        }
    }
    for k in 1..=m {
        *e.at_mut(k, n) = 0.0;
        *e.at_mut(-k, 1) = 0.0;
    }
    dd
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// A diagonally dominant band matrix of half width `m` and its dense copy.
    fn system(m: usize, n: usize, seed: f64) -> (Band, DMatrix<f64>) {
        let mut e = Band::new(m, n);
        let mut dense = DMatrix::zeros(n, n);
        let (mi, ni) = (m as isize, n as isize);
        for i in 1..=ni {
            for l in -mi..=mi {
                let j = i + l;
                if j < 1 || j > ni {
                    continue;
                }
                let v = if l == 0 {
                    4.0 * m as f64 + 1.0
                } else {
                    ((i * 7 + l * 3) as f64 * seed).sin()
                };
                *e.at_mut(l, i) = v;
                dense[((i - 1) as usize, (j - 1) as usize)] = v;
            }
        }
        (e, dense)
    }

    #[test]
    fn band_solve_and_trace_match_dense_algebra() {
        for m in 1..=4 {
            let n = 11;
            let (mut e, dense) = system(m, n, 0.37);
            let (b, bdense) = system(m, n, 1.91);
            let y: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos()).collect();
            let inv = dense.clone().try_inverse().expect("invertible");
            bandet(&mut e, m as isize, n as isize);
            let mut c = vec![0.0; n];
            bansol(&e, &y, &mut c, m as isize, n as isize);
            let want = &inv * nalgebra::DVector::from_vec(y.clone());
            for (a, b) in c.iter().zip(want.iter()) {
                assert!((a - b).abs() < 1e-12, "m {m}: {a} vs {b}");
            }
            // TRINV only forms the central bands of E^-1; the trace of
            // B E^-1 needs no more since B is banded alike.
            let trace = trinv(&b, &mut e, m as isize, n as isize);
            let want = (&bdense * &inv).trace();
            assert!((trace - want).abs() < 1e-12 * want.abs().max(1.0), "m {m}");
        }
    }
}
