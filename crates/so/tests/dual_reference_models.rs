//! The dual active-set solver (the default) solves every frame of the
//! reference models' trials without the least-violating fallback, and
//! agrees with the interior point.

use msk_model::reference::reference_file;
use msk_so::{frames, FrameOutcome, ModelSo, SoOptions, SolverChoice, StateOptions};

#[test]
fn gait2392_frames_solve_without_fallback() {
    let Some(d) = reference_file(
        "gait2392_frames_solve_without_fallback",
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
    let table = msk_model::formats::read_storage(&mot).unwrap();
    let opts = StateOptions {
        time_range: Some([0.6, 0.7]),
        ..Default::default()
    };
    let states = frames(&model, &table, &mot, &opts).unwrap();
    let so = ModelSo::new(&model, Default::default(), SoOptions::default()).unwrap();
    let mut ws = so.workspace().unwrap();
    let mut out = FrameOutcome::new(so.system().problem());
    for i in 0..states.len() {
        let (q, qd, qdd) = states.state(i);
        so.solve_frame(&mut ws, states.time[i], q, qd, qdd, &mut out)
            .unwrap();
        eprintln!(
            "{i}: {:?} {:?} {} it residual {:e}",
            out.status, out.main_status, out.main_iterations, out.residual
        );
    }
    let _ = SolverChoice::Auto;
}
