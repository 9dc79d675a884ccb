//! The interior-point optimizer Simbody's Assembler uses for assemblies
//! with constraint errors: the IPOPT bundled in SimTKmath
//! (`simbody:SimTKmath/Optimizers/src/IpOpt/`, IPOPT 3.2-era code with a
//! dense LAPACK linear solver), replayed step for step so that the point
//! where it stops is the point OpenSim's MarkerPlacer stops at.
//!
//! The problem is `min f(x)` subject to `c(x) = 0` and `x_L <= x <= x_U`
//! on some variables (equality constraints only, as the Assembler poses
//! it). What is replayed, with the options `InteriorPointOptimizer.cpp`
//! sets (`tol`, `dual_inf_tol`, `compl_inf_tol` and their acceptable
//! twins = the accuracy, `constr_viol_tol` = accuracy / 10, adaptive mu,
//! limited-memory Hessian with history 50, 3000 iterations) and IPOPT's
//! defaults for the rest:
//!
//! - the bounds relaxed by `1e-8 max(1, |b|)`, the start pushed inside
//!   them (`bound_push`, `bound_frac` 0.01), bound multipliers 1 and
//!   least-square equality multipliers (`DefaultIterateInitializer`);
//! - the limited-memory BFGS approximation of the Lagrangian's Hessian
//!   with `B_0 = s'y / s's` and the skipping and reset rules
//!   ([`hessian`], `LimMemQuasiNewtonUpdater`);
//! - the primal-dual system with iterative refinement and the inertia
//!   correction of `PDPerturbationHandler` ([`kkt`]);
//! - the adaptive barrier update with the quality-function oracle and the
//!   switch to the monotone mode on the objective-constraint filter
//!   ([`mu`], `AdaptiveMuUpdate`, `QualityFunctionMuOracle`);
//! - the filter line search with second-order corrections, the watchdog
//!   and the tiny-step test ([`line_search`]), the correction of bound
//!   multipliers (`kappa_sigma`) and the least-square recomputation of the
//!   equality multipliers on feasible points (`recalc_y`, on by default
//!   with a limited-memory Hessian in this version);
//! - the optimality-error stopping test and the projection of the result
//!   into the original bounds.
//!
//! Paths this replica does not take return [`Unsupported`] rather than a
//! guess: the restoration phase (and the soft restoration phase), NLP
//! scaling (a gradient or Jacobian row above 100 at the start), one-sided
//! bounds (they bring IPOPT's linear damping terms), slacks that fall to
//! machine precision, and evaluation errors. The linear algebra is dense
//! (nalgebra), so results agree with IPOPT's to rounding, not bit for bit.

mod hessian;
mod kkt;
mod line_search;
mod log;
mod mu;
mod quantities;

use nalgebra::{DMatrix, DVector};

use hessian::LimMem;
use kkt::{Kkt, Kvec};
use line_search::LineSearch;
pub(crate) use log::c_exp;
pub use log::IterLog;
use mu::MuUpdate;

/// The problem's functions. `x` has one entry per variable; the
/// Jacobian is `m x n`, dense.
pub trait Nlp {
    /// Objective value.
    fn eval_f(&mut self, x: &[f64]) -> f64;
    /// Objective gradient into `g`.
    fn eval_grad_f(&mut self, x: &[f64], g: &mut [f64]);
    /// Constraint values into `c` (all equalities `c(x) = 0`).
    fn eval_c(&mut self, x: &[f64], c: &mut [f64]);
    /// Constraint Jacobian into `jac`.
    fn eval_jac_c(&mut self, x: &[f64], jac: &mut DMatrix<f64>);
}

/// The options Simbody's `InteriorPointOptimizer` sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// `tol` (also `acceptable_tol`).
    pub tol: f64,
    /// `dual_inf_tol` (also the acceptable one).
    pub dual_inf_tol: f64,
    /// `constr_viol_tol` (also the acceptable one).
    pub constr_viol_tol: f64,
    /// `compl_inf_tol` (also the acceptable one).
    pub compl_inf_tol: f64,
    /// `max_iter`.
    pub max_iter: usize,
    /// `limited_memory_max_history`.
    pub history: usize,
}

