//! AnalyzeTool settings and its AnalysisSet.

use std::path::PathBuf;

use super::{opt_f64, words, SetupFile};
use crate::xml::Element;
use crate::FormatError;

/// AnalyzeTool settings.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyzeSetup {
    /// Tool name (prefix of every output file).
    pub name: String,
    /// Model.
    pub model_file: Option<PathBuf>,
    /// Coordinates (`.mot`/`.sto`).
    pub coordinates_file: Option<PathBuf>,
    /// States; takes precedence over the coordinates when given.
    pub states_file: Option<PathBuf>,
    /// Speeds.
    pub speeds_file: Option<PathBuf>,
    /// ExternalLoads XML.
    pub external_loads_file: Option<PathBuf>,
    /// Butterworth cutoff in Hz; negative means none (default -1).
    pub lowpass_cutoff_frequency_for_coordinates: f64,
    /// First time analysed.
    pub initial_time: Option<f64>,
    /// Last time analysed.
    pub final_time: Option<f64>,
    /// Extra force sets (actuators, reserves).
    pub force_set_files: Vec<PathBuf>,
    /// Replace the model's forces by `force_set_files` instead of appending.
    pub replace_force_set: bool,
    /// Output folder.
    pub results_directory: PathBuf,
    /// Decimals of the output files (default 8).
    pub output_precision: usize,
    /// `solve_for_equilibrium_for_auxiliary_states` (default false).
    pub solve_for_equilibrium_for_auxiliary_states: bool,
    /// The analyses, in set order.
    pub analyses: Vec<Analysis>,
}

/// Properties shared by every analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// Class (element tag), e.g. `StaticOptimization`.
    pub class: String,
    /// Name (defaults to the class); outputs are `<tool>_<name>_….sto`.
    pub name: String,
    /// `on` (default true).
    pub on: bool,
    /// `start_time`.
    pub start_time: Option<f64>,
    /// `end_time`.
    pub end_time: Option<f64>,
    /// Record every n-th row of the states (absolute index; default 1).
    pub step_interval: usize,
    /// Report rotations in degrees (default true).
    pub in_degrees: bool,
    /// Class-specific properties.
    pub kind: AnalysisKind,
}

/// Class-specific analysis properties.
#[derive(Debug, Clone, PartialEq)]
pub enum AnalysisKind {
    /// StaticOptimization.
    StaticOptimization {
        /// Include the model's own actuators (default true).
        use_model_force_set: bool,
        /// Exponent p of Σ|a|^p (default 2).
        activation_exponent: f64,
        /// Scale by force-length-velocity (default true).
        use_muscle_physiology: bool,
        /// Default 1e-4.
        optimizer_convergence_criterion: f64,
        /// Default 100.
        optimizer_max_iterations: usize,
    },
    /// MuscleAnalysis.
    MuscleAnalysis {
        /// Muscle names or `all` (default `all`).
        muscle_list: Vec<String>,
        /// Coordinates for moment arms or `all` (default `all`).
        moment_arm_coordinate_list: Vec<String>,
        /// Also compute moments (default true).
        compute_moments: bool,
    },
    /// JointReaction.
    JointReaction {
        /// Actuator forces to apply (SO output), resolved.
        forces_file: Option<PathBuf>,
        /// Joint names or `ALL` (default `ALL`).
        joint_names: Vec<String>,
        /// `child` / `parent`, one entry or one per joint (default `child`).
        apply_on_bodies: Vec<String>,
        /// Frame name or `child` / `parent`, one or one per joint (default `ground`).
        express_in_frame: Vec<String>,
    },
    /// PointKinematics.
    PointKinematics {
        /// Body the point is fixed in.
        body_name: String,
        /// Body results are expressed in (`none` = ground).
        relative_to_body_name: String,
        /// Name used in output columns and files.
        point_name: String,
        /// Point in `body_name` coordinates.
        point: [f64; 3],
    },
    /// BodyKinematics.
    BodyKinematics {
        /// Body names or `all` (default `all`).
        bodies: Vec<String>,
        /// Express results in each body's frame (default false).
        express_results_in_body_local_frame: bool,
    },
    /// Any other analysis (read generically).
    Other,
}

fn words_or(el: &Element, tag: &str, default: &str) -> Vec<String> {
    let w = words(el, tag);
    if w.is_empty() {
        vec![default.to_string()]
    } else {
        w
    }
}

