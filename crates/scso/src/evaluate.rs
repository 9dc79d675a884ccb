//! One frame of a model: msk-so fills the static-optimization rows
//! ([`msk_so::ModelSo::fill`]: kinematics, inverse dynamics, moment arms,
//! optimal forces, constraint forces); this module adds the stability rows
//! from the same kinematics (GS from the current muscle paths, EW from the
//! included bodies and loads), solves SO (the reference), and, unless
//! SO's solution already meets every row, the stability-relaxed problem
//! (by msk-so's dual solver with bounded stability multipliers,
//! [`crate::active_set`], else the interior
//! point): it is SCSO's solution when stability can be met and the
//! least-violating one when it cannot.

use msk_mechanics::kinematics::Data;
use msk_model::model::BodyIndex;
use msk_so::{
    FrameData, FrameOutcome, FrameSolver, FrameStatus, Problem, SoWorkspace, Solver, SolverChoice,
    SolverStatus,
};
use nalgebra::Vector3;
use std::time::Instant;

use crate::active_set::{StabilityActiveSet, Start};
use crate::error::ScsoError;
use crate::geometry::{crossing, external_work, geometric_stability, joint_axes, InclusionSets};
use crate::solvers::{active_set, relaxed_solver, scso_solver, WarmStart};
use crate::system::ScsoSystem;

/// Status of a frame's SCSO solution (the stability file's status column).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScsoStatus {
    /// Stability and equilibrium met.
    Solved,
    /// Equilibrium met, stability not reachable within the activation
    /// bounds: the least-violating solution.
    StabilityInfeasible,
    /// Equilibrium itself not reachable (SO's infeasible case): the
    /// least-violating solution, equilibrium first.
    EquilibriumInfeasible,
    /// The solver failed.
    Failed,
}

impl ScsoStatus {
    /// Code written to the files (0, 1, 2, 3 in declaration order).
    pub fn code(self) -> f64 {
        match self {
            Self::Solved => 0.0,
            Self::StabilityInfeasible => 1.0,
            Self::EquilibriumInfeasible => 2.0,
            Self::Failed => 3.0,
        }
    }
}

/// Per-thread workspace and the results of the last frame.
pub struct Workspace {
    so_ws: SoWorkspace,
    incl: InclusionSets,
    /// The frame's point forces of the external loads, in ground:
    /// `(body, point, force)`.
    point_forces: Vec<(BodyIndex, Vector3<f64>, Vector3<f64>)>,
    centre: Vec<Vector3<f64>>,
    axis: Vec<Vector3<f64>>,
    so_solver: FrameSolver,
    scso_solver: Box<dyn Solver>,
    /// The dual solver with bounded stability multipliers (p = 2, dual solver
    /// chosen or left to msk-so): tried first, the relaxed problem's
    /// interior point when it does not finish.
    active: Option<StabilityActiveSet>,
    /// The relaxed problem's solvers, tried in order (clarabel after).
    relaxed_main: Vec<Box<dyn Solver>>,
    relaxed_solver: FrameSolver,
    /// The SCSO frame of the last evaluation.
    pub frame: FrameData,
    relaxed_frame: FrameData,
    /// External work per stability row.
    pub ew: Vec<f64>,
    /// SO outcome.
    pub so: FrameOutcome,
    /// SCSO outcome (of the relaxed problem when stability was infeasible;
    /// then only its variables of the SCSO problem are meaningful).
    pub scso: FrameOutcome,
    relaxed: FrameOutcome,
    so_activation: Vec<f64>,
    /// SCSO activations.
    pub scso_activation: Vec<f64>,
    /// Status of the SCSO solution.
    pub status: ScsoStatus,
    /// Margins `S` of the SO solution per row.
    pub so_margin: Vec<f64>,
    /// Margins `S` of the SCSO solution per row.
    pub scso_margin: Vec<f64>,
    /// Per row: how far the SCSO solution falls short of its level (0 when
    /// met).
    pub deficit: Vec<f64>,
    /// Take SO's solution as SCSO's without solving when it already meets
    /// every stability row (exact: SCSO's feasible set is a subset of SO's
    /// and the objective is strictly convex, so SO's optimum is SCSO's).
    /// On by default; off makes every frame go through the SCSO solver.
    pub reuse_stable_so: bool,
    /// Solve SO too (the reference of the stability file's SO columns and
    /// of [`Workspace::reuse_stable_so`]). On by default; off leaves
    /// [`Workspace::so`] and the SO margins unset (NaN), for runs that want
    /// SCSO alone.
    pub so_reference: bool,
    time: f64,
    /// Relaxed problems the structured interior point did not finish
    /// (solved by clarabel instead), since the workspace was made.
    pub clarabel_solves: usize,
    /// Where the SCSO solve starts (solvers with warm starts only).
    pub warm_start: WarmStart,
    /// Use the bounded dual solver when there is one (on by default; off
    /// sends every frame to the relaxed problem's interior point, for
    /// comparisons).
    pub use_active_set: bool,
    /// Frames the bounded dual solver did not finish (then the relaxed
    /// problem's interior point), since the workspace was made.
    pub active_fallbacks: usize,
    /// Dual solves of SCSO's problem (one per frame that SO's solution
    /// does not settle, two where the cap was lifted to check a small
    /// deficit), since the workspace was made.
    pub active_solves: u64,
    /// Stability-infeasible frames proven so by an earlier frame's
    /// infeasibility ray instead of a solve with the cap lifted
    /// ([`StabilityActiveSet::ray_proves_infeasible`]), since the
    /// workspace was made.
    pub ray_proofs: u64,
    /// Zero stability multipliers (SO's start has none).
    zero_v: Vec<f64>,
    /// Accumulate [`Workspace::times`] (off by default: a clock read per
    /// part and frame).
    pub profile: bool,
    /// Where the frames' time went while [`Workspace::profile`] was on.
    pub times: PartTimes,
}

