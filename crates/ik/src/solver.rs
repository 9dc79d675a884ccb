//! The per-frame solver: constrained Levenberg-Marquardt on OpenSim's
//! objective.
//!
//! Unknowns `z` are the free coordinates ([`CoordinateMap`]); couplers are
//! eliminated. The objective is `G = |r(z)|^2 / 2` with residuals
//! `sqrt(w_i / W) (p_i(q) - o_i)` for the markers observed in the frame
//! (`W` the sum of their weights) and `sqrt(w_j) (q_j - ref_j)` for the
//! coordinate goals, so `G` is exactly Simbody's
//! `sum w_i |p_i - o_i|^2 / (2 W) + sum w_j (q_j - ref_j)^2 / 2`.
//!
//! **Open chains** (no welds or point constraints): each iteration solves
//! the damped Gauss-Newton step `(J^T J + lambda D) dz = -J^T r`, with
//! clamped coordinates at a bound whose gradient points out held (active
//! set) and the step clipped to the bounds.
//!
//! **Closed loops** are solved on the constraint manifold, a feasible
//! reduced-Hessian SQP step with Levenberg-Marquardt damping:
//!
//! ```text
//! dz = argmin g.dz + dz.(H_L + lambda D) dz / 2   over  E dz = 0
//! H_L = J^T J + sum_k nu_k d2c_k/dz2,   nu = least-squares multipliers
//! ```
//!
//! where `E` holds the active bounds, the loop rows and the degenerate
//! directions (below). The iterate is feasible, so there is no normal
//! step; the trial point is projected back onto `c = 0` by Gauss-Newton
//! with minimum-norm corrections, so every accepted iterate is feasible
//! and costs compare fairly. The constraint curvature
//! `sum nu_k d2c_k/dz2` (the derivative of the constraint Jacobian,
//! analytic from the joint transforms: [`LoopCurvature`]) is the term plain
//! Gauss-Newton with projection leaves out: the projection bends every
//! step along the curved loop and changes `G` by `nu . c''(dz, dz) / 2`,
//! which the model must predict or the iteration is only linear and
//! Levenberg-Marquardt's damping fights the projection. The markers' own
//! second derivatives stay out (Gauss-Newton), as for open chains.
//!
//! **Degenerate loop rows.** A weld between two chains that cannot each
//! produce the same relative twist loses rank: two mirror-symmetric
//! 5-degree-of-freedom arms (spherical shoulder, parallel elbow and wrist
//! hinges, the EHF&M lifting model) holding a welded box have a rank-5
//! weld all along a symmetric lift (singular value ratio ~1e-7). Along
//! that direction `u`, `u . c ~ kappa x^2`: first-order free, but the
//! feasible set is a band `|x| < sqrt(tolerance / kappa)` (~1e-6 rad)
//! and the least-squares multiplier `g . v / sigma` is huge. Gauss-Newton
//! in the first-order null space then steps along `x`, the projection
//! throws the point back across the band, and the iteration stalls
//! (before this: 2 of 216 frames converged on the EHF&M weld test). Here
//! such a direction (singular value below `WEAK` = 1e-5 of the largest) gets no
//! multiplier; the directions `x` it pins (the range of `d2(u . c)/dz2` on
//! the null space of the other held rows) are held, and the step moves
//! them to the centre of the band by Newton on that quadratic (dropped
//! for a retry when the markers prefer another point of the band).
//!
//! A step is accepted when it lowers `G` or, on closed loops, the
//! Lagrangian `G + nu . c` (`nu` of the current linearization); `lambda`
//! shrinks on success and grows on failure (or when `H_L + lambda D` is
//! not positive definite on the null space). The projection leaves the
//! loop closed only to its tolerance (~1e-12), and `G` alone moves by
//! `-nu . c` with that residual: at the end of a tight solve (accuracy
//! 1e-9 on the box lift) this noise, ~1e-20 in a cost of 1e-6, is larger
//! than the descent left, so acceptance was decided by rounding and the
//! stop with it (projected gradient 4.2e-9 or 5.8e-8 of the gradient,
//! depending only on the rounding of the constraint curvature). The
//! Lagrangian cancels the residual's first-order effect: 2.8e-9 to 7.0e-9
//! across four curvature evaluations. The model is rebuilt only at accepted points.
//! Convergence: an accepted (or rejected) step smaller than
//! `accuracy / 100` in every unknown (radians or metres).
//!
//! OpenSim hands the same problem to Simbody's `Assembler`
//! (`Simbody/src/Assembler.cpp`): the weighted marker error is the goal,
//! the constraints are equality conditions, and with any constraint the
//! `Optimizer` is IPOPT's interior point with a limited-memory
//! quasi-Newton Hessian (history 50, up to 3000 iterations), iterates
//! infeasible until the end. Our feasible iterates let every frame report
//! a loop closed to the tolerance whatever the stop, and the exact
//! constraint curvature (rather than a quasi-Newton estimate) with the
//! degenerate directions held converges in a few iterations.

