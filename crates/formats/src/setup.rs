//! Tool setup XML: one reader shared by every stage.
//!
//! [`SetupFile::read`] parses the document, finds the tool element and
//! replaces every element carrying a `file="…"` attribute by the object of
//! the same tag read from that file (relative to the including file), as
//! OpenSim's `Object::updateFromXMLNode` does. Typed views then read the
//! properties of each tool with OpenSim's defaults. Paths are resolved
//! against the setup file's folder (OpenSim changes to it before running),
//! `\` separators are accepted, and empty or `Unassigned` means none.

use std::path::{Path, PathBuf};

use super::FormatError;
use crate::xml::{parse_f64, parse_f64_list, Document, Element, Reading, XmlError};

mod analyze;
mod scale;

pub use analyze::{Analysis, AnalysisKind, AnalyzeSetup};
pub use scale::{
    BodyScale, GenericModelMakerSetup, ManualScale, MarkerPlacerSetup, Measurement,
    ModelScalerSetup, ScaleSetup,
};

/// Tool element names a setup file may have as its root object.
pub const TOOL_CLASSES: &[&str] = &[
    "InverseKinematicsTool",
    "InverseDynamicsTool",
    "AnalyzeTool",
    "ScaleTool",
];

/// Deepest chain of `file=` includes followed (guards against cycles).
const MAX_INCLUDE_DEPTH: usize = 16;

/// A parsed setup file with includes resolved.
#[derive(Debug, Clone)]
pub struct SetupFile {
    /// The setup file.
    pub path: PathBuf,
    /// The tool element (includes already substituted).
    pub root: Element,
    /// `Version` of the enclosing `OpenSimDocument`, if any.
    pub version: Option<u32>,
    /// Warnings collected while reading (and by the typed views).
    pub warnings: Vec<String>,
}

impl SetupFile {
    /// Read a setup file, resolving `file=` includes from disk.
    pub fn read(path: &Path) -> Result<Self, FormatError> {
        let text = read_text(path)?;
        Self::parse_with(&text, path, &mut |p: &Path| read_text(p))
    }

    /// Parse setup text; `load` supplies the text of included files (the
    /// fuzzer passes one that always fails, tests may serve memory).
    pub fn parse_with(
        text: &str,
        path: &Path,
        load: &mut dyn FnMut(&Path) -> Result<String, FormatError>,
    ) -> Result<Self, FormatError> {
        let doc = Document::parse(text, path)?;
        let version = doc.root.attr("Version").and_then(|v| v.trim().parse().ok());
        let tool = if doc.root.tag == "OpenSimDocument" {
            doc.root
                .children
                .first()
                .ok_or_else(|| {
                    crate::xml::element_error(
                        path,
                        &doc.root,
                        "expected a tool element inside <OpenSimDocument>",
                    )
                })?
                .clone()
        } else {
            doc.root
        };
        let mut warnings = Vec::new();
        let mut root = tool;
        if root.tag == "InverseKinemtaticsTool" {
            warnings.push(format!(
                "{}:{}: root element spelt <InverseKinemtaticsTool> (OpenSim 3 spelling); read as InverseKinematicsTool",
                path.display(),
                root.line
            ));
        }
        resolve_includes(&mut root, path, load, 0)?;
        if root.tag.ends_with("Tool") && canonical(&root.tag).is_none() {
            warnings.push(format!("{}: unknown tool <{}>", path.display(), root.tag));
        }
        Ok(Self {
            path: path.to_path_buf(),
            root,
            version,
            warnings,
        })
    }

    /// The tool class (`InverseKinematicsTool`, …), with the OpenSim 3
    /// misspelling `InverseKinemtaticsTool` mapped to the right name.
    pub fn tool_class(&self) -> &str {
        canonical(&self.root.tag).unwrap_or(&self.root.tag)
    }

    /// The `name` attribute of the tool.
    pub fn name(&self) -> &str {
        self.root.name()
    }

