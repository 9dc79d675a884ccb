//! A primal-dual interior-point solver for static optimization's shape:
//! diagonal Hessian, box bounds, few general rows (Mehrotra
//! predictor-corrector).
//!
//! The diagonal Hessian and the bound multipliers are eliminated
//! analytically, so each iteration factors one SPD matrix of size
//! `m = m_eq + m_ineq` (the normal matrix `C H^-1 C' + diag(0, W/V)`,
//! `C = [A; G]`), accumulated from the sparse columns in
//! `O(sum nnz_col^2)` and factored inside its envelope after an ordering
//! chosen once per pattern ([`crate::envelope`]); the assembly and the
//! factor are shared with the dual active-set solver (`normal.rs`). Free variables (zero cost, no bounds: constraint
//! forces) have `H = 0` and cannot be eliminated; they are kept as a small
//! saddle-point block and solved by a Schur complement after augmenting
//! the normal matrix with `gamma C_f C_f'` (exact: it adds `gamma C_f` times
//! the free variables' own equation). Bounds stay strictly satisfied from
//! the start; equality and inequality rows are reached by Newton (their
//! residuals shrink by `1 - alpha` each step).
//!
//! Only p = 2 (and any problem without activations) is a QP; other
//! exponents need clarabel's power cones.

// Index loops mirror the algebra (several arrays share an index).

use crate::envelope::Envelope;
use crate::error::SoError;
use crate::normal::Normal;
use crate::problem::{FrameData, Problem, Solution, Solver, SolverStatus, VarKind};

/// Consecutive steps shorter than 1e-3 after which the solver gives up.
const SHORT_STEPS_TO_GIVE_UP: u32 = 6;

/// Settings of the structured solver.
#[derive(Debug, Clone, Copy)]
pub struct IpmSettings {
    /// Relative tolerance on residuals and complementarity.
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: u32,
    /// How the normal matrix is factored.
    pub factorization: Factorization,
}

/// Factorization of the normal matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Factorization {
    /// Envelope Cholesky after a bandwidth-reducing ordering chosen once
    /// per pattern (`crate::envelope`).
    #[default]
    Envelope,
    /// Dense Cholesky in the rows' own order (the baseline of benchmarks).
    Dense,
}

impl Default for IpmSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            max_iterations: 60,
            factorization: Factorization::Envelope,
        }
    }
}

/// The structured interior-point solver for one problem pattern.
pub struct StructuredIpm {
    n: usize,
    me: usize,
    m: usize,
    settings: IpmSettings,
    d: Vec<f64>,
    q: Vec<f64>,
    lb: Vec<f64>,
    ub: Vec<f64>,
    has_l: Vec<bool>,
    has_u: Vec<bool>,
    /// `C = [A; G]`, its ordering and the normal matrix's factor.
    nm: Normal,
    rhs_b: Vec<f64>,
    /// `W / V` on the inequality rows (0 on the equality rows).
    row_diag: Vec<f64>,
    ws: Work,
}

/// Iterates and scratch, sized once.
#[derive(Default)]
struct Work {
    x: Vec<f64>,
    yh: Vec<f64>,
    w: Vec<f64>,
    v: Vec<f64>,
    zl: Vec<f64>,
    zu: Vec<f64>,
    rd: Vec<f64>,
    rp: Vec<f64>,
    hinv: Vec<f64>,
    /// `1 / (x - lb)` and `1 / (ub - x)` of the current iterate (0 without
    /// the bound), computed once per factorization: the two directions
    /// multiply instead of dividing.
    isl: Vec<f64>,
    isu: Vec<f64>,
    rho_x: Vec<f64>,
    rcl: Vec<f64>,
    rcu: Vec<f64>,
    rcw: Vec<f64>,
    dx: Vec<f64>,
    dyh: Vec<f64>,
    dw: Vec<f64>,
    dv: Vec<f64>,
    dzl: Vec<f64>,
    dzu: Vec<f64>,
    dx_a: Vec<f64>,
    dw_a: Vec<f64>,
    dv_a: Vec<f64>,
    dzl_a: Vec<f64>,
    dzu_a: Vec<f64>,
    r: Vec<f64>,
    t: Vec<f64>,
    /// The free variables' part of the saddle-point right-hand side.
    tf: Vec<f64>,
}

