//! gait2392's JointReaction setup (the OpenSim tutorial's: ground_pelvis on
//! the pelvis in ground, hip_r on both bodies in the child frame, step
//! interval 10, the weak residual actuators added, the feet's ground
//! reactions) as `read_setup` gives it: OpenSim's forward-dynamics
//! accelerations. The pelvis hangs on a free joint whose only loads are
//! the residual actuators' body forces, so under forward dynamics the
//! joint transmits nothing, whatever the forces; OpenSim 4.6 reports
//! 1e-13 N there. Under the spline accelerations the free joint carries
//! what the forces miss.
//!
//! The setup's forces file is the output of its static optimization, which
//! is not among the references: a constant force per actuator (20 % of
//! each muscle's maximum, +-10 % of the other actuators' optimal force)
//! stands in for it.

use msk_jra::tool::{read_setup, run};
use msk_jra::{Accelerations, ActuatorSet};
use msk_test_support::reference::reference_file;

mod common;

#[test]
fn free_joint_transmits_nothing_under_opensim_accelerations() {
    let Some(setup) = reference_file(
        "free_joint_transmits_nothing_under_opensim_accelerations",
        "opensim-models/gait2392_so_jra/setup_JointReaction.xml",
    ) else {
        return;
    };
    let mut s = read_setup(&setup).expect("setup");
    assert_eq!(s.inputs.accelerations, Accelerations::ForwardDynamics);
    let model = msk_model::osim::read_with_force_sets(
        &s.model_file,
        &s.force_set_files,
        s.replace_force_set,
    )
    .expect("model")
    .model;
    let set = ActuatorSet::new(&model).unwrap();
    let forces = common::constant_forces(&model, &set, 0.2);
    let tmp = tempfile::tempdir().unwrap();
    s.inputs.forces = Some(common::write_force_file(
        tmp.path(),
        &model,
        &set,
        &forces,
        [0.0, 3.0],
    ));
    s.inputs.time_range = Some([0.5, 0.7]);
    let worst_free_joint = |inputs: &msk_jra::tool::JraInputs| {
        let r = run(&model, inputs).expect("run");
        assert_eq!(r.table.nrows(), 21, "0.5 to 0.7 s every 10 rows of 1 ms");
        let mut worst = 0.0f64;
        for s in ["fx", "fy", "fz", "mx", "my", "mz"] {
            let label = format!("ground_pelvis_on_pelvis_in_ground_{s}");
            let j = r.table.column_index(&label).expect("column");
            worst = r.table.column(j).fold(worst, |w, v| w.max(v.abs()));
        }
        worst
    };
    let fd = worst_free_joint(&s.inputs);
    assert!(fd < 1e-9, "forward dynamics: free joint reaction {fd}");
    s.inputs.accelerations = Accelerations::Kinematics;
    let kinematic = worst_free_joint(&s.inputs);
    assert!(kinematic > 10.0, "spline accelerations: {kinematic}");
}
