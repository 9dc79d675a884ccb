//! Which reactions to report: joints, the body they act on, the frame they
//! are expressed in (`JointReaction::setupReactionList`).

use msk_mechanics::kinematics::{body_frame_transform, Data};
use msk_model::model::{BodyFrame, BodyIndex, JointIndex};
use msk_model::Model;
use nalgebra::{IsometryMatrix3, Point3, Vector3};

use crate::JraError;

/// A frame fixed on a body that results are expressed in.
#[derive(Debug, Clone)]
pub struct ExpressFrame {
    /// The frame's own name (what OpenSim's labels use).
    pub name: String,
    /// The body the frame is fixed on (0 = ground).
    pub body: BodyIndex,
    /// The frame in its body.
    pub in_body: IsometryMatrix3<f64>,
}

impl ExpressFrame {
    /// A body's own frame.
    pub fn body(model: &Model, body: BodyIndex) -> Self {
        Self {
            name: model.bodies[body].name.clone(),
            body,
            in_body: IsometryMatrix3::identity(),
        }
    }

    fn offset(frame: &BodyFrame) -> Self {
        Self {
            name: frame.name.clone(),
            body: frame.body,
            in_body: body_frame_transform(frame),
        }
    }

    /// Pose of the frame in ground; `kin` at positions.
    pub fn pose(&self, kin: &Data) -> IsometryMatrix3<f64> {
        kin.body_pose[self.body] * self.in_body
    }

    /// A ground vector expressed in this frame.
    pub fn express(&self, kin: &Data, v: &Vector3<f64>) -> Vector3<f64> {
        self.pose(kin).rotation.inverse() * v
    }

    /// A ground point as a station of this frame.
    pub fn station(&self, kin: &Data, p: &Vector3<f64>) -> Vector3<f64> {
        (self.pose(kin).inverse() * Point3::from(*p)).coords
    }
}

/// One reported reaction.
#[derive(Debug, Clone)]
pub struct ReactionKey {
    /// The joint.
    pub joint: JointIndex,
    /// On the child body (at M) or on the parent body (at F).
    pub on_child: bool,
    /// The base body the reaction acts on (named in the labels).
    pub on_body: BodyIndex,
    /// The frame the force, moment and point are expressed in.
    pub frame: ExpressFrame,
}

impl ReactionKey {
    /// `<joint>_on_<body>_in_<frame>`.
    pub fn label_root(&self, model: &Model) -> String {
        format!(
            "{}_on_{}_in_{}",
            model.joints[self.joint].name, model.bodies[self.on_body].name, self.frame.name
        )
    }
}

/// A frame by name, in OpenSim's order: a component path from the model
/// (`ground`, `/bodyset/rod1`, `/jointset/pin1/rod1_offset`), a body, a
/// joint's offset frame (`pin1/rod1_offset`), then the keywords `child` /
/// `parent` (any case), which mean the base body of that joint frame.
pub fn resolve_frame(
    model: &Model,
    joint: JointIndex,
    name: &str,
) -> Result<ExpressFrame, JraError> {
    let path = name.trim_start_matches('/');
    let path = path.strip_prefix("bodyset/").unwrap_or(path);
    if let Some(b) = model.body_index(path) {
        return Ok(ExpressFrame::body(model, b));
    }
    let in_joints = path.strip_prefix("jointset/").unwrap_or(path);
    if let Some((j, f)) = in_joints.split_once('/') {
        if let Some(j) = model.joint_index(j) {
            let joint = &model.joints[j];
            for frame in [&joint.parent_frame, &joint.child_frame] {
                if frame.name == f {
                    return Ok(ExpressFrame::offset(frame));
                }
            }
        }
    }
    let joint = &model.joints[joint];
    match name.to_lowercase().as_str() {
        "child" => Ok(ExpressFrame::body(model, joint.child_frame.body)),
        "parent" => Ok(ExpressFrame::body(model, joint.parent_frame.body)),
        _ => Err(JraError::Selection(format!(
            "express_in_frame {name:?} is not a frame of model {:?} (expected ground, a body \
             name, <joint>/<offset frame>, or the keyword child or parent); bodies: {:?}",
            model.name,
            model
                .bodies
                .iter()
                .map(|b| b.name.as_str())
                .collect::<Vec<_>>()
        ))),
    }
}

