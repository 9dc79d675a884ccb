//! A dual active-set (semismooth Newton) solver for p = 2, warm-started
//! from the previous frame.
//!
//! The problem `min sum w_i a_i^2  s.t.  A_a a + A_f f = b, lo <= a <= hi`
//! (activations `a`, free variables `f`) has the concave, once
//! continuously differentiable, piecewise-quadratic dual
//!
//! ```text
//! g(y) = sum_i (w_i a_i^2 - r_i a_i) + b'y,   r = A_a'y,   subject to A_f'y = 0,
//! a_i(y) = clamp(r_i / (2 w_i), lo_i, hi_i),  grad g = b - A_a a(y).
//! ```
//!
//! Its generalized Hessian is `-A_F D A_F'` over the activations `F`
//! strictly inside their bounds, `D = diag(1 / 2w)`: the normal matrix of
//! the interior point (shared with it: `normal.rs`), with the free variables as the
//! saddle-point rows of the dual equality `A_f'y = 0`, whose multipliers
//! are the free variables' values. Each iteration factors it once and
//! steps by an exact line search on `g` (piecewise quadratic along a
//! line: the breakpoints are where activations reach a bound). Once the
//! active set is right the Newton step is exact, so the equality rows
//! hold to rounding; consecutive frames share nearly the same active set
//! and `y`, so a warm start takes one or two iterations.
//!
//! Rows that no activation inside its bounds crosses (every muscle on
//! them saturated) are flat directions of g: linear up to the next
//! breakpoint. The Newton step only gives their direction; after each
//! step an exact, uncapped line search along them alone moves their
//! multipliers to where a muscle enters ([`DualActiveSet::flat_step`]).
//!
//! An infeasible frame (no activations within bounds balance the rows)
//! makes the dual unbounded: `y` grows along a ray without the residual
//! falling. The solver stops when `|y|` passes a limit and reports
//! `Failed`, leaving the least-violating problem to the caller.
//!
//! Inequality rows `g x <= h` become equality rows `g x + w = h` with a
//! slack `w >= 0` costing `1e-12` times the mean activation weight per
//! unit squared: one more clamped column, so `v = -y_row >= 0` up to
//! `2 eps w` (1e-12 relative).
//!
//! Fixed multipliers ([`DualActiveSet::set_fixed_multipliers`]): a
//! caller may pin the multipliers of chosen rows. A pinned row is left
//! out of the Newton system (its diagonal dominates the normal matrix by
//! [`FIXED_ROW`], its gradient and step are zero) and its multiplier
//! enters `r = A'y` as a constant: the answer is the optimum with that
//! row's term `y_k (b_k - A_k x)` fixed, i.e. the row not enforced and its
//! multiplier's pull on the activations kept.
//!
//! Bounded multipliers ([`DualActiveSet::set_multiplier_bounds`]): a
//! row's multiplier may be confined to an interval instead, which is the
//! row enforced as an exact penalty (`y_k in [lo, hi]` is the term
//! `hi max(s, 0) + lo min(s, 0)` of the residual `s = b_k - A_k x` in the
//! primal): msk-scso's stability rows, `v in [0, c]`. The dual is then
//! maximized over a box in those coordinates: a row at a bound whose
//! gradient points out of the box is held there (pinned, as above), the
//! others are free, and the step follows the projected arc with an exact
//! search (`dual/bounds.rs`). Rows change state inside the Newton iteration, not
//! in an outer loop around whole solves.
//!
//! Refused at construction ([`SoError::Solver`]): p != 2 and the caller's
//! own slack variables (the least-violating problem, scso's relaxed one),
//! which the interior point handles.

// Index loops mirror the algebra (several arrays share an index).

mod bounds;
mod line_search;
mod ray;

use crate::envelope::Envelope;
use crate::error::SoError;
use crate::ipm::Factorization;
use crate::normal::Normal;
use crate::problem::{FrameData, Problem, ProblemBuilder, Solution, Solver, SolverStatus, VarKind};