/// Wall time (s) of each part of SCSO's frames, summed over frames.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PartTimes {
    /// msk-so's fill (kinematics, inverse dynamics, paths, moment arms).
    pub so_fill: f64,
    /// Joint axes, the stability paths and GS.
    pub geometry: f64,
    /// The inclusion sets and EW.
    pub external_work: f64,
    /// SO's reference solve.
    pub so_solve: f64,
    /// The SCSO (relaxed, then possibly SCSO) solve and the copies around
    /// it.
    pub scso_solve: f64,
    /// Frames filled.
    pub frames: usize,
}

/// Each stability row's joint centre and axis (in ground) at the state in
/// `kin`.
fn set_axes(
    system: &ScsoSystem<'_>,
    kin: &Data,
    centre: &mut [Vector3<f64>],
    axis: &mut [Vector3<f64>],
) {
    for (k, row) in system.spec.rows.iter().enumerate() {
        let (c, axes) = joint_axes(kin, row.joint, system.spec.axis_frame);
        centre[k] = c;
        axis[k] = axes.column(row.axis.index()).into_owned();
    }
}

/// Seconds since `t0` when profiling, else 0 (no clock read).
fn lap(t0: Option<Instant>) -> f64 {
    t0.map_or(0.0, |t| t.elapsed().as_secs_f64())
}

/// Relative size (of `1 + |EW|`) above which a stability slack of the
/// relaxed problem is a deficit rather than rounding.
pub const SLACK_TOLERANCE: f64 = 1e-6;

/// Relative tolerance of a stability row (of `1 + |EW|`): margins within
/// it count as met, for SO's solution as for SCSO's.
pub const ROW_TOLERANCE: f64 = 1e-9;