impl StructuredIpm {
    /// Prepare the solver for `problem` (p must be 2).
    pub fn new(problem: &Problem, settings: IpmSettings) -> Result<Self, SoError> {
        let has_act = problem.vars.iter().any(|v| v.kind == VarKind::Activation);
        if has_act && problem.exponent != 2.0 {
            return Err(SoError::Solver(format!(
                "the structured solver handles p = 2 only (got p = {}); use clarabel",
                problem.exponent
            )));
        }
        let n = problem.n();
        let me = problem.eq_rows.len();
        let m = me + problem.ineq_rows.len();
        let mut d = vec![0.0; n];
        let mut q = vec![0.0; n];
        for (j, v) in problem.vars.iter().enumerate() {
            match v.kind {
                VarKind::Activation => d[j] = 2.0 * v.cost,
                VarKind::Slack => q[j] = v.cost,
                VarKind::Free => {}
            }
        }
        let lb: Vec<f64> = problem.vars.iter().map(|v| v.lower).collect();
        let ub: Vec<f64> = problem.vars.iter().map(|v| v.upper).collect();
        let has_l: Vec<bool> = lb.iter().map(|l| l.is_finite()).collect();
        let has_u: Vec<bool> = ub.iter().map(|u| u.is_finite()).collect();
        let free: Vec<usize> = (0..n)
            .filter(|&j| d[j] == 0.0 && !has_l[j] && !has_u[j])
            .collect();
        let nf = free.len();
        let mi = m - me;
        let z = |k: usize| vec![0.0; k];
        let ws = Work {
            x: z(n),
            yh: z(m),
            w: z(mi),
            v: z(mi),
            zl: z(n),
            zu: z(n),
            rd: z(n),
            rp: z(m),
            hinv: z(n),
            isl: z(n),
            isu: z(n),
            rho_x: z(n),
            rcl: z(n),
            rcu: z(n),
            rcw: z(mi),
            dx: z(n),
            dyh: z(m),
            dw: z(mi),
            dv: z(mi),
            dzl: z(n),
            dzu: z(n),
            dx_a: z(n),
            dw_a: z(mi),
            dv_a: z(mi),
            dzl_a: z(n),
            dzu_a: z(n),
            r: z(m),
            t: z(m),
            tf: z(nf),
        };
        let nm = Normal::new(problem, free, settings.factorization);
        Ok(Self {
            n,
            me,
            m,
            settings,
            d,
            q,
            lb,
            ub,
            has_l,
            has_u,
            nm,
            rhs_b: vec![0.0; m],
            row_diag: vec![0.0; m],
            ws,
        })
    }

    /// The ordering and envelope of the normal matrix.
    pub fn envelope(&self) -> &Envelope {
        self.nm.envelope()
    }

    /// Starting point: strictly inside the bounds, unit multipliers.
    fn start(&mut self) {
        let ws = &mut self.ws;
        for j in 0..self.n {
            ws.x[j] = match (self.has_l[j], self.has_u[j]) {
                (true, true) => {
                    let (l, u) = (self.lb[j], self.ub[j]);
                    l + 0.5 * (u - l)
                }
                (true, false) => self.lb[j] + 1.0,
                (false, true) => self.ub[j] - 1.0,
                (false, false) => 0.0,
            };
            // A slack's lower-bound multiplier starts at its cost, which
            // zeroes its dual residual (penalties are often 1e6).
            ws.zl[j] = match (self.has_l[j], self.has_u[j]) {
                (true, false) if self.q[j] > 1.0 => self.q[j],
                (true, _) => 1.0,
                _ => 0.0,
            };
            ws.zu[j] = if self.has_u[j] { 1.0 } else { 0.0 };
        }
        ws.yh.fill(0.0);
        ws.v.fill(1.0);
        // complementarity(0.0) reads `iterate + 0 * direction`: a failed
        // solve's NaN directions would poison every later frame.
        for d in [&mut ws.dx, &mut ws.dw, &mut ws.dv, &mut ws.dzl, &mut ws.dzu] {
            d.fill(0.0);
        }
        // w = h - G x, kept at least 1 so the start is interior.
        let me = self.me;
        let mut gx = std::mem::take(&mut ws.t);
        gx.fill(0.0);
        for j in 0..self.n {
            for k in self.nm.colptr[j]..self.nm.colptr[j + 1] {
                gx[self.nm.crow[k]] += self.nm.cval[k] * ws.x[j];
            }
        }
        for i in 0..self.m - me {
            ws.w[i] = (self.rhs_b[me + i] - gx[me + i]).max(1.0);
        }
        ws.t = gx;
    }

