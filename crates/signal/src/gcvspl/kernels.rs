//! The band kernels of one `SPLC` trial (`BANDET`, `BANSOL`, `TRINV`,
//! residuals) for several data columns at once, rows 0-based, band offset
//! `l` at index `l + M` of a row of `W = 2M + 1` entries.
//!
//! Right-hand sides and coefficients hold one value per lane ([`V`]). The
//! band matrix holds either one value per lane (each lane fitted at its own
//! `p`) or one value for all lanes (all lanes at the same `p`, factored
//! once): the [`Entry`] type. Either way each lane sees exactly the
//! operations of the scalar kernels in [`super::band`] and `Fitter::splc`,
//! in the same order (elementwise IEEE arithmetic, no fused multiply-add),
//! so every lane's result has the scalar result's bits.

/// Columns fitted side by side.
pub(crate) const LANES: usize = 8;

/// One value per lane.
pub(crate) type V = [f64; LANES];

/// A band entry: one value per lane, or one shared by all lanes.
pub(crate) trait Entry: Copy {
    /// The same value in every lane.
    fn splat(v: f64) -> Self;
    /// `f` lane by lane.
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self;
    /// The value of each lane.
    fn lanes(self) -> V;
}

impl Entry for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        f(self, other)
    }
    #[inline(always)]
    fn lanes(self) -> V {
        [self; LANES]
    }
}

impl Entry for V {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        [v; LANES]
    }
    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut out = self;
        for j in 0..LANES {
            out[j] = f(self[j], other[j]);
        }
        out
    }
    #[inline(always)]
    fn lanes(self) -> V {
        self
    }
}

/// `acc - a * b`.
#[inline(always)]
fn sub_mul<T: Entry>(acc: T, a: T, b: T) -> T {
    acc.zip(a.zip(b, |x, y| x * y), |x, y| x - y)
}

#[inline(always)]
fn div<T: Entry>(a: T, b: T) -> T {
    a.zip(b, |x, y| x / y)
}

/// The matrix `B`, `W E` and weights shared by all trials, by rows.
#[derive(Debug, Clone)]
pub(crate) struct Basis<const W: usize> {
    /// `B`, zero in its (unused) outer bands and corners.
    pub(crate) b: Vec<[f64; W]>,
    /// `W E`.
    pub(crate) we: Vec<[f64; W]>,
    /// Weights.
    pub(crate) w: Vec<f64>,
}

/// Row `i` of `B + dp W E`; the outer bands carry no `B` term, as in `SPLC`.
#[inline(always)]
fn build<T: Entry, const W: usize>(row: &mut [T; W], b: &[f64; W], we: &[f64; W], dp: T) {
    for t in 0..W {
        let p = dp.zip(T::splat(we[t]), |d, w| d * w);
        row[t] = if t == 0 || t == W - 1 {
            p
        } else {
            T::splat(b[t]).zip(p, |x, y| x + y)
        };
    }
}

/// Build `B + dp W E` into `e`, factor it (`BANDET`) and run the forward
/// half of `BANSOL` on `y` into `c`, in one pass down the rows (row `i` is
/// final once factored, so its forward step can follow at once).
pub(crate) fn factor_and_forward<T: Entry, const M: usize, const W: usize>(
    e: &mut [[T; W]],
    basis: &Basis<W>,
    dp: T,
    y: &[V],
    c: &mut [V],
) {
    let n = e.len();
    for ((row, b), we) in e.iter_mut().zip(&basis.b).zip(&basis.we).take(M) {
        build(row, b, we, dp);
    }
    for i in 0..n {
        if i + M < n {
            build(&mut e[i + M], &basis.b[i + M], &basis.we[i + M], dp);
        }
        let (mi, lm) = (M.min(i), M.min(n - 1 - i));
        if mi == M && lm == M {
            factor_row::<T, M, W>(e, i, M, M);
        } else {
            factor_row::<T, M, W>(e, i, mi, lm);
        }
        let mut d = y[i];
        for l in 1..=mi {
            d = sub_mul(d, e[i][M - l].lanes(), c[i - l]);
        }
        c[i] = d;
    }
}

/// Build `B + dp W E` into `e` and factor it (`BANDET`).
pub(crate) fn factor<T: Entry, const M: usize, const W: usize>(
    e: &mut [[T; W]],
    basis: &Basis<W>,
    dp: T,
) {
    let n = e.len();
    for ((row, b), we) in e.iter_mut().zip(&basis.b).zip(&basis.we).take(M) {
        build(row, b, we, dp);
    }
    for i in 0..n {
        if i + M < n {
            build(&mut e[i + M], &basis.b[i + M], &basis.we[i + M], dp);
        }
        let (mi, lm) = (M.min(i), M.min(n - 1 - i));
        if mi == M && lm == M {
            factor_row::<T, M, W>(e, i, M, M);
        } else {
            factor_row::<T, M, W>(e, i, mi, lm);
        }
    }
}

