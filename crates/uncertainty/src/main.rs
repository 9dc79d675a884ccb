//! `msk-uncertainty`: a lifting trial's L5/S1, L4/L5 and L1/L2 loads as
//! distributions over sampled inputs (see the library, `docs/uncertainty.md`).
//!
//! ```text
//! msk-uncertainty --model M.osim --markers T.trc --grf GRF.xml --actuators R.xml \
//!     --out-dir DIR [--name T] [--samples 500] [--seed 1] [--sources all] \
//!     [--anchor PIPELINE_CURVES.sto] [--threads N]
//! ```
//!
//! Exit codes ([`msk_cli`]): 0 success; 2 bad input or usage (nothing
//! written); 1 a failed computation (the nominal run, the anchor check) or
//! an unwritable output.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;
use msk_uncertainty::chain::{Chain, TrialFiles, CURVES, POINTS};
use msk_uncertainty::mc::{run_design, summarize, Design, Sampled};
use msk_uncertainty::output::{headline, thresholds, write_all};
use msk_uncertainty::sources::{Source, Spreads};
use msk_uncertainty::UncertaintyError;

/// Monte Carlo uncertainty and Sobol sensitivity of a trial's spinal loads.
#[derive(Debug, Parser)]
#[command(name = "msk-uncertainty", version)]
struct Args {
    /// Model (.osim).
    #[arg(long)]
    model: PathBuf,
    /// Markers (.trc).
    #[arg(long)]
    markers: PathBuf,
    /// Force plates (ExternalLoads .xml).
    #[arg(long)]
    grf: PathBuf,
    /// Residual actuators for SO and JRA (the pipeline's residual_actuators.xml).
    #[arg(long)]
    actuators: PathBuf,
    /// Output folder.
    #[arg(long)]
    out_dir: PathBuf,
    /// Name of the outputs (`<name>_bands.sto`, ...); default: the markers' stem.
    #[arg(long)]
    name: Option<String>,
    /// Box mass (kg).
    #[arg(long, default_value_t = 10.0)]
    box_mass: f64,
    /// Nominal low-pass cutoff (Hz).
    #[arg(long, default_value_t = 6.0)]
    lowpass: f64,
    /// Nominal EHF&M approach (1 to 5; the pipeline's is 1).
    #[arg(long, default_value_t = 1)]
    approach: u8,
    /// SO and JRA time window (default: the markers' span).
    #[arg(long, num_args = 2, value_names = ["START", "END"])]
    time: Option<Vec<f64>>,
    /// SO and JRA on every n-th frame (1: all, as the pipeline).
    #[arg(long, default_value_t = 1)]
    step: usize,
    /// Runs of the chain in all. With the indices, N = samples / (k + 2)
    /// rows of A and B for k sources; without, N = samples.
    #[arg(long, default_value_t = 500)]
    samples: usize,
    /// Seed of every random stream.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Sources sampled: `all`, `none` or names separated by commas
    /// (markers, segments, max_force, plates, cutoff, approach, bodyweight,
    /// scso).
    #[arg(long, default_value = "all")]
    sources: String,
    /// Skip the Sobol indices (every run then samples A).
    #[arg(long)]
    no_sensitivity: bool,
    /// Override a spread: marker_sta_mm, marker_noise_mm, mass_pct, com_mm,
    /// max_force_pct, plate_pct, cutoff_hz=LO:HI, approaches=1:2:3:4:5,
    /// bwpcn_b=LO:HI, scso_q=LO:HI (log-uniform), scso_level=LO:HI (N m)
    /// (repeatable).
    #[arg(long, value_name = "KEY=VALUE")]
    spread: Vec<String>,
    /// The pipeline's `<trial>_curves.sto`: the nominal run must reproduce it
    /// (largest difference at most 1e-9 N), else exit 1 before sampling.
    #[arg(long)]
    anchor: Option<PathBuf>,
    /// Only the nominal run (with --anchor: the check alone).
    #[arg(long)]
    nominal_only: bool,
    /// Worker threads (default: rayon's, one per core).
    #[arg(long)]
    threads: Option<usize>,
}

fn usage(m: impl Into<String>) -> UncertaintyError {
    UncertaintyError::Input(m.into())
}

fn parse_sources(s: &str) -> Result<Vec<Source>, UncertaintyError> {
    match s {
        "all" => Ok(Source::ALL.to_vec()),
        "none" => Ok(Vec::new()),
        _ => {
            let mut v: Vec<Source> = s
                .split(',')
                .map(|n| n.trim().parse::<Source>().map_err(usage))
                .collect::<Result<_, _>>()?;
            v.sort();
            v.dedup();
            Ok(v)
        }
    }
}

