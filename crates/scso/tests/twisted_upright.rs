//! Simulation 1's upright posture with 10 degrees of twist (t = 4) is
//! beyond the trunk fixture's muscles: in the twisted posture every muscle
//! crossing the joints has an untwisting axial moment arm (RA, ES on both
//! sides), so the zero axial-rotation rows must be balanced by EO_R and
//! IO_L alone while they and the erectors also carry the extension and
//! lateral-bending rows. No activations in [0, 1] balance the frame; SO's
//! least-violating solution leaves about 2.6 N m unbalanced.
//!
//! Shown with a Farkas certificate, independent of any solver's status: a
//! vector y with `y.b > max over the bounds of y.A a`, so `A a = b` has no
//! solution in the box. SCSO then reports the frame EquilibriumInfeasible.

mod common;
use common::root;
use msk_so::{FrameOutcome, ModelSo, SoOptions};

#[test]
fn upright_twist_has_no_balancing_activations() {
    let r = root();
    let model = msk_model::osim::read(&r.join("fixtures/models/trunk_2joint_12muscle.osim"))
        .unwrap()
        .model;
    let loads = msk_mechanics::loads::LoadSet::read(&model, &r.join("fixtures/scso/sim1_load.xml"))
        .unwrap();
    let opts = SoOptions {
        physiology: false,
        ..Default::default()
    };
    let so = ModelSo::new(&model, loads, opts).unwrap();
    let mut ws = so.workspace().unwrap();
    let frames = msk_mechanics::motion::static_frames(
        &model,
        &r.join("fixtures/scso/sim1_postures.mot"),
        None,
    )
    .unwrap();
    let problem = so.system().problem();
    let mut out = FrameOutcome::new(problem);
    let f = frames.time.iter().position(|&t| t == 4.0).unwrap();
    let (q, qd, qdd) = frames.state(f);
    so.solve_frame(&mut ws, 4.0, q, qd, qdd, &mut out).unwrap();
    let frame = &ws.frame;
    let y = &out.solution.y;
    let yb: f64 = y.iter().zip(&frame.b).map(|(a, b)| a * b).sum();
    let mut sup = 0.0;
    for j in 0..problem.n() {
        let g: f64 = problem.eq.column(j).map(|(r, e)| frame.eq[e] * y[r]).sum();
        let v = &problem.vars[j];
        sup += (g * v.lower).max(g * v.upper);
    }
    let unbalanced = out.violation.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    println!("t = 4: y.b = {yb:.1}, max y.A a = {sup:.1}; SO leaves {unbalanced:.3} N m");
    assert!(yb - sup > 1e-6 * yb.abs(), "no certificate: {yb} vs {sup}");
    assert!(unbalanced > 1.0);
    let res = common::sim1(&["--q", "3"]);
    let x = res.infeasible.iter().find(|x| x.0 == 4.0).unwrap();
    assert_eq!(x.1, msk_scso::ScsoStatus::EquilibriumInfeasible);
}
