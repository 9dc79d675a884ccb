//! What the binaries' exit-code tests share: the project's own fixtures and
//! an output path that cannot be written.

use std::path::{Path, PathBuf};

/// A file under the workspace's `fixtures/` (models and trials the project
/// generates and commits), e.g. `fixture("models/lifting_75kg.osim")`.
pub fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(rel)
}

/// `dir/blocker/name`, where `blocker` is a plain file: a path no binary
/// can create, for the "unwritable output" exit code. Panics if `dir`
/// itself cannot be written (a test set-up failure).
pub fn unwritable_output(dir: &Path, name: &str) -> PathBuf {
    let blocker = dir.join("blocker");
    std::fs::write(&blocker, "a file, not a folder").expect("write the blocker file");
    blocker.join(name)
}
