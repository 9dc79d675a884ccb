//! GCVSPL's searches for several data columns at once, one column per lane
//! of the kernels in [`super::kernels`].
//!
//! Each trial of GCVSPL's search factors `B + p W E`: a chain of dependent
//! divisions down the band, so one column at a time runs at the latency of
//! the divider and the trials dominate (about 80 per interpolated column).
//! Columns sharing their knots are independent, so their trials run side by
//! side, each lane with its own [`Search`]. Two savings keep every lane's
//! sequence of trials and results exactly GCVSPL's:
//! - while all lanes ask for the same effective `p` (the halving bracket,
//!   which every column starts with), the matrix is factored once for all;
//! - a lane that asks again for a `p` it has tried (the expanding bracket
//!   revisits the halving points) reuses the criterion it got, which is what
//!   recomputing it would give.

use super::fit::{statistics, FitMode, FitStats, Fitter};
use super::kernels::{
    backward, factor, factor_and_forward, forward, residuals, trace, Basis, LANES, V,
};
use super::search::{effective, Request, Search};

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
    basis: Basis<W>,
    /// `B + p W E` per lane, factored in place.
    e: Vec<[V; W]>,
    /// `B + p W E` for all lanes at once.
    shared: Vec<[f64; W]>,
    y: Vec<V>,
    c: Vec<V>,
    /// Per column, the criteria already computed, by the bits of `dp`.
    tried: Vec<Vec<(u64, f64)>>,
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
            basis: Basis {
                b,
                we,
                w: fitter.w().to_vec(),
            },
            e: vec![[[0.0; LANES]; W]; n],
            shared: vec![[0.0; W]; n],
            y: vec![[0.0; LANES]; n],
            c: vec![[0.0; LANES]; n],
            tried: Vec::new(),
        }
    }

    fn fit(&mut self, el: f64, columns: &[&[f64]], mode: FitMode) -> Vec<(Vec<f64>, FitStats)> {
        let count = columns.len();
        let (start, first) = Search::start(mode, el);
        let mut search = vec![start; count];
        let mut request = vec![first; count];
        self.tried.resize_with(count, Vec::new);
        for t in &mut self.tried {
            t.clear();
        }
        self.sweep(el, columns, mode, &mut search, &mut request);
        self.each_on_its_own(el, columns, mode, &mut search, &mut request)
    }

    /// Phase 1: the halving bracket `p = 2 / el, 1 / el, 1 / 2el, ...` that
    /// every search starts with, factored once per step for all columns
    /// still in it. A column leaves when it asks for anything else.
    fn sweep(
        &mut self,
        el: f64,
        columns: &[&[f64]],
        mode: FitMode,
        search: &mut [Search],
        request: &mut [Request],
    ) {
        let (n, count) = (self.y.len(), columns.len());
        let Request::Trial(mut p) = request[0] else {
            return;
        };
        let groups = count.div_ceil(LANES);
        let ys: Vec<Vec<V>> = (0..groups)
            .map(|g| {
                let mut y = vec![[0.0; LANES]; n];
                for k in 0..LANES {
                    let col = columns[(g * LANES + k).min(count - 1)];
                    for (row, &v) in y.iter_mut().zip(col) {
                        row[k] = v;
                    }
                }
                y
            })
            .collect();
        let mut esn = vec![[0.0; LANES]; groups];
        let need_trace = mode != FitMode::ErrorVariance(0.0);
        while request.contains(&Request::Trial(p)) {
            let (dp, reported) = effective(p, el);
            factor::<f64, M, W>(&mut self.shared, &self.basis, dp);
            for (g, y) in ys.iter().enumerate() {
                let cols = g * LANES..((g + 1) * LANES).min(count);
                if !request[cols].contains(&Request::Trial(p)) {
                    continue;
                }
                forward::<f64, M, W>(&self.shared, y, &mut self.c);
                backward::<f64, M, W>(&self.shared, &mut self.c);
                esn[g] = residuals::<M, W>(&self.basis, y, &self.c);
            }
            let tr = if need_trace {
                trace::<f64, M, W>(&mut self.shared, &self.basis)[0]
            } else {
                0.0
            };
            for col in 0..count {
                if request[col] != Request::Trial(p) {
                    continue;
                }
                let (st, criterion) =
                    statistics(esn[col / LANES][col % LANES], tr, dp, reported, n, mode);
                let gf = if need_trace {
                    criterion
                } else {
                    st.mean_squared_residual
                };
                self.tried[col].push((dp.to_bits(), gf));
                let r = search[col].advance(gf);
                request[col] = self.settle(col, &mut search[col], r, el);
            }
            p /= 2.0;
        }
    }

    /// Phase 2: every column's remaining trials and its final fit, each lane
    /// at its own `p`; a lane takes the next column as soon as its own is
    /// done, so no lane idles while columns remain.
    fn each_on_its_own(
        &mut self,
        el: f64,
        columns: &[&[f64]],
        mode: FitMode,
        search: &mut [Search],
        request: &mut [Request],
    ) -> Vec<(Vec<f64>, FitStats)> {
        let n = self.y.len();
        let mut results = vec![(Vec::new(), FitStats::default()); columns.len()];
        let mut column: [Option<usize>; LANES] = [None; LANES];
        let mut next = 0;
        for (k, slot) in column.iter_mut().enumerate() {
            if next < columns.len() {
                self.load(k, columns[next]);
                *slot = Some(next);
                next += 1;
            }
        }
        while let Some(active) = column.iter().flatten().next().copied() {
            let mut dp = [0.0; LANES];
            let mut reported = [0.0; LANES];
            let mut any_final = false;
            for k in 0..LANES {
                let p = match request[column[k].unwrap_or(active)] {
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
            let trace = if dp.iter().all(|d| d.to_bits() == dp[0].to_bits()) {
                factor::<f64, M, W>(&mut self.shared, &self.basis, dp[0]);
                forward::<f64, M, W>(&self.shared, &self.y, &mut self.c);
                backward::<f64, M, W>(&self.shared, &mut self.c);
                need_trace.then(|| trace::<f64, M, W>(&mut self.shared, &self.basis))
            } else {
                factor_and_forward::<V, M, W>(&mut self.e, &self.basis, dp, &self.y, &mut self.c);
                backward::<V, M, W>(&self.e, &mut self.c);
                need_trace.then(|| trace::<V, M, W>(&mut self.e, &self.basis))
            };
            let esn = residuals::<M, W>(&self.basis, &self.y, &self.c);
            for k in 0..LANES {
                let Some(col) = column[k] else { continue };
                let tr = trace.map_or(0.0, |t| t[k]);
                let (st, criterion) = statistics(esn[k], tr, dp[k], reported[k], n, mode);
                match request[col] {
                    Request::Trial(_) => {
                        let gf = if need_trace {
                            criterion
                        } else {
                            st.mean_squared_residual
                        };
                        self.tried[col].push((dp[k].to_bits(), gf));
                        let r = search[col].advance(gf);
                        request[col] = self.settle(col, &mut search[col], r, el);
                    }
                    Request::Final(_) => {
                        results[col] = (self.c.iter().map(|c| c[k]).collect(), st);
                        column[k] = None;
                        if next < columns.len() {
                            self.load(k, columns[next]);
                            column[k] = Some(next);
                            next += 1;
                        }
                    }
                }
            }
        }
        results
    }

    /// Answer column `col`'s requests for trials it has already made.
    fn settle(&self, col: usize, search: &mut Search, mut request: Request, el: f64) -> Request {
        while let Request::Trial(p) = request {
            let bits = effective(p, el).0.to_bits();
            match self.tried[col].iter().find(|(b, _)| *b == bits) {
                Some(&(_, gf)) => request = search.advance(gf),
                None => break,
            }
        }
        request
    }

    /// Put the samples `y` in lane `k`.
    fn load(&mut self, k: usize, y: &[f64]) {
        for (row, &v) in self.y.iter_mut().zip(y) {
            row[k] = v;
        }
    }
}
