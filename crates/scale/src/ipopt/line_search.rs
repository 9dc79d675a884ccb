//! The filter line search (`BacktrackingLineSearch` with
//! `FilterLSAcceptor`): backtracking by halves from the
//! fraction-to-the-boundary step, the switching condition between the
//! Armijo test on the barrier objective and the filter's sufficient
//! reduction, second-order corrections (at most 4, `kappa_soc` 0.99), the
//! filter reset heuristic (5 resets, trigger 5), the tiny-step test and
//! the watchdog (after 10 successive shortened steps, 3 trial
//! iterations). A line search that fails would start IPOPT's (soft)
//! restoration phase, which is not replayed.

use nalgebra::DVector;

use super::kkt::Kvec;
use super::mu::Filter;
use super::{Evals, Iterate, Nlp, Solver, Unsupported};

const THETA_MAX_FACT: f64 = 1e4;
const THETA_MIN_FACT: f64 = 1e-4;
const ETA_PHI: f64 = 1e-8;
const DELTA: f64 = 1.0;
const S_PHI: f64 = 2.3;
const S_THETA: f64 = 1.1;
const GAMMA_PHI: f64 = 1e-8;
const GAMMA_THETA: f64 = 1e-5;
const ALPHA_MIN_FRAC: f64 = 0.05;
const MAX_SOC: usize = 4;
const KAPPA_SOC: f64 = 0.99;
const OBJ_MAX_INC: f64 = 5.0;
const MAX_FILTER_RESETS: usize = 5;
const FILTER_RESET_TRIGGER: usize = 5;
const ALPHA_RED_FACTOR: f64 = 0.5;
const TINY_STEP_TOL: f64 = 10.0 * f64::EPSILON;
const TINY_STEP_Y_TOL: f64 = 1e-2;
const WATCHDOG_SHORTENED_ITER_TRIGGER: usize = 10;
const WATCHDOG_TRIAL_ITER_MAX: usize = 3;

/// Line-search and acceptor state.
pub(crate) struct LineSearch {
    pub rigorous: bool,
    pub skipped_line_search: bool,
    tiny_step_last_iteration: bool,
    count_successive_shortened_steps: usize,
    in_watchdog: bool,
    watchdog_iterate: Option<(Iterate, Evals)>,
    watchdog_delta: Option<Kvec>,
    watchdog_shortened_iter: usize,
    watchdog_trial_iter: usize,
    watchdog_alpha_primal_test: f64,
    last_mu: f64,
    filter: Filter,
    theta_max: f64,
    theta_min: f64,
    reference_theta: f64,
    reference_barr: f64,
    reference_gbd: f64,
    watchdog_theta: f64,
    watchdog_barr: f64,
    watchdog_gbd: f64,
    last_rejection_due_to_filter: bool,
    count_successive_filter_rejections: usize,
    n_filter_resets: usize,
}

impl LineSearch {
    pub(crate) fn new() -> Self {
        Self {
            rigorous: true,
            skipped_line_search: false,
            tiny_step_last_iteration: false,
            count_successive_shortened_steps: 0,
            in_watchdog: false,
            watchdog_iterate: None,
            watchdog_delta: None,
            watchdog_shortened_iter: 0,
            watchdog_trial_iter: 0,
            watchdog_alpha_primal_test: 0.0,
            last_mu: -1.0,
            filter: Filter::default(),
            theta_max: -1.0,
            theta_min: -1.0,
            reference_theta: 0.0,
            reference_barr: 0.0,
            reference_gbd: 0.0,
            watchdog_theta: 0.0,
            watchdog_barr: 0.0,
            watchdog_gbd: 0.0,
            last_rejection_due_to_filter: false,
            count_successive_filter_rejections: 0,
            n_filter_resets: 0,
        }
    }
}

/// `Compare_le`: `lhs <= rhs` up to `10 eps |basval|`.
fn compare_le(lhs: f64, rhs: f64, basval: f64) -> bool {
    lhs - rhs <= 10.0 * f64::EPSILON * basval.abs()
}