/// Settings of the dual active-set solver.
#[derive(Debug, Clone, Copy)]
pub struct DualSettings {
    /// Relative tolerance on the equality rows: `max |b - A x| <=
    /// tolerance * max(1, max |b|)`.
    pub tolerance: f64,
    /// Newton iterations (factorizations) before giving up.
    pub max_iterations: u32,
    /// `max |y|` beyond which the frame is taken as infeasible (the dual
    /// grows without bound); well above the least-violating problem's
    /// penalty (1e6), above which its answer differs anyway.
    pub multiplier_limit: f64,
}

impl Default for DualSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            max_iterations: 30,
            multiplier_limit: 1e9,
        }
    }
}

/// Relative size (to the mean diagonal) under which a row of the normal
/// matrix counts as empty (no activation inside its bounds crosses it):
/// its regularization is relative to the mean instead of its own.
const EMPTY_ROW: f64 = 1e-12;

/// Bounds of the relative regularization `rho` of the normal matrix
/// (`rho * diag` added to its diagonal), which follows the relative
/// residual between them. Without it, rows that the interior columns
/// leave empty or dependent (two coordinates crossed by the same muscles
/// in proportion) get a zero Newton component and the iteration stalls
/// with the rows violated; with it, the multiplier moves far along them
/// and the line search stops it where the next activation enters. Near
/// the solution it shrinks with the residual, and a step on the right
/// active set leaves `rho * |dy|` of it, gone in one more step.
const REGULARIZATION: [f64; 2] = [1e-11, 1e-8];

/// Regularization of empty rows relative to the mean diagonal: their
/// Newton component is only a direction, the line search finds how far.
const EMPTY_ROW_REGULARIZATION: f64 = 1e-8;

/// Newton steps without halving the residual after which the solver
/// reports `MaxIterations` (a stall; the frame solver hands the frame to
/// the interior point). A safeguard: the stalls seen (cyclist frames, a
/// multiplier crawling along a row with no interior column) are gone
/// with the flat-row search, and none of the benchmark frames stalls.
const STALL_STEPS: u32 = 8;

/// Steps on an unchanged active set (the factor reused: an exact Newton
/// step up to the regularization) without halving the residual after
/// which the residual is taken as the rounding floor and the solver
/// reports `MaxIterations` at once, rather than after [`STALL_STEPS`]:
/// large multipliers (msk-scso's stability rows at their slack cost,
/// SO's at 1e4-1e5) leave a floor of a few times the tolerance, and the
/// steps after the first repeat it. Only within [`FLOOR_RESIDUAL`] of
/// the tolerance: a larger residual that exact steps do not reduce is a
/// flat row crawling (see [`DualActiveSet::flat_step`]), not rounding.
const FLOOR_STEPS: u32 = 2;

/// Residual, in tolerances, up to which [`FLOOR_STEPS`] applies (the
/// floors seen: 3 to 20).
const FLOOR_RESIDUAL: f64 = 1e3;

/// Quadratic weight of the inequality rows' slacks relative to the mean
/// activation weight: a slack is then one more clamped column,
/// `w = clamp(y_row / (2 eps w), 0, inf)`, and the multipliers move by
/// `2 eps w` times it (1e-12 relative).
const SLACK_WEIGHT: f64 = 1e-12;

/// Relative residual above which no stall is declared (far from the
/// solution the residual is not monotone; the iteration limit stops).
const STALL_RESIDUAL: f64 = 1e-6;

/// Diagonal of a pinned row relative to the largest diagonal of the
/// normal matrix: its Newton component is then zero to rounding, and the
/// elimination of it changes the other rows by 1e-20 relative.
const FIXED_ROW: f64 = 1e20;

/// The first block of a Newton right-hand side.
#[derive(Debug, Clone, Copy)]
enum Rows {
    Grad,
    B,
    Zero,
}

