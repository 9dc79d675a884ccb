//! The central-path point of the log-barrier problem at a fixed barrier
//! parameter `mu`: where an interior-point optimizer such as IPOPT stops
//! when its tolerance leaves complementarity at about `mu`, instead of the
//! exact optimum.
//!
//! ```text
//! minimize  sum_i w_i |a_i|^p + sum_k c_k s_k
//!           - mu sum log(x - lower) - mu sum log(upper - x) - mu sum log(h - G x)
//! subject to A x = b
//! ```
//! The barrier problem is strictly convex on the activations and its
//! equality set does not depend on how the rows are scaled, so the point
//! is the same whether the rows are written in torque space (ours) or in
//! acceleration space (OpenSim's `StaticOptimizationTarget`).
//!
//! What OpenSim's optimizer does. `StaticOptimization::record`
//! (`OpenSim/Analyses/StaticOptimization.cpp`) builds a new Simbody
//! `Optimizer(InteriorPoint)` every frame, which sets IPOPT's `tol`,
//! `dual_inf_tol`, `compl_inf_tol` and their `acceptable_*` twins to
//! `optimizer_convergence_criterion`, `constr_viol_tol` to 1e-4,
//! `mu_strategy adaptive`, `hessian_approximation limited-memory` (history
//! 500), `obj_scaling_factor 1`, `nlp_scaling_max_gradient 1`
//! (`SimTKmath/Optimizers/src/InteriorPointOptimizer.cpp`), from a zero
//! guess (`warm_start` only acts on a second `optimize` of one optimizer,
//! so never). The cost's gradient at the pushed-in start is below 1, so
//! the objective is not scaled; only the acceleration-space rows are,
//! which moves no barrier point. IPOPT stops at the first iterate whose
//! scaled error is below `tol` with the unscaled dual infeasibility, the
//! constraint violation and every complementarity product
//! `(a - lower) z` below their tolerances
//! (`IpOptErrorConvCheck.cpp`); its adaptive barrier parameter never goes
//! below `mu_min = min(tol, compl_inf_tol) / (barrier_tol_factor + 1)`,
//! `tol / 11` (`IpAdaptiveMuUpdate.cpp`).
//!
//! What that leaves, measured on OpenSim 4.6's result for the gait2392
//! tutorial: in every frame the median product `(a - lower) z*` of its
//! lower-bound activations (`z*` the exact optimum's multipliers) is
//! 9.09e-6 = 1e-4 / 11 to three digits, so IPOPT does reach `mu_min` and
//! the firmly bound activations sit on the central path there. The weakly
//! bound ones (`z*` from 1e-3 to 3e-2) stop short of it, at products from
//! 0.2 to 6 times `mu_min` depending on the iteration history (the test
//! bounds each product by `tol` only); they carry the largest
//! differences, and no single barrier point reproduces them. The reported
//! point is therefore a measured compromise, [`IPOPT_MU_PER_TOLERANCE`].
//!
//! Solved by the infeasible-start Newton method (Boyd and Vandenberghe,
//! section 10.3) on the dense KKT system: backtracking on the residual
//! norm, steps kept strictly inside the bounds. Dense is deliberate: this
//! is an opt-in reproduction mode and the models it is for have tens of
//! variables; everything is sized once per problem.

// Index loops mirror the algebra (several arrays share an index).

use crate::error::SoError;
use crate::problem::{FrameData, Problem, Solution, SolverStatus, VarKind};

/// Barrier parameter per unit of IPOPT tolerance of `--match-ipopt`
/// (`mu = 0.25 * tol`).
///
/// Measured, not derived (see the module docs): against OpenSim 4.6 run on
/// the same setups (per-column RMS, worst column; tol 1e-4), `msk-so
/// --setup <setup> --match-ipopt` gives activations 0.97e-3 / forces
/// 0.47 N on gait2392 (exact optimum 2.24e-3 / 1.02 N), 1.14e-3 / 2.72 N
/// on gait10dof_spring (2.44e-3 / 5.29 N), 0.84e-3 / 0.28 N on arm26 with
/// `min_control` 0.01 (1.63e-3 / 0.53 N; OpenSim 4.6 refuses the original
/// minimum activation 0), and the hip_r reaction OpenSim's JointReaction
/// computes from these forces on gait2392 is 0.94 N RMS from the one it
/// computes from OpenSim's (exact optimum 1.98 N). The factor is the one
/// whose worst figure, relative to the best any factor reaches, is
/// smallest (within 1.33 times the best on each of these seven): the
/// derived `1 / 11` leaves the weak activations low (1.53e-3, 4.12 N on
/// gait10dof), 0.4 lifts every bound activation too far for the hip
/// (1.91 N).
pub const IPOPT_MU_PER_TOLERANCE: f64 = 0.25;

