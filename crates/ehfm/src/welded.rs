//! Approaches 3 and 4 (thesis 4.3.4.3, 4.3.4.4): two half-box bodies, each
//! welded to one hand.
//!
//! At the start of handling t_1 the model is posed at the IK solution and
//! the box pose is fitted to its markers. Each half-box body `box_r`,
//! `box_l` has its frame at its handle centre (the centre of the handle's
//! cross-section, from the box markers and dimensions) with the box's axes;
//! its Weld Joint's child frame is that body frame and its parent frame on
//! the hand is the same place and orientation expressed in the hand:
//! `hand R weld = (GND R hand)^T GND R box` (equation 4.5; equation 4.4's
//! `box R weld = I`, with the box frame in place of ground, which equals it
//! when the box is level). Each half has half the box mass with its centre
//! halfway between the box centre and its weld (figure 4.4) and half the
//! box's inertia about the box centre, moved to its own centre by the
//! parallel-axis theorem, so the two halves together have exactly the
//! box's mass, centre and inertia. The box markers go to the half of their
//! side (R or L in the name's last letter; z >= 0 is right otherwise).
//!
//! Approach 3 adds a WeldConstraint `box_weld` between the halves at the
//! box centre (identity orientation in both); approach 4 omits it for SO
//! and JRA but uses the approach 3 model for IK. One-handed: the whole box
//! is welded to that hand and the two approaches coincide.
//!
//! The model's default coordinates are set to the pose at t_1 so that
//! IK starts assembled (the thesis' step 2). With `--weld-average` the
//! hand poses come from the whole handling phase instead
//! ([`crate::weld_frame`]) and go to [`weld_box_at`].

use std::path::Path;

use msk_mechanics::kinematics::{self, Data};
use msk_model::function::Function;
use msk_model::model::{
    Body, BodyFrame, Constraint, Joint, JointKind, Marker, Model, TransformAxis,
};
use msk_model::rotation::xyz_angles;
use nalgebra::{Isometry3, IsometryMatrix3, Matrix3, Vector3};

use crate::approach1::Hands;
use crate::boxspec::BoxSpec;
use crate::EhfmError;

fn weld_axes() -> [TransformAxis; 6] {
    let unit = [Vector3::x(), Vector3::y(), Vector3::z()];
    std::array::from_fn(|i| TransformAxis {
        coordinates: Vec::new(),
        axis: unit[i % 3],
        function: Function::Constant(0.0),
    })
}

/// What the edit produced, for reports and tests.
#[derive(Debug, Clone)]
pub struct WeldedBox {
    /// The edited model.
    pub model: Model,
    /// Box pose in ground at t_1.
    pub box_pose: Isometry3<f64>,
    /// Handle centres in ground at t_1 (one per hand).
    pub handles: Vec<Vector3<f64>>,
}

/// Build the approach 3 (`constraint = true`) or approach 4 model from
/// `model` posed at `q1` (the IK solution at t_1) and the box markers at
/// t_1 (`frame` with the box's `columns`).
#[allow(clippy::too_many_arguments)]
pub fn weld_box(
    model: &Model,
    q1: &[f64],
    spec: &BoxSpec,
    frame: &[[f64; 3]],
    columns: &[usize],
    hands: &Hands,
    constraint: bool,
    source: &Path,
) -> Result<WeldedBox, EhfmError> {
    let bodies = hands.body_indices(model, source)?;
    let pose = spec.pose(frame, columns).ok_or_else(|| {
        EhfmError::input(
            source,
            "a box marker is missing at the start of handling (t_1)",
        )
    })?;
    let mut data = Data::new(model);
    kinematics::update_positions(model, &mut data, q1);
    let hand_poses: Vec<IsometryMatrix3<f64>> = bodies.iter().map(|&b| data.body_pose[b]).collect();
    weld_box_at(
        model,
        q1,
        spec,
        &pose,
        &hand_poses,
        hands,
        constraint,
        source,
    )
}

