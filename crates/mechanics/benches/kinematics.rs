//! Forward kinematics benchmarks: one frame of positions and velocities.

use criterion::{criterion_group, criterion_main, Criterion};
use msk_mechanics::kinematics::{self, Data};
use msk_model::osim;
use msk_model::{Function, Model};
use msk_model_builder::{AxisSpec, ModelBuilder, Offset};
use msk_test_support::reference::reference_file;
use nalgebra::Vector3;
use std::hint::black_box;

/// A gait2354-shaped model built in code: free pelvis (6), hips (3 each),
/// spline knees with coupled translations (1 each), ankles, subtalars and
/// MTPs (1 each), a 3-dof lumbar joint: 23 coordinates, 14 bodies.
fn gait_like() -> Model {
    let inertia = [0.1, 0.1, 0.05, 0.0, 0.0, 0.0];
    let mut b = ModelBuilder::new("gait_like");
    for name in ["pelvis", "torso"] {
        b.add_body(name, 11.0, Vector3::new(-0.07, 0.0, 0.0), inertia);
    }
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
    let x = vec![
        -2.0944,
        -std::f64::consts::FRAC_PI_3,
        -0.349066,
        0.0,
        0.349066,
        2.0944,
    ];
    let knee_x = Function::simm_spline(
        x.clone(),
        vec![-0.0032, 0.0041, -0.001, -0.004, -0.0055, -0.0052],
    )
    .ok();
    let knee_y = Function::simm_spline(
        x,
        vec![-0.4226, -0.3976, -0.3971, -0.3982, -0.4012, -0.4226],
    )
    .ok();
    let (Some(knee_x), Some(knee_y)) = (knee_x, knee_y) else {
        panic!("knee splines");
    };
    for side in ["r", "l"] {
        let z = if side == "r" { 0.08 } else { -0.08 };
        let n = |s: &str| format!("{s}_{side}");
        for body in ["femur", "tibia", "talus", "calcn", "toes"] {
            b.add_body(&n(body), 3.0, Vector3::new(0.0, -0.1, 0.0), inertia);
        }
        b.add_custom_joint(
            &n("hip"),
            "pelvis",
            Offset::at(Vector3::new(-0.07, -0.066, z)),
            &n("femur"),
            Offset::identity(),
            [
                AxisSpec::identity(&n("hip_flexion"), Vector3::z()),
                AxisSpec::identity(&n("hip_adduction"), Vector3::x()),
                AxisSpec::identity(&n("hip_rotation"), Vector3::y()),
                AxisSpec::zero(Vector3::x()),
                AxisSpec::zero(Vector3::y()),
                AxisSpec::zero(Vector3::z()),
            ],
        );
        b.add_custom_joint(
            &n("knee"),
            &n("femur"),
            Offset::identity(),
            &n("tibia"),
            Offset::identity(),
            [
                AxisSpec::identity(&n("knee_angle"), Vector3::z()),
                AxisSpec::zero(Vector3::x()),
                AxisSpec::zero(Vector3::y()),
                AxisSpec::new(&n("knee_angle"), Vector3::x(), knee_x.clone()),
                AxisSpec::new(&n("knee_angle"), Vector3::y(), knee_y.clone()),
                AxisSpec::zero(Vector3::z()),
            ],
        );
        let chain = [
            ("ankle", "tibia", "talus"),
            ("subtalar", "talus", "calcn"),
            ("mtp", "calcn", "toes"),
        ];
        for (joint, parent, child) in chain {
            b.add_pin_joint(
                &n(joint),
                &n(parent),
                Offset::new(Vector3::new(0.0, -0.43, 0.0), Vector3::new(0.1, -0.3, 0.2)),
                &n(child),
                Offset::new(Vector3::zeros(), Vector3::new(0.1, -0.3, 0.2)),
                &n(&format!("{joint}_angle")),
            );
        }
    }
    b.add_custom_joint(
        "back",
        "pelvis",
        Offset::at(Vector3::new(-0.1, 0.08, 0.0)),
        "torso",
        Offset::identity(),
        [
            AxisSpec::identity("lumbar_extension", Vector3::z()),
            AxisSpec::identity("lumbar_bending", Vector3::x()),
            AxisSpec::identity("lumbar_rotation", Vector3::y()),
            AxisSpec::zero(Vector3::x()),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::z()),
        ],
    );
    match b.build() {
        Ok(m) => m,
        Err(e) => panic!("gait-like model: {e}"),
    }
}

fn bench_model(c: &mut Criterion, label: &str, model: &Model) {
    let n = model.coordinates.len();
    let q: Vec<f64> = (0..n).map(|k| 0.1 * (k as f64).sin()).collect();
    let qd: Vec<f64> = (0..n).map(|k| 0.5 * (k as f64).cos()).collect();
    let qdd: Vec<f64> = (0..n).map(|k| 0.3 * (0.7 * k as f64).sin()).collect();
    let mut data = Data::new(model);
    c.bench_function(
        &format!("{label}: positions + velocities ({n} coords)"),
        |bench| {
            bench.iter(|| {
                kinematics::update_positions(model, &mut data, black_box(&q));
                kinematics::update_velocities(model, &mut data, black_box(&qd));
                black_box(&data.body_linear_velocity);
            })
        },
    );
    c.bench_function(
        &format!("{label}: positions + velocities + accelerations"),
        |bench| {
            bench.iter(|| {
                kinematics::update(
                    model,
                    &mut data,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                );
                black_box(&data.body_linear_acceleration);
            })
        },
    );
    let mut gravity = vec![0.0; n];
    c.bench_function(&format!("{label}: generalized gravity"), |bench| {
        bench.iter(|| {
            kinematics::generalized_gravity(model, &mut data, &mut gravity);
            black_box(&gravity);
        })
    });
}

const GAIT2354: &str = "opensim-models/gait2354/gait2354_simbody.osim";
const CYCLIST: &str = "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim";

fn kinematics_benches(c: &mut Criterion) {
    bench_model(c, "gait-like (built in code)", &gait_like());
    for (label, relative) in [("gait2354", GAIT2354), ("cyclist", CYCLIST)] {
        let Some(path) = reference_file("kinematics bench", relative) else {
            continue;
        };
        match osim::read(&path) {
            Ok(loaded) => bench_model(c, label, &loaded.model),
            Err(e) => panic!("{}: {e}", path.display()),
        }
    }
    if let Some(path) = reference_file("kinematics bench", CYCLIST) {
        let mut group = c.benchmark_group("load");
        group.sample_size(10);
        group.bench_function("cyclist: osim::read", |bench| {
            bench.iter(|| black_box(osim::read(&path).map(|l| l.model.bodies.len()).ok()))
        });
        group.finish();
    }
}

criterion_group!(benches, kinematics_benches);
criterion_main!(benches);
