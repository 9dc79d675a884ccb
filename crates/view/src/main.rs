//! `msk-view`: see a trial.
//!
//! - `msk-view mcap --model M --coordinates ik.mot [--markers trc]
//!   [--external-loads xml] [--activations sto] [--forces sto] [--id sto]
//!   [--residuals sto] [--jra sto] [--lowpass HZ] --out trial.mcap`
//! - `msk-view report --dir PIPELINE --trial T [--model M] [--markers trc]
//!   [--ehfm DIR] [--uncertainty DIR] --out report.html`, or `msk-view report --comparison DIR
//!   --out ehfm.html` for the EHF&M comparison.
//!
//! Exit codes: 0 success, 2 bad input or usage, 1 computation or write
//! failure. Outputs are written atomically.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use msk_formats::atomic::write_atomic_bytes;
use msk_view::carried_box::carried_box;
use msk_view::export::{export, Extras};
use msk_view::inputs::{attach_meshes, outline, read_markers, read_model, read_series};
use msk_view::pose::{marker_errors, Poser};
use msk_view::report::{ComparisonReport, TrialReport, Uncertainty};
use msk_view::ViewError;

#[derive(Parser)]
#[command(
    name = "msk-view",
    version,
    about = "MCAP for Foxglove and HTML reports of a trial"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write one .mcap file of the trial for Foxglove.
    Mcap(McapArgs),
    /// Write a self-contained HTML report of a trial or of the EHF&M comparison.
    Report(ReportArgs),
}

#[derive(clap::Args)]
struct McapArgs {
    /// The model (.osim).
    #[arg(long)]
    model: PathBuf,
    /// IK coordinates (.mot): the frames.
    #[arg(long)]
    coordinates: PathBuf,
    /// Low-pass the coordinates (Hz) as the dynamics stages did.
    #[arg(long)]
    lowpass: Option<f64>,
    /// Experimental markers (.trc); with the box's eight BOX_* corner
    /// markers, the lifted box is drawn too (`/box`).
    #[arg(long)]
    markers: Option<PathBuf>,
    /// ExternalLoads (.xml): ground reactions and hand loads as arrows.
    #[arg(long)]
    external_loads: Option<PathBuf>,
    /// SO activations (.sto): muscle colours and a signal group.
    #[arg(long)]
    activations: Option<PathBuf>,
    /// SO actuator forces (.sto).
    #[arg(long)]
    forces: Option<PathBuf>,
    /// ID generalized forces (.sto).
    #[arg(long)]
    id: Option<PathBuf>,
    /// ID pelvis residuals (.sto).
    #[arg(long)]
    residuals: Option<PathBuf>,
    /// JRA loads (.sto): joint reactions as arrows and a signal group.
    #[arg(long)]
    jra: Option<PathBuf>,
    /// Output .mcap.
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::Args)]
struct ReportArgs {
    /// Pipeline output folder of the trial.
    #[arg(long, required_unless_present = "comparison")]
    dir: Option<PathBuf>,
    /// Trial name (files are <dir>/<trial>_...).
    #[arg(long, requires = "dir")]
    trial: Option<String>,
    /// The model (name, mass, marker errors).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Experimental markers, for the per-marker IK errors (needs --model).
    #[arg(long, requires = "model")]
    markers: Option<PathBuf>,
    /// EHF&M output folder with <trial>_compare_curves.csv.
    #[arg(long)]
    ehfm: Option<PathBuf>,
    /// Folder of the trial's Monte Carlo study (msk-uncertainty's
    /// <trial>_uncertainty_* or <trial>_bands.sto, _peaks.csv, _sobol.csv);
    /// the pipeline folder's own is read without it.
    #[arg(long, requires = "dir")]
    uncertainty: Option<PathBuf>,
    /// Report the EHF&M comparison of this folder instead of a trial.
    #[arg(long, conflicts_with_all = ["dir", "trial"])]
    comparison: Option<PathBuf>,
    /// Output .html.
    #[arg(long)]
    out: PathBuf,
}

fn opt_series(p: &Option<PathBuf>) -> Result<Option<msk_view::types::Series>, ViewError> {
    p.as_deref().map(read_series).transpose()
}

/// Refuse an output that is one of the run's inputs (exit 2).
fn check_out(inputs: &[(&str, Option<&Path>)], out: &Path) -> Result<(), ViewError> {
    let inputs: Vec<(&str, &Path)> = inputs
        .iter()
        .filter_map(|&(flag, p)| p.map(|p| (flag, p)))
        .collect();
    msk_cli::check_outputs(&inputs, &[("--out", out)]).map_err(|e| ViewError::Input(e.to_string()))
}

/// The files directly inside `dir` that a report may read from it (all but
/// earlier `.html` reports, which a rerun replaces).
fn files_in(dir: Option<&Path>) -> Vec<PathBuf> {
    dir.and_then(|d| std::fs::read_dir(d).ok())
        .map(|entries| {
            entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_none_or(|x| x != "html"))
                .collect()
        })
        .unwrap_or_default()
}

/// The mesh warnings on stderr: the first few, then how many more (a
/// model without its Geometry folder names every bone).
fn warn_meshes(warnings: &[String]) {
    const SHOWN: usize = 5;
    for w in warnings.iter().take(SHOWN) {
        eprintln!("msk-view mcap: warning: {w}");
    }
    if warnings.len() > SHOWN {
        eprintln!(
            "msk-view mcap: warning: {} more mesh files not drawn (bodies without a drawn mesh keep simple shapes)",
            warnings.len() - SHOWN
        );
    }
}

