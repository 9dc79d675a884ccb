//! The adaptive barrier update (`AdaptiveMuUpdate` with the
//! `obj-constr-filter` globalization and `average_compl` for the
//! monotone mode) and the quality-function oracle
//! (`QualityFunctionMuOracle`: 2-norm-squared, no centrality or balancing
//! term, golden section on sigma with at most 8 steps, tolerance 1e-2).

use super::kkt::Kvec;
use super::quantities::frac_to_bound;
use super::{Nlp, Options, Solver, Unsupported};

/// `mu_max_fact`, `tau_min`, `barrier_tol_factor`, `mu_linear_decrease_factor`,
/// `mu_superlinear_decrease_power`, `adaptive_mu_monotone_init_factor`,
/// `filter_margin_fact`, `filter_max_margin`.
const MU_MAX_FACT: f64 = 1e3;
pub(crate) const TAU_MIN: f64 = 0.99;
const BARRIER_TOL_FACTOR: f64 = 10.0;
const MU_LINEAR_DECREASE: f64 = 0.2;
const MU_SUPERLINEAR_POWER: f64 = 1.5;
const MONOTONE_INIT_FACTOR: f64 = 0.8;
const FILTER_MARGIN_FACT: f64 = 1e-5;
const FILTER_MAX_MARGIN: f64 = 1.0;
/// Quality-function oracle: `sigma_max`, `sigma_min`, section steps, sigma tolerance.
const SIGMA_MAX: f64 = 1e2;
const SIGMA_MIN: f64 = 1e-6;
const MAX_SECTION_STEPS: usize = 8;
const SECTION_SIGMA_TOL: f64 = 1e-2;

/// A two-dimensional filter (`Filter` with `dim = 2`): pairs (phi, theta).
#[derive(Debug, Clone, Default)]
pub(crate) struct Filter {
    entries: Vec<[f64; 2]>,
}

impl Filter {
    /// Acceptable to every entry: better in at least one coordinate.
    pub(crate) fn acceptable(&self, phi: f64, theta: f64) -> bool {
        self.entries.iter().all(|e| phi <= e[0] || theta <= e[1])
    }

    /// Add a pair, dropping the entries it dominates.
    pub(crate) fn add(&mut self, phi: f64, theta: f64) {
        self.entries.retain(|e| !(phi <= e[0] && theta <= e[1]));
        self.entries.push([phi, theta]);
    }

    pub(crate) fn clear(&mut self) {
        self.entries.clear();
    }
}

/// State of the adaptive update.
pub(crate) struct MuUpdate {
    mu_min: f64,
    mu_max: f64,
    filter: Filter,
    checked_bounds: bool,
    no_bounds: bool,
}

impl MuUpdate {
    pub(crate) fn new(opts: &Options) -> Self {
        Self {
            // the default mu_min of this version:
            // min(tol, compl_inf_tol) / (barrier_tol_factor + 1)
            mu_min: opts.tol.min(opts.compl_inf_tol) / (BARRIER_TOL_FACTOR + 1.0),
            mu_max: -1.0,
            filter: Filter::default(),
            checked_bounds: false,
            no_bounds: false,
        }
    }
}

