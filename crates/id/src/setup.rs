//! The `InverseDynamicsTool` setup file (`InverseDynamicsTool.cpp`,
//! `DynamicsTool.cpp` properties), read with OpenSim's defaults. Paths are
//! resolved against the setup file's folder, `\` separators are accepted,
//! and empty or `Unassigned` means none.

use std::path::{Path, PathBuf};

use msk_model::xml::{Document, Element, Reading};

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
    /// Notes (legacy properties ignored).
    pub warnings: Vec<String>,
}

fn assigned(text: &str) -> Option<&str> {
    let t = text.trim();
    (!t.is_empty() && t != "Unassigned").then_some(t)
}

fn resolve(dir: &Path, text: &str) -> PathBuf {
    let t = text.replace('\\', "/");
    let p = Path::new(&t);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        dir.join(p)
    }
}

impl IdSetup {
    /// Read a setup file.
    pub fn read(path: &Path) -> Result<Self, IdError> {
        let doc = Document::read(path).map_err(|e| IdError::Format(Box::new(e.into())))?;
        let r = Reading { path };
        let tool: &Element = if doc.root.tag == "InverseDynamicsTool" {
            &doc.root
        } else {
            doc.root.child("InverseDynamicsTool").ok_or_else(|| IdError::Input {
                path: path.to_path_buf(),
                message: format!(
                    "root element <{}> holds no <InverseDynamicsTool>; expected an InverseDynamicsTool setup",
                    doc.root.tag
                ),
            })?
        };
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let file = |tag: &str| {
            tool.child_text(tag)
                .and_then(assigned)
                .map(|t| resolve(&dir, t))
        };
        let xml_err = |e: msk_model::xml::XmlError| IdError::Format(Box::new(e.into()));
        let time_range = match tool.child("time_range") {
            Some(e) if !e.text.trim().is_empty() => {
                let [a, b] = r.f64_n::<2>(e).map_err(xml_err)?;
                Some([a, b])
            }
            _ => None,
        };
        let lowpass = match tool.child("lowpass_cutoff_frequency_for_coordinates") {
            Some(e) if !e.text.trim().is_empty() => r.f64(e).map_err(xml_err)?,
            _ => -1.0,
        };
        let forces_to_exclude = tool
            .child_text("forces_to_exclude")
            .map(|t| t.split_whitespace().map(str::to_string).collect())
            .unwrap_or_default();
        let output = tool
            .child_text("output_gen_force_file")
            .and_then(assigned)
            .unwrap_or("inverse_dynamics.sto")
            .replace('\\', "/");
        let mut output = Path::new(&output)
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "inverse_dynamics.sto".into());
        if Path::new(&output).extension().is_none() {
            output.push_str(".sto");
        }
        let mut warnings = Vec::new();
        for legacy in ["coordinates_in_degrees", "states_file", "speeds_file"] {
            if tool.child(legacy).is_some() {
                warnings.push(format!(
                    "{}: <{legacy}> is ignored (OpenSim 4 decides degrees from the file header)",
                    path.display()
                ));
            }
        }
        Ok(Self {
            name: tool.name().to_string(),
            model_file: file("model_file"),
            coordinates_file: file("coordinates_file"),
            external_loads_file: file("external_loads_file"),
            results_directory: file("results_directory").unwrap_or(dir),
            time_range,
            forces_to_exclude,
            lowpass_cutoff_frequency_for_coordinates: lowpass,
            output_gen_force_file: output,
            warnings,
        })
    }
}
