//! Acceptance 1 (trunk fixture): with the stability rows inactive the SCSO
//! activations are SO's to solver precision. Two ways: no joint selected
//! (no rows at all), and every row present but with a level so low that it
//! can never bind (a real inequality row the solver must carry without
//! changing the solution). The upright twisted posture (t = 4) is beyond
//! the fixture's muscles (twisted_upright.rs): there SO's least-violating
//! solution is the reference and SCSO must say EquilibriumInfeasible.

mod common;
use common::{sim1, sim1_with};
use msk_scso::ScsoStatus;
use msk_so::FrameStatus;

fn max_diff(a: &msk_formats::Table, b: &msk_formats::Table) -> f64 {
    a.data
        .iter()
        .zip(&b.data)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

fn statuses_follow_so(r: &msk_scso::run::ScsoResult) {
    for (f, so) in r.so_status.iter().enumerate() {
        let t = r.scso.activation.time[f];
        let scso = r.infeasible.iter().find(|x| x.0 == t).map(|x| x.1);
        match so {
            FrameStatus::Solved => assert_eq!(scso, None, "t = {t}"),
            _ => assert_eq!(scso, Some(ScsoStatus::EquilibriumInfeasible), "t = {t}"),
        }
    }
}

/// Every frame through the SCSO solver (SO's solution not reused).
#[test]
fn inactive_rows_give_so() {
    let r = sim1_with(&["--stability-level=-1e6"], false);
    let d = max_diff(&r.so_activation, &r.scso.activation);
    println!("rows at level -1e6, solved: max |SCSO - SO| = {d:.2e}");
    assert!(d < 1e-8, "{d}");
    let r2 = sim1(&["--stability-level=-1e6"]);
    let d2 = max_diff(&r2.so_activation, &r2.scso.activation);
    println!("rows at level -1e6, SO reused where stable: max |SCSO - SO| = {d2:.2e}");
    assert!(d2 < 1e-8, "{d2}");
    statuses_follow_so(&r);
    let n_so_infeasible = r
        .so_status
        .iter()
        .filter(|s| **s != FrameStatus::Solved)
        .count();
    println!("SO infeasible frames: {n_so_infeasible} (t = 4)");
    assert_eq!(n_so_infeasible, 1);
    let res = common::col(&r.scso.diagnostics, "residual_relative");
    for (f, s) in r.so_status.iter().enumerate() {
        if *s == FrameStatus::Solved {
            assert!(res[f] < 1e-8, "frame {f}: {}", res[f]);
        }
    }
}

#[test]
fn no_joint_selected_gives_so() {
    let r = sim1(&["--joints="]);
    assert_eq!(r.stability.ncols(), 2, "status columns only");
    let d = max_diff(&r.so_activation, &r.scso.activation);
    println!("no rows: max |SCSO - SO| = {d:.2e}");
    assert!(d < 1e-8, "{d}");
    statuses_follow_so(&r);
}
