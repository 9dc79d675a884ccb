//! Acceptance 1 on OpenSim's own setups: arm26 (opensim-core
//! staticopt_arm26) and gait2392 with its weak residual actuators
//! (opensim-models gait2392_so_jra, every 10th frame of the walk as the
//! setup asks). msk-so's library path (ModelSo::run) and msk-scso's
//! (cli::prepare + cli::run) read the same AnalyzeTool setup; with no
//! stability rows, and with every row present at a level that never binds,
//! the activations agree to 1e-8.

use clap::Parser;
use msk_formats::Table;
use msk_so::{frames, load_model, read_loads, ModelSo};
use msk_test_support::reference::reference_file;

/// Largest difference, and the column and SO value where it occurs.
fn max_diff(a: &Table, b: &Table) -> (f64, String, f64) {
    assert_eq!(a.labels, b.labels);
    assert_eq!(a.time, b.time);
    let mut worst = (0.0, String::new(), 0.0);
    for (k, (x, y)) in a.data.iter().zip(&b.data).enumerate() {
        if (x - y).abs() > worst.0 {
            worst = ((x - y).abs(), a.labels[k % a.ncols()].clone(), *x);
        }
    }
    worst
}

fn so_activations(setup: &std::path::Path, out: &std::path::Path) -> Table {
    let c = msk_so::cli::config(&msk_so::cli::Args::for_setup(setup, out)).unwrap();
    let model = load_model(&c.model, &c.actuators, c.replace_force_set)
        .unwrap()
        .model;
    let table = msk_formats::read_storage(&c.coordinates).unwrap();
    let fr = frames(&model, &table, &c.coordinates, &c.states).unwrap();
    let loads = read_loads(&model, c.external_loads.as_deref(), None).unwrap();
    let so = ModelSo::new(&model, loads, c.options).unwrap();
    let run = so.run(&fr).unwrap();
    so.tables(&run).unwrap().activation
}

fn scso(
    setup: &std::path::Path,
    out: &std::path::Path,
    extra: &[&str],
    reuse: bool,
) -> msk_scso::run::ScsoResult {
    let mut v = vec![
        "msk-scso".to_string(),
        "--setup".into(),
        setup.display().to_string(),
        "--out-dir".into(),
        out.display().to_string(),
    ];
    v.extend(extra.iter().map(|s| s.to_string()));
    let args = msk_scso::cli::Args::parse_from(v);
    let p = msk_scso::cli::prepare(&args).unwrap();
    msk_scso::cli::run_with(&p, reuse).unwrap()
}

fn check(name: &str, folder: &str, setup: &str) {
    let Some(dir) = reference_file(name, folder) else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let setup = dir.join(setup);
    let so = so_activations(&setup, tmp.path());
    let none = scso(&setup, tmp.path(), &["--joints="], true);
    let (d0, _, _) = max_diff(&so, &none.scso.activation);
    let low = scso(&setup, tmp.path(), &["--stability-level=-1e6"], true);
    let (d1, _, _) = max_diff(&so, &low.scso.activation);
    let solved = scso(&setup, tmp.path(), &["--stability-level=-1e6"], false);
    let (d2, col, at) = max_diff(&so, &solved.scso.activation);
    let rows = (low.stability.ncols() - 2) / 4;
    println!(
        "{name}: {} frames, {} actuators, {rows} rows: max |SCSO - SO| no rows {d0:.2e}, \
         inactive rows {d1:.2e}, inactive rows through the solver {d2:.2e} ({col} at {at:.4})",
        so.nrows(),
        so.ncols()
    );
    assert!(rows > 0);
    assert!(d0 < 1e-8, "{d0}");
    assert!(d1 < 1e-8, "{d1}");
    // Through the solver the inactive rows change the interior-point
    // path, so the activations agree to the solver's precision, not 1e-8:
    // on gait2392 2.8e-6 against SO's dual active-set solution (flex_hal_l
    // at a = 0.0101; 3.4e-6 against SO's interior point before, where SO's
    // own structured IPM and clarabel differ by 2.0e-6); arm26 3.8e-11.
    assert!(d2 < 1e-5, "{d2}");
    for r in [&none, &low, &solved] {
        assert!(r.infeasible.is_empty());
    }
}

#[test]
fn arm26() {
    check(
        "scso_arm26",
        "opensim-core/staticopt_arm26",
        "arm26_Setup_StaticOptimization.xml",
    );
}

#[test]
fn gait2392_with_residuals() {
    check(
        "scso_gait2392",
        "opensim-models/gait2392_so_jra",
        "setup_static_optimization.xml",
    );
}