/// The dual active-set solver for one problem pattern (one per thread:
/// it keeps the last frame's multipliers as the next start).
pub struct DualActiveSet {
    nm: Normal,
    settings: DualSettings,
    /// `2 w` of each activation, 0 for the free variables.
    w2: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// Activation columns.
    act: Vec<usize>,
    /// Whether `y` and `f` hold a start for the next frame.
    warm: bool,
    y: Vec<f64>,
    dy: Vec<f64>,
    /// The free variables' values (the dual equality's multipliers).
    f: Vec<f64>,
    df: Vec<f64>,
    b: Vec<f64>,
    /// `A'y` per column.
    r: Vec<f64>,
    x: Vec<f64>,
    grad: Vec<f64>,
    /// Row scratch.
    rows: Vec<f64>,
    weights: Vec<f64>,
    row_diag: Vec<f64>,
    /// Rows of the current factor that no interior column crosses (see
    /// [`DualActiveSet::flat_step`]).
    empty: Vec<bool>,
    /// The weights of the current factor.
    factored: Vec<f64>,
    /// Whether the factor is of this frame's values.
    fresh: bool,
    /// Line-search breakpoints: (step, change of the slope of g').
    events: Vec<(f64, f64)>,
    /// Linear cost of each column (the slacks').
    q: Vec<f64>,
    /// Whether a column is a slack (its quadratic term is ours).
    slack: Vec<bool>,
    /// Variables of the caller's problem (the first ones here).
    n_orig: usize,
    /// Equality rows of the caller's problem (its inequality rows follow).
    me: usize,
    /// With inequality rows: the frame of the problem where they are
    /// equality rows with a slack each (see [`augmented`]).
    aug_frame: Option<FrameData>,
    /// Per row (of the augmented problem): its multiplier `y` when the
    /// row is pinned now (fixed by the caller, or a bounded row held at a
    /// bound).
    fixed: Vec<Option<f64>>,
    /// Per row (of the augmented problem): the interval of its `y`
    /// (infinite both ways: an ordinary row).
    bounds: Vec<(f64, f64)>,
    /// Rows whose `y` ranges over an interval with a finite end.
    bounded: Vec<usize>,
    /// The direction along which the last solve found the dual unbounded
    /// (see [`ray`]), when it did.
    ray: Vec<f64>,
    has_ray: bool,
    /// The warm start while [`DualActiveSet::proves_infeasible`] runs.
    saved_y: Vec<f64>,
}

/// The problem with every inequality row `g x <= h` turned into the
/// equality row `g x + w = h` with a slack `w >= 0` of zero cost
/// (entries declared after the original ones: the caller's equality
/// entries, its inequality entries, then the slacks' ones), and a frame
/// of it with the slacks' entries set; `None` without inequality rows.
fn augmented(problem: &Problem) -> Result<(Option<Problem>, Option<FrameData>), SoError> {
    if problem.ineq_rows.is_empty() {
        return Ok((None, None));
    }
    let me = problem.eq_rows.len();
    let mut b = ProblemBuilder::new(problem.exponent);
    for r in problem.eq_rows.iter().chain(&problem.ineq_rows) {
        b.add_eq_row(r.clone());
    }
    b.add_vars_of(problem);
    for (r, j) in problem.eq.entries() {
        b.eq_entry(r, j);
    }
    for (r, j) in problem.ineq.entries() {
        b.eq_entry(me + r, j);
    }
    for (i, name) in problem.ineq_rows.iter().enumerate() {
        let w = b.add_slack(format!("{name}_slack"), [0.0, f64::INFINITY], 0.0);
        b.eq_entry(me + i, w);
    }
    let aug = b.build()?;
    let mut frame = aug.frame();
    let first = problem.eq.rowval.len() + problem.ineq.rowval.len();
    frame.eq[first..].fill(1.0);
    Ok((Some(aug), Some(frame)))
}