impl<P: Nlp> Solver<'_, P> {
    /// `AdaptiveMuUpdate::UpdateBarrierParameter`; `false`: a tiny step
    /// at the smallest barrier parameter ends the optimization
    /// (`TINY_STEP_DETECTED`).
    pub(crate) fn update_barrier_parameter(&mut self) -> Result<bool, Unsupported> {
        if self.mu_update.mu_max < 0.0 {
            self.mu_update.mu_max = MU_MAX_FACT * self.avrg_compl(&self.curr);
        }
        if !self.mu_update.checked_bounds {
            if self.bidx.is_empty() {
                self.mu_update.no_bounds = true;
                self.mu = self.mu_update.mu_min;
                self.tau = TAU_MIN;
            }
            self.mu_update.checked_bounds = true;
        }
        if self.mu_update.no_bounds {
            return Ok(true);
        }
        let tiny = self.tiny_step_flag;
        if !self.free_mu_mode {
            if self.sufficient_progress() && !tiny {
                self.free_mu_mode = true;
                self.remember_current_point();
            } else {
                let mu = self.mu;
                if self.curr_barrier_error() <= BARRIER_TOL_FACTOR * mu || tiny {
                    let floor =
                        self.opts.compl_inf_tol.min(self.opts.tol) / (BARRIER_TOL_FACTOR + 1.0);
                    let new_mu = (MU_LINEAR_DECREASE * mu)
                        .min(mu.powf(MU_SUPERLINEAR_POWER))
                        .max(floor);
                    if tiny && new_mu == mu {
                        return Ok(false);
                    }
                    self.tau = TAU_MIN.max(1.0 - mu);
                    self.mu = new_mu;
                    self.ls_reset();
                }
            }
        } else {
            let progress = self.sufficient_progress() && !self.ls.skipped_line_search && !tiny;
            if progress {
                self.remember_current_point();
            } else {
                self.free_mu_mode = false;
                let mu = (MONOTONE_INIT_FACTOR * self.avrg_compl(&self.curr))
                    .min(0.1 * 1e20)
                    .max(self.mu_update.mu_min)
                    .min(self.mu_update.mu_max);
                if tiny && mu == self.mu {
                    return Ok(false);
                }
                self.mu = mu;
                self.tau = TAU_MIN.max(1.0 - mu);
                self.ls_reset();
            }
        }
        if self.free_mu_mode {
            self.tau = TAU_MIN.max(1.0 - self.curr_nlp_error());
            let mu = self.quality_function_mu()?;
            self.mu = mu.max(self.mu_update.mu_min).min(self.mu_update.mu_max);
            self.ls_reset();
        } else {
            self.info.string.push('F');
            self.ls.rigorous = true;
        }
        Ok(true)
    }

    /// `CheckSufficientProgress` for the objective-constraint filter.
    fn sufficient_progress(&self) -> bool {
        let margin = FILTER_MARGIN_FACT * FILTER_MAX_MARGIN.min(self.curr_nlp_error());
        self.mu_update
            .filter
            .acceptable(self.curr_ev.f + margin, self.curr_theta() + margin)
    }

    /// `RememberCurrentPointAsAccepted`.
    fn remember_current_point(&mut self) {
        let (f, theta) = (self.curr_ev.f, self.curr_theta());
        self.mu_update.filter.add(f, theta);
    }

    /// `QualityFunctionMuOracle::CalculateMu`: also sets the search
    /// direction for the chosen sigma.
    fn quality_function_mu(&mut self) -> Result<f64, Unsupported> {
        let (sl, su) = self.curr_slacks();
        let zl = self.curr.zl.clone();
        let zu = self.curr.zu.clone();
        let rhs_aff = Kvec {
            x: self.curr_grad_lag_x(),
            y: self.curr_ev.c.clone(),
            zl: sl.component_mul(&zl),
            zu: su.component_mul(&zu),
        };
        let step_aff = self.pd_solve(-1.0, &rhs_aff, true, None)?;
        let avrg = self.avrg_compl(&self.curr);
        let nb = self.bidx.len();
        let rhs_cen = Kvec {
            x: nalgebra::DVector::zeros(self.n),
            y: nalgebra::DVector::zeros(self.m),
            zl: nalgebra::DVector::from_element(nb, avrg),
            zu: nalgebra::DVector::from_element(nb, avrg),
        };
        let step_cen = self.pd_solve(1.0, &rhs_cen, true, None)?;
        let q = Quality {
            sl,
            su,
            zl,
            zu,
            aff_sl: self.bidx.iter().map(|&i| step_aff.x[i]).collect(),
            aff_su: self.bidx.iter().map(|&i| -step_aff.x[i]).collect(),
            cen_sl: self.bidx.iter().map(|&i| step_cen.x[i]).collect(),
            cen_su: self.bidx.iter().map(|&i| -step_cen.x[i]).collect(),
            aff_zl: step_aff.zl.clone(),
            aff_zu: step_aff.zu.clone(),
            cen_zl: step_cen.zl.clone(),
            cen_zu: step_cen.zu.clone(),
            grad_lag_sq: rhs_aff.x.norm_squared(),
            c_sq: rhs_aff.y.norm_squared(),
            n_dual: self.n as f64,
            n_pri: self.m as f64,
            n_comp: (2 * nb) as f64,
            tau: self.tau,
            evals: 0,
        };
        let mut q = q;
        let (mu_min, mu_max) = (self.mu_update.mu_min, self.mu_update.mu_max);
        let qf_1 = q.eval(1.0);
        let sigma_1minus = 1.0 - 1e-4f64.max(SECTION_SIGMA_TOL);
        let qf_1minus = q.eval(sigma_1minus);
        let sigma = if qf_1minus > qf_1 {
            let up = SIGMA_MAX.min(mu_max / avrg);
            let lo = 1.0;
            if lo >= up {
                up
            } else {
                q.golden_section(up, -100.0, lo, qf_1)
            }
        } else {
            let lo = SIGMA_MIN.max(mu_min / avrg);
            let up = lo.max(sigma_1minus).min(mu_max / avrg);
            if lo >= up {
                lo
            } else {
                q.golden_section(up, qf_1minus, lo, -100.0)
            }
        };
        let mut delta = step_aff;
        delta.axpy(sigma, &step_cen);
        self.delta = Some(delta);
        self.have_deltas = true;
        self.info
            .string
            .push_str(&format!(" sigma={} qf={}", super::c_exp(sigma, 2), q.evals));
        Ok(sigma * avrg)
    }
}