/// Settings of the barrier solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarrierSettings {
    /// Barrier parameter.
    pub mu: f64,
    /// Newton iterations allowed.
    pub max_iterations: u32,
    /// Stop when the residual (relative to its scale) is below this.
    pub tolerance: f64,
}

impl BarrierSettings {
    /// Settings for barrier parameter `mu`.
    pub fn new(mu: f64) -> Self {
        Self {
            mu,
            max_iterations: 100,
            tolerance: 1e-11,
        }
    }
}

/// Dense Newton solver of the barrier problem for one problem pattern.
pub struct BarrierSolver {
    problem: Problem,
    settings: BarrierSettings,
    /// Dense equality matrix (rows x n), row-major.
    a: Vec<f64>,
    /// Dense inequality matrix (ineq rows x n), row-major.
    g: Vec<f64>,
    kkt: Vec<f64>,
    pivots: Vec<usize>,
    rhs: Vec<f64>,
    x: Vec<f64>,
    trial: Vec<f64>,
    nu: Vec<f64>,
    nu_trial: Vec<f64>,
    grad: Vec<f64>,
    hess: Vec<f64>,
    gx: Vec<f64>,
}

impl BarrierSolver {
    /// Prepare for `problem` (exponent p >= 2, so the cost's Hessian is
    /// finite everywhere).
    pub fn new(problem: &Problem, settings: BarrierSettings) -> Result<Self, SoError> {
        if problem.exponent < 2.0 {
            return Err(SoError::Problem(format!(
                "the barrier (IPOPT stopping point) mode needs an exponent >= 2, not {}",
                problem.exponent
            )));
        }
        if !(settings.mu > 0.0 && settings.mu.is_finite()) {
            return Err(SoError::Problem(format!(
                "barrier parameter {} must be positive",
                settings.mu
            )));
        }
        let n = problem.n();
        let m = problem.eq_rows.len();
        let k = problem.ineq_rows.len();
        let dim = n + m;
        Ok(Self {
            problem: problem.clone(),
            settings,
            a: vec![0.0; m * n],
            g: vec![0.0; k * n],
            kkt: vec![0.0; dim * dim],
            pivots: vec![0; dim],
            rhs: vec![0.0; dim],
            x: vec![0.0; n],
            trial: vec![0.0; n],
            nu: vec![0.0; m],
            nu_trial: vec![0.0; m],
            grad: vec![0.0; n],
            hess: vec![0.0; n],
            gx: vec![0.0; k],
        })
    }

