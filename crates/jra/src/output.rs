//! Output columns: OpenSim's nine per reaction, then the spine helpers.
//!
//! - `<joint>_on_<body>_in_<frame>_{fx,fy,fz,mx,my,mz,px,py,pz}` per
//!   selected reaction, in selection order (`JointReaction::constructColumnLabels`);
//! - with [`OutputOptions::resultant`], `<joint>_on_<body>_in_<frame>_resultant`
//!   = |f| per reaction, after the nine;
//! - per [`Decompose`], `<joint>_compression`, `<joint>_shear_<a>`,
//!   `<joint>_shear_<b>`: the force the parent exerts on the child,
//!   expressed in the **child body frame**, its component along the named
//!   axis (positive when the parent pushes the child along the axis, i.e.
//!   the joint is compressed when the axis points from the joint into the
//!   child, as the y axis of a vertebra frame points superiorly) and the
//!   other two components, in x-y-z order.

use msk_formats::Table;
use msk_model::model::JointIndex;
use msk_model::Model;

use crate::solver::JointReaction;
use crate::{JraError, ReactionKey};

/// Compression and shear at one joint.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Decompose {
    /// The joint.
    pub joint: JointIndex,
    /// The compression axis of the child body frame (0 = x, 1 = y, 2 = z).
    pub axis: usize,
}

impl Decompose {
    /// Parse `JOINT[:AXIS]` (axis x, y or z; y by default).
    pub fn parse(model: &Model, text: &str) -> Result<Self, JraError> {
        let (name, axis) = match text.split_once(':') {
            Some((n, a)) => (n, a),
            None => (text, "y"),
        };
        let axis = match axis.to_lowercase().as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            other => {
                return Err(JraError::Usage(format!(
                    "--decompose {text:?}: axis {other:?}; expected x, y or z"
                )))
            }
        };
        let joint = model.joint_index(name).ok_or_else(|| {
            JraError::Selection(format!(
                "--decompose {text:?}: {name:?} is not a joint of model {:?}",
                model.name
            ))
        })?;
        Ok(Self { joint, axis })
    }

    /// The two shear axes, in x-y-z order.
    pub fn shear_axes(&self) -> [usize; 2] {
        match self.axis {
            0 => [1, 2],
            1 => [0, 2],
            _ => [0, 1],
        }
    }
}

/// Which columns beyond OpenSim's nine per reaction.
#[derive(Debug, Clone, Default)]
pub struct OutputOptions {
    /// Add the force magnitude of every reaction.
    pub resultant: bool,
    /// Add compression and shear at these joints.
    pub decompose: Vec<Decompose>,
}

const AXES: [&str; 3] = ["x", "y", "z"];
const SUFFIXES: [&str; 9] = ["fx", "fy", "fz", "mx", "my", "mz", "px", "py", "pz"];

/// Column labels (time excluded).
pub fn labels(model: &Model, keys: &[ReactionKey], options: &OutputOptions) -> Vec<String> {
    let mut labels = Vec::new();
    for key in keys {
        let root = key.label_root(model);
        labels.extend(SUFFIXES.iter().map(|s| format!("{root}_{s}")));
    }
    if options.resultant {
        labels.extend(
            keys.iter()
                .map(|k| format!("{}_resultant", k.label_root(model))),
        );
    }
    for d in &options.decompose {
        let name = &model.joints[d.joint].name;
        labels.push(format!("{name}_compression"));
        for a in d.shear_axes() {
            labels.push(format!("{name}_shear_{}", AXES[a]));
        }
    }
    labels
}

/// An empty table with OpenSim's name and description.
pub fn table(model: &Model, keys: &[ReactionKey], options: &OutputOptions) -> Table {
    let mut t = Table::new("Joint Reaction Loads", labels(model, keys, options));
    t.description = vec![
        String::new(),
        "This file contains the reaction forces and moments".into(),
        "applied to the specified body of a joint pair and expressed  in the specified reference frame.".into(),
        String::new(),
        "Units are S.I. units (seconds, meters, Newtons, ...)".into(),
    ];
    t
}

/// One output row after `solver.solve`, into `row` (its length is the
/// number of labels). Does not allocate.
pub fn fill_row(
    solver: &JointReaction<'_>,
    keys: &[ReactionKey],
    options: &OutputOptions,
    row: &mut [f64],
) {
    let model = solver.model();
    let mut i = 0;
    for key in keys {
        let r = solver.reaction(key);
        for v in [r.force, r.moment, r.point] {
            row[i..i + 3].copy_from_slice(v.as_slice());
            i += 3;
        }
    }
    if options.resultant {
        for key in keys {
            row[i] = solver.reaction(key).force.norm();
            i += 1;
        }
    }
    for d in &options.decompose {
        let child = model.joints[d.joint].child_frame.body;
        let (_, f) = solver.on_child(d.joint);
        let f = solver.kin.body_pose[child].rotation.inverse() * f;
        row[i] = f[d.axis];
        let [a, b] = d.shear_axes();
        row[i + 1] = f[a];
        row[i + 2] = f[b];
        i += 3;
    }
}