/// The quality function of the step `aff + sigma cen` (2-norm squared).
struct Quality {
    sl: nalgebra::DVector<f64>,
    su: nalgebra::DVector<f64>,
    zl: nalgebra::DVector<f64>,
    zu: nalgebra::DVector<f64>,
    aff_sl: Vec<f64>,
    aff_su: Vec<f64>,
    cen_sl: Vec<f64>,
    cen_su: Vec<f64>,
    aff_zl: nalgebra::DVector<f64>,
    aff_zu: nalgebra::DVector<f64>,
    cen_zl: nalgebra::DVector<f64>,
    cen_zu: nalgebra::DVector<f64>,
    grad_lag_sq: f64,
    c_sq: f64,
    n_dual: f64,
    n_pri: f64,
    n_comp: f64,
    tau: f64,
    evals: usize,
}

impl Quality {
    /// `CalculateQualityFunction`.
    fn eval(&mut self, sigma: f64) -> f64 {
        self.evals += 1;
        let comb = |a: &[f64], c: &[f64]| -> nalgebra::DVector<f64> {
            nalgebra::DVector::from_iterator(a.len(), a.iter().zip(c).map(|(a, c)| a + sigma * c))
        };
        let step_sl = comb(&self.aff_sl, &self.cen_sl);
        let step_su = comb(&self.aff_su, &self.cen_su);
        let step_zl = comb(self.aff_zl.as_slice(), self.cen_zl.as_slice());
        let step_zu = comb(self.aff_zu.as_slice(), self.cen_zu.as_slice());
        let alpha_p = frac_to_bound(&self.sl, &step_sl, self.tau)
            .min(frac_to_bound(&self.su, &step_su, self.tau));
        let alpha_d = frac_to_bound(&self.zl, &step_zl, self.tau)
            .min(frac_to_bound(&self.zu, &step_zu, self.tau));
        let cl = (&self.sl + alpha_p * &step_sl).component_mul(&(&self.zl + alpha_d * &step_zl));
        let cu = (&self.su + alpha_p * &step_su).component_mul(&(&self.zu + alpha_d * &step_zu));
        let mut dual = (1.0 - alpha_d).powi(2) * self.grad_lag_sq;
        let mut primal = (1.0 - alpha_p).powi(2) * self.c_sq;
        let mut compl = cl.norm_squared() + cu.norm_squared();
        dual /= self.n_dual;
        if self.n_pri > 0.0 {
            primal /= self.n_pri;
        }
        compl /= self.n_comp;
        dual + primal + compl
    }

    /// `PerformGoldenSection` (unscaled sigma, `qf_tol` 0).
    fn golden_section(&mut self, up_in: f64, mut q_up: f64, lo_in: f64, mut q_lo: f64) -> f64 {
        let (mut up, mut lo) = (up_in, lo_in);
        let gfac = (3.0 - 5f64.sqrt()) / 2.0;
        let mut mid1 = lo + gfac * (up - lo);
        let mut mid2 = lo + (1.0 - gfac) * (up - lo);
        let mut qmid1 = self.eval(mid1);
        let mut qmid2 = self.eval(mid2);
        let mut sections = 0;
        let spread =
            |a: f64, b: f64, c: f64, d: f64| 1.0 - a.min(b).min(c).min(d) / a.max(b).max(c).max(d);
        while (up - lo) >= SECTION_SIGMA_TOL * up
            && spread(q_lo, q_up, qmid1, qmid2) >= 0.0
            && sections < MAX_SECTION_STEPS
        {
            sections += 1;
            if qmid1 > qmid2 {
                lo = mid1;
                q_lo = qmid1;
                mid1 = mid2;
                qmid1 = qmid2;
                mid2 = lo + (1.0 - gfac) * (up - lo);
                qmid2 = self.eval(mid2);
            } else {
                up = mid2;
                q_up = qmid2;
                mid2 = mid1;
                qmid2 = qmid1;
                mid1 = lo + gfac * (up - lo);
                qmid1 = self.eval(mid1);
            }
        }
        // qf_tol is 0, so the search never stops on it.
        let (mut sigma, q) = if qmid1 < qmid2 {
            (mid1, qmid1)
        } else {
            (mid2, qmid2)
        };
        if up == up_in {
            let qtmp = if q_up < 0.0 { self.eval(up) } else { q_up };
            if qtmp < q {
                sigma = up;
            }
        } else if lo == lo_in {
            let qtmp = if q_lo < 0.0 { self.eval(lo) } else { q_lo };
            if qtmp < q {
                sigma = lo;
            }
        }
        sigma
    }
}
