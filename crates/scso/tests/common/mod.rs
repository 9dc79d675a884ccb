//! Running the trunk fixture simulations through the library.
#![allow(dead_code)]

use clap::Parser;
use msk_scso::cli::{prepare, run, run_with, Args};
use msk_scso::run::ScsoResult;
use std::path::PathBuf;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn args(extra: &[&str]) -> Args {
    let mut v: Vec<String> = vec!["msk-scso".into(), "--out-dir".into(), "/nonexistent".into()];
    v.extend(extra.iter().map(|s| s.to_string()));
    Args::parse_from(v)
}

pub fn sim1(extra: &[&str]) -> ScsoResult {
    sim1_with(extra, true)
}

/// Simulation 1; `reuse`: take SO's solution when it meets every row.
pub fn sim1_with(extra: &[&str], reuse: bool) -> ScsoResult {
    let r = root();
    let model = r.join("fixtures/models/trunk_2joint_12muscle.osim");
    let coords = r.join("fixtures/scso/sim1_postures.mot");
    let loads = r.join("fixtures/scso/sim1_load.xml");
    let mut a = vec![
        "--model",
        model.to_str().unwrap(),
        "--coordinates",
        coords.to_str().unwrap(),
        "--external-loads",
        loads.to_str().unwrap(),
        "--static",
        "--no-physiology",
    ];
    a.extend_from_slice(extra);
    let args = args(&a);
    let p = prepare(&args).expect("prepare");
    run_with(&p, reuse).expect("run")
}

pub fn sim2(load: &str, extra: &[&str]) -> ScsoResult {
    let r = root();
    let model = r.join("fixtures/scso/trunk_sim2.osim");
    let coords = r.join("fixtures/scso/sim2_upright.mot");
    let loads = r.join(format!("fixtures/scso/{load}.xml"));
    let mut a = vec![
        "--model",
        model.to_str().unwrap(),
        "--coordinates",
        coords.to_str().unwrap(),
        "--external-loads",
        loads.to_str().unwrap(),
        "--static",
        "--no-physiology",
    ];
    a.extend_from_slice(extra);
    let args = args(&a);
    let p = prepare(&args).expect("prepare");
    run(&p).expect("run")
}

/// Column `label` of `table`.
pub fn col(t: &msk_formats::Table, label: &str) -> Vec<f64> {
    let j = t
        .labels
        .iter()
        .position(|l| l == label)
        .unwrap_or_else(|| panic!("no column {label}"));
    t.column(j).collect()
}
