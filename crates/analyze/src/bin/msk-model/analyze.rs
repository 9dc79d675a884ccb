//! `msk-model analyze` and the inputs every analysis subcommand shares:
//! an AnalyzeTool setup (`--setup`), or the model, motion and output folder
//! as flags (a setup with one analysis is then built from them), the
//! low-pass cutoff, the time window and the step interval. Flags override
//! the setup. The work is `msk_analyze::tool::run`; this module
//! only turns arguments into its inputs and writes its outputs.

use std::path::PathBuf;

use anyhow::anyhow;
use clap::Args;

use msk_analyze::tool::{self, Overrides};
use msk_analyze::{write_outputs, AnalysisError};
use msk_formats::setup::{Analysis, AnalysisKind, AnalyzeSetup};
use msk_formats::SetupFile;
use msk_muscle::path::MomentArmMethod;

use crate::failure::{Failure, InputContext};

/// Inputs shared by `analyze`, `point-kinematics`, `body-kinematics` and
/// `muscle-analysis`.
#[derive(Args, Debug)]
pub struct ToolArgs {
    /// An AnalyzeTool setup; its analyses of this subcommand's class run
    /// with their own properties (`analyze` runs all of them).
    #[arg(long)]
    pub setup: Option<PathBuf>,
    /// The .osim model (default: the setup's model_file).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Coordinates (.mot/.sto; default: the setup's coordinates_file).
    #[arg(long)]
    pub coordinates: Option<PathBuf>,
    /// Output folder, created if missing (default: the setup's
    /// results_directory).
    #[arg(long, alias = "results-dir")]
    pub out_dir: Option<PathBuf>,
    /// Low-pass the coordinates at HZ before splining them (OpenSim's pad,
    /// resample and forward-backward 3rd-order Butterworth; default: the
    /// setup's lowpass_cutoff_frequency_for_coordinates, else none; 0
    /// turns the setup's filter off).
    #[arg(long, value_name = "HZ")]
    pub lowpass: Option<f64>,
    /// From the frame at or before START to the frame at or before END
    /// (default: the setup's initial_time and final_time, else the whole
    /// motion).
    #[arg(long, num_args = 2, value_names = ["START", "END"])]
    pub time: Option<Vec<f64>>,
    /// Record every N-th row of the (filtered) motion, plus the first and
    /// the last (default: each analysis's step_interval, else 1).
    #[arg(long, value_name = "N")]
    pub step_interval: Option<usize>,
}

/// `msk-model analyze`.
#[derive(Args, Debug)]
pub struct AnalyzeArgs {
    #[command(flatten)]
    pub tool: ToolArgs,
    /// An OpenSim states file instead of the coordinates (default: the
    /// setup's states_file).
    #[arg(long)]
    pub states: Option<PathBuf>,
    /// Equilibrate elastic-tendon muscles every frame (also on when the
    /// setup's solve_for_equilibrium_for_auxiliary_states is).
    #[arg(long)]
    pub solve_for_equilibrium: bool,
    /// `unit-tension` (OpenSim's) or `length-derivative` (exactly -dL/dq).
    #[arg(long, default_value = "unit-tension", value_parser = parse_method)]
    pub moment_arm_method: MomentArmMethod,
}

/// Parse `--moment-arm-method`.
pub fn parse_method(s: &str) -> Result<MomentArmMethod, String> {
    MomentArmMethod::parse(s)
        .ok_or_else(|| format!("expected unit-tension or length-derivative, got `{s}`"))
}

fn bad(message: impl Into<String>) -> Failure {
    Failure::Input(anyhow!(message.into()))
}

/// Refuse, before anything is written, an output name that leaves the
/// results folder (a prefix with a path separator) or an output that is one
/// of the run's inputs.
fn check_outputs(
    setup: &AnalyzeSetup,
    overrides: &Overrides,
    dir: &std::path::Path,
    files: &[(String, &msk_formats::Table)],
) -> Result<(), Failure> {
    let input_error = |e: msk_cli::OutputClash| Failure::Input(anyhow::Error::new(e));
    for (name, _) in files {
        msk_cli::check_prefix("the output name (from --prefix or the setup's name)", name)
            .map_err(input_error)?;
    }
    let loads_data = setup
        .external_loads_file
        .as_deref()
        .and_then(|p| msk_formats::read_external_loads(p).ok())
        .map(|l| l.datafile);
    let named = [
        ("--model", overrides.model.as_deref()),
        ("--coordinates", overrides.coordinates.as_deref()),
        ("--states", overrides.states.as_deref()),
        ("the setup's <model_file>", setup.model_file.as_deref()),
        (
            "the setup's <coordinates_file>",
            setup.coordinates_file.as_deref(),
        ),
        ("the setup's <states_file>", setup.states_file.as_deref()),
        ("the setup's <speeds_file>", setup.speeds_file.as_deref()),
        (
            "the setup's <external_loads_file>",
            setup.external_loads_file.as_deref(),
        ),
        ("the external loads' <datafile>", loads_data.as_deref()),
    ];
    let mut inputs: Vec<(&str, &std::path::Path)> = named
        .iter()
        .filter_map(|&(f, p)| p.map(|p| (f, p)))
        .collect();
    inputs.extend(
        setup
            .force_set_files
            .iter()
            .map(|p| ("the setup's <force_set_files>", p.as_path())),
    );
    let paths: Vec<PathBuf> = files.iter().map(|(n, _)| dir.join(n)).collect();
    let outputs: Vec<(&str, &std::path::Path)> =
        paths.iter().map(|p| ("--out-dir", p.as_path())).collect();
    msk_cli::check_outputs(&inputs, &outputs).map_err(input_error)
}

/// Split a comma or space separated list.
pub fn split_list(s: &str) -> Vec<String> {
    s.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|w| !w.is_empty())
        .map(str::to_string)
        .collect()
}