use nalgebra::Vector3;

use msk_mechanics::kinematics::{self, Data};
use msk_model::model::Model;

use crate::basis::{gram_eigen, symmetric_eigen, RowBasis};
use crate::constraints::{max_abs, CoordinateMap, LoopConstraints, LoopCurvature, Role};
use crate::error::IkError;
use crate::tasks::{Target, Tasks};
use msk_mechanics::dense::{cholesky, cholesky_solve};

/// Relative singular value of the loop-constraint Jacobian below which a
/// constraint direction is degenerate (see [`Solver::linearize`]).
const WEAK: f64 = 1e-5;

/// Fill the pairs of the `m x m` row-major `a` from its columns: column
/// `j` counts if `computed[j]`; a pair with both columns is averaged,
/// with one it is copied, with none it is zero.
fn symmetrize(a: &mut [f64], m: usize, computed: &[bool]) {
    for i in 0..m {
        for j in 0..i {
            let (lo, up) = (a[i * m + j], a[j * m + i]);
            let v = match (computed[i], computed[j]) {
                (true, true) => 0.5 * (lo + up),
                (false, true) => lo,
                (true, false) => up,
                (false, false) => 0.0,
            };
            a[i * m + j] = v;
            a[j * m + i] = v;
        }
        if !computed[i] {
            a[i * m + i] = 0.0;
        }
    }
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// OpenSim's `accuracy` (default 1e-5); steps stop below `accuracy / 100`.
    pub accuracy: f64,
    /// Largest loop-constraint error (infinity norm, rad or m) accepted.
    pub constraint_tolerance: f64,
    /// Iteration limit per frame.
    pub max_iterations: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            accuracy: 1e-5,
            constraint_tolerance: 1e-10,
            max_iterations: 200,
        }
    }
}

/// How a frame ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameStatus {
    /// Converged.
    Converged,
    /// Hit the iteration limit (the pose is the best found).
    IterationLimit,
    /// The loop constraints could not be satisfied.
    CannotAssemble,
    /// No tracked marker is observed in the frame; nothing was solved.
    NoMarkers,
}

/// Summary of one solved frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameReport {
    /// Outcome.
    pub status: FrameStatus,
    /// Iterations used.
    pub iterations: usize,
    /// Objective `G` at the solution.
    pub cost: f64,
    /// Largest loop-constraint error (rad or m).
    pub constraint_error: f64,
    /// Markers observed in the frame.
    pub markers_observed: usize,
}

/// IK workspace for one model and task set; everything is sized once, so
/// solving a frame allocates nothing.
pub struct Solver<'m> {
    model: &'m Model,
    data: Data,
    /// The coordinate map (public for callers that need the roles).
    pub map: CoordinateMap,
    loops: LoopConstraints,
    tasks: Tasks,
    settings: Settings,
    m: usize,
    nres: usize,
    ncon: usize,
    z: Vec<f64>,
    z_trial: Vec<f64>,
    z_good: Vec<f64>,
    dz: Vec<f64>,
    q: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    active: Vec<bool>,
    observed: Vec<Vector3<f64>>,
    weight: Vec<f64>,
    present: Vec<bool>,
    target: Vec<f64>,
    spline_values: Vec<f64>,
    r: Vec<f64>,
    jr: Vec<f64>,
    jq: Vec<f64>,
    h: Vec<f64>,
    a: Vec<f64>,
    g: Vec<f64>,
    c: Vec<f64>,
    cz: Vec<f64>,
    /// Least-squares loop multipliers (zero along degenerate directions).
    nu: Vec<f64>,
    /// `nu . c` at `z` (the Lagrangian's constraint term there).
    nu_c: f64,
    /// Orthonormal basis of the held directions: active bounds, the
    /// non-degenerate loop-constraint directions, then the directions the
    /// degenerate ones pin.
    basis: RowBasis,
    held: Vec<f64>,
    /// `sum_k nu_k d2c_k/dz2` at `z` (row-major `m x m`).
    curvature: Vec<f64>,
    computed: Vec<bool>,
    loop_curvature: LoopCurvature,
    t: Vec<f64>,
    /// The constraint Jacobian without the active columns.
    cz_free: Vec<f64>,
    /// `C C^T` (then its eigenvalues) and its eigenvectors, `ncon x ncon`.
    s_nc: Vec<f64>,
    u_nc: Vec<f64>,
    /// Degenerate constraint directions (eigenvector indices) and, per
    /// such direction `u`, `u . c` at `z` differentiated once (`base`) and
    /// twice (`weak_hessian`, `m x m` each).
    weak: Vec<usize>,
    weak_base: Vec<f64>,
    weak_hessian: Vec<f64>,
    mm: Vec<f64>,
    mm_vectors: Vec<f64>,
    /// The step along the held degenerate directions onto the centre of
    /// the feasible band (zero along every other held direction).
    dz_normal: Vec<f64>,
    /// Whether the next step includes `dz_normal` (until one is rejected).
    centre: bool,
    /// Whether `dz_normal` is non-zero at this linearization.
    has_centre: bool,
    lambda: f64,
    has_solution: bool,
}