impl Workspace {
    /// A workspace for `system`; `solver` and `penalty` as in
    /// [`FrameSolver::new`] (the equilibrium fallback's cost per unit).
    pub fn new(
        system: &ScsoSystem<'_>,
        solver: SolverChoice,
        penalty: f64,
    ) -> Result<Self, ScsoError> {
        let nrows = system.spec.rows.len();
        let n = system.n_actuators();
        let so_p = system.so.system().problem();
        Ok(Self {
            so_ws: system.so.workspace()?,
            incl: InclusionSets::new(system.model()),
            point_forces: Vec::with_capacity(system.loads.len()),
            centre: vec![Vector3::zeros(); nrows],
            axis: vec![Vector3::zeros(); nrows],
            so_solver: FrameSolver::new(so_p, solver, penalty)?,
            scso_solver: scso_solver(&system.scso, solver)?,
            active: active_set(system, solver),
            relaxed_main: relaxed_solver(&system.relaxed, solver)?,
            // Clarabel's homogeneous embedding takes the frames the
            // structured solver does not finish (and the equilibrium
            // fallback when equilibrium itself cannot be met).
            relaxed_solver: FrameSolver::new(&system.relaxed, SolverChoice::Clarabel, penalty)?,
            frame: system.scso.frame(),
            relaxed_frame: system.relaxed.frame(),
            ew: vec![0.0; nrows],
            so: FrameOutcome::new(so_p),
            scso: FrameOutcome::new(&system.scso),
            relaxed: FrameOutcome::new(&system.relaxed),
            so_activation: vec![0.0; n],
            scso_activation: vec![0.0; n],
            status: ScsoStatus::Failed,
            so_margin: vec![0.0; nrows],
            scso_margin: vec![0.0; nrows],
            deficit: vec![0.0; nrows],
            reuse_stable_so: true,
            so_reference: true,
            time: 0.0,
            clarabel_solves: 0,
            warm_start: WarmStart::default(),
            use_active_set: true,
            active_fallbacks: 0,
            active_solves: 0,
            ray_proofs: 0,
            zero_v: vec![0.0; nrows],
            profile: false,
            times: PartTimes::default(),
        })
    }

    /// Fill the SO and SCSO frames (and EW) at time `t` and state
    /// `q, qdot, qddot`. GS is computed from the paths msk-so evaluates for
    /// its moment arms ([`msk_so::ModelSo::fill_with`]): one path
    /// evaluation per muscle and frame.
    pub fn fill(
        &mut self,
        system: &ScsoSystem<'_>,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        qddot: &[f64],
    ) -> Result<(), ScsoError> {
        self.time = t;
        let profile = self.profile;
        let t0 = profile.then(Instant::now);
        let mut geometry = 0.0;
        let mut axes_ready = false;
        let Self {
            so_ws,
            centre,
            axis,
            frame,
            ..
        } = self;
        system
            .so
            .fill_with(so_ws, t, q, qdot, qddot, |i, kin, state| {
                let Some(slot) = system.muscle_slot[i] else {
                    return;
                };
                let t1 = profile.then(Instant::now);
                if !axes_ready {
                    set_axes(system, kin, centre, axis);
                    axes_ready = true;
                }
                for &(k, e) in &system.muscle_entries[slot].1 {
                    let side = &system.topology.child_side[system.spec.rows[k].joint];
                    let gs = match crossing(state.points, state.bodies, side) {
                        Some(x) => geometric_stability(
                            &x,
                            &centre[k],
                            &axis[k],
                            system.spec.q[i],
                            state.length,
                        ),
                        None => 0.0,
                    };
                    // Coincident path points give NaN directions; such a
                    // muscle stores nothing about the axis. The optimal force
                    // is known once msk-so has the path: applied below.
                    frame.set_ineq(e, if gs.is_finite() { -gs } else { 0.0 });
                }
                geometry += lap(t1);
            })?;
        let t1 = profile.then(Instant::now);
        if !axes_ready {
            set_axes(system, so_ws.kinematics(), centre, axis);
        }
        for (i, entries) in &system.muscle_entries {
            let f_opt = so_ws.optimal_force[*i];
            for &(_, e) in entries {
                frame.ineq[e.0] *= f_opt;
            }
        }
        system.scso_frame(&so_ws.frame, frame);
        geometry += lap(t1);
        self.times.so_fill += lap(t0) - geometry;
        self.times.geometry += geometry;
        let t0 = profile.then(Instant::now);
        self.external_work(system);
        for (k, row) in system.spec.rows.iter().enumerate() {
            self.frame.h[k] = -(self.ew[k] + row.level);
        }
        self.times.external_work += lap(t0);
        self.times.frames += 1;
        Ok(())
    }