impl Options {
    /// What the Assembler asks for at `accuracy`: convergence tolerance
    /// `accuracy`, constraint tolerance `accuracy / 10`
    /// (`Assembler::assemble`, `InteriorPointOptimizer::optimize`).
    pub fn assembler(accuracy: f64) -> Self {
        Self {
            tol: accuracy,
            dual_inf_tol: accuracy,
            constr_viol_tol: accuracy / 10.0,
            compl_inf_tol: accuracy,
            max_iter: 3000,
            history: 50,
        }
    }
}

/// How the optimization ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The optimality error fell below the tolerances.
    Converged,
    /// Fifteen successive acceptable iterates.
    Acceptable,
    /// `max_iter` reached.
    MaxIterations,
    /// The step fell to machine precision at the smallest barrier.
    TinyStep,
    /// `|x|` above `1e20`.
    Diverging,
}

/// A path of IPOPT this replica does not reproduce.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct Unsupported(pub String);

/// The result of [`solve`].
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Final point, projected into the original bounds.
    pub x: Vec<f64>,
    /// How it ended.
    pub status: Status,
    /// Iterations taken.
    pub iterations: usize,
    /// Objective at the final iterate.
    pub objective: f64,
    /// The iteration summary, one line per iteration.
    pub log: Vec<IterLog>,
}

/// Primal-dual iterate: x, equality multipliers, bound multipliers.
#[derive(Debug, Clone)]
pub(crate) struct Iterate {
    pub x: DVector<f64>,
    pub y: DVector<f64>,
    pub zl: DVector<f64>,
    pub zu: DVector<f64>,
}

/// Function values at an iterate's x.
#[derive(Debug, Clone)]
pub(crate) struct Evals {
    pub f: f64,
    pub grad: DVector<f64>,
    pub c: DVector<f64>,
    pub jac: DMatrix<f64>,
}

/// What the iteration summary reports about the step just taken.
#[derive(Debug, Clone, Default)]
pub(crate) struct Info {
    pub regu_x: f64,
    pub alpha_primal: f64,
    pub alpha_dual: f64,
    pub alpha_char: char,
    pub ls_count: usize,
    pub string: String,
}

/// Default `bound_relax_factor`.
const BOUND_RELAX_FACTOR: f64 = 1e-8;
/// Default `bound_push` and `bound_frac`.
const BOUND_PUSH: f64 = 0.01;
const BOUND_FRAC: f64 = 0.01;
/// Default `constr_mult_init_max`.
const CONSTR_MULT_INIT_MAX: f64 = 1e3;
/// Default `kappa_sigma`.
const KAPPA_SIGMA: f64 = 1e10;
/// Default `recalc_y_feas_tol`.
const RECALC_Y_FEAS_TOL: f64 = 1e-6;
/// Default `s_max` (optimality-error scaling).
const S_MAX: f64 = 100.0;
/// Default `acceptable_iter`.
const ACCEPTABLE_ITER: usize = 15;
/// Default `diverging_iterates_tol`.
const DIVERGING_TOL: f64 = 1e20;
/// Default `nlp_scaling_max_gradient`.
const SCALING_MAX_GRADIENT: f64 = 100.0;

/// The optimizer's state.
pub(crate) struct Solver<'a, P: Nlp> {
    pub nlp: &'a mut P,
    pub opts: Options,
    pub n: usize,
    pub m: usize,
    /// Variables with bounds (both finite), and their relaxed bounds.
    pub bidx: Vec<usize>,
    pub xl: DVector<f64>,
    pub xu: DVector<f64>,
    xl_orig: DVector<f64>,
    xu_orig: DVector<f64>,
    pub curr: Iterate,
    pub curr_ev: Evals,
    pub trial: Iterate,
    /// Objective and constraints at `trial.x`.
    pub trial_f: f64,
    pub trial_c: DVector<f64>,
    pub mu: f64,
    pub tau: f64,
    pub free_mu_mode: bool,
    pub tiny_step_flag: bool,
    pub iter: usize,
    /// Bumped whenever the current iterate changes (the primal-dual
    /// matrix depends on it).
    pub version: u64,
    pub delta: Option<Kvec>,
    pub have_deltas: bool,
    pub info: Info,
    pub hess: LimMem,
    pub kkt: Kkt,
    pub mu_update: MuUpdate,
    pub ls: LineSearch,
    acceptable_counter: usize,
    pub(crate) log: Vec<IterLog>,
}