impl<'m> Solver<'m> {
    /// A solver for `model` tracking `tasks`.
    pub fn new(model: &'m Model, tasks: Tasks, settings: Settings) -> Result<Self, IkError> {
        let map = CoordinateMap::new(model)?;
        let loops = LoopConstraints::new(model);
        let m = map.nfree();
        let n = model.coordinates.len();
        let nres = 3 * tasks.markers.len() + tasks.coordinates.len();
        let ncon = loops.rows();
        let mut lower = vec![f64::NEG_INFINITY; m];
        let mut upper = vec![f64::INFINITY; m];
        for (i, &k) in map.free.iter().enumerate() {
            let c = &model.coordinates[k];
            if c.clamped {
                lower[i] = c.range[0].min(c.range[1]);
                upper[i] = c.range[1].max(c.range[0]);
            }
        }
        let nm = tasks.markers.len();
        let nsp = tasks.splines.as_ref().map_or(0, |s| s.len());
        let ntask = tasks.coordinates.len();
        let mut solver = Self {
            model,
            data: Data::new(model),
            map,
            loops,
            tasks,
            settings,
            m,
            nres,
            ncon,
            z: vec![0.0; m],
            z_trial: vec![0.0; m],
            z_good: vec![0.0; m],
            dz: vec![0.0; m],
            q: vec![0.0; n],
            lower,
            upper,
            active: vec![false; m],
            observed: vec![Vector3::zeros(); nm],
            weight: vec![0.0; nm],
            present: vec![false; nm],
            target: vec![0.0; ntask],
            spline_values: vec![0.0; nsp],
            r: vec![0.0; nres],
            jr: vec![0.0; nres * m],
            jq: vec![0.0; 3 * n],
            h: vec![0.0; m * m],
            a: vec![0.0; m * m],
            g: vec![0.0; m],
            c: vec![0.0; ncon],
            cz: vec![0.0; ncon * m],
            nu: vec![0.0; ncon],
            nu_c: 0.0,
            basis: RowBasis::new(m, 2 * m + ncon),
            held: vec![0.0; (2 * m + ncon) * m],
            curvature: vec![0.0; if ncon > 0 { m * m } else { 0 }],
            computed: vec![false; m],
            loop_curvature: LoopCurvature::new(model),
            t: vec![0.0; m],
            cz_free: vec![0.0; ncon * m],
            s_nc: vec![0.0; ncon * ncon],
            u_nc: vec![0.0; ncon * ncon],
            weak: Vec::with_capacity(ncon),
            weak_base: vec![0.0; ncon * m],
            weak_hessian: vec![0.0; if ncon > 0 { ncon * m * m } else { 0 }],
            mm: vec![0.0; if ncon > 0 { m * m } else { 0 }],
            mm_vectors: vec![0.0; if ncon > 0 { m * m } else { 0 }],
            dz_normal: vec![0.0; m],
            centre: false,
            has_centre: false,
            lambda: 1e-3,
            has_solution: false,
        };
        solver.reset_to_defaults();
        Ok(solver)
    }

    /// The tasks being tracked.
    pub fn tasks(&self) -> &Tasks {
        &self.tasks
    }

    /// Start the next frame from the model's default pose.
    pub fn reset_to_defaults(&mut self) {
        for (i, &k) in self.map.free.iter().enumerate() {
            let c = &self.model.coordinates[k];
            self.z[i] = c.default_value.clamp(self.lower[i], self.upper[i]);
        }
        self.has_solution = false;
    }