    /// Folder the setup's relative paths refer to.
    pub fn dir(&self) -> &Path {
        match self.path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        }
    }

    pub(crate) fn reading(&self) -> Reading<'_> {
        Reading { path: &self.path }
    }

    pub(crate) fn error(&self, element: &Element, message: impl Into<String>) -> FormatError {
        FormatError::Xml(self.reading().error(element, message))
    }

    fn expect(&self, class: &str) -> Result<(), FormatError> {
        if self.tool_class() == class {
            Ok(())
        } else {
            Err(self.error(
                &self.root,
                format!("expected a <{class}> setup, found <{}>", self.root.tag),
            ))
        }
    }

    /// A path property of `el`, resolved; `None` if absent, empty or `Unassigned`.
    pub fn path_of(&self, el: &Element, tag: &str) -> Option<PathBuf> {
        el.child_text(tag).and_then(|t| self.resolve(t))
    }

    /// Resolve a file name written in the setup against [`dir`](Self::dir).
    pub fn resolve(&self, text: &str) -> Option<PathBuf> {
        let t = unassigned(text)?;
        Some(super::external_loads::resolve(&self.path, t))
    }

    /// The results directory (default: the setup's folder).
    pub fn results_directory(&self, el: &Element) -> PathBuf {
        self.path_of(el, "results_directory")
            .unwrap_or_else(|| self.dir().to_path_buf())
    }

    /// Typed view of an InverseKinematicsTool.
    pub fn inverse_kinematics(&self) -> Result<IkSetup, FormatError> {
        self.expect("InverseKinematicsTool")?;
        let e = &self.root;
        let r = self.reading();
        Ok(IkSetup {
            name: e.name().to_string(),
            model_file: self.path_of(e, "model_file"),
            marker_file: self.path_of(e, "marker_file"),
            coordinate_file: self.path_of(e, "coordinate_file"),
            output_motion_file: self.path_of(e, "output_motion_file"),
            results_directory: self.results_directory(e),
            time_range: time_range(&r, e)?,
            accuracy: r.child_f64_or(e, "accuracy", 1e-5)?,
            constraint_weight: r.child_f64_or(e, "constraint_weight", f64::INFINITY)?,
            report_errors: r.child_bool_or(e, "report_errors", true)?,
            report_marker_locations: r.child_bool_or(e, "report_marker_locations", false)?,
            tasks: ik_tasks(&r, e)?,
        })
    }

    /// Typed view of an InverseDynamicsTool.
    pub fn inverse_dynamics(&self) -> Result<IdSetup, FormatError> {
        self.expect("InverseDynamicsTool")?;
        let e = &self.root;
        let r = self.reading();
        Ok(IdSetup {
            name: e.name().to_string(),
            model_file: self.path_of(e, "model_file"),
            coordinates_file: self.path_of(e, "coordinates_file"),
            external_loads_file: self.path_of(e, "external_loads_file"),
            results_directory: self.results_directory(e),
            time_range: time_range(&r, e)?,
            forces_to_exclude: words(e, "forces_to_exclude"),
            lowpass_cutoff_frequency_for_coordinates: r.child_f64_or(
                e,
                "lowpass_cutoff_frequency_for_coordinates",
                -1.0,
            )?,
            output_gen_force_file: e
                .child_text("output_gen_force_file")
                .and_then(unassigned)
                .unwrap_or("inverse_dynamics.sto")
                .to_string(),
            joints_to_report_body_forces: words(e, "joints_to_report_body_forces"),
            output_body_forces_file: e
                .child_text("output_body_forces_file")
                .and_then(unassigned)
                .map(str::to_string),
        })
    }
}

fn canonical(tag: &str) -> Option<&'static str> {
    if tag == "InverseKinemtaticsTool" {
        return Some("InverseKinematicsTool");
    }
    TOOL_CLASSES.iter().copied().find(|c| *c == tag)
}

