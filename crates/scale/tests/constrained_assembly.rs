//! The assembler on a model with a coupler, a locked coordinate and a
//! clamped one, where the assembled pose follows from the geometry.
//!
//! A planar chain of three links on pins about z: q1 at the origin
//! (locked at 0.2), q2 at x = 1 on link 1, q3 at x = 1 on link 2, with the
//! coupler q3 = 0.5 q2. The markers sit on link 2 only, so with q1 held
//! the goal depends on theta = q1 + q2 alone, the rotation of link 2
//! about its joint at p2 = (cos q1, sin q1): the least-squares theta of
//! points r_i onto observations o_i is the two-dimensional Procrustes
//! angle theta* = atan2(sum r_i x d_i, sum r_i . d_i), d_i = o_i - p2
//! (all markers weight 1). Before the interior-point replay, such a model
//! was not assembled at all (declined, solved by msk-ik instead).

use nalgebra::Vector3;

use msk_ik::tasks::Tasks;
use msk_model::model::{Constraint, Model};
use msk_model::Function;
use msk_model_builder::{ModelBuilder, Offset};
use msk_scale::assembler::{assemble, AssemblyRun, OPENSIM_ACCURACY};

const Q1: f64 = 0.2;

/// Local positions of the markers on link 2 (x along the link).
const ON_LINK2: [[f64; 2]; 3] = [[0.5, 0.1], [0.9, -0.05], [0.3, -0.2]];

fn chain() -> Model {
    let mut b = ModelBuilder::new("chain");
    let inertia = [0.01, 0.01, 0.01, 0.0, 0.0, 0.0];
    for link in ["link1", "link2", "link3"] {
        b.add_body(link, 1.0, Vector3::new(0.5, 0.0, 0.0), inertia);
    }
    b.add_pin_joint(
        "j1",
        "ground",
        Offset::identity(),
        "link1",
        Offset::identity(),
        "q1",
    );
    b.add_pin_joint(
        "j2",
        "link1",
        Offset::at(Vector3::x()),
        "link2",
        Offset::identity(),
        "q2",
    );
    b.add_pin_joint(
        "j3",
        "link2",
        Offset::at(Vector3::x()),
        "link3",
        Offset::identity(),
        "q3",
    );
    for (i, r) in ON_LINK2.iter().enumerate() {
        b.add_marker(&format!("m{i}"), "link2", Vector3::new(r[0], r[1], 0.0));
    }
    b.add_marker("tip", "link3", Vector3::new(0.5, 0.0, 0.0));
    b.set_coordinate_default("q1", Q1);
    let mut model = b.build().unwrap();
    let k = |n: &str| model.coordinate_index(n).unwrap();
    let (k1, k2, k3) = (k("q1"), k("q2"), k("q3"));
    model.coordinates[k1].locked = true;
    model.coordinates[k2].clamped = true;
    model.coordinates[k2].range = [-1.0, 1.2];
    model.constraints.push(Constraint::CoordinateCoupler {
        name: "q3_follows_q2".into(),
        enforced: true,
        independent: vec![k2],
        dependent: k3,
        function: Function::Linear {
            slope: 0.5,
            intercept: 0.0,
        },
        scale_factor: 1.0,
    });
    model
}

/// Observations of the link-2 markers for link angle `theta`, moved by
/// `noise` (one offset per marker), and the tip marker unobserved.
fn observations(theta: f64, noise: &[[f64; 2]; 3]) -> Vec<Vector3<f64>> {
    let p2 = Vector3::new(Q1.cos(), Q1.sin(), 0.0);
    let (c, s) = (theta.cos(), theta.sin());
    let mut frame: Vec<Vector3<f64>> = ON_LINK2
        .iter()
        .zip(noise)
        .map(|(r, e)| {
            p2 + Vector3::new(c * r[0] - s * r[1] + e[0], s * r[0] + c * r[1] + e[1], 0.0)
        })
        .collect();
    frame.push(Vector3::repeat(f64::NAN));
    frame
}

/// The Procrustes angle of the link-2 markers onto `frame`.
fn best_theta(frame: &[Vector3<f64>]) -> f64 {
    let p2 = Vector3::new(Q1.cos(), Q1.sin(), 0.0);
    let (mut cross, mut dot) = (0.0, 0.0);
    for (r, o) in ON_LINK2.iter().zip(frame) {
        let d = o - p2;
        cross += r[0] * d.y - r[1] * d.x;
        dot += r[0] * d.x + r[1] * d.y;
    }
    cross.atan2(dot)
}

fn tasks(model: &Model) -> Tasks {
    let names: Vec<String> = model.markers.iter().map(|m| m.name.clone()).collect();
    Tasks::resolve(model, &names, &[], None, "test", "-").unwrap()
}

const NOISE: [[f64; 2]; 3] = [[0.004, -0.003], [-0.002, 0.005], [0.003, 0.001]];

