//! The ScaleTool run (`ScaleTool::run`): generic model and marker set,
//! ModelScaler (scaling order, measurements, manual scales, target mass),
//! MarkerPlacer, and the planned output files.
//!
//! Everything is computed before anything is written: [`run_setup`]
//! returns the outputs as text, [`ScaleRun::write`] writes them
//! atomically. A run that fails therefore writes nothing.
//!
//! Output paths: the setup's file names are relative to the setup's
//! folder. [`ToolOptions::out_dir`] puts every output in another folder
//! (keeping the names), and each `*_out` option replaces one file.

use std::path::{Path, PathBuf};

use msk_formats::atomic::write_atomic_str;
use msk_formats::setup::{ScaleSetup, SetupFile};
use msk_formats::storage::{read_storage, write_storage_to, Precision, WriteOptions};
use msk_formats::trc::{read_trc, MarkerTable};
use msk_model::model::Model;

use crate::apply::{scale_model, set_total_mass, ScaleReport};
use crate::error::ScaleError;
use crate::markers::{marker_set_xml, read_marker_set, update_marker_set};
use crate::measure::{apply_measurement, find_frame_range, measure, MeasureResult, ModelMeasurer};
use crate::placer::{place_markers, Placement, PlacerOptions};
use crate::scale_set::ScaleSet;

/// Overrides of a setup's outputs and settings.
#[derive(Debug, Clone, Default)]
pub struct ToolOptions {
    /// The final model (after marker placement if it runs, else the scaled model).
    pub out: Option<PathBuf>,
    /// Folder for every output the setup names (file names kept).
    pub out_dir: Option<PathBuf>,
    /// ModelScaler `output_model_file`.
    pub scaled_model_out: Option<PathBuf>,
    /// ModelScaler `output_scale_file`.
    pub scale_set_out: Option<PathBuf>,
    /// MarkerPlacer `output_marker_file`.
    pub marker_file_out: Option<PathBuf>,
    /// MarkerPlacer `output_motion_file`.
    pub motion_out: Option<PathBuf>,
    /// Marker placement settings.
    pub placer: PlacerOptions,
}

/// A file to write and its contents.
#[derive(Debug, Clone)]
pub struct Output {
    /// Target.
    pub path: PathBuf,
    /// What it is (for messages).
    pub what: &'static str,
    /// Text.
    pub text: String,
}

/// The outcome of a ScaleTool run, not yet written.
#[derive(Debug, Clone)]
pub struct ScaleRun {
    /// The final model.
    pub model: Model,
    /// Scale factors applied (all ones when the scaler did not run).
    pub scale_set: ScaleSet,
    /// Measurement results in order.
    pub measurements: Vec<MeasureResult>,
    /// Mass and length-property changes.
    pub scaling: Option<ScaleReport>,
    /// Marker placement, when it ran.
    pub placement: Option<Placement>,
    /// Files to write.
    pub outputs: Vec<Output>,
    /// Non-fatal remarks.
    pub warnings: Vec<String>,
}

impl ScaleRun {
    /// Write every output atomically; returns the paths written.
    pub fn write(&self) -> Result<Vec<PathBuf>, ScaleError> {
        let mut written = Vec::new();
        for o in &self.outputs {
            if let Some(dir) = o.path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|source| msk_formats::FormatError::Write {
                    path: o.path.clone(),
                    source,
                })?;
            }
            write_atomic_str(&o.path, &o.text)?;
            written.push(o.path.clone());
        }
        Ok(written)
    }
}

/// Read a setup file and run it.
pub fn run_setup_file(path: &Path, options: &ToolOptions) -> Result<ScaleRun, ScaleError> {
    let file = SetupFile::read(path)?;
    let setup = file.scale()?;
    let mut run = run_setup(&file, &setup, options)?;
    run.warnings.splice(0..0, file.warnings.iter().cloned());
    let named = [
        ("--setup", Some(path)),
        (
            "the setup's GenericModelMaker <model_file>",
            setup.generic_model_maker.model_file.as_deref(),
        ),
        (
            "the setup's <marker_set_file>",
            setup.generic_model_maker.marker_set_file.as_deref(),
        ),
        (
            "the setup's ModelScaler <marker_file>",
            setup.model_scaler.marker_file.as_deref(),
        ),
        (
            "the setup's MarkerPlacer <marker_file>",
            setup.marker_placer.marker_file.as_deref(),
        ),
        (
            "the setup's <coordinate_file>",
            setup.marker_placer.coordinate_file.as_deref(),
        ),
    ];
    let inputs: Vec<(&str, &Path)> = named
        .iter()
        .filter_map(|&(flag, p)| p.map(|p| (flag, p)))
        .collect();
    let outputs: Vec<(&str, &Path)> = run
        .outputs
        .iter()
        .map(|o| (o.what, o.path.as_path()))
        .collect();
    msk_cli::check_outputs(&inputs, &outputs)?;
    Ok(run)
}

