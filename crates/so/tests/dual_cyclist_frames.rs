//! The dual active-set solver on the benchmark's cyclist frames
//! (`spine-models/fatls_cyclist`, 520 muscles, reserves on the 9
//! coordinates no muscle crosses, 16 frames near the default pose as
//! `benches/so.rs` draws them): every frame is solved by the dual solver
//! itself, warm-started from the previous one, with no stall (before the
//! flat-row search, frames 1 and 5 stalled on a row crossed only by
//! saturated muscles and went to the interior point), with the equality
//! rows to 1e-12 relative and the p = 2 KKT conditions to rounding
//! (stationarity 1e-12, complementarity 1e-14, as for gait2392).

mod common;

use common::kkt_violation;
use msk_model::reference::reference_file;
use msk_so::{DualActiveSet, DualSettings, Solution, Solver, SolverStatus};

fn add_reserves(model: &mut msk_model::Model) {
    let acts = msk_so::actuators(model).expect("actuators");
    let st = msk_so::structure(model, &acts);
    let mut crossed = vec![false; st.rows.len()];
    for (a, rows) in acts.iter().zip(&st.actuator_rows) {
        if matches!(a.kind, msk_so::ActuatorKind::Muscle(_)) {
            rows.iter().for_each(|&r| crossed[r] = true);
        }
    }
    for (r, &k) in st.rows.iter().enumerate() {
        if !crossed[r] {
            model.forces.push(msk_model::model::Force {
                name: format!("{}_reserve", model.coordinates[k].name),
                class: "CoordinateActuator".into(),
                applies_force: true,
                kind: msk_model::model::ForceKind::CoordinateActuator {
                    coordinate: k,
                    optimal_force: 100.0,
                    control: [f64::NEG_INFINITY, f64::INFINITY],
                },
                extra: Vec::new(),
            });
        }
    }
}

fn default_frames(model: &msk_model::Model) -> msk_so::Frames {
    let n = model.coordinates.len();
    let mut f = msk_so::Frames {
        time: Vec::new(),
        n,
        q: Vec::new(),
        qdot: Vec::new(),
        qddot: Vec::new(),
    };
    for i in 0..16 {
        let t = i as f64 * 0.01;
        f.time.push(t);
        for (k, c) in model.coordinates.iter().enumerate() {
            let w = 1.0 + 0.1 * k as f64;
            let locked = c.locked;
            f.q.push(c.default_value + if locked { 0.0 } else { 0.02 * (w * t).sin() });
            f.qdot.push(if locked {
                0.0
            } else {
                0.02 * w * (w * t).cos()
            });
            f.qddot.push(if locked {
                0.0
            } else {
                -0.02 * w * w * (w * t).sin()
            });
        }
    }
    f
}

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
    add_reserves(&mut m);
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
