//! OpenSim's gait2354 RRA setup (subject01, 0.75 to 1.25 s, torso mass
//! centre adjusted): the run completes, the residual forces and moments
//! over the run are smaller than inverse dynamics leaves on the same
//! desired kinematics, and the kinematics stay close to the desired ones.
//! (No OpenSim RRA outputs are stored in the reference folder; the
//! comparison with OpenSim 4.6 is `tools/rra`, see docs/rra.md.)

use msk_rra::desired::Desired;
use msk_rra::plant::{actuators, Plant};
use msk_rra::residuals::inverse_dynamics_forces;
use msk_rra::tool::{load, run, settings, Inputs};
use msk_test_support::reference::reference_file;

fn rms(rows: &[f64], m: usize, j: usize) -> f64 {
    let n = rows.len() / m;
    (rows.chunks(m).map(|r| r[j] * r[j]).sum::<f64>() / n as f64).sqrt()
}

#[test]
fn gait2354_rra_reduces_residuals_and_tracks_closely() {
    let Some(setup_path) = reference_file(
        "rra_gait2354",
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
        kinematics_file: "subject01_walk1_ik.mot",
        tasks: &loaded.tasks,
        bounds: &loaded.bounds,
    };
    let s = settings(&setup);
    let result = run(&inputs, &s).unwrap();
    // Inverse dynamics residuals on the unadjusted model over the same span.
    let acts = actuators(&loaded.model).unwrap();
    let desired = Desired::new(&loaded.model, &loaded.kinematics, s.lowpass, "ik").unwrap();
    let (i0, i1) = (
        desired.find_index(s.initial_time),
        desired.find_index(s.final_time),
    );
    let mut plant = Plant::new(&loaded.model, &acts, loaded.loads.as_ref()).unwrap();
    let id = inverse_dynamics_forces(&mut plant, &desired, i0, i1).unwrap();
    let na = acts.len();
    for (j, name) in ["FX", "FY", "FZ", "MX", "MY", "MZ"].iter().enumerate() {
        let a = acts.iter().position(|a| a.name == *name).unwrap();
        let (before, after) = (rms(&id, na, a), rms(&result.tracking.forces, na, a));
        eprintln!("{name}: ID residual RMS {before:.3}, after RRA {after:.3}");
        // Forces (j < 3) drop to at most half, MX and MZ by a fifth at
        // least; MY (about the vertical, which the mass centre does not
        // move) stays (OpenSim 4.6 on this setup: FX 1.93 N, MX 7.58 N m,
        // MY 4.07 N m RMS after RRA).
        let factor = match j {
            0..=2 => 0.5,
            4 => 1.05,
            _ => 0.8,
        };
        assert!(
            after < factor * before,
            "{name}: ID RMS {before}, RRA RMS {after}"
        );
    }
    let adj = result.adjustment.as_ref().unwrap();
    assert!(adj.dx.abs() < 0.1 && adj.dz.abs() < 0.1, "{adj:?}");
    // Kinematics within 2 degrees (2 cm) of the desired at every control time.
    let nt = result.tasks.len();
    for (k, t) in result.tasks.iter().enumerate() {
        let worst = result
            .tracking
            .errors
            .chunks(nt)
            .fold(0.0f64, |m, r| m.max(r[k].abs()));
        let limit = if t.name.ends_with("_tx") || t.name.ends_with("_ty") || t.name.ends_with("_tz")
        {
            0.02
        } else {
            2f64.to_radians()
        };
        assert!(worst < limit, "{}: largest error {worst}", t.name);
    }
    let f = result.final_residuals;
    let b = result.before.unwrap();
    assert!(f.moment[0].abs() < b.moment[0].abs() && f.moment[2].abs() < b.moment[2].abs());
}
