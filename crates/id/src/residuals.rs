//! Residual forces of a model with a free base: the six generalized forces
//! of the base joint, and the same wrench (the force ground would have to
//! exert on the base through that joint) expressed in ground at the
//! whole-body mass centre, with their RMS over the trial.

use msk_formats::Table;
use msk_mechanics::kinematics::mass_center_position;
use msk_model::model::{JointIndex, MotionType};
use msk_model::Model;
use nalgebra::Vector3;

use crate::tool::{output_label, InverseDynamics};
use crate::IdError;

/// Labels of the ground-frame residual columns.
pub const GROUND_LABELS: [&str; 6] = ["FX", "FY", "FZ", "MX", "MY", "MZ"];

/// The joint that makes the base free: a child of ground with three
/// rotational and three translational coordinates, first in tree order.
pub fn free_base(model: &Model) -> Option<JointIndex> {
    model.tree_order.iter().copied().find(|&j| {
        let joint = &model.joints[j];
        let count = |m: MotionType| {
            joint
                .coordinates
                .iter()
                .filter(|&&k| model.coordinates[k].motion_type == m)
                .count()
        };
        joint.parent_frame.body == 0
            && count(MotionType::Rotational) == 3
            && count(MotionType::Translational) == 3
    })
}

/// Residuals over a trial.
#[derive(Debug, Clone)]
pub struct Residuals {
    /// The base joint.
    pub joint: JointIndex,
    /// Per frame: the base joint's generalized forces (its coordinate
    /// order, labels as in the ID output), then `FX FY FZ MX MY MZ` in
    /// ground at the whole-body mass centre.
    pub table: Table,
    /// RMS over the frames of every column of `table`.
    pub rms: Vec<f64>,
}

impl Residuals {
    /// Empty residuals of base joint `joint`.
    pub fn new(model: &Model, joint: JointIndex) -> Self {
        let mut labels: Vec<String> = model.joints[joint]
            .coordinates
            .iter()
            .map(|&k| output_label(model, k))
            .collect();
        labels.extend(GROUND_LABELS.iter().map(|l| format!("{l}_ground_at_com")));
        Self {
            joint,
            table: Table::new("Residuals", labels),
            rms: Vec::new(),
        }
    }

    /// Record the frame just solved by `solver` (`tau` in model order).
    pub fn record(
        &mut self,
        model: &Model,
        solver: &InverseDynamics<'_>,
        t: f64,
        tau: &[f64],
    ) -> Result<(), IdError> {
        let j = self.joint;
        let w = solver.step.dynamics.joint_force[j];
        let force = Vector3::new(w[3], w[4], w[5]);
        let moment_at_m = Vector3::new(w[0], w[1], w[2]);
        let com = mass_center_position(model, &solver.step.kin);
        let moment = moment_at_m + (solver.step.kin.joint_origin[j] - com).cross(&force);
        let mut row: Vec<f64> = model.joints[j]
            .coordinates
            .iter()
            .map(|&k| tau[k])
            .collect();
        row.extend_from_slice(&[force.x, force.y, force.z, moment.x, moment.y, moment.z]);
        self.table.push_row(t, &row)?;
        Ok(())
    }

    /// Compute the RMS of every column.
    pub fn finish(&mut self) {
        let n = self.table.nrows().max(1) as f64;
        self.rms = (0..self.table.ncols())
            .map(|c| (self.table.column(c).map(|v| v * v).sum::<f64>() / n).sqrt())
            .collect();
    }

    /// The table with the RMS written into its description.
    pub fn table_with_rms(&self) -> Table {
        let mut t = self.table.clone();
        t.description.push("RMS over the trial:".into());
        for (l, r) in t.labels.clone().iter().zip(&self.rms) {
            t.description.push(format!("  {l} {r:.8}"));
        }
        t
    }
}