/// Tight accuracy: the pose is the constrained optimum, q1 at its lock,
/// q2 = theta* - q1, q3 = q2 / 2, and IPOPT did the solve.
#[test]
fn coupler_and_lock_assemble_to_the_constrained_optimum() {
    let model = chain();
    let tasks = tasks(&model);
    let frame = observations(0.9, &NOISE);
    let want_q2 = best_theta(&frame) - Q1;
    let a = assemble(&model, &tasks, &frame, 0.0, 1e-10, &[]).unwrap();
    let AssemblyRun::InteriorPoint(run) = &a.run else {
        panic!("{:?}", a.run);
    };
    assert_eq!(
        (run.free, run.constraints),
        (3, 2),
        "three free q, lock and coupler"
    );
    let k = |n: &str| model.coordinate_index(n).unwrap();
    let (q1, q2, q3) = (a.q[k("q1")], a.q[k("q2")], a.q[k("q3")]);
    eprintln!(
        "q = {q1} {q2} {q3}; want q2 {want_q2}; {} iterations",
        run.iterations
    );
    assert!((q1 - Q1).abs() < 1e-11, "lock {q1}");
    assert!((q2 - want_q2).abs() < 1e-8, "q2 {q2} vs {want_q2}");
    assert!(
        (q3 - 0.5 * q2).abs() < 1e-11,
        "coupler {q3} vs {}",
        0.5 * q2
    );
}

/// OpenSim's accuracy 1e-4 stops short of the optimum by no more than
/// the tolerance allows: constraint errors within accuracy / 10, and q2
/// within a few times the dual-infeasibility tolerance over the goal's
/// curvature in q2 (sum |r_i|^2 / (n_markers) = 0.4 here).
#[test]
fn opensims_accuracy_stops_within_its_tolerances() {
    let model = chain();
    let tasks = tasks(&model);
    let frame = observations(0.9, &NOISE);
    let want_q2 = best_theta(&frame) - Q1;
    let a = assemble(&model, &tasks, &frame, 0.0, OPENSIM_ACCURACY, &[]).unwrap();
    let k = |n: &str| model.coordinate_index(n).unwrap();
    let (q1, q2, q3) = (a.q[k("q1")], a.q[k("q2")], a.q[k("q3")]);
    assert!((q1 - Q1).abs() <= OPENSIM_ACCURACY / 10.0);
    assert!((q3 - 0.5 * q2).abs() <= OPENSIM_ACCURACY / 10.0);
    let curvature: f64 = ON_LINK2
        .iter()
        .map(|r| r[0] * r[0] + r[1] * r[1])
        .sum::<f64>()
        / 3.0;
    assert!(
        (q2 - want_q2).abs() <= 10.0 * OPENSIM_ACCURACY / curvature,
        "q2 {q2} vs {want_q2}"
    );
}

/// An optimum beyond the clamped range: q2 stops at its bound. IPOPT
/// works within bounds relaxed by 1e-8 max(1, |b|) and projects its
/// result back into the range, which leaves the coupler off by up to
/// half that relaxation; at accuracy 1e-10 (tolerance 1e-11) the
/// Assembler then reports a failure, as OpenSim's does.
#[test]
fn clamped_coordinate_stops_at_its_bound() {
    let model = chain();
    let tasks = tasks(&model);
    let frame = observations(1.6, &NOISE);
    assert!(
        best_theta(&frame) - Q1 > 1.2 + 0.1,
        "the optimum lies beyond the range"
    );
    let a = assemble(&model, &tasks, &frame, 0.0, 1e-6, &[]).unwrap();
    let k = |n: &str| model.coordinate_index(n).unwrap();
    let (q2, q3) = (a.q[k("q2")], a.q[k("q3")]);
    // The barrier keeps the iterate mu / z inside: mu stops at
    // 1e-6 / 11 and the bound's multiplier is the goal's slope, ~0.06.
    assert!(q2 <= 1.2 && q2 > 1.2 - 1e-5, "q2 {q2}");
    assert!(
        (q3 - 0.5 * q2).abs() <= 0.5 * 1.2e-8,
        "coupler {q3} vs {}",
        0.5 * q2
    );
    let tight = assemble(&model, &tasks, &frame, 0.0, 1e-10, &[]);
    assert!(tight.is_err(), "{tight:?}");
}

/// A locked coordinate with a coordinate task is locked out of the
/// problem (`lockQ`): one free q and one constraint fewer, and the
/// coordinate keeps its value exactly.
#[test]
fn locked_coordinate_with_a_task_is_held_out() {
    let model = chain();
    let tasks = tasks(&model);
    let frame = observations(0.9, &NOISE);
    let k1 = model.coordinate_index("q1").unwrap();
    let a = assemble(&model, &tasks, &frame, 0.0, 1e-10, &[k1]).unwrap();
    let AssemblyRun::InteriorPoint(run) = &a.run else {
        panic!("{:?}", a.run);
    };
    assert_eq!((run.free, run.constraints), (2, 1));
    assert_eq!(a.q[k1], Q1);
    let want_q2 = best_theta(&frame) - Q1;
    assert!((a.q[model.coordinate_index("q2").unwrap()] - want_q2).abs() < 1e-8);
}
