//! The `msk-so` command.
//!
//! Exit codes ([`msk_cli`]): 0 success; 1 computation failure (a frame
//! could not be computed, outputs not writable) or some frames were
//! infeasible and `--allow-infeasible` was not given (the least-violating
//! results are written, with status 1 in the diagnostics file, and the
//! unbalanced coordinates are listed on stderr); 2 bad input (nothing
//! written).

use std::path::PathBuf;
use std::process::ExitCode;

use msk_cli::Exit;

use clap::Parser;
use msk_formats::read_storage;
use msk_formats::setup::{AnalysisKind, SetupFile};

use crate::actuators::{actuators, load_model, ActuatorKind};
use crate::barrier::IPOPT_MU_PER_TOLERANCE;
use crate::error::SoError;
use crate::frame::SolverChoice;
use crate::model_so::{read_loads, ModelSo, SoOptions};
use crate::output::RunSettings;
use crate::structure::structure;
use msk_mechanics::motion::{frames, CoordinateOptions as StateOptions, TargetAcceleration};

/// Static optimization: muscle activations that balance inverse dynamics.
#[derive(Debug, Parser)]
#[command(name = "msk-so", version)]
pub struct Args {
    /// AnalyzeTool setup with a StaticOptimization analysis (other flags
    /// override its settings).
    #[arg(long)]
    pub setup: Option<PathBuf>,
    /// Model file (.osim).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Coordinates (.mot/.sto from IK).
    #[arg(long)]
    pub coordinates: Option<PathBuf>,
    /// ExternalLoads XML.
    #[arg(long)]
    pub external_loads: Option<PathBuf>,
    /// Actuator-set files appended to the model's forces.
    #[arg(long = "actuators", num_args = 1..)]
    pub actuators: Vec<PathBuf>,
    /// Replace the model's forces by the actuator files.
    #[arg(long)]
    pub replace_force_set: bool,
    /// Activation exponent p >= 1 (default 2).
    #[arg(long)]
    pub exponent: Option<f64>,
    /// F_opt = F0 (no force-length-velocity scaling).
    #[arg(long)]
    pub no_physiology: bool,
    /// Time window.
    #[arg(long, num_args = 2, value_names = ["START", "END"])]
    pub time: Option<Vec<f64>>,
    /// Low-pass cutoff for the coordinates (Hz).
    #[arg(long)]
    pub lowpass: Option<f64>,
    /// Record every n-th row (absolute index) plus the first and last.
    #[arg(long)]
    pub step_interval: Option<usize>,
    /// Target accelerations from the coordinate spline's second derivative
    /// instead of OpenSim's re-spline of the speeds.
    #[arg(long)]
    pub direct_accelerations: bool,
    /// Always use clarabel (the same as `--solver clarabel`).
    #[arg(long)]
    pub clarabel: bool,
    /// Solver: `auto` (default: the dual active set for p = 2 where it
    /// applies, the structured interior point for other p = 2 problems,
    /// clarabel otherwise), `dual`, `ipm`, `ipm-dense` or `clarabel`.
    #[arg(long, value_name = "NAME", conflicts_with = "clarabel")]
    pub solver: Option<String>,
    /// Report the central-path point of the log-barrier problem at this
    /// barrier parameter instead of the exact optimum (approximates where
    /// OpenSim's IPOPT stops; p >= 2).
    #[arg(long, value_name = "MU", conflicts_with = "match_ipopt")]
    pub barrier_mu: Option<f64>,
    /// Approximate OpenSim's IPOPT stopping point instead of the exact
    /// optimum: the barrier point at mu = 0.25 x the setup's
    /// optimizer_convergence_criterion (1e-4 without a setup). Against
    /// OpenSim 4.6 on gait2392, gait10dof and arm26 the worst activation
    /// column is 0.8e-3 to 1.1e-3 RMS away (exact optimum 1.6e-3 to
    /// 2.4e-3), the worst force 0.28 to 2.7 N (0.53 to 5.3 N); weakly bound
    /// activations cannot be matched closer (msk_so::barrier).
    #[arg(long)]
    pub match_ipopt: bool,
    /// Output file prefix (default: the setup's name, else the model's).
    #[arg(long)]
    pub prefix: Option<String>,
    /// Write results and exit 0 even when some frames are infeasible.
    #[arg(long)]
    pub allow_infeasible: bool,
    /// Output directory.
    #[arg(long)]
    pub out_dir: PathBuf,
}

