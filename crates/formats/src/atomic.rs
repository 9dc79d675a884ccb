//! Atomic file writes: a failed or interrupted write leaves no file behind.
//!
//! Data go to a temporary file in the target's own directory (so the final
//! rename never crosses file systems) and are renamed over the target only
//! once everything was written and flushed. Make-style pipelines rely on
//! this: a target that exists is complete.
//!
//! A set of files that belong together (msk-so's activations, forces and
//! diagnostics) is written as a unit with [`FileSet`]: every file goes into a
//! temporary folder inside the target folder, and only when all were
//! written are they renamed into place, so a failed run leaves the earlier
//! set as it was. The set carries a manifest ([`FileSet::manifest`]): the
//! program, the run's inputs and settings, and every file of the set with
//! its size, so that a folder holding files of two runs shows which belong
//! together.
//!
//! A run interrupted by SIGINT, SIGTERM or SIGHUP removes its temporary
//! files and staging folders before it exits (code 130, the shell's code
//! for an interrupted command, whichever the signal): every temporary is registered while it exists,
//! and the first one created installs the handler ([`ctrlc`], which runs it
//! on its own thread, so removing files there is safe).

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, Once};

use super::FormatError;

/// Temporaries that exist now: removed on a termination signal.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static HANDLER: Once = Once::new();

/// Remove every registered temporary (files and staging folders).
fn remove_temporaries() {
    let list = match TEMPORARIES.lock() {
        Ok(l) => l,
        Err(poisoned) => poisoned.into_inner(),
    };
    for p in list.iter() {
        if p.is_dir() {
            let _ = std::fs::remove_dir_all(p);
        } else {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// Register `path` as a temporary; the first call installs the signal
/// handler (a program that installed its own keeps it: then its handler
/// is responsible).
fn register(path: &Path) {
    HANDLER.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            remove_temporaries();
            // The handler cannot tell the signals apart; 130 is the
            // shell's code for an interrupted command. Exiting here is the
            // point: the signal's default action would have killed the
            // process anyway, only without removing the temporaries.
            #[allow(clippy::exit)]
            std::process::exit(130);
        });
    });
    if let Ok(mut l) = TEMPORARIES.lock() {
        l.push(path.to_path_buf());
    }
}

/// The temporary at `path` is gone (renamed into place or removed).
fn unregister(path: &Path) {
    if let Ok(mut l) = TEMPORARIES.lock() {
        if let Some(i) = l.iter().rposition(|p| p == path) {
            l.swap_remove(i);
        }
    }
}

/// Write `path` atomically; `write` receives a buffered writer.
///
/// If `write` fails, the temporary file is removed and `path` is untouched.
pub fn write_atomic<F>(path: &Path, write: F) -> Result<(), FormatError>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    write_atomic_io(path, write).map_err(|source| FormatError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// [`write_atomic`] with the bare I/O error, for writers whose error type
/// is not [`FormatError`] (the `.osim` writer, msk-normalize's tables).
pub fn write_atomic_io<F>(path: &Path, write: F) -> std::io::Result<()>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".msk-").suffix(".tmp");
    // The mode a plain `File::create` gets (0666 less the umask), not the
    // temporary file's private 0600, so outputs stay readable by the group.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(dir)?;
    let tmp_path = tmp.path().to_path_buf();
    register(&tmp_path);
    let result = (|| {
        {
            let mut out = BufWriter::new(tmp.as_file_mut());
            write(&mut out)?;
            out.flush()?;
        }
        tmp.persist(path).map_err(|e| e.error)?;
        Ok(())
    })();
    unregister(&tmp_path);
    result
}

/// Write a whole string atomically.
pub fn write_atomic_str(path: &Path, text: &str) -> Result<(), FormatError> {
    write_atomic_bytes(path, text.as_bytes())
}

/// Write whole bytes atomically: the one entry point of the binaries that
/// render a file in memory (HTML, SVG, CSV, MCAP).
pub fn write_atomic_bytes(path: &Path, bytes: &[u8]) -> Result<(), FormatError> {
    write_atomic(path, |w| w.write_all(bytes))
}

/// Files written together: staged in a temporary folder inside `dir`, then
/// renamed into `dir` by [`FileSet::commit`]. Dropped without a commit, the
/// staged files are removed and `dir` is left as it was.
#[derive(Debug)]
pub struct FileSet {
    dir: std::path::PathBuf,
    staging: tempfile::TempDir,
    names: Vec<std::ffi::OsString>,
    manifest: Option<(String, Vec<(String, String)>)>,
}

impl Drop for FileSet {
    fn drop(&mut self) {
        unregister(self.staging.path());
    }
}

impl FileSet {
    /// A set whose files end up in `dir` (which must exist).
    pub fn new(dir: &Path) -> Result<Self, FormatError> {
        let staging = tempfile::Builder::new()
            .prefix(".msk-set-")
            .tempdir_in(dir)
            .map_err(|source| FormatError::Write {
                path: dir.to_path_buf(),
                source,
            })?;
        register(staging.path());
        Ok(Self {
            dir: dir.to_path_buf(),
            staging,
            names: Vec::new(),
            manifest: None,
        })
    }

    /// Write, at the commit, a manifest `name` into the set: the program
    /// and version, then `entries` (the run's inputs and settings, one
    /// `key<TAB>value` line each), then every file of the set with its size
    /// in bytes. It is renamed into place with the other files, last.
    pub fn manifest(&mut self, name: &str, entries: Vec<(String, String)>) {
        self.manifest = Some((name.to_string(), entries));
    }