impl DualActiveSet {
    /// Prepare the solver for `problem` (p = 2, equality rows,
    /// activations and free variables only).
    pub fn new(problem: &Problem, settings: DualSettings) -> Result<Self, SoError> {
        let has_act = problem.vars.iter().any(|v| v.kind == VarKind::Activation);
        if has_act && problem.exponent != 2.0 {
            return Err(SoError::Solver(format!(
                "the dual active-set solver handles p = 2 only (got p = {})",
                problem.exponent
            )));
        }
        if let Some(v) = problem.vars.iter().find(|v| v.kind == VarKind::Slack) {
            // A slack's linear cost bounds a multiplier (`sigma y <= c`);
            // with a small quadratic term instead, rounding of y near c
            // (1e6 in the least-violating problem) is amplified by
            // 1 / eps into the slack: tried, a 1e-3 residual floor.
            return Err(SoError::Solver(format!(
                "the dual active-set solver takes no slack variables ({:?}); use the interior point",
                v.name
            )));
        }
        let n_orig = problem.n();
        let me = problem.eq_rows.len();
        let (aug, aug_frame) = augmented(problem)?;
        let problem = aug.as_ref().unwrap_or(problem);
        let n = problem.n();
        let m = problem.eq_rows.len();
        // Slacks cost SLACK_WEIGHT x the mean activation weight per unit
        // squared on top of their linear cost.
        let acts: Vec<f64> = problem
            .vars
            .iter()
            .filter(|v| v.kind == VarKind::Activation)
            .map(|v| v.cost)
            .collect();
        let mean_w = if acts.is_empty() {
            1.0
        } else {
            acts.iter().sum::<f64>() / acts.len() as f64
        };
        let mut w2 = vec![0.0; n];
        let mut q = vec![0.0; n];
        let mut act = Vec::new();
        let mut free = Vec::new();
        for (j, v) in problem.vars.iter().enumerate() {
            match v.kind {
                VarKind::Activation => {
                    w2[j] = 2.0 * v.cost;
                    act.push(j);
                }
                VarKind::Slack => {
                    w2[j] = 2.0 * SLACK_WEIGHT * mean_w;
                    q[j] = v.cost;
                    act.push(j);
                }
                VarKind::Free => free.push(j),
            }
        }
        let nf = free.len();
        let z = |k: usize| vec![0.0; k];
        Ok(Self {
            nm: Normal::new(problem, free, Factorization::Envelope),
            settings,
            w2,
            slack: problem
                .vars
                .iter()
                .map(|v| v.kind == VarKind::Slack)
                .collect(),
            q,
            n_orig,
            me,
            aug_frame,
            fixed: vec![None; m],
            bounds: vec![(f64::NEG_INFINITY, f64::INFINITY); m],
            bounded: Vec::new(),
            ray: z(m),
            has_ray: false,
            saved_y: z(m),
            lo: problem.vars.iter().map(|v| v.lower).collect(),
            hi: problem.vars.iter().map(|v| v.upper).collect(),
            events: Vec::with_capacity(2 * act.len()),
            factored: z(n),
            fresh: false,
            act,
            warm: false,
            y: z(m),
            dy: z(m),
            f: z(nf),
            df: z(nf),
            b: z(m),
            r: z(n),
            x: z(n),
            grad: z(m),
            rows: z(m),
            weights: z(n),
            row_diag: z(m),
            empty: vec![false; m],
        })
    }

