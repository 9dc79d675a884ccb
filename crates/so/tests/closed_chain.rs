//! Acceptance 5: a closed kinematic chain (a box cut in two halves, each
//! welded to one hand, the halves held together by a WeldConstraint; the
//! lifting fixture of crates/ik) solves with the weld reaction as six free
//! variables; the equations of motion hold to 1e-8, checked independently
//! by applying the solved actuator forces and reaction to the model and
//! running inverse dynamics again. The cost against the open model (target
//! below twice) is printed here and measured by `benches/so.rs`
//! (`closed chain: ... ratio`); tests never assert wall-clock times.

use std::time::Instant;

use msk_fixtures::closed_loop::{lift_model, lift_pose};
use msk_mechanics::dynamics::{inverse_dynamics, AppliedForces, DynamicsData};
use msk_mechanics::kinematics::{self, Data};
use msk_mechanics::loads::LoadSet;
use msk_model::model::{Constraint, Force, ForceKind, Model};
use msk_so::{FrameOutcome, FrameStatus, ModelSo, SoOptions};
use nalgebra::{Point3, Vector3};

/// A coordinate actuator on every coordinate: strong on the arms and
/// trunk, weak (expensive) on the pelvis, so the loop matters.
fn with_actuators(mut model: Model) -> Model {
    for (k, c) in model.coordinates.clone().iter().enumerate() {
        let optimal_force = if c.name.starts_with("pelvis") {
            10.0
        } else {
            100.0
        };
        model.forces.push(Force {
            name: format!("{}_act", c.name),
            class: "CoordinateActuator".into(),
            applies_force: true,
            kind: ForceKind::CoordinateActuator {
                coordinate: k,
                optimal_force,
                control: [-1e4, 1e4],
            },
            extra: Vec::new(),
        });
    }
    model
}

fn states(model: &Model, t: f64) -> [Vec<f64>; 3] {
    let h = 1e-4;
    let (a, b, c) = (
        lift_pose(model, t - h),
        lift_pose(model, t),
        lift_pose(model, t + h),
    );
    let qd = a.iter().zip(&c).map(|(a, c)| (c - a) / (2.0 * h)).collect();
    let qdd = a
        .iter()
        .zip(&b)
        .zip(&c)
        .map(|((a, b), c)| (a - 2.0 * b + c) / (h * h))
        .collect();
    [b, qd, qdd]
}

const FRAMES: usize = 60;

fn time(i: usize) -> f64 {
    0.05 + 1.9 * i as f64 / (FRAMES - 1) as f64
}

/// Solve every frame; returns the best of three wall times and the outcomes.
fn solve_all(model: &Model) -> (f64, Vec<FrameOutcome>, ModelSo<'_>) {
    let so = ModelSo::new(model, LoadSet::default(), SoOptions::default()).unwrap();
    let all: Vec<[Vec<f64>; 3]> = (0..FRAMES).map(|i| states(model, time(i))).collect();
    let mut ws = so.workspace().unwrap();
    let mut outcomes: Vec<FrameOutcome> = (0..FRAMES)
        .map(|_| FrameOutcome::new(so.system().problem()))
        .collect();
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let start = Instant::now();
        for (i, [q, qd, qdd]) in all.iter().enumerate() {
            so.solve_frame(&mut ws, time(i), q, qd, qdd, &mut outcomes[i])
                .unwrap();
        }
        best = best.min(start.elapsed().as_secs_f64());
    }
    (best, outcomes, so)
}

#[test]
fn weld_reaction_as_free_variables() {
    let closed = with_actuators(lift_model(true));
    let open = with_actuators(lift_model(false));
    let (t_closed, out_closed, so) = solve_all(&closed);
    let (t_open, out_open, _) = solve_all(&open);
    let iterations =
        |o: &[FrameOutcome]| o.iter().map(|o| o.iterations as f64).sum::<f64>() / o.len() as f64;
    println!(
        "{FRAMES} frames: closed {:.3} ms/frame ({:.1} iterations), open {:.3} ms/frame ({:.1}), ratio {:.2}",
        1e3 * t_closed / FRAMES as f64,
        iterations(&out_closed),
        1e3 * t_open / FRAMES as f64,
        iterations(&out_open),
        t_closed / t_open
    );
    // The closed/open cost ratio is a benchmark figure (wall-clock times are
    // never asserted in tests); it is printed here for the record.

    let Constraint::Weld { frame1, frame2, .. } = closed.constraints[0].clone() else {
        panic!("the fixture's constraint is a weld");
    };
    let n = closed.coordinates.len();
    let mut kin = Data::new(&closed);
    let mut dynamics = DynamicsData::new(&closed, &kin);
    let mut applied = AppliedForces::new(&closed);
    let mut tau = vec![0.0; n];
    let mut worst: f64 = 0.0;
    let mut reaction_seen: f64 = 0.0;
    for (i, out) in out_closed.iter().enumerate() {
        assert_eq!(out.status, FrameStatus::Solved, "frame {i}");
        let [q, qd, qdd] = states(&closed, time(i));
        kinematics::update(&closed, &mut kin, &q, &qd, &qdd);
        applied.clear();
        let x = &out.solution.x;
        for (k, a) in so.actuators.iter().enumerate() {
            let ForceKind::CoordinateActuator { coordinate, .. } = closed.forces[a.force].kind
            else {
                unreachable!()
            };
            applied.add_mobility(coordinate, x[so.system().actuator_var(k)] * a.nominal_force);
        }
        let l: Vec<f64> = (0..6).map(|c| x[so.system().constraint_var(c)]).collect();
        let (m, f) = (
            Vector3::new(l[0], l[1], l[2]),
            Vector3::new(l[3], l[4], l[5]),
        );
        reaction_seen = reaction_seen.max(f.norm());
        let p = (kin.body_pose[frame1.body] * Point3::from(frame1.translation)).coords;
        applied.add_torque(frame1.body, &m);
        applied.add_force_at(frame1.body, &p, &f);
        applied.add_torque(frame2.body, &(-m));
        applied.add_force_at(frame2.body, &p, &(-f));
        // With every force applied, nothing is left for the joints to supply.
        inverse_dynamics(&closed, &kin, &mut dynamics, &applied, &mut tau);
        let mut free = vec![0.0; n];
        inverse_dynamics(
            &closed,
            &kin,
            &mut dynamics,
            &AppliedForces::new(&closed),
            &mut free,
        );
        let scale = free.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        let r = tau.iter().fold(0.0f64, |a, v| a.max(v.abs())) / scale;
        worst = worst.max(r);
    }
    println!("closed chain: worst relative EOM residual {worst:e}, largest reaction force {reaction_seen:.2} N");
    assert!(worst < 1e-8, "equations of motion violated by {worst}");
    assert!(reaction_seen > 1.0, "the weld carries load");
}
