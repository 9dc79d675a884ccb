//! GCVSPL trials for several data columns at once, one column per lane.
//!
//! Each trial of GCVSPL's search factors `B + p W E`, a chain of dependent
//! divisions down the band, so one column at a time runs at the latency of
//! the divider. Columns sharing their knots are independent, so their trials
//! run side by side: every band entry holds one value per lane, and each
//! lane sees exactly the scalar kernels' operations in the same order
//! (elementwise IEEE arithmetic, no fused multiply-add), hence the same bits.
//! Every lane keeps its own [`Search`], so the lanes may ask for different
//! `p`.

use super::fit::{statistics, FitMode, FitStats, Fitter};
use super::search::{effective, Request, Search};

/// Columns fitted side by side.
pub(crate) const LANES: usize = 4;

type V = [f64; LANES];

/// Workspace of the lane kernels for `n` knots and half order `m`.
#[derive(Debug, Clone)]
pub(crate) struct Lanes {
    m: isize,
    n: isize,
    /// `B + p W E` per lane, factored in place (`E(-m:m, 1:n)` row by row).
    e: Vec<V>,
    y: Vec<V>,
    c: Vec<V>,
}

impl Lanes {
    pub(crate) fn new(m: usize, n: usize) -> Self {
        Self {
            m: m as isize,
            n: n as isize,
            e: vec![[0.0; LANES]; (2 * m + 1) * n],
            y: vec![[0.0; LANES]; n],
            c: vec![[0.0; LANES]; n],
        }
    }

    #[inline(always)]
    fn ix(&self, l: isize, i: isize) -> usize {
        ((i - 1) * (2 * self.m + 1) + l + self.m) as usize
    }