impl<P: Nlp> Solver<'_, P> {
    /// `BacktrackingLineSearch::Reset` (with the acceptor's).
    pub(crate) fn ls_reset(&mut self) {
        let ls = &mut self.ls;
        ls.last_rejection_due_to_filter = false;
        ls.count_successive_filter_rejections = 0;
        ls.filter.clear();
    }

    /// `BacktrackingLineSearch::FindAcceptableTrialPoint`.
    pub(crate) fn find_acceptable_trial_point(&mut self) -> Result<(), Unsupported> {
        if self.ls.last_mu != self.mu {
            self.ls.in_watchdog = false;
            self.ls.watchdog_iterate = None;
            self.ls.watchdog_delta = None;
            self.ls.watchdog_shortened_iter = 0;
            self.ls.last_mu = self.mu;
        }
        self.ls.skipped_line_search = false;
        let mut actual_delta = self
            .delta
            .clone()
            .ok_or_else(|| Unsupported("no search direction".into()))?;
        self.init_this_line_search();
        let mut tiny = self.detect_tiny_step(&actual_delta);
        if self.ls.in_watchdog && tiny {
            self.stop_watchdog(&mut actual_delta)?;
            tiny = false;
        }
        if !self.ls.in_watchdog
            && !tiny
            && self.ls.watchdog_shortened_iter >= WATCHDOG_SHORTENED_ITER_TRIGGER
        {
            self.start_watchdog();
        }
        let mut alpha_primal = 0.0;
        let mut n_steps = 0usize;
        let accept = if tiny {
            alpha_primal = self.primal_frac_to_bound(self.tau, &actual_delta.x);
            self.set_trial_primal(alpha_primal, &actual_delta.x)?;
            self.info.ls_count = 0;
            if self.ls.tiny_step_last_iteration {
                self.info.alpha_char = 'T';
                self.tiny_step_flag = true;
            }
            self.ls.tiny_step_last_iteration = self.curr.y.amax() < TINY_STEP_Y_TOL;
            true
        } else {
            self.ls.tiny_step_last_iteration = false;
            let mut skip_first = false;
            loop {
                let accept = self.do_backtracking(
                    skip_first,
                    &mut alpha_primal,
                    &mut n_steps,
                    &mut actual_delta,
                )?;
                if !self.ls.in_watchdog {
                    break accept;
                }
                if accept {
                    self.ls.in_watchdog = false;
                    self.info.string.push('W');
                    break true;
                }
                self.ls.watchdog_trial_iter += 1;
                if self.ls.watchdog_trial_iter > WATCHDOG_TRIAL_ITER_MAX {
                    self.stop_watchdog(&mut actual_delta)?;
                    skip_first = true;
                } else {
                    // The watchdog takes the trial step unchecked.
                    break true;
                }
            }
        };
        if !accept {
            return Err(Unsupported(
                "the line search found no acceptable point; IPOPT would enter its restoration phase"
                    .into(),
            ));
        }
        let alpha_dual = self.dual_frac_to_bound(self.tau, &actual_delta);
        // PerformDualStep (alpha_for_y = primal)
        self.trial.zl = &self.curr.zl + alpha_dual * &actual_delta.zl;
        self.trial.zu = &self.curr.zu + alpha_dual * &actual_delta.zu;
        self.trial.y = &self.curr.y + alpha_primal * &actual_delta.y;
        self.info.alpha_primal = alpha_primal;
        self.info.alpha_dual = alpha_dual;
        if n_steps == 0 {
            self.ls.count_successive_shortened_steps = 0;
            self.ls.watchdog_shortened_iter = 0;
        } else {
            self.ls.count_successive_shortened_steps += 1;
            self.ls.watchdog_shortened_iter += 1;
        }
        Ok(())
    }

    /// `DoBacktrackingLineSearch`.
    fn do_backtracking(
        &mut self,
        skip_first: bool,
        alpha_primal: &mut f64,
        n_steps: &mut usize,
        actual_delta: &mut Kvec,
    ) -> Result<bool, Unsupported> {
        let alpha_max = self.primal_frac_to_bound(self.tau, &actual_delta.x);
        let alpha_min = if self.ls.in_watchdog {
            alpha_max
        } else {
            self.calculate_alpha_min()
        };
        *alpha_primal = alpha_max;
        let mut alpha_test = if self.ls.in_watchdog {
            self.ls.watchdog_alpha_primal_test
        } else {
            *alpha_primal
        };
        if skip_first {
            *alpha_primal *= ALPHA_RED_FACTOR;
        }
        let mut accept = false;
        let mut soc_taken = false;
        while *alpha_primal > alpha_min || *n_steps == 0 {
            self.set_trial_primal(*alpha_primal, &actual_delta.x)?;
            alpha_test = *alpha_primal;
            accept = self.check_acceptability(alpha_test)?;
            if accept || self.ls.in_watchdog {
                break;
            }
            let theta_trial = self.trial_c.lp_norm(1);
            if *alpha_primal == alpha_max && self.curr_theta() <= theta_trial {
                accept =
                    self.try_second_order_correction(alpha_test, alpha_primal, actual_delta)?;
                if accept {
                    soc_taken = true;
                    break;
                }
            }
            *alpha_primal *= ALPHA_RED_FACTOR;
            *n_steps += 1;
        }
        let mut ch = '?';
        if !accept && self.ls.in_watchdog {
            ch = 'w';
        } else if accept {
            ch = self.update_for_next_iteration(alpha_test)?;
        }
        if soc_taken {
            ch = ch.to_ascii_uppercase();
        }
        self.info.alpha_char = ch;
        self.info.ls_count = *n_steps + 1;
        Ok(accept)
    }

    /// `IpoptData::SetTrialPrimalVariablesFromStep` and the evaluations
    /// the acceptor needs.
    fn set_trial_primal(&mut self, alpha: f64, dx: &DVector<f64>) -> Result<(), Unsupported> {
        self.trial.x = &self.curr.x + alpha * dx;
        self.trial_f = self.nlp.eval_f(self.trial.x.as_slice());
        let mut c = DVector::zeros(self.m);
        self.nlp.eval_c(self.trial.x.as_slice(), c.as_mut_slice());
        if !self.trial_f.is_finite() || c.iter().any(|v| !v.is_finite()) {
            return Err(Unsupported(
                "a trial point's functions are not finite (IPOPT would cut the step back)".into(),
            ));
        }
        self.trial_c = c;
        Ok(())
    }

    fn trial_barrier_obj(&self) -> Result<f64, Unsupported> {
        let (sl, su) = self.slacks(&self.trial.x)?;
        Ok(self.barrier_obj(self.trial_f, &sl, &su))
    }

    /// `FilterLSAcceptor::InitThisLineSearch`.
    fn init_this_line_search(&mut self) {
        if self.ls.in_watchdog {
            self.ls.reference_theta = self.ls.watchdog_theta;
            self.ls.reference_barr = self.ls.watchdog_barr;
            self.ls.reference_gbd = self.ls.watchdog_gbd;
        } else {
            self.ls.reference_theta = self.curr_theta();
            self.ls.reference_barr = self.curr_barrier_obj();
            let dx = self.delta.as_ref().map(|d| d.x.clone()).unwrap_or_default();
            self.ls.reference_gbd = self.curr_grad_barr_t_delta(&dx);
        }
    }

    /// `IsFtype` (it may nudge a tiny positive slope at a feasible point).
    fn is_ftype(&mut self, alpha_test: f64) -> bool {
        let eps = f64::EPSILON;
        let ls = &mut self.ls;
        if ls.reference_theta == 0.0 && ls.reference_gbd > 0.0 && ls.reference_gbd < 100.0 * eps {
            ls.reference_gbd = -eps;
        }
        ls.reference_gbd < 0.0
            && alpha_test * (-ls.reference_gbd).powf(S_PHI)
                > DELTA * ls.reference_theta.powf(S_THETA)
    }

    fn armijo_holds(&self, alpha_test: f64) -> Result<bool, Unsupported> {
        let ls = &self.ls;
        Ok(compare_le(
            self.trial_barrier_obj()? - ls.reference_barr,
            ETA_PHI * alpha_test * ls.reference_gbd,
            ls.reference_barr,
        ))
    }

    /// `CheckAcceptabilityOfTrialPoint`.
    fn check_acceptability(&mut self, alpha_test: f64) -> Result<bool, Unsupported> {
        let trial_theta = self.trial_c.lp_norm(1);
        if self.ls.theta_max < 0.0 {
            self.ls.theta_max = THETA_MAX_FACT * self.ls.reference_theta.max(1.0);
        }
        if self.ls.theta_min < 0.0 {
            self.ls.theta_min = THETA_MIN_FACT * self.ls.reference_theta.max(1.0);
        }
        if self.ls.theta_max > 0.0 && trial_theta > self.ls.theta_max {
            self.info.string.push_str("Tmax");
            return Ok(false);
        }
        let trial_barr = self.trial_barrier_obj()?;
        let accept = if alpha_test > 0.0
            && self.is_ftype(alpha_test)
            && self.ls.reference_theta <= self.ls.theta_min
        {
            self.armijo_holds(alpha_test)?
        } else {
            self.acceptable_to_current_iterate(trial_barr, trial_theta)
        };
        if !accept {
            self.ls.last_rejection_due_to_filter = false;
            return Ok(false);
        }
        if !self.ls.filter.acceptable(trial_barr, trial_theta) {
            self.ls.last_rejection_due_to_filter = true;
            return Ok(false);
        }
        if self.ls.n_filter_resets < MAX_FILTER_RESETS {
            if self.ls.last_rejection_due_to_filter {
                self.ls.count_successive_filter_rejections += 1;
                if self.ls.count_successive_filter_rejections >= FILTER_RESET_TRIGGER {
                    self.info.string.push_str("F+");
                    self.ls_reset();
                }
            } else {
                self.ls.count_successive_filter_rejections = 0;
            }
        } else {
            self.info.string.push_str("F-");
        }
        self.ls.last_rejection_due_to_filter = false;
        Ok(true)
    }

    /// `IsAcceptableToCurrentIterate`.
    fn acceptable_to_current_iterate(&self, trial_barr: f64, trial_theta: f64) -> bool {
        let ls = &self.ls;
        if trial_barr > ls.reference_barr {
            let basval = if ls.reference_barr.abs() > 10.0 {
                ls.reference_barr.abs().log10()
            } else {
                1.0
            };
            if (trial_barr - ls.reference_barr).log10() > OBJ_MAX_INC + basval {
                return false;
            }
        }
        compare_le(
            trial_theta,
            (1.0 - GAMMA_THETA) * ls.reference_theta,
            ls.reference_theta,
        ) || compare_le(
            trial_barr - ls.reference_barr,
            -GAMMA_PHI * ls.reference_theta,
            ls.reference_barr,
        )
    }

    /// `CalculateAlphaMin` (the slope along IPOPT's stored direction).
    fn calculate_alpha_min(&self) -> f64 {
        let dx = self.delta.as_ref().map(|d| d.x.clone()).unwrap_or_default();
        let gbd = self.curr_grad_barr_t_delta(&dx);
        let theta = self.curr_theta();
        let mut alpha_min = GAMMA_THETA;
        if gbd < 0.0 {
            alpha_min = GAMMA_THETA.min(GAMMA_PHI * theta / (-gbd));
            if theta <= self.ls.theta_min {
                alpha_min = alpha_min.min(DELTA * theta.powf(S_THETA) / (-gbd).powf(S_PHI));
            }
        }
        ALPHA_MIN_FRAC * alpha_min
    }

    /// `UpdateForNextIteration`: augment the filter unless the step was
    /// an f-type step with Armijo decrease.
    fn update_for_next_iteration(&mut self, alpha_test: f64) -> Result<char, Unsupported> {
        if !self.is_ftype(alpha_test) || !self.armijo_holds(alpha_test)? {
            let phi = self.ls.reference_barr - GAMMA_PHI * self.ls.reference_theta;
            let theta = (1.0 - GAMMA_THETA) * self.ls.reference_theta;
            self.ls.filter.add(phi, theta);
            Ok('h')
        } else {
            Ok('f')
        }
    }

    /// `TrySecondOrderCorrection`.
    fn try_second_order_correction(
        &mut self,
        alpha_test: f64,
        alpha_primal: &mut f64,
        actual_delta: &mut Kvec,
    ) -> Result<bool, Unsupported> {
        let mut accept = false;
        let mut count = 0;
        let mut theta_soc_old = 0.0;
        let mut theta_trial = self.trial_c.lp_norm(1);
        let mut alpha_soc = *alpha_primal;
        let mut c_soc = self.curr_ev.c.clone();
        while count < MAX_SOC && !accept && (count == 0 || theta_trial <= KAPPA_SOC * theta_soc_old)
        {
            theta_soc_old = theta_trial;
            c_soc = &self.trial_c + alpha_soc * &c_soc;
            let mut rhs = self.barrier_rhs();
            rhs.y = c_soc.clone();
            let delta_soc = self.pd_solve(-1.0, &rhs, true, None)?;
            alpha_soc = self.primal_frac_to_bound(self.tau, &delta_soc.x);
            self.set_trial_primal(alpha_soc, &delta_soc.x)?;
            accept = self.check_acceptability(alpha_test)?;
            if accept {
                *alpha_primal = alpha_soc;
                *actual_delta = delta_soc;
            } else {
                count += 1;
                theta_trial = self.trial_c.lp_norm(1);
            }
        }
        Ok(accept)
    }

    /// `DetectTinyStep`: every `|dx_i| / (1 + |x_i|)` below `10 eps`.
    fn detect_tiny_step(&self, delta: &Kvec) -> bool {
        delta
            .x
            .iter()
            .zip(self.curr.x.iter())
            .all(|(d, x)| (d / (x.abs() + 1.0)).abs() <= TINY_STEP_TOL)
    }

    /// `StartWatchDog`.
    fn start_watchdog(&mut self) {
        self.ls.in_watchdog = true;
        self.ls.watchdog_iterate = Some((self.curr.clone(), self.curr_ev.clone()));
        self.ls.watchdog_delta = self.delta.clone();
        self.ls.watchdog_trial_iter = 0;
        let dx = self.delta.as_ref().map(|d| d.x.clone()).unwrap_or_default();
        self.ls.watchdog_alpha_primal_test = self.primal_frac_to_bound(self.tau, &dx);
        self.ls.watchdog_theta = self.curr_theta();
        self.ls.watchdog_barr = self.curr_barrier_obj();
        self.ls.watchdog_gbd = self.curr_grad_barr_t_delta(&dx);
    }

    /// `StopWatchDog`: back to the iterate and direction the watchdog
    /// started from.
    fn stop_watchdog(&mut self, actual_delta: &mut Kvec) -> Result<(), Unsupported> {
        self.info.string.push('w');
        self.ls.in_watchdog = false;
        let (it, ev) = self
            .ls
            .watchdog_iterate
            .take()
            .ok_or_else(|| Unsupported("watchdog without a stored iterate".into()))?;
        self.curr = it;
        self.curr_ev = ev;
        self.trial = self.curr.clone();
        self.version += 1;
        self.have_deltas = false;
        *actual_delta = self
            .ls
            .watchdog_delta
            .take()
            .ok_or_else(|| Unsupported("watchdog without a stored direction".into()))?;
        self.ls.watchdog_shortened_iter = 0;
        self.ls.reference_theta = self.ls.watchdog_theta;
        self.ls.reference_barr = self.ls.watchdog_barr;
        self.ls.reference_gbd = self.ls.watchdog_gbd;
        Ok(())
    }
}