    /// Move the start of the next frame by up to `amplitude` (rad or m) in
    /// every unknown, pseudo-randomly from `seed` (a restart).
    pub fn perturb(&mut self, amplitude: f64, seed: &mut u64) {
        for i in 0..self.m {
            *seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (*seed >> 11) as f64 / (1u64 << 53) as f64;
            self.z[i] =
                (self.z[i] + amplitude * (2.0 * u - 1.0)).clamp(self.lower[i], self.upper[i]);
        }
    }

    /// Start the next frame from `q` (one value per coordinate).
    pub fn set_q(&mut self, q: &[f64]) {
        self.map.restrict(q, &mut self.z);
        self.has_solution = true;
    }

    /// Set the goals for time `t`: marker observations `frame` (the marker
    /// file's row, metres, NaN = missing) and the coordinate targets.
    pub fn set_frame(&mut self, t: f64, frame: &[[f64; 3]]) {
        for (i, task) in self.tasks.markers.iter().enumerate() {
            let o = Vector3::from(frame[task.column]);
            let finite = o.iter().all(|v| v.is_finite());
            self.observed[i] = if finite { o } else { Vector3::zeros() };
            self.weight[i] = if finite { task.weight } else { 0.0 };
            self.present[i] = finite;
        }
        if let Some(s) = &self.tasks.splines {
            s.eval_into(t, 0, &mut self.spline_values);
        }
        for (j, task) in self.tasks.coordinates.iter().enumerate() {
            self.target[j] = match task.target {
                Target::Constant(v) => v,
                Target::Spline(i) => self.spline_values[i],
            };
        }
        self.map.set_time(self.model, t);
    }

    /// Number of tracked markers observed in the current frame.
    pub fn markers_observed(&self) -> usize {
        self.present.iter().filter(|&&p| p).count()
    }

    /// Expand `z` into `q`, update the pose, and fill the residuals (and,
    /// if `jacobian`, their Jacobian). Returns the objective.
    fn evaluate(&mut self, use_trial: bool, jacobian: bool) -> f64 {
        let z = if use_trial { &self.z_trial } else { &self.z };
        self.map.expand(z, &mut self.q);
        kinematics::update_positions(self.model, &mut self.data, &self.q);
        let m = self.m;
        if jacobian {
            self.jr.fill(0.0);
        }
        let total: f64 = self.weight.iter().sum();
        let n = self.model.coordinates.len();
        for (i, task) in self.tasks.markers.iter().enumerate() {
            let rows = 3 * i..3 * i + 3;
            if self.weight[i] <= 0.0 || total <= 0.0 {
                self.r[rows].fill(0.0);
                continue;
            }
            let scale = (self.weight[i] / total).sqrt();
            let marker = &self.model.markers[task.marker];
            let p =
                kinematics::station_position(self.model, &self.data, marker.body, &marker.location);
            let e = (p - self.observed[i]) * scale;
            self.r[3 * i..3 * i + 3].copy_from_slice(e.as_slice());
            if jacobian {
                kinematics::station_jacobian(
                    self.model,
                    &self.data,
                    marker.body,
                    &marker.location,
                    &mut self.jq,
                );
                for k in 0..n {
                    if let Some(col) = self.map.column[k] {
                        let f = scale * self.map.factor[k];
                        if f != 0.0 {
                            for row in 0..3 {
                                self.jr[(3 * i + row) * m + col] += f * self.jq[3 * k + row];
                            }
                        }
                    }
                }
            }
        }
        let base = 3 * self.tasks.markers.len();
        for (j, task) in self.tasks.coordinates.iter().enumerate() {
            let sw = task.weight.max(0.0).sqrt();
            let k = task.coordinate;
            self.r[base + j] = sw * (self.q[k] - self.target[j]);
            if jacobian {
                if let Some(col) = self.map.column[k] {
                    self.jr[(base + j) * m + col] = sw * self.map.factor[k];
                }
            }
        }
        0.5 * self.r.iter().map(|v| v * v).sum::<f64>()
    }

