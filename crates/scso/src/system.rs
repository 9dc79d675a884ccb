//! A model's SO and SCSO problems side by side, filled from one evaluation
//! of the model per frame.
//!
//! Static optimization is msk-so's own [`ModelSo`]: its rows, columns,
//! actuators, constraint forces and passive forces are SCSO's, so with the
//! stability rows inactive the result is SO's by construction. SCSO adds
//! two problems that extend SO's pattern without reordering it (same
//! variables, same equality entries in the same order, so a filled SO frame
//! is copied into them as is):
//! - `scso`: SO plus one inequality row per selected joint axis,
//!   `-sum_m GS_m F_opt,m a_m <= -(EW + level)`;
//! - `relaxed`: `scso` with a non-negative slack per stability row
//!   (`... - s <= ...`, cost `penalty` per N m): feasible whenever SO is,
//!   its solution is the least-violating one, and the slacks are each row's
//!   deficit.
//!
//! - `stability_eq`: `scso` with its stability rows as equality rows
//!   (after SO's, same entries in the same order), for
//!   [`crate::active_set`]: the inequality and its slack become the
//!   row's multiplier bounds, `v in [0, penalty]`.
//!
//! Only muscles enter the stability rows (an ideal actuator has no
//! stiffness); a muscle enters the row of a joint when its path touches
//! bodies on both sides of it.

use msk_mechanics::loads::LoadSet;
use msk_model::model::Model;
use msk_muscle::path::PathSet;
use msk_so::{
    ActuatorKind, Entry, FrameData, ModelSo, Problem, ProblemBuilder, SoOptions, VarKind,
};

use crate::error::ScsoError;
use crate::geometry::Topology;
use crate::spec::{can_cross, StabilitySpec};

/// The model's problems and the handles to fill them.
pub struct ScsoSystem<'m> {
    /// Static optimization of the model (rows, columns, per-frame filling).
    pub so: ModelSo<'m>,
    /// External loads (for the external work).
    pub loads: LoadSet,
    /// Prepared muscle paths (for the stability geometry).
    pub paths: PathSet,
    /// Path index of each actuator (muscles only).
    pub actuator_path: Vec<Option<usize>>,
    /// Stability settings.
    pub spec: StabilitySpec,
    /// Joint topology.
    pub topology: Topology,
    /// With stability rows.
    pub scso: Problem,
    /// With stability rows and their slacks.
    pub relaxed: Problem,
    /// `scso` with the stability rows as equality rows (see the module's
    /// docs).
    pub stability_eq: Problem,
    /// The stability slack's cost per N m (`penalty` of [`Self::new`]).
    pub penalty: f64,
    /// Per stability row: `(actuator, entry)` of its non-zeros.
    pub row_entries: Vec<Vec<(usize, Entry)>>,
    /// Per muscle in some stability row: `(actuator, [(row, entry)])`, so
    /// each path is evaluated once per frame whatever the number of rows.
    pub muscle_entries: Vec<(usize, Vec<(usize, Entry)>)>,
    /// Per actuator: its index in `muscle_entries`, if any.
    pub muscle_slot: Vec<Option<usize>>,
    /// Variable index of each stability row's slack in `relaxed`.
    pub slack_vars: Vec<usize>,
    /// Number of stability entries in `scso` (the slack entries follow).
    pub n_stability_entries: usize,
    /// Largest total slack (N m) the relaxed problem can leave on a frame
    /// where SCSO is feasible: `max f / penalty`, `max f` the activation
    /// cost at its largest within the bounds. The relaxed optimum costs
    /// no more than SCSO's point with zero slacks, so
    /// `f(x_r) + penalty sum s <= f(x_scso) <= max f`. A total above it
    /// proves stability unreachable; below it the frame may only lack
    /// penalty (a stability multiplier above the slack cost).
    pub penalty_bound: f64,
}

/// How many N m of stability deficit cost as much as the whole activation
/// objective of a typical model: far above any stability multiplier, far
/// below the equilibrium fallback's 1e6 (equilibrium comes first).
pub const DEFAULT_PENALTY: f64 = 1e4;

/// `problem` with its inequality rows as equality rows after the others,
/// the entries in their order (the equality ones, then the inequality
/// ones): a frame of it is `[eq; ineq]`, `[b; h]`.
fn as_equalities(problem: &Problem) -> Result<Problem, ScsoError> {
    let mut b = ProblemBuilder::new(problem.exponent);
    b.add_vars_of(problem);
    for r in problem.eq_rows.iter().chain(&problem.ineq_rows) {
        b.add_eq_row(r.clone());
    }
    let me = problem.eq_rows.len();
    for (pattern, first) in [(&problem.eq, 0), (&problem.ineq, me)] {
        let mut entries = vec![(0, 0); pattern.rowval.len()];
        for j in 0..problem.n() {
            for (r, e) in pattern.column(j) {
                entries[e] = (r, j);
            }
        }
        for (r, j) in entries {
            b.eq_entry(first + r, j);
        }
    }
    Ok(b.build()?)
}

/// A builder holding `problem`'s declarations in their order, to extend it.
fn extend(problem: &Problem) -> ProblemBuilder {
    let mut b = ProblemBuilder::new(problem.exponent);
    b.add_vars_of(problem);
    for r in &problem.eq_rows {
        b.add_eq_row(r.clone());
    }
    for r in &problem.ineq_rows {
        b.add_ineq_row(r.clone());
    }
    for (pattern, eq) in [(&problem.eq, true), (&problem.ineq, false)] {
        let mut entries = vec![(0, 0); pattern.rowval.len()];
        for j in 0..problem.n() {
            for (r, e) in pattern.column(j) {
                entries[e] = (r, j);
            }
        }
        for (r, j) in entries {
            if eq {
                b.eq_entry(r, j);
            } else {
                b.ineq_entry(r, j);
            }
        }
    }
    b
}