fn parse_spreads(items: &[String]) -> Result<Spreads, UncertaintyError> {
    let mut s = Spreads::default();
    for item in items {
        let (k, v) = item
            .split_once('=')
            .ok_or_else(|| usage(format!("--spread {item:?}: expected KEY=VALUE")))?;
        let num = |x: &str| -> Result<f64, UncertaintyError> {
            x.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v >= 0.0)
                .ok_or_else(|| usage(format!("--spread {item:?}: {x:?} is not a number >= 0")))
        };
        let range = |x: &str| -> Result<[f64; 2], UncertaintyError> {
            let (a, b) = x
                .split_once(':')
                .ok_or_else(|| usage(format!("--spread {item:?}: expected LO:HI")))?;
            let (a, b) = (num(a)?, num(b)?);
            if a > b {
                return Err(usage(format!("--spread {item:?}: LO above HI")));
            }
            Ok([a, b])
        };
        match k {
            "marker_sta_mm" => s.marker_sta_m = num(v)? * 1e-3,
            "marker_noise_mm" => s.marker_noise_m = num(v)? * 1e-3,
            "mass_pct" => s.mass_rel = num(v)? * 1e-2,
            "com_mm" => s.com_m = num(v)? * 1e-3,
            "max_force_pct" => s.max_force_rel = num(v)? * 1e-2,
            "plate_pct" => s.plate_rel = num(v)? * 1e-2,
            "cutoff_hz" => {
                let r = range(v)?;
                if r[0] <= 0.0 {
                    return Err(usage(format!("--spread {item:?}: cutoffs must be > 0")));
                }
                s.cutoff_hz = r;
            }
            "approaches" => {
                let a: Vec<u8> = v
                    .split(':')
                    .map(|x| x.parse::<u8>().ok().filter(|a| (1..=5).contains(a)))
                    .collect::<Option<_>>()
                    .ok_or_else(|| usage(format!("--spread {item:?}: approaches among 1 to 5")))?;
                s.approaches = a;
            }
            "bwpcn_b" => s.bwpcn_b.1 = range(v)?,
            "scso_q" => {
                let r = range(v)?;
                if r[0] <= 0.0 {
                    return Err(usage(format!("--spread {item:?}: q must be > 0")));
                }
                s.scso_q = r;
            }
            "scso_level" => s.scso_level = range(v)?,
            _ => return Err(usage(format!("--spread {item:?}: unknown key {k:?}"))),
        }
    }
    Ok(s)
}

/// The largest difference between the nominal curves and the pipeline's file.
fn anchor_difference(curves: &[f64], path: &Path) -> Result<f64, UncertaintyError> {
    let t = msk_formats::read_storage(path)?;
    if t.nrows() != POINTS {
        return Err(usage(format!(
            "{}: {} rows, expected {POINTS}",
            path.display(),
            t.nrows()
        )));
    }
    let mut worst: f64 = 0.0;
    for (c, label) in CURVES.iter().enumerate() {
        let j = t
            .column_index(label)
            .ok_or_else(|| usage(format!("{}: no column {label}", path.display())))?;
        for (p, v) in t.column(j).enumerate() {
            worst = worst.max((curves[p * CURVES.len() + c] - v).abs());
        }
    }
    Ok(worst)
}