    /// Pin the multipliers of chosen rows for the next solves (`None`:
    /// free; see the module's docs). One entry per row of the caller's
    /// problem, equality rows then inequality rows; an equality row
    /// `A_k x = b_k` takes its `y_k` (the solution's `y`, `r = A'y`), an
    /// inequality row `G_k x <= h_k` its `v_k >= 0` (the solution's `v`,
    /// internally `y = -v`). A pinned row is not enforced: its residual
    /// is the caller's to read from the answer. Replaces any bounds of
    /// [`DualActiveSet::set_multiplier_bounds`].
    pub fn set_fixed_multipliers(&mut self, fixed: &[Option<f64>]) -> Result<(), SoError> {
        if fixed.len() != self.fixed.len() || fixed.iter().flatten().any(|y| !y.is_finite()) {
            return Err(SoError::Solver(format!(
                "fixed multipliers: expected {} finite entries (one per row), got {}",
                self.fixed.len(),
                fixed.len()
            )));
        }
        let all = (f64::NEG_INFINITY, f64::INFINITY);
        let bounds: Vec<(f64, f64)> = fixed.iter().map(|f| f.map_or(all, |y| (y, y))).collect();
        self.set_multiplier_bounds(&bounds)
    }

    /// Confine the multipliers of chosen rows to intervals for the next
    /// solves (see the module's docs): one `(lo, hi)` per row of the
    /// caller's problem, equality rows (bounds on `y_k`) then inequality
    /// rows (bounds on `v_k`); `(-inf, inf)` leaves a row ordinary and
    /// `lo == hi` pins it ([`DualActiveSet::set_fixed_multipliers`]). A
    /// row held at a bound in the answer is not enforced: its residual is
    /// the caller's to read.
    pub fn set_multiplier_bounds(&mut self, bounds: &[(f64, f64)]) -> Result<(), SoError> {
        let valid =
            |&(lo, hi): &(f64, f64)| lo <= hi && lo < f64::INFINITY && hi > f64::NEG_INFINITY;
        if bounds.len() != self.bounds.len() || !bounds.iter().all(valid) {
            return Err(SoError::Solver(format!(
                "multiplier bounds: expected {} intervals lo <= hi with lo < inf and \
                 hi > -inf (one per row), got {}",
                self.bounds.len(),
                bounds.len()
            )));
        }
        let me = self.me;
        self.bounded.clear();
        for (k, (dst, &(lo, hi))) in self.bounds.iter_mut().zip(bounds).enumerate() {
            *dst = if k < me { (lo, hi) } else { (-hi, -lo) };
            let (lo, hi) = *dst;
            self.fixed[k] = (lo == hi).then_some(lo);
            if lo < hi && (lo.is_finite() || hi.is_finite()) {
                self.bounded.push(k);
            }
        }
        self.fresh = false;
        Ok(())
    }

    /// Set the pinned rows' multipliers in `y`, and the free bounded
    /// rows' into their intervals.
    fn pin(&mut self) {
        for (y, f) in self.y.iter_mut().zip(&self.fixed) {
            if let Some(v) = f {
                *y = *v;
            }
        }
        for &k in &self.bounded {
            let (lo, hi) = self.bounds[k];
            self.y[k] = self.y[k].clamp(lo, hi);
        }
    }

    /// Zero the pinned rows of `v`.
    fn unpinned(fixed: &[Option<f64>], v: &mut [f64]) {
        for (x, f) in v.iter_mut().zip(fixed) {
            if f.is_some() {
                *x = 0.0;
            }
        }
    }

    /// The ordering and envelope of the normal matrix.
    pub fn envelope(&self) -> &Envelope {
        self.nm.envelope()
    }

    /// `r = A'y`, the activations `a(y)`, the interior set as `weights`
    /// (`1 / 2w` inside the bounds, 0 at one) and `grad = b - A_a a`.
    /// With `all`, every activation counts as inside (the least-norm
    /// start).
    fn primal(&mut self, all: bool) {
        let nm = &self.nm;
        self.grad.copy_from_slice(&self.b);
        for &j in &self.act {
            let mut r = 0.0;
            for (row, c) in nm.column(j) {
                r += c * self.y[row];
            }
            self.r[j] = r;
            let u = (r - self.q[j]) / self.w2[j];
            let (lo, hi) = (self.lo[j], self.hi[j]);
            let x = u.clamp(lo, hi);
            self.x[j] = x;
            self.weights[j] = if all || (u > lo && u < hi) {
                1.0 / self.w2[j]
            } else {
                0.0
            };
            if x != 0.0 {
                for (row, c) in nm.column(j) {
                    self.grad[row] -= c * x;
                }
            }
        }
    }

