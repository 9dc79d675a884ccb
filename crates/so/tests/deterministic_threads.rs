//! `ModelSo::run` gives bit-identical activations whatever the number of
//! threads: frames go in fixed chunks of consecutive frames, each warm
//! started in order from a cold first frame. Checked on arm26 (six
//! muscles, 121 frames: eight chunks) with rayon pools of 1 and 2
//! threads, and against each frame solved cold.

use msk_so::{frames, FrameOutcome, ModelSo, SoOptions, SolverChoice, StateOptions};
use msk_test_support::reference::reference_file;

#[test]
fn one_and_two_threads_give_identical_activations() {
    let Some(d) = reference_file(
        "one_and_two_threads_give_identical_activations",
        "opensim-core/staticopt_arm26",
    ) else {
        return;
    };
    let model = msk_model::osim::read(&d.join("arm26.osim")).unwrap().model;
    let mot = d.join("arm26_InverseKinematics.mot");
    let table = msk_formats::read_storage(&mot).unwrap();
    let states = frames(&model, &table, &mot, &StateOptions::default()).unwrap();
    assert!(states.len() > 2 * msk_so::FRAMES_PER_CHUNK);
    let so = ModelSo::new(&model, Default::default(), SoOptions::default()).unwrap();
    let run_on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| so.run(&states).unwrap())
    };
    let one = run_on(1);
    let two = run_on(2);
    assert_eq!(one.activations.len(), two.activations.len());
    for (k, (a, b)) in one.activations.iter().zip(&two.activations).enumerate() {
        assert_eq!(a.to_bits(), b.to_bits(), "value {k}: {a} vs {b}");
    }
    // Every frame solved cold by the interior point: the same optimum.
    let ipm = SoOptions {
        solver: SolverChoice::Structured,
        ..SoOptions::default()
    };
    let so_ipm = ModelSo::new(&model, Default::default(), ipm).unwrap();
    let mut ws = so_ipm.workspace().unwrap();
    let mut out = FrameOutcome::new(so_ipm.system().problem());
    let na = so.actuators.len();
    let mut worst: f64 = 0.0;
    for i in 0..states.len() {
        let (q, qd, qdd) = states.state(i);
        so_ipm
            .solve_frame(&mut ws, states.time[i], q, qd, qdd, &mut out)
            .unwrap();
        for k in 0..na {
            let x = out.solution.x[so_ipm.system().actuator_var(k)];
            worst = worst.max((x - one.activations[i * na + k]).abs());
        }
    }
    println!("largest activation difference to the interior point: {worst:e}");
    assert!(worst < 1e-7, "{worst}");
}

/// `--solver clarabel` too: each chunk of frames sets clarabel up afresh
/// (its equilibration comes from the frame it is set up with), so 1, 2
/// and 3 threads give the same bits.
#[test]
fn clarabel_gives_identical_activations_on_any_thread_count() {
    let Some(d) = reference_file(
        "clarabel_gives_identical_activations_on_any_thread_count",
        "opensim-core/staticopt_arm26",
    ) else {
        return;
    };
    let model = msk_model::osim::read(&d.join("arm26.osim")).unwrap().model;
    let mot = d.join("arm26_InverseKinematics.mot");
    let table = msk_formats::read_storage(&mot).unwrap();
    let states = frames(&model, &table, &mot, &StateOptions::default()).unwrap();
    let options = SoOptions {
        solver: SolverChoice::Clarabel,
        ..SoOptions::default()
    };
    let so = ModelSo::new(&model, Default::default(), options).unwrap();
    let run_on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| so.run(&states).unwrap())
    };
    let one = run_on(1);
    for threads in [2, 3] {
        let other = run_on(threads);
        for (k, (a, b)) in one.activations.iter().zip(&other.activations).enumerate() {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "{threads} threads, value {k}: {a} vs {b}"
            );
        }
    }
}
