//! The model's actuators (OpenSim's `Model::getActuators()`: every
//! actuator of the ForceSet, muscles included, in ForceSet order), a force
//! file mapped onto them (`JointReaction::loadForcesFromFile`,
//! `Storage::getDataAtTime`: linear interpolation in time), and the forces
//! each actuator applies for a given actuation (`overrideActuation`):
//!
//! - a muscle: its tension along the current path, at both ends of every
//!   segment that joins two bodies (`GeometryPath::produceForces`), and
//!   `(R dp/dq) . F` on a MovingPathPoint's coordinate;
//! - `CoordinateActuator`: a generalized force on its coordinate;
//! - `PointActuator`: `F * unit(direction)` at its point;
//! - `TorqueActuator`: `F * unit(axis)` on body A and the opposite on B;
//! - `PointToPointActuator`: `F * unit(pA - pB)` on A at pA, the opposite
//!   on B at pB.

use std::path::{Path, PathBuf};

use msk_formats::Table;
use msk_mechanics::dynamics::AppliedForces;
use msk_mechanics::kinematics::Data;
use msk_model::model::{ForceKind, PointToPointActuator};
use msk_model::Model;
use msk_muscle::path::{evaluate_path, PathSet, PathWorkspace, PreparedKind};
use msk_muscle::wrap::PathElement;
use nalgebra::{Point3, Vector3};

use crate::JraError;

/// The model's actuators and the prepared paths of its muscles.
#[derive(Debug, Clone)]
pub struct ActuatorSet {
    /// Index in [`Model::forces`] of each actuator, ForceSet order.
    pub forces: Vec<usize>,
    /// Each actuator's index in [`ActuatorSet::paths`] (muscles only).
    path_of: Vec<Option<usize>>,
    /// The muscles' paths.
    pub paths: PathSet,
}

impl ActuatorSet {
    /// The actuators of `model` (disabled ones included, as OpenSim lists them).
    pub fn new(model: &Model) -> Result<Self, JraError> {
        let paths = PathSet::new(model)?;
        let forces: Vec<usize> = model
            .forces
            .iter()
            .enumerate()
            .filter(|(_, f)| f.kind.is_actuator())
            .map(|(i, _)| i)
            .collect();
        let path_of = forces
            .iter()
            .map(|&i| paths.forces.iter().position(|&p| p == i))
            .collect();
        Ok(Self {
            forces,
            path_of,
            paths,
        })
    }

    /// Number of actuators.
    pub fn len(&self) -> usize {
        self.forces.len()
    }

    /// Whether the model has no actuator.
    pub fn is_empty(&self) -> bool {
        self.forces.is_empty()
    }

    /// Whether actuator `a` is a muscle (the others are the reserve and
    /// residual actuators of a static optimization).
    pub fn is_muscle(&self, model: &Model, a: usize) -> bool {
        matches!(model.forces[self.forces[a]].kind, ForceKind::Muscle(_))
    }

    /// Actuator names, ForceSet order.
    pub fn names<'a>(&'a self, model: &'a Model) -> impl Iterator<Item = &'a str> + 'a {
        self.forces
            .iter()
            .map(move |&i| model.forces[i].name.as_str())
    }

    /// Add the forces of actuator `a` producing actuation `value` to `out`.
    /// `kin` must be at positions; `ws` is the path workspace.
    pub fn apply(
        &self,
        model: &Model,
        kin: &Data,
        a: usize,
        value: f64,
        ws: &mut PathWorkspace,
        out: &mut AppliedForces,
    ) {
        let force = &model.forces[self.forces[a]];
        if !force.applies_force || value == 0.0 {
            return;
        }
        let at = |b: usize, p: &Vector3<f64>| (kin.body_pose[b] * Point3::from(*p)).coords;
        match &force.kind {
            ForceKind::Muscle(_) => {
                if let Some(p) = self.path_of[a] {
                    apply_tension(model, kin, &self.paths.paths[p], value, ws, out);
                }
            }
            ForceKind::CoordinateActuator { coordinate, .. } => {
                out.add_mobility(*coordinate, value)
            }
            ForceKind::PointActuator(a) => {
                let pose = &kin.body_pose[a.body];
                let f = a.force_in_ground(&pose.rotation, value);
                out.add_force_at(a.body, &a.point_in_ground(pose), &f);
            }
            ForceKind::TorqueActuator(a) => {
                let t = a.torque_in_ground(&kin.body_pose[a.body_a].rotation, value);
                out.add_torque(a.body_a, &t);
                out.add_torque(a.body_b, &(-t));
            }
            ForceKind::PointToPointActuator(PointToPointActuator {
                body_a,
                point_a,
                body_b,
                point_b,
                points_are_global,
                ..
            }) => {
                let (pa, pb) = if *points_are_global {
                    (*point_a, *point_b)
                } else {
                    (at(*body_a, point_a), at(*body_b, point_b))
                };
                let f = (pa - pb).normalize() * value;
                out.add_force_at(*body_a, &pa, &f);
                out.add_force_at(*body_b, &pb, &(-f));
            }
            _ => {}
        }
    }
}