    /// `max |grad - A_f f|`: the equality rows' residual at `(a(y), f)`
    /// over the rows not pinned, after deciding which bounded rows are
    /// held (rows within `tol` of their gradient's sign count as held).
    fn residual(&mut self, tol: f64) -> f64 {
        self.rows.copy_from_slice(&self.grad);
        for (f, &j) in self.nm.free.iter().enumerate() {
            for (row, c) in self.nm.column(j) {
                self.rows[row] -= c * self.f[f];
            }
        }
        if !self.bounded.is_empty() {
            self.update_held(tol);
        }
        Self::unpinned(&self.fixed, &mut self.grad);
        Self::unpinned(&self.fixed, &mut self.rows);
        self.rows.iter().fold(0.0, |a, g| a.max(g.abs()))
    }

    /// Factor the normal matrix with the current weights, regularized by
    /// `rho` from the relative residual `res_rel` (see
    /// [`REGULARIZATION`]). Returns whether it factored (false: the factor
    /// of the same weights is still there).
    fn factor(&mut self, res_rel: f64) -> bool {
        if self.fresh && self.factored == self.weights {
            return false;
        }
        self.factored.copy_from_slice(&self.weights);
        self.fresh = true;
        let m = self.nm.m;
        // Diagonal of A_F D A_F' row by row, to find the empty rows.
        self.row_diag.fill(0.0);
        // Slacks (weight 1 / 2 eps) left out: their rows are never empty,
        // and their size would swamp the mean.
        for &j in self.act.iter().filter(|&&j| !self.slack[j]) {
            let wj = self.weights[j];
            if wj != 0.0 {
                for (row, c) in self.nm.column(j) {
                    self.row_diag[row] += wj * c * c;
                }
            }
        }
        for &j in &self.nm.free {
            for (row, c) in self.nm.column(j) {
                self.row_diag[row] += c * c;
            }
        }
        let mean = self.row_diag.iter().sum::<f64>() / m.max(1) as f64;
        let floor = EMPTY_ROW * mean;
        let rho = res_rel.clamp(REGULARIZATION[0], REGULARIZATION[1]);
        let empty = if mean > 0.0 {
            EMPTY_ROW_REGULARIZATION * mean
        } else {
            1.0
        };
        let pinned = FIXED_ROW * self.row_diag.iter().fold(1.0f64, |a, d| a.max(*d));
        let rows = self.empty.iter_mut().zip(&self.row_diag);
        for ((e, d), f) in rows.zip(&self.fixed) {
            // A row crossed by interior slacks only gets `empty` too, next
            // to their far larger diagonal: harmless (not flagged: the
            // slacks give it curvature). A pinned row is not flat: it
            // does not move.
            *e = *d == 0.0 && f.is_none();
        }
        for &k in &self.bounded {
            // The box, not the flat-row search, limits a bounded row's
            // step (see `bounds`).
            self.empty[k] = false;
        }
        for (d, f) in self.row_diag.iter_mut().zip(&self.fixed) {
            *d = if f.is_some() {
                pinned
            } else if *d <= floor {
                empty
            } else {
                rho * *d
            };
        }
        for &j in self.act.iter().filter(|&&j| self.slack[j]) {
            if self.weights[j] != 0.0 {
                for (row, _) in self.nm.column(j) {
                    self.empty[row] = false;
                }
            }
        }
        self.nm.factor(&self.weights, &self.row_diag);
        true
    }

