//! Acceptance 1 (problem level, trunk fixture): with the stability rows
//! inactive the SCSO activations are SO's to solver precision. Two ways:
//! no joint selected (no rows at all), and every row present but with a
//! level so low that it can never bind (a real inequality row the solver
//! must carry without changing the solution).

#![allow(clippy::needless_range_loop)]

mod common;
use common::sim1;

fn max_diff(a: &msk_model::formats::Table, b: &msk_model::formats::Table) -> f64 {
    a.data
        .iter()
        .zip(&b.data)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

// Open bug (issue 8): at the upright twisted posture (t = 4) of the corrected
// trunk fixture the SCSO solve reports failure even with rows that cannot
// bind, although its activations equal SO's to 1e-12; the frame is then
// labelled infeasible. Same root cause as cli_infeasible.rs.
#[test]
#[ignore = "open bug: SCSO frame status at t = 4 of the trunk fixture (issue 8)"]
fn inactive_rows_give_so() {
    let r = sim1(&["--stability-level=-1e6"]);
    let d = max_diff(&r.so_activation, &r.scso.activation);
    println!("rows at level -1e6: max |SCSO - SO| = {d:.2e}");
    assert!(d < 1e-8, "{d}");
    assert!(r.infeasible.is_empty());
    // Moment balance holds for both (diagnostics residual column).
    let res = common::col(&r.scso.diagnostics, "residual_relative");
    assert!(res.iter().all(|&x| x < 1e-8), "{res:?}");
}

#[test]
fn no_joint_selected_gives_so() {
    let r = sim1(&["--joints="]);
    assert_eq!(r.stability.ncols(), 1, "status column only");
    let d = max_diff(&r.so_activation, &r.scso.activation);
    assert!(d < 1e-8, "{d}");
}