/// Minimize with Simbody's IPOPT from `x0` with bounds `lower`/`upper`
/// (infinite: none; a bounded variable must have both), `m` equality
/// constraints.
pub fn solve<P: Nlp>(
    nlp: &mut P,
    x0: &[f64],
    lower: &[f64],
    upper: &[f64],
    m: usize,
    opts: &Options,
) -> Result<Outcome, Unsupported> {
    let mut s = Solver::new(nlp, x0, lower, upper, m, opts)?;
    s.initialize()?;
    let mut status = s.check_convergence();
    while status.is_none() {
        s.hess.update(&s.curr, &s.curr_ev, &mut s.info.string);
        s.output_iteration();
        s.info = Info::default();
        if !s.update_barrier_parameter()? {
            status = Some(Status::TinyStep);
            break;
        }
        s.compute_search_direction()?;
        s.find_acceptable_trial_point()?;
        s.accept_trial_point()?;
        s.iter += 1;
        status = s.check_convergence();
    }
    let status = status.unwrap_or(Status::MaxIterations);
    // The tiny-step exception leaves without the final summary line.
    if status != Status::TinyStep {
        s.output_iteration();
    }
    let mut x = s.curr.x.clone();
    // `honor_original_bounds`: the result lies in the user's bounds.
    for (k, &i) in s.bidx.iter().enumerate() {
        x[i] = x[i].max(s.xl_orig[k]).min(s.xu_orig[k]);
    }
    Ok(Outcome {
        x: x.as_slice().to_vec(),
        status,
        iterations: s.iter,
        objective: s.curr_ev.f,
        log: s.log,
    })
}

impl<'a, P: Nlp> Solver<'a, P> {
    fn new(
        nlp: &'a mut P,
        x0: &[f64],
        lower: &[f64],
        upper: &[f64],
        m: usize,
        opts: &Options,
    ) -> Result<Self, Unsupported> {
        let n = x0.len();
        let mut bidx = Vec::new();
        for i in 0..n {
            match (lower[i].is_finite(), upper[i].is_finite()) {
                (true, true) => bidx.push(i),
                (false, false) => {}
                _ => {
                    return Err(Unsupported(format!(
                        "variable {i} has one bound; IPOPT's damping of one-sided bounds is not replayed"
                    )))
                }
            }
        }
        let relax = |b: f64, sign: f64| b + sign * BOUND_RELAX_FACTOR * b.abs().max(1.0);
        let xl_orig = DVector::from_iterator(bidx.len(), bidx.iter().map(|&i| lower[i]));
        let xu_orig = DVector::from_iterator(bidx.len(), bidx.iter().map(|&i| upper[i]));
        let xl = xl_orig.map(|b| relax(b, -1.0));
        let xu = xu_orig.map(|b| relax(b, 1.0));
        let nb = bidx.len();
        let it = Iterate {
            x: DVector::from_column_slice(x0),
            y: DVector::zeros(m),
            zl: DVector::from_element(nb, 1.0),
            zu: DVector::from_element(nb, 1.0),
        };
        let ev = Evals {
            f: 0.0,
            grad: DVector::zeros(n),
            c: DVector::zeros(m),
            jac: DMatrix::zeros(m, n),
        };
        Ok(Self {
            nlp,
            opts: *opts,
            n,
            m,
            bidx,
            xl,
            xu,
            xl_orig,
            xu_orig,
            trial: it.clone(),
            curr: it,
            curr_ev: ev,
            trial_f: 0.0,
            trial_c: DVector::zeros(m),
            mu: 1.0,
            tau: 0.0,
            free_mu_mode: true,
            tiny_step_flag: false,
            iter: 0,
            version: 0,
            delta: None,
            have_deltas: false,
            info: Info::default(),
            hess: LimMem::new(n, opts.history),
            kkt: Kkt::new(n, m),
            mu_update: MuUpdate::new(opts),
            ls: LineSearch::new(),
            acceptable_counter: 0,
            log: Vec::new(),
        })
    }