/// The stages' times so far, `name seconds, ...`.
fn stage_times(chain: &Chain) -> String {
    chain
        .stage_seconds()
        .iter()
        .map(|(n, t)| format!("{n} {t:.2} s"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn run(a: Args) -> Result<(), UncertaintyError> {
    let sources = parse_sources(&a.sources)?;
    let spreads = parse_spreads(&a.spread)?;
    if a.step == 0 {
        return Err(usage("--step must be at least 1"));
    }
    if !(1..=5).contains(&a.approach) {
        return Err(usage("--approach: expected 1 to 5"));
    }
    let name = a.name.clone().unwrap_or_else(|| {
        a.markers
            .file_stem()
            .map(|s| s.to_string_lossy().trim_end_matches("_markers").to_string())
            .unwrap_or_else(|| "trial".into())
    });
    msk_cli::check_prefix("--name", &name)?;
    let mut inputs = vec![
        ("--model", a.model.as_path()),
        ("--markers", a.markers.as_path()),
        ("--grf", a.grf.as_path()),
        ("--actuators", a.actuators.as_path()),
    ];
    inputs.extend(a.anchor.as_deref().map(|p| ("--anchor", p)));
    let outputs: Vec<PathBuf> = [
        "bands.sto",
        "peaks.csv",
        "sobol.csv",
        "runs.csv",
        "bands.svg",
        "summary.md",
    ]
    .iter()
    .map(|s| a.out_dir.join(format!("{name}_{s}")))
    .collect();
    let out_refs: Vec<(&str, &Path)> = outputs.iter().map(|p| ("--out-dir", p.as_path())).collect();
    msk_cli::check_outputs(&inputs, &out_refs)?;
    let time = match &a.time {
        Some(t) => [t[0], t[1]],
        None => {
            let m = msk_formats::read_trc(&a.markers)?;
            match (m.time.first(), m.time.last()) {
                (Some(&s), Some(&e)) => [s, e],
                _ => return Err(usage(format!("{}: no frames", a.markers.display()))),
            }
        }
    };
    let files = TrialFiles {
        model: a.model.clone(),
        markers: a.markers.clone(),
        grf: a.grf.clone(),
        actuators: a.actuators.clone(),
        box_mass: a.box_mass,
        time,
        lowpass: a.lowpass,
        approach: a.approach,
        step: a.step,
    };
    let pool = match a.threads {
        Some(n) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n.max(1))
                .build()
                .map_err(|e| UncertaintyError::Computation(format!("threads: {e}")))?,
        ),
        None => None,
    };
    let work = || -> Result<(), UncertaintyError> {
        let chain = Chain::new(files, spreads.clone(), sources.clone())?;
        let started = std::time::Instant::now();
        let (curves, _) = chain.nominal()?;
        eprintln!(
            "msk-uncertainty: nominal run {:.2} s",
            started.elapsed().as_secs_f64()
        );
        if let Some(p) = &a.anchor {
            let d = anchor_difference(&curves, p)?;
            eprintln!(
                "msk-uncertainty: nominal against {}: largest difference {d:.3e} N",
                p.display()
            );
            if d > 1e-9 {
                return Err(UncertaintyError::Computation(format!(
                    "the nominal run differs from {} by {d:.3e} N (more than 1e-9): the in-process chain is not the pipeline's",
                    p.display()
                )));
            }
        }
        if a.nominal_only {
            eprintln!(
                "msk-uncertainty: time in the stages of the nominal run: {}",
                stage_times(&chain)
            );
            return Ok(());
        }
        let k = chain.sampled().len();
        let sensitivity = !a.no_sensitivity && k > 0;
        let rows = if sensitivity {
            a.samples / (k + 2)
        } else {
            a.samples
        };
        if rows < 2 {
            return Err(usage(format!(
                "--samples {}: at least {} runs for {k} sources",
                a.samples,
                2 * (k + 2)
            )));
        }
        let design = Design {
            seed: a.seed,
            rows,
            sensitivity,
        };
        let total = design.runs(k);
        let bar = if std::io::stderr().is_terminal() {
            indicatif::ProgressBar::new(total as u64)
        } else {
            indicatif::ProgressBar::hidden()
        };
        let started = std::time::Instant::now();
        let runs = run_design(&chain, &design, &|| bar.inc(1));
        bar.finish_and_clear();
        let elapsed = started.elapsed().as_secs_f64();
        let summary = summarize(&chain, &runs, &thresholds(&chain.scalars()));
        let settings = format!(
            "{total} runs ({rows} rows{}), seed {}, sources {}, spreads {:?}, SO/JRA every {} frame(s), window {} to {} s.",
            if sensitivity { ", Saltelli design" } else { "" },
            a.seed,
            chain.sources().join(", "),
            spreads,
            a.step,
            time[0],
            time[1]
        );
        let written = write_all(&a.out_dir, &name, &name, &settings, &summary, &runs)?;
        eprintln!(
            "msk-uncertainty: {total} runs in {elapsed:.1} s ({} failed); wrote {}",
            summary.failures.len(),
            written
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        eprintln!(
            "msk-uncertainty: time in the stages, summed over runs and threads: {}",
            stage_times(&chain)
        );
        if let Some(h) = headline(&summary, &name) {
            msk_cli::print(&format!("{h}\n"))
                .map_err(|e| UncertaintyError::Computation(format!("stdout: {e}")))?;
        }
        Ok(())
    };
    match pool {
        Some(p) => p.install(work),
        None => work(),
    }
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => msk_cli::fail("msk-uncertainty", e.exit(), &e),
    }
}
