//! ScaleTool settings: GenericModelMaker, ModelScaler, MarkerPlacer.

use std::path::PathBuf;

use super::{ik_tasks, time_range, unassigned, words, IkTask, SetupFile};
use crate::xml::Element;
use crate::FormatError;

/// ScaleTool settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleSetup {
    /// Tool (subject) name.
    pub name: String,
    /// Subject mass in kg (-1 = unknown).
    pub mass: f64,
    /// Subject height (-1 = unknown).
    pub height: f64,
    /// Subject age (-1 = unknown).
    pub age: f64,
    /// Free-text notes.
    pub notes: String,
    /// Generic model and marker set.
    pub generic_model_maker: GenericModelMakerSetup,
    /// Scaling settings.
    pub model_scaler: ModelScalerSetup,
    /// Marker placement settings.
    pub marker_placer: MarkerPlacerSetup,
}

/// `GenericModelMaker`.
#[derive(Debug, Clone, PartialEq)]
pub struct GenericModelMakerSetup {
    /// Generic model.
    pub model_file: Option<PathBuf>,
    /// Marker set replacing the model's.
    pub marker_set_file: Option<PathBuf>,
}

/// One `Measurement`: marker pairs whose distance ratio scales bodies.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Measurement name.
    pub name: String,
    /// `apply` (default true).
    pub apply: bool,
    /// Marker pairs.
    pub marker_pairs: Vec<[String; 2]>,
    /// Bodies scaled and along which axes.
    pub body_scales: Vec<BodyScale>,
}

/// `BodyScale`: a body and its scaled axes.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyScale {
    /// Body name.
    pub name: String,
    /// Axes (`X`, `Y`, `Z`).
    pub axes: Vec<String>,
}

/// A manual `Scale` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct ManualScale {
    /// Segment (body) name.
    pub segment: String,
    /// Factors along x, y, z.
    pub scales: [f64; 3],
    /// `apply` (default true).
    pub apply: bool,
}

/// `ModelScaler`.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelScalerSetup {
    /// `apply` (default true).
    pub apply: bool,
    /// `measurements` and/or `manualScale`, in order.
    pub scaling_order: Vec<String>,
    /// Measurements.
    pub measurements: Vec<Measurement>,
    /// Manual scale factors.
    pub scales: Vec<ManualScale>,
    /// Static trial.
    pub marker_file: Option<PathBuf>,
    /// Window averaged.
    pub time_range: Option<[f64; 2]>,
    /// Scale masses keeping their distribution (default false).
    pub preserve_mass_distribution: bool,
    /// Scaled model output.
    pub output_model_file: Option<PathBuf>,
    /// Scale factors output.
    pub output_scale_file: Option<PathBuf>,
}

/// `MarkerPlacer`.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerPlacerSetup {
    /// `apply` (default true).
    pub apply: bool,
    /// IK tasks of the static pose.
    pub tasks: Vec<IkTask>,
    /// Static trial.
    pub marker_file: Option<PathBuf>,
    /// Coordinate data for `from_file` tasks.
    pub coordinate_file: Option<PathBuf>,
    /// Window averaged.
    pub time_range: Option<[f64; 2]>,
    /// Static pose output.
    pub output_motion_file: Option<PathBuf>,
    /// Final model output.
    pub output_model_file: Option<PathBuf>,
    /// Moved markers output.
    pub output_marker_file: Option<PathBuf>,
    /// Limit on marker movement (-1 = none).
    pub max_marker_movement: f64,
}

impl SetupFile {
    /// Typed view of a ScaleTool.
    pub fn scale(&self) -> Result<ScaleSetup, FormatError> {
        if self.tool_class() != "ScaleTool" {
            return Err(self.error(
                &self.root,
                format!("expected a <ScaleTool> setup, found <{}>", self.root.tag),
            ));
        }
        let e = &self.root;
        let r = self.reading();
        let empty = Element::new("");
        let gmm = e.child("GenericModelMaker").unwrap_or(&empty);
        let ms = e.child("ModelScaler").unwrap_or(&empty);
        let mp = e.child("MarkerPlacer").unwrap_or(&empty);
        let objects = |parent: &'_ Element, set: &str| -> Vec<Element> {
            parent
                .child(set)
                .and_then(|s| s.child("objects"))
                .map(|o| o.children.clone())
                .unwrap_or_default()
        };
        let mut measurements = Vec::new();
        for m in objects(ms, "MeasurementSet") {
            let mut marker_pairs = Vec::new();
            for p in objects(&m, "MarkerPairSet") {
                let w = words(&p, "markers");
                match <[String; 2]>::try_from(w) {
                    Ok(pair) => marker_pairs.push(pair),
                    Err(w) => {
                        return Err(self.error(
                            &p,
                            format!("expected two marker names in <markers>, found {w:?}"),
                        ))
                    }
                }
            }
            let body_scales = objects(&m, "BodyScaleSet")
                .iter()
                .map(|b| BodyScale {
                    name: b.name().to_string(),
                    axes: words(b, "axes"),
                })
                .collect();
            measurements.push(Measurement {
                name: m.name().to_string(),
                apply: r.child_bool_or(&m, "apply", true)?,
                marker_pairs,
                body_scales,
            });
        }
        let mut scales = Vec::new();
        for s in objects(ms, "ScaleSet") {
            let factors = s
                .child("scales")
                .ok_or_else(|| self.error(&s, "missing <scales>; expected three factors"))?;
            scales.push(ManualScale {
                segment: s.child_text("segment").unwrap_or("").to_string(),
                scales: r.f64_n::<3>(factors)?,
                apply: r.child_bool_or(&s, "apply", true)?,
            });
        }
        Ok(ScaleSetup {
            name: e.name().to_string(),
            mass: r.child_f64_or(e, "mass", -1.0)?,
            height: r.child_f64_or(e, "height", -1.0)?,
            age: r.child_f64_or(e, "age", -1.0)?,
            notes: e
                .child_text("notes")
                .and_then(unassigned)
                .unwrap_or("")
                .to_string(),
            generic_model_maker: GenericModelMakerSetup {
                model_file: self.path_of(gmm, "model_file"),
                marker_set_file: self.path_of(gmm, "marker_set_file"),
            },
            model_scaler: ModelScalerSetup {
                apply: r.child_bool_or(ms, "apply", true)?,
                scaling_order: words(ms, "scaling_order"),
                measurements,
                scales,
                marker_file: self.path_of(ms, "marker_file"),
                time_range: time_range(&r, ms)?,
                preserve_mass_distribution: r.child_bool_or(
                    ms,
                    "preserve_mass_distribution",
                    false,
                )?,
                output_model_file: self.path_of(ms, "output_model_file"),
                output_scale_file: self.path_of(ms, "output_scale_file"),
            },
            marker_placer: MarkerPlacerSetup {
                apply: r.child_bool_or(mp, "apply", true)?,
                tasks: ik_tasks(&r, mp)?,
                marker_file: self.path_of(mp, "marker_file"),
                coordinate_file: self.path_of(mp, "coordinate_file"),
                time_range: time_range(&r, mp)?,
                output_motion_file: self.path_of(mp, "output_motion_file"),
                output_model_file: self.path_of(mp, "output_model_file"),
                output_marker_file: self.path_of(mp, "output_marker_file"),
                max_marker_movement: r.child_f64_or(mp, "max_marker_movement", -1.0)?,
            },
        })
    }
}
