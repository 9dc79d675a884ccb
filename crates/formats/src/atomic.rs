//! Atomic file writes: a failed or interrupted write leaves no file behind.
//!
//! Data go to a temporary file in the target's own directory (so the final
//! rename never crosses file systems) and are renamed over the target only
//! once everything was written and flushed. Make-style pipelines rely on
//! this: a target that exists is complete.

use std::io::{BufWriter, Write};
use std::path::Path;

use super::FormatError;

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
    {
        let mut out = BufWriter::new(tmp.as_file_mut());
        write(&mut out)?;
        out.flush()?;
    }
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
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
    fn successful_write_replaces_target() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        std::fs::write(&target, "old").unwrap();
        write_atomic_str(&target, "new").unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