    /// EW of every row. Rows come grouped by joint (spec order), and a
    /// joint's axes share its inclusion set, the included mass `M` and
    /// mass moment `sum m p` (EW is linear in the load point, so gravity
    /// on the included bodies is one force `M g` at their mass centre).
    fn external_work(&mut self, system: &ScsoSystem<'_>) {
        let model = system.model();
        let kin = self.so_ws.kinematics();
        self.incl.update_heights(model, kin);
        let g = model.gravity;
        // The loads once per frame (their splines are the costly part),
        // for every joint's inclusion set.
        self.point_forces.clear();
        let forces = &mut self.point_forces;
        system
            .loads
            .for_each_point_force(self.time, kin, |b, p, f| forces.push((b, *p, *f)));
        let rows = &system.spec.rows;
        let mut k0 = 0;
        while k0 < rows.len() {
            let joint = rows[k0].joint;
            let k1 = k0 + rows[k0..].iter().take_while(|r| r.joint == joint).count();
            self.incl.select(model, &system.topology, joint);
            let (mass, moment) = self.incl.included_mass();
            for k in k0..k1 {
                let (c, u) = (&self.centre[k], &self.axis[k]);
                self.ew[k] = external_work(&g, &moment, &(c * mass), u);
            }
            for (b, p, f) in &self.point_forces {
                if self.incl.included[*b] {
                    for k in k0..k1 {
                        self.ew[k] += external_work(f, p, &self.centre[k], &self.axis[k]);
                    }
                }
            }
            k0 = k1;
        }
    }

    /// Forget the solvers' warm starts: the next frame starts cold, as a
    /// chunk's first frame does in [`msk_so::ModelSo::run`].
    pub fn reset(&mut self) {
        self.so_solver.reset();
        if let Some(a) = self.active.as_mut() {
            a.reset();
        }
        self.scso_solver.reset();
        for s in self.relaxed_main.iter_mut() {
            s.reset();
        }
        self.relaxed_solver.reset();
    }