    fn write_manifest(&mut self) -> Result<(), FormatError> {
        let Some((name, entries)) = self.manifest.take() else {
            return Ok(());
        };
        let program = std::env::args_os()
            .next()
            .map(PathBuf::from)
            .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .unwrap_or_default();
        let mut text = format!(
            "# The files one run wrote together, its inputs and settings.\nprogram\t{program}\nversion\t{}\n",
            env!("CARGO_PKG_VERSION")
        );
        for (k, v) in &entries {
            text.push_str(&format!("{k}\t{v}\n"));
        }
        for n in &self.names {
            let size = std::fs::metadata(self.staging.path().join(n)).map_or(0, |m| m.len());
            text.push_str(&format!("file\t{}\t{size}\n", n.to_string_lossy()));
        }
        let path = self.stage(&name);
        write_atomic_str(&path, &text)
    }

    /// Where to write the file that becomes `dir/name` at the commit.
    pub fn stage(&mut self, name: &str) -> std::path::PathBuf {
        self.names.push(name.into());
        self.staging.path().join(name)
    }

    /// The final path of `name` in the target folder.
    pub fn target(&self, name: &str) -> std::path::PathBuf {
        self.dir.join(name)
    }

    /// Rename every staged file into the target folder; returns their final
    /// paths in the order they were staged.
    pub fn commit(mut self) -> Result<Vec<std::path::PathBuf>, FormatError> {
        self.write_manifest()?;
        // A target that is a folder would fail its rename after the earlier
        // files were moved: refuse before any rename.
        for name in &self.names {
            let target = self.dir.join(name);
            if target.is_dir() {
                return Err(FormatError::Write {
                    path: target,
                    source: std::io::Error::other("is a folder, not a file"),
                });
            }
        }
        let mut done = Vec::with_capacity(self.names.len());
        for name in &self.names {
            let target = self.dir.join(name);
            std::fs::rename(self.staging.path().join(name), &target).map_err(|source| {
                FormatError::Write {
                    path: target.clone(),
                    source,
                }
            })?;
            done.push(target);
        }
        Ok(done)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.sto");
        let result = write_atomic(&target, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("boom"))
        });
        assert!(result.is_err());
        assert!(!target.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[cfg(unix)]
    #[test]
    fn outputs_get_the_mode_of_a_created_file() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("plain.txt");
        std::fs::File::create(&plain).unwrap();
        let target = dir.path().join("out.txt");
        write_atomic_str(&target, "x").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&target), mode(&plain));
    }

    #[test]
    fn a_failed_set_leaves_the_earlier_set() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.sto"), "old a").unwrap();
        std::fs::write(dir.path().join("b.sto"), "old b").unwrap();
        let mut set = FileSet::new(dir.path()).unwrap();
        write_atomic_str(&set.stage("a.sto"), "new a").unwrap();
        let failed = write_atomic(&set.stage("b.sto"), |_| Err(std::io::Error::other("boom")));
        assert!(failed.is_err());
        drop(set);
        assert_eq!(
            std::fs::read_to_string(dir.path().join("a.sto")).unwrap(),
            "old a"
        );
        assert_eq!(
            std::fs::read_to_string(dir.path().join("b.sto")).unwrap(),
            "old b"
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);

        let mut set = FileSet::new(dir.path()).unwrap();
        write_atomic_str(&set.stage("a.sto"), "new a").unwrap();
        write_atomic_str(&set.stage("b.sto"), "new b").unwrap();
        let paths = set.commit().unwrap();
        assert_eq!(paths, [dir.path().join("a.sto"), dir.path().join("b.sto")]);
        assert_eq!(std::fs::read_to_string(&paths[1]).unwrap(), "new b");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);

        // A target that is a folder fails the commit before any rename.
        std::fs::create_dir(dir.path().join("c.sto")).unwrap();
        let mut set = FileSet::new(dir.path()).unwrap();
        write_atomic_str(&set.stage("a.sto"), "newer a").unwrap();
        write_atomic_str(&set.stage("c.sto"), "c").unwrap();
        assert!(set.commit().is_err());
        assert_eq!(std::fs::read_to_string(&paths[0]).unwrap(), "new a");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
    }

    #[test]
    fn a_set_carries_its_manifest() {
        let dir = tempfile::tempdir().unwrap();
        let mut set = FileSet::new(dir.path()).unwrap();
        write_atomic_str(&set.stage("t_a.sto"), "12345").unwrap();
        write_atomic_str(&set.stage("t_b.sto"), "123").unwrap();
        set.manifest(
            "t_manifest.txt",
            vec![("model_file".into(), "/m.osim".into())],
        );
        let paths = set.commit().unwrap();
        assert_eq!(paths.len(), 3);
        let text = std::fs::read_to_string(dir.path().join("t_manifest.txt")).unwrap();
        let lines: Vec<&str> = text.lines().skip(3).collect();
        assert_eq!(
            lines,
            [
                "model_file\t/m.osim",
                "file\tt_a.sto\t5",
                "file\tt_b.sto\t3"
            ],
            "{text}"
        );
        assert!(
            text.lines().nth(1).unwrap().starts_with("program\t"),
            "{text}"
        );
    }

    #[test]
    fn successful_write_replaces_target() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        std::fs::write(&target, "old").unwrap();
        write_atomic_str(&target, "new").unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
