//! GCVSPL fitting (`GCVSPL`, `BASIS`, `PREP`, `SPLC` of Woltring 1986, as
//! compiled into Simbody's `SimTKmath/Geometry/src/gcvspl.cpp`).
//!
//! The natural spline of degree `2m - 1` through `n` knots minimises
//! `sum w_i (y_i - s(x_i))^2 + p * integral (s^(m))^2`; GCVSPL writes it as
//! the band system `(B + p W E) c = y` and chooses `p` by a search on the
//! chosen criterion. Everything that depends only on the knots and weights
//! (`B`, `W E`, the scale `el`) is computed once per [`Fitter`], so a set of
//! columns sharing their times reuses it.

use super::band::{bandet, bansol, trinv, Band};
use super::search::{effective, Request, Search};
use super::{check_degree, GcvError, Spline};

/// The end of `SPLC`: the statistics `WK(1..6)` and the criterion of `mode`
/// from the weighted residual sum of squares `esn`, the trace of
/// `W E (B + dp W E)^-1`, and the `p` used (`dp`) and reported.
pub(crate) fn statistics(
    esn: f64,
    trace: f64,
    dp: f64,
    reported: f64,
    n: usize,
    mode: FitMode,
) -> (FitStats, f64) {
    let esn = esn / n as f64;
    let residual_dof = trace * dp;
    let trn = residual_dof / n as f64;
    let error_variance = esn / trn;
    let mut s = FitStats {
        gcv: error_variance / trn,
        mean_squared_residual: esn,
        residual_dof,
        smoothing_parameter: reported,
        true_mse: 0.0,
        error_variance,
    };
    let criterion = match mode {
        FitMode::ErrorVariance(val) => {
            s.true_mse = esn - val * (trn * 2.0 - 1.0);
            s.true_mse
        }
        FitMode::Gcv => {
            s.true_mse = s.error_variance - esn;
            s.gcv
        }
        FitMode::DegreesOfFreedom(val) => {
            s.true_mse = s.error_variance - esn;
            (s.residual_dof - val).abs()
        }
        FitMode::SmoothingParameter(_) => {
            s.true_mse = s.error_variance - esn;
            0.0
        }
    };
    (s, criterion)
}

/// How the smoothing parameter is chosen (GCVSPL's `MD` with its `VAL`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FitMode {
    /// `MD = 1`: the smoothing parameter `p >= 0` is given (0 interpolates).
    SmoothingParameter(f64),
    /// `MD = 2`: minimise the generalized cross-validation function.
    Gcv,
    /// `MD = 3`: the error variance `>= 0` is known; minimise the estimated
    /// true predicted mean-squared error. 0 interpolates, as OpenSim uses
    /// for coordinates (degree 5) and ExternalForce data (degree 3).
    ErrorVariance(f64),
    /// `MD = 4`: the residual degrees of freedom, in `[0, n - m]`, are given.
    DegreesOfFreedom(f64),
}

impl FitMode {
    fn value(self) -> f64 {
        match self {
            Self::SmoothingParameter(v) | Self::ErrorVariance(v) | Self::DegreesOfFreedom(v) => v,
            Self::Gcv => 0.0,
        }
    }
}

/// The statistics GCVSPL leaves in `WK(1..6)` for the final fit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FitStats {
    /// `WK(1)`: generalized cross-validation value.
    pub gcv: f64,
    /// `WK(2)`: mean squared residual.
    pub mean_squared_residual: f64,
    /// `WK(3)`: estimated degrees of freedom of the residual sum of squares
    /// (Simbody's `getDegreesOfFreedom`).
    pub residual_dof: f64,
    /// `WK(4)`: smoothing parameter used; 0 when it fell below GCVSPL's floor
    /// (Simbody's `getSmoothingParameter`).
    pub smoothing_parameter: f64,
    /// `WK(5)`: estimated true mean-squared error (Simbody's
    /// `getMeanSquaredError`).
    pub true_mse: f64,
    /// `WK(6)`: Gauss-Markov estimate of the error variance.
    pub error_variance: f64,
}

