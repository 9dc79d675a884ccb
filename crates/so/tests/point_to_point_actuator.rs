//! A PointToPointActuator pushes its points apart when its force is
//! positive: `F unit(pA - pB)` on body A at pA and the opposite on B
//! (`PointToPointActuator::implProduceForces`). msk-so's columns use that
//! sign, so the forces it writes balance the motion when msk-jra applies
//! them with OpenSim's (checked through msk-jra's own actuator code).

use std::path::Path;

use msk_jra::ActuatorSet;
use msk_mechanics::dynamics::{add_passive_forces, inverse_dynamics, AppliedForces, DynamicsData};
use msk_mechanics::kinematics::{self, Data};
use msk_mechanics::loads::LoadSet;
use msk_muscle::path::PathWorkspace;
use msk_so::cli::{config, run, Args};
use msk_so::{frames, FrameOutcome, FrameStatus, ModelSo, SoOptions, StateOptions};

/// A 2 kg block on a slider along ground x, pushed by an actuator from a
/// point 1 m behind it on a base welded to ground; its control is bounded
/// to [0, 1], so only a push can move it forward.
const SLIDER: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="slider">
    <gravity>0 -9.81 0</gravity>
    <Ground name="ground" />
    <BodySet name="bodyset">
      <objects>
        <Body name="base"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia></Body>
        <Body name="block"><mass>2</mass><mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia></Body>
      </objects>
    </BodySet>
    <JointSet name="jointset">
      <objects>
        <WeldJoint name="weld">
          <socket_parent_frame>/ground</socket_parent_frame>
          <socket_child_frame>/bodyset/base</socket_child_frame>
        </WeldJoint>
        <SliderJoint name="slider">
          <socket_parent_frame>/ground</socket_parent_frame>
          <socket_child_frame>/bodyset/block</socket_child_frame>
          <coordinates><Coordinate name="x"><range>-1 1</range></Coordinate></coordinates>
        </SliderJoint>
      </objects>
    </JointSet>
    <ForceSet name="forceset">
      <objects>
        <PointToPointActuator name="push">
          <bodyA>block</bodyA>
          <bodyB>base</bodyB>
          <pointA>0 0 0</pointA>
          <pointB>-1 0 0</pointB>
          <optimal_force>100</optimal_force>
          <min_control>0</min_control>
          <max_control>1</max_control>
        </PointToPointActuator>
      </objects>
    </ForceSet>
  </Model>
</OpenSimDocument>
"#;

/// Accelerating the block forward at 3 m/s^2 takes 6 N: a push of control
/// 0.06 (a pull, the opposite sign, is out of bounds).
#[test]
fn a_positive_control_pushes_the_points_apart() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("slider.osim");
    std::fs::write(&path, SLIDER).unwrap();
    let loaded = msk_model::osim::read(&path).unwrap();
    let so = ModelSo::new(&loaded.model, LoadSet::default(), SoOptions::default()).unwrap();
    let mut ws = so.workspace().unwrap();
    let mut out = FrameOutcome::new(so.system().problem());
    so.solve_frame(&mut ws, 0.0, &[0.2], &[0.5], &[3.0], &mut out)
        .unwrap();
    assert_eq!(out.status, FrameStatus::Solved, "{out:?}");
    let a = out.solution.x[so.system().actuator_var(0)];
    assert!((a - 0.06).abs() < 1e-9, "push control {a}");
}

/// msk-so on the records model (two PointToPointActuators balancing a
/// slider and a pin against springs, a bushing, a limit force and a hand
/// load), then its force file applied to the model as msk-jra applies
/// actuators: with every force applied, inverse dynamics leaves nothing for
/// the free coordinates (relative to the unbalanced generalized force).
#[test]
fn so_forces_balance_the_motion_as_jra_applies_them() {
    let dir = tempfile::tempdir().unwrap();
    let model_path = dir.path().join("records.osim");
    std::fs::write(&model_path, include_str!("data/records.osim")).unwrap();
    let motion: Vec<String> = (0..=100)
        .map(|i| {
            let t = i as f64 / 100.0;
            let s = (2.0 * std::f64::consts::PI * t).sin();
            format!("{t}\t{}\t{}", 0.1 * s, 30.0 + 25.0 * s)
        })
        .collect();
    let coordinates = dir.path().join("motion.mot");
    std::fs::write(
        &coordinates,
        format!(
            "motion\nversion=1\nnRows=101\nnColumns=3\ninDegrees=yes\nendheader\ntime\tx\ttheta\n{}\n",
            motion.join("\n")
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let args = Args {
        setup: None,
        model: Some(model_path.clone()),
        coordinates: Some(coordinates.clone()),
        time: Some(vec![0.1, 0.9]),
        ..Args::for_setup(Path::new(""), &out)
    };
    let c = config(&args).unwrap();
    let written = run(&c, false, &out).unwrap();
    let forces = msk_formats::read_storage(&written[1]).unwrap();

    let model = msk_model::osim::read(&model_path).unwrap().model;
    let table = msk_formats::read_storage(&coordinates).unwrap();
    let options = StateOptions {
        time_range: Some([0.1, 0.9]),
        ..StateOptions::default()
    };
    let states = frames(&model, &table, &coordinates, &options).unwrap();
    let set = ActuatorSet::new(&model).unwrap();
    let columns: Vec<usize> = set
        .names(&model)
        .map(|n| forces.column_index(n).unwrap())
        .collect();
    assert_eq!(columns.len(), 2);
    let passive: Vec<bool> = model.forces.iter().map(|f| !f.kind.is_actuator()).collect();
    let n = model.coordinates.len();
    let mut kin = Data::new(&model);
    let mut dynamics = DynamicsData::new(&model, &kin);
    let mut applied = AppliedForces::new(&model);
    let mut paths = PathWorkspace::new(&model);
    let (mut tau, mut unbalanced) = (vec![0.0; n], vec![0.0; n]);
    let mut worst: f64 = 0.0;
    for i in 0..states.len() {
        let (q, qd, qdd) = states.state(i);
        kinematics::update(&model, &mut kin, q, qd, qdd);
        applied.clear();
        add_passive_forces(&model, &kin, &passive, &mut applied);
        inverse_dynamics(&model, &kin, &mut dynamics, &applied, &mut unbalanced);
        for (a, &col) in columns.iter().enumerate() {
            let value = forces.row(i)[col];
            set.apply(&model, &kin, a, value, &mut paths, &mut applied);
        }
        inverse_dynamics(&model, &kin, &mut dynamics, &applied, &mut tau);
        let scale = unbalanced.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        worst = worst.max(tau.iter().fold(0.0f64, |m, v| m.max(v.abs())) / scale);
    }
    println!("worst generalized residual with msk-so's forces applied: {worst:e} (relative)");
    // The force file has 8 decimals.
    assert!(worst < 1e-7, "residual {worst}");
}