    /// Project `z_trial` onto the loop constraints by Gauss-Newton with
    /// minimum-norm corrections, `dz = -sum_i a_i (u_i . c) / |a_i|^2`
    /// over the eigenvectors `u_i` of `C C^T` with `a_i = C^T u_i` (each
    /// `|a_i|` computed directly, not from the squared eigenvalue, so a
    /// singular value of 1e-7 keeps its digits). A degenerate direction
    /// (`|a_i|` below [`WEAK`] of the largest) is corrected only while its
    /// residual exceeds the tolerance: at the centre of its thin band
    /// `a_i` vanishes and a Newton step on what is left of `u_i . c`
    /// (second-order terms of the other directions) would jump far along
    /// the loop. Returns the final error.
    fn project(&mut self) -> f64 {
        let (m, nc) = (self.m, self.ncon);
        let tol = self.settings.constraint_tolerance;
        let mut err = f64::INFINITY;
        for _ in 0..50 {
            self.map.expand(&self.z_trial, &mut self.q);
            kinematics::update_positions(self.model, &mut self.data, &self.q);
            self.loops
                .evaluate(self.model, &self.data, &self.map, &mut self.c, &mut self.cz);
            let e = max_abs(&self.c);
            if e.is_nan() || (e >= err * 0.9 && e <= tol) {
                return e;
            }
            err = e;
            let largest = gram_eigen(&self.cz, nc, m, &mut self.s_nc, &mut self.u_nc);
            let mut moved = false;
            for i in 0..nc {
                let uc: f64 = (0..nc).map(|r| self.u_nc[r * nc + i] * self.c[r]).sum();
                // NaN counts as weak: never divided by.
                let weak = self.s_nc[i * nc + i].partial_cmp(&(WEAK * WEAK * largest))
                    != Some(std::cmp::Ordering::Greater);
                if uc.abs() <= if weak { tol } else { tol * 1e-2 } {
                    continue;
                }
                for (k, a) in self.t.iter_mut().enumerate() {
                    *a = (0..nc)
                        .map(|r| self.u_nc[r * nc + i] * self.cz[r * m + k])
                        .sum();
                }
                let norm2: f64 = self.t.iter().map(|a| a * a).sum();
                if norm2.is_nan() || norm2 <= 0.0 {
                    continue;
                }
                let f = uc / norm2;
                for (z, &a) in self.z_trial.iter_mut().zip(&self.t) {
                    *z -= f * a;
                }
                moved = true;
            }
            if !moved {
                return e;
            }
        }
        self.map.expand(&self.z_trial, &mut self.q);
        kinematics::update_positions(self.model, &mut self.data, &self.q);
        self.loops.residual(&self.data, &mut self.c);
        max_abs(&self.c)
    }

    /// Solve the current frame starting from the current pose.
    pub fn solve(&mut self) -> FrameReport {
        let observed = self.markers_observed();
        if observed == 0 {
            return FrameReport {
                status: FrameStatus::NoMarkers,
                iterations: 0,
                cost: f64::NAN,
                constraint_error: f64::NAN,
                markers_observed: 0,
            };
        }
        let m = self.m;
        self.z_good.copy_from_slice(&self.z);
        let mut constraint_error = 0.0;
        if self.ncon > 0 {
            self.z_trial.copy_from_slice(&self.z);
            constraint_error = self.project();
            self.z.copy_from_slice(&self.z_trial);
        }
        let mut cost = self.evaluate(false, true);
        let mut status = FrameStatus::IterationLimit;
        let step_tol = self.settings.accuracy * 1e-2;
        self.lambda = if self.has_solution { 1e-6 } else { 1e-3 };
        let mut iterations = 0;
        // The model (normal equations, constraint basis and curvature) is
        // built once per accepted point; a rejected step only changes the
        // damping.
        let mut linearized = false;
        while iterations < self.settings.max_iterations {
            iterations += 1;
            if !linearized {
                self.linearize();
                linearized = true;
            }
            if !self.step() {
                self.lambda *= 10.0;
                if self.lambda > 1e12 {
                    break;
                }
                continue;
            }
            for i in 0..m {
                self.z_trial[i] = (self.z[i] + self.dz[i]).clamp(self.lower[i], self.upper[i]);
            }
            let trial_error = if self.ncon > 0 { self.project() } else { 0.0 };
            let trial_cost = self.evaluate(true, false);
            // The Lagrangian, not `G`: see the module docs (on open chains
            // `nu` is empty and this is `G`).
            let trial_merit = trial_cost + self.multiplied_residual();
            let step = self
                .z_trial
                .iter()
                .zip(&self.z)
                .fold(0.0f64, |a, (t, z)| a.max((t - z).abs()));
            let feasible = trial_error <= self.settings.constraint_tolerance
                || trial_error <= constraint_error;
            if trial_merit.is_finite() && trial_merit <= cost + self.nu_c && feasible {
                std::mem::swap(&mut self.z, &mut self.z_trial);
                cost = trial_cost;
                constraint_error = trial_error;
                self.lambda = (self.lambda * 0.2).max(1e-12);
                if step < step_tol {
                    status = FrameStatus::Converged;
                    break;
                }
                self.evaluate(false, true);
                linearized = false;
            } else {
                if step < step_tol {
                    // No descent left at the resolution asked for.
                    status = FrameStatus::Converged;
                    break;
                }
                if self.centre {
                    // Retry at this damping without the move to the
                    // centre of the thin band: within the band the markers
                    // may prefer another point, which is as feasible.
                    self.centre = false;
                    continue;
                }
                self.centre = self.has_centre;
                self.lambda *= 10.0;
                if self.lambda > 1e12 {
                    break;
                }
            }
        }
        // Leave q, the pose and the residuals at the accepted point.
        cost = self.evaluate(false, false);
        if self.ncon > 0 {
            self.loops.residual(&self.data, &mut self.c);
            constraint_error = max_abs(&self.c);
            if constraint_error > self.settings.constraint_tolerance {
                status = FrameStatus::CannotAssemble;
                // Keep the last good pose as the next frame's start.
                self.z.copy_from_slice(&self.z_good);
            }
        }
        if status != FrameStatus::CannotAssemble {
            self.has_solution = true;
        }
        FrameReport {
            status,
            iterations,
            cost,
            constraint_error,
            markers_observed: observed,
        }
    }

