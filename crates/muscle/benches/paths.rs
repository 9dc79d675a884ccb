//! Path benchmarks: one frame of every muscle's length, lengthening speed
//! and moment arms about every coordinate (single thread), for gait2354,
//! lfb_pose2sim and the cyclist model; also the kinematics alone and the
//! lengths alone, so the moment-arm cost can be read off.

use criterion::{criterion_group, criterion_main, Criterion};
use msk_mechanics::kinematics::{update_positions, update_velocities, Data};
use msk_model::coupling::Coupling;
use msk_model::osim;
use msk_model::Model;
use msk_muscle::path::{evaluate_path, moment_arms, moment_arms_exact, PathSet, PathWorkspace};
use msk_test_support::reference::reference_file;
use std::hint::black_box;

/// Eight poses about the middle of each coordinate's range.
fn poses(model: &Model) -> Vec<Vec<f64>> {
    let coupling = Coupling::new(model).expect("coupling");
    (0..8)
        .map(|i| {
            let mut q: Vec<f64> = model
                .coordinates
                .iter()
                .enumerate()
                .map(|(k, c)| {
                    let [lo, hi] = c.range;
                    let (mid, half) = if (hi - lo).is_finite() && hi > lo {
                        (0.5 * (lo + hi), (0.5 * (hi - lo)).min(1.0))
                    } else {
                        (c.default_value, 0.3)
                    };
                    mid + half / 3.0 * (0.9 * i as f64 + 0.5 * k as f64).sin()
                })
                .collect();
            coupling.apply_positions(&mut q);
            q
        })
        .collect()
}

fn bench_model(c: &mut Criterion, label: &str, relative: &str) {
    let Some(path) = reference_file(label, relative) else {
        return;
    };
    let model = osim::read(&path).expect("model").model;
    let paths = PathSet::new(&model).expect("paths");
    let mut coupling = Coupling::new(&model).expect("coupling");
    let poses = poses(&model);
    let qdot: Vec<f64> = (0..model.coordinates.len())
        .map(|k| 0.1 * (k as f64).cos())
        .collect();
    let mut data = Data::new(&model);
    let mut ws = PathWorkspace::new(&model);
    let mut arms = vec![0.0; model.coordinates.len()];
    let mut frame = 0usize;
    let name = format!(
        "{label} ({} muscles, {} coordinates)",
        paths.paths.len(),
        model.coordinates.len()
    );
    let mut group = c.benchmark_group(name);
    group.bench_function("kinematics", |b| {
        b.iter(|| {
            frame = (frame + 1) % poses.len();
            update_positions(&model, &mut data, &poses[frame]);
            update_velocities(&model, &mut data, &qdot);
            black_box(data.body_pose[1]);
        })
    });
    group.bench_function("lengths and speeds", |b| {
        b.iter(|| {
            frame = (frame + 1) % poses.len();
            update_positions(&model, &mut data, &poses[frame]);
            update_velocities(&model, &mut data, &qdot);
            let mut sum = 0.0;
            for p in &paths.paths {
                let s = evaluate_path(&model, &data, p, &mut ws);
                sum += s.length + s.lengthening_speed;
            }
            black_box(sum)
        })
    });
    group.bench_function("lengths, speeds and all moment arms", |b| {
        b.iter(|| {
            frame = (frame + 1) % poses.len();
            let q = &poses[frame];
            update_positions(&model, &mut data, q);
            update_velocities(&model, &mut data, &qdot);
            coupling.update(q);
            let mut sum = 0.0;
            for p in &paths.paths {
                let s = evaluate_path(&model, &data, p, &mut ws);
                sum += s.length + s.lengthening_speed;
                moment_arms(&model, &data, p, &coupling, &mut ws, &mut arms);
                sum += arms[0];
            }
            black_box(sum)
        })
    });
    group.bench_function("lengths, speeds and all exact moment arms (-dL/dq)", |b| {
        b.iter(|| {
            frame = (frame + 1) % poses.len();
            let q = &poses[frame];
            update_positions(&model, &mut data, q);
            update_velocities(&model, &mut data, &qdot);
            coupling.update(q);
            let mut sum = 0.0;
            for p in &paths.paths {
                let s = evaluate_path(&model, &data, p, &mut ws);
                sum += s.length + s.lengthening_speed;
                moment_arms_exact(&model, &data, p, &coupling, &mut ws, &mut arms);
                sum += arms[0];
            }
            black_box(sum)
        })
    });
    group.finish();
}

fn paths(c: &mut Criterion) {
    bench_model(
        c,
        "gait2354",
        "opensim-models/gait2354/gait2354_simbody.osim",
    );
    bench_model(
        c,
        "lfb_pose2sim",
        "spine-models/lfb_pose2sim/Model_Pose2Sim_muscles_flex.osim",
    );
    bench_model(
        c,
        "cyclist",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = paths
}
criterion_main!(benches);