    /// Residuals r_d = D x + q - C' yh_e... and r_p = C x + [0; w] - [b; h].
    /// Returns (max |r_p|, max |r_d|).
    fn residuals(&mut self) -> (f64, f64) {
        let me = self.me;
        let ws = &mut self.ws;
        ws.rp.iter_mut().zip(&self.rhs_b).for_each(|(r, b)| *r = -b);
        for i in 0..self.m - me {
            ws.rp[me + i] += ws.w[i];
        }
        let mut rd_max: f64 = 0.0;
        for j in 0..self.n {
            let mut cty = 0.0;
            for k in self.nm.colptr[j]..self.nm.colptr[j + 1] {
                let r = self.nm.crow[k];
                ws.rp[r] += self.nm.cval[k] * ws.x[j];
                // yh = [y; -v]: C' yh = A'y - G'v.
                cty += self.nm.cval[k] * if r < me { ws.yh[r] } else { -ws.v[r - me] };
            }
            ws.rd[j] = self.d[j] * ws.x[j] + self.q[j] - cty - ws.zl[j] + ws.zu[j];
            rd_max = rd_max.max(ws.rd[j].abs());
        }
        let rp_max = ws.rp.iter().fold(0.0f64, |a, r| a.max(r.abs()));
        (rp_max, rd_max)
    }

    /// Factor the normal matrix for the current iterate (H and W/V; free
    /// variables as saddle-point rows, see [`crate::normal`]).
    fn factor(&mut self) {
        let ws = &mut self.ws;
        for j in 0..self.n {
            ws.isl[j] = if self.has_l[j] {
                1.0 / (ws.x[j] - self.lb[j])
            } else {
                0.0
            };
            ws.isu[j] = if self.has_u[j] {
                1.0 / (self.ub[j] - ws.x[j])
            } else {
                0.0
            };
            let h = self.d[j] + ws.zl[j] * ws.isl[j] + ws.zu[j] * ws.isu[j];
            ws.hinv[j] = if h == 0.0 { 0.0 } else { 1.0 / h };
        }
        for i in 0..self.m - self.me {
            self.row_diag[self.me + i] = ws.w[i] / ws.v[i];
        }
        self.nm.factor(&ws.hinv, &self.row_diag);
    }
}

