//! The `InverseDynamicsTool` setup file, read through the shared setup
//! reader (`msk_formats::setup`: includes, relative paths, `\`
//! separators, `Unassigned`), plus what the ID tool itself does with it:
//! the output file name keeps only its file part and gets `.sto` when it has
//! no extension, and properties OpenSim 4 no longer reads are reported.

use std::path::{Path, PathBuf};

use msk_formats::setup::SetupFile;

use crate::IdError;

/// InverseDynamicsTool settings.
#[derive(Debug, Clone, PartialEq)]
pub struct IdSetup {
    /// Tool name.
    pub name: String,
    /// `model_file`.
    pub model_file: Option<PathBuf>,
    /// `coordinates_file`.
    pub coordinates_file: Option<PathBuf>,
    /// `external_loads_file`.
    pub external_loads_file: Option<PathBuf>,
    /// `results_directory` (default the setup's folder).
    pub results_directory: PathBuf,
    /// `time_range` (default: all).
    pub time_range: Option<[f64; 2]>,
    /// `forces_to_exclude`.
    pub forces_to_exclude: Vec<String>,
    /// `lowpass_cutoff_frequency_for_coordinates`; negative means none (default -1).
    pub lowpass_cutoff_frequency_for_coordinates: f64,
    /// `output_gen_force_file` (folder part stripped, `.sto` appended if
    /// there is no extension; default `inverse_dynamics.sto`).
    pub output_gen_force_file: String,
    /// Notes (legacy properties ignored, reader warnings).
    pub warnings: Vec<String>,
}

impl IdSetup {
    /// Read a setup file.
    pub fn read(path: &Path) -> Result<Self, IdError> {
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
        Ok(Self {
            name: view.name,
            model_file: view.model_file,
            coordinates_file: view.coordinates_file,
            external_loads_file: view.external_loads_file,
            results_directory: view.results_directory,
            time_range: view.time_range,
            forces_to_exclude: view.forces_to_exclude,
            lowpass_cutoff_frequency_for_coordinates: view.lowpass_cutoff_frequency_for_coordinates,
            output_gen_force_file: output,
            warnings,
        })
    }
}