/// Everything a run needs, from the setup file and the flags.
#[derive(Debug, Clone)]
pub struct Config {
    /// Model file.
    pub model: PathBuf,
    /// Coordinates file.
    pub coordinates: PathBuf,
    /// External loads.
    pub external_loads: Option<PathBuf>,
    /// Actuator-set files.
    pub actuators: Vec<PathBuf>,
    /// Replace the model's forces.
    pub replace_force_set: bool,
    /// SO settings.
    pub options: SoOptions,
    /// Frame settings.
    pub states: StateOptions,
    /// Output prefix (None: the model's name).
    pub prefix: Option<String>,
    /// Output precision (digits after the point).
    pub precision: usize,
    /// The setup's `optimizer_convergence_criterion` (default 1e-4): the
    /// IPOPT tolerance `--match-ipopt` reproduces.
    pub convergence_criterion: f64,
}

impl Args {
    /// The arguments of `msk-so --setup SETUP --out-dir OUT_DIR` with every
    /// other flag at its default (what a lab running its own setup types).
    pub fn for_setup(setup: &std::path::Path, out_dir: &std::path::Path) -> Self {
        Self {
            setup: Some(setup.to_path_buf()),
            model: None,
            coordinates: None,
            external_loads: None,
            actuators: Vec::new(),
            replace_force_set: false,
            exponent: None,
            no_physiology: false,
            time: None,
            lowpass: None,
            step_interval: None,
            direct_accelerations: false,
            clarabel: false,
            solver: None,
            barrier_mu: None,
            match_ipopt: false,
            prefix: None,
            allow_infeasible: false,
            out_dir: out_dir.to_path_buf(),
        }
    }
}

fn usage(message: String) -> SoError {
    SoError::Problem(message)
}

impl Config {
    /// The settings recorded in the output headers.
    pub fn settings(&self) -> RunSettings {
        RunSettings {
            model_file: self.model.clone(),
            coordinates_file: self.coordinates.clone(),
            lowpass_hz: self.states.lowpass,
            external_loads_file: self.external_loads.clone(),
        }
    }
}

/// Merge the setup file (if any) and the flags.
pub fn config(args: &Args) -> Result<Config, SoError> {
    let mut c = Config {
        model: PathBuf::new(),
        coordinates: PathBuf::new(),
        external_loads: None,
        actuators: Vec::new(),
        replace_force_set: false,
        options: SoOptions::default(),
        states: StateOptions::default(),
        prefix: None,
        precision: 8,
        convergence_criterion: 1e-4,
    };
    let mut model = None;
    let mut coordinates = None;
    if let Some(path) = &args.setup {
        let setup = SetupFile::read(path)?.analyze()?;
        let so = setup
            .analyses
            .iter()
            .find(|a| a.on && matches!(a.kind, AnalysisKind::StaticOptimization { .. }))
            .ok_or_else(|| SoError::Input {
                path: path.clone(),
                message: "no StaticOptimization analysis that is on".into(),
            })?;
        if let AnalysisKind::StaticOptimization {
            activation_exponent,
            use_muscle_physiology,
            optimizer_convergence_criterion,
            ..
        } = so.kind
        {
            c.options.exponent = activation_exponent;
            c.options.physiology = use_muscle_physiology;
            c.convergence_criterion = optimizer_convergence_criterion;
        }
        c.states.step_interval = so.step_interval;
        let start = [setup.initial_time, so.start_time]
            .into_iter()
            .flatten()
            .fold(f64::NEG_INFINITY, f64::max);
        let end = [setup.final_time, so.end_time]
            .into_iter()
            .flatten()
            .fold(f64::INFINITY, f64::min);
        if start.is_finite() || end.is_finite() {
            c.states.time_range = Some([start, end]);
        }
        if setup.lowpass_cutoff_frequency_for_coordinates > 0.0 {
            c.states.lowpass = Some(setup.lowpass_cutoff_frequency_for_coordinates);
        }
        model = setup.model_file.clone();
        coordinates = setup.coordinates_file.clone();
        c.external_loads = setup.external_loads_file.clone();
        c.actuators = setup.force_set_files.clone();
        c.replace_force_set = setup.replace_force_set;
        c.prefix = Some(setup.name.clone());
        c.precision = setup.output_precision;
    }
    if let Some(m) = &args.model {
        model = Some(m.clone());
    }
    if let Some(m) = &args.coordinates {
        coordinates = Some(m.clone());
    }
    c.model = model.ok_or_else(|| usage("no model: give --model or --setup".into()))?;
    c.coordinates =
        coordinates.ok_or_else(|| usage("no coordinates: give --coordinates or --setup".into()))?;
    if args.external_loads.is_some() {
        c.external_loads = args.external_loads.clone();
    }
    c.actuators.extend(args.actuators.iter().cloned());
    c.replace_force_set |= args.replace_force_set;
    if let Some(p) = args.exponent {
        c.options.exponent = p;
    }
    if args.no_physiology {
        c.options.physiology = false;
    }
    if let Some(t) = &args.time {
        c.states.time_range = Some([t[0], t[1]]);
    }
    if let Some(f) = args.lowpass {
        c.states.lowpass = (f > 0.0).then_some(f);
    }
    if let Some(s) = args.step_interval {
        c.states.step_interval = s;
    }
    if args.direct_accelerations {
        c.states.target = TargetAcceleration::Direct;
    }
    if args.clarabel {
        c.options.solver = SolverChoice::Clarabel;
    }
    if let Some(name) = &args.solver {
        c.options.solver = match name.as_str() {
            "auto" => SolverChoice::Auto,
            "dual" => SolverChoice::Dual,
            "ipm" => SolverChoice::Structured,
            "ipm-dense" => SolverChoice::StructuredDense,
            "clarabel" => SolverChoice::Clarabel,
            other => {
                return Err(usage(format!(
                    "--solver {other:?}: expected auto, dual, ipm, ipm-dense or clarabel"
                )))
            }
        };
    }
    if let Some(mu) = args.barrier_mu {
        if !(mu > 0.0 && mu.is_finite()) {
            return Err(usage(format!("--barrier-mu {mu} must be positive")));
        }
        c.options.barrier_mu = Some(mu);
    }
    if args.match_ipopt {
        let tol = c.convergence_criterion;
        if !(tol > 0.0 && tol.is_finite()) {
            return Err(usage(format!(
                "optimizer_convergence_criterion {tol} must be positive for --match-ipopt"
            )));
        }
        c.options.barrier_mu = Some(IPOPT_MU_PER_TOLERANCE * tol);
    }
    if args.prefix.is_some() {
        c.prefix = args.prefix.clone();
    }
    if let Some(p) = &c.prefix {
        let flag = if args.prefix.is_some() {
            "--prefix"
        } else {
            "the setup's name (the output prefix)"
        };
        msk_cli::check_prefix(flag, p)?;
    }
    if c.options.exponent.is_nan() || c.options.exponent < 1.0 {
        return Err(usage(format!(
            "exponent {} must be >= 1",
            c.options.exponent
        )));
    }
    if c.options.barrier_mu.is_some() && c.options.exponent < 2.0 {
        return Err(usage(format!(
            "--match-ipopt and --barrier-mu need an exponent >= 2, not {}",
            c.options.exponent
        )));
    }
    Ok(c)
}

