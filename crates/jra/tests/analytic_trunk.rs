//! A two-segment trunk (lower segment on a pin L5/S1 at the ground origin,
//! upper segment on a pin L1/L2 at the top of the lower one), flexed and
//! still, holds a 100 N load in front of the upper segment while an
//! erector (a point-to-point actuator from the lower to the upper segment,
//! 800 N of tension) pulls behind the joints. The reactions, their
//! compression and shear, the resultant and the moments equal the values
//! computed here by hand from planar statics.

use std::path::Path;

use assert_cmd::Command;
use msk_formats::external_loads::{write_external_loads, ExternalForce, ExternalLoads};
use msk_formats::{read_storage, write_storage, Table, WriteOptions};
use msk_model::model::{Force, ForceKind, PointToPointActuator};
use msk_model_builder::{ModelBuilder, Offset};
use nalgebra::{Rotation3, Vector3};

const G: f64 = 9.80665;
const M1: f64 = 20.0;
const M2: f64 = 15.0;
const L1: f64 = 0.3;
const L2: f64 = 0.4;
const Q1: f64 = -20.0; // degrees, forward flexion of the lower segment
const Q2: f64 = -15.0;
const W: f64 = 100.0;
const T: f64 = 800.0;

fn v(x: f64, y: f64) -> Vector3<f64> {
    Vector3::new(x, y, 0.0)
}

fn write_inputs(dir: &Path) {
    let mut b = ModelBuilder::new("trunk2");
    b.set_gravity(Vector3::new(0.0, -G, 0.0));
    b.add_body(
        "lower",
        M1,
        v(0.0, L1 / 2.0),
        [0.3, 0.1, 0.3, 0.0, 0.0, 0.0],
    );
    b.add_body(
        "upper",
        M2,
        v(0.0, L2 / 2.0),
        [0.4, 0.1, 0.4, 0.0, 0.0, 0.0],
    );
    b.add_pin_joint(
        "l5s1",
        "ground",
        Offset::identity(),
        "lower",
        Offset::identity(),
        "flex1",
    );
    b.add_pin_joint(
        "l1l2",
        "lower",
        Offset::at(v(0.0, L1)),
        "upper",
        Offset::identity(),
        "flex2",
    );
    let mut model = b.build().expect("model");
    let (lower, upper) = (
        model.body_index("lower").unwrap(),
        model.body_index("upper").unwrap(),
    );
    model.forces.push(Force {
        name: "erector".into(),
        class: "PointToPointActuator".into(),
        applies_force: true,
        kind: ForceKind::PointToPointActuator(PointToPointActuator {
            body_a: lower,
            point_a: v(-0.05, 0.1),
            body_b: upper,
            point_b: v(-0.05, 0.15),
            points_are_global: false,
            optimal_force: 1000.0,
            control: [-1.0, 1.0],
        }),
        extra: Vec::new(),
    });
    msk_model::osim::write(&model, &dir.join("trunk2.osim")).expect("write model");

    let mut q = Table::new("still", vec!["flex1".into(), "flex2".into()]);
    q.in_degrees = true;
    let mut forces = Table::new("forces", vec!["erector".into()]);
    let mut load = Table::new(
        "load",
        [
            "hand_vx", "hand_vy", "hand_vz", "hand_px", "hand_py", "hand_pz",
        ]
        .map(String::from)
        .to_vec(),
    );
    let hand = hand_point();
    for i in 0..11 {
        let t = 0.1 * i as f64;
        q.push_row(t, &[Q1, Q2]).unwrap();
        // Negative: a PointToPointActuator pushes its points apart.
        forces.push_row(t, &[-T]).unwrap();
        load.push_row(t, &[0.0, -W, 0.0, hand.x, hand.y, hand.z])
            .unwrap();
    }
    let o = WriteOptions::default();
    write_storage(&dir.join("still.mot"), &q, &o).unwrap();
    write_storage(&dir.join("forces.sto"), &forces, &o).unwrap();
    write_storage(
        &dir.join("load.mot"),
        &load,
        &WriteOptions {
            precision: msk_formats::Precision::RoundTrip,
        },
    )
    .unwrap();
    let mut f = ExternalForce::new("hand", "upper");
    f.force_identifier = "hand_v".into();
    f.point_identifier = "hand_p".into();
    let loads = ExternalLoads {
        name: "loads".into(),
        datafile: dir.join("load.mot"),
        forces: vec![f],
        legacy_kinematics_file: None,
        legacy_kinematics_cutoff: None,
        warnings: Vec::new(),
    };
    write_external_loads(&dir.join("loads.xml"), &loads).unwrap();
}

