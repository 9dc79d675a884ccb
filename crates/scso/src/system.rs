//! A model's SO and SCSO problems side by side, filled from one evaluation
//! of the model per frame.
//!
//! Three [`SoSystem`]s share the declaration order of their equality rows
//! and actuator columns, so one filled [`FrameData`] serves all three:
//! - `so`: static optimization alone (the reference of every frame);
//! - `scso`: the same plus one inequality row per selected joint axis,
//!   `-sum_m GS_m F_opt,m a_m <= -(EW + level)`;
//! - `relaxed`: `scso` with a non-negative slack per stability row
//!   (`... - s <= ...`, cost `penalty` per N m): always feasible when SO is,
//!   its solution is the least-violating one, and the slacks are each row's
//!   deficit.
//!
//! Only muscles enter the stability rows (an ideal actuator has no
//! stiffness); a muscle enters the row of a joint when its path touches
//! bodies on both sides of it.

use msk_model::model::Model;
use msk_model::path::PathSet;
use msk_so::{
    actuators, structure, Actuator, ActuatorKind, Entry, FrameData, SoSystem, SoSystemBuilder,
    Structure,
};

use crate::error::ScsoError;
use crate::geometry::Topology;
use crate::spec::{can_cross, StabilitySpec};

/// The model's problems and the handles to fill them.
#[derive(Debug, Clone)]
pub struct ScsoSystem {
    /// Actuators in force-set order.
    pub actuators: Vec<Actuator>,
    /// Rows and moment-arm patterns.
    pub structure: Structure,
    /// Prepared muscle paths.
    pub paths: PathSet,
    /// Path index of each actuator (muscles only).
    pub actuator_path: Vec<Option<usize>>,
    /// Stability settings.
    pub spec: StabilitySpec,
    /// Joint topology.
    pub topology: Topology,
    /// Plain static optimization.
    pub so: SoSystem,
    /// With stability rows.
    pub scso: SoSystem,
    /// With stability rows and their slacks.
    pub relaxed: SoSystem,
    /// Per stability row: `(actuator, entry)` of its non-zeros.
    pub row_entries: Vec<Vec<(usize, Entry)>>,
    /// Variable index of each stability row's slack in `relaxed`.
    pub slack_vars: Vec<usize>,
    /// Number of stability entries in `scso` (the slack entries follow).
    pub n_stability_entries: usize,
}

/// How many N m of stability deficit cost as much as the whole activation
/// objective of a typical model: far above any stability multiplier.
pub const DEFAULT_PENALTY: f64 = 1e4;

impl ScsoSystem {
    /// Declare the problems of `model` (its forces already merged with any
    /// actuator files); `spec` is built with [`StabilitySpec::new`].
    pub fn new(
        model: &Model,
        exponent: f64,
        spec: impl FnOnce(&PathSet, usize) -> Result<StabilitySpec, ScsoError>,
        penalty: f64,
    ) -> Result<Self, ScsoError> {
        let acts = actuators(model)?;
        let st = structure(model, &acts);
        let paths = PathSet::new(model)?;
        let spec = spec(&paths, acts.len())?;
        let topology = Topology::new(model);
        let actuator_path: Vec<Option<usize>> = acts
            .iter()
            .map(|a| match a.kind {
                ActuatorKind::Muscle(_) => paths.forces.iter().position(|&f| f == a.force),
                _ => None,
            })
            .collect();
        if let Some(a) = acts.iter().find(|a| matches!(a.kind, ActuatorKind::Body)) {
            return Err(ScsoError::Unsupported(format!(
                "actuator {:?}: point and torque actuators are not supported by msk-scso yet; \
                 expected muscles and CoordinateActuators",
                a.name
            )));
        }
        let names: Vec<String> = st
            .rows
            .iter()
            .map(|&k| model.coordinates[k].name.clone())
            .collect();
        let declare = |stability: bool, slacks: bool| -> Result<_, ScsoError> {
            let mut b = SoSystemBuilder::new(&names, exponent);
            for (a, rows) in acts.iter().zip(&st.actuator_rows) {
                b.add_actuator(&a.name, a.bounds, 1.0, rows)?;
            }
            let mut row_entries = Vec::new();
            let mut slack_vars = Vec::new();
            if stability {
                let pb = b.problem_builder();
                for r in &spec.rows {
                    let row = pb.add_ineq_row(format!("stability_{}", r.name));
                    let side = &topology.child_side[r.joint];
                    let mut entries = Vec::new();
                    for (i, p) in actuator_path.iter().enumerate() {
                        if let Some(p) = p {
                            if can_cross(&paths.paths[*p], side) {
                                // Actuator i is variable i: declared first, in order.
                                entries.push((i, pb.ineq_entry(row, i)));
                            }
                        }
                    }
                    row_entries.push(entries);
                }
                if slacks {
                    for (k, r) in spec.rows.iter().enumerate() {
                        let s = pb.add_slack(
                            format!("deficit_{}", r.name),
                            [0.0, f64::INFINITY],
                            penalty,
                        );
                        pb.ineq_entry(k, s);
                        slack_vars.push(s);
                    }
                }
            }
            Ok((b.build()?, row_entries, slack_vars))
        };
        let (so, _, _) = declare(false, false)?;
        let (scso, row_entries, _) = declare(true, false)?;
        let (relaxed, _, slack_vars) = declare(true, true)?;
        let n_stability_entries = scso.problem().ineq.rowval.len();
        Ok(Self {
            actuators: acts,
            structure: st,
            paths,
            actuator_path,
            spec,
            topology,
            so,
            scso,
            relaxed,
            row_entries,
            slack_vars,
            n_stability_entries,
        })
    }

    /// Copy an `scso` frame into a `relaxed` frame (slack entries -1).
    pub fn relax_frame(&self, scso: &FrameData, relaxed: &mut FrameData) {
        relaxed.eq.copy_from_slice(&scso.eq);
        relaxed.b.copy_from_slice(&scso.b);
        relaxed.ineq[..self.n_stability_entries].copy_from_slice(&scso.ineq);
        relaxed.ineq[self.n_stability_entries..].fill(-1.0);
        relaxed.h.copy_from_slice(&scso.h);
    }

    /// Copy the equality part of an `scso` frame into an `so` frame.
    pub fn so_frame(&self, scso: &FrameData, so: &mut FrameData) {
        so.eq.copy_from_slice(&scso.eq);
        so.b.copy_from_slice(&scso.b);
    }

    /// Stability margins `S = sum GS F - EW` of activations `a` for a
    /// filled `scso` frame with external work `ew` per row.
    pub fn margins(&self, frame: &FrameData, ew: &[f64], a: &[f64], out: &mut [f64]) {
        for (k, entries) in self.row_entries.iter().enumerate() {
            let gs_f: f64 = entries.iter().map(|&(i, e)| -frame.ineq[e.0] * a[i]).sum();
            out[k] = gs_f - ew[k];
        }
    }
}
