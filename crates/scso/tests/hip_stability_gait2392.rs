//! Acceptance 5 (appendix A-SI.2 style): hip stability on gait2392's
//! tutorial walk (opensim-models gait2392_so_jra setup, every 10th frame),
//! x and z at both hips, q = 15, through `msk-scso --setup`. Every SCSO
//! frame meets its rows or is StabilityInfeasible with moments balanced
//! and its deficits written; SO's violations are counted from the
//! stability file; the change in activations is printed.

use assert_cmd::Command;
use msk_formats::{read_storage, Table};
use msk_test_support::reference::reference_file;

fn col(t: &Table, label: &str) -> Vec<f64> {
    let j = t
        .column_index(label)
        .unwrap_or_else(|| panic!("no {label}"));
    t.column(j).collect()
}

#[test]
fn hip_stability_on_the_walk() {
    let Some(dir) = reference_file("scso_hip_gait2392", "opensim-models/gait2392_so_jra") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let setup = dir.join("setup_static_optimization.xml");
    let out = Command::cargo_bin("msk-scso")
        .unwrap()
        .args(["--setup", setup.to_str().unwrap()])
        .args(["--joints", "hip_r,hip_l", "--axes", "x,z", "--q", "15"])
        .args([
            "--allow-infeasible",
            "--out-dir",
            tmp.path().to_str().unwrap(),
        ])
        .assert()
        .success();
    let err = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    let p = |s: &str| tmp.path().join(format!("subject01_{s}.sto"));
    let st = read_storage(&p("SCSO_stability")).unwrap();
    let diag = read_storage(&p("StaticOptimization_diagnostics")).unwrap();
    let scso = read_storage(&p("StaticOptimization_activation")).unwrap();
    let so = read_storage(&p("SO_activation")).unwrap();
    let n = st.nrows();
    let status = col(&st, "status");
    let residual = col(&diag, "residual_relative");
    let rows = ["hip_r_x", "hip_r_z", "hip_l_x", "hip_l_z"];
    let mut so_violating = 0;
    let mut per_row = Vec::new();
    for r in rows {
        let (s, s_so, ew, d) = (
            col(&st, &format!("{r}_SCSO")),
            col(&st, &format!("{r}_SO")),
            col(&st, &format!("{r}_EW")),
            col(&st, &format!("{r}_deficit")),
        );
        // The file holds 8 decimals: tolerances are of that resolution.
        let tol = |f: usize| 1e-7 + 1e-9 * ew[f].abs();
        per_row.push((r, (0..n).filter(|&f| s_so[f] < -tol(f)).count()));
        for f in 0..n {
            match status[f] {
                0.0 => assert!(s[f] >= -tol(f), "{r} frame {f}: S = {}", s[f]),
                1.0 => assert!((d[f] - (-s[f]).max(0.0)).abs() < 2e-7, "{r} frame {f}"),
                x => panic!("frame {f}: status {x}"),
            }
        }
    }
    for f in 0..n {
        let violated = rows.iter().any(|r| {
            let s = col(&st, &format!("{r}_SO"))[f];
            s < -1e-7 - 1e-9 * col(&st, &format!("{r}_EW"))[f].abs()
        });
        so_violating += usize::from(violated);
        assert!(residual[f] < 1e-6, "frame {f}: residual {}", residual[f]);
    }
    let solved = status.iter().filter(|&&s| s == 0.0).count();
    println!("{n} frames: SO violated hip stability in {so_violating}; per row {per_row:?}");
    println!(
        "SCSO met every row in {solved}, stability-infeasible in {}",
        n - solved
    );
    assert!(
        err.contains(&format!("SO violated stability in {so_violating}")),
        "{err}"
    );
    assert!(so_violating > 0);
    let mean = |t: &Table, j: usize| t.column(j).sum::<f64>() / n as f64;
    let mut change: Vec<(String, f64, f64)> = so
        .labels
        .iter()
        .enumerate()
        .filter(|(_, l)| !["FX", "FY", "FZ", "MX", "MY", "MZ"].contains(&l.as_str()))
        .map(|(j, l)| (l.clone(), mean(&so, j), mean(&scso, j)))
        .collect();
    change.sort_by(|a, b| (b.2 - b.1).total_cmp(&(a.2 - a.1)));
    for (m, a0, a1) in change.iter().take(8) {
        println!("mean activation {m}: SO {a0:.4} -> SCSO {a1:.4}");
    }
    let total = |i: usize| -> f64 { change.iter().map(|c| if i == 0 { c.1 } else { c.2 }).sum() };
    println!(
        "sum of mean muscle activations: SO {:.3} -> SCSO {:.3}",
        total(0),
        total(1)
    );
    assert!(total(1) > total(0));
}