impl StructuredIpm {
    /// Newton direction for the complementarity targets in `rcl`, `rcu`,
    /// `rcw`, with the factorization of the current iterate.
    fn direction(&mut self) {
        let (m, me, n) = (self.m, self.me, self.n);
        let ws = &mut self.ws;
        for j in 0..n {
            // rcl, rcu stay 0 without their bound, as do isl, isu.
            ws.rho_x[j] = -ws.rd[j] + ws.rcl[j] * ws.isl[j] - ws.rcu[j] * ws.isu[j];
        }
        for i in 0..m {
            ws.r[i] = -ws.rp[i];
        }
        for i in 0..m - me {
            ws.r[me + i] -= ws.rcw[i] / ws.v[i];
        }
        for j in 0..n {
            let c = if ws.hinv[j] != 0.0 {
                ws.hinv[j] * ws.rho_x[j]
            } else {
                // Free variable: its own equation enters through gamma.
                self.nm.gamma * ws.rho_x[j]
            };
            if c != 0.0 {
                for k in self.nm.colptr[j]..self.nm.colptr[j + 1] {
                    ws.r[self.nm.crow[k]] -= self.nm.cval[k] * c;
                }
            }
        }
        // [M C_f; C_f' 0] [dyh; dx_f] = [r; -rho_f].
        for (f, &j) in self.nm.free.iter().enumerate() {
            ws.tf[f] = -ws.rho_x[j];
        }
        self.nm.solve(&mut ws.r, &mut ws.tf);
        ws.t.copy_from_slice(&ws.r);
        for (f, &j) in self.nm.free.iter().enumerate() {
            ws.dx[j] = ws.tf[f];
        }
        ws.dyh.copy_from_slice(&ws.t);
        for j in 0..n {
            if ws.hinv[j] == 0.0 {
                continue;
            }
            let mut cty = 0.0;
            for k in self.nm.colptr[j]..self.nm.colptr[j + 1] {
                cty += self.nm.cval[k] * ws.dyh[self.nm.crow[k]];
            }
            ws.dx[j] = ws.hinv[j] * (ws.rho_x[j] + cty);
        }
        for i in 0..m - me {
            ws.dv[i] = -ws.dyh[me + i];
            ws.dw[i] = (ws.rcw[i] - ws.w[i] * ws.dv[i]) / ws.v[i];
        }
        for j in 0..n {
            ws.dzl[j] = (ws.rcl[j] - ws.zl[j] * ws.dx[j]) * ws.isl[j];
            ws.dzu[j] = (ws.rcu[j] + ws.zu[j] * ws.dx[j]) * ws.isu[j];
        }
    }

    /// Largest step in [0, 1] that keeps slacks and multipliers >= 0.
    fn step_length(&self) -> f64 {
        let ws = &self.ws;
        let mut a: f64 = 1.0;
        let mut limit = |val: f64, d: f64| {
            if d < 0.0 {
                a = a.min(-val / d);
            }
        };
        for j in 0..self.n {
            if self.has_l[j] {
                limit(ws.x[j] - self.lb[j], ws.dx[j]);
                limit(ws.zl[j], ws.dzl[j]);
            }
            if self.has_u[j] {
                limit(self.ub[j] - ws.x[j], -ws.dx[j]);
                limit(ws.zu[j], ws.dzu[j]);
            }
        }
        for i in 0..ws.w.len() {
            limit(ws.w[i], ws.dw[i]);
            limit(ws.v[i], ws.dv[i]);
        }
        a
    }

    /// Complementarity sum at `iterate + alpha * direction`, and the count.
    fn complementarity(&self, alpha: f64) -> (f64, usize) {
        let ws = &self.ws;
        let (mut s, mut k) = (0.0, 0);
        for j in 0..self.n {
            if self.has_l[j] {
                s += (ws.x[j] - self.lb[j] + alpha * ws.dx[j]) * (ws.zl[j] + alpha * ws.dzl[j]);
                k += 1;
            }
            if self.has_u[j] {
                s += (self.ub[j] - ws.x[j] - alpha * ws.dx[j]) * (ws.zu[j] + alpha * ws.dzu[j]);
                k += 1;
            }
        }
        for i in 0..ws.w.len() {
            s += (ws.w[i] + alpha * ws.dw[i]) * (ws.v[i] + alpha * ws.dv[i]);
            k += 1;
        }
        (s, k)
    }

    fn set_targets(&mut self, sigma_mu: f64, corrector: bool) {
        let ws = &mut self.ws;
        for j in 0..self.n {
            if self.has_l[j] {
                let sl = ws.x[j] - self.lb[j];
                let c = if corrector {
                    ws.dx_a[j] * ws.dzl_a[j]
                } else {
                    0.0
                };
                ws.rcl[j] = sigma_mu - sl * ws.zl[j] - c;
            }
            if self.has_u[j] {
                let su = self.ub[j] - ws.x[j];
                let c = if corrector {
                    -ws.dx_a[j] * ws.dzu_a[j]
                } else {
                    0.0
                };
                ws.rcu[j] = sigma_mu - su * ws.zu[j] - c;
            }
        }
        for i in 0..ws.w.len() {
            let c = if corrector {
                ws.dw_a[i] * ws.dv_a[i]
            } else {
                0.0
            };
            ws.rcw[i] = sigma_mu - ws.w[i] * ws.v[i] - c;
        }
    }
}

