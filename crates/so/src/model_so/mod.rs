//! Static optimization of a model: the equality rows of every frame built
//! from the model's kinematics, inverse dynamics and muscle paths
//! (problem filling, here), and the frames solved in parallel ([`run`]).
//!
//! Row k (free coordinate c_k): `sum_i r_i,k F_opt,i a_i + (J^T lambda)_k
//! = tau_k`, where `tau` is inverse dynamics at the target accelerations
//! with gravity, external loads and the model's passive non-actuator forces
//! (OpenSim's forward-dynamics linearisation gives the same rows when the
//! tree is open: `M` is invertible and the locked coordinates do not
//! accelerate), `r` are moment arms (`msk_muscle::path::moment_arms`) or the
//! generalized forces of a unit actuator (Jacobians transposed), and
//! `lambda` the six components (moment, force, in ground) of each enforced
//! WeldConstraint's reaction on its first frame, free with zero cost.
//! Rows of a coupler group are the generalized forces projected on the
//! independent coordinate (`Coupling::project`).

mod run;

pub use run::{SoRun, FRAMES_PER_CHUNK};

use std::path::Path;

use msk_mechanics::dynamics::{treatment, InverseDynamicsStep, PassiveForceSupport};
use msk_mechanics::kinematics::{frame_jacobian, Data};
use msk_mechanics::loads::LoadSet;
use msk_model::coupling::Coupling;
use msk_model::model::{BodyFrame, Constraint, ForceKind, Model, PointToPointActuator};
use msk_muscle::path::{evaluate_path, PathSet, PathState, PathWorkspace, SparseMomentArms};
use nalgebra::{Point3, Vector3};

use crate::actuators::{actuators, Actuator, ActuatorKind};
use crate::barrier::{BarrierSettings, BarrierSolver};
use crate::error::SoError;
use crate::frame::{FrameSolver, SolverChoice};
use crate::problem::FrameData;
use crate::records::{ForceRecords, RecordScratch};
use crate::structure::{structure, Structure};
use crate::system::{SoSystem, SoSystemBuilder};

/// Settings of a model's static optimization.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoOptions {
    /// Activation exponent p >= 1.
    pub exponent: f64,
    /// Scale muscles by force-length-velocity (`use_muscle_physiology`).
    pub physiology: bool,
    /// Solver.
    pub solver: SolverChoice,
    /// Cost per unit violation of the least-violating fallback.
    pub penalty: f64,
    /// Report the central-path point of the log-barrier problem at this
    /// barrier parameter instead of the exact optimum (`barrier`): where
    /// OpenSim's IPOPT stops. `None` (the default): the exact optimum.
    pub barrier_mu: Option<f64>,
}

impl Default for SoOptions {
    fn default() -> Self {
        Self {
            exponent: 2.0,
            physiology: true,
            solver: SolverChoice::Auto,
            penalty: 1e6,
            barrier_mu: None,
        }
    }
}

/// A WeldConstraint whose reaction is a free variable.
#[derive(Debug, Clone)]
struct Weld {
    frame1: BodyFrame,
    frame2: BodyFrame,
    first: usize,
}

/// A model prepared for static optimization (pattern fixed once).
pub struct ModelSo<'m> {
    model: &'m Model,
    /// The actuators, in force-set order (the output columns).
    pub actuators: Vec<Actuator>,
    /// Rows and actuator patterns.
    pub structure: Structure,
    system: SoSystem,
    paths: PathSet,
    path_of: Vec<Option<usize>>,
    /// Moment arms about each actuator's own rows only.
    sparse: SparseMomentArms,
    /// Per actuator: the coordinate of each of its rows.
    row_coords: Vec<Vec<usize>>,
    welds: Vec<Weld>,
    loads: LoadSet,
    /// The force file's columns (OpenSim's ForceReporter layout).
    pub records: ForceRecords,
    enabled: Vec<bool>,
    options: SoOptions,
    /// Notes for the user (forces taken as zero...).
    pub warnings: Vec<String>,
}

/// Per-thread workspace of [`ModelSo`].
pub struct SoWorkspace {
    id: InverseDynamicsStep,
    path: PathWorkspace,
    coupling: Coupling,
    tau: Vec<f64>,
    b: Vec<f64>,
    generalized: Vec<f64>,
    column: Vec<f64>,
    jacobian: Vec<f64>,
    jacobian2: Vec<f64>,
    /// The frame's problem values.
    pub frame: FrameData,
    solver: FrameSolver,
    barrier: Option<BarrierSolver>,
    /// Each actuator's force at unit activation in the last frame.
    pub optimal_force: Vec<f64>,
    start: Vec<f64>,
    records: RecordScratch,
}

