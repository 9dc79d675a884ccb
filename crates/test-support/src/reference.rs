//! Locating OpenSim's reference data (`../shared/reference`) for tests.
//!
//! Tests that compare against OpenSim call [`reference_dir`] or
//! [`reference_file`]. When the folder is absent they print a loud
//! `SKIPPED` line and return `None`, unless `MSK_REQUIRE_REFERENCE=1`
//! (set by `.ci/run` in CI), in which case a missing folder is a failure.

use std::path::{Path, PathBuf};

/// Environment variable overriding the reference folder.
pub const REFERENCE_ENV: &str = "MSK_REFERENCE_DIR";
/// Environment variable that turns a missing reference folder into a failure.
pub const REQUIRE_ENV: &str = "MSK_REQUIRE_REFERENCE";

/// The reference folder, if present: `$MSK_REFERENCE_DIR`, else
/// `../shared/reference` beside the workspace root.
pub fn locate() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os(REFERENCE_ENV) {
        let dir = PathBuf::from(dir);
        return dir.is_dir().then_some(dir);
    }
    // CARGO_MANIFEST_DIR of this crate is <root>/crates/test-support.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = root.join("../shared/reference");
    dir.is_dir().then(|| dir.canonicalize().unwrap_or(dir))
}

/// The reference folder for test `test_name`, or `None` after printing a
/// SKIPPED notice. Panics when the folder is required (CI) but absent.
pub fn reference_dir(test_name: &str) -> Option<PathBuf> {
    match locate() {
        Some(dir) => Some(dir),
        None => {
            let required = std::env::var(REQUIRE_ENV).is_ok_and(|v| v == "1");
            assert!(
                !required,
                "{test_name}: reference data required ({REQUIRE_ENV}=1) but not found; \
                 set {REFERENCE_ENV} or place it at ../shared/reference"
            );
            eprintln!(
                "SKIPPED {test_name}: reference data not found (set {REFERENCE_ENV} \
                 or place it at ../shared/reference)"
            );
            record_skip(test_name);
            None
        }
    }
}

/// A file inside the reference folder, e.g. `opensim-models/arm26/arm26.osim`.
pub fn reference_file(test_name: &str, relative: &str) -> Option<PathBuf> {
    let path = reference_dir(test_name)?.join(relative);
    assert!(
        path.exists(),
        "{test_name}: reference file missing: {}",
        path.display()
    );
    Some(path)
}

/// File in which skipped reference tests are listed, so that `make test`
/// can print them after cargo's captured output (and CI can fail on them).
pub fn skip_log() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/reference-skipped.txt")
}

fn record_skip(test_name: &str) {
    use std::io::Write as _;
    let path = skip_log();
    if let Ok(mut file) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
    {
        // Best effort: a failure to log must not fail the test itself.
        let _ = writeln!(file, "{test_name}");
    }
}