/// A GCVSPL fitter for fixed knots and weights, reusable across columns.
#[derive(Debug, Clone)]
pub struct Fitter {
    degree: usize,
    m: isize,
    x: Vec<f64>,
    w: Vec<f64>,
    /// `B`: the spline's values at the knots in terms of its coefficients.
    b: Band,
    /// `W E`: the roughness penalty scaled by the inverse weights.
    we: Band,
    /// `B + p W E`, factored in place by each trial.
    bwe: Band,
    /// Scale of `W E` relative to `B` (`EL` after `EL / BL`).
    el: f64,
    c: Vec<f64>,
    stat: FitStats,
}

impl Fitter {
    /// Prepare fits of degree `degree` (1, 3, 5 or 7) on knots `x` with
    /// optional positive weights (1 when `None`, as Simbody's
    /// `SplineFitter` and OpenSim use).
    pub fn new(degree: usize, x: &[f64], weights: Option<&[f64]>) -> Result<Self, GcvError> {
        let m = check_degree(degree)?;
        let n = x.len();
        if n < 2 * m {
            return Err(GcvError::TooFewPoints {
                got: n,
                need: 2 * m,
                degree,
            });
        }
        super::check_knots(x)?;
        let w = match weights {
            Some(w) => {
                if w.len() != n {
                    return Err(GcvError::LengthMismatch {
                        what: "weights",
                        got: w.len(),
                        expected: n,
                    });
                }
                for (index, &value) in w.iter().enumerate() {
                    if !(value.is_finite() && value > 0.0) {
                        return Err(GcvError::BadWeight { index, value });
                    }
                }
                w.to_vec()
            }
            None => vec![1.0; n],
        };
        let mut fitter = Self {
            degree,
            m: m as isize,
            x: x.to_vec(),
            w,
            b: Band::new(m - 1, n),
            we: Band::new(m, n),
            bwe: Band::new(m, n),
            el: 0.0,
            c: vec![0.0; n],
            stat: FitStats::default(),
        };
        let bl = fitter.basis();
        fitter.el = fitter.prep() / bl;
        Ok(fitter)
    }

    /// Number of knots.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no knots (never true for a constructed fitter).
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Fit the data `y` (one value per knot) and return the spline.
    pub fn fit(&mut self, y: &[f64], mode: FitMode) -> Result<Spline, GcvError> {
        self.fit_in_place(y, mode)?;
        Ok(Spline {
            degree: self.degree,
            x: self.x.clone(),
            coefficients: self.c.clone(),
            stats: self.stat,
        })
    }

    /// Fit `y`, leaving the coefficients in [`Fitter::coefficients`]; no allocation.
    pub fn fit_in_place(&mut self, y: &[f64], mode: FitMode) -> Result<FitStats, GcvError> {
        self.check(y, mode)?;
        self.search(y, mode);
        Ok(self.stat)
    }

    /// Whether `y` and `mode` can be fitted on these knots.
    pub(crate) fn check(&self, y: &[f64], mode: FitMode) -> Result<(), GcvError> {
        let n = self.x.len();
        if y.len() != n {
            return Err(GcvError::LengthMismatch {
                what: "y",
                got: y.len(),
                expected: n,
            });
        }
        if let Some(index) = y.iter().position(|v| !v.is_finite()) {
            return Err(GcvError::NotFinite {
                what: "y",
                index,
                value: y[index],
            });
        }
        let val = mode.value();
        let valid = match mode {
            FitMode::Gcv => true,
            FitMode::SmoothingParameter(v) | FitMode::ErrorVariance(v) => v >= 0.0,
            FitMode::DegreesOfFreedom(v) => v >= 0.0 && v <= (n as isize - self.m) as f64,
        };
        if !(valid && val.is_finite()) {
            return Err(GcvError::BadModeValue { mode });
        }
        Ok(())
    }

    /// A spline with these knots from coefficients and statistics.
    pub(crate) fn spline(&self, coefficients: Vec<f64>, stats: FitStats) -> Spline {
        Spline {
            degree: self.degree,
            x: self.x.clone(),
            coefficients,
            stats,
        }
    }