impl<'m> ModelSo<'m> {
    /// Prepare `model` with external `loads`.
    pub fn new(model: &'m Model, loads: LoadSet, options: SoOptions) -> Result<Self, SoError> {
        let mut warnings = loads.warnings.clone();
        let actuators = actuators(model)?;
        let structure = structure(model, &actuators);
        let paths = PathSet::new(model)?;
        let path_of = actuators
            .iter()
            .map(|a| match a.kind {
                ActuatorKind::Muscle(_) => paths.forces.iter().position(|&f| f == a.force),
                _ => None,
            })
            .collect::<Vec<_>>();
        if let Some(a) = actuators
            .iter()
            .zip(&path_of)
            .find(|(a, p)| matches!(a.kind, ActuatorKind::Muscle(_)) && p.is_none())
        {
            return Err(SoError::Problem(format!(
                "muscle {:?} has no prepared path",
                a.0.name
            )));
        }
        let enabled: Vec<bool> = model
            .forces
            .iter()
            .map(|f| f.applies_force && !f.kind.is_actuator())
            .collect();
        for (f, _) in model.forces.iter().zip(&enabled).filter(|(_, &on)| on) {
            if let PassiveForceSupport::Unsupported(why) = treatment(f) {
                warnings.push(format!(
                    "force {:?} ({}): {why}; taken as zero",
                    f.name, f.class
                ));
            }
        }
        let names: Vec<&str> = structure
            .rows
            .iter()
            .map(|&k| model.coordinates[k].name.as_str())
            .collect();
        let mut builder = SoSystemBuilder::new(&names, options.exponent);
        for (a, rows) in actuators.iter().zip(&structure.actuator_rows) {
            builder.add_actuator(&a.name, a.bounds, 1.0, rows)?;
        }
        let mut welds = Vec::new();
        let mut n_constraint = 0;
        for c in &model.constraints {
            match c {
                Constraint::Weld {
                    name,
                    enforced: true,
                    frame1,
                    frame2,
                } => {
                    let rows = structure.body_pair_rows(model, frame1.body, frame2.body);
                    for comp in ["mx", "my", "mz", "fx", "fy", "fz"] {
                        builder.add_constraint_force(&format!("{name}_{comp}"), &rows)?;
                    }
                    welds.push(Weld {
                        frame1: frame1.clone(),
                        frame2: frame2.clone(),
                        first: n_constraint,
                    });
                    n_constraint += 6;
                }
                Constraint::CoordinateCoupler { .. } => {}
                other => warnings.push(format!(
                    "constraint {other:?} is not represented in static optimization"
                )),
            }
        }
        let system = builder.build()?;
        let records = ForceRecords::new(model, &actuators, &loads);
        warnings.extend(records.warnings.iter().cloned());
        let coupling = Coupling::new(model).map_err(|e| SoError::Problem(e.to_string()))?;
        let sparse = SparseMomentArms::new(model, &Data::new(model), &paths, &coupling);
        let row_coords = structure
            .actuator_rows
            .iter()
            .map(|rows| rows.iter().map(|&r| structure.rows[r]).collect())
            .collect();
        Ok(Self {
            sparse,
            row_coords,
            model,
            actuators,
            structure,
            system,
            paths,
            path_of,
            welds,
            loads,
            records,
            enabled,
            options,
            warnings,
        })
    }

    /// The model.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// The system (problem pattern, actuator and constraint columns).
    pub fn system(&self) -> &SoSystem {
        &self.system
    }

    /// A fresh workspace (one per thread).
    pub fn workspace(&self) -> Result<SoWorkspace, SoError> {
        let model = self.model;
        let n = model.coordinates.len();
        let problem = self.system.problem();
        Ok(SoWorkspace {
            id: InverseDynamicsStep::new(model),
            path: PathWorkspace::new(model),
            coupling: Coupling::new(model).map_err(|e| SoError::Problem(e.to_string()))?,
            tau: vec![0.0; n],
            b: vec![0.0; self.structure.rows.len()],
            generalized: vec![0.0; n],
            column: vec![0.0; self.structure.rows.len()],
            jacobian: vec![0.0; 6 * n],
            jacobian2: vec![0.0; 6 * n],
            frame: problem.frame(),
            solver: FrameSolver::new(problem, self.options.solver, self.options.penalty)?,
            barrier: self
                .options
                .barrier_mu
                .map(|mu| BarrierSolver::new(problem, BarrierSettings::new(mu)))
                .transpose()?,
            optimal_force: vec![0.0; self.actuators.len()],
            start: vec![0.0; problem.n()],
            records: RecordScratch::new(model),
        })
    }

