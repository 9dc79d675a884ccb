//! OpenSim's RRA setup files read into typed settings: the `RRATool`
//! element (`RRATool.h`/`CMCTool.h` properties with the defaults of
//! `RRATool::setNull` and `AbstractTool::setNull`), the tracking tasks of a
//! `CMC_TaskSet` (`CMC_Joint` with `CMC_Task::setNull`'s defaults: kp 1,
//! kv 0.5, ka 1; `TrackingTask`'s `on` true and weight 1; a task's
//! `<defaults>` object fills what a task leaves out) and the control
//! bounds of a `ControlSet` of `ControlLinear`s (`default_min`,
//! `default_max`, the `min_nodes`/`max_nodes` when present).
//!
//! Paths are resolved against the setup file's folder, as OpenSim changes
//! to it before running (`IO::CwdChanger::changeToParentOf`).

use std::path::{Path, PathBuf};

use msk_formats::setup::{unassigned, words, SetupFile};
use msk_formats::xml::{Document, Element, Reading, XmlError};
use msk_formats::FormatError;

/// RRATool settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RraSetup {
    /// Tool name: the prefix of every output file.
    pub name: String,
    /// Model (.osim).
    pub model_file: Option<PathBuf>,
    /// Replace the model's forces by the force-set files' (else append).
    pub replace_force_set: bool,
    /// Actuator-set files (the residual and coordinate actuators).
    pub force_set_files: Vec<PathBuf>,
    /// Output folder.
    pub results_directory: PathBuf,
    /// Decimals written in the `.sto` outputs (OpenSim's default 8).
    pub output_precision: usize,
    /// Start of the tracking.
    pub initial_time: f64,
    /// End of the tracking.
    pub final_time: f64,
    /// Integrator step cap per run.
    pub maximum_number_of_integrator_steps: usize,
    /// Largest integrator step (s).
    pub maximum_integrator_step_size: f64,
    /// Smallest integrator step (s); a smaller step is a diverging integration.
    pub minimum_integrator_step_size: f64,
    /// Integrator accuracy (Simbody's relative accuracy).
    pub integrator_error_tolerance: f64,
    /// ExternalLoads XML.
    pub external_loads_file: Option<PathBuf>,
    /// Desired kinematics (.mot/.sto).
    pub desired_kinematics_file: Option<PathBuf>,
    /// CMC_TaskSet file.
    pub task_set_file: Option<PathBuf>,
    /// ControlSet with the control bounds.
    pub constraints_file: Option<PathBuf>,
    /// FIR low-pass cutoff of the desired kinematics (Hz); negative: none.
    pub lowpass_cutoff_frequency: f64,
    /// Control interval (s).
    pub cmc_time_window: f64,
    /// Shift `adjusted_com_body`'s mass centre to remove the average residual moments.
    pub adjust_com_to_reduce_residuals: bool,
    /// Body whose mass centre is shifted.
    pub adjusted_com_body: Option<String>,
    /// Adjusted model path (default `adjusted_model.osim` beside the setup).
    pub output_model_file: Option<PathBuf>,
    /// Time window of the mass-centre adjustment (`-1`: the tracking's).
    pub com_adjustment_time: [f64; 2],
    /// Whether the setup asks for the curvature filter (not implemented, warned).
    pub use_curvature_filter: bool,
}

impl RraSetup {
    /// Settings of a run without a setup file (OpenSim's defaults).
    pub fn defaults(name: &str, dir: &Path) -> Self {
        Self {
            name: name.to_string(),
            model_file: None,
            replace_force_set: false,
            force_set_files: Vec::new(),
            results_directory: dir.to_path_buf(),
            output_precision: 8,
            initial_time: 0.0,
            final_time: 1.0,
            maximum_number_of_integrator_steps: 20_000,
            maximum_integrator_step_size: 1.0,
            minimum_integrator_step_size: 1e-8,
            integrator_error_tolerance: 1e-3,
            external_loads_file: None,
            desired_kinematics_file: None,
            task_set_file: None,
            constraints_file: None,
            lowpass_cutoff_frequency: -1.0,
            cmc_time_window: 0.001,
            adjust_com_to_reduce_residuals: false,
            adjusted_com_body: None,
            output_model_file: None,
            com_adjustment_time: [-1.0, -1.0],
            use_curvature_filter: false,
        }
    }
}

