//! `msk-jra`: joint reaction analysis from the command line.
//!
//! ```text
//! msk-jra --model M.osim [--actuators A.xml...] --coordinates Q.mot [--states] --forces F.sto
//!         [--external-loads L.xml] [--joints all|J1,J2] [--on child|parent]
//!         [--in ground|child|parent|BODY|JOINT/FRAME] [--accelerations kinematics|forward-dynamics]
//!         [--lowpass HZ] [--resultant] [--decompose JOINT[:AXIS]]... [--balance B.sto] --out R.sto
//! msk-jra --setup AnalyzeTool.xml [--results-dir DIR | --out R.sto] [flags override the setup]
//! ```
//!
//! With `--setup` the accelerations are OpenSim's (forward dynamics) unless
//! `--accelerations` says otherwise, and the results directory is created.
//! With a forces file, a warning names every coordinate the forces leave
//! unbalanced ([`msk_jra::balance`]) and every setting recorded in its
//! header that differs from this run's ([`msk_jra::upstream`]).
//!
//! Exit codes: 0 success, 2 bad input or usage, 1 computation failure.
//! Nothing is written unless every frame was computed.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, ValueEnum};
use msk_formats::{write_storage, Precision, WriteOptions};
use msk_jra::output::{Decompose, OutputOptions};
use msk_jra::tool::{read_setup, run, JraInputs, KinematicInput};
use msk_jra::{Accelerations, JraError};

#[derive(Debug, Clone, Copy, ValueEnum)]
enum AccelerationSource {
    /// Second derivatives of the coordinate splines.
    Kinematics,
    /// Forward dynamics under the applied forces (OpenSim's choice).
    ForwardDynamics,
}

/// Joint reaction loads as OpenSim's JointReaction analysis reports them.
#[derive(Debug, Parser)]
#[command(name = "msk-jra", version)]
struct Args {
    /// AnalyzeTool setup with a JointReaction analysis (paths relative to it).
    #[arg(long)]
    setup: Option<PathBuf>,
    /// Model (.osim).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Coordinates (.mot/.sto; degrees if the header says so).
    #[arg(long)]
    coordinates: Option<PathBuf>,
    /// The coordinates file is a states file: take the speeds from its `<coordinate>_u` columns.
    #[arg(long)]
    states: bool,
    /// Actuator sets (ForceSet .xml) added to the model, as msk-so's
    /// `--actuators` (after the setup's force_set_files).
    #[arg(long = "actuators", num_args = 1..)]
    actuators: Vec<PathBuf>,
    /// Actuator forces (.sto, one column per actuator), e.g. static optimization's `_force.sto`.
    #[arg(long)]
    forces: Option<PathBuf>,
    /// ExternalLoads XML.
    #[arg(long = "external-loads")]
    external_loads: Option<PathBuf>,
    /// Joints (`all`, or names separated by commas).
    #[arg(long, value_delimiter = ',')]
    joints: Option<Vec<String>>,
    /// Body the reactions act on: child or parent (one, or one per joint).
    #[arg(long, value_delimiter = ',')]
    on: Option<Vec<String>>,
    /// Frame the reactions are expressed in (one, or one per joint).
    #[arg(long = "in", value_delimiter = ',')]
    frames: Option<Vec<String>>,
    /// Where the accelerations come from (default: forward-dynamics with
    /// --setup, as OpenSim's JointReaction; kinematics otherwise).
    #[arg(long, value_enum)]
    accelerations: Option<AccelerationSource>,
    /// Time range.
    #[arg(long, num_args = 2, value_names = ["START", "END"], allow_negative_numbers = true)]
    time: Option<Vec<f64>>,
    /// Low-pass cutoff (Hz) for the coordinates before splining (3rd-order
    /// Butterworth, forward and backward, as msk-id and msk-so); overrides the setup's.
    #[arg(long, value_name = "HZ")]
    lowpass: Option<f64>,
    /// Add the magnitude of every reaction force.
    #[arg(long)]
    resultant: bool,
    /// Add compression (along AXIS of the child body frame, y by default) and shear at JOINT.
    #[arg(long, value_name = "JOINT[:AXIS]")]
    decompose: Vec<String>,
    /// Decimals in the output (default: the setup's output_precision, else 8).
    #[arg(long)]
    precision: Option<usize>,
    /// Output file (.sto).
    #[arg(long)]
    out: Option<PathBuf>,
    /// With --setup: write `<tool>_<analysis>_ReactionLoads.sto` here instead of the setup's results directory.
    #[arg(long = "results-dir")]
    results_dir: Option<PathBuf>,
    /// Also write, per frame, the generalized force the given forces leave
    /// unbalanced on every free coordinate (.sto, `unbalanced_<coordinate>`).
    #[arg(long, value_name = "FILE")]
    balance: Option<PathBuf>,
}

