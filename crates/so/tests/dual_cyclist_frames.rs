//! The dual active-set solver on the benchmark's cyclist frames
//! (`spine-models/fatls_cyclist`, 520 muscles, reserves on the 9
//! coordinates no muscle crosses and weak reserves on the others, which
//! OpenSim's minimum activation of 0.01 makes some frames need; 16 frames
//! near the default pose as `benches/so.rs` draws them): every frame is
//! solved by the dual solver itself, warm-started from the previous one,
//! with no stall, with the equality rows to 1e-12 relative and the p = 2
//! KKT conditions to rounding (stationarity 1e-12, complementarity 1e-14,
//! as for gait2392).

mod common;
#[path = "../benches/support/frames.rs"]
mod frames;

use common::kkt_violation;
use frames::default_frames;
use msk_so::{DualActiveSet, DualSettings, Solution, Solver, SolverStatus};
use msk_test_support::reference::reference_file;

#[test]
fn cyclist_frames_converge_in_the_dual_solver() {
    let Some(d) = reference_file(
        "cyclist_frames_converge_in_the_dual_solver",
        "spine-models/fatls_cyclist",
    ) else {
        return;
    };
    let mut m = msk_model::osim::read(&d.join("cyclistFullBodyMuscle.osim"))
        .unwrap()
        .model;
    msk_so::add_uncrossed_reserves(&mut m, 100.0).expect("reserves");
    frames::add_weak_reserves(&mut m, 1.0);
    let frames = default_frames(&m);
    let so = msk_so::ModelSo::new(&m, Default::default(), msk_so::SoOptions::default()).unwrap();
    let problem = so.system().problem();
    let mut ws = so.workspace().unwrap();
    let mut dual = DualActiveSet::new(problem, DualSettings::default()).unwrap();
    let mut out = Solution::new(problem);
    let mut iterations = Vec::new();
    for k in 0..frames.len() {
        let (q, qd, qdd) = frames.state(k);
        so.fill(&mut ws, frames.time[k], q, qd, qdd).unwrap();
        dual.solve(&ws.frame, &mut out).unwrap();
        assert_eq!(
            out.status,
            SolverStatus::Solved,
            "frame {k}: {} iterations",
            out.iterations
        );
        assert!(out.iterations <= DualSettings::default().max_iterations);
        let (stat, comp, feas) = kkt_violation(problem, &ws.frame, &out);
        assert!(
            stat < 1e-12 && comp < 1e-14 && feas < 1e-12,
            "frame {k}: KKT {stat:e} {comp:e} {feas:e}"
        );
        iterations.push(out.iterations);
    }
    eprintln!("cyclist factorizations per frame: {iterations:?}");
}
