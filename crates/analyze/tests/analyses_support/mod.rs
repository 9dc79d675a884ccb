//! Helpers shared by the analyses tests: the sliders-and-pendulum model,
//! motions written as `.mot` files, AnalyzeTool setups and the binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use msk_formats::storage::{read_storage, write_storage, Precision, Table, WriteOptions};

/// `tests/data/sliders_and_pendulum.osim`.
pub fn model_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sliders_and_pendulum.osim")
}

/// Write a motion of the model's coordinates `x_a`, `x_b`, `theta`
/// (radians) sampled at `times`.
pub fn write_motion(dir: &Path, name: &str, times: &[f64], q: impl Fn(f64) -> [f64; 3]) -> PathBuf {
    let mut table = Table::new("motion", vec!["x_a".into(), "x_b".into(), "theta".into()]);
    for &t in times {
        table.push_row(t, &q(t)).expect("row");
    }
    let path = dir.join(name);
    let exact = WriteOptions {
        precision: Precision::RoundTrip,
    };
    write_storage(&path, &table, &exact).expect("motion written");
    path
}

/// `n` times at 64 Hz from 0 (exact in binary, so that the filter does
/// not resample).
pub fn times_64hz(n: usize) -> Vec<f64> {
    (0..n).map(|i| i as f64 / 64.0).collect()
}

/// An AnalyzeTool setup with these tool properties and AnalysisSet objects.
pub fn write_setup(dir: &Path, name: &str, tool: &str, analyses: &str) -> PathBuf {
    let xml = format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <AnalyzeTool name="{name}">
    {tool}
    <AnalysisSet name="Analyses">
      <objects>
        {analyses}
      </objects>
      <groups />
    </AnalysisSet>
  </AnalyzeTool>
</OpenSimDocument>
"#
    );
    let path = dir.join(format!("{name}_setup.xml"));
    std::fs::write(&path, xml).expect("setup written");
    path
}

/// Run `msk-model` with `args`; panics with its stderr when it fails.
pub fn run_ok(args: &[&std::ffi::OsStr]) -> String {
    let output = Command::cargo_bin("msk-model")
        .expect("binary built")
        .args(args)
        .output()
        .expect("ran");
    let stderr = String::from_utf8_lossy(&output.stderr).to_string();
    assert!(output.status.success(), "msk-model failed: {stderr}");
    stderr
}

/// Read a `.sto` written by a test.
pub fn read(path: &Path) -> Table {
    read_storage(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The names of the files in `dir`, sorted.
///
/// These are OpenSim's outputs: the set's manifest (`<name>_manifest.txt`,
/// msk's own) is left out, after checking that a folder of outputs has one.
pub fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let manifests = names
        .iter()
        .filter(|n| n.ends_with("_manifest.txt"))
        .count();
    if names.iter().any(|n| n.ends_with(".sto")) {
        assert_eq!(
            manifests,
            1,
            "{}: one manifest expected: {names:?}",
            dir.display()
        );
    }
    names.retain(|n| !n.ends_with("_manifest.txt"));
    names
}

/// A column by label.
pub fn column(table: &Table, name: &str) -> Vec<f64> {
    let j = table
        .column_index(name)
        .unwrap_or_else(|| panic!("column {name} missing: {:?}", table.labels));
    table.column(j).collect()
}
