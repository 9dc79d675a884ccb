//! `msk-id`: inverse dynamics from the command line, like OpenSim's
//! `opensim-cmd run-tool InverseDynamicsTool.xml`.
//!
//! ```text
//! msk-id --model M.osim --coordinates Q.mot [--external-loads L.xml]
//!        [--lowpass HZ] [--time START END] [--exclude Muscles] --out ID.sto
//!        [--residuals R.sto]
//! msk-id --setup Setup_InverseDynamics.xml [flags override the setup]
//! ```
//!
//! Exit codes: 0 success, 2 bad input or usage, 1 computation failure.
//! Nothing is written unless every result was computed.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use msk_formats::{read_storage, write_storage, WriteOptions};
use msk_id::tool::{run, IdOptions};
use msk_id::IdError;
use msk_mechanics::loads::LoadSet;

/// Inverse dynamics as OpenSim's InverseDynamicsTool computes it.
#[derive(Debug, Parser)]
#[command(name = "msk-id", version)]
struct Args {
    /// InverseDynamicsTool setup file (its paths are relative to it).
    #[arg(long)]
    setup: Option<PathBuf>,
    /// Model (.osim).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Coordinates (.mot/.sto; degrees if the header says so).
    #[arg(long)]
    coordinates: Option<PathBuf>,
    /// ExternalLoads XML.
    #[arg(long = "external-loads")]
    external_loads: Option<PathBuf>,
    /// Low-pass cutoff for the coordinates (Hz); negative: no filtering.
    #[arg(long, allow_negative_numbers = true)]
    lowpass: Option<f64>,
    /// No filtering, whatever the setup says.
    #[arg(long, conflicts_with = "lowpass")]
    no_filter: bool,
    /// Time range.
    #[arg(long, num_args = 2, value_names = ["START", "END"], allow_negative_numbers = true)]
    time: Option<Vec<f64>>,
    /// Forces to exclude (All, Actuators, Muscles or force names); replaces the setup's list.
    #[arg(long, num_args = 1..)]
    exclude: Option<Vec<String>>,
    /// Output generalized forces (.sto).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write the free base's residuals (and ground-frame residuals at the mass centre).
    #[arg(long)]
    residuals: Option<PathBuf>,
    /// Use default values for coordinates missing from the file (OpenSim does), instead of failing.
    #[arg(long)]
    allow_missing_coordinates: bool,
}

fn usage(message: &str) -> IdError {
    IdError::Usage(message.to_string())
}

fn main_inner(args: Args) -> Result<(), IdError> {
    let (setup, mut warnings) = match args.setup.as_deref().map(msk_id::setup::read) {
        Some(read) => {
            let (setup, warnings) = read?;
            (Some(setup), warnings)
        }
        None => (None, Vec::new()),
    };
    let model_path = args
        .model
        .clone()
        .or_else(|| setup.as_ref().and_then(|s| s.model_file.clone()))
        .ok_or_else(|| usage("no model: give --model or a setup with <model_file>"))?;
    let coordinates_path = args
        .coordinates
        .clone()
        .or_else(|| setup.as_ref().and_then(|s| s.coordinates_file.clone()))
        .ok_or_else(|| {
            usage("no coordinates: give --coordinates or a setup with <coordinates_file>")
        })?;
    let loads_path = args
        .external_loads
        .clone()
        .or_else(|| setup.as_ref().and_then(|s| s.external_loads_file.clone()));
    let out = args
        .out
        .clone()
        .or_else(|| {
            setup
                .as_ref()
                .map(|s| s.results_directory.join(&s.output_gen_force_file))
        })
        .ok_or_else(|| usage("no output: give --out or a setup"))?;
    let lowpass = if args.no_filter {
        None
    } else {
        args.lowpass
            .or_else(|| {
                setup
                    .as_ref()
                    .map(|s| s.lowpass_cutoff_frequency_for_coordinates)
            })
            .filter(|&f| f >= 0.0)
    };
    let time_range = match &args.time {
        Some(t) => Some([t[0], t[1]]),
        None => setup.as_ref().and_then(|s| s.time_range),
    };
    let exclude = args
        .exclude
        .clone()
        .or_else(|| setup.as_ref().map(|s| s.forces_to_exclude.clone()))
        .unwrap_or_default();

    let loads_data = loads_path
        .as_deref()
        .and_then(|p| msk_formats::external_loads::read_external_loads(p).ok())
        .map(|l| l.datafile);
    let mut inputs = vec![
        ("--model", model_path.as_path()),
        ("--coordinates", coordinates_path.as_path()),
    ];
    inputs.extend(args.setup.as_deref().map(|p| ("--setup", p)));
    inputs.extend(loads_path.as_deref().map(|p| ("--external-loads", p)));
    inputs.extend(
        loads_data
            .as_deref()
            .map(|p| ("the external loads' <datafile>", p)),
    );
    let mut outputs = vec![("--out", out.as_path())];
    outputs.extend(args.residuals.as_deref().map(|p| ("--residuals", p)));
    msk_cli::check_outputs(&inputs, &outputs).map_err(|e| IdError::Usage(e.to_string()))?;

    let loaded = msk_model::osim::read(&model_path)?;
    warnings.extend(loaded.warnings.iter().cloned());
    let model = loaded.model;
    let table = read_storage(&coordinates_path)?;
    // Only the load rows the frames (rows of the coordinates file inside
    // the time range) need are splined.
    let span = table
        .time
        .first()
        .zip(table.time.last())
        .map(|(&a, &b)| [a, b]);
    let window = match (time_range, span) {
        (Some([a, b]), Some([lo, hi])) => Some([a.max(lo), b.min(hi)]),
        (_, s) => s,
    };
    let loads = loads_path
        .as_deref()
        .map(|p| match window {
            Some(w) => LoadSet::read_for_window(&model, p, w),
            None => LoadSet::read(&model, p),
        })
        .transpose()?;
    let options = IdOptions {
        lowpass,
        time_range,
        exclude,
        allow_missing_coordinates: args.allow_missing_coordinates,
    };
    let result = run(&model, &table, &coordinates_path, loads, &options)?;
    warnings.extend(result.warnings.iter().cloned());
    let residuals = match (&args.residuals, &result.residuals) {
        (Some(_), None) => {
            return Err(IdError::Input {
                path: model_path,
                message: "--residuals: the model has no free base (a joint to ground with 3 rotations and 3 translations)".into(),
            })
        }
        (Some(p), Some(r)) => Some((p, r)),
        _ => None,
    };
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| {
            IdError::Computation(format!(
                "{}: cannot create the output folder: {e}",
                dir.display()
            ))
        })?;
    }
    write_storage(&out, &result.forces, &WriteOptions::default())?;
    if let Some((path, r)) = residuals {
        if let Err(e) = write_storage(path, &r.table_with_rms(), &WriteOptions::default()) {
            // All or nothing: do not leave the forces without their residuals.
            let _ = std::fs::remove_file(&out);
            return Err(e.into());
        }
        for (l, v) in r.table.labels.iter().zip(&r.rms) {
            eprintln!("residual RMS {l}: {v:.6}");
        }
    }
    eprintln!(
        "{}: {} frames, {} generalized forces",
        out.display(),
        result.forces.nrows(),
        result.forces.ncols()
    );
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    match main_inner(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => msk_cli::fail("msk-id", e.exit(), &e),
    }
}
