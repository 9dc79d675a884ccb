//! GCVSPL trials for several data columns at once, one column per lane.
//!
//! Each trial of GCVSPL's search factors `B + p W E`, a chain of dependent
//! divisions down the band, so one column at a time runs at the latency of
//! the divider. Columns sharing their knots are independent, so their trials
//! run side by side: every band entry holds one value per lane, and each
//! lane sees exactly the scalar kernels' operations ([`super::band`]) in the
//! same order (elementwise IEEE arithmetic, no fused multiply-add), hence the
//! same bits. Every lane keeps its own [`Search`], so lanes may ask for
//! different `p`. The half order is a const parameter so that the band loops
//! unroll; rows are 0-based here, band offsets `l` sit at index `l + M`.

use super::fit::{statistics, FitMode, FitStats, Fitter};
use super::search::{effective, Request, Search};

/// Columns fitted side by side.
pub(crate) const LANES: usize = 8;

type V = [f64; LANES];

/// `acc -= a * b`, lane by lane.
#[inline(always)]
fn sub_mul(acc: &mut V, a: &V, b: &V) {
    for j in 0..LANES {
        acc[j] -= a[j] * b[j];
    }
}

/// The lane kernels for one of the supported half orders.
#[derive(Debug, Clone)]
pub(crate) enum Lanes {
    /// Degree 1.
    M1(Kernel<1, 3>),
    /// Degree 3.
    M2(Kernel<2, 5>),
    /// Degree 5.
    M3(Kernel<3, 7>),
    /// Degree 7.
    M4(Kernel<4, 9>),
}

impl Lanes {
    /// Workspace for the knots and weights of `fitter`.
    pub(crate) fn new(fitter: &Fitter) -> Self {
        match fitter.half_order() {
            1 => Self::M1(Kernel::new(fitter)),
            2 => Self::M2(Kernel::new(fitter)),
            3 => Self::M3(Kernel::new(fitter)),
            _ => Self::M4(Kernel::new(fitter)),
        }
    }

    /// Fit every column of `columns` (already validated): coefficients and
    /// statistics, in column order.
    pub(crate) fn fit(
        &mut self,
        el: f64,
        columns: &[&[f64]],
        mode: FitMode,
    ) -> Vec<(Vec<f64>, FitStats)> {
        match self {
            Self::M1(k) => k.fit(el, columns, mode),
            Self::M2(k) => k.fit(el, columns, mode),
            Self::M3(k) => k.fit(el, columns, mode),
            Self::M4(k) => k.fit(el, columns, mode),
        }
    }
}

/// Workspace for half order `M` (`W = 2M + 1` bands).
#[derive(Debug, Clone)]
pub(crate) struct Kernel<const M: usize, const W: usize> {
    /// `B` by rows, zero in its unused outer bands and corners.
    b: Vec<[f64; W]>,
    /// `W E` by rows.
    we: Vec<[f64; W]>,
    w: Vec<f64>,
    /// `B + p W E` per lane, factored in place.
    e: Vec<[V; W]>,
    y: Vec<V>,
    c: Vec<V>,
}

impl<const M: usize, const W: usize> Kernel<M, W> {
    fn new(fitter: &Fitter) -> Self {
        debug_assert!(W == 2 * M + 1 && fitter.half_order() == M);
        let n = fitter.len();
        let mut b = vec![[0.0; W]; n];
        let mut we = vec![[0.0; W]; n];
        let m = M as isize;
        for i in 0..n {
            let row = i as isize + 1;
            for l in -(m.min(row - 1))..=m.min(n as isize - row) {
                let t = (l + m) as usize;
                if l.abs() < m {
                    b[i][t] = fitter.b().at(l, row);
                }
                we[i][t] = fitter.we().at(l, row);
            }
        }
        Self {
            b,
            we,
            w: fitter.w().to_vec(),
            e: vec![[[0.0; LANES]; W]; n],
            y: vec![[0.0; LANES]; n],
            c: vec![[0.0; LANES]; n],
        }
    }