fn read_text(path: &Path) -> Result<String, FormatError> {
    std::fs::read_to_string(path).map_err(|source| FormatError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Trimmed text, or `None` for empty / `Unassigned`.
pub fn unassigned(text: &str) -> Option<&str> {
    let t = text.trim();
    (!t.is_empty() && t != "Unassigned").then_some(t)
}

/// Whitespace-separated words of a child (empty if absent).
pub fn words(el: &Element, tag: &str) -> Vec<String> {
    el.child_text(tag)
        .map(|t| t.split_whitespace().map(str::to_string).collect())
        .unwrap_or_default()
}

/// `<time_range>t0 t1</time_range>`, also written `[t0 t1]`.
pub fn time_range(r: &Reading<'_>, el: &Element) -> Result<Option<[f64; 2]>, FormatError> {
    let Some(c) = el.child("time_range") else {
        return Ok(None);
    };
    let text = c.text.trim().trim_start_matches('[').trim_end_matches(']');
    if text.trim().is_empty() {
        return Ok(None);
    }
    match parse_f64_list(&text.replace(',', " ")).as_deref() {
        Some(&[a, b]) => Ok(Some([a, b])),
        _ => Err(r
            .error(
                c,
                format!("expected two times \"t0 t1\", found {:?}", c.text),
            )
            .into()),
    }
}

fn resolve_includes(
    el: &mut Element,
    path: &Path,
    load: &mut dyn FnMut(&Path) -> Result<String, FormatError>,
    depth: usize,
) -> Result<(), FormatError> {
    if let Some(file) = el.attr("file").and_then(unassigned) {
        if depth >= MAX_INCLUDE_DEPTH {
            return Err(crate::xml::element_error(
                path,
                el,
                format!(
                    "file={file:?}: includes nested deeper than {MAX_INCLUDE_DEPTH} (a cycle?)"
                ),
            )
            .into());
        }
        let included = super::external_loads::resolve(path, file);
        let text = load(&included).map_err(|e| {
            FormatError::Xml(crate::xml::element_error(
                path,
                el,
                format!("cannot include file={file:?}: {e}"),
            ))
        })?;
        let doc = Document::parse(&text, &included)?;
        let found = doc.root.find(&el.tag).ok_or_else(|| {
            FormatError::Xml(XmlError::Element {
                path: included.clone(),
                line: doc.root.line,
                tag: doc.root.tag.clone(),
                message: format!(
                    "expected a <{}> object (included from {}:{})",
                    el.tag,
                    path.display(),
                    el.line
                ),
            })
        })?;
        let mut object = found.clone();
        resolve_includes(&mut object, &included, load, depth + 1)?;
        // Keep the including element's name if the included object has none.
        if object.attr("name").is_none() {
            if let Some(n) = el.attr("name") {
                object.attributes.push(("name".into(), n.to_string()));
            }
        }
        *el = object;
        return Ok(());
    }
    for child in &mut el.children {
        resolve_includes(child, path, load, depth)?;
    }
    Ok(())
}

/// What an IK task tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IkTaskKind {
    /// `IKMarkerTask`.
    Marker,
    /// `IKCoordinateTask`.
    Coordinate,
}

/// Where an IK coordinate task takes its target (`value_type`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoordinateValueType {
    /// The model's default value (also when `value_type` is absent).
    DefaultValue,
    /// The task's `value`.
    ManualValue,
    /// The coordinate file.
    FromFile,
}

/// One task of an `IKTaskSet`.
#[derive(Debug, Clone, PartialEq)]
pub struct IkTask {
    /// Marker or coordinate.
    pub kind: IkTaskKind,
    /// Marker or coordinate name.
    pub name: String,
    /// `apply` (default true).
    pub apply: bool,
    /// `weight` (default 1).
    pub weight: f64,
    /// Target source (coordinate tasks).
    pub value_type: CoordinateValueType,
    /// `value` (coordinate tasks, manual_value).
    pub value: f64,
}