/// Where an output named by the setup goes under the options.
fn redirect(
    file: &SetupFile,
    named: Option<&PathBuf>,
    over: Option<&PathBuf>,
    options: &ToolOptions,
) -> Option<PathBuf> {
    if let Some(p) = over {
        return Some(p.clone());
    }
    let named = named?;
    match &options.out_dir {
        None => Some(named.clone()),
        Some(dir) => {
            let rel = named
                .strip_prefix(file.dir())
                .map(Path::to_path_buf)
                .unwrap_or_else(|_| named.file_name().map(PathBuf::from).unwrap_or_default());
            Some(dir.join(rel))
        }
    }
}

fn read_model(path: &Path) -> Result<(Model, Vec<String>), ScaleError> {
    let loaded = msk_model::osim::read(path).map_err(|e| ScaleError::Model {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    Ok((loaded.model, loaded.warnings))
}

fn read_trial(path: &Path) -> Result<MarkerTable, ScaleError> {
    Ok(read_trc(path)?.to_meters())
}

/// Run a ScaleTool setup (already read) without writing anything.
pub fn run_setup(
    file: &SetupFile,
    setup: &ScaleSetup,
    options: &ToolOptions,
) -> Result<ScaleRun, ScaleError> {
    let mut warnings = Vec::new();
    let model_file = setup
        .generic_model_maker
        .model_file
        .as_ref()
        .ok_or_else(|| {
            ScaleError::input(
                file.path.display().to_string(),
                "GenericModelMaker: model_file is unspecified; expected the generic model (.osim)",
            )
        })?;
    let (mut model, w) = read_model(model_file)?;
    warnings.extend(
        w.into_iter()
            .map(|w| format!("{}: {w}", model_file.display())),
    );
    if let Some(ms) = &setup.generic_model_maker.marker_set_file {
        let markers = read_marker_set(ms, &model)?;
        update_marker_set(&mut model, markers);
    }
    if !setup.name.is_empty() {
        model.name = setup.name.clone();
    }
    if model.length_units.trim() != "meters" && !model.length_units.trim().is_empty() {
        warnings.push(format!(
            "model length units {:?} are taken as metres",
            model.length_units
        ));
    }

    let mut outputs = Vec::new();
    let mut scale_set = ScaleSet::unit(&model);
    let mut measurements = Vec::new();
    let mut scaling = None;
    let ms = &setup.model_scaler;
    let placer_runs = setup.marker_placer.apply;
    let final_override = options.out.as_ref();
    if ms.apply {
        for step in &ms.scaling_order {
            match step.as_str() {
                "measurements" => {
                    let applied: Vec<_> = ms.measurements.iter().filter(|m| m.apply).collect();
                    if applied.is_empty() {
                        continue;
                    }
                    let trc = ms.marker_file.as_ref().ok_or_else(|| {
                        ScaleError::input(
                            "ModelScaler",
                            "marker_file is not set but measurements are used",
                        )
                    })?;
                    let source = trc.display().to_string();
                    let trial = read_trial(trc)?;
                    let range = ms.time_range.ok_or_else(|| {
                        ScaleError::input("ModelScaler", "time_range is unspecified")
                    })?;
                    let frames = find_frame_range(&trial.time, range, &source)?;
                    let measurer = ModelMeasurer::new(&model)?;
                    for m in applied {
                        match measure(&measurer, &trial, frames, m, &source)? {
                            Some(result) => {
                                warnings.extend(apply_measurement(&mut scale_set, m, result.factor));
                                measurements.push(result);
                            }
                            None => warnings.push(format!(
                                "measurement {:?} has no marker pairs; not used",
                                m.name
                            )),
                        }
                    }
                }
                "manualScale" => {
                    for s in ms.scales.iter().filter(|s| s.apply) {
                        if scale_set.set(&s.segment, s.scales.into()) == 0 {
                            warnings.push(format!(
                                "manual scale for {:?}: no such frame in the model; ignored",
                                s.segment
                            ));
                        }
                    }
                }
                other => {
                    return Err(ScaleError::input(
                        "ModelScaler",
                        format!("unrecognized {other:?} in scaling_order (expected 'measurements' or 'manualScale')"),
                    ))
                }
            }
        }
        let report = scale_model(
            &mut model,
            &scale_set,
            ms.preserve_mass_distribution,
            setup.mass,
        )?;
        warnings.extend(report.warnings.iter().cloned());
        scaling = Some(report);
        let scaled_override = if placer_runs { None } else { final_override };
        if let Some(p) = redirect(
            file,
            ms.output_model_file.as_ref(),
            options.scaled_model_out.as_ref().or(scaled_override),
            options,
        ) {
            outputs.push(Output {
                path: p,
                what: "scaled model",
                text: msk_model::osim::to_string(&model),
            });
        }
        if let Some(p) = redirect(
            file,
            ms.output_scale_file.as_ref(),
            options.scale_set_out.as_ref(),
            options,
        ) {
            outputs.push(Output {
                path: p,
                what: "scale set",
                text: scale_set.to_xml(),
            });
        }
    } else {
        warnings.push("ModelScaler apply is false: the model is not scaled".into());
    }

    let mut placement = None;
    if placer_runs {
        let mp = &setup.marker_placer;
        let trc = mp.marker_file.as_ref().ok_or_else(|| {
            ScaleError::input(
                "MarkerPlacer",
                "marker_file is unspecified; expected the static trial (.trc)",
            )
        })?;
        let source = trc.display().to_string();
        let trial = read_trial(trc)?;
        let coords = match &mp.coordinate_file {
            Some(p) => Some(read_storage(p)?),
            None => None,
        };
        let placed = place_markers(
            &mut model,
            mp,
            &trial,
            coords.as_ref(),
            &options.placer,
            &source,
        )?;
        warnings.extend(placed.warnings.iter().cloned());
        if let Some(p) = redirect(file, mp.output_model_file.as_ref(), final_override, options) {
            outputs.push(Output {
                path: p,
                what: "placed model",
                text: msk_model::osim::to_string(&model),
            });
        }
        if let Some(p) = redirect(
            file,
            mp.output_marker_file.as_ref(),
            options.marker_file_out.as_ref(),
            options,
        ) {
            outputs.push(Output {
                path: p,
                what: "marker set",
                text: marker_set_xml(&model),
            });
        }
        if let Some(p) = redirect(
            file,
            mp.output_motion_file.as_ref(),
            options.motion_out.as_ref(),
            options,
        ) {
            let mut buf = Vec::new();
            let exact = WriteOptions {
                precision: Precision::RoundTrip,
            };
            write_storage_to(&mut buf, &placed.motion, &exact).map_err(|source| {
                msk_formats::FormatError::Write {
                    path: p.clone(),
                    source,
                }
            })?;
            outputs.push(Output {
                path: p,
                what: "static pose",
                text: String::from_utf8_lossy(&buf).into_owned(),
            });
        }
        placement = Some(placed);
    }
    // --out with neither stage naming a model file: still write the final model.
    if let Some(p) = final_override {
        if !outputs.iter().any(|o| &o.path == p) {
            outputs.push(Output {
                path: p.clone(),
                what: "final model",
                text: msk_model::osim::to_string(&model),
            });
        }
    }
    Ok(ScaleRun {
        model,
        scale_set,
        measurements,
        scaling,
        placement,
        outputs,
        warnings,
    })
}

/// Mass-only scaling for population studies: every body mass and inertia
/// multiplied by `mass / total` (OpenSim's `Model::scale` with unit
/// factors, `preserve_mass_distribution` and a subject mass), geometry and
/// muscle properties untouched.
pub fn scale_to_mass(model: &mut Model, mass: f64) -> Result<(), ScaleError> {
    if !(mass.is_finite() && mass > 0.0) {
        return Err(ScaleError::input(
            "--mass",
            format!("expected a positive mass in kg, found {mass}"),
        ));
    }
    set_total_mass(model, mass)
}
