//! Per-frame joint reaction analysis for every joint, reactions on the
//! child in ground, with a force for every actuator (muscle tensions along
//! their wrapped paths): gait2392 over its walking trial (with ground
//! reactions) and the FATLS cyclist model (520 muscles) in its default
//! pose. OpenSim: 4.9 ms and 254 ms per frame
//! (/work/shared/methods/opensim_timings.md).

use criterion::{criterion_group, criterion_main, Criterion};
use msk_jra::output::{fill_row, labels, OutputOptions};
use msk_jra::selection::resolve;
use msk_jra::{Accelerations, ActuatorSet, JointReaction};
use msk_mechanics::loads::LoadSet;
use msk_mechanics::motion::{Motion, MotionOptions};
use msk_model::model::ForceKind;
use msk_model::Model;
use msk_test_support::reference::reference_file;

fn forces(model: &Model, set: &ActuatorSet) -> Vec<f64> {
    set.forces
        .iter()
        .map(|&i| match &model.forces[i].kind {
            ForceKind::Muscle(m) => 0.2 * m.max_isometric_force,
            _ => 1.0,
        })
        .collect()
}

fn bench_model(
    c: &mut Criterion,
    name: &str,
    model: &Model,
    motion: Option<&Motion>,
    loads: LoadSet,
    mode: Accelerations,
) {
    let set = ActuatorSet::new(model).expect("actuators");
    let act = forces(model, &set);
    let all = vec!["all".to_string()];
    let keys = resolve(model, &all, &["child".into()], &["ground".into()]).expect("keys");
    let options = OutputOptions::default();
    let mut row = vec![0.0; labels(model, &keys, &options).len()];
    let mut warnings = Vec::new();
    let mut solver = JointReaction::new(model, set, loads, mode, &mut warnings);
    let n = model.coordinates.len();
    let q0: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
    let zeros = vec![0.0; n];
    let mut frame = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            let (t, q, qd, qdd) = match motion {
                Some(m) => {
                    frame = (frame + 1) % m.len();
                    (m.time[frame], m.q(frame), m.qdot(frame), m.qddot(frame))
                }
                None => (0.0, q0.as_slice(), zeros.as_slice(), zeros.as_slice()),
            };
            solver.solve(t, q, qd, qdd, Some(&act)).expect("solve");
            fill_row(&solver, &keys, &options, &mut row);
            row[0]
        })
    });
}

fn benches(c: &mut Criterion) {
    if let Some(path) = reference_file(
        "bench_gait2392",
        "opensim-models/gait2392_so_jra/subject01_simbody_adjusted.osim",
    ) {
        let dir = path.parent().expect("folder");
        let model = msk_model::osim::read(&path).expect("model").model;
        let motion = Motion::read(
            &model,
            &dir.join("subject01_walk1_Kinematics.sto"),
            &MotionOptions::default(),
        )
        .expect("motion");
        let loads = LoadSet::read(&model, &dir.join("foot_floor_loads.xml")).expect("loads");
        bench_model(
            c,
            "jra_frame_gait2392_all_joints",
            &model,
            Some(&motion),
            loads.clone(),
            Accelerations::Kinematics,
        );
        bench_model(
            c,
            "jra_frame_gait2392_all_joints_forward_dynamics",
            &model,
            Some(&motion),
            loads,
            Accelerations::ForwardDynamics,
        );
    }
    if let Some(path) = reference_file(
        "bench_cyclist",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
    ) {
        let model = msk_model::osim::read(&path).expect("model").model;
        bench_model(
            c,
            "jra_frame_cyclist_all_joints",
            &model,
            None,
            LoadSet::default(),
            Accelerations::Kinematics,
        );
        bench_model(
            c,
            "jra_frame_cyclist_all_joints_forward_dynamics",
            &model,
            None,
            LoadSet::default(),
            Accelerations::ForwardDynamics,
        );
    }
}

criterion_group! {
    name = jra;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    targets = benches
}
criterion_main!(jra);