    /// Fill `ws.frame` (rows, columns, right-hand side) for the state at
    /// time `t`.
    pub fn fill(
        &self,
        ws: &mut SoWorkspace,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        qddot: &[f64],
    ) -> Result<(), SoError> {
        self.fill_with(ws, t, q, qdot, qddot, |_, _, _| {})
    }

    /// [`ModelSo::fill`], handing each muscle's evaluated path to
    /// `on_path(actuator, kinematics, path)` as it goes, so an extension
    /// (scso's stability geometry) reads the path points without
    /// evaluating every path a second time.
    pub fn fill_with<F>(
        &self,
        ws: &mut SoWorkspace,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        qddot: &[f64],
        mut on_path: F,
    ) -> Result<(), SoError>
    where
        F: FnMut(usize, &Data, &PathState<'_>),
    {
        let model = self.model;
        let rows = &self.structure.rows;
        ws.id.solve(
            model,
            &self.loads,
            &self.enabled,
            t,
            [q, qdot, qddot],
            &mut ws.tau,
        );
        ws.coupling.update(q);
        for (b, &k) in ws.b.iter_mut().zip(rows) {
            *b = ws.coupling.project(k, &ws.tau);
        }
        if let Some((r, _)) = ws.b.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SoError::Computation(format!(
                "generalized force of {} at time {t} is not finite",
                model.coordinates[rows[r]].name
            )));
        }
        self.system.set_generalized_forces(&mut ws.frame, &ws.b);
        for (i, a) in self.actuators.iter().enumerate() {
            let act_rows = self.system.actuator_rows(i);
            let fopt = match &a.kind {
                ActuatorKind::Muscle(_) => {
                    let p = &self.paths.paths[self.path_of[i].unwrap_or(0)];
                    let state = evaluate_path(model, &ws.id.kin, p, &mut ws.path);
                    on_path(i, &ws.id.kin, &state);
                    let (length, speed) = (state.length, state.lengthening_speed);
                    let column = &mut ws.column[..act_rows.len()];
                    self.sparse.compute(
                        model,
                        &ws.id.kin,
                        self.path_of[i].unwrap_or(0),
                        p,
                        &ws.coupling,
                        &mut ws.path,
                        &self.row_coords[i],
                        column,
                    );
                    for c in column.iter_mut() {
                        // Coincident path points give NaN directions; they
                        // exert nothing.
                        if !c.is_finite() {
                            *c = 0.0;
                        }
                    }
                    a.optimal_force(length, speed, self.options.physiology)?
                }
                _ => {
                    self.unit_generalized_force(ws, a);
                    for (c, &r) in ws.column.iter_mut().zip(act_rows) {
                        *c = ws.coupling.project(rows[r], &ws.generalized);
                    }
                    a.nominal_force
                }
            };
            ws.optimal_force[i] = fopt;
            self.system
                .set_actuator(&mut ws.frame, i, &ws.column[..act_rows.len()], fopt);
        }
        for w in &self.welds {
            self.weld_jacobian(ws, w);
            for comp in 0..6 {
                let c = w.first + comp;
                let c_rows = self.system.constraint_rows(c);
                for (k, g) in ws.generalized.iter_mut().enumerate() {
                    *g = ws.jacobian[6 * k + comp] - ws.jacobian2[6 * k + comp];
                }
                for (v, &r) in ws.column.iter_mut().zip(c_rows) {
                    *v = ws.coupling.project(rows[r], &ws.generalized);
                }
                self.system
                    .set_constraint(&mut ws.frame, c, &ws.column[..c_rows.len()]);
            }
        }
        Ok(())
    }

    /// Frame Jacobians of both frames of `w` at the first frame's origin.
    fn weld_jacobian(&self, ws: &mut SoWorkspace, w: &Weld) {
        let model = self.model;
        let p1 = &w.frame1.translation;
        let ground = ws.id.kin.body_pose[w.frame1.body] * Point3::from(*p1);
        let p2 = ws.id.kin.body_pose[w.frame2.body].inverse() * ground;
        frame_jacobian(model, &ws.id.kin, w.frame1.body, p1, &mut ws.jacobian);
        frame_jacobian(
            model,
            &ws.id.kin,
            w.frame2.body,
            &p2.coords,
            &mut ws.jacobian2,
        );
    }

    /// Generalized forces of a non-muscle actuator at unit actuation into
    /// `ws.generalized`.
    fn unit_generalized_force(&self, ws: &mut SoWorkspace, a: &Actuator) {
        let model = self.model;
        let gen = &mut ws.generalized;
        gen.fill(0.0);
        let kin = &ws.id.kin;
        let add_force = |body: usize,
                         station: &Vector3<f64>,
                         f: &Vector3<f64>,
                         j: &mut [f64],
                         gen: &mut [f64]| {
            if body == 0 {
                return;
            }
            frame_jacobian(model, kin, body, station, j);
            for (k, g) in gen.iter_mut().enumerate() {
                *g += j[6 * k + 3] * f.x + j[6 * k + 4] * f.y + j[6 * k + 5] * f.z;
            }
        };
        match (&a.kind, &model.forces[a.force].kind) {
            (ActuatorKind::Coordinate(c), _) => gen[*c] = 1.0,
            (_, ForceKind::PointActuator(p)) => {
                let pose = &kin.body_pose[p.body];
                let f = p.force_in_ground(&pose.rotation, 1.0);
                add_force(p.body, &p.point_in_body(pose), &f, &mut ws.jacobian, gen);
            }
            (_, ForceKind::TorqueActuator(t)) => {
                let torque = t.torque_in_ground(&kin.body_pose[t.body_a].rotation, 1.0);
                for (body, sign) in [(t.body_a, 1.0), (t.body_b, -1.0)] {
                    if body == 0 {
                        continue;
                    }
                    frame_jacobian(model, kin, body, &Vector3::zeros(), &mut ws.jacobian);
                    for (k, g) in gen.iter_mut().enumerate() {
                        let j = &ws.jacobian[6 * k..6 * k + 3];
                        *g += sign * (j[0] * torque.x + j[1] * torque.y + j[2] * torque.z);
                    }
                }
            }
            (
                _,
                ForceKind::PointToPointActuator(PointToPointActuator {
                    body_a,
                    point_a,
                    body_b,
                    point_b,
                    points_are_global,
                    ..
                }),
            ) => {
                let (pa, pb) = (&kin.body_pose[*body_a], &kin.body_pose[*body_b]);
                let (ga, gb, sa, sb) = if *points_are_global {
                    (
                        *point_a,
                        *point_b,
                        (pa.inverse() * Point3::from(*point_a)).coords,
                        (pb.inverse() * Point3::from(*point_b)).coords,
                    )
                } else {
                    (
                        (pa * Point3::from(*point_a)).coords,
                        (pb * Point3::from(*point_b)).coords,
                        *point_a,
                        *point_b,
                    )
                };
                // A positive force pushes the points apart: F unit(pA - pB)
                // on A, the opposite on B
                // (PointToPointActuator::getDirectionBAInGround).
                let d = ga - gb;
                if d.norm() > 0.0 {
                    let u = d / d.norm();
                    add_force(*body_a, &sa, &u, &mut ws.jacobian, gen);
                    add_force(*body_b, &sb, &(-u), &mut ws.jacobian, gen);
                }
            }
            _ => {}
        }
    }
}

/// Read external loads for `model` (`None`: no loads); with `window`, the
/// frames' first and last times, only the data rows those need are
/// splined ([`LoadSet::read_for_window`]).
pub fn read_loads(
    model: &Model,
    path: Option<&Path>,
    window: Option<[f64; 2]>,
) -> Result<LoadSet, SoError> {
    match (path, window) {
        (Some(p), Some(w)) => Ok(LoadSet::read_for_window(model, p, w)?),
        (Some(p), None) => Ok(LoadSet::read(model, p)?),
        (None, _) => Ok(LoadSet::default()),
    }
}

impl SoWorkspace {
    /// The kinematics of the last filled frame (extensions such as scso
    /// read body poses and path points from it instead of recomputing).
    pub fn kinematics(&self) -> &Data {
        &self.id.kin
    }
}