    /// Fit up to [`LANES`] columns (already validated), writing each one's
    /// coefficients into `out[k]` and returning its statistics.
    pub(crate) fn fit(
        &mut self,
        fitter: &Fitter,
        columns: &[&[f64]],
        mode: FitMode,
        out: &mut [Vec<f64>],
    ) -> [FitStats; LANES] {
        debug_assert!(!columns.is_empty() && columns.len() <= LANES);
        let el = fitter.el();
        // Lanes without a column repeat the first one; their results are dropped.
        for (i, row) in self.y.iter_mut().enumerate() {
            for (k, v) in row.iter_mut().enumerate() {
                *v = columns[k.min(columns.len() - 1)][i];
            }
        }
        let mut search = [Search::start(mode, el).0; LANES];
        let mut request = [Search::start(mode, el).1; LANES];
        let mut done = [false; LANES];
        for d in done.iter_mut().skip(columns.len()) {
            *d = true;
        }
        let mut stats = [FitStats::default(); LANES];
        while done.iter().any(|d| !d) {
            let mut dp = [0.0; LANES];
            let mut reported = [0.0; LANES];
            let mut any_final = false;
            let first = done.iter().position(|d| !d).unwrap_or(0);
            for k in 0..LANES {
                let lane = if done[k] { first } else { k };
                let p = match request[lane] {
                    Request::Trial(p) => p,
                    Request::Final(p) => {
                        any_final |= !done[k];
                        p
                    }
                };
                (dp[k], reported[k]) = effective(p, el);
            }
            // GCVSPL's interpolation criterion `esn - 0 * (2 trn - 1)` is
            // `esn` whenever the trace is finite, so trials skip the trace.
            let need_trace = any_final || mode != FitMode::ErrorVariance(0.0);
            self.factor_and_solve(fitter, dp);
            let trace = if need_trace {
                self.trace(fitter)
            } else {
                [0.0; LANES]
            };
            let esn = self.residuals(fitter);
            for k in 0..LANES {
                if done[k] {
                    continue;
                }
                let (st, criterion) =
                    statistics(esn[k], trace[k], dp[k], reported[k], self.n as usize, mode);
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
                        stats[k] = st;
                        out[k].clear();
                        out[k].extend(self.c.iter().map(|c| c[k]));
                        done[k] = true;
                    }
                }
            }
        }
        stats
    }

    /// Build `B + dp W E` per lane, factor it (`BANDET`) and solve for the
    /// coefficients (`BANSOL`).
    fn factor_and_solve(&mut self, fitter: &Fitter, dp: V) {
        let (m, n) = (self.m, self.n);
        let (b, we) = (fitter.b(), fitter.we());
        for i in 1..=n {
            for l in -(m.min(i - 1))..=m.min(n - i) {
                let (bv, wv) = (if l.abs() == m { 0.0 } else { b.at(l, i) }, we.at(l, i));
                let k = self.ix(l, i);
                let e = &mut self.e[k];
                for j in 0..LANES {
                    e[j] = if l.abs() == m {
                        dp[j] * wv
                    } else {
                        bv + dp[j] * wv
                    };
                }
            }
        }
        // BANDET.
        for i in 1..=n {
            let mut di = self.e[self.ix(0, i)];
            let mi = m.min(i - 1);
            if mi >= 1 {
                for k in 1..=mi {
                    let a = self.e[self.ix(-k, i)];
                    let b = self.e[self.ix(k, i - k)];
                    for j in 0..LANES {
                        di[j] -= a[j] * b[j];
                    }
                }
                let k0 = self.ix(0, i);
                self.e[k0] = di;
            }
            for l in 1..=m.min(n - i) {
                let mut dl = self.e[self.ix(-l, i + l)];
                let km = (m - l).min(i - 1);
                if km >= 1 {
                    let mut du = self.e[self.ix(l, i)];
                    for k in 1..=km {
                        let a = self.e[self.ix(-k, i)];
                        let b = self.e[self.ix(l + k, i - k)];
                        let c = self.e[self.ix(-l - k, l + i)];
                        let d = self.e[self.ix(k, i - k)];
                        for j in 0..LANES {
                            du[j] -= a[j] * b[j];
                            dl[j] -= c[j] * d[j];
                        }
                    }
                    let ku = self.ix(l, i);
                    self.e[ku] = du;
                }
                let kl = self.ix(-l, i + l);
                for j in 0..LANES {
                    self.e[kl][j] = dl[j] / di[j];
                }
            }
        }
        // BANSOL.
        self.c[0] = self.y[0];
        for i in 2..=n {
            let mut d = self.y[(i - 1) as usize];
            for l in 1..=m.min(i - 1) {
                let a = self.e[self.ix(-l, i)];
                let c = self.c[(i - l - 1) as usize];
                for j in 0..LANES {
                    d[j] -= a[j] * c[j];
                }
            }
            self.c[(i - 1) as usize] = d;
        }
        let en = self.e[self.ix(0, n)];
        for j in 0..LANES {
            self.c[(n - 1) as usize][j] /= en[j];
        }
        for i in (1..n).rev() {
            let mut d = self.c[(i - 1) as usize];
            for l in 1..=m.min(n - i) {
                let a = self.e[self.ix(l, i)];
                let c = self.c[(i + l - 1) as usize];
                for j in 0..LANES {
                    d[j] -= a[j] * c[j];
                }
            }
            let ei = self.e[self.ix(0, i)];
            for j in 0..LANES {
                self.c[(i - 1) as usize][j] = d[j] / ei[j];
            }
        }
    }

    /// Trace of `W E (B + dp W E)^-1` per lane (`TRINV`); destroys the factors.
    fn trace(&mut self, fitter: &Fitter) -> V {
        let (m, n) = (self.m, self.n);
        let one = [1.0; LANES];
        let kn = self.ix(0, n);
        for j in 0..LANES {
            self.e[kn][j] = one[j] / self.e[kn][j];
        }
        for i in (1..n).rev() {
            let mi = m.min(n - i);
            let mut dd = self.e[self.ix(0, i)];
            for v in dd.iter_mut() {
                *v = 1.0 / *v;
            }
            for k in 1..=mi {
                let a = self.e[self.ix(k, i)];
                let kk = self.ix(k, n);
                for j in 0..LANES {
                    self.e[kk][j] = a[j] * dd[j];
                }
                let src = self.ix(-k, k + i);
                let dst = self.ix(-k, 1);
                self.e[dst] = self.e[src];
            }
            for v in dd.iter_mut() {
                *v += *v;
            }
            for jb in (1..=mi).rev() {
                let mut du = [0.0; LANES];
                let mut dl = [0.0; LANES];
                for k in 1..=mi {
                    let a = self.e[self.ix(k, n)];
                    let b = self.e[self.ix(jb - k, i + k)];
                    let c = self.e[self.ix(-k, 1)];
                    let d = self.e[self.ix(k - jb, i + jb)];
                    for j in 0..LANES {
                        du[j] -= a[j] * b[j];
                        dl[j] -= c[j] * d[j];
                    }
                }
                let ku = self.ix(jb, i);
                self.e[ku] = du;
                let kl = self.ix(-jb, jb + i);
                self.e[kl] = dl;
                let a = self.e[self.ix(jb, n)];
                let c = self.e[self.ix(-jb, 1)];
                for j in 0..LANES {
                    dd[j] -= a[j] * dl[j] + c[j] * du[j];
                }
            }
            let k0 = self.ix(0, i);
            for j in 0..LANES {
                self.e[k0][j] = dd[j] / 2.0;
            }
        }
        let we = fitter.we();
        let mut dd = [0.0; LANES];
        for i in 1..=n {
            for k in -(m.min(i - 1))..=m.min(n - i) {
                let bv = we.at(k, i);
                let e = self.e[self.ix(-k, k + i)];
                for j in 0..LANES {
                    dd[j] += bv * e[j];
                }
            }
        }
        dd
    }

    /// Weighted residual sum of squares `sum w_i (B c - y)_i^2` per lane.
    fn residuals(&self, fitter: &Fitter) -> V {
        let (m, n) = (self.m, self.n);
        let (b, w) = (fitter.b(), fitter.w());
        let mut esn = [0.0; LANES];
        for i in 1..=n {
            let mut dt = self.y[(i - 1) as usize];
            for v in dt.iter_mut() {
                *v = -*v;
            }
            for l in -((m - 1).min(i - 1))..=(m - 1).min(n - i) {
                let bv = b.at(l, i);
                let c = self.c[(i + l - 1) as usize];
                for j in 0..LANES {
                    dt[j] += bv * c[j];
                }
            }
            let wi = w[(i - 1) as usize];
            for j in 0..LANES {
                esn[j] += dt[j] * dt[j] * wi;
            }
        }
        esn
    }
}