    /// Evaluate everything at `x`, refusing non-finite values.
    fn evaluate(&mut self, x: &DVector<f64>) -> Result<Evals, Unsupported> {
        let f = self.nlp.eval_f(x.as_slice());
        let mut grad = DVector::zeros(self.n);
        self.nlp.eval_grad_f(x.as_slice(), grad.as_mut_slice());
        let mut c = DVector::zeros(self.m);
        self.nlp.eval_c(x.as_slice(), c.as_mut_slice());
        let mut jac = DMatrix::zeros(self.m, self.n);
        self.nlp.eval_jac_c(x.as_slice(), &mut jac);
        let finite = f.is_finite()
            && grad.iter().all(|v| v.is_finite())
            && c.iter().all(|v| v.is_finite())
            && jac.iter().all(|v| v.is_finite());
        if !finite {
            return Err(Unsupported(
                "a function evaluation is not finite (IPOPT's evaluation-error handling is not replayed)"
                    .into(),
            ));
        }
        Ok(Evals { f, grad, c, jac })
    }

    /// `DefaultIterateInitializer::SetInitialIterates` (with the gradient
    /// scaling check of `GradientScaling`).
    fn initialize(&mut self) -> Result<(), Unsupported> {
        let x0 = self.curr.x.clone();
        let ev0 = self.evaluate(&x0)?;
        if ev0.grad.amax() > SCALING_MAX_GRADIENT {
            return Err(Unsupported(
                "the objective gradient at the start exceeds 100, so IPOPT would scale the problem"
                    .into(),
            ));
        }
        for r in 0..self.m {
            if ev0.jac.row(r).amax() > SCALING_MAX_GRADIENT {
                return Err(Unsupported(format!(
                    "constraint row {r} has a derivative above 100, so IPOPT would scale it"
                )));
            }
        }
        // push_variables: the margin is min(bound_push max(|b|, 1),
        // bound_frac (x_U - x_L)), computed through reciprocals as IPOPT
        // does.
        let tiny = 100.0 * f64::MIN_POSITIVE;
        let mut x = x0.clone();
        let mut moved = false;
        for (k, &i) in self.bidx.iter().enumerate() {
            let (l, u) = (self.xl[k], self.xu[k]);
            let q = BOUND_FRAC * (u - l) - tiny;
            let p_l = 1.0 / (1.0 / (BOUND_PUSH * l).abs().max(BOUND_PUSH)).max(1.0 / q);
            let p_u = 1.0 / (1.0 / (BOUND_PUSH * u).abs().max(BOUND_PUSH)).max(1.0 / q) + tiny;
            let up = (l + p_l - x0[i]).max(0.0);
            let down = (x0[i] - u + p_u).max(0.0);
            if up > 0.0 || down > 0.0 {
                moved = true;
                x[i] = x0[i] + (up - down);
            }
        }
        let ev = if moved { self.evaluate(&x)? } else { ev0 };
        self.curr.x = x;
        self.curr_ev = ev;
        let nb = self.bidx.len();
        self.curr.zl = DVector::from_element(nb, 1.0);
        self.curr.zu = DVector::from_element(nb, 1.0);
        // least_square_mults
        if self.m == self.n {
            return Err(Unsupported(
                "square problem (as many constraints as variables)".into(),
            ));
        }
        if self.m > 0 {
            match self.least_square_multipliers() {
                Some(y) if y.amax() <= CONSTR_MULT_INIT_MAX => {
                    self.curr.y = y;
                    self.info.string.push('y');
                }
                _ => self.curr.y = DVector::zeros(self.m),
            }
        }
        self.trial = self.curr.clone();
        Ok(())
    }

    /// `LeastSquareMultipliers::CalculateMultipliers` at the current
    /// iterate: the `y` of `[I J'; J 0] [s; y] = [-(grad f - z_L + z_U); 0]`.
    pub(crate) fn least_square_multipliers(&mut self) -> Option<DVector<f64>> {
        let mut rhs = -self.curr_ev.grad.clone();
        for (k, &i) in self.bidx.iter().enumerate() {
            rhs[i] += self.curr.zl[k] - self.curr.zu[k];
        }
        kkt::least_squares_y(&self.curr_ev.jac, &rhs)
    }