/// The forward half of `BANSOL` on `y` into `c`, with the factors `e`.
pub(crate) fn forward<T: Entry, const M: usize, const W: usize>(
    e: &[[T; W]],
    y: &[V],
    c: &mut [V],
) {
    c[0] = y[0];
    for i in 1..e.len() {
        let mut d = y[i];
        for l in 1..=M.min(i) {
            d = sub_mul(d, e[i][M - l].lanes(), c[i - l]);
        }
        c[i] = d;
    }
}

/// One row of `BANDET`: `mi` rows above and `lm` below are in the band.
#[inline(always)]
fn factor_row<T: Entry, const M: usize, const W: usize>(
    e: &mut [[T; W]],
    i: usize,
    mi: usize,
    lm: usize,
) {
    let mut di = e[i][M];
    if mi >= 1 {
        for k in 1..=mi {
            di = sub_mul(di, e[i][M - k], e[i - k][M + k]);
        }
        e[i][M] = di;
    }
    for l in 1..=lm {
        let mut dl = e[i + l][M - l];
        let km = (M - l).min(i);
        if km >= 1 {
            let mut du = e[i][M + l];
            for k in 1..=km {
                du = sub_mul(du, e[i][M - k], e[i - k][M + l + k]);
                dl = sub_mul(dl, e[i + l][M - l - k], e[i - k][M + k]);
            }
            e[i][M + l] = du;
        }
        e[i + l][M - l] = div(dl, di);
    }
}

/// The backward half of `BANSOL`.
pub(crate) fn backward<T: Entry, const M: usize, const W: usize>(e: &[[T; W]], c: &mut [V]) {
    let n = e.len();
    c[n - 1] = div(c[n - 1], e[n - 1][M].lanes());
    for i in (0..n - 1).rev() {
        let mut d = c[i];
        for l in 1..=M.min(n - 1 - i) {
            d = sub_mul(d, e[i][M + l].lanes(), c[i + l]);
        }
        c[i] = div(d, e[i][M].lanes());
    }
}

/// Trace of `W E (B + dp W E)^-1` (`TRINV`); destroys the factors in `e`.
/// The unused corners `(k, n)` and `(-k, 1)` serve as scratch.
pub(crate) fn trace<T: Entry, const M: usize, const W: usize>(
    e: &mut [[T; W]],
    basis: &Basis<W>,
) -> V {
    let n = e.len();
    let last = n - 1;
    let one = T::splat(1.0);
    e[last][M] = div(one, e[last][M]);
    for i in (0..last).rev() {
        let mi = M.min(last - i);
        let mut dd = div(one, e[i][M]);
        for k in 1..=mi {
            e[last][M + k] = e[i][M + k].zip(dd, |a, b| a * b);
            e[0][M - k] = e[i + k][M - k];
        }
        dd = dd.zip(dd, |a, b| a + b);
        for jb in (1..=mi).rev() {
            let mut du = T::splat(0.0);
            let mut dl = T::splat(0.0);
            for k in 1..=mi {
                // (j - k, i + k) and (k - j, i + j) in GCVSPL's indices.
                du = sub_mul(du, e[last][M + k], e[i + k][M + jb - k]);
                dl = sub_mul(dl, e[0][M - k], e[i + jb][M + k - jb]);
            }
            e[i][M + jb] = du;
            e[i + jb][M - jb] = dl;
            let s = e[last][M + jb]
                .zip(dl, |a, b| a * b)
                .zip(e[0][M - jb].zip(du, |a, b| a * b), |a, b| a + b);
            dd = dd.zip(s, |a, b| a - b);
        }
        e[i][M] = dd.zip(T::splat(2.0), |a, b| a / b);
    }
    let mut dd = T::splat(0.0);
    for i in 0..n {
        for t in (M - M.min(i))..=(M + M.min(last - i)) {
            // W E(k, i) * E^-1(-k, k + i) with k = t - M.
            let prod = T::splat(basis.we[i][t]).zip(e[i + t - M][W - 1 - t], |a, b| a * b);
            dd = dd.zip(prod, |a, b| a + b);
        }
    }
    dd.lanes()
}

/// Weighted residual sum of squares `sum w_i (B c - y)_i^2` per lane.
pub(crate) fn residuals<const M: usize, const W: usize>(basis: &Basis<W>, y: &[V], c: &[V]) -> V {
    let n = c.len();
    let mut esn = [0.0; LANES];
    for i in 0..n {
        let mut dt = y[i].map(|v| -v);
        let (lo, hi) = ((M - 1).min(i), (M - 1).min(n - 1 - i));
        for t in (M - lo)..=(M + hi) {
            let bv = basis.b[i][t];
            let ct = &c[i + t - M];
            for j in 0..LANES {
                dt[j] += bv * ct[j];
            }
        }
        let wi = basis.w[i];
        for j in 0..LANES {
            esn[j] += dt[j] * dt[j] * wi;
        }
    }
    esn
}
