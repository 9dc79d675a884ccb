//! Known answer: the trial was generated with the torso mass centre at
//! `true_com()`; RRA on a model whose torso mass centre is displaced by a
//! known amount must move it back within 2 mm, leave small residuals and
//! track the kinematics closely.

mod support;

use msk_rra::setup::ControlBounds;
use msk_rra::tool::{run, Inputs, Settings};
use nalgebra::Vector3;

fn settings(body: Option<&str>) -> Settings {
    Settings {
        initial_time: 0.2,
        final_time: 1.2,
        window: 0.001,
        accuracy: 1e-5,
        min_step: 1e-8,
        max_step: 1.0,
        max_steps: 20_000,
        lowpass: -1.0,
        adjust_com_body: body.map(str::to_string),
        com_time: [-1.0, -1.0],
    }
}

#[test]
fn displaced_torso_mass_centre_is_recovered_within_2_mm() {
    let (kinematics, load_table) = support::trial(100.0, 1.4);
    let displacement = Vector3::new(0.02, 0.0, -0.015);
    let model = support::with_actuators(support::model(support::true_com() + displacement));
    let loads = support::loads(&model, &load_table);
    let tasks = support::tasks();
    let bounds: Vec<ControlBounds> = Vec::new();
    let inputs = Inputs {
        model: &model,
        loads: Some(&loads),
        kinematics: &kinematics,
        kinematics_file: "synthetic",
        tasks: &tasks,
        bounds: &bounds,
    };
    let result = run(&inputs, &settings(Some("torso"))).unwrap();
    let adj = result.adjustment.as_ref().unwrap();
    let recovered = Vector3::from(adj.new_com);
    let error = recovered - support::true_com();
    eprintln!(
        "torso mass centre error after RRA: {:.3} mm (x), {:.3} mm (z)",
        error.x * 1e3,
        error.z * 1e3
    );
    assert!(
        error.x.abs() < 0.002 && error.z.abs() < 0.002,
        "recovered {recovered:?}, true {:?}, error {error:?}",
        support::true_com()
    );
    assert_eq!(recovered.y, support::true_com().y + displacement.y);
    // The displacement made average residual moments; the adjustment removes them.
    let before = result.before.unwrap();
    let after = result.after_adjustment.unwrap();
    let m = |a: &msk_rra::residuals::Averages| a.moment[0].hypot(a.moment[2]);
    assert!(m(&before) > 3.0, "before {before:?}");
    assert!(
        m(&after) < 0.05 * m(&before),
        "before {before:?} after {after:?}"
    );
    // Tracking: position errors small, residual moments small.
    let tr = &result.tracking;
    let worst = tr.errors.iter().fold(0.0f64, |a, e| a.max(e.abs()));
    assert!(
        worst < 0.2f64.to_radians(),
        "largest tracking error {worst} rad"
    );
    assert!(
        result.final_residuals.moment.iter().all(|v| v.abs() < 0.5),
        "{:?}",
        result.final_residuals
    );
}

#[test]
fn without_adjustment_the_tracking_takes_up_the_residual() {
    let (kinematics, load_table) = support::trial(100.0, 1.4);
    let model = support::with_actuators(support::model(support::true_com()));
    let loads = support::loads(&model, &load_table);
    let tasks = support::tasks();
    let inputs = Inputs {
        model: &model,
        loads: Some(&loads),
        kinematics: &kinematics,
        kinematics_file: "synthetic",
        tasks: &tasks,
        bounds: &[],
    };
    // The generating model: residuals near zero, tracking near exact.
    let result = run(&inputs, &settings(None)).unwrap();
    assert!(result.adjustment.is_none());
    let f = result.final_residuals;
    assert!(
        f.force.iter().chain(&f.moment).all(|v| v.abs() < 0.05),
        "{f:?}"
    );
    let worst = result
        .tracking
        .errors
        .iter()
        .fold(0.0f64, |a, e| a.max(e.abs()));
    assert!(worst < 1e-3, "largest tracking error {worst}");
}

#[test]
fn coupled_chest_follows_the_lumbar_joint_without_residuals() {
    // The generating model with a coupler: the reduced dynamics (C'MC) must
    // reproduce the trial as the uncoupled case does.
    let (kinematics, load_table) = support::trial_with(true, 100.0, 1.4);
    let model = support::with_actuators(support::model_with(support::true_com(), true));
    let loads = support::loads(&model, &load_table);
    let tasks = support::tasks();
    let inputs = Inputs {
        model: &model,
        loads: Some(&loads),
        kinematics: &kinematics,
        kinematics_file: "synthetic",
        tasks: &tasks,
        bounds: &[],
    };
    let result = run(&inputs, &settings(None)).unwrap();
    let f = result.final_residuals;
    assert!(
        f.force.iter().chain(&f.moment).all(|v| v.abs() < 0.05),
        "{f:?}"
    );
    let worst = result
        .tracking
        .errors
        .iter()
        .fold(0.0f64, |a, e| a.max(e.abs()));
    assert!(worst < 1e-3, "largest tracking error {worst}");
    let moment_rms = |r: &msk_rra::tool::RraRun| {
        let na = r.actuators.len();
        let k = r.actuators.iter().position(|a| a.name == "MZ").unwrap();
        let tr = &r.tracking;
        (tr.forces.chunks(na).map(|row| row[k] * row[k]).sum::<f64>() / tr.time.len() as f64).sqrt()
    };
    let right = moment_rms(&result);
    // The chest coordinate follows the coupler in the results.
    let n = model.coordinates.len();
    let (l, u) = (
        model.coordinate_index("lumbar_extension").unwrap(),
        model.coordinate_index("upper_extension").unwrap(),
    );
    for row in result.tracking.q.chunks(n) {
        assert!((row[u] - support::SLOPE * row[l]).abs() < 1e-12);
    }
    // A wrong coupler slope in the RRA model shows up as residuals.
    let mut wrong = model.clone();
    if let msk_model::model::Constraint::CoordinateCoupler { function, .. } =
        &mut wrong.constraints[0]
    {
        *function = msk_model::Function::Linear {
            slope: 0.0,
            intercept: 0.0,
        };
    }
    let inputs = Inputs {
        model: &wrong,
        ..inputs
    };
    let result = run(&inputs, &settings(None)).unwrap();
    let wrong_rms = moment_rms(&result);
    assert!(
        wrong_rms > 10.0 * right && wrong_rms > 0.05,
        "MZ RMS {wrong_rms} with the chest held still, {right} with the coupler"
    );
}
