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
//! Two step computations share this solver's state and its accept/reject
//! loop ([`Solver::solve`]):
//!
//! - [`open_chain`]: no welds or point constraints; the damped
//!   Gauss-Newton step with an active set of bounds.
//! - [`closed_loop`]: welds and point constraints; a feasible
//!   reduced-Hessian SQP step on the constraint manifold, with the
//!   constraint curvature and degenerate loop directions held.
//!
//! A step is accepted when it lowers `G` or, on closed loops, the
//! Lagrangian `G + nu . c`; `lambda` shrinks on success and grows on
//! failure (or when the damped Hessian is not positive definite on the
//! null space). The model is rebuilt only at accepted points.
//! Convergence: an accepted (or rejected) step smaller than
//! `accuracy / 100` in every unknown (radians or metres).
//!
//! OpenSim hands the same problem to Simbody's `Assembler`
//! (`Simbody/src/Assembler.cpp`): the weighted marker error is the goal,
//! the constraints are equality conditions, and with any constraint the
//! `Optimizer` is IPOPT's interior point with a limited-memory
//! quasi-Newton Hessian (history 50, up to 3000 iterations), iterates
//! infeasible until the end. Feasible iterates here let every frame report
//! a loop closed to the tolerance whatever the stop, and the exact
//! constraint curvature (rather than a quasi-Newton estimate) with the
//! degenerate directions held converges in a few iterations.

mod closed_loop;
mod open_chain;

use nalgebra::Vector3;

use msk_mechanics::kinematics::{self, Data};
use msk_model::model::Model;

use crate::basis::{gram_eigen, symmetric_eigen, RowBasis};
use crate::constraints::{max_abs, CoordinateMap, LoopConstraints, LoopCurvature, Role};
use crate::error::IkError;
use crate::tasks::{Target, Tasks};
use msk_mechanics::dense::envelope::{cholesky, cholesky_solve, envelope};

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
    /// First nonzero column of each row of the factored matrix.
    first: Vec<usize>,
    /// Coordinates on a marker's chain (its nonzero Jacobian columns).
    touched: Vec<usize>,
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
            first: vec![0; m],
            touched: Vec::with_capacity(n),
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
                // kinematics::station_jacobian's columns, visited along the
                // marker's chain only (the coordinates off it have zero
                // columns), in increasing coordinate order as a pass over
                // all of them adds them; `jq` is zero off the visit.
                let (model, data) = (self.model, &self.data);
                self.touched.clear();
                let mut b = marker.body;
                while let Some(j) = model.bodies[b].joint {
                    let origin = data.joint_origin[j];
                    for c in data.joint_columns[j].clone() {
                        let w = &data.column_angular[c];
                        let v = data.column_linear[c] + w.cross(&(p - origin));
                        let k = data.column_coordinate[c];
                        for r in 0..3 {
                            self.jq[3 * k + r] += v[r];
                        }
                        self.touched.push(k);
                    }
                    b = model.joints[j].parent_frame.body;
                }
                self.touched.sort_unstable();
                self.touched.dedup();
                for &k in &self.touched {
                    if let Some(col) = self.map.column[k] {
                        let f = scale * self.map.factor[k];
                        if f != 0.0 {
                            for row in 0..3 {
                                self.jr[(3 * i + row) * m + col] += f * self.jq[3 * k + row];
                            }
                        }
                    }
                    self.jq[3 * k..3 * k + 3].fill(0.0);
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
