//! The closed-loop lifting fixture (authored by this project): a trunk on
//! a free pelvis, two 7-degree-of-freedom arms, and a 0.36 m box cut into
//! two halves, each half welded to one hand (WeldJoint) and the halves
//! held together by a WeldConstraint, which closes the loop through both
//! arms. Built with `ModelBuilder`; the constraint is added to the model.
#![allow(dead_code)]

use msk_model::builder::{AxisSpec, ModelBuilder, Offset};
use msk_model::model::{BodyFrame, Constraint, Model};
use nalgebra::Vector3;

/// Half the shoulder (and box) width, m.
pub const HALF_WIDTH: f64 = 0.18;

/// The lifting model; `closed` adds the WeldConstraint between the halves.
pub fn lift_model(closed: bool) -> Model {
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    let mut b = ModelBuilder::new("box_lift");
    let inertia = [0.05, 0.05, 0.05, 0.0, 0.0, 0.0];
    b.add_body("pelvis", 10.0, Vector3::zeros(), inertia);
    b.add_free_joint(
        "ground_pelvis",
        "ground",
        Offset::identity(),
        "pelvis",
        Offset::identity(),
        [
            "pelvis_tilt",
            "pelvis_list",
            "pelvis_rotation",
            "pelvis_tx",
            "pelvis_ty",
            "pelvis_tz",
        ],
    );
    b.add_body("torso", 30.0, Vector3::new(0.0, 0.25, 0.0), inertia);
    b.add_pin_joint(
        "lumbar",
        "pelvis",
        Offset::at(Vector3::new(0.0, 0.1, 0.0)),
        "torso",
        Offset::identity(),
        "lumbar_flexion",
    );
    for (side, sz) in [("r", 1.0), ("l", -1.0)] {
        let humerus = format!("humerus_{side}");
        let ulna = format!("ulna_{side}");
        let hand = format!("hand_{side}");
        let half = format!("box_{side}");
        b.add_body(&humerus, 2.0, Vector3::new(0.0, -0.15, 0.0), inertia);
        b.add_custom_joint(
            &format!("shoulder_{side}"),
            "torso",
            Offset::at(Vector3::new(0.0, 0.45, sz * HALF_WIDTH)),
            &humerus,
            Offset::identity(),
            [
                AxisSpec::identity(&format!("shoulder_flex_{side}"), z),
                AxisSpec::identity(&format!("shoulder_add_{side}"), x),
                AxisSpec::identity(&format!("shoulder_rot_{side}"), y),
                AxisSpec::zero(x),
                AxisSpec::zero(y),
                AxisSpec::zero(z),
            ],
        );
        b.add_body(&ulna, 1.5, Vector3::new(0.0, -0.13, 0.0), inertia);
        b.add_custom_joint(
            &format!("elbow_{side}"),
            &humerus,
            Offset::at(Vector3::new(0.0, -0.3, 0.0)),
            &ulna,
            Offset::identity(),
            [
                AxisSpec::identity(&format!("elbow_flex_{side}"), z),
                AxisSpec::identity(&format!("pro_sup_{side}"), y),
                AxisSpec::zero(x),
                AxisSpec::zero(x),
                AxisSpec::zero(y),
                AxisSpec::zero(z),
            ],
        );
        b.add_body(&hand, 0.5, Vector3::new(0.0, -0.06, 0.0), inertia);
        b.add_custom_joint(
            &format!("wrist_{side}"),
            &ulna,
            Offset::at(Vector3::new(0.0, -0.27, 0.0)),
            &hand,
            Offset::identity(),
            [
                AxisSpec::identity(&format!("wrist_flex_{side}"), z),
                AxisSpec::identity(&format!("wrist_dev_{side}"), x),
                AxisSpec::zero(y),
                AxisSpec::zero(x),
                AxisSpec::zero(y),
                AxisSpec::zero(z),
            ],
        );
        b.add_body(&half, 2.5, Vector3::new(0.0, 0.0, -sz * 0.09), inertia);
        b.add_weld_joint(
            &format!("grip_{side}"),
            &hand,
            Offset::at(Vector3::new(0.0, -0.08, 0.0)),
            &half,
            Offset::identity(),
        );
    }
    let mut model = b.build().expect("lift model builds");
    if closed {
        let frame = |name: &str, body: &str, z: f64| BodyFrame {
            name: name.into(),
            body: model.body_index(body).expect("box half"),
            translation: Vector3::new(0.0, 0.0, z),
            orientation: Vector3::zeros(),
        };
        let frame1 = frame("box_r_face", "box_r", -HALF_WIDTH);
        let frame2 = frame("box_l_face", "box_l", HALF_WIDTH);
        model.constraints.push(Constraint::Weld {
            name: "box_halves".into(),
            enforced: true,
            frame1,
            frame2,
        });
    }
    model
}

/// The synthetic lift at time `t` in [0, 2] s: the box rises from the
/// floor to the chest and back. Flexion-only arm motion, equal on both
/// sides, keeps the halves exactly together; the remaining arm
/// coordinates are free unknowns for IK and held only by the loop.
pub fn lift_pose(model: &Model, t: f64) -> Vec<f64> {
    let s = 0.5 - 0.5 * (std::f64::consts::PI * t).cos();
    let mut q: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
    let mut set = |name: &str, v: f64| {
        let k = model.coordinate_index(name).expect(name);
        q[k] = v;
    };
    set("pelvis_tx", 0.05 * s);
    set("pelvis_ty", 0.95 - 0.1 * (1.0 - s));
    set("pelvis_tilt", -0.2 * (1.0 - s));
    set("lumbar_flexion", -0.8 * (1.0 - s));
    for side in ["r", "l"] {
        set(&format!("shoulder_flex_{side}"), 0.3 + 0.9 * s);
        set(&format!("elbow_flex_{side}"), 0.2 + 1.2 * s);
        set(&format!("wrist_flex_{side}"), -0.3 * s);
    }
    q
}