    /// `H = J^T J`, `g = J^T r`, and the active bound set.
    fn normal_equations(&mut self) {
        let m = self.m;
        self.h.fill(0.0);
        self.g.fill(0.0);
        for row in 0..self.nres {
            let jrow = &self.jr[row * m..(row + 1) * m];
            let rv = self.r[row];
            if rv == 0.0 && jrow.iter().all(|&v| v == 0.0) {
                continue;
            }
            for i in 0..m {
                let ji = jrow[i];
                if ji == 0.0 {
                    continue;
                }
                self.g[i] += ji * rv;
                for (h, &jj) in self.h[i * m..=i * m + i].iter_mut().zip(jrow) {
                    *h += ji * jj;
                }
            }
        }
        for i in 0..m {
            for j in 0..i {
                self.h[j * m + i] = self.h[i * m + j];
            }
            self.active[i] = (self.z[i] <= self.lower[i] && self.g[i] > 0.0)
                || (self.z[i] >= self.upper[i] && self.g[i] < 0.0);
        }
        if self.ncon > 0 {
            self.loops
                .evaluate(self.model, &self.data, &self.map, &mut self.c, &mut self.cz);
        }
    }

    /// Damped step into `dz`; false if the system could not be factored at
    /// this damping.
    fn step(&mut self) -> bool {
        if self.ncon > 0 {
            return self.constrained_step();
        }
        let m = self.m;
        let max_diag = (0..m)
            .map(|i| self.h[i * m + i])
            .fold(0.0f64, f64::max)
            .max(1e-12);
        self.a.copy_from_slice(&self.h);
        for i in 0..m {
            let d = self.h[i * m + i].max(1e-6 * max_diag);
            self.a[i * m + i] += self.lambda * d + 1e-12 * max_diag;
        }
        for i in 0..m {
            if self.active[i] {
                for j in 0..m {
                    self.a[i * m + j] = 0.0;
                    self.a[j * m + i] = 0.0;
                }
                self.a[i * m + i] = 1.0;
            }
        }
        if !cholesky(&mut self.a, m) {
            return false;
        }
        for i in 0..m {
            self.dz[i] = if self.active[i] { 0.0 } else { -self.g[i] };
        }
        cholesky_solve(&self.a, m, &mut self.dz);
        true
    }

