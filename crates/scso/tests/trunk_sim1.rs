//! Acceptance 2 and 4 on simulation 1 (symmetric and twisted flexion with
//! 11.3 kg): SO never activates the complete antagonists, SCSO with q = 3
//! does, every SCSO frame meets its rows, and the q above which SO
//! already satisfies every row (SCSO = SO) is reported.

mod common;
use common::{col, sim1};

const ANTAGONISTS: [&str; 4] = ["RA_R", "RA_L", "EO_R", "EO_L"];

#[test]
fn so_leaves_antagonists_off_and_scso_q3_activates_them() {
    let r = sim1(&["--q", "3"]);
    let so = &r.so_activation;
    let scso = &r.scso.activation;
    for m in ANTAGONISTS {
        let a = col(so, m);
        for f in 0..4 {
            assert!(a[f].abs() < 1e-6, "SO {m} at symmetric task {f}: {}", a[f]);
        }
    }
    for f in 0..4 {
        let sum: f64 = ANTAGONISTS.iter().map(|m| col(scso, m)[f]).sum();
        println!(
            "task {f}: SCSO q=3 antagonists RA {:.4} EO {:.4}",
            col(scso, "RA_R")[f],
            col(scso, "EO_R")[f]
        );
        assert!(sum > 1e-3, "SCSO q=3 leaves antagonists off at task {f}");
    }
}

#[test]
fn scso_frames_meet_their_rows_or_say_by_how_much() {
    let r = sim1(&["--q", "3"]);
    let st = &r.stability;
    let status = col(st, "status");
    for (k, l) in st.labels.iter().enumerate() {
        let Some(row) = l.strip_suffix("_SCSO") else {
            continue;
        };
        let s: Vec<f64> = st.column(k).collect();
        let d = col(st, &format!("{row}_deficit"));
        let ew = col(st, &format!("{row}_EW"));
        for f in 0..s.len() {
            if status[f] == 0.0 {
                assert!(
                    s[f] >= -1e-6 * (1.0 + ew[f].abs()),
                    "{row} frame {f}: S = {}",
                    s[f]
                );
                assert!(d[f] < 1e-6 * (1.0 + ew[f].abs()));
            } else {
                assert!(
                    (d[f] - (-s[f]).max(0.0)).abs() < 1e-9,
                    "deficit = -S when short"
                );
            }
        }
    }
    let solved = status.iter().filter(|&&s| s == 0.0).count();
    println!(
        "q=3: {solved} of {} frames feasible; SO violated in {}",
        status.len(),
        r.so_violating_frames
    );
}

/// S_SO is linear in q (SO does not depend on q): S = S0 + q S1, so the
/// threshold of each row is -S0 / S1.
#[test]
fn threshold_q_where_scso_equals_so() {
    let r0 = sim1(&["--q", "0"]);
    let r1 = sim1(&["--q", "1"]);
    let st0 = &r0.stability;
    let mut worst: f64 = 0.0;
    for l in st0.labels.iter().filter(|l| l.ends_with("_SO")) {
        let s0 = col(st0, l);
        let s1 = col(&r1.stability, l);
        for f in 0..s0.len() {
            let slope = s1[f] - s0[f];
            let q = if s0[f] >= 0.0 { 0.0 } else { -s0[f] / slope };
            worst = worst.max(q);
            println!("{l} task {f}: threshold q = {q:.3}");
        }
    }
    println!("threshold q (all rows, all tasks) = {worst:.3}");
    let q = format!("{}", worst * 1.001 + 1e-6);
    let r = sim1(&["--q", &q]);
    assert_eq!(r.so_violating_frames, 0);
    let (a, b) = (&r.so_activation, &r.scso.activation);
    let diff = a
        .data
        .iter()
        .zip(&b.data)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    println!("q = {q}: max |SCSO - SO| = {diff:.2e}");
    assert!(diff < 1e-6);
}
