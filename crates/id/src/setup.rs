//! The `InverseDynamicsTool` setup file, read through the shared setup
//! reader (`msk_formats::setup`: includes, relative paths, `\`
//! separators, `Unassigned`), plus what the ID tool itself does with it:
//! the output file name keeps only its file part and gets `.sto` when it has
//! no extension, and properties OpenSim 4 no longer reads are reported.

use std::path::Path;

use msk_formats::setup::{IdSetup, SetupFile};

use crate::IdError;

/// Read an `InverseDynamicsTool` setup file as the ID tool uses it: the
/// setup (with `output_gen_force_file` normalized as above) and the notes
/// for the user (reader warnings, legacy properties ignored).
pub fn read(path: &Path) -> Result<(IdSetup, Vec<String>), IdError> {
    let file = SetupFile::read(path)?;
    let view = file.inverse_dynamics()?;
    let output = view.output_gen_force_file.replace('\\', "/");
    let mut output = Path::new(&output)
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "inverse_dynamics.sto".into());
    if Path::new(&output).extension().is_none() {
        output.push_str(".sto");
    }
    let mut warnings = file.warnings.clone();
    for legacy in ["coordinates_in_degrees", "states_file", "speeds_file"] {
        if file.root.child(legacy).is_some() {
            warnings.push(format!(
                "{}: <{legacy}> is ignored (OpenSim 4 decides degrees from the file header)",
                path.display()
            ));
        }
    }
    Ok((
        IdSetup {
            output_gen_force_file: output,
            ..view
        },
        warnings,
    ))
}
