//! ModelBuilder: indices, coordinate order, motion types, tree order, errors.

mod kinematics_support;

use msk_model::model::{JointKind, MotionType};
use msk_model::Function;
use msk_model_builder::{AxisSpec, BuildError, ModelBuilder, Offset};
use nalgebra::Vector3;

fn unit() -> [f64; 6] {
    [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
}

#[test]
fn tree_model_is_resolved() {
    let model = kinematics_support::tree();
    let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
    // Joint order, then first appearance in each joint's axes.
    assert_eq!(
        &names[..9],
        [
            "tilt",
            "list",
            "rotation",
            "tx",
            "ty",
            "tz",
            "hip_add_r",
            "hip_flex_r",
            "knee_r"
        ]
    );
    let hip = model.joint_index("hip_r").unwrap();
    assert_eq!(model.joints[hip].coordinates, vec![6, 7]);
    assert_eq!(model.joints[hip].kind, JointKind::Custom);
    let motion = |n: &str| model.coordinates[model.coordinate_index(n).unwrap()].motion_type;
    assert_eq!(motion("tilt"), MotionType::Rotational);
    assert_eq!(motion("tx"), MotionType::Translational);
    // Slope -1 still counts as a pure rotation; hip_flex_r is identity on rotation2.
    assert_eq!(motion("hip_add_r"), MotionType::Rotational);
    assert_eq!(motion("hip_flex_r"), MotionType::Rotational);
    assert_eq!(motion("slide"), MotionType::Translational);
    for (j, joint) in model.joints.iter().enumerate() {
        assert_eq!(model.bodies[joint.child_frame.body].joint, Some(j));
        for &k in &joint.coordinates {
            assert_eq!(model.coordinates[k].joint, j);
        }
    }
    // Parents before children.
    let mut reached = vec![0];
    for &j in &model.tree_order {
        assert!(reached.contains(&model.joints[j].parent_frame.body));
        reached.push(model.joints[j].child_frame.body);
    }
    assert_eq!(model.tree_order.len(), model.joints.len());
    assert_eq!(model.markers[0].body, model.body_index("foot_l").unwrap());
}

#[test]
fn spline_only_coordinate_is_coupled() {
    let spline = Function::simm_spline(vec![0.0, 1.0, 2.0], vec![0.0, 0.5, 0.7]).unwrap();
    let mut b = ModelBuilder::new("coupled");
    b.add_body("a", 1.0, Vector3::zeros(), unit());
    b.add_custom_joint(
        "j",
        "ground",
        Offset::identity(),
        "a",
        Offset::identity(),
        [
            AxisSpec::new("c", Vector3::z(), spline),
            AxisSpec::new(
                "c",
                Vector3::x(),
                Function::Linear {
                    slope: 2.0,
                    intercept: 0.0,
                },
            ),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::x()),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::z()),
        ],
    );
    let model = b.build().unwrap();
    assert_eq!(model.coordinates[0].motion_type, MotionType::Coupled);
}

#[test]
fn children_may_be_added_before_parents() {
    let mut b = ModelBuilder::new("order");
    b.add_body("a", 1.0, Vector3::zeros(), unit());
    b.add_body("b", 1.0, Vector3::zeros(), unit());
    b.add_pin_joint("jb", "a", Offset::identity(), "b", Offset::identity(), "qb");
    b.add_slider_joint(
        "ja",
        "ground",
        Offset::identity(),
        "a",
        Offset::identity(),
        "qa",
    );
    let model = b.build().unwrap();
    assert_eq!(model.tree_order, vec![1, 0]);
    assert_eq!(model.coordinates[0].name, "qb");
}

#[test]
fn errors_name_the_problem() {
    let mut b = ModelBuilder::new("bad");
    b.add_body("a", 1.0, Vector3::zeros(), unit());
    b.add_pin_joint(
        "j",
        "ground",
        Offset::identity(),
        "nowhere",
        Offset::identity(),
        "q",
    );
    let e = b.build().unwrap_err();
    assert_eq!(
        e,
        BuildError::UnknownBody {
            owner: "j".into(),
            body: "nowhere".into()
        }
    );
    assert_eq!(e.to_string(), "j: unknown body `nowhere`");

    let mut b = ModelBuilder::new("bad");
    b.add_body("a", 1.0, Vector3::zeros(), unit());
    b.add_body("b", 1.0, Vector3::zeros(), unit());
    b.add_pin_joint(
        "ja",
        "ground",
        Offset::identity(),
        "a",
        Offset::identity(),
        "q1",
    );
    assert!(matches!(b.build(), Err(BuildError::Unattached { body }) if body == "b"));

    let mut b = ModelBuilder::new("loop");
    b.add_body("a", 1.0, Vector3::zeros(), unit());
    b.add_body("b", 1.0, Vector3::zeros(), unit());
    b.add_pin_joint("ja", "b", Offset::identity(), "a", Offset::identity(), "q1");
    b.add_pin_joint("jb", "a", Offset::identity(), "b", Offset::identity(), "q2");
    assert!(matches!(b.build(), Err(BuildError::NotConnected { .. })));

    let mut b = ModelBuilder::new("two parents");
    b.add_body("a", 1.0, Vector3::zeros(), unit());
    b.add_pin_joint(
        "j1",
        "ground",
        Offset::identity(),
        "a",
        Offset::identity(),
        "q1",
    );
    b.add_weld_joint("j2", "ground", Offset::identity(), "a", Offset::identity());
    assert!(matches!(b.build(), Err(BuildError::TwoParents { .. })));

    let mut b = ModelBuilder::new("collinear");
    b.add_body("a", 1.0, Vector3::zeros(), unit());
    b.add_custom_joint(
        "j",
        "ground",
        Offset::identity(),
        "a",
        Offset::identity(),
        [
            AxisSpec::identity("q", Vector3::z()),
            AxisSpec::zero(Vector3::new(0.0, 0.0, 2.0)),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::x()),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::z()),
        ],
    );
    assert!(matches!(
        b.build(),
        Err(BuildError::CollinearAxes {
            first: 0,
            second: 1,
            ..
        })
    ));

    let mut b = ModelBuilder::new("range");
    b.add_body("a", 1.0, Vector3::zeros(), unit());
    b.add_pin_joint(
        "j",
        "ground",
        Offset::identity(),
        "a",
        Offset::identity(),
        "q",
    );
    b.set_coordinate_range("typo", [0.0, 1.0]);
    assert_eq!(
        b.build().unwrap_err(),
        BuildError::UnknownCoordinate("typo".into())
    );

    let mut b = ModelBuilder::new("dup");
    b.add_body("a", 1.0, Vector3::zeros(), unit());
    b.add_body("a", 1.0, Vector3::zeros(), unit());
    assert!(matches!(
        b.build(),
        Err(BuildError::DuplicateName { kind: "body", .. })
    ));
}