impl<'m> ScsoSystem<'m> {
    /// Declare the problems of `model` (its forces already merged with any
    /// actuator files) with external `loads`; `spec` is built with
    /// [`StabilitySpec::new`] from the prepared paths and the number of
    /// actuators.
    pub fn new(
        model: &'m Model,
        loads: LoadSet,
        options: SoOptions,
        spec: impl FnOnce(&PathSet, usize) -> Result<StabilitySpec, ScsoError>,
        penalty: f64,
    ) -> Result<Self, ScsoError> {
        let so = ModelSo::new(model, loads.clone(), options)?;
        let paths = PathSet::new(model)?;
        let spec = spec(&paths, so.actuators.len())?;
        let topology = Topology::new(model);
        let actuator_path: Vec<Option<usize>> = so
            .actuators
            .iter()
            .map(|a| match a.kind {
                ActuatorKind::Muscle(_) => paths.forces.iter().position(|&f| f == a.force),
                _ => None,
            })
            .collect();
        let sys = so.system();
        let mut b = extend(sys.problem());
        let first_row = sys.problem().ineq_rows.len();
        let first_entry = sys.problem().ineq.rowval.len();
        if first_row != 0 || first_entry != 0 {
            return Err(ScsoError::Unsupported(
                "static optimization already has inequality rows; expected none".into(),
            ));
        }
        let mut row_entries = Vec::new();
        for r in &spec.rows {
            let row = b.add_ineq_row(format!("stability_{}", r.name));
            let side = &topology.child_side[r.joint];
            let mut entries = Vec::new();
            for (i, p) in actuator_path.iter().enumerate() {
                if let Some(p) = p {
                    if can_cross(&paths.paths[*p], side) {
                        entries.push((i, b.ineq_entry(row, sys.actuator_var(i))));
                    }
                }
            }
            row_entries.push(entries);
        }
        let mut muscle_entries: Vec<(usize, Vec<(usize, Entry)>)> = Vec::new();
        for i in 0..so.actuators.len() {
            let rows: Vec<(usize, Entry)> = row_entries
                .iter()
                .enumerate()
                .filter_map(|(k, es)| es.iter().find(|(a, _)| *a == i).map(|&(_, e)| (k, e)))
                .collect();
            if !rows.is_empty() {
                muscle_entries.push((i, rows));
            }
        }
        let mut muscle_slot = vec![None; so.actuators.len()];
        for (slot, (i, _)) in muscle_entries.iter().enumerate() {
            muscle_slot[*i] = Some(slot);
        }
        let mut rb = b.clone();
        let scso = b.build()?;
        let n_stability_entries = scso.ineq.rowval.len();
        let mut slack_vars = Vec::new();
        for (k, r) in spec.rows.iter().enumerate() {
            let s = rb.add_slack(format!("deficit_{}", r.name), [0.0, f64::INFINITY], penalty);
            rb.ineq_entry(k, s);
            slack_vars.push(s);
        }
        let relaxed = rb.build()?;
        let stability_eq = as_equalities(&scso)?;
        let max_cost: f64 = scso
            .vars
            .iter()
            .filter(|v| v.kind == VarKind::Activation)
            .map(|v| v.cost * v.lower.abs().max(v.upper.abs()).powf(scso.exponent))
            .sum();
        Ok(Self {
            penalty_bound: max_cost / penalty,
            so,
            loads,
            paths,
            actuator_path,
            spec,
            topology,
            scso,
            relaxed,
            stability_eq,
            penalty,
            row_entries,
            muscle_entries,
            muscle_slot,
            slack_vars,
            n_stability_entries,
        })
    }

    /// The model.
    pub fn model(&self) -> &'m Model {
        self.so.model()
    }

    /// Number of actuators.
    pub fn n_actuators(&self) -> usize {
        self.so.actuators.len()
    }

    /// Copy a filled SO frame into an `scso` frame (equality part).
    pub fn scso_frame(&self, so: &FrameData, scso: &mut FrameData) {
        scso.eq.copy_from_slice(&so.eq);
        scso.b.copy_from_slice(&so.b);
    }

    /// Copy an `scso` frame into a `stability_eq` frame.
    pub fn eq_frame(&self, scso: &FrameData, out: &mut FrameData) {
        let (ne, me) = (scso.eq.len(), scso.b.len());
        out.eq[..ne].copy_from_slice(&scso.eq);
        out.eq[ne..].copy_from_slice(&scso.ineq);
        out.b[..me].copy_from_slice(&scso.b);
        out.b[me..].copy_from_slice(&scso.h);
    }

    /// Copy an `scso` frame into a `relaxed` frame (slack entries -1).
    pub fn relax_frame(&self, scso: &FrameData, relaxed: &mut FrameData) {
        relaxed.eq.copy_from_slice(&scso.eq);
        relaxed.b.copy_from_slice(&scso.b);
        relaxed.ineq[..self.n_stability_entries].copy_from_slice(&scso.ineq);
        relaxed.ineq[self.n_stability_entries..].fill(-1.0);
        relaxed.h.copy_from_slice(&scso.h);
    }

    /// Stability margins `S = sum GS F - EW` of the variables `x` for a
    /// filled `scso` frame with external work `ew` per row.
    pub fn margins(&self, frame: &FrameData, ew: &[f64], x: &[f64], out: &mut [f64]) {
        let sys = self.so.system();
        for (k, entries) in self.row_entries.iter().enumerate() {
            let gs_f: f64 = entries
                .iter()
                .map(|&(i, e)| -frame.ineq[e.0] * x[sys.actuator_var(i)])
                .sum();
            out[k] = gs_f - ew[k];
        }
    }
}