fn rot(deg: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), deg.to_radians())
}

/// The hand, 0.35 m in front of and 0.3 m up the upper segment, in ground.
fn hand_point() -> Vector3<f64> {
    rot(Q1) * v(0.0, L1) + rot(Q1 + Q2) * v(0.35, 0.3)
}

#[test]
fn static_trunk_reactions_match_hand_statics() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_inputs(dir);
    let out = dir.join("r.sto");
    Command::cargo_bin("msk-jra")
        .unwrap()
        .args(["--model", "trunk2.osim", "--coordinates", "still.mot"])
        .args(["--forces", "forces.sto", "--external-loads", "loads.xml"])
        .args(["--joints", "l5s1,l1l2,l1l2", "--on", "child,child,parent"])
        .args(["--in", "child,ground,ground", "--resultant"])
        .args([
            "--decompose",
            "l1l2",
            "--decompose",
            "l5s1:y",
            "--precision",
            "12",
        ])
        .args(["--out", out.to_str().unwrap()])
        .current_dir(dir)
        .assert()
        .success();
    let r = read_storage(&out).unwrap();
    let col = |l: &str| -> Vec<f64> {
        let j = r.column_index(l).unwrap_or_else(|| panic!("no column {l}"));
        r.column(j).collect()
    };

    // Hand statics, planar, in ground.
    let g = v(0.0, -G);
    let (r1, r12) = (rot(Q1), rot(Q1 + Q2));
    let o2 = r1 * v(0.0, L1);
    let (a, b) = (r1 * v(-0.05, 0.1), o2 + r12 * v(-0.05, 0.15));
    let pull_on_upper = (a - b).normalize() * T;
    let load = v(0.0, -W);
    // Upper segment: F + m2 g + load + pull = 0; moments about the joint.
    let f2 = -(M2 * g + load + pull_on_upper);
    let c2 = o2 + r12 * v(0.0, L2 / 2.0);
    let m2 = -((c2 - o2).cross(&(M2 * g))
        + (hand_point() - o2).cross(&load)
        + (b - o2).cross(&pull_on_upper));
    // Both segments: the erector is internal.
    let f1 = -((M1 + M2) * g + load);
    let c1 = r1 * v(0.0, L1 / 2.0);
    let m1 = -(c1.cross(&(M1 * g)) + c2.cross(&(M2 * g)) + hand_point().cross(&load));
    let f1_local = r1.inverse() * f1;
    let f2_local = r12.inverse() * f2;
    let m1_local = r1.inverse() * m1;

    let expect = [
        ("l5s1_on_lower_in_lower_fx", f1_local.x),
        ("l5s1_on_lower_in_lower_fy", f1_local.y),
        ("l5s1_on_lower_in_lower_mz", m1_local.z),
        ("l5s1_on_lower_in_lower_py", 0.0),
        ("l1l2_on_upper_in_ground_fx", f2.x),
        ("l1l2_on_upper_in_ground_fy", f2.y),
        ("l1l2_on_upper_in_ground_fz", 0.0),
        ("l1l2_on_upper_in_ground_mz", m2.z),
        ("l1l2_on_upper_in_ground_px", o2.x),
        ("l1l2_on_upper_in_ground_py", o2.y),
        ("l1l2_on_lower_in_ground_fx", -f2.x),
        ("l1l2_on_lower_in_ground_fy", -f2.y),
        ("l1l2_on_lower_in_ground_mz", -m2.z),
        ("l1l2_on_lower_in_ground_px", o2.x),
        ("l1l2_on_upper_in_ground_resultant", f2.norm()),
        ("l1l2_compression", f2_local.y),
        ("l1l2_shear_x", f2_local.x),
        ("l1l2_shear_z", 0.0),
        ("l5s1_compression", f1_local.y),
        ("l5s1_shear_x", f1_local.x),
    ];
    for (label, want) in expect {
        for got in col(label) {
            assert!(
                (got - want).abs() < 1e-8 * (1.0 + want.abs()),
                "{label}: {got} vs hand {want}"
            );
        }
    }
    println!(
        "L1/L2 compression {:.3} N, shear {:.3} N; L5/S1 compression {:.3} N, shear {:.3} N",
        f2_local.y, f2_local.x, f1_local.y, f1_local.x
    );
    // The erector compresses L1/L2: without it the compression would be smaller.
    let without = (r12.inverse() * -(M2 * g + load)).y;
    assert!(
        f2_local.y > without + 0.5 * T,
        "{} vs {without}",
        f2_local.y
    );
}