/// Read the setup, if one is given.
pub fn read_setup(args: &ToolArgs) -> Result<Option<AnalyzeSetup>, Failure> {
    let Some(path) = &args.setup else {
        return Ok(None);
    };
    let file = SetupFile::read(path).input("reading the setup")?;
    for w in &file.warnings {
        eprintln!("warning: {w}");
    }
    file.analyze().input("reading the setup").map(Some)
}

/// A setup holding one analysis, from flags: the model and motion as the
/// flags give them, the whole motion unless `--time` narrows it.
pub fn setup_from_flags(
    args: &ToolArgs,
    prefix: String,
    analysis: Analysis,
) -> Result<AnalyzeSetup, Failure> {
    let results_directory = args
        .out_dir
        .clone()
        .ok_or_else(|| bad("no output folder: give --out-dir or --setup"))?;
    Ok(AnalyzeSetup {
        name: prefix,
        model_file: args.model.clone(),
        coordinates_file: args.coordinates.clone(),
        states_file: None,
        speeds_file: None,
        external_loads_file: None,
        lowpass_cutoff_frequency_for_coordinates: -1.0,
        initial_time: Some(f64::NEG_INFINITY),
        final_time: Some(f64::INFINITY),
        force_set_files: Vec::new(),
        replace_force_set: false,
        results_directory,
        output_precision: 8,
        solve_for_equilibrium_for_auxiliary_states: false,
        analyses: vec![analysis],
    })
}

/// An analysis of `class` with OpenSim's default common properties.
pub fn analysis(class: &str, kind: AnalysisKind, in_degrees: bool) -> Analysis {
    Analysis {
        class: class.to_string(),
        name: class.to_string(),
        on: true,
        start_time: None,
        end_time: None,
        step_interval: 1,
        in_degrees,
        kind,
    }
}

/// Run `setup`'s analyses (of class `only`, if given) with the flags'
/// overrides and write their outputs.
pub fn run_tool(
    mut setup: AnalyzeSetup,
    args: &ToolArgs,
    mut overrides: Overrides,
    only: Option<&str>,
) -> Result<(), Failure> {
    if let Some(dir) = &args.out_dir {
        setup.results_directory = dir.clone();
    }
    if let Some(n) = args.step_interval {
        if n == 0 {
            return Err(bad("--step-interval: expected a positive integer, found 0"));
        }
        for a in &mut setup.analyses {
            a.step_interval = n;
        }
    }
    if let Some(fc) = args.lowpass {
        if !fc.is_finite() {
            return Err(bad(format!(
                "--lowpass: expected a frequency in Hz, found {fc}"
            )));
        }
    }
    overrides.model = args.model.clone();
    overrides.coordinates = args.coordinates.clone();
    overrides.lowpass = args.lowpass;
    overrides.time_range = args.time.as_ref().map(|t| [t[0], t[1]]);
    overrides.only = only.map(str::to_string);
    let run = tool::run(&setup, &overrides).map_err(classify)?;
    for w in &run.warnings {
        eprintln!("warning: {w}");
    }
    let files: Vec<(String, &msk_formats::Table)> =
        run.files.iter().map(|(n, t)| (n.clone(), t)).collect();
    check_outputs(&setup, &overrides, &run.results_directory, &files)?;
    let manifest_name = format!("{}_manifest.txt", setup.name);
    let shown = |p: &Option<std::path::PathBuf>| {
        p.as_deref()
            .map(|p| {
                std::path::absolute(p)
                    .unwrap_or_else(|_| p.to_path_buf())
                    .display()
                    .to_string()
            })
            .unwrap_or_default()
    };
    let manifest = vec![
        (
            "model_file".to_string(),
            shown(&overrides.model.clone().or(setup.model_file.clone())),
        ),
        (
            "coordinates_file".to_string(),
            shown(
                &overrides
                    .coordinates
                    .clone()
                    .or(setup.coordinates_file.clone()),
            ),
        ),
        (
            "external_loads_file".to_string(),
            shown(&setup.external_loads_file),
        ),
        (
            "lowpass_hz".to_string(),
            run.cutoff.map_or("-1".into(), |f| f.to_string()),
        ),
        (
            "analyses".to_string(),
            run.analyses
                .iter()
                .map(|(n, c, _)| format!("{n} ({c})"))
                .collect::<Vec<_>>()
                .join(", "),
        ),
    ];
    write_outputs(
        &run.results_directory,
        &files,
        run.precision,
        Some((&manifest_name, manifest)),
    )
    .map_err(classify)?;
    let filter = run.cutoff.map_or_else(
        || "unfiltered".to_string(),
        |fc| format!("low-passed at {fc} Hz"),
    );
    for (name, class, frames) in &run.analyses {
        eprintln!("{name} ({class}): {frames} frames, coordinates {filter}");
    }
    eprintln!(
        "{} files -> {}",
        files.len(),
        run.results_directory.display()
    );
    Ok(())
}

/// Bad input exits 2, a failed computation or write 1.
pub fn classify(e: AnalysisError) -> Failure {
    if e.is_input() {
        Failure::Input(anyhow::Error::new(e))
    } else {
        Failure::compute(anyhow::Error::new(e))
    }
}

/// Run `msk-model analyze`.
pub fn analyze(args: &AnalyzeArgs) -> Result<(), Failure> {
    let setup = read_setup(&args.tool)?.ok_or_else(|| bad("analyze needs --setup"))?;
    let overrides = Overrides {
        states: args.states.clone(),
        solve_for_equilibrium: args.solve_for_equilibrium,
        moment_arm_method: args.moment_arm_method,
        ..Overrides::default()
    };
    run_tool(setup, &args.tool, overrides, None)
}