    /// `OptimalityErrorConvergenceCheck::CheckConvergence`; `None`: go on.
    fn check_convergence(&mut self) -> Option<Status> {
        if self.iter >= self.opts.max_iter {
            return Some(Status::MaxIterations);
        }
        if self.is_acceptable_or_better(1.0) {
            return Some(Status::Converged);
        }
        if self.current_is_acceptable() {
            self.info.string.push('A');
            self.acceptable_counter += 1;
            if self.acceptable_counter >= ACCEPTABLE_ITER {
                return Some(Status::Acceptable);
            }
        } else {
            self.acceptable_counter = 0;
        }
        if self.curr.x.amax() > DIVERGING_TOL {
            return Some(Status::Diverging);
        }
        None
    }

    /// The optimality test with every tolerance multiplied by `factor`.
    fn is_acceptable_or_better(&self, factor: f64) -> bool {
        let o = &self.opts;
        self.curr_nlp_error() <= factor * o.tol
            && self.curr_dual_infeasibility_max() <= factor * o.dual_inf_tol
            && self.curr_ev.c.amax() <= factor * o.constr_viol_tol
            && self.curr_complementarity_max() <= factor * o.compl_inf_tol
    }

    /// `CurrentIsAcceptable` (Simbody sets the acceptable tolerances to
    /// the regular ones).
    pub(crate) fn current_is_acceptable(&self) -> bool {
        self.is_acceptable_or_better(1.0)
    }

    /// Which iterate the primal-dual matrix is built at.
    pub(crate) fn curr_version(&self) -> u64 {
        self.version
    }

    /// `IpoptAlgorithm::ComputeSearchDirection`.
    fn compute_search_direction(&mut self) -> Result<(), Unsupported> {
        let rhs = self.barrier_rhs();
        let start = if self.have_deltas {
            self.delta.as_ref().map(|d| d.scaled(-1.0))
        } else {
            None
        };
        let delta = self.pd_solve(-1.0, &rhs, false, start)?;
        self.delta = Some(delta);
        Ok(())
    }

    /// `IpoptAlgorithm::AcceptTrialPoint`.
    fn accept_trial_point(&mut self) -> Result<(), Unsupported> {
        if self.ls.skipped_line_search {
            return Ok(());
        }
        // kappa_sigma: keep z within [mu / (kappa s), kappa mu / s].
        let mu = if self.free_mu_mode {
            self.avrg_compl(&self.trial).min(1e3)
        } else {
            self.mu
        };
        let (sl, su) = self.slacks(&self.trial.x)?;
        let mut corrected = false;
        corrected |= correct_bound_multiplier(&mut self.trial.zl, &sl, mu);
        corrected |= correct_bound_multiplier(&mut self.trial.zu, &su, mu);
        if corrected {
            self.info.string.push('z');
        }
        let x_changed = self.trial.x != self.curr.x;
        self.curr = self.trial.clone();
        self.version += 1;
        if x_changed {
            let ev = self.evaluate(&self.curr.x.clone())?;
            self.curr_ev = ev;
        }
        self.have_deltas = false;
        // recalc_y (default with the limited-memory Hessian).
        if self.m > 0 && self.curr_ev.c.lp_norm(1) < RECALC_Y_FEAS_TOL {
            self.info.string.push_str("y ");
            if let Some(y) = self.least_square_multipliers() {
                self.curr.y = y;
                self.trial.y = self.curr.y.clone();
            }
        }
        Ok(())
    }
}

/// `IpoptAlgorithm::correct_bound_multiplier`: whether any was changed.
fn correct_bound_multiplier(z: &mut DVector<f64>, slack: &DVector<f64>, mu: f64) -> bool {
    if z.is_empty() {
        return false;
    }
    let compl = z.component_mul(slack);
    if compl.max() <= KAPPA_SIGMA * mu && compl.min() >= mu / KAPPA_SIGMA {
        return false;
    }
    let mut changed = false;
    for (zi, &si) in z.iter_mut().zip(slack.iter()) {
        let hi = KAPPA_SIGMA * mu / si;
        let lo = mu / KAPPA_SIGMA / si;
        if *zi > hi {
            *zi = hi;
            changed = true;
        }
        if *zi < lo {
            *zi = lo;
            changed = true;
        }
    }
    changed
}

#[cfg(test)]
mod tests;
