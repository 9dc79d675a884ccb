//! RRA benchmarks: one control interval of gait2354's setup (the
//! controller's solve and the Merson integration over 1 ms), and the
//! whole gait2354 RRATool run (0.75 to 1.25 s, 500 intervals, the
//! mass-centre pass included). The model comes from the reference folder;
//! when it is absent the benchmark is skipped.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use msk_rra::tool::{load, run, settings, Inputs, Settings};
use msk_test_support::reference::reference_file;

fn gait2354(c: &mut Criterion) {
    let Some(setup_path) = reference_file(
        "bench_rra",
        "opensim-models/gait2354/subject01_Setup_RRA.xml",
    ) else {
        return;
    };
    let (setup, _) = msk_rra::setup::read(&setup_path).unwrap();
    let loaded = load(
        setup.model_file.as_ref().unwrap(),
        &setup,
        setup.desired_kinematics_file.as_ref().unwrap(),
        setup.task_set_file.as_ref().unwrap(),
    )
    .unwrap();
    let inputs = Inputs {
        model: &loaded.model,
        loads: loaded.loads.as_ref(),
        kinematics: &loaded.kinematics,
        kinematics_file: "ik",
        tasks: &loaded.tasks,
        bounds: &loaded.bounds,
    };
    let full = settings(&setup);
    let mut group = c.benchmark_group("rra_gait2354");
    group.sample_size(10);
    group.bench_function("whole run (500 intervals)", |b| {
        b.iter(|| black_box(run(&inputs, &full).unwrap()))
    });
    // Tracking only (no mass-centre pass) over 50 intervals: per interval
    // cost = time / 50.
    let short = Settings {
        final_time: full.initial_time + 0.051,
        adjust_com_body: None,
        ..full.clone()
    };
    group.bench_function("tracking, 50 intervals", |b| {
        b.iter(|| black_box(run(&inputs, &short).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, gait2354);
criterion_main!(benches);
