//! The balance check on cases solved by hand.
//!
//! - A pendulum driven by a motor whose torque is exactly what the swing
//!   needs, `I_pivot qddot + m g l sin q`: nothing is unbalanced. With 70 %
//!   of that torque the pin coordinate is reported, named, with its size.
//! - Two pendulums on the same pin axis, welded together, one motor
//!   driving both: the motor's torque balances the pair only through the
//!   weld, whose reaction is in no force file. With the weld in the model
//!   the check finds nothing to report; without it, both coordinates are
//!   unbalanced by what the weld would have carried.

use std::f64::consts::PI;
use std::path::Path;

use msk_formats::{write_storage, Precision, Table, WriteOptions};
use msk_jra::output::OutputOptions;
use msk_jra::tool::{run, JraInputs, KinematicInput};
use msk_jra::Accelerations;
use msk_model::model::{BodyFrame, Constraint, Force, ForceKind, Model};
use msk_model_builder::{ModelBuilder, Offset};
use nalgebra::Vector3;

const G: f64 = 9.80665;
const RATE: f64 = 240.0;
const FRAMES: usize = 481;
/// Mass, mass centre below the pin, and inertia about the mass centre.
const M: f64 = 2.0;
const L: f64 = 0.5;
const I_COM: f64 = 0.1;

fn swing(t: f64) -> [f64; 3] {
    let (a, w) = (30f64.to_radians(), 2.0 * PI * 0.5);
    [
        a * (w * t).sin(),
        a * w * (w * t).cos(),
        -a * w * w * (w * t).sin(),
    ]
}

/// The torque one pendulum needs at time t.
fn needed(t: f64) -> f64 {
    let [q, _, qdd] = swing(t);
    (I_COM + M * L * L) * qdd + M * G * L * q.sin()
}

fn motor(name: &str, coordinate: usize) -> Force {
    Force {
        name: name.into(),
        class: "CoordinateActuator".into(),
        applies_force: true,
        kind: ForceKind::CoordinateActuator {
            coordinate,
            optimal_force: 1.0,
            control: [-1e6, 1e6],
        },
        extra: Vec::new(),
    }
}

/// Pendulums `link0`, `link1`... on pins `pin0`, `pin1`... at the ground
/// origin (coordinates `q0`, `q1`...), one motor on `q0`.
fn pendulums(count: usize) -> Model {
    let mut b = ModelBuilder::new("pendulums");
    b.set_gravity(Vector3::new(0.0, -G, 0.0));
    for i in 0..count {
        let link = format!("link{i}");
        b.add_body(
            &link,
            M,
            Vector3::new(0.0, -L, 0.0),
            [I_COM, 0.01, I_COM, 0.0, 0.0, 0.0],
        );
        b.add_pin_joint(
            &format!("pin{i}"),
            "ground",
            Offset::identity(),
            &link,
            Offset::identity(),
            &format!("q{i}"),
        );
    }
    let mut model = b.build().expect("model");
    model.forces.push(motor("motor", 0));
    model
}

fn body_frame(model: &Model, body: &str) -> BodyFrame {
    BodyFrame {
        name: body.into(),
        body: model.bodies.iter().position(|b| b.name == body).unwrap(),
        translation: Vector3::zeros(),
        orientation: Vector3::zeros(),
    }
}

/// Coordinates (every pendulum on the same swing) and the motor's torque
/// `scale * torque(t)` at the same rows.
fn write_files(
    dir: &Path,
    coordinates: usize,
    torque: impl Fn(f64) -> f64,
) -> (std::path::PathBuf, std::path::PathBuf) {
    let labels = (0..coordinates).map(|i| format!("q{i}")).collect();
    let mut q = Table::new("swing", labels);
    let mut f = Table::new("forces", vec!["motor".into()]);
    for i in 0..FRAMES {
        let t = i as f64 / RATE;
        q.push_row(t, &vec![swing(t)[0]; coordinates]).unwrap();
        f.push_row(t, &[torque(t)]).unwrap();
    }
    let o = WriteOptions {
        precision: Precision::RoundTrip,
    };
    let (qp, fp) = (dir.join("swing.mot"), dir.join("forces.sto"));
    write_storage(&qp, &q, &o).unwrap();
    write_storage(&fp, &f, &o).unwrap();
    (qp, fp)
}

