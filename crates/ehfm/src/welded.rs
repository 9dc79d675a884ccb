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
//! IK starts assembled (the thesis' step 2).

use std::path::Path;

use msk_model::function::Function;
use msk_model::kinematics::{self, Data};
use msk_model::model::{
    Body, BodyFrame, Constraint, Joint, JointKind, Marker, Model, TransformAxis,
};
use nalgebra::{
    Isometry3, IsometryMatrix3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3, Vector4,
};

use crate::approach1::Hands;
use crate::boxspec::BoxSpec;
use crate::EhfmError;

/// Body-fixed X-Y-Z Euler angles of `r` (OpenSim's frame orientation).
pub fn xyz_angles(r: &Matrix3<f64>) -> Vector3<f64> {
    let b = r[(0, 2)].clamp(-1.0, 1.0).asin();
    let a = (-r[(1, 2)]).atan2(r[(2, 2)]);
    let c = (-r[(0, 1)]).atan2(r[(0, 0)]);
    Vector3::new(a, b, c)
}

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
    frame: &[Vector3<f64>],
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

/// Hand poses for [`weld_box_at`] from the whole handling phase instead of
/// t_1 alone.
///
/// For every IK frame in `window` the box pose relative to each hand,
/// `hand^-1 box` (box from its markers), is averaged (mean translation;
/// normalized sum of sign-aligned quaternions). A single frame carries
/// that frame's IK error of the hand (with few markers on the hand its
/// orientation is the least determined); the average over the phase the
/// box is held spreads it out.
///
/// With two hands the averages are not used as they are: each is within a
/// fraction of a millimetre and a degree of the truth, but together they
/// fix the pose of one hand relative to the other, `rel_r rel_l^-1`, which
/// no IK frame realizes, and the arms (5 degrees of freedom each, no
/// pronation) close such a loop only in postures far from the measured
/// one: IK held the constraint (1e-12) with the box markers 4-5 cm off at
/// every frame. Instead the welds come from one IK configuration, which
/// closes the loop by construction: the frame
/// of the phase whose hand-to-hand pose is nearest the averaged one
/// (translation plus 0.2 m times the angle, about the box half-width),
/// with the box where the two averaged relative poses put it on average
/// in that frame. Each hand is then placed so that its weld holds at
/// `box_pose` (the box at t_1).
#[allow(clippy::too_many_arguments)]
pub fn handling_hand_poses(
    model: &Model,
    motion: &msk_model::motion::Motion,
    markers: &msk_model::formats::MarkerTable,
    spec: &BoxSpec,
    columns: &[usize],
    window: [f64; 2],
    hands: &Hands,
    box_pose: &Isometry3<f64>,
    source: &Path,
) -> Result<Vec<IsometryMatrix3<f64>>, EhfmError> {
    let bodies = hands.body_indices(model, source)?;
    let mut data = Data::new(model);
    let mut translation = vec![Vector3::zeros(); bodies.len()];
    let mut quaternion = vec![Vector4::zeros(); bodies.len()];
    let mut first: Vec<Option<Vector4<f64>>> = vec![None; bodies.len()];
    let mut count = 0usize;
    for (i, &t) in motion.time.iter().enumerate() {
        if t < window[0] || t > window[1] {
            continue;
        }
        let Some(row) = markers.nearest_row(t) else {
            continue;
        };
        let Some(b) = spec.pose(markers.frame(row), columns) else {
            continue;
        };
        kinematics::update_positions(model, &mut data, motion.q(i));
        let b = IsometryMatrix3::from_parts(b.translation, b.rotation.to_rotation_matrix());
        for (h, &hb) in bodies.iter().enumerate() {
            let rel = data.body_pose[hb].inverse() * b;
            translation[h] += rel.translation.vector;
            let q = UnitQuaternion::from_rotation_matrix(&rel.rotation).coords;
            let reference = *first[h].get_or_insert(q);
            quaternion[h] += if q.dot(&reference) < 0.0 { -q } else { q };
        }
        count += 1;
    }
    if count == 0 {
        return Err(EhfmError::input(
            source,
            format!(
                "no frame with every box marker in the handling phase [{}, {}]",
                window[0], window[1]
            ),
        ));
    }
    let averaged: Vec<Isometry3<f64>> = (0..bodies.len())
        .map(|h| {
            Isometry3::from_parts(
                Translation3::from(translation[h] / count as f64),
                UnitQuaternion::from_quaternion(Quaternion::from_vector(quaternion[h])),
            )
        })
        .collect();
    let rel: Vec<Isometry3<f64>> = if bodies.len() == 2 {
        closing_welds(model, motion, window, &bodies, &averaged, &mut data)
    } else {
        averaged
    };
    Ok(rel
        .iter()
        .map(|r| {
            let hand = box_pose * r.inverse();
            IsometryMatrix3::from_parts(hand.translation, hand.rotation.to_rotation_matrix())
        })
        .collect())
}

/// The two box-in-hand poses of one IK frame of `window` (so that the box
/// loop closes there) nearest the `averaged` ones; see
/// [`handling_hand_poses`].
fn closing_welds(
    model: &Model,
    motion: &msk_model::motion::Motion,
    window: [f64; 2],
    bodies: &[usize],
    averaged: &[Isometry3<f64>],
    data: &mut Data,
) -> Vec<Isometry3<f64>> {
    const LEVER: f64 = 0.2;
    let iso = |p: &IsometryMatrix3<f64>| {
        Isometry3::from_parts(
            p.translation,
            UnitQuaternion::from_rotation_matrix(&p.rotation),
        )
    };
    // hand_r^-1 hand_l implied by the averaged welds.
    let target = averaged[0] * averaged[1].inverse();
    let mut best: Option<(f64, usize)> = None;
    for (i, &t) in motion.time.iter().enumerate() {
        if t < window[0] || t > window[1] {
            continue;
        }
        kinematics::update_positions(model, data, motion.q(i));
        let d = target.inverse()
            * iso(&(data.body_pose[bodies[0]].inverse() * data.body_pose[bodies[1]]));
        let cost = d.translation.vector.norm() + LEVER * d.rotation.angle();
        if best.is_none_or(|(c, _)| cost < c) {
            best = Some((cost, i));
        }
    }
    let Some((_, i)) = best else {
        return averaged.to_vec();
    };
    kinematics::update_positions(model, data, motion.q(i));
    let hands: Vec<Isometry3<f64>> = bodies.iter().map(|&b| iso(&data.body_pose[b])).collect();
    // The box where each averaged weld puts it in this frame; their mean.
    let b0 = hands[0] * averaged[0];
    let b1 = hands[1] * averaged[1];
    let centre = (b0.translation.vector + b1.translation.vector) / 2.0;
    let rotation = b0.rotation.slerp(&b1.rotation, 0.5);
    let b = Isometry3::from_parts(Translation3::from(centre), rotation);
    hands.iter().map(|h| h.inverse() * b).collect()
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
            inertia: [
                i_half[(0, 0)],
                i_half[(1, 1)],
                i_half[(2, 2)],
                i_half[(0, 1)],
                i_half[(0, 2)],
                i_half[(1, 2)],
            ],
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