/// `joint_names`, `apply_on_bodies`, `express_in_frame` resolved against
/// `model`. `ALL` (any case, first entry) selects every joint in JointSet
/// order; `on` and `frames` hold one entry for all joints or one per joint.
/// Unlike OpenSim, which warns and drops an unknown joint, an unknown
/// joint is an error.
pub fn resolve(
    model: &Model,
    joints: &[String],
    on: &[String],
    frames: &[String],
) -> Result<Vec<ReactionKey>, JraError> {
    let all = joints.is_empty() || joints[0].eq_ignore_ascii_case("all");
    let joints: Vec<JointIndex> = if all {
        (0..model.joints.len()).collect()
    } else {
        joints
            .iter()
            .map(|n| {
                model.joint_index(n).ok_or_else(|| {
                    JraError::Selection(format!(
                        "joint {n:?} is not a joint of model {:?}; expected one of {:?}",
                        model.name,
                        model
                            .joints
                            .iter()
                            .map(|j| j.name.as_str())
                            .collect::<Vec<_>>()
                    ))
                })
            })
            .collect::<Result<_, _>>()?
    };
    let pick = |list: &[String], what: &str, default: &str, i: usize| -> Result<String, JraError> {
        match list.len() {
            0 => Ok(default.to_string()),
            1 => Ok(list[0].clone()),
            n if n == joints.len() => Ok(list[i].clone()),
            n => Err(JraError::Usage(format!(
                "{what} has {n} entries; expected 1 or one per joint ({})",
                joints.len()
            ))),
        }
    };
    let mut keys = Vec::with_capacity(joints.len());
    for (i, &j) in joints.iter().enumerate() {
        let on_name = pick(on, "apply_on_bodies", "child", i)?.to_lowercase();
        let on_child = match on_name.as_str() {
            "child" => true,
            "parent" => false,
            other => {
                return Err(JraError::Usage(format!(
                    "apply_on_bodies {other:?}: expected child or parent"
                )))
            }
        };
        let joint = &model.joints[j];
        let on_body = if on_child {
            joint.child_frame.body
        } else {
            joint.parent_frame.body
        };
        let frame = resolve_frame(model, j, &pick(frames, "express_in_frame", "ground", i)?)?;
        keys.push(ReactionKey {
            joint: j,
            on_child,
            on_body,
            frame,
        });
    }
    Ok(keys)
}

#[cfg(test)]
mod tests {
    use super::*;
    use msk_model_builder::{ModelBuilder, Offset};

    fn model() -> Model {
        let mut b = ModelBuilder::new("m");
        b.add_body("a", 1.0, Vector3::zeros(), [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]);
        b.add_pin_joint(
            "pin",
            "ground",
            Offset::at(Vector3::new(0.0, 1.0, 0.0)),
            "a",
            Offset::at(Vector3::new(0.0, 0.5, 0.0)),
            "q",
        );
        b.build().unwrap()
    }

    #[test]
    fn keywords_mean_the_base_body() {
        let m = model();
        let child = resolve_frame(&m, 0, "Child").unwrap();
        assert_eq!((child.name.as_str(), child.body), ("a", 1));
        assert_eq!(child.in_body, IsometryMatrix3::identity());
        let parent = resolve_frame(&m, 0, "parent").unwrap();
        assert_eq!((parent.name.as_str(), parent.body), ("ground", 0));
    }

    #[test]
    fn offset_frames_by_joint_path() {
        let m = model();
        let name = m.joints[0].child_frame.name.clone();
        for text in [format!("pin/{name}"), format!("/jointset/pin/{name}")] {
            let f = resolve_frame(&m, 0, &text).unwrap();
            assert_eq!(f.name, name);
            assert_eq!(f.in_body.translation.vector, Vector3::new(0.0, 0.5, 0.0));
        }
        assert_eq!(resolve_frame(&m, 0, "/bodyset/a").unwrap().body, 1);
        assert!(resolve_frame(&m, 0, "pin/nothing").is_err());
    }

    #[test]
    fn all_and_broadcast() {
        let m = model();
        let k = resolve(&m, &["ALL".into()], &["parent".into()], &[]).unwrap();
        assert_eq!(k.len(), 1);
        assert!(!k[0].on_child);
        assert_eq!(k[0].label_root(&m), "pin_on_ground_in_ground");
    }
}