/// The tasks of the `IKTaskSet` child of `el` (empty if none).
pub fn ik_tasks(r: &Reading<'_>, el: &Element) -> Result<Vec<IkTask>, FormatError> {
    let Some(objects) = el.child("IKTaskSet").and_then(|s| s.child("objects")) else {
        return Ok(Vec::new());
    };
    let mut tasks = Vec::new();
    for t in &objects.children {
        let kind = match t.tag.as_str() {
            "IKMarkerTask" => IkTaskKind::Marker,
            "IKCoordinateTask" => IkTaskKind::Coordinate,
            other => {
                return Err(r
                    .error(
                        t,
                        format!(
                            "unknown IK task <{other}>; expected IKMarkerTask or IKCoordinateTask"
                        ),
                    )
                    .into())
            }
        };
        let value_type = match t.child("value_type") {
            None => CoordinateValueType::DefaultValue,
            Some(v) => match v.text.trim().to_ascii_lowercase().as_str() {
                "" | "default_value" => CoordinateValueType::DefaultValue,
                "manual_value" => CoordinateValueType::ManualValue,
                "from_file" => CoordinateValueType::FromFile,
                other => {
                    return Err(r
                        .error(
                            v,
                            format!(
                            "expected default_value, manual_value or from_file, found {other:?}"
                        ),
                        )
                        .into())
                }
            },
        };
        tasks.push(IkTask {
            kind,
            name: t.name().to_string(),
            apply: r.child_bool_or(t, "apply", true)?,
            weight: r.child_f64_or(t, "weight", 1.0)?,
            value_type,
            value: r.child_f64_or(t, "value", 0.0)?,
        });
    }
    Ok(tasks)
}

/// An optional number child; `None` when absent or empty.
pub fn opt_f64(r: &Reading<'_>, el: &Element, tag: &str) -> Result<Option<f64>, FormatError> {
    match el.child(tag) {
        Some(c) if !c.text.trim().is_empty() => parse_f64(&c.text).map(Some).ok_or_else(|| {
            r.error(c, format!("expected a number, found {:?}", c.text))
                .into()
        }),
        _ => Ok(None),
    }
}

/// InverseKinematicsTool settings.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSetup {
    /// Tool name.
    pub name: String,
    /// Model to track with.
    pub model_file: Option<PathBuf>,
    /// Marker trajectories (`.trc`).
    pub marker_file: Option<PathBuf>,
    /// Coordinate data for `from_file` tasks.
    pub coordinate_file: Option<PathBuf>,
    /// Output motion (`.mot`).
    pub output_motion_file: Option<PathBuf>,
    /// Where error/marker reports go.
    pub results_directory: PathBuf,
    /// Time window.
    pub time_range: Option<[f64; 2]>,
    /// Assembly accuracy (default 1e-5).
    pub accuracy: f64,
    /// Read but ignored by OpenSim (constraints are always hard).
    pub constraint_weight: f64,
    /// Write `<name>_ik_marker_errors.sto` (default true).
    pub report_errors: bool,
    /// Write `<name>_ik_model_marker_locations.sto` (default false).
    pub report_marker_locations: bool,
    /// Marker and coordinate tasks.
    pub tasks: Vec<IkTask>,
}

/// InverseDynamicsTool settings.
#[derive(Debug, Clone, PartialEq)]
pub struct IdSetup {
    /// Tool name.
    pub name: String,
    /// Model.
    pub model_file: Option<PathBuf>,
    /// Coordinates (`.mot`).
    pub coordinates_file: Option<PathBuf>,
    /// ExternalLoads XML.
    pub external_loads_file: Option<PathBuf>,
    /// Output folder.
    pub results_directory: PathBuf,
    /// Time window.
    pub time_range: Option<[f64; 2]>,
    /// Forces, groups or keywords (All, Actuators, Muscles) to leave out.
    pub forces_to_exclude: Vec<String>,
    /// Butterworth cutoff in Hz; negative means no filtering (default -1).
    pub lowpass_cutoff_frequency_for_coordinates: f64,
    /// Output file name inside `results_directory` (default `inverse_dynamics.sto`).
    pub output_gen_force_file: String,
    /// Joints whose reaction body forces are reported.
    pub joints_to_report_body_forces: Vec<String>,
    /// File for those body forces.
    pub output_body_forces_file: Option<String>,
}