fn mcap(a: &McapArgs) -> Result<(), ViewError> {
    let start = Instant::now();
    check_out(
        &[
            ("--model", Some(a.model.as_path())),
            ("--coordinates", Some(a.coordinates.as_path())),
            ("--markers", a.markers.as_deref()),
            ("--external-loads", a.external_loads.as_deref()),
            ("--activations", a.activations.as_deref()),
            ("--forces", a.forces.as_deref()),
            ("--id", a.id.as_deref()),
            ("--residuals", a.residuals.as_deref()),
            ("--jra", a.jra.as_deref()),
        ],
        &a.out,
    )?;
    let (model, _warnings) = read_model(&a.model)?;
    let mut outline = outline(&model);
    let mesh_warnings = attach_meshes(&mut outline, &model, &a.model);
    warn_meshes(&mesh_warnings);
    let mut poser = Poser::new(
        &model,
        &a.coordinates,
        a.lowpass,
        a.external_loads.as_deref(),
    )?;
    let activations = opt_series(&a.activations)?;
    let joint_loads = opt_series(&a.jra)?;
    let mut signals = vec![("coordinates".to_string(), read_series(&a.coordinates)?)];
    for (name, p) in [
        ("moments", &a.id),
        ("residuals", &a.residuals),
        ("forces", &a.forces),
    ] {
        if let Some(s) = opt_series(p)? {
            signals.push((name.to_string(), s));
        }
    }
    if let Some(s) = &joint_loads {
        signals.push(("joint_loads".to_string(), s.clone()));
    }
    if let Some(s) = &activations {
        signals.push(("activations".to_string(), s.clone()));
    }
    let markers = a.markers.as_deref().map(read_markers).transpose()?;
    let extras = Extras {
        carried_box: markers.as_ref().and_then(carried_box),
        markers,
        activations,
        signals,
        joint_loads,
    };
    let (bytes, summary) = export(&outline, &mut poser, &extras)?;
    write_atomic_bytes(&a.out, &bytes).map_err(|e| ViewError::Write(e.to_string()))?;
    let topics: Vec<String> = summary
        .messages
        .iter()
        .map(|(t, n)| format!("{t} {n}"))
        .collect();
    eprintln!(
        "msk-view mcap: {} frames, {} bytes in {:.2} s ({})",
        poser.len(),
        summary.bytes,
        start.elapsed().as_secs_f64(),
        topics.join(", ")
    );
    println!("{}", a.out.display());
    Ok(())
}

fn report(a: &ReportArgs) -> Result<(), ViewError> {
    let mut inputs = vec![
        ("--model", a.model.as_deref()),
        ("--markers", a.markers.as_deref()),
    ];
    let dir_files = files_in(a.dir.as_deref());
    let ehfm_files = files_in(a.ehfm.as_deref());
    let uncertainty_files = files_in(a.uncertainty.as_deref());
    let comparison_files = files_in(a.comparison.as_deref());
    inputs.extend(
        dir_files
            .iter()
            .map(|p| ("a file of --dir", Some(p.as_path()))),
    );
    inputs.extend(
        ehfm_files
            .iter()
            .map(|p| ("a file of --ehfm", Some(p.as_path()))),
    );
    inputs.extend(
        uncertainty_files
            .iter()
            .map(|p| ("a file of --uncertainty", Some(p.as_path()))),
    );
    inputs.extend(
        comparison_files
            .iter()
            .map(|p| ("a file of --comparison", Some(p.as_path()))),
    );
    check_out(&inputs, &a.out)?;
    let html = if let Some(dir) = &a.comparison {
        ComparisonReport::gather(dir)?.to_html()?
    } else {
        let (Some(dir), Some(trial)) = (&a.dir, &a.trial) else {
            return Err(ViewError::Input(
                "report: give --dir and --trial, or --comparison".into(),
            ));
        };
        let mut r = TrialReport::gather(dir, trial, a.ehfm.as_deref())?;
        if let Some(u) = &a.uncertainty {
            r.uncertainty = Some(Uncertainty::find(u, trial)?.ok_or_else(|| {
                ViewError::Input(format!(
                    "--uncertainty {}: no {trial}_uncertainty_bands.sto or {trial}_bands.sto",
                    u.display()
                ))
            })?);
        }
        if let Some(m) = &a.model {
            let (model, _) = read_model(m)?;
            let o = outline(&model);
            r.model = Some((o.name.clone(), o.mass));
            r.gravity = o.gravity;
            r.muscles = o.muscles.clone();
            r.translational = msk_view::pose::translational(&model);
            let coords = dir.join(format!("{trial}_ik.mot"));
            if let (Some(trc), true) = (&a.markers, coords.is_file()) {
                r.worst_markers = marker_errors(&model, &coords, &read_markers(trc)?)?;
            }
        }
        r.to_html()?
    };
    write_atomic_bytes(&a.out, html.as_bytes()).map_err(|e| ViewError::Write(e.to_string()))?;
    println!("{}", a.out.display());
    Ok(())
}

fn run(cli: &Cli) -> Result<(), ViewError> {
    match &cli.command {
        Command::Mcap(a) => mcap(a),
        Command::Report(a) => report(a),
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let exit = msk_cli::Exit::input_or_failure(matches!(e, ViewError::Input(_)));
            msk_cli::fail("msk-view", exit, &e)
        }
    }
}
