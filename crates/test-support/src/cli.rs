//! What the binaries' exit-code tests share: the project's own fixtures, an
//! output path that cannot be written, and a snapshot of a folder's files to
//! assert that a refused run changed nothing.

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

/// Every file under a folder with its bytes: taken before and after a run
/// that must change nothing (no file written, replaced or removed).
#[derive(Debug, PartialEq, Eq)]
pub struct Snapshot(Vec<(PathBuf, Vec<u8>)>);

impl Snapshot {
    /// The files under `dir` (recursively), sorted by path. Panics on an
    /// unreadable folder (a test set-up failure).
    pub fn of_dir(dir: &Path) -> Self {
        let mut files = Vec::new();
        let mut todo = vec![dir.to_path_buf()];
        while let Some(d) = todo.pop() {
            for e in std::fs::read_dir(&d).expect("read the test folder") {
                let p = e.expect("read a folder entry").path();
                if p.is_dir() {
                    todo.push(p);
                } else {
                    let bytes = std::fs::read(&p).expect("read a test file");
                    files.push((p, bytes));
                }
            }
        }
        files.sort();
        Self(files)
    }

    /// Panic, naming the files, if `dir` no longer holds exactly this.
    pub fn assert_unchanged(&self, dir: &Path) {
        let now = Self::of_dir(dir);
        if &now != self {
            let names = |s: &Self| {
                s.0.iter()
                    .map(|(p, b)| format!("{} ({} bytes)", p.display(), b.len()))
                    .collect::<Vec<_>>()
            };
            panic!(
                "the folder changed\nbefore: {:#?}\nafter: {:#?}",
                names(self),
                names(&now)
            );
        }
    }
}

/// Copy fixture `rel` into `dir` as `name`; returns the copy's path.
pub fn copy_fixture(rel: &str, dir: &Path, name: &str) -> PathBuf {
    let to = dir.join(name);
    std::fs::copy(fixture(rel), &to).expect("copy a fixture");
    to
}

/// Assert that `bin --version` prints `<name> <version>` and that
/// `bin --help` names `name` and says what this binary does (`about`, a
/// phrase of its own description, not its crate's), both exiting 0 on
/// stdout with nothing on stderr.
pub fn assert_help_and_version(bin: &Path, name: &str, about: &str) {
    let run = |arg: &str| {
        let out = std::process::Command::new(bin)
            .arg(arg)
            .output()
            .expect("run the binary");
        assert!(out.status.success(), "{name} {arg}: {:?}", out.status);
        assert!(out.stderr.is_empty(), "{name} {arg} wrote to stderr");
        String::from_utf8(out.stdout).expect("utf-8 output")
    };
    let version = run("--version");
    assert_eq!(
        version.trim(),
        format!("{name} {}", env!("CARGO_PKG_VERSION")),
        "{name} --version"
    );
    let help = run("--help");
    assert!(
        help.contains(name),
        "{name} --help does not name the binary:\n{help}"
    );
    assert!(
        help.contains(about),
        "{name} --help does not say {about:?}:\n{help}"
    );
}