fn usage(message: &str) -> JraError {
    JraError::Usage(message.to_string())
}

fn main_inner(args: Args) -> Result<(), JraError> {
    let setup = args.setup.as_deref().map(read_setup).transpose()?;
    let mut warnings = setup
        .as_ref()
        .map(|s| s.warnings.clone())
        .unwrap_or_default();
    let model_path = args
        .model
        .clone()
        .or_else(|| setup.as_ref().map(|s| s.model_file.clone()))
        .ok_or_else(|| usage("no model: give --model or --setup"))?;
    let mut force_set_files = setup
        .as_ref()
        .map(|s| s.force_set_files.clone())
        .unwrap_or_default();
    force_set_files.extend(args.actuators.iter().cloned());
    let replace = setup.as_ref().is_some_and(|s| s.replace_force_set);
    let loaded = msk_model::osim::read_with_force_sets(&model_path, &force_set_files, replace)?;
    warnings.extend(loaded.warnings.iter().cloned());
    let model = loaded.model;
    let kinematics = match (&args.coordinates, &setup) {
        (Some(c), _) if args.states => KinematicInput::States(c.clone()),
        (Some(c), _) => KinematicInput::Coordinates(c.clone()),
        (None, Some(s)) => s.inputs.kinematics.clone(),
        (None, None) => return Err(usage("no coordinates: give --coordinates or --setup")),
    };
    let base = setup.as_ref().map(|s| s.inputs.clone());
    let pick = |a: &Option<Vec<String>>, f: fn(&JraInputs) -> Vec<String>, d: &str| {
        a.clone()
            .or_else(|| base.as_ref().map(f))
            .unwrap_or_else(|| vec![d.to_string()])
    };
    let time_range = match &args.time {
        Some(t) => Some([t[0], t[1]]),
        None => base.as_ref().and_then(|b| b.time_range),
    };
    let mut output = OutputOptions {
        resultant: args.resultant,
        decompose: Vec::new(),
    };
    for d in &args.decompose {
        output.decompose.push(Decompose::parse(&model, d)?);
    }
    let inputs = JraInputs {
        kinematics,
        forces: args
            .forces
            .clone()
            .or_else(|| base.as_ref().and_then(|b| b.forces.clone())),
        external_loads: args
            .external_loads
            .clone()
            .or_else(|| base.as_ref().and_then(|b| b.external_loads.clone())),
        joints: pick(&args.joints, |b| b.joints.clone(), "all"),
        on: pick(&args.on, |b| b.on.clone(), "child"),
        frames: pick(&args.frames, |b| b.frames.clone(), "ground"),
        accelerations: match (args.accelerations, &base) {
            (Some(AccelerationSource::Kinematics), _) => Accelerations::Kinematics,
            (Some(AccelerationSource::ForwardDynamics), _) => Accelerations::ForwardDynamics,
            (None, Some(b)) => b.accelerations,
            (None, None) => Accelerations::Kinematics,
        },
        time_range,
        lowpass: args
            .lowpass
            .or_else(|| base.as_ref().and_then(|b| b.lowpass)),
        step_interval: base.as_ref().map_or(1, |b| b.step_interval),
        output,
    };
    // OpenSim's AnalyzeTool creates its results directory; so does --setup.
    let (out, results_dir) = match (&args.out, &setup, &args.results_dir) {
        (Some(o), _, _) => (o.clone(), None),
        (None, Some(s), Some(dir)) => (
            dir.join(
                s.output_file
                    .file_name()
                    .ok_or_else(|| usage("setup output has no file name"))?,
            ),
            Some(dir.clone()),
        ),
        (None, Some(s), None) => (
            s.output_file.clone(),
            s.output_file.parent().map(PathBuf::from),
        ),
        (None, None, _) => return Err(usage("no output: give --out")),
    };
    let precision = match (args.precision, &setup) {
        (Some(p), _) => Precision::Fixed(p),
        (None, Some(s)) => s.precision,
        (None, None) => Precision::Fixed(8),
    };
    let kinematics_path = match &inputs.kinematics {
        KinematicInput::Coordinates(p) | KinematicInput::States(p) => p.as_path(),
    };
    let loads_data = inputs
        .external_loads
        .as_deref()
        .and_then(|p| msk_formats::external_loads::read_external_loads(p).ok())
        .map(|l| l.datafile);
    let mut files = vec![
        ("--model", model_path.as_path()),
        ("--coordinates", kinematics_path),
    ];
    files.extend(args.setup.as_deref().map(|p| ("--setup", p)));
    files.extend(force_set_files.iter().map(|p| ("--actuators", p.as_path())));
    files.extend(inputs.forces.as_deref().map(|p| ("--forces", p)));
    files.extend(
        inputs
            .external_loads
            .as_deref()
            .map(|p| ("--external-loads", p)),
    );
    files.extend(
        loads_data
            .as_deref()
            .map(|p| ("the external loads' <datafile>", p)),
    );
    let mut outputs = vec![("--out", out.as_path())];
    outputs.extend(args.balance.as_deref().map(|p| ("--balance", p)));
    msk_cli::check_outputs(&files, &outputs).map_err(|e| JraError::Usage(e.to_string()))?;
    let result = run(&model, &inputs)?;
    if let Some(d) = result
        .upstream
        .as_ref()
        .zip(inputs.forces.as_ref())
        .and_then(|(u, f)| u.model_difference(&model_path).map(|d| (f, d)))
    {
        warnings.push(format!("{}: {}", d.0.display(), d.1));
    }
    warnings.extend(result.warnings);
    for w in &warnings {
        eprintln!("msk-jra: warning: {w}");
    }
    if let Some(worst) = result.balance.as_ref().and_then(|b| b.worst()) {
        let unbalanced = result
            .balance
            .as_ref()
            .map_or(0, |b| b.unbalanced().count());
        eprintln!(
            "msk-jra: balance: {unbalanced} unbalanced coordinates; largest relative imbalance \
             {:?}, {:.3} RMS against {:.3} RMS needed",
            model.coordinates[worst.coordinate].name, worst.unbalanced_rms, worst.required_rms
        );
    }
    if let Some(dir) = results_dir.filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(&dir).map_err(|e| JraError::Output {
            path: dir.clone(),
            message: format!("cannot create the results directory: {e}"),
        })?;
    }
    let options = WriteOptions { precision };
    if let (Some(path), Some(table)) = (&args.balance, &result.balance_table) {
        write_storage(path, table, &options)?;
    } else if args.balance.is_some() {
        return Err(usage(
            "--balance needs a forces file (--forces or the setup's forces_file)",
        ));
    }
    write_storage(&out, &result.table, &options)?;
    eprintln!(
        "msk-jra: {} frames, {} columns -> {}",
        result.table.nrows(),
        result.table.ncols(),
        out.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    match main_inner(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => msk_cli::fail("msk-jra", e.exit(), &e),
    }
}
