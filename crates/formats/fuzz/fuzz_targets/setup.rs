//! Tool setup parser and its typed views on arbitrary text. Includes are
//! served by a loader that refuses everything except one fixed file name,
//! so the fuzzer never touches the file system.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use msk_formats::setup::SetupFile;
use msk_formats::FormatError;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut load = |p: &Path| -> Result<String, FormatError> {
        if p.ends_with("self.xml") {
            // Lets the fuzzer reach include substitution (and cycles).
            Ok(text.to_string())
        } else {
            Err(FormatError::Io {
                path: p.to_path_buf(),
                source: std::io::Error::other("no files while fuzzing"),
            })
        }
    };
    if let Ok(s) = SetupFile::parse_with(text, Path::new("dir/setup.xml"), &mut load) {
        let _ = s.tool_class();
        let _ = s.inverse_kinematics();
        let _ = s.inverse_dynamics();
        let _ = s.analyze();
        let _ = s.scale();
    }
});
