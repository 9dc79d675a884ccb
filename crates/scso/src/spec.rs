//! What the stability constraint covers: joint axes, their levels, the
//! stiffness coefficient per muscle, and the axis frame.

use msk_model::model::{BodyIndex, JointIndex, Model};
use msk_muscle::path::{MusclePath, PathSet};

use crate::error::ScsoError;
use crate::geometry::{Axis, AxisFrame, Topology};

/// One stability row: `S >= level` about `axis` of `joint`.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityRow {
    /// Joint.
    pub joint: JointIndex,
    /// Axis.
    pub axis: Axis,
    /// Required stability level (N m); 0 is the necessary condition.
    pub level: f64,
    /// `<joint>_<axis>` (the column name in the stability file).
    pub name: String,
}

/// Settings of the stability constraint.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilitySpec {
    /// Rows, in joint order then axis order.
    pub rows: Vec<StabilityRow>,
    /// Stiffness coefficient q per actuator (ignored for non-muscles).
    pub q: Vec<f64>,
    /// Frame of the joint-fixed axes.
    pub axis_frame: AxisFrame,
}

/// Bodies a prepared path touches (points and wrap objects).
pub fn path_bodies(path: &MusclePath) -> impl Iterator<Item = BodyIndex> + '_ {
    path.points
        .iter()
        .map(|p| p.body)
        .chain(path.wraps.iter().map(|w| w.body))
}

/// Whether `path` can have points on both sides of a joint.
pub fn can_cross(path: &MusclePath, child_side: &[bool]) -> bool {
    let mut bodies = path_bodies(path);
    let first = bodies.next();
    first.is_some_and(|b0| bodies.any(|b| child_side[b] != child_side[b0]))
}

/// Joints with a coordinate that some muscle path crosses (the default
/// selection: a joint no muscle crosses cannot be stabilized by muscles).
pub fn crossed_joints(model: &Model, paths: &PathSet) -> Vec<JointIndex> {
    let topo = Topology::new(model);
    (0..model.joints.len())
        .filter(|&j| {
            !model.joints[j].coordinates.is_empty()
                && paths
                    .paths
                    .iter()
                    .any(|p| can_cross(p, &topo.child_side[j]))
        })
        .collect()
}

/// Names of the muscles whose path crosses joint `joint`.
pub fn crossing_muscles<'a>(model: &Model, paths: &'a PathSet, joint: JointIndex) -> Vec<&'a str> {
    let topo = Topology::new(model);
    paths
        .paths
        .iter()
        .filter(|p| can_cross(p, &topo.child_side[joint]))
        .map(|p| p.name.as_str())
        .collect()
}

impl StabilitySpec {
    /// Rows for `joints` (names; None: [`crossed_joints`]) and `axes`, each
    /// at `level`, with the same `q` for all `n_actuators`.
    pub fn new(
        model: &Model,
        paths: &PathSet,
        joints: Option<&[String]>,
        axes: &[Axis],
        level: f64,
        q: f64,
        n_actuators: usize,
    ) -> Result<Self, ScsoError> {
        let js = match joints {
            None => crossed_joints(model, paths),
            Some(names) => names
                .iter()
                .filter(|n| !n.trim().is_empty())
                .map(|n| {
                    model.joint_index(n).ok_or_else(|| {
                        ScsoError::Usage(format!(
                            "--joints: {n:?} is not a joint of model {:?}; expected one of {:?}",
                            model.name,
                            model.joints.iter().map(|j| &j.name).collect::<Vec<_>>()
                        ))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?,
        };
        if joints.is_some() {
            let crossed = crossed_joints(model, paths);
            if let Some(&j) = js.iter().find(|j| !crossed.contains(j)) {
                return Err(ScsoError::Usage(format!(
                    "--joints: no muscle of model {:?} crosses joint {:?}, so muscles cannot \
                     stabilize it; expected joints that muscles cross: {:?}",
                    model.name,
                    model.joints[j].name,
                    crossed
                        .iter()
                        .map(|&c| &model.joints[c].name)
                        .collect::<Vec<_>>()
                )));
            }
        }
        let mut rows = Vec::new();
        for j in js {
            for &axis in axes {
                rows.push(StabilityRow {
                    joint: j,
                    axis,
                    level,
                    name: format!("{}_{}", model.joints[j].name, axis.letter()),
                });
            }
        }
        Ok(Self {
            rows,
            q: vec![q; n_actuators],
            axis_frame: AxisFrame::default(),
        })
    }

    /// Set the level of the rows named in `levels` (`joint_axis` or
    /// `joint` for all its axes).
    pub fn set_levels(&mut self, levels: &[(String, f64)]) -> Result<(), ScsoError> {
        for (name, v) in levels {
            let mut hit = false;
            for r in &mut self.rows {
                if &r.name == name || r.name.rsplit_once('_').is_some_and(|(j, _)| j == name) {
                    r.level = *v;
                    hit = true;
                }
            }
            if !hit {
                return Err(ScsoError::Usage(format!(
                    "--stability-level {name}={v}: no selected joint axis {name:?}; selected: {:?}",
                    self.rows.iter().map(|r| &r.name).collect::<Vec<_>>()
                )));
            }
        }
        Ok(())
    }
}