/// Read an `RRATool` setup file; returns the settings and warnings.
pub fn read(path: &Path) -> Result<(RraSetup, Vec<String>), FormatError> {
    let file = SetupFile::read(path)?;
    let mut warnings: Vec<String> = file
        .warnings
        .iter()
        .filter(|w| !w.contains("unknown tool <RRATool>"))
        .cloned()
        .collect();
    let e = &file.root;
    let r = Reading { path: &file.path };
    if e.tag != "RRATool" {
        return Err(FormatError::Xml(r.error(
            e,
            format!("expected an <RRATool> setup, found <{}>", e.tag),
        )));
    }
    let f = |tag: &str, default: f64| r.child_f64_or(e, tag, default);
    let b = |tag: &str, default: bool| r.child_bool_or(e, tag, default);
    let mut s = RraSetup::defaults(e.name(), file.dir());
    s.model_file = file.path_of(e, "model_file");
    s.replace_force_set = b("replace_force_set", false)?;
    s.force_set_files = words(e, "force_set_files")
        .iter()
        .filter_map(|w| file.resolve(w))
        .collect();
    s.results_directory = file.results_directory(e);
    s.output_precision = f("output_precision", 8.0)?.clamp(0.0, 30.0) as usize;
    s.initial_time = f("initial_time", 0.0)?;
    s.final_time = f("final_time", 1.0)?;
    s.maximum_number_of_integrator_steps =
        f("maximum_number_of_integrator_steps", 20_000.0)?.max(1.0) as usize;
    s.maximum_integrator_step_size = f("maximum_integrator_step_size", 1.0)?;
    s.minimum_integrator_step_size = f("minimum_integrator_step_size", 1e-8)?;
    s.integrator_error_tolerance = f("integrator_error_tolerance", 1e-3)?;
    s.external_loads_file = file.path_of(e, "external_loads_file");
    s.desired_kinematics_file = file.path_of(e, "desired_kinematics_file");
    s.task_set_file = file.path_of(e, "task_set_file");
    s.constraints_file = file.path_of(e, "constraints_file");
    s.lowpass_cutoff_frequency = f("lowpass_cutoff_frequency", -1.0)?;
    s.cmc_time_window = f("cmc_time_window", 0.001)?;
    s.adjust_com_to_reduce_residuals = b("adjust_com_to_reduce_residuals", false)?;
    s.adjusted_com_body = e
        .child_text("adjusted_com_body")
        .and_then(unassigned)
        .map(str::to_string);
    s.output_model_file = file.path_of(e, "output_model_file");
    s.com_adjustment_time = [
        f("initial_time_for_com_adjustment", -1.0)?,
        f("final_time_for_com_adjustment", -1.0)?,
    ];
    s.use_curvature_filter = b("use_curvature_filter", false)?;
    if file.path_of(e, "desired_points_file").is_some() {
        warnings.push(format!(
            "{}: desired_points_file is not supported; only the desired kinematics are tracked",
            path.display()
        ));
    }
    if b("use_fast_optimization_target", false)? {
        warnings.push(format!(
            "{}: use_fast_optimization_target ignored: OpenSim's RRATool always uses ActuatorForceTarget",
            path.display()
        ));
    }
    if file.path_of(e, "rra_controls_file").is_some() {
        warnings.push(format!(
            "{}: rra_controls_file ignored (OpenSim's RRATool does not implement it)",
            path.display()
        ));
    }
    Ok((s, warnings))
}

/// One tracked coordinate (a `CMC_Joint` with its first component active).
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    /// Task name (the `pErr` column).
    pub name: String,
    /// Tracked coordinate.
    pub coordinate: String,
    /// Weight of its acceleration error.
    pub weight: f64,
    /// Position gain.
    pub kp: f64,
    /// Velocity gain.
    pub kv: f64,
    /// Acceleration gain.
    pub ka: f64,
}

fn first_of(
    r: &Reading<'_>,
    task: &Element,
    defaults: Option<&Element>,
    tag: &str,
    default: f64,
) -> Result<f64, XmlError> {
    let el = task
        .child(tag)
        .or_else(|| defaults.and_then(|d| d.child(tag)));
    match el {
        Some(el) => Ok(r.f64_vec(el)?.first().copied().unwrap_or(default)),
        None => Ok(default),
    }
}

fn flag(
    r: &Reading<'_>,
    task: &Element,
    defaults: Option<&Element>,
    tag: &str,
    default: bool,
) -> Result<bool, XmlError> {
    let el = task
        .child(tag)
        .or_else(|| defaults.and_then(|d| d.child(tag)));
    match el {
        Some(el) => {
            let first = el.text.split_whitespace().next().unwrap_or("");
            if first.is_empty() {
                return Ok(default);
            }
            let mut probe = el.clone();
            probe.text = first.to_string();
            r.bool(&probe)
        }
        None => Ok(default),
    }
}

/// The objects of an `OpenSimDocument`'s set element and its default
/// object of class `class`, if any.
fn set_objects<'d>(
    doc: &'d Document,
    set_tag: &str,
    class: &str,
) -> Result<(&'d Element, Option<&'d Element>), XmlError> {
    let set = if doc.root.tag == set_tag {
        &doc.root
    } else {
        doc.root.child(set_tag).ok_or_else(|| {
            doc.error(
                &doc.root,
                format!("expected an OpenSimDocument holding a <{set_tag}>"),
            )
        })?
    };
    let objects = set
        .child("objects")
        .ok_or_else(|| doc.error(set, format!("<{set_tag}> has no <objects>")))?;
    let defaults = set
        .child("defaults")
        .and_then(|d| d.children.iter().find(|c| c.tag == class));
    Ok((objects, defaults))
}