    /// Solve `[M C_f; C_f' 0] [dy; f] = [rows; -C_f'y]` into `dy`, `df`:
    /// the Newton step (`rows = grad`), the least-norm start (`rows = b`,
    /// `y = 0`) or the step back onto `C_f'y = 0` (`rows = 0`).
    fn newton(&mut self, rows: Rows) {
        let nm = &self.nm;
        match rows {
            Rows::Grad => self.dy.copy_from_slice(&self.grad),
            Rows::B => self.dy.copy_from_slice(&self.b),
            Rows::Zero => self.dy.fill(0.0),
        }
        // Second block s = -C_f'y, and the gamma augmentation's right-hand
        // side gamma C_f s on the rows.
        for (f, &j) in nm.free.iter().enumerate() {
            let mut s = 0.0;
            for (row, c) in nm.column(j) {
                s -= c * self.y[row];
            }
            self.df[f] = s;
            if s != 0.0 {
                for (row, c) in nm.column(j) {
                    self.dy[row] += nm.gamma * c * s;
                }
            }
        }
        Self::unpinned(&self.fixed, &mut self.dy);
        self.nm.solve(&mut self.dy, &mut self.df);
        Self::unpinned(&self.fixed, &mut self.dy);
    }

    /// Take the frame's values (`A`, `b`; with inequality rows, into the
    /// augmented problem's frame).
    fn load(&mut self, frame: &FrameData) {
        if let Some(af) = self.aug_frame.as_mut() {
            let ne = frame.eq.len();
            af.eq[..ne].copy_from_slice(&frame.eq);
            af.eq[ne..ne + frame.ineq.len()].copy_from_slice(&frame.ineq);
            af.b[..frame.b.len()].copy_from_slice(&frame.b);
            af.b[frame.b.len()..].copy_from_slice(&frame.h);
        }
        let frame = self.aug_frame.as_ref().unwrap_or(frame);
        self.nm.load(frame);
        self.fresh = false;
        self.b.copy_from_slice(&frame.b);
    }

    /// Copy the answer, with bound multipliers from `2 w a - r`.
    fn write(&self, out: &mut Solution) {
        let (n, me) = (self.n_orig, self.me);
        out.x.copy_from_slice(&self.x[..n]);
        for (f, &j) in self.nm.free.iter().enumerate() {
            out.x[j] = self.f[f];
        }
        out.y.copy_from_slice(&self.y[..me]);
        // v = -mu of the augmented rows; a loose row's mu is 2 eps w > 0.
        for (v, mu) in out.v.iter_mut().zip(&self.y[me..]) {
            *v = (-mu).max(0.0);
        }
        out.z_lower.fill(0.0);
        out.z_upper.fill(0.0);
        for &j in self.act.iter().filter(|&&j| j < n) {
            // The slacks' own quadratic term is left out: it is what the
            // caller's problem does not have.
            let quad = if self.slack[j] {
                0.0
            } else {
                self.w2[j] * self.x[j]
            };
            let g = quad + self.q[j] - self.r[j];
            if self.x[j] == self.lo[j] {
                out.z_lower[j] = g.max(0.0);
            } else if self.x[j] == self.hi[j] {
                out.z_upper[j] = (-g).max(0.0);
            }
        }
    }
}