/// [`weld_box`] with the box pose and the hand poses (one per hand, in
/// ground) given; `q1` only sets the model's default coordinates.
#[allow(clippy::too_many_arguments)]
pub fn weld_box_at(
    model: &Model,
    q1: &[f64],
    spec: &BoxSpec,
    pose: &Isometry3<f64>,
    hand_poses: &[IsometryMatrix3<f64>],
    hands: &Hands,
    constraint: bool,
    source: &Path,
) -> Result<WeldedBox, EhfmError> {
    let bodies = hands.body_indices(model, source)?;
    if hand_poses.len() != bodies.len() {
        return Err(EhfmError::Computation(format!(
            "{} hand poses for {} hands",
            hand_poses.len(),
            bodies.len()
        )));
    }
    let pose = *pose;
    let r_box = pose.rotation.to_rotation_matrix().into_inner();
    let mut out = model.clone();
    out.name = format!("{}_approach{}", model.name, if constraint { 3 } else { 4 });
    for (k, c) in out.coordinates.iter_mut().enumerate() {
        c.default_value = q1[k];
    }
    let one = bodies.len() == 1;
    let sides: Vec<(&str, Vector3<f64>)> = if one {
        let h = if hands.bodies[0].ends_with('l') {
            spec.handle_l
        } else {
            spec.handle_r
        };
        vec![("box", h)]
    } else {
        vec![("box_r", spec.handle_r), ("box_l", spec.handle_l)]
    };
    let mut handles = Vec::new();
    let share = 1.0 / sides.len() as f64;
    let i_box = spec.inertia_matrix();
    let mut half_bodies = Vec::new();
    for (((name, handle), &hb), hand) in sides.iter().zip(&bodies).zip(hand_poses) {
        if out.body_index(name).is_some() {
            return Err(EhfmError::input(
                source,
                format!("model `{}` already has a body `{name}`", model.name),
            ));
        }
        let h_ground = pose * nalgebra::Point3::from(*handle);
        handles.push(h_ground.coords);
        let r_hand = hand.rotation.matrix();
        let in_hand = hand.inverse() * h_ground;
        let orient = xyz_angles(&(r_hand.transpose() * r_box));
        // Half-box centre halfway between box centre (-handle in the half's
        // frame) and the weld (origin).
        let com = -handle / 2.0 * if one { 2.0 } else { 1.0 };
        let d = com + handle; // from box centre to the half's centre
        let m = spec.mass * share;
        let i_half =
            i_box * share - m * (d.norm_squared() * Matrix3::identity() - d * d.transpose());
        let b = out.bodies.len();
        out.bodies.push(Body {
            name: (*name).to_owned(),
            mass: m,
            mass_center: com,
            inertia: Body::inertia_components(&i_half),
            joint: Some(out.joints.len()),
            visual: Vec::new(),
        });
        out.tree_order.push(out.joints.len());
        out.joints.push(Joint {
            name: format!("weld_{name}"),
            kind: JointKind::Weld,
            parent_frame: BodyFrame {
                name: format!("{}_{name}_offset", model.bodies[hb].name),
                body: hb,
                translation: in_hand.coords,
                orientation: orient,
            },
            child_frame: BodyFrame {
                name: format!("{name}_offset"),
                body: b,
                translation: Vector3::zeros(),
                orientation: Vector3::zeros(),
            },
            coordinates: Vec::new(),
            axes: weld_axes(),
        });
        half_bodies.push((b, *handle));
    }
    for (mname, p) in &spec.markers {
        if out.marker_index(mname).is_some() {
            return Err(EhfmError::input(
                source,
                format!("model `{}` already has a marker `{mname}`", model.name),
            ));
        }
        let right = match mname.chars().last() {
            Some('R') => true,
            Some('L') => false,
            _ => p.z >= 0.0,
        };
        let (b, handle) = if one || right {
            half_bodies[0]
        } else {
            half_bodies[1]
        };
        out.markers.push(Marker {
            name: mname.clone(),
            body: b,
            location: p - handle,
            fixed: false,
        });
    }
    if constraint && !one {
        let (br, hr) = half_bodies[0];
        let (bl, hl) = half_bodies[1];
        out.constraints.push(Constraint::Weld {
            name: "box_weld".into(),
            enforced: true,
            frame1: BodyFrame {
                name: "box_r_center".into(),
                body: br,
                translation: -hr,
                orientation: Vector3::zeros(),
            },
            frame2: BodyFrame {
                name: "box_l_center".into(),
                body: bl,
                translation: -hl,
                orientation: Vector3::zeros(),
            },
        });
    }
    Ok(WeldedBox {
        model: out,
        box_pose: pose,
        handles,
    })
}