    /// Half order `m`.
    pub(crate) fn half_order(&self) -> usize {
        self.m as usize
    }

    /// Scale `el` of `W E` relative to `B`.
    pub(crate) fn el(&self) -> f64 {
        self.el
    }

    /// `B`.
    pub(crate) fn b(&self) -> &Band {
        &self.b
    }

    /// `W E`.
    pub(crate) fn we(&self) -> &Band {
        &self.we
    }

    /// Weights.
    pub(crate) fn w(&self) -> &[f64] {
        &self.w
    }

    /// Coefficients of the last fit.
    pub fn coefficients(&self) -> &[f64] {
        &self.c
    }

    /// Knots.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Spline degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// GCVSPL's driver: run the [`Search`], one scalar trial at a time.
    fn search(&mut self, y: &[f64], mode: FitMode) {
        let (mut search, mut request) = Search::start(mode, self.el);
        loop {
            match request {
                Request::Trial(p) => {
                    let gf = self.splc(y, mode, p);
                    request = search.advance(gf);
                }
                Request::Final(p) => {
                    self.splc(y, mode, p);
                    return;
                }
            }
        }
    }

    /// One fit at smoothing parameter `p` (`SPLC`); returns the criterion.
    fn splc(&mut self, y: &[f64], mode: FitMode, p: f64) -> f64 {
        let (m, n) = (self.m, self.x.len() as isize);
        let (dp, reported) = effective(p, self.el);
        for i in 1..=n {
            let km = -(m.min(i - 1));
            let kp = m.min(n - i);
            for l in km..=kp {
                let v = if l.abs() == m {
                    dp * self.we.at(l, i)
                } else {
                    self.b.at(l, i) + dp * self.we.at(l, i)
                };
                *self.bwe.at_mut(l, i) = v;
            }
        }
        bandet(&mut self.bwe, m, n);
        bansol(&self.bwe, y, &mut self.c, m, n);
        let trace = trinv(&self.we, &mut self.bwe, m, n);
        let mut esn = 0.0;
        for i in 1..=n {
            let mut dt = -y[(i - 1) as usize];
            let km = -((m - 1).min(i - 1));
            let kp = (m - 1).min(n - i);
            for l in km..=kp {
                dt += self.b.at(l, i) * self.c[(i + l - 1) as usize];
            }
            esn += dt * dt * self.w[(i - 1) as usize];
        }
        let (stat, criterion) = statistics(esn, trace, dp, reported, n as usize, mode);
        self.stat = stat;
        criterion
    }