    /// Solve SO and SCSO for the filled frame; fills activations, status,
    /// margins and deficits.
    ///
    /// SO's solution is SCSO's when it meets every row. Otherwise the
    /// relaxed problem (an exact penalty; the bounded dual solver first, the
    /// interior point when that does not finish) decides the frame:
    /// its slacks are zero exactly when it is SCSO's solution (slack cost
    /// above every stability multiplier), and its total slack can exceed
    /// [`ScsoSystem::penalty_bound`] only when stability is truly
    /// unreachable. A slack between the two is resolved by solving SCSO
    /// itself.
    pub fn solve(&mut self, system: &ScsoSystem<'_>) -> Result<(), ScsoError> {
        let sys = system.so.system();
        let t0 = self.profile.then(Instant::now);
        if self.so_reference {
            self.so_solver.solve(&self.so_ws.frame, &mut self.so)?;
            system.margins(
                &self.frame,
                &self.ew,
                &self.so.solution.x,
                &mut self.so_margin,
            );
        } else {
            self.so.status = FrameStatus::Failed;
            self.so.solution.x.fill(f64::NAN);
            self.so_margin.fill(f64::NAN);
        }
        let so_stable = self.so_reference
            && self.so.status == FrameStatus::Solved
            && system
                .spec
                .rows
                .iter()
                .zip(self.so_margin.iter().zip(&self.ew))
                .all(|(r, (&s, ew))| s >= r.level - ROW_TOLERANCE * (1.0 + ew.abs()));
        self.times.so_solve += lap(t0);
        let t0 = self.profile.then(Instant::now);
        if self.reuse_stable_so && so_stable {
            self.status = ScsoStatus::Solved;
            let (sc, so) = (&mut self.scso, &self.so);
            sc.status = so.status;
            sc.solution.x.copy_from_slice(&so.solution.x);
            sc.solution.y.copy_from_slice(&so.solution.y);
            sc.solution.v.fill(0.0);
            sc.solution.z_lower.copy_from_slice(&so.solution.z_lower);
            sc.solution.z_upper.copy_from_slice(&so.solution.z_upper);
            sc.solution.status = so.solution.status;
            sc.violation.copy_from_slice(&so.violation);
            sc.residual = so.residual;
            sc.iterations = 0;
        } else if self.solve_active(system) {
            // Status set.
        } else {
            let spent = self.scso.iterations;
            self.solve_relaxed(system)?;
            // Deficits from the rows themselves rather than the slack
            // values (equal at the optimum, `s = max(0, level - S)`), so
            // a solver that reports the slacks loosely, or a dual solver
            // that only caps their multipliers, decides the same way.
            system.margins(
                &self.frame,
                &self.ew,
                &self.relaxed.solution.x,
                &mut self.scso_margin,
            );
            let (mut short, mut total) = (false, 0.0);
            for (k, row) in system.spec.rows.iter().enumerate() {
                let d = (row.level - self.scso_margin[k]).max(0.0);
                short |= d > SLACK_TOLERANCE * (1.0 + self.ew[k].abs());
                total += d;
            }
            let ambiguous = short
                && self.relaxed.status == FrameStatus::Solved
                && total <= system.penalty_bound;
            let iterations = spent + self.relaxed.iterations;
            let rel = &self.relaxed.solution;
            self.scso_solver.warm_start(&rel.y, &rel.v);
            let scso_solved = ambiguous && self.solve_scso(system);
            let iterations = iterations + if ambiguous { self.scso.iterations } else { 0 };
            if scso_solved {
                self.status = ScsoStatus::Solved;
                self.scso.iterations = iterations;
            } else {
                self.status = match self.relaxed.status {
                    FrameStatus::Solved if !short => ScsoStatus::Solved,
                    FrameStatus::Solved => ScsoStatus::StabilityInfeasible,
                    FrameStatus::Infeasible => ScsoStatus::EquilibriumInfeasible,
                    FrameStatus::Failed => ScsoStatus::Failed,
                };
                let n = self.scso.solution.x.len();
                let (sc, rel) = (&mut self.scso, &self.relaxed);
                sc.status = rel.status;
                sc.solution.x.copy_from_slice(&rel.solution.x[..n]);
                sc.solution.y.copy_from_slice(&rel.solution.y);
                sc.solution.v.copy_from_slice(&rel.solution.v);
                sc.solution
                    .z_lower
                    .copy_from_slice(&rel.solution.z_lower[..n]);
                sc.solution
                    .z_upper
                    .copy_from_slice(&rel.solution.z_upper[..n]);
                sc.solution.status = rel.solution.status;
                sc.iterations = iterations;
                sc.violation.copy_from_slice(&rel.violation);
                sc.residual = rel.residual;
            }
        }
        let x = &self.scso.solution.x;
        for (i, a) in self.scso_activation.iter_mut().enumerate() {
            *a = x[sys.actuator_var(i)];
        }
        for (i, a) in self.so_activation.iter_mut().enumerate() {
            *a = self.so.solution.x[sys.actuator_var(i)];
        }
        system.margins(&self.frame, &self.ew, x, &mut self.scso_margin);
        for (k, row) in system.spec.rows.iter().enumerate() {
            self.deficit[k] = (row.level - self.scso_margin[k]).max(0.0);
        }
        self.times.scso_solve += lap(t0);
        Ok(())
    }

    /// The frame by the bounded dual solver ([`crate::active_set`]), with
    /// the slack cost of the relaxed problem, then, when its deficits are
    /// too small to prove stability unreachable, uncapped (SCSO itself);
    /// whether it finished (status set then). Starts from SO's solution
    /// with [`WarmStart::So`] or without a warm start, else from the
    /// previous frame.
    fn solve_active(&mut self, system: &ScsoSystem<'_>) -> bool {
        self.scso.iterations = 0;
        let Some(active) = self.active.as_mut().filter(|_| self.use_active_set) else {
            return false;
        };
        let so_ok = self.so_reference && self.so.status == FrameStatus::Solved;
        let start = if so_ok && (self.warm_start == WarmStart::So || !active.is_warm()) {
            Start::So(&self.so.solution)
        } else {
            Start::Previous
        };
        let (frame, ew) = (&self.frame, &self.ew);
        let solved = active.solve(system, frame, system.penalty, start, &mut self.scso);
        self.active_solves += 1;
        if !solved {
            self.active_fallbacks += 1;
            return false;
        }
        system.margins(frame, ew, &self.scso.solution.x, &mut self.scso_margin);
        let (mut short, mut total) = (false, 0.0);
        for (k, row) in system.spec.rows.iter().enumerate() {
            let d = (row.level - self.scso_margin[k]).max(0.0);
            short |= d > SLACK_TOLERANCE * (1.0 + ew[k].abs());
            total += d;
        }
        self.status = if short {
            ScsoStatus::StabilityInfeasible
        } else {
            ScsoStatus::Solved
        };
        if !short || total > system.penalty_bound {
            return true;
        }
        // A deficit too small to prove stability unreachable: an earlier
        // ray proves it, or SCSO itself is solved with the cap lifted.
        if active.ray_proves_infeasible() {
            self.ray_proofs += 1;
        } else {
            let spent = self.scso.iterations;
            let inf = f64::INFINITY;
            if active.solve(system, frame, inf, Start::Previous, &mut self.scso) {
                self.status = ScsoStatus::Solved;
            }
            self.active_solves += 1;
            self.scso.iterations += spent;
        }
        true
    }