impl SetupFile {
    /// Typed view of an AnalyzeTool.
    pub fn analyze(&self) -> Result<AnalyzeSetup, FormatError> {
        if self.tool_class() != "AnalyzeTool" {
            return Err(self.error(
                &self.root,
                format!("expected an <AnalyzeTool> setup, found <{}>", self.root.tag),
            ));
        }
        let e = &self.root;
        let r = self.reading();
        let mut analyses = Vec::new();
        if let Some(objects) = e.child("AnalysisSet").and_then(|s| s.child("objects")) {
            for a in &objects.children {
                analyses.push(self.analysis(a)?);
            }
        }
        let output_precision = match e.child("output_precision") {
            Some(c) if !c.text.trim().is_empty() => c.text.trim().parse().map_err(|_| {
                self.error(
                    c,
                    format!("expected a number of decimals, found {:?}", c.text),
                )
            })?,
            _ => 8,
        };
        Ok(AnalyzeSetup {
            name: e.name().to_string(),
            model_file: self.path_of(e, "model_file"),
            coordinates_file: self.path_of(e, "coordinates_file"),
            states_file: self.path_of(e, "states_file"),
            speeds_file: self.path_of(e, "speeds_file"),
            external_loads_file: self.path_of(e, "external_loads_file"),
            lowpass_cutoff_frequency_for_coordinates: r.child_f64_or(
                e,
                "lowpass_cutoff_frequency_for_coordinates",
                -1.0,
            )?,
            initial_time: opt_f64(&r, e, "initial_time")?,
            final_time: opt_f64(&r, e, "final_time")?,
            force_set_files: words(e, "force_set_files")
                .iter()
                .filter_map(|w| self.resolve(w))
                .collect(),
            replace_force_set: r.child_bool_or(e, "replace_force_set", false)?,
            results_directory: self.results_directory(e),
            output_precision,
            solve_for_equilibrium_for_auxiliary_states: r.child_bool_or(
                e,
                "solve_for_equilibrium_for_auxiliary_states",
                false,
            )?,
            analyses,
        })
    }

    fn analysis(&self, a: &Element) -> Result<Analysis, FormatError> {
        let r = self.reading();
        let kind = match a.tag.as_str() {
            "StaticOptimization" => AnalysisKind::StaticOptimization {
                use_model_force_set: r.child_bool_or(a, "use_model_force_set", true)?,
                activation_exponent: r.child_f64_or(a, "activation_exponent", 2.0)?,
                use_muscle_physiology: r.child_bool_or(a, "use_muscle_physiology", true)?,
                optimizer_convergence_criterion: r.child_f64_or(
                    a,
                    "optimizer_convergence_criterion",
                    1e-4,
                )?,
                optimizer_max_iterations: count(self, a, "optimizer_max_iterations", 100)?,
            },
            "MuscleAnalysis" => AnalysisKind::MuscleAnalysis {
                muscle_list: words_or(a, "muscle_list", "all"),
                moment_arm_coordinate_list: words_or(a, "moment_arm_coordinate_list", "all"),
                compute_moments: r.child_bool_or(a, "compute_moments", true)?,
            },
            "JointReaction" => AnalysisKind::JointReaction {
                forces_file: self.path_of(a, "forces_file"),
                joint_names: words_or(a, "joint_names", "ALL"),
                apply_on_bodies: words_or(a, "apply_on_bodies", "child"),
                express_in_frame: words_or(a, "express_in_frame", "ground"),
            },
            "PointKinematics" => AnalysisKind::PointKinematics {
                body_name: a.child_text("body_name").unwrap_or("ground").to_string(),
                relative_to_body_name: a
                    .child_text("relative_to_body_name")
                    .unwrap_or("none")
                    .to_string(),
                point_name: a.child_text("point_name").unwrap_or("NONAME").to_string(),
                point: match a.child("point") {
                    Some(p) => r.f64_n::<3>(p)?,
                    None => [0.0; 3],
                },
            },
            "BodyKinematics" => AnalysisKind::BodyKinematics {
                bodies: words_or(a, "bodies", "all"),
                express_results_in_body_local_frame: r.child_bool_or(
                    a,
                    "express_results_in_body_local_frame",
                    false,
                )?,
            },
            _ => AnalysisKind::Other,
        };
        let name = match a.attr("name") {
            Some(n) if !n.is_empty() => n.to_string(),
            _ => a.tag.clone(),
        };
        Ok(Analysis {
            class: a.tag.clone(),
            name,
            on: r.child_bool_or(a, "on", true)?,
            start_time: opt_f64(&r, a, "start_time")?,
            end_time: opt_f64(&r, a, "end_time")?,
            step_interval: count(self, a, "step_interval", 1)?,
            in_degrees: r.child_bool_or(a, "in_degrees", true)?,
            kind,
        })
    }
}

fn count(s: &SetupFile, el: &Element, tag: &str, default: usize) -> Result<usize, FormatError> {
    match el.child(tag) {
        Some(c) if !c.text.trim().is_empty() => c.text.trim().parse().map_err(|_| {
            s.error(
                c,
                format!("expected a non-negative integer, found {:?}", c.text),
            )
        }),
        _ => Ok(default),
    }
}
