//! The dual active-set solver (the default for p = 2) on a real trial:
//! gait2392 with its residual actuators (`opensim-models/gait2392_so_jra`,
//! 92 muscles, 23 rows, many muscles at zero) solves every frame without
//! the least-violating fallback, warm-started frame to frame in one or
//! two factorizations after the first, with the equality rows to 1e-12
//! relative and the p = 2 KKT conditions to rounding (so at the unique
//! optimum), at a cost not above the interior point's solving each frame
//! from scratch. The interior point's activations differ by up to 3.3e-4
//! (measured): its complementarity, 5e-13 relative to the objective (large
//! here: residual actuators), leaves activations whose bound multiplier is
//! tiny that far from their bound; the difference is printed, not held.

mod common;

use common::kkt_violation;
use msk_so::{frames, FrameOutcome, ModelSo, SoOptions, SolverChoice, SolverStatus, StateOptions};
use msk_test_support::reference::reference_file;

#[test]
fn gait2392_frames_solve_warm_without_fallback() {
    let Some(d) = reference_file(
        "gait2392_frames_solve_warm_without_fallback",
        "opensim-models/gait2392_so_jra",
    ) else {
        return;
    };
    let model = msk_so::load_model(
        &d.join("subject01_simbody_adjusted.osim"),
        &[d.join("gait2392_SO_weak_Residual_Actuators.xml")],
        false,
    )
    .unwrap()
    .model;
    let mot = d.join("subject01_walk1_Kinematics.sto");
    let table = msk_formats::read_storage(&mot).unwrap();
    let opts = StateOptions {
        time_range: Some([0.6, 0.9]),
        ..Default::default()
    };
    let states = frames(&model, &table, &mot, &opts).unwrap();
    let so = ModelSo::new(&model, Default::default(), SoOptions::default()).unwrap();
    let ipm = SoOptions {
        solver: SolverChoice::Structured,
        ..SoOptions::default()
    };
    let so_ipm = ModelSo::new(&model, Default::default(), ipm).unwrap();
    let (mut ws, mut ws_ipm) = (so.workspace().unwrap(), so_ipm.workspace().unwrap());
    let problem = so.system().problem();
    let (mut out, mut ref_out) = (FrameOutcome::new(problem), FrameOutcome::new(problem));
    let (mut worst_x, mut worst_res, mut warm_iterations, mut at_bound) = (0.0f64, 0.0f64, 0, 0);
    for i in 0..states.len() {
        let (q, qd, qdd) = states.state(i);
        so.solve_frame(&mut ws, states.time[i], q, qd, qdd, &mut out)
            .unwrap();
        so_ipm
            .solve_frame(&mut ws_ipm, states.time[i], q, qd, qdd, &mut ref_out)
            .unwrap();
        assert_eq!(out.main_status, SolverStatus::Solved, "frame {i}");
        assert!(!out.fell_back(), "frame {i}");
        if i > 0 {
            warm_iterations += out.main_iterations;
        }
        worst_res = worst_res.max(out.residual);
        let (kd, ki) = (
            kkt_violation(problem, &ws.frame, &out.solution),
            kkt_violation(problem, &ws_ipm.frame, &ref_out.solution),
        );
        assert!(
            kd.0 < 1e-12 && kd.1 < 1e-14 && kd.2 < 1e-12,
            "frame {i}: {kd:?}"
        );
        if std::env::var("SO_DEBUG").is_ok() {
            eprintln!("{i}: dual KKT {kd:?}, IPM {ki:?}");
        }
        let cost = |x: &[f64]| -> f64 {
            (0..so.actuators.len())
                .map(|k| x[so.system().actuator_var(k)].powi(2))
                .sum()
        };
        let (c_dual, c_ipm) = (cost(&out.solution.x), cost(&ref_out.solution.x));
        assert!(
            c_dual <= c_ipm * (1.0 + 1e-12),
            "frame {i}: cost {c_dual} vs IPM {c_ipm}"
        );
        for k in 0..so.actuators.len() {
            let j = so.system().actuator_var(k);
            worst_x = worst_x.max((out.solution.x[j] - ref_out.solution.x[j]).abs());
            let v = &problem.vars[j];
            at_bound += usize::from(out.solution.x[j] == v.lower || out.solution.x[j] == v.upper);
        }
    }
    let warm = warm_iterations as f64 / (states.len() - 1) as f64;
    println!(
        "gait2392, {} frames: {warm:.2} factorizations per warm frame, {:.1} activations at a bound per frame, rows {worst_res:e}, activations vs IPM {worst_x:e}",
        states.len(),
        at_bound as f64 / states.len() as f64
    );
    assert!(worst_res <= 1e-12, "{worst_res}");
    assert!(warm <= 2.0, "{warm}");
    assert!(at_bound > states.len(), "some muscles at a bound");
}