/// Why a run ended unsuccessfully.
#[derive(Debug)]
pub enum Failure {
    /// Bad input: nothing written (exit 2).
    Input(SoError),
    /// A computation failed or an output could not be written (exit 1).
    Computation(SoError),
    /// Infeasible frames; results written (exit 1, [`msk_cli::infeasible`]).
    Infeasible(usize),
}

/// The first and last times of a table (`None` when empty).
fn data_span(t: &msk_formats::Table) -> Option<[f64; 2]> {
    t.time.first().zip(t.time.last()).map(|(&a, &b)| [a, b])
}

/// Run static optimization as configured; returns the files written.
pub fn run(
    c: &Config,
    allow_infeasible: bool,
    out_dir: &std::path::Path,
) -> Result<Vec<PathBuf>, Failure> {
    let loaded = load_model(&c.model, &c.actuators, c.replace_force_set).map_err(Failure::Input)?;
    let model = &loaded.model;
    let prefix = c.prefix.clone().unwrap_or_else(|| model.name.clone());
    check_outputs(c, out_dir, &prefix, &OUTPUT_NAMES).map_err(Failure::Input)?;
    let table = read_storage(&c.coordinates).map_err(|e| Failure::Input(e.into()))?;
    check_coordinates(model, &table.labels, c).map_err(Failure::Input)?;
    let states =
        frames(model, &table, &c.coordinates, &c.states).map_err(|e| Failure::Input(e.into()))?;
    let window = states
        .time
        .first()
        .zip(states.time.last())
        .map(|(&a, &b)| [a, b]);
    let clipped = c
        .states
        .time_range
        .zip(data_span(&table))
        .and_then(|(r, d)| msk_mechanics::motion::window_warning(&c.coordinates, r, d));
    let loads = read_loads(model, c.external_loads.as_deref(), window).map_err(Failure::Input)?;
    let so = ModelSo::new(model, loads, c.options).map_err(Failure::Input)?;
    for w in loaded.warnings.iter().chain(&clipped).chain(&so.warnings) {
        eprintln!("msk-so: warning: {w}");
    }
    let result = so.run(&states).map_err(Failure::Computation)?;
    let mut tables = so.tables(&result).map_err(Failure::Computation)?;
    tables.record_settings(&c.settings());
    std::fs::create_dir_all(out_dir).map_err(|e| {
        Failure::Computation(SoError::Computation(format!(
            "{}: cannot create: {e}",
            out_dir.display()
        )))
    })?;
    let paths = tables
        .write(out_dir, &prefix, c.precision)
        .map_err(Failure::Computation)?;
    let rows: Vec<String> = so
        .structure
        .rows
        .iter()
        .map(|&k| model.coordinates[k].name.clone())
        .collect();
    let mut bad = 0;
    for (t, o) in result.infeasible() {
        bad += 1;
        let worst: Vec<String> = o
            .violation
            .iter()
            .zip(&rows)
            .filter(|(v, _)| v.abs() > 1e-6)
            .map(|(v, n)| format!("{n} by {v:.4}"))
            .collect();
        eprintln!(
            "msk-so: frame at {t}: {:?}: unbalanced {}",
            o.status,
            worst.join(", ")
        );
    }
    if bad > 0 && !allow_infeasible {
        return Err(Failure::Infeasible(bad));
    }
    Ok(paths.to_vec())
}