/// Read a `CMC_TaskSet` file: the `CMC_Joint` tasks that are on and whose
/// first component is active. Other task classes are refused.
pub fn read_tasks(path: &Path) -> Result<Vec<Task>, XmlError> {
    let doc = Document::read(path)?;
    let r = Reading { path };
    let (objects, defaults) = set_objects(&doc, "CMC_TaskSet", "CMC_Joint")?;
    let mut tasks = Vec::new();
    for t in &objects.children {
        if t.tag != "CMC_Joint" {
            return Err(r.error(
                t,
                format!(
                    "task class <{}> is not supported; expected CMC_Joint (coordinate tracking)",
                    t.tag
                ),
            ));
        }
        if !flag(&r, t, defaults, "on", true)? || !flag(&r, t, defaults, "active", false)? {
            continue;
        }
        let coordinate = t
            .child_text("coordinate")
            .and_then(unassigned)
            .ok_or_else(|| r.error(t, "CMC_Joint has no <coordinate>"))?
            .to_string();
        tasks.push(Task {
            name: t.name().to_string(),
            coordinate,
            weight: first_of(&r, t, defaults, "weight", 1.0)?,
            kp: first_of(&r, t, defaults, "kp", 1.0)?,
            kv: first_of(&r, t, defaults, "kv", 0.5)?,
            ka: first_of(&r, t, defaults, "ka", 1.0)?,
        });
    }
    Ok(tasks)
}

/// Bounds of one control over time.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlBounds {
    /// Control name as written (`FX.excitation` or `FX`).
    pub name: String,
    /// Bound when no node applies.
    pub default_min: f64,
    /// Bound when no node applies.
    pub default_max: f64,
    /// `(t, min)` nodes.
    pub min_nodes: Vec<(f64, f64)>,
    /// `(t, max)` nodes.
    pub max_nodes: Vec<(f64, f64)>,
}

fn nodes(r: &Reading<'_>, c: &Element, tag: &str) -> Result<Vec<(f64, f64)>, XmlError> {
    let Some(list) = c.child(tag) else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for n in list
        .children
        .iter()
        .filter(|n| n.tag == "ControlLinearNode")
    {
        let t = r.f64(r.required(n, "t")?)?;
        let v = r.f64(r.required(n, "value")?)?;
        out.push((t, v));
    }
    Ok(out)
}

/// Linear interpolation in `(t, v)` nodes, constant beyond the ends.
fn interpolate(nodes: &[(f64, f64)], t: f64) -> f64 {
    match nodes {
        [] => f64::NAN,
        [(_, v)] => *v,
        _ => {
            let last = nodes.len() - 1;
            if t <= nodes[0].0 {
                return nodes[0].1;
            }
            if t >= nodes[last].0 {
                return nodes[last].1;
            }
            let i = nodes.partition_point(|n| n.0 <= t).max(1) - 1;
            let (t0, v0) = nodes[i];
            let (t1, v1) = nodes[i + 1];
            if t1 > t0 {
                v0 + (v1 - v0) * (t - t0) / (t1 - t0)
            } else {
                v1
            }
        }
    }
}

impl ControlBounds {
    /// `[min, max]` at time `t` (`ControlLinear::getControlValueMin/Max`).
    pub fn at(&self, t: f64) -> [f64; 2] {
        let lo = if self.min_nodes.is_empty() {
            self.default_min
        } else {
            interpolate(&self.min_nodes, t)
        };
        let hi = if self.max_nodes.is_empty() {
            self.default_max
        } else {
            interpolate(&self.max_nodes, t)
        };
        [lo, hi]
    }

    /// The actuator this control belongs to (the name without `.excitation`).
    pub fn actuator(&self) -> &str {
        self.name.strip_suffix(".excitation").unwrap_or(&self.name)
    }
}

/// Read a `ControlSet` of `ControlLinear`s (the constraints file).
pub fn read_control_bounds(path: &Path) -> Result<Vec<ControlBounds>, XmlError> {
    let doc = Document::read(path)?;
    let r = Reading { path };
    let (objects, defaults) = set_objects(&doc, "ControlSet", "ControlLinear")?;
    let mut out = Vec::new();
    for c in objects.children.iter().filter(|c| c.tag == "ControlLinear") {
        let num = |tag: &str, default: f64| -> Result<f64, XmlError> {
            match c.child(tag).or_else(|| defaults.and_then(|d| d.child(tag))) {
                Some(el) => r.f64(el),
                None => Ok(default),
            }
        };
        out.push(ControlBounds {
            name: c.name().to_string(),
            default_min: num("default_min", 0.0)?,
            default_max: num("default_max", 1.0)?,
            min_nodes: nodes(&r, c, "min_nodes")?,
            max_nodes: nodes(&r, c, "max_nodes")?,
        });
    }
    Ok(out)
}