    /// The barrier point of `frame`, started from `start` (typically the
    /// exact optimum; pushed inside the bounds first). Writes `out` with
    /// the multipliers the barrier implies (`z = mu / slack`).
    pub fn solve(
        &mut self,
        frame: &FrameData,
        start: &[f64],
        out: &mut Solution,
    ) -> Result<(), SoError> {
        let n = self.problem.n();
        let m = self.problem.eq_rows.len();
        self.densify(frame);
        let mu = self.settings.mu;
        for j in 0..n {
            let v = &self.problem.vars[j];
            let mut x = start[j];
            let width = v.upper - v.lower;
            // A bound that is active at the optimum sits at about mu / z on
            // the central path; without z, a small multiple of mu is a
            // start that Newton corrects in a few steps.
            let push = (10.0 * mu).min(0.25 * width);
            if v.lower.is_finite() {
                x = x.max(v.lower + push);
            }
            if v.upper.is_finite() {
                x = x.min(v.upper - push);
            }
            self.x[j] = x;
        }
        self.nu.fill(0.0);
        let b_scale = frame.b.iter().fold(1.0f64, |a, b| a.max(b.abs()));
        let mut iterations = 0;
        let mut status = SolverStatus::MaxIterations;
        let mut norm = self.residual_norm(frame, false);
        while iterations < self.settings.max_iterations {
            if norm <= self.settings.tolerance * b_scale {
                status = SolverStatus::Solved;
                break;
            }
            iterations += 1;
            self.assemble(frame);
            if !lu_solve(&mut self.kkt, &mut self.pivots, &mut self.rhs, n + m) {
                status = SolverStatus::Failed;
                break;
            }
            // Largest step that keeps every slack positive, then backtrack
            // on the residual norm.
            let mut t = 0.99 * self.max_step();
            let mut accepted = false;
            while t > 1e-12 {
                for j in 0..n {
                    self.trial[j] = self.x[j] + t * self.rhs[j];
                }
                for r in 0..m {
                    self.nu_trial[r] = self.nu[r] + t * (self.rhs[n + r] - self.nu[r]);
                }
                let trial_norm = self.residual_norm(frame, true);
                if trial_norm.is_finite() && trial_norm <= (1.0 - 0.01 * t) * norm {
                    std::mem::swap(&mut self.x, &mut self.trial);
                    std::mem::swap(&mut self.nu, &mut self.nu_trial);
                    norm = trial_norm;
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            if !accepted {
                status = if norm <= 1e-7 * b_scale {
                    SolverStatus::Solved
                } else {
                    SolverStatus::Failed
                };
                break;
            }
        }
        self.write(frame, out);
        out.status = status;
        out.iterations = iterations;
        Ok(())
    }

    fn densify(&mut self, frame: &FrameData) {
        let n = self.problem.n();
        self.a.fill(0.0);
        self.g.fill(0.0);
        for j in 0..n {
            for (r, e) in self.problem.eq.column(j) {
                self.a[r * n + j] = frame.eq[e];
            }
            for (r, e) in self.problem.ineq.column(j) {
                self.g[r * n + j] = frame.ineq[e];
            }
        }
    }

    /// Gradient and diagonal Hessian of the barrier objective at `x` into
    /// `grad`/`hess` (Hessian of the inequality barrier handled apart);
    /// `false` if `x` is not strictly inside.
    fn derivatives(&mut self, x_is_trial: bool, frame: &FrameData) -> bool {
        let n = self.problem.n();
        let k = self.problem.ineq_rows.len();
        let mu = self.settings.mu;
        let p = self.problem.exponent;
        let x = if x_is_trial { &self.trial } else { &self.x };
        for j in 0..n {
            let v = &self.problem.vars[j];
            let xj = x[j];
            let (mut g, mut h) = match v.kind {
                VarKind::Activation => (
                    v.cost * p * xj.abs().powf(p - 1.0) * xj.signum(),
                    v.cost * p * (p - 1.0) * xj.abs().powf(p - 2.0),
                ),
                VarKind::Slack => (v.cost, 0.0),
                VarKind::Free => (0.0, 0.0),
            };
            if v.lower.is_finite() {
                let s = xj - v.lower;
                if s <= 0.0 {
                    return false;
                }
                g -= mu / s;
                h += mu / (s * s);
            }
            if v.upper.is_finite() {
                let s = v.upper - xj;
                if s <= 0.0 {
                    return false;
                }
                g += mu / s;
                h += mu / (s * s);
            }
            self.grad[j] = g;
            self.hess[j] = h;
        }
        for r in 0..k {
            let row = &self.g[r * n..(r + 1) * n];
            let s = frame.h[r] - row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
            if s <= 0.0 {
                return false;
            }
            self.gx[r] = s;
            for j in 0..n {
                self.grad[j] += mu * row[j] / s;
            }
        }
        true
    }

    /// Max norm of the KKT residual `(grad + A' nu, A x - b)` at the
    /// current (or trial) point; infinite outside the bounds.
    fn residual_norm(&mut self, frame: &FrameData, trial: bool) -> f64 {
        if !self.derivatives(trial, frame) {
            return f64::INFINITY;
        }
        let n = self.problem.n();
        let m = self.problem.eq_rows.len();
        let (x, nu) = if trial {
            (&self.trial, &self.nu_trial)
        } else {
            (&self.x, &self.nu)
        };
        let mut worst: f64 = 0.0;
        for j in 0..n {
            let mut r = self.grad[j];
            for i in 0..m {
                r += self.a[i * n + j] * nu[i];
            }
            worst = worst.max(r.abs());
        }
        for i in 0..m {
            let row = &self.a[i * n..(i + 1) * n];
            let ax: f64 = row.iter().zip(x).map(|(a, b)| a * b).sum();
            worst = worst.max((ax - frame.b[i]).abs());
        }
        worst
    }

    /// `[H A'; A 0] [dx; nu+] = [-grad; b - A x]` at the current point
    /// (derivatives already evaluated there by `residual_norm`).
    fn assemble(&mut self, frame: &FrameData) {
        let n = self.problem.n();
        let m = self.problem.eq_rows.len();
        let k = self.problem.ineq_rows.len();
        let dim = n + m;
        let mu = self.settings.mu;
        self.kkt.fill(0.0);
        for j in 0..n {
            // A tiny regularisation keeps free variables' columns
            // invertible; it changes the direction, not the fixed point.
            self.kkt[j * dim + j] = self.hess[j] + 1e-12;
            self.rhs[j] = -self.grad[j];
        }
        for r in 0..k {
            let row = &self.g[r * n..(r + 1) * n];
            let w = mu / (self.gx[r] * self.gx[r]);
            for i in 0..n {
                if row[i] == 0.0 {
                    continue;
                }
                for j in 0..n {
                    self.kkt[i * dim + j] += w * row[i] * row[j];
                }
            }
        }
        for i in 0..m {
            let row = &self.a[i * n..(i + 1) * n];
            let mut ax = 0.0;
            for j in 0..n {
                self.kkt[(n + i) * dim + j] = row[j];
                self.kkt[j * dim + n + i] = row[j];
                ax += row[j] * self.x[j];
            }
            self.rhs[n + i] = frame.b[i] - ax;
        }
    }

    /// Largest step along `rhs[..n]` keeping every slack positive (capped
    /// at 1).
    fn max_step(&self) -> f64 {
        let n = self.problem.n();
        let mut t: f64 = 1.0;
        for j in 0..n {
            let v = &self.problem.vars[j];
            let d = self.rhs[j];
            if d < 0.0 && v.lower.is_finite() {
                t = t.min((self.x[j] - v.lower) / -d);
            }
            if d > 0.0 && v.upper.is_finite() {
                t = t.min((v.upper - self.x[j]) / d);
            }
        }
        for r in 0..self.problem.ineq_rows.len() {
            let row = &self.g[r * n..(r + 1) * n];
            let gd: f64 = row.iter().zip(&self.rhs[..n]).map(|(a, b)| a * b).sum();
            if gd > 0.0 {
                t = t.min(self.gx[r] / gd);
            }
        }
        t
    }

    fn write(&self, frame: &FrameData, out: &mut Solution) {
        let mu = self.settings.mu;
        let n = self.problem.n();
        out.x.copy_from_slice(&self.x);
        for (y, nu) in out.y.iter_mut().zip(&self.nu) {
            // Our sign convention: D x + q - A'y + ... = 0.
            *y = -nu;
        }
        for j in 0..n {
            let v = &self.problem.vars[j];
            out.z_lower[j] = if v.lower.is_finite() {
                mu / (self.x[j] - v.lower)
            } else {
                0.0
            };
            out.z_upper[j] = if v.upper.is_finite() {
                mu / (v.upper - self.x[j])
            } else {
                0.0
            };
        }
        for r in 0..self.problem.ineq_rows.len() {
            let row = &self.g[r * n..(r + 1) * n];
            let s = frame.h[r] - row.iter().zip(&self.x).map(|(a, b)| a * b).sum::<f64>();
            out.v[r] = mu / s;
        }
    }
}

/// Solve `a x = rhs` in place (LU with partial pivoting, `a` row-major
/// `dim x dim`, destroyed); `false` if singular.
fn lu_solve(a: &mut [f64], piv: &mut [usize], rhs: &mut [f64], dim: usize) -> bool {
    for k in 0..dim {
        let mut p = k;
        let mut best = a[k * dim + k].abs();
        for i in k + 1..dim {
            let v = a[i * dim + k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        piv[k] = p;
        if p != k {
            for j in 0..dim {
                a.swap(k * dim + j, p * dim + j);
            }
            rhs.swap(k, p);
        }
        let pivot = a[k * dim + k];
        for i in k + 1..dim {
            let f = a[i * dim + k] / pivot;
            if f == 0.0 {
                continue;
            }
            a[i * dim + k] = f;
            for j in k + 1..dim {
                a[i * dim + j] -= f * a[k * dim + j];
            }
            rhs[i] -= f * rhs[k];
        }
    }
    for i in (0..dim).rev() {
        let mut s = rhs[i];
        for j in i + 1..dim {
            s -= a[i * dim + j] * rhs[j];
        }
        rhs[i] = s / a[i * dim + i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::ProblemBuilder;

    /// One activation in [0, 1] whose row a free variable balances: the
    /// point minimizes a^2 - mu log a - mu log(1 - a), so it is stationary
    /// there, and z_lower a = mu.
    #[test]
    fn analytic_one_variable() {
        let mut b = ProblemBuilder::new(2.0);
        let r = b.add_eq_row("row");
        let a = b.add_activation("a", [0.0, 1.0]);
        let s = b.add_free("s");
        let e1 = b.eq_entry(r, a);
        let e2 = b.eq_entry(r, s);
        let p = b.build().unwrap();
        let mut f = p.frame();
        f.set_eq(e1, 1.0);
        f.set_eq(e2, 1.0);
        let mu = 1e-3;
        let mut solver = BarrierSolver::new(&p, BarrierSettings::new(mu)).unwrap();
        let mut out = Solution::new(&p);
        solver.solve(&f, &[0.0, 0.0], &mut out).unwrap();
        assert_eq!(out.status, SolverStatus::Solved);
        // a^2 - mu log a - mu log(1 - a): 2a - mu/a + mu/(1-a) = 0.
        let x = out.x[0];
        let g = 2.0 * x - mu / x + mu / (1.0 - x);
        assert!(g.abs() < 1e-9, "stationarity {g} at {x}");
        assert!((out.x[0] + out.x[1]).abs() < 1e-12);
        assert!((out.z_lower[0] * x - mu).abs() < 1e-15);
    }

    /// Two activations sharing one row: the barrier point tends to the
    /// exact optimum as mu goes to zero, and its activation at the bound
    /// sits at about mu / z.
    #[test]
    fn tends_to_the_optimum() {
        let mut b = ProblemBuilder::new(2.0);
        let r = b.add_eq_row("row");
        let x0 = b.add_activation("a", [0.01, 1.0]);
        let x1 = b.add_activation("b", [0.01, 1.0]);
        let e0 = b.eq_entry(r, x0);
        let e1 = b.eq_entry(r, x1);
        let p = b.build().unwrap();
        let mut f = p.frame();
        // 100 a - 50 b = 30: exact optimum a = 0.305, b = 0.01 (bound);
        // the bound's multiplier z = 2 b + 50 y with 100 y = 2 a.
        f.set_eq(e0, 100.0);
        f.set_eq(e1, -50.0);
        f.b[0] = 30.0;
        let exact_a = (30.0 + 50.0 * 0.01) / 100.0;
        let z = 2.0 * 0.01 + 50.0 * (2.0 * exact_a / 100.0);
        let mut out = Solution::new(&p);
        let mut previous = f64::INFINITY;
        for mu in [1e-3, 1e-5, 1e-7] {
            let mut s = BarrierSolver::new(&p, BarrierSettings::new(mu)).unwrap();
            s.solve(&f, &[0.3, 0.01], &mut out).unwrap();
            assert_eq!(out.status, SolverStatus::Solved);
            let gap = out.x[1] - 0.01;
            assert!(
                (gap * z / mu - 1.0).abs() < 0.05,
                "mu {mu}: slack {gap} vs mu/z {}",
                mu / z
            );
            assert!((out.x[0] - exact_a).abs() < previous);
            previous = (out.x[0] - exact_a).abs();
            assert!((100.0 * out.x[0] - 50.0 * out.x[1] - 30.0).abs() < 1e-9);
        }
    }
}