    fn fit(&mut self, el: f64, columns: &[&[f64]], mode: FitMode) -> Vec<(Vec<f64>, FitStats)> {
        let n = self.y.len();
        let mut results = vec![(Vec::new(), FitStats::default()); columns.len()];
        let (start, first) = Search::start(mode, el);
        let mut search = [start; LANES];
        let mut request = [first; LANES];
        // The column each lane works on; a lane takes the next column as
        // soon as its own is done, so no lane idles while columns remain.
        let mut column: [Option<usize>; LANES] = [None; LANES];
        let mut next = 0;
        for k in 0..LANES {
            if next < columns.len() {
                self.load(k, columns[next]);
                column[k] = Some(next);
                next += 1;
            }
        }
        while let Some(active) = column.iter().position(Option::is_some) {
            let mut dp = [0.0; LANES];
            let mut reported = [0.0; LANES];
            let mut any_final = false;
            for k in 0..LANES {
                let lane = if column[k].is_some() { k } else { active };
                let p = match request[lane] {
                    Request::Trial(p) => p,
                    Request::Final(p) => {
                        any_final = true;
                        p
                    }
                };
                (dp[k], reported[k]) = effective(p, el);
            }
            // GCVSPL's interpolation criterion `esn - 0 * (2 trn - 1)` is
            // `esn` for any finite trace, so those trials skip the trace.
            let need_trace = any_final || mode != FitMode::ErrorVariance(0.0);
            self.factor_and_forward(dp);
            self.backward();
            let trace = if need_trace {
                self.trace()
            } else {
                [0.0; LANES]
            };
            let esn = self.residuals();
            for k in 0..LANES {
                let Some(col) = column[k] else { continue };
                let (st, criterion) = statistics(esn[k], trace[k], dp[k], reported[k], n, mode);
                match request[k] {
                    Request::Trial(_) => {
                        let gf = if need_trace {
                            criterion
                        } else {
                            st.mean_squared_residual
                        };
                        request[k] = search[k].advance(gf);
                    }
                    Request::Final(_) => {
                        results[col] = (self.c.iter().map(|c| c[k]).collect(), st);
                        column[k] = None;
                        if next < columns.len() {
                            self.load(k, columns[next]);
                            (search[k], request[k]) = Search::start(mode, el);
                            column[k] = Some(next);
                            next += 1;
                        }
                    }
                }
            }
        }
        results
    }

    /// Put the samples `y` in lane `k`.
    fn load(&mut self, k: usize, y: &[f64]) {
        for (row, &v) in self.y.iter_mut().zip(y) {
            row[k] = v;
        }
    }

    /// Row `i` of `B + dp W E` per lane; outer bands carry no `B` term,
    /// as in `SPLC`.
    #[inline(always)]
    fn build(&mut self, i: usize, dp: &V) {
        let (e, b, we) = (&mut self.e[i], &self.b[i], &self.we[i]);
        for t in 0..W {
            for j in 0..LANES {
                e[t][j] = if t == 0 || t == W - 1 {
                    dp[j] * we[t]
                } else {
                    b[t] + dp[j] * we[t]
                };
            }
        }
    }

    /// Build `B + dp W E`, factor it (`BANDET`) and run the forward half of
    /// `BANSOL`, in one pass down the rows: row `i` is final once factored.
    fn factor_and_forward(&mut self, dp: V) {
        let n = self.e.len();
        for i in 0..M.min(n) {
            self.build(i, &dp);
        }
        for i in 0..n {
            if i + M < n {
                self.build(i + M, &dp);
            }
            let (mi, lm) = (M.min(i), M.min(n - 1 - i));
            if mi == M && lm == M {
                self.factor_row(i, M, M);
            } else {
                self.factor_row(i, mi, lm);
            }
            let mut d = self.y[i];
            for l in 1..=mi {
                sub_mul(&mut d, &self.e[i][M - l], &self.c[i - l]);
            }
            self.c[i] = d;
        }
    }