/// A muscle tension along its current path (`GeometryPath::produceForces`).
fn apply_tension(
    model: &Model,
    kin: &Data,
    path: &msk_muscle::path::MusclePath,
    tension: f64,
    ws: &mut PathWorkspace,
    out: &mut AppliedForces,
) {
    evaluate_path(model, kin, path, ws);
    let wrap = ws.wrap_workspace();
    let body = |e: PathElement| match e {
        PathElement::Point(k) => path.points[k].body,
        PathElement::WrapStart(w) | PathElement::WrapEnd(w) => path.wraps[w].body,
    };
    for i in 1..wrap.positions.len() {
        let (e0, e1) = (wrap.elements[i - 1], wrap.elements[i]);
        let (b0, b1) = (body(e0), body(e1));
        if b0 == b1 {
            continue;
        }
        let (p0, p1) = (wrap.positions[i - 1], wrap.positions[i]);
        let r = p1 - p0;
        let f = r * (tension / r.norm());
        out.add_force_at(b0, &p0, &f);
        out.add_force_at(b1, &p1, &(-f));
        moving_term(kin, path, e0, b0, &f, out);
        moving_term(kin, path, e1, b1, &(-f), out);
    }
}

/// The generalized force `(R dp/dq) . F` of a MovingPathPoint.
fn moving_term(
    kin: &Data,
    path: &msk_muscle::path::MusclePath,
    element: PathElement,
    body: usize,
    force: &Vector3<f64>,
    out: &mut AppliedForces,
) {
    let PathElement::Point(k) = element else {
        return;
    };
    let PreparedKind::Moving(axes) = &path.points[k].kind else {
        return;
    };
    let rotation = kin.body_pose[body].rotation;
    for (a, axis) in axes.iter().enumerate() {
        if let Some(c) = axis.coordinate() {
            let (_, d) = axis.eval(&kin.q);
            out.add_mobility(c, d * rotation.matrix().column(a).dot(force));
        }
    }
}

/// Whether `label` is a record value OpenSim's ForceReporter writes for a
/// force that is not an actuator (msk-so's force file holds them too): an
/// ExternalForce's `<body>_<force>_F|p|T<x|y|z>`, or any column named
/// after another force of the model (`<force>` or `<force>_<record>`).
fn is_record_column(model: &Model, label: &str) -> bool {
    const SUFFIXES: [&str; 9] = [
        "_Fx", "_Fy", "_Fz", "_px", "_py", "_pz", "_Tx", "_Ty", "_Tz",
    ];
    let external = SUFFIXES.iter().any(|s| label.ends_with(s))
        && model
            .bodies
            .iter()
            .any(|b| label.len() > b.name.len() && label.starts_with(&format!("{}_", b.name)));
    let other_force = model.forces.iter().any(|f| {
        !f.kind.is_actuator() && (label == f.name || label.starts_with(&format!("{}_", f.name)))
    });
    external || other_force
}

/// A force file mapped onto the model's actuators.
#[derive(Debug, Clone)]
pub struct ActuatorForces {
    table: Table,
    /// For each actuator, its column in the table.
    columns: Vec<usize>,
    /// Interpolated row (workspace).
    row: Vec<f64>,
    /// Notes (extra columns ignored).
    pub warnings: Vec<String>,
    /// The columns that name no actuator of the model (other forces'
    /// record columns aside).
    pub ignored: Vec<String>,
}