impl Solver for DualActiveSet {
    fn solve(&mut self, frame: &FrameData, out: &mut Solution) -> Result<(), SoError> {
        self.load(frame);
        self.has_ray = false;
        let b_scale = self.b.iter().fold(1.0f64, |a, b| a.max(b.abs()));
        let tol = self.settings.tolerance * b_scale;
        // Factorizations (reported) and Newton steps (limited).
        let (mut it, mut steps, mut polished) = (0, 0, 0);
        let (mut best, mut since_best) = (f64::INFINITY, 0);
        let (mut last_res, mut floor_steps) = (f64::INFINITY, 0);
        if !self.warm {
            // Least-norm start: every activation inside its bounds, every
            // bounded row enforced.
            self.release_bounded();
            self.y.fill(0.0);
            self.primal(true);
            it += u32::from(self.factor(REGULARIZATION[0]));
            self.newton(Rows::B);
            self.y.copy_from_slice(&self.dy);
            self.f.copy_from_slice(&self.df);
            self.pin();
        } else if !self.nm.free.is_empty() {
            self.pin();
            // The last frame's y is orthogonal to the last frame's free
            // columns; step back onto this frame's `C_f'y = 0` first, as
            // the line search follows g on that subspace only.
            self.primal(false);
            it += u32::from(self.factor(REGULARIZATION[1]));
            self.newton(Rows::Zero);
            for (y, d) in self.y.iter_mut().zip(&self.dy) {
                *y += d;
            }
            self.f.copy_from_slice(&self.df);
        }
        self.pin();
        out.status = SolverStatus::MaxIterations;
        loop {
            self.primal(false);
            let res = self.residual(tol);
            if !res.is_finite() {
                out.status = SolverStatus::Failed;
                break;
            }
            if res <= tol {
                // Polish while the factor still fits (a solve, no
                // factorization): the step's leftover is quadratic in the
                // residual, so warm and cold starts end at the same
                // rounding-level point instead of anywhere below `tol`.
                let reusable = self.fresh && self.factored == self.weights;
                if !(reusable && res > 1e-3 * tol && polished < 2) {
                    out.status = SolverStatus::Solved;
                    break;
                }
                polished += 1;
            }
            // Stalled: no halving of the residual in STALL_STEPS steps, or
            // in FLOOR_STEPS exact steps.
            if res < 0.5 * best || res > STALL_RESIDUAL * b_scale {
                best = res;
                since_best = 0;
            } else {
                since_best += 1;
                if since_best >= STALL_STEPS {
                    break;
                }
            }
            let exact = self.fresh && self.factored == self.weights;
            if exact && res >= 0.5 * last_res && res <= FLOOR_RESIDUAL * tol {
                floor_steps += 1;
                if floor_steps >= FLOOR_STEPS {
                    break;
                }
            } else {
                floor_steps = 0;
            }
            last_res = res;
            let y_max = self.y.iter().fold(0.0f64, |a, y| a.max(y.abs()));
            if y_max > self.settings.multiplier_limit {
                out.status = SolverStatus::Failed;
                break;
            }
            if steps >= self.settings.max_iterations {
                break;
            }
            steps += 1;
            it += u32::from(self.factor(res / b_scale));
            self.newton(Rows::Grad);
            // Moves y (along the projected arc with bounded rows).
            let t = self.step();
            if t.is_infinite() {
                self.keep_ray();
            }
            if t <= 0.0 || !t.is_finite() {
                // No ascent left while the rows are violated (rounding, or
                // a degenerate frame), or an unbounded dual (infeasible).
                out.status = SolverStatus::Failed;
                break;
            }
            // The free values solve the step's system; after a shortened
            // step they are an estimate the next iteration replaces.
            self.f.copy_from_slice(&self.df);
            if !self.flat_step() {
                out.status = SolverStatus::Failed;
                break;
            }
        }
        out.iterations = it;
        self.write(out);
        // A failed frame's multipliers (grown along the infeasible ray)
        // would be a poor start for the next one.
        self.warm = out.status == SolverStatus::Solved;
        Ok(())
    }

    fn reset(&mut self) {
        self.warm = false;
    }

    fn warm_start(&mut self, y: &[f64], v: &[f64]) {
        let me = self.me;
        let fits = y.len() == me && v.len() == self.y.len() - me;
        if fits && y.iter().chain(v).all(|x| x.is_finite()) {
            self.y[..me].copy_from_slice(y);
            for (mu, v) in self.y[me..].iter_mut().zip(v) {
                *mu = -v;
            }
            self.f.fill(0.0);
            self.warm = true;
        }
    }
}