fn inputs(coordinates: &Path, forces: &Path) -> JraInputs {
    JraInputs {
        kinematics: KinematicInput::Coordinates(coordinates.to_path_buf()),
        forces: Some(forces.to_path_buf()),
        external_loads: None,
        joints: vec!["all".into()],
        on: vec!["child".into()],
        frames: vec!["ground".into()],
        accelerations: Accelerations::Kinematics,
        // The spline's end frames carry its end conditions.
        time_range: Some([0.1, 1.9]),
        lowpass: None,
        step_interval: 1,
        output: OutputOptions::default(),
    }
}

fn unbalanced_warnings(warnings: &[String]) -> Vec<&String> {
    warnings
        .iter()
        .filter(|w| w.contains("unbalanced by"))
        .collect()
}

#[test]
fn exact_torque_balances_and_a_short_torque_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let model = pendulums(1);
    let (q, f) = write_files(tmp.path(), 1, needed);
    let r = run(&model, &inputs(&q, &f)).unwrap();
    let b = r.balance.expect("balance with a forces file");
    assert_eq!(b.coordinates.len(), 1);
    let c = &b.coordinates[0];
    assert!(c.required_rms > 1.0, "required {}", c.required_rms);
    // The quintic spline's acceleration error at 240 Hz.
    assert!(
        c.unbalanced_rms < 1e-4 * c.required_rms,
        "unbalanced {} of {}",
        c.unbalanced_rms,
        c.required_rms
    );
    assert!(
        unbalanced_warnings(&r.warnings).is_empty(),
        "{:?}",
        r.warnings
    );
    let table = r.balance_table.expect("per-frame table");
    assert_eq!(table.labels, vec!["unbalanced_q0".to_string()]);
    assert_eq!(table.nrows(), r.table.nrows());

    let (q, f) = write_files(tmp.path(), 1, |t| 0.7 * needed(t));
    let r = run(&model, &inputs(&q, &f)).unwrap();
    let c = &r.balance.as_ref().unwrap().coordinates[0];
    let ratio = c.unbalanced_rms / c.required_rms;
    assert!((ratio - 0.3).abs() < 1e-3, "unbalanced ratio {ratio}");
    assert!(c.is_unbalanced());
    let w = unbalanced_warnings(&r.warnings);
    assert_eq!(w.len(), 1, "{:?}", r.warnings);
    assert!(w[0].contains("\"q0\"") && w[0].contains("30 %"), "{}", w[0]);
    assert!(w[0].contains("Likely cause"), "{}", w[0]);
}

#[test]
fn a_weld_carries_what_no_force_file_holds() {
    let tmp = tempfile::tempdir().unwrap();
    let mut welded = pendulums(2);
    let constraint = Constraint::Weld {
        name: "weld".into(),
        enforced: true,
        frame1: body_frame(&welded, "link0"),
        frame2: body_frame(&welded, "link1"),
    };
    welded.constraints.push(constraint);
    let (q, f) = write_files(tmp.path(), 2, |t| 2.0 * needed(t));
    let r = run(&welded, &inputs(&q, &f)).unwrap();
    let b = r.balance.unwrap();
    for c in &b.coordinates {
        assert!(
            c.unbalanced_rms < 1e-4 * c.required_rms,
            "welded: {} unbalanced {} of {}",
            c.coordinate,
            c.unbalanced_rms,
            c.required_rms
        );
    }
    assert!(
        unbalanced_warnings(&r.warnings).is_empty(),
        "{:?}",
        r.warnings
    );

    let free = pendulums(2);
    let r = run(&free, &inputs(&q, &f)).unwrap();
    let b = r.balance.unwrap();
    for c in &b.coordinates {
        // q0 gets twice what it needs, q1 nothing: each is off by one swing.
        let ratio = c.unbalanced_rms / c.required_rms;
        assert!(
            (ratio - 1.0).abs() < 1e-3,
            "{}: ratio {ratio}",
            c.coordinate
        );
    }
    assert_eq!(
        unbalanced_warnings(&r.warnings).len(),
        2,
        "{:?}",
        r.warnings
    );
}