impl ActuatorForces {
    /// Map `table` (read from `path`) onto `set`: every actuator must have
    /// a column of its name; extra columns are ignored, with a warning
    /// unless they are other forces' record columns (OpenSim warns about
    /// every extra column). Values must be finite.
    pub fn new(
        model: &Model,
        set: &ActuatorSet,
        table: Table,
        path: &Path,
    ) -> Result<Self, JraError> {
        let input = |message: String| JraError::Input {
            path: PathBuf::from(path),
            message,
        };
        if table.nrows() == 0 {
            return Err(input("no rows; expected actuator forces".into()));
        }
        let mut columns = Vec::with_capacity(set.len());
        let mut missing = Vec::new();
        for name in set.names(model) {
            match table.column_index(name) {
                Some(c) => columns.push(c),
                None => missing.push(name.to_string()),
            }
        }
        if !missing.is_empty() {
            return Err(input(format!(
                "the force file's columns do not match the model's actuators: {} of {} actuators \
                 have no column ({:?}{}); expected one column per actuator, named after it",
                missing.len(),
                set.len(),
                &missing[..missing.len().min(8)],
                if missing.len() > 8 { ", ..." } else { "" }
            )));
        }
        for &c in &columns {
            if let Some((i, v)) = table.column(c).enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(input(format!(
                    "column {:?} at time {} is {v}; expected a finite force",
                    table.labels[c], table.time[i]
                )));
            }
        }
        let mut warnings = Vec::new();
        let extra: Vec<String> = table
            .labels
            .iter()
            .enumerate()
            .filter(|(j, l)| !columns.contains(j) && !is_record_column(model, l))
            .map(|(_, l)| l.clone())
            .collect();
        if !extra.is_empty() {
            warnings.push(format!(
                "{}: {} columns are not actuators of the model and are ignored: {:?}",
                path.display(),
                extra.len(),
                &extra[..extra.len().min(8)]
            ));
        }
        let row = vec![0.0; table.ncols()];
        Ok(Self {
            table,
            columns,
            row,
            warnings,
            ignored: extra,
        })
    }

    /// Time span of the file.
    pub fn span(&self) -> [f64; 2] {
        [self.table.time[0], self.table.time[self.table.nrows() - 1]]
    }

    /// The actuator forces at `t` (linear interpolation, clamped), one per
    /// actuator, into `out`. Does not allocate.
    pub fn at(&mut self, t: f64, out: &mut [f64]) {
        self.table.interpolate_row(t, &mut self.row);
        for (o, &c) in out.iter_mut().zip(&self.columns) {
            *o = self.row[c];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use msk_model::model::Force;
    use msk_model_builder::{ModelBuilder, Offset};

    #[test]
    fn other_forces_record_columns_are_not_reported_as_extra() {
        let mut b = ModelBuilder::new("pendulum");
        b.add_body(
            "link",
            1.0,
            Vector3::zeros(),
            [0.1, 0.1, 0.1, 0.0, 0.0, 0.0],
        );
        b.add_pin_joint(
            "pin",
            "ground",
            Offset::identity(),
            "link",
            Offset::identity(),
            "q",
        );
        let mut model = b.build().unwrap();
        model.forces.push(Force {
            name: "motor".into(),
            class: "CoordinateActuator".into(),
            applies_force: true,
            kind: ForceKind::CoordinateActuator {
                coordinate: 0,
                optimal_force: 1.0,
                control: [-1.0, 1.0],
            },
            extra: Vec::new(),
        });
        let set = ActuatorSet::new(&model).unwrap();
        let labels = [
            "motor",
            "link_grf_Fx",
            "link_grf_pz",
            "residual_q",
            "link_other",
        ];
        let mut t = Table::new("f", labels.iter().map(|s| s.to_string()).collect());
        t.push_row(0.0, &[1.0; 5]).unwrap();
        let f = ActuatorForces::new(&model, &set, t, Path::new("f.sto")).unwrap();
        assert_eq!(
            f.ignored,
            vec!["residual_q".to_string(), "link_other".into()]
        );
        assert_eq!(f.warnings.len(), 1);
    }
}