impl Solver for StructuredIpm {
    fn solve(&mut self, frame: &FrameData, out: &mut Solution) -> Result<(), SoError> {
        self.nm.load(frame);
        self.rhs_b[..self.me].copy_from_slice(&frame.b);
        self.rhs_b[self.me..].copy_from_slice(&frame.h);
        let b_scale = 1.0 + self.rhs_b.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let q_scale = 1.0 + self.q.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let tol = self.settings.tolerance;
        self.start();
        out.status = SolverStatus::MaxIterations;
        let mut it = 0;
        let mut stalled = false;
        let mut short_steps = 0;
        while it <= self.settings.max_iterations {
            let (rp, rd) = self.residuals();
            let (gap, nc) = self.complementarity(0.0);
            let mu = if nc > 0 { gap / nc as f64 } else { 0.0 };
            let obj: f64 = (0..self.n)
                .map(|j| 0.5 * self.d[j] * self.ws.x[j].powi(2) + self.q[j] * self.ws.x[j])
                .sum();
            if rp <= tol * b_scale && rd <= tol * q_scale && gap <= tol * (1.0 + obj.abs()) {
                out.status = SolverStatus::Solved;
                break;
            }
            if !(rp.is_finite() && rd.is_finite() && gap.is_finite()) {
                out.status = SolverStatus::Failed;
                break;
            }
            // Stalled or out of iterations: accept a point that meets a
            // looser gap (1e-9; rows and stationarity still at `tol`), as
            // the strict gap can be below what rounding allows.
            let loose = rp <= tol * b_scale
                && rd <= tol.max(1e-10) * q_scale
                && gap <= 1e-9 * (1.0 + obj.abs());
            if it == self.settings.max_iterations || (stalled && loose) {
                if loose {
                    out.status = SolverStatus::Solved;
                }
                break;
            }
            // Steps that stay this short are what an infeasible frame looks
            // like (the bounds block every direction towards the rows);
            // stop early and leave it to the least-violating problem.
            if short_steps >= SHORT_STEPS_TO_GIVE_UP {
                out.status = SolverStatus::Failed;
                break;
            }
            it += 1;
            self.factor();
            self.set_targets(0.0, false);
            self.direction();
            let ws = &mut self.ws;
            ws.dx_a.copy_from_slice(&ws.dx);
            ws.dw_a.copy_from_slice(&ws.dw);
            ws.dv_a.copy_from_slice(&ws.dv);
            ws.dzl_a.copy_from_slice(&ws.dzl);
            ws.dzu_a.copy_from_slice(&ws.dzu);
            let sigma = if nc > 0 {
                let a_aff = self.step_length();
                let (g_aff, _) = self.complementarity(a_aff);
                (g_aff / gap).clamp(0.0, 1.0).powi(3)
            } else {
                0.0
            };
            self.set_targets(sigma * mu, true);
            self.direction();
            let alpha = (0.995 * self.step_length()).min(1.0);
            stalled = alpha < 1e-6;
            short_steps = if alpha < 1e-3 { short_steps + 1 } else { 0 };
            let ws = &mut self.ws;
            let axpy = |x: &mut [f64], d: &[f64]| {
                x.iter_mut().zip(d).for_each(|(x, d)| *x += alpha * d);
            };
            axpy(&mut ws.x, &ws.dx);
            axpy(&mut ws.yh, &ws.dyh);
            axpy(&mut ws.w, &ws.dw);
            axpy(&mut ws.v, &ws.dv);
            axpy(&mut ws.zl, &ws.dzl);
            axpy(&mut ws.zu, &ws.dzu);
        }
        out.iterations = it;
        out.x.copy_from_slice(&self.ws.x);
        out.y.copy_from_slice(&self.ws.yh[..self.me]);
        out.v.copy_from_slice(&self.ws.v);
        out.z_lower.copy_from_slice(&self.ws.zl);
        out.z_upper.copy_from_slice(&self.ws.zu);
        Ok(())
    }
}
