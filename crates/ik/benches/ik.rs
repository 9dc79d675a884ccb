//! Per-frame IK: gait2354 (OpenSim's subject01 trial), the coupled lumbar
//! model (lfb_pose2sim, synthetic stoop) and the closed-loop box lift
//! against the same model without its loop constraint. Each iteration
//! solves one frame warm-started from the previous one, cycling through
//! the trial, as the tool does.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use msk_formats::trc::{read_trc, LengthUnit, MarkerTable};
use msk_ik::{Settings, Solver, Tasks};
use msk_model::model::Model;

#[path = "../tests/support/mod.rs"]
mod support;

fn bench_trial(c: &mut Criterion, name: &str, model: &Model, markers: &MarkerTable, tasks: Tasks) {
    let mut solver = Solver::new(model, tasks, Settings::default()).expect("solver");
    // Assemble the first frame once, then track.
    solver.set_frame(markers.time[0], markers.frame(0));
    solver.solve();
    let mut row = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            row = (row + 1) % markers.nframes();
            if row == 0 {
                solver.reset_to_defaults();
            }
            solver.set_frame(markers.time[row], markers.frame(row));
            black_box(solver.solve())
        })
    });
}

fn gait2354(c: &mut Criterion) {
    let dir = "opensim-core/inversekinematics";
    let (Some(model_path), Some(trc), Some(tasks_path)) = (
        msk_test_support::reference::reference_file(
            "bench gait2354",
            &format!("{dir}/subject01_simbody.osim"),
        ),
        msk_test_support::reference::reference_file(
            "bench gait2354",
            &format!("{dir}/subject01_synthetic_marker_data.trc"),
        ),
        msk_test_support::reference::reference_file(
            "bench gait2354",
            &format!("{dir}/gait2354_IK_Tasks_uniform.xml"),
        ),
    ) else {
        return;
    };
    let model = msk_model::osim::read(&model_path).expect("model").model;
    let markers = read_trc(&trc).expect("trc").to_meters();
    let task_set = msk_ik::cli::read_task_set(&tasks_path).expect("tasks");
    let tasks = Tasks::resolve(
        &model,
        &markers.marker_names,
        &task_set,
        None,
        "trc",
        "tasks",
    )
    .expect("tasks");
    bench_trial(c, "ik_frame_gait2354", &model, &markers, tasks);
}

fn lumbar(c: &mut Criterion) {
    let Some(path) = msk_test_support::reference::reference_file(
        "bench lumbar",
        "spine-models/lfb_pose2sim/Model_Pose2Sim_muscles_flex.osim",
    ) else {
        return;
    };
    let mut model = msk_model::osim::read(&path).expect("model").model;
    support::add_body_markers(&mut model, 0.1);
    let idx = |n: &str| model.coordinate_index(n).expect(n);
    let mut map = msk_ik::constraints::CoordinateMap::new(&model).expect("map");
    let times: Vec<f64> = (0..41).map(|i| i as f64 * 0.05).collect();
    let qs: Vec<Vec<f64>> = times
        .iter()
        .map(|&t| {
            let s = 0.5 - 0.5 * (std::f64::consts::PI * t).cos();
            let mut q: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
            q[idx("pelvis_ty")] = 0.94;
            q[idx("hip_flexion_r")] = s;
            q[idx("hip_flexion_l")] = s;
            q[idx("L5_S1_Flex_Ext")] = -0.18 * s;
            q[idx("arm_add_r")] = -0.4;
            q[idx("arm_add_l")] = -0.4;
            let mut z = vec![0.0; map.nfree()];
            map.restrict(&q, &mut z);
            map.expand(&z, &mut q);
            q
        })
        .collect();
    let markers = support::synthesize(
        &model,
        &times,
        &qs,
        0.002,
        &mut support::Noise::new(3),
        LengthUnit::Meters,
    );
    let tasks =
        Tasks::resolve(&model, &markers.marker_names, &[], None, "stoop", "-").expect("tasks");
    bench_trial(c, "ik_frame_lumbar_coupled", &model, &markers, tasks);
}

fn lift(c: &mut Criterion) {
    for closed in [false, true] {
        let mut model = support::lift::lift_model(closed);
        support::add_body_markers(&mut model, 0.1);
        let times: Vec<f64> = (0..41).map(|i| i as f64 * 0.05).collect();
        let qs: Vec<Vec<f64>> = times
            .iter()
            .map(|&t| support::lift::lift_pose(&model, t))
            .collect();
        let markers = support::synthesize(
            &model,
            &times,
            &qs,
            0.001,
            &mut support::Noise::new(5),
            LengthUnit::Meters,
        );
        let tasks =
            Tasks::resolve(&model, &markers.marker_names, &[], None, "lift", "-").expect("tasks");
        let name = if closed {
            "ik_frame_lift_closed_loop"
        } else {
            "ik_frame_lift_open_loop"
        };
        bench_trial(c, name, &model, &markers, tasks);
    }
}

criterion_group!(benches, gait2354, lumbar, lift);
criterion_main!(benches);