/// The files msk-so writes, after `<prefix>_`.
pub const OUTPUT_NAMES: [&str; 3] = [
    "StaticOptimization_activation.sto",
    "StaticOptimization_force.sto",
    "StaticOptimization_diagnostics.sto",
];

/// Refuse, before computing, a prefix that leaves `out_dir` or an output
/// `<prefix>_<name>` that is one of the run's inputs (model, coordinates,
/// external loads and their data file, actuator files).
pub fn check_outputs(
    c: &Config,
    out_dir: &std::path::Path,
    prefix: &str,
    names: &[&str],
) -> Result<(), SoError> {
    msk_cli::check_prefix("--prefix", prefix)?;
    let loads_data = c
        .external_loads
        .as_deref()
        .and_then(|p| msk_formats::read_external_loads(p).ok())
        .map(|l| l.datafile);
    let mut inputs = vec![
        ("--model", c.model.as_path()),
        ("--coordinates", c.coordinates.as_path()),
    ];
    inputs.extend(c.external_loads.as_deref().map(|p| ("--external-loads", p)));
    inputs.extend(
        loads_data
            .as_deref()
            .map(|p| ("the external loads' <datafile>", p)),
    );
    inputs.extend(c.actuators.iter().map(|p| ("--actuators", p.as_path())));
    let paths: Vec<PathBuf> = names
        .iter()
        .map(|n| out_dir.join(format!("{prefix}_{n}")))
        .collect();
    let outputs: Vec<(&str, &std::path::Path)> =
        paths.iter().map(|p| ("--out-dir", p.as_path())).collect();
    msk_cli::check_outputs(&inputs, &outputs)?;
    Ok(())
}

/// The motion has a column for every free coordinate a muscle crosses.
fn check_coordinates(
    model: &msk_model::Model,
    labels: &[String],
    c: &Config,
) -> Result<(), SoError> {
    let acts = actuators(model)?;
    let st = structure(model, &acts);
    let mut missing = Vec::new();
    for (a, rows) in acts.iter().zip(&st.actuator_rows) {
        if !matches!(a.kind, ActuatorKind::Muscle(_)) {
            continue;
        }
        for &r in rows {
            let k = st.rows[r];
            let name = &model.coordinates[k].name;
            let value_path = format!("/{name}/value");
            let present = labels.iter().any(|l| l == name || l.ends_with(&value_path));
            if !present && !missing.contains(name) {
                missing.push(name.clone());
            }
        }
    }
    if missing.is_empty() {
        Ok(())
    } else {
        Err(SoError::Input {
            path: c.coordinates.clone(),
            message: format!(
                "no column for coordinate(s) {} that muscles cross",
                missing.join(", ")
            ),
        })
    }
}

/// Entry point of the binary.
pub fn main() -> ExitCode {
    let args = Args::parse();
    let c = match config(&args) {
        Ok(c) => c,
        Err(e) => return msk_cli::fail("msk-so", Exit::BadInput, &e),
    };
    match run(&c, args.allow_infeasible, &args.out_dir) {
        Ok(paths) => {
            for p in paths {
                eprintln!("msk-so: wrote {}", p.display());
            }
            ExitCode::SUCCESS
        }
        Err(Failure::Input(e)) => msk_cli::fail("msk-so", Exit::BadInput, &e),
        Err(Failure::Computation(e)) => msk_cli::fail("msk-so", Exit::Failure, &e),
        Err(Failure::Infeasible(n)) => msk_cli::infeasible("msk-so", n),
    }
}
