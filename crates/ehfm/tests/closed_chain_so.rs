//! Acceptance 4: approach 3's static optimization, on the closed chain
//! (the half boxes welded to the hands and to each other), satisfies the
//! equations of motion to 1e-8 at every frame of an excerpt of the fast
//! stoop trial's lift.
//!
//! The check is independent of msk-so's row assembly: the solved muscle and
//! reserve forces are applied to the model by msk-jra's actuator machinery
//! (with the force plates and passive elements), the WeldConstraint's
//! solved reaction (moment and force in ground, on its first frame, the
//! opposite on the second) is added, and inverse dynamics must then leave
//! nothing for any free coordinate (coupled lumbar coordinates projected on
//! their independent one, as the SO rows are). The SO wall time of the
//! closed chain against approach 4's open model is printed (never
//! asserted; the bench figure is in the README).

mod support;

use std::time::Instant;

use msk_ehfm::approach1::Hands;
use msk_ehfm::boxspec::BoxSpec;
use msk_ehfm::welded::weld_box;
use msk_formats::{read_storage, read_trc};
use msk_jra::{Accelerations, ActuatorSet, JointReaction};
use msk_mechanics::dynamics::{inverse_dynamics, AppliedForces, DynamicsData};
use msk_mechanics::loads::LoadSet;
use msk_mechanics::motion::{Motion, MotionOptions};
use msk_model::coupling::Coupling;
use msk_model::model::Constraint;
use msk_so::{frames, ModelSo, SoOptions, StateOptions};
use nalgebra::{Point3, Vector3};

#[path = "support/residuals.rs"]
mod residuals;
use residuals::with_residuals;

#[test]
fn approach3_so_satisfies_the_closed_chain_equations() {
    let name = "stoop_fast";
    let fx = support::fixtures();
    let model_path = fx.join("models/lifting_75kg.osim");
    let base = msk_model::osim::read(&model_path).unwrap().model;
    let coords = fx.join(format!("trials/{name}_coordinates.mot"));
    let trc = fx.join(format!("trials/{name}_markers.trc"));
    let grf = fx.join(format!("trials/{name}_grf.xml"));
    let markers = read_trc(&trc).unwrap().to_meters();
    let e = support::events(name);
    let on = e["hand_threshold_crossings_s"]["lift"][0].as_f64().unwrap();

    // The welded models from the true pose and the box markers at load on.
    let motion = Motion::read(&base, &coords, &MotionOptions::default()).unwrap();
    let i1 = motion.time.iter().position(|&t| t >= on).unwrap();
    let spec = BoxSpec::standard();
    let columns = spec.marker_columns(&markers.marker_names).unwrap();
    let row = markers.nearest_row(motion.time[i1]).unwrap();
    let weld = |constraint| {
        let w = weld_box(
            &base,
            motion.q(i1),
            &spec,
            markers.frame(row),
            &columns,
            &Hands::default(),
            constraint,
            &model_path,
        )
        .unwrap();
        with_residuals(w.model)
    };
    let closed = weld(true);
    let open = weld(false);

    // An excerpt of the lift, where the box accelerates most.
    let table = read_storage(&coords).unwrap();
    let options = StateOptions {
        lowpass: Some(6.0),
        time_range: Some([on + 0.1, on + 0.3]),
        ..StateOptions::default()
    };
    let fr = frames(&closed, &table, &coords, &options).unwrap();
    let nf = fr.time.len();
    assert!(nf >= 20, "{nf} frames");

    let so = ModelSo::new(
        &closed,
        LoadSet::read(&closed, &grf).unwrap(),
        SoOptions::default(),
    )
    .unwrap();
    let start = Instant::now();
    let run = so.run(&fr).unwrap();
    let t_closed = start.elapsed().as_secs_f64();
    let so_open = ModelSo::new(
        &open,
        LoadSet::read(&open, &grf).unwrap(),
        SoOptions::default(),
    )
    .unwrap();
    let start = Instant::now();
    let _ = so_open.run(&fr).unwrap();
    let t_open = start.elapsed().as_secs_f64();
    eprintln!(
        "{nf} frames: SO closed (approach 3) {:.2} ms/frame, open (approach 4) {:.2} ms/frame, ratio {:.2}",
        1e3 * t_closed / nf as f64,
        1e3 * t_open / nf as f64,
        t_closed / t_open
    );

    // The reaction is the only weld; its six components follow the actuators.
    let Some(Constraint::Weld { frame1, frame2, .. }) = closed.constraints.last().cloned() else {
        panic!("approach 3 ends with the box weld");
    };
    let n_weld = closed
        .constraints
        .iter()
        .filter(|c| matches!(c, Constraint::Weld { .. }))
        .count();
    assert_eq!(n_weld, 1);

    let actuators = ActuatorSet::new(&closed).unwrap();
    let jra_names: Vec<String> = actuators.names(&closed).map(str::to_owned).collect();
    let na = so.actuators.len();
    let slot: Vec<usize> = so
        .actuators
        .iter()
        .map(|a| jra_names.iter().position(|n| *n == a.name).unwrap())
        .collect();
    let mut warnings = Vec::new();
    let mut jr = JointReaction::new(
        &closed,
        actuators,
        LoadSet::read(&closed, &grf).unwrap(),
        Accelerations::Kinematics,
        &mut warnings,
    );
    let mut coupling = Coupling::new(&closed).unwrap();
    let nq = closed.coordinates.len();
    let mut dynamics = DynamicsData::new(&closed, &jr.kin);
    let mut applied = AppliedForces::new(&closed);
    let none = AppliedForces::new(&closed);
    let (mut tau, mut free) = (vec![0.0; nq], vec![0.0; nq]);
    let mut actuation = vec![0.0; jra_names.len()];
    let (mut worst, mut reaction_seen) = (0.0f64, 0.0f64);
    for i in 0..nf {
        let out = &run.outcomes[i];
        assert_eq!(out.status, msk_so::FrameStatus::Solved, "frame {i}");
        let (q, qd, qdd) = fr.state(i);
        for k in 0..na {
            actuation[slot[k]] = run.forces[i * na + k];
        }
        jr.solve(fr.time[i], q, qd, qdd, Some(&actuation)).unwrap();
        applied.clone_from(&jr.applied);
        let x = &out.solution.x;
        let l: Vec<f64> = (0..6).map(|c| x[so.system().constraint_var(c)]).collect();
        let (m, f) = (
            Vector3::new(l[0], l[1], l[2]),
            Vector3::new(l[3], l[4], l[5]),
        );
        reaction_seen = reaction_seen.max(f.norm());
        let p = (jr.kin.body_pose[frame1.body] * Point3::from(frame1.translation)).coords;
        applied.add_torque(frame1.body, &m);
        applied.add_force_at(frame1.body, &p, &f);
        applied.add_torque(frame2.body, &(-m));
        applied.add_force_at(frame2.body, &p, &(-f));
        inverse_dynamics(&closed, &jr.kin, &mut dynamics, &applied, &mut tau);
        inverse_dynamics(&closed, &jr.kin, &mut dynamics, &none, &mut free);
        coupling.update(q);
        let scale = free.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        for &k in &so.structure.rows {
            worst = worst.max(coupling.project(k, &tau).abs() / scale);
        }
    }
    eprintln!(
        "closed chain: worst relative equation-of-motion residual {worst:.2e}, largest weld reaction force {reaction_seen:.2} N"
    );
    assert!(worst < 1e-8, "equations of motion violated by {worst}");
}