    /// The relaxed problem into `self.relaxed`: the structured interior
    /// point first (it handles the penalized slacks), clarabel (with its
    /// equilibrium fallback) when that does not finish.
    fn solve_relaxed(&mut self, system: &ScsoSystem<'_>) -> Result<(), ScsoError> {
        system.relax_frame(&self.frame, &mut self.relaxed_frame);
        let mut spent = 0;
        for (i, solver) in self.relaxed_main.iter_mut().enumerate() {
            if i == 0 && self.warm_start == WarmStart::So && self.so.status == FrameStatus::Solved {
                solver.warm_start(&self.so.solution.y, &self.zero_v);
            }
            let out = &mut self.relaxed;
            let solved = solver.solve(&self.relaxed_frame, &mut out.solution).is_ok()
                && out.solution.status == SolverStatus::Solved;
            spent += out.solution.iterations;
            if solved {
                let res = equality_residual(
                    &system.relaxed,
                    &self.relaxed_frame,
                    &out.solution.x,
                    &mut out.violation,
                );
                out.residual = res;
                out.status = FrameStatus::Solved;
                out.iterations = spent;
                out.main_status = SolverStatus::Solved;
                out.main_iterations = spent;
                return Ok(());
            }
        }
        if !self.relaxed_main.is_empty() {
            self.clarabel_solves += 1;
        }
        self.relaxed_solver
            .solve(&self.relaxed_frame, &mut self.relaxed)?;
        self.relaxed.iterations += spent;
        Ok(())
    }

    /// The SCSO problem with the frame's solver alone (no fallback);
    /// whether it solved.
    fn solve_scso(&mut self, system: &ScsoSystem<'_>) -> bool {
        let sc = &mut self.scso;
        if self
            .scso_solver
            .solve(&self.frame, &mut sc.solution)
            .is_err()
        {
            sc.iterations = sc.solution.iterations;
            return false;
        }
        sc.iterations = sc.solution.iterations;
        if sc.solution.status != SolverStatus::Solved {
            return false;
        }
        sc.residual =
            equality_residual(&system.scso, &self.frame, &sc.solution.x, &mut sc.violation);
        sc.status = FrameStatus::Solved;
        true
    }

    /// SO activations of the last frame.
    pub fn so_activation(&self) -> &[f64] {
        &self.so_activation
    }

    /// Each actuator's force at unit activation in the last frame.
    pub fn optimal_force(&self) -> &[f64] {
        &self.so_ws.optimal_force
    }

    /// The filled SO frame of the last evaluation.
    pub fn so_frame(&self) -> &FrameData {
        &self.so_ws.frame
    }

    /// The force file's row of the last filled frame (msk-so's
    /// [`msk_so::ModelSo::record_row`]: OpenSim's columns) with these
    /// actuator forces.
    pub fn record_row(
        &mut self,
        system: &ScsoSystem<'_>,
        t: f64,
        actuator_forces: &[f64],
        out: &mut [f64],
    ) {
        system
            .so
            .record_row(&mut self.so_ws, t, actuator_forces, out);
    }
}

/// `b - A x` into `out`; returns `max |A x - b| / max(1, max |b|)`.
fn equality_residual(problem: &Problem, frame: &FrameData, x: &[f64], out: &mut [f64]) -> f64 {
    problem.eq_product(frame, x, out);
    let mut worst: f64 = 0.0;
    for (v, b) in out.iter_mut().zip(&frame.b) {
        *v = b - *v;
        worst = worst.max(v.abs());
    }
    worst / frame.b.iter().fold(1.0f64, |a, b| a.max(b.abs()))
}