    /// The normal equations at `z` and, with loop constraints, the held
    /// directions, the multipliers and the constraint curvature (see
    /// [`Self::constrained_step`]).
    ///
    /// The loop rows are split by the eigen-decomposition of `C C^T` (on
    /// the unknowns not held at a bound): a direction `u` with singular
    /// value below [`WEAK`] of the largest is degenerate, `u . c` vanishing
    /// to second order only. Two mirror-symmetric 5-degree-of-freedom
    /// arms holding a welded box are like this all along a symmetric
    /// lift: each arm misses the same relative twist, so the weld's six
    /// rows have rank five (singular value ratio ~1e-7) and `u . c ~
    /// kappa x^2` pins the coordinates `x` in the range of its Hessian on
    /// the null space. Those directions are held (the feasible set is thin
    /// there, of width `sqrt(tolerance / kappa)`), and `u` gets no
    /// multiplier (it would be `g . v / sigma`: huge and meaningless).
    fn linearize(&mut self) {
        self.normal_equations();
        let (m, nc) = (self.m, self.ncon);
        if nc == 0 {
            return;
        }
        for (k, row) in self.cz_free.chunks_exact_mut(m).enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = if self.active[j] {
                    0.0
                } else {
                    self.cz[k * m + j]
                };
            }
        }
        let largest = gram_eigen(&self.cz_free, nc, m, &mut self.s_nc, &mut self.u_nc);
        let mut k = 0;
        for i in 0..m {
            if self.active[i] {
                let row = &mut self.held[k * m..(k + 1) * m];
                row.fill(0.0);
                row[i] = 1.0;
                k += 1;
            }
        }
        self.nu.fill(0.0);
        self.weak.clear();
        for i in 0..nc {
            let e = self.s_nc[i * nc + i];
            if e.is_nan() || e <= WEAK * WEAK * largest {
                self.weak.push(i);
                continue;
            }
            // Row u_i^T C' and the least-squares multiplier along it.
            let row = &mut self.held[k * m..(k + 1) * m];
            row.fill(0.0);
            for r in 0..nc {
                let u = self.u_nc[r * nc + i];
                for (x, &c) in row.iter_mut().zip(&self.cz_free[r * m..(r + 1) * m]) {
                    *x += u * c;
                }
            }
            let mu = -row.iter().zip(&self.g).map(|(a, b)| a * b).sum::<f64>() / e;
            for r in 0..nc {
                self.nu[r] += self.u_nc[r * nc + i] * mu;
            }
            k += 1;
        }
        self.nu_c = self.multiplied_residual();
        self.constraint_curvature();
        self.dz_normal.fill(0.0);
        self.centre = false;
        self.has_centre = false;
        if !self.weak.is_empty() {
            self.basis.factor(&self.held, k);
            let floor = 1e-6 * largest.sqrt();
            for w in 0..self.weak.len() {
                self.mm
                    .copy_from_slice(&self.weak_hessian[w * m * m..(w + 1) * m * m]);
                self.basis.reduce_matrix(&mut self.mm, 0.0, &mut self.t);
                symmetric_eigen(&mut self.mm, m, &mut self.mm_vectors);
                let top = (0..m)
                    .map(|j| self.mm[j * m + j].abs())
                    .fold(0.0f64, f64::max);
                if top <= floor {
                    continue;
                }
                let gradient = &self.weak_base[w * m..(w + 1) * m];
                for j in 0..m {
                    let curvature = self.mm[j * m + j];
                    if curvature.abs() > 1e-4 * top && k < 2 * m + nc {
                        let mut along = 0.0;
                        for (i, &gi) in gradient.iter().enumerate() {
                            let e = self.mm_vectors[i * m + j];
                            self.held[k * m + i] = e;
                            along += e * gi;
                        }
                        // Newton on the quadratic model of `u . c` along
                        // `e` (the doubled step of a double root), capped.
                        let d = (-along / curvature).clamp(-1e-2, 1e-2);
                        for i in 0..m {
                            self.dz_normal[i] += d * self.mm_vectors[i * m + j];
                        }
                        self.has_centre |= d != 0.0;
                        self.centre = self.has_centre;
                        k += 1;
                    }
                }
            }
        }
        self.basis.factor(&self.held, k);
    }

    /// `nu . c` with the residual in `c`.
    fn multiplied_residual(&self) -> f64 {
        self.nu.iter().zip(&self.c).map(|(a, b)| a * b).sum()
    }

    /// `sum_k nu_k d2c_k/dz2` into `curvature`, and `d2(u . c)/dz2` for
    /// each degenerate direction `u`, from the derivative of the
    /// constraint Jacobian at `z` ([`LoopCurvature`]; the pose and the map
    /// are at `z`). Only the unknowns that move the loop count (columns of
    /// `C` above `1e-6` of the largest): the others, such as the trunk
    /// carrying a whole closed chain, change `C` only in proportion to
    /// `c`, which is zero here, and a pair with one of them takes the
    /// other's column (see [`symmetrize`]).
    fn constraint_curvature(&mut self) {
        let (m, nc, nw) = (self.m, self.ncon, self.weak.len());
        let column_norm = |cz: &[f64], j: usize| -> f64 {
            (0..nc)
                .map(|k| cz[k * m + j] * cz[k * m + j])
                .sum::<f64>()
                .sqrt()
        };
        let largest = (0..m)
            .map(|j| column_norm(&self.cz, j))
            .fold(0.0f64, f64::max);
        for j in 0..m {
            self.computed[j] = column_norm(&self.cz, j) > 1e-6 * largest;
        }
        for i in 0..m {
            for (w, &e) in self.weak.iter().enumerate() {
                self.weak_base[w * m + i] = (0..nc)
                    .map(|k| self.u_nc[k * nc + e] * self.cz[k * m + i])
                    .sum();
            }
        }
        let (nu, u_nc, weak) = (&self.nu, &self.u_nc, &self.weak);
        let (model, data, map, q) = (self.model, &self.data, &self.map, &self.q);
        self.loop_curvature.evaluate(
            &self.loops,
            model,
            data,
            map,
            q,
            |_, r| nu[r],
            1,
            &mut self.curvature,
        );
        self.loop_curvature.evaluate(
            &self.loops,
            model,
            data,
            map,
            q,
            |w, r| u_nc[r * nc + weak[w]],
            nw,
            &mut self.weak_hessian[..nw * m * m],
        );
        let computed = &self.computed;
        for w in 0..=nw {
            let mat = if w == nw {
                &mut self.curvature[..]
            } else {
                &mut self.weak_hessian[w * m * m..(w + 1) * m * m]
            };
            symmetrize(mat, m, computed);
        }
    }

    /// The damped SQP step on the loop constraints: `dz` in the null space
    /// of the held directions (active bounds, loop rows, degenerate
    /// directions) minimising `g.dz + dz.(H_L + lambda D) dz / 2` with
    /// `H_L = J^T J + sum nu_k d2c_k/dz2`, the Hessian of the Lagrangian
    /// with the markers' own second derivatives left out (Gauss-Newton).
    /// The iterate is feasible, so there is no normal step: the
    /// projection that follows restores `c = 0` to second order. False
    /// when `H_L + lambda D` is not positive definite on the null space
    /// (the damping must grow).
    fn constrained_step(&mut self) -> bool {
        let m = self.m;
        let max_diag = (0..m)
            .map(|i| self.h[i * m + i])
            .fold(0.0f64, f64::max)
            .max(1e-12);
        for ((a, &h), &k) in self.a.iter_mut().zip(&self.h).zip(&self.curvature) {
            *a = h + k;
        }
        for i in 0..m {
            let d = self.h[i * m + i].max(1e-6 * max_diag);
            self.a[i * m + i] += self.lambda * d + 1e-12 * max_diag;
        }
        if !self.centre {
            self.dz_normal.fill(0.0);
        }
        for i in 0..m {
            let ad: f64 = (0..m).map(|j| self.a[i * m + j] * self.dz_normal[j]).sum();
            self.dz[i] = -self.g[i] - ad;
        }
        self.basis.project_out(&mut self.dz);
        let scale = (0..m)
            .map(|i| self.a[i * m + i].abs())
            .fold(0.0f64, f64::max)
            .max(1e-12);
        self.basis.reduce_matrix(&mut self.a, scale, &mut self.t);
        if !cholesky(&mut self.a, m) {
            return false;
        }
        cholesky_solve(&self.a, m, &mut self.dz);
        self.basis.project_out(&mut self.dz);
        for (d, &n) in self.dz.iter_mut().zip(&self.dz_normal) {
            *d += n;
        }
        true
    }

    /// Coordinates at the current solution (radians or metres).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Per marker in use: squared distance model to observation at the
    /// current solution (0 for a marker missing in the frame, as Simbody
    /// reports it).
    pub fn squared_marker_errors(&self, out: &mut [f64]) {
        for (i, task) in self.tasks.markers.iter().enumerate() {
            let marker = &self.model.markers[task.marker];
            let p =
                kinematics::station_position(self.model, &self.data, marker.body, &marker.location);
            out[i] = if self.present[i] {
                (p - self.observed[i]).norm_squared()
            } else {
                0.0
            };
        }
    }

    /// Per marker in use: its model location in ground at the current solution.
    pub fn marker_locations(&self, out: &mut [Vector3<f64>]) {
        for (i, task) in self.tasks.markers.iter().enumerate() {
            let marker = &self.model.markers[task.marker];
            out[i] =
                kinematics::station_position(self.model, &self.data, marker.body, &marker.location);
        }
    }

    /// Largest coupler error at the current solution.
    pub fn coupler_error(&self) -> f64 {
        self.map.coupler_error(&self.q)
    }

    /// Whether coordinate `k` is an unknown of the solver.
    pub fn is_free(&self, k: usize) -> bool {
        matches!(self.map.roles[k], Role::Free(_))
    }
}
