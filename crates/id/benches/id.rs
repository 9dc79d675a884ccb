//! Inverse dynamics benchmarks: one frame (kinematics to accelerations,
//! applied forces, RNEA) on gait2354, Rajagopal2016 and the cyclist model,
//! and whole trials including padding, resampling, filtering and splining
//! (arm26 and gait2354 subject01 with ground reactions, the OpenSim
//! regression setups). Models come from the reference folder; missing
//! models are skipped.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use msk_formats::read_storage;
use msk_id::tool::{run, IdOptions, InverseDynamics};
use msk_mechanics::loads::LoadSet;
use msk_model::{osim, Model};
use msk_test_support::reference::reference_file;

fn load(relative: &str) -> Option<Model> {
    let path = reference_file("bench_id", relative)?;
    osim::read(&path).ok().map(|l| l.model)
}

fn per_frame(c: &mut Criterion) {
    let models = [
        ("gait2354", "opensim-models/gait2354/gait2354_simbody.osim"),
        (
            "rajagopal2016",
            "opensim-models/rajagopal/Rajagopal2016.osim",
        ),
        (
            "cyclist",
            "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
        ),
    ];
    for (name, relative) in models {
        let Some(model) = load(relative) else {
            continue;
        };
        let n = model.coordinates.len();
        let mut warnings = Vec::new();
        let mut solver = InverseDynamics::new(
            &model,
            LoadSet::default(),
            &["Muscles".into()],
            &mut warnings,
        );
        let q: Vec<f64> = model
            .coordinates
            .iter()
            .map(|c| 0.5 * (c.range[0] + c.range[1]).clamp(-1.0, 1.0))
            .collect();
        let qd: Vec<f64> = (0..n).map(|k| 0.3 * ((k % 5) as f64 - 2.0)).collect();
        let qdd: Vec<f64> = (0..n).map(|k| 0.7 * ((k % 3) as f64 - 1.0)).collect();
        let mut tau = vec![0.0; n];
        c.bench_function(&format!("id_frame/{name} ({n} coordinates)"), |b| {
            b.iter(|| {
                solver.solve(
                    0.0,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                    &mut tau,
                );
                black_box(tau[0])
            })
        });
    }
}

fn dir(relative: &str) -> Option<PathBuf> {
    reference_file("bench_id", relative)
}

fn whole_trial(c: &mut Criterion) {
    let Some(base) = dir("opensim-core/inversedynamics/subject01.osim") else {
        return;
    };
    let base = base.parent().expect("folder").to_path_buf();
    let Ok(arm) = osim::read(&base.join("arm26.osim")) else {
        return;
    };
    let arm_q = base.join("arm26_InverseKinematics.mot");
    let Ok(arm_table) = read_storage(&arm_q) else {
        return;
    };
    let options = IdOptions {
        lowpass: Some(6.0),
        time_range: Some([0.0, 1.0]),
        exclude: vec!["muscles".into()],
        allow_missing_coordinates: false,
    };
    c.bench_function("id_trial/arm26 (121 frames, 6 Hz)", |b| {
        b.iter(|| run(&arm.model, &arm_table, &arm_q, None, &options).expect("arm26"))
    });
    let Ok(gait) = osim::read(&base.join("subject01.osim")) else {
        return;
    };
    let gait_q = base.join("subject01_walk1_ik.mot");
    let Ok(gait_table) = read_storage(&gait_q) else {
        return;
    };
    let loads_path = base.join("subject01_walk1_grf.xml");
    let Ok(loads) = LoadSet::read(&gait.model, &loads_path) else {
        return;
    };
    let options = IdOptions {
        lowpass: Some(6.0),
        time_range: Some([0.5, 1.6]),
        exclude: vec!["muscles".into()],
        allow_missing_coordinates: false,
    };
    let mut group = c.benchmark_group("id_trial");
    group.sample_size(10);
    group.bench_function("subject01 (67 frames, 6 Hz, loads already splined)", |b| {
        b.iter(|| {
            run(
                &gait.model,
                &gait_table,
                &gait_q,
                Some(loads.clone()),
                &options,
            )
            .expect("gait")
        })
    });
    group.bench_function(
        "subject01 including reading and splining the 9009-row loads",
        |b| {
            b.iter(|| {
                let loads = LoadSet::read(&gait.model, &loads_path).expect("loads");
                run(&gait.model, &gait_table, &gait_q, Some(loads), &options).expect("gait")
            })
        },
    );
    group.finish();
}

criterion_group!(benches, per_frame, whole_trial);
criterion_main!(benches);