    /// One row of `BANDET`: `mi` rows above, `lm` below are in the band.
    #[inline(always)]
    fn factor_row(&mut self, i: usize, mi: usize, lm: usize) {
        let e = &mut self.e;
        let mut di = e[i][M];
        if mi >= 1 {
            for k in 1..=mi {
                let (a, b) = (e[i][M - k], e[i - k][M + k]);
                sub_mul(&mut di, &a, &b);
            }
            e[i][M] = di;
        }
        for l in 1..=lm {
            let mut dl = e[i + l][M - l];
            let km = (M - l).min(i);
            if km >= 1 {
                let mut du = e[i][M + l];
                for k in 1..=km {
                    let (a, b) = (e[i][M - k], e[i - k][M + l + k]);
                    sub_mul(&mut du, &a, &b);
                    let (c, d) = (e[i + l][M - l - k], e[i - k][M + k]);
                    sub_mul(&mut dl, &c, &d);
                }
                e[i][M + l] = du;
            }
            for j in 0..LANES {
                e[i + l][M - l][j] = dl[j] / di[j];
            }
        }
    }

    /// The backward half of `BANSOL`.
    fn backward(&mut self) {
        let (e, c) = (&self.e, &mut self.c);
        let n = e.len();
        for j in 0..LANES {
            c[n - 1][j] /= e[n - 1][M][j];
        }
        for i in (0..n - 1).rev() {
            let mut d = c[i];
            for l in 1..=M.min(n - 1 - i) {
                sub_mul(&mut d, &e[i][M + l], &c[i + l]);
            }
            for j in 0..LANES {
                c[i][j] = d[j] / e[i][M][j];
            }
        }
    }

    /// Trace of `W E (B + dp W E)^-1` per lane (`TRINV`); destroys the
    /// factors. The unused corners `(k, n)` and `(-k, 1)` serve as scratch.
    fn trace(&mut self) -> V {
        let e = &mut self.e;
        let n = e.len();
        let last = n - 1;
        for j in 0..LANES {
            e[last][M][j] = 1.0 / e[last][M][j];
        }
        for i in (0..last).rev() {
            let mi = M.min(last - i);
            let mut dd = e[i][M];
            for v in dd.iter_mut() {
                *v = 1.0 / *v;
            }
            for k in 1..=mi {
                for j in 0..LANES {
                    e[last][M + k][j] = e[i][M + k][j] * dd[j];
                }
                e[0][M - k] = e[i + k][M - k];
            }
            for v in dd.iter_mut() {
                *v += *v;
            }
            for jb in (1..=mi).rev() {
                let mut du = [0.0; LANES];
                let mut dl = [0.0; LANES];
                for k in 1..=mi {
                    // (j - k, i + k) and (k - j, i + j) in GCVSPL's indices.
                    let b = e[i + k][M + jb - k];
                    sub_mul(&mut du, &e[last][M + k], &b);
                    let d = e[i + jb][M + k - jb];
                    sub_mul(&mut dl, &e[0][M - k], &d);
                }
                e[i][M + jb] = du;
                e[i + jb][M - jb] = dl;
                let (a, c) = (e[last][M + jb], e[0][M - jb]);
                for j in 0..LANES {
                    dd[j] -= a[j] * dl[j] + c[j] * du[j];
                }
            }
            for j in 0..LANES {
                e[i][M][j] = dd[j] / 2.0;
            }
        }
        let mut dd = [0.0; LANES];
        for i in 0..n {
            for t in (M - M.min(i))..=(M + M.min(last - i)) {
                // B(k, i) * E^-1(-k, k + i) with k = t - M.
                let bv = self.we[i][t];
                let inv = e[i + t - M][W - 1 - t];
                for j in 0..LANES {
                    dd[j] += bv * inv[j];
                }
            }
        }
        dd
    }

    /// Weighted residual sum of squares `sum w_i (B c - y)_i^2` per lane.
    fn residuals(&self) -> V {
        let n = self.c.len();
        let mut esn = [0.0; LANES];
        for i in 0..n {
            let mut dt = self.y[i];
            for v in dt.iter_mut() {
                *v = -*v;
            }
            let (lo, hi) = ((M - 1).min(i), (M - 1).min(n - 1 - i));
            for t in (M - lo)..=(M + hi) {
                let bv = self.b[i][t];
                let c = &self.c[i + t - M];
                for j in 0..LANES {
                    dt[j] += bv * c[j];
                }
            }
            let wi = self.w[i];
            for j in 0..LANES {
                esn[j] += dt[j] * dt[j] * wi;
            }
        }
        esn
    }
}