    /// `B` (`BASIS`): row `l` holds the values at `x_l` of the spline basis
    /// whose coefficients GCVSPL solves for. Returns the mean absolute entry.
    fn basis(&mut self) -> f64 {
        let m = self.m;
        let n = self.x.len() as isize;
        let x = |i: isize| self.x[(i - 1) as usize];
        let b = &mut self.b;
        if m == 1 {
            for i in 1..=n {
                *b.at_mut(0, i) = 1.0;
            }
            return 1.0;
        }
        let mm1 = m - 1;
        let mp1 = m + 1;
        let m2 = 2 * m;
        // Q(-mm1:m), offset so that q[j + mm1] is Q(j).
        let mut qbuf = [0.0f64; 2 * super::MAX_HALF_ORDER];
        let qi = |j: isize| (j + mm1) as usize;
        for l in 1..=n {
            let q = &mut qbuf;
            for j in -mm1..=m {
                q[qi(j)] = 0.0;
            }
            q[qi(mm1)] = 1.0;
            if l != 1 && l != n {
                q[qi(mm1)] = 1.0 / (x(l + 1) - x(l - 1));
            }
            let arg = x(l);
            for i in 3..=m2 {
                let mut ir = mp1 - i;
                let mut v = q[qi(ir)];
                if l < i {
                    for j in (l + 1)..=i {
                        let u = v;
                        v = q[qi(ir + 1)];
                        q[qi(ir)] = u + (x(j) - arg) * v;
                        ir += 1;
                    }
                }
                let j1 = (l - i + 1).max(1);
                let j2 = (l - 1).min(n - i);
                if j1 <= j2 {
                    if i < m2 {
                        for j in j1..=j2 {
                            let yv = x(i + j);
                            let u = v;
                            v = q[qi(ir + 1)];
                            q[qi(ir)] = u + (v - u) * (yv - arg) / (yv - x(j));
                            ir += 1;
                        }
                    } else {
                        for j in j1..=j2 {
                            let u = v;
                            v = q[qi(ir + 1)];
                            q[qi(ir)] = (arg - x(j)) * u + (x(i + j) - arg) * v;
                            ir += 1;
                        }
                    }
                }
                let nmip1 = n - i + 1;
                if nmip1 < l {
                    for j in nmip1..l {
                        let u = v;
                        v = q[qi(ir + 1)];
                        q[qi(ir)] = (arg - x(j)) * u + v;
                        ir += 1;
                    }
                }
            }
            for j in -mm1..=mm1 {
                *b.at_mut(j, l) = qbuf[qi(j)];
            }
        }
        for i in 1..=mm1 {
            for k in i..=mm1 {
                *b.at_mut(-k, i) = 0.0;
                *b.at_mut(k, n + 1 - i) = 0.0;
            }
        }
        let mut bl = 0.0;
        for i in 1..=n {
            for k in -mm1..=mm1 {
                bl += b.at(k, i).abs();
            }
        }
        bl / n as f64
    }

    /// `W E` (`PREP`): the divided-difference penalty matrix, each row
    /// divided by its weight. Returns the mean absolute entry.
    fn prep(&mut self) -> f64 {
        let m = self.m;
        let n = self.x.len() as isize;
        let x = |i: isize| self.x[(i - 1) as usize];
        let we = &mut self.we;
        let m2 = 2 * m;
        let mp1 = m + 1;
        let m2m1 = m2 - 1;
        let m2p1 = m2 + 1;
        let nm = n - m;
        let mut f1 = -1.0;
        if m != 1 {
            for i in 2..=m {
                f1 = -f1 * i as f64;
            }
            for i in mp1..=m2m1 {
                f1 *= i as f64;
            }
        }
        let mut i1 = 1;
        let mut i2 = m;
        let mut jm = mp1;
        for j in 1..=n {
            let mut inc = m2p1;
            let f;
            if j > nm {
                f1 = -f1;
                f = f1;
            } else if j < mp1 {
                inc = 1;
                f = f1;
            } else {
                f = f1 * (x(j + m) - x(j - m));
            }
            if j > mp1 {
                i1 += 1;
            }
            if i2 < n {
                i2 += 1;
            }
            let mut jj = jm;
            let mut ff = f;
            let y = x(i1);
            for i in (i1 + 1)..=i2 {
                ff /= y - x(i);
            }
            *we.flat_mut(jj) = ff;
            jj += m2;
            for l in (i1 + 1)..i2 {
                ff = f;
                let y = x(l);
                for i in i1..l {
                    ff /= y - x(i);
                }
                for i in (l + 1)..=i2 {
                    ff /= y - x(i);
                }
                *we.flat_mut(jj) = ff;
                jj += m2;
            }
            ff = f;
            let y = x(i2);
            for i in i1..i2 {
                ff /= y - x(i);
            }
            *we.flat_mut(jj) = ff;
            jm += inc;
        }
        let mut kl = 1;
        let n2m = m2p1 * n + 1;
        for i in 1..=m {
            let ku = kl + m - i;
            for k in kl..=ku {
                *we.flat_mut(k) = 0.0;
                *we.flat_mut(n2m - k) = 0.0;
            }
            kl += m2p1;
        }
        let mut el = 0.0;
        let width = m2p1 as usize;
        for (row, wi) in we.data_mut().chunks_mut(width).zip(&self.w) {
            for v in row {
                *v /= wi;
                el += v.abs();
            }
        }
        el / n as f64
    }
}
