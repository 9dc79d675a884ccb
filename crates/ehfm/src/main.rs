//! `msk-ehfm`: the five hand-load approaches of thesis chapter 4.3.4, one
//! subcommand each, plus the motion cycle (6.3.4.1), the comparison on a
//! trial and the agreement across trials. Bad input exits 2
//! with a message naming what is missing and writes nothing.

mod cli;

use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};
use msk_ehfm::approach1::{self, Hands};
use msk_ehfm::approach5::{run_approach5, Options};
use msk_ehfm::boxspec::BoxSpec;
use msk_ehfm::cycle::Cycle;
use msk_ehfm::trial::{self, CycleSettings, Loaded};
use msk_ehfm::{approach2, loads, EhfmError};
use msk_signal::gcvspl::FitMode;
use nalgebra::Vector3;

/// Hand-load (EHF&M) modelling approaches for box lifting (thesis ch. 4).
#[derive(Parser)]
#[command(name = "msk-ehfm", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Args, Clone)]
struct Common {
    /// The model (.osim).
    #[arg(long)]
    model: PathBuf,
    /// Marker trajectories (.trc) with the hand markers (and box markers).
    #[arg(long)]
    markers: PathBuf,
    /// Output folder (created).
    #[arg(long)]
    out: PathBuf,
    /// Hand-acceleration threshold for the motion cycle (m/s^2), thesis 6.3.4.1.
    #[arg(long, default_value_t = 0.6)]
    threshold: f64,
    /// Marker noise SD (m) for the hand-marker smoothing spline (default: GCV).
    #[arg(long)]
    noise_sd: Option<f64>,
    /// Keep the smoothed-spline crossings for load on and off instead of
    /// refining them with the hinge model of the start from rest.
    #[arg(long)]
    no_onset_fit: bool,
    /// One-handed lift with this hand (r or l).
    #[arg(long, value_parser = parse_hand)]
    one_hand: Option<char>,
    /// Box mass (kg, > 0).
    #[arg(long, default_value_t = 10.0, value_parser = parse_positive)]
    box_mass: f64,
    /// Box depth, height, width (m).
    #[arg(long, num_args = 3, default_values_t = [0.30, 0.25, 0.40])]
    box_size: Vec<f64>,
    /// Handle centre height above the box centre (m).
    #[arg(long, default_value_t = 0.08)]
    handle_height: f64,
    /// Handle half-spacing from the box centre (m), eq. 4.10's 0.17.
    #[arg(long, default_value_t = 0.17)]
    handle_half_spacing: f64,
}

#[derive(Subcommand)]
enum Command {
    /// Motion cycle: load on/off from hand accelerations (thesis 6.3.4.1, fig. 4.1), printed and written to --out/phases.txt.
    Cycle(Common),
    /// Approach 1: gravity-oriented half-load per hand as ExternalLoads (thesis 4.3.4.1).
    Approach1 {
        #[command(flatten)]
        common: Common,
        /// Force-plate ExternalLoads to merge with.
        #[arg(long)]
        grf: Option<PathBuf>,
    },
    /// Approach 2: half the box mass added to each hand (thesis 4.3.4.2, B-SI.7).
    Approach2(Common),
    /// Approach 3: half-boxes welded to the hands plus a WeldConstraint (thesis 4.3.4.3).
    Approach3 {
        #[command(flatten)]
        common: Common,
        /// IK coordinates (.mot) without box markers, for the pose at t_1.
        #[arg(long)]
        coordinates: PathBuf,
        /// Place the welds from the hand-to-box pose averaged over the
        /// handling phase instead of t_1 alone (`weld_frame::handling_hand_poses`).
        #[arg(long)]
        weld_average: bool,
    },
    /// Approach 4: as approach 3, SO/JRA model without the WeldConstraint (thesis 4.3.4.4).
    Approach4 {
        #[command(flatten)]
        common: Common,
        /// IK coordinates (.mot) without box markers, for the pose at t_1.
        #[arg(long)]
        coordinates: PathBuf,
        /// Place the welds from the hand-to-box pose averaged over the
        /// handling phase instead of t_1 alone (`weld_frame::handling_hand_poses`).
        #[arg(long)]
        weld_average: bool,
    },
    /// Approach 5: box on a free joint, eq. 4.8-4.10 hand loads, forward check (thesis 4.3.4.5, B-SI.4).
    Approach5 {
        #[command(flatten)]
        common: Common,
        /// Force-plate ExternalLoads to merge with.
        #[arg(long)]
        grf: Option<PathBuf>,
        /// Grip bounds around each handle, per box axis (m), eq. 4.10.
        #[arg(long, num_args = 3, default_values_t = [0.05, 0.05, 0.05])]
        grip: Vec<f64>,
        /// Smooth the box coordinates by GCV (default: interpolate).
        #[arg(long)]
        gcv: bool,
    },
    /// Compare the approaches on a trial: peaks, eq. 4.11, residual RMS, spread (thesis 4.4, tables 4.1, 4.2, fig. 4.5).
    Compare(CompareArgs),
    /// The approaches across tasks: ICC(A,1) of the maximum and mean reaction, y = a x trend lines, table D.2's safe limits (thesis 4.4.1, D-SI.6, D-SI.7).
    Agreement(cli::agreement::AgreementArgs),
}

#[derive(Args)]
struct CompareArgs {
    /// Trial name (in the tables).
    #[arg(long)]
    trial: String,
    /// Folder with one subfolder `aN` per approach holding `jra.sto` and `residuals.sto`.
    #[arg(long)]
    dir: PathBuf,
    /// Approaches to compare, comma-separated (approach 1 is the reference of eq. 4.11).
    #[arg(long, value_delimiter = ',', default_values_t = [1u8, 2, 3, 4, 5])]
    approaches: Vec<u8>,
    /// Phases file written by `msk-ehfm cycle` (its `handling T0 T1` line).
    #[arg(long, conflicts_with = "window")]
    phases: Option<PathBuf>,
    /// Handling phase T0 T1 (s), instead of --phases.
    #[arg(long, num_args = 2)]
    window: Option<Vec<f64>>,
    /// Joint compared (the JRA column prefix).
    #[arg(long, default_value = "L5_S1")]
    joint: String,
    /// Points of the time-normalized curves.
    #[arg(long, default_value_t = 101)]
    points: usize,
    /// Output table (CSV).
    #[arg(long)]
    out: PathBuf,
    /// Also write the table as Markdown here.
    #[arg(long)]
    markdown: Option<PathBuf>,
    /// Also write the time-normalized curves (CSV) here.
    #[arg(long)]
    curves: Option<PathBuf>,
    /// Also plot the time-normalized curves (SVG) here.
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// `--one-hand`: `r` or `l`.
fn parse_hand(s: &str) -> Result<char, String> {
    match s {
        "r" | "R" => Ok('r'),
        "l" | "L" => Ok('l'),
        _ => Err(format!("expected r or l, found {s:?}")),
    }
}

/// A finite number > 0 (box mass).
fn parse_positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("expected a number > 0, found {v}")),
        Err(e) => Err(format!("{s:?}: {e}")),
    }
}

/// Refuse, before computing, an output `<--out>/<name>` that is one of the
/// run's inputs (the model, the markers, `extra`).
fn check_outputs(c: &Common, extra: &[(&str, &Path)], names: &[&str]) -> Result<(), EhfmError> {
    let mut inputs = vec![
        ("--model", c.model.as_path()),
        ("--markers", c.markers.as_path()),
    ];
    inputs.extend_from_slice(extra);
    let paths: Vec<PathBuf> = names.iter().map(|n| c.out.join(n)).collect();
    let outputs: Vec<(&str, &Path)> = paths.iter().map(|p| ("--out", p.as_path())).collect();
    Ok(msk_cli::check_outputs(&inputs, &outputs)?)
}

/// The ExternalLoads file and its data file, as inputs.
fn loads_inputs(grf: Option<&Path>) -> Vec<PathBuf> {
    grf.into_iter()
        .flat_map(|p| {
            let data = msk_formats::read_external_loads(p).ok().map(|l| l.datafile);
            std::iter::once(p.to_path_buf()).chain(data)
        })
        .collect()
}

fn hands(c: &Common) -> Hands {
    c.one_hand.map(Hands::one).unwrap_or_default()
}

fn spec(c: &Common) -> BoxSpec {
    BoxSpec::new(
        c.box_mass,
        Vector3::new(c.box_size[0], c.box_size[1], c.box_size[2]),
        c.handle_height,
        c.handle_half_spacing,
    )
}

fn settings(c: &Common) -> CycleSettings {
    CycleSettings {
        threshold: c.threshold,
        hands: hands(c),
        noise_sd: c.noise_sd,
        onset_fit: !c.no_onset_fit,
    }
}

fn load(c: &Common) -> Result<Loaded, EhfmError> {
    trial::load(&c.model, &c.markers, &settings(c))
}

fn mkdir(out: &Path) -> Result<(), EhfmError> {
    std::fs::create_dir_all(out)
        .map_err(|e| EhfmError::Computation(format!("{}: cannot create: {e}", out.display())))
}

fn print_cycle(c: &Cycle) -> Result<(), EhfmError> {
    print(&c.phases_text())
}

/// Stdout as msk-cli writes it (a closed pipe is not an error).
fn print(text: &str) -> Result<(), EhfmError> {
    msk_cli::print(text).map_err(|e| EhfmError::Computation(format!("stdout: {e}")))
}

fn welded_cmd(
    c: &Common,
    coordinates: &Path,
    constraint: bool,
    average: bool,
) -> Result<(), EhfmError> {
    check_outputs(
        c,
        &[("--coordinates", coordinates)],
        &["model_ik.osim", "model_so.osim"],
    )?;
    let l = load(c)?;
    let models = trial::welded_models(
        &l,
        coordinates,
        &spec(c),
        &hands(c),
        constraint,
        average,
        [&c.model, &c.markers],
    )?;
    mkdir(&c.out)?;
    msk_model::osim::write(&models.ik, &c.out.join("model_ik.osim"))?;
    msk_model::osim::write(models.so_model(), &c.out.join("model_so.osim"))?;
    print_cycle(&l.cycle)?;
    Ok(())
}

fn handling_window(a: &CompareArgs) -> Result<[f64; 2], EhfmError> {
    if let Some(w) = &a.window {
        return Ok([w[0], w[1]]);
    }
    let Some(p) = &a.phases else {
        return Err(EhfmError::input(
            &a.dir,
            "give the handling phase with --phases or --window",
        ));
    };
    trial::read_handling(p)
}

fn compare_cmd(a: &CompareArgs) -> Result<(), EhfmError> {
    use msk_ehfm::compare::{compare, ApproachRun, CompareOptions};
    let window = handling_window(a)?;
    let approach_files: Vec<PathBuf> = a
        .approaches
        .iter()
        .flat_map(|k| {
            let folder = a.dir.join(format!("a{k}"));
            [folder.join("jra.sto"), folder.join("residuals.sto")]
        })
        .collect();
    let mut inputs: Vec<(&str, &Path)> = approach_files
        .iter()
        .map(|p| ("a file of --dir", p.as_path()))
        .collect();
    inputs.extend(a.phases.as_deref().map(|p| ("--phases", p)));
    let outputs: Vec<(&str, &Path)> = [
        ("--out", Some(a.out.as_path())),
        ("--markdown", a.markdown.as_deref()),
        ("--curves", a.curves.as_deref()),
        ("--plot", a.plot.as_deref()),
    ]
    .into_iter()
    .filter_map(|(f, p)| p.map(|p| (f, p)))
    .collect();
    msk_cli::check_outputs(&inputs, &outputs)?;
    let mut runs = Vec::with_capacity(a.approaches.len());
    for &k in &a.approaches {
        let folder = a.dir.join(format!("a{k}"));
        let jra_path = folder.join("jra.sto");
        let jra = msk_formats::read_storage(&jra_path)?;
        let res_path = folder.join("residuals.sto");
        let residuals = if res_path.exists() {
            Some((msk_formats::read_storage(&res_path)?, res_path))
        } else {
            None
        };
        runs.push(ApproachRun {
            approach: k,
            jra,
            jra_path,
            residuals,
        });
    }
    let options = CompareOptions {
        joint: a.joint.clone(),
        points: a.points,
        window,
    };
    let c = compare(&a.trial, &runs, &options)?;
    // Everything is computed before the first file is written.
    let write = |path: &Path, text: String| {
        msk_formats::atomic::write_atomic_bytes(path, text.as_bytes())
            .map_err(|e| EhfmError::Computation(e.to_string()))
    };
    write(&a.out, c.to_csv())?;
    if let Some(p) = &a.markdown {
        write(p, c.to_markdown())?;
    }
    if let Some(p) = &a.curves {
        write(p, c.curves_csv())?;
    }
    if let Some(p) = &a.plot {
        c.plot(p)?;
    }
    print(&c.to_markdown())?;
    Ok(())
}

fn run(cli: Cli) -> Result<(), EhfmError> {
    match cli.command {
        Command::Compare(a) => compare_cmd(&a)?,
        Command::Agreement(a) => cli::agreement::run(&a)?,
        Command::Cycle(c) => {
            // The phases printed also go to --out/phases.txt.
            check_outputs(&c, &[], &["phases.txt"])?;
            let l = load(&c)?;
            mkdir(&c.out)?;
            let text = l.cycle.phases_text();
            msk_formats::atomic::write_atomic_str(&c.out.join("phases.txt"), &text)?;
            print(&text)?;
        }
        Command::Approach1 { common: c, grf } => {
            let grf_files = loads_inputs(grf.as_deref());
            let extra: Vec<(&str, &Path)> =
                grf_files.iter().map(|p| ("--grf", p.as_path())).collect();
            check_outputs(&c, &extra, &["external_loads.xml", "external_loads.mot"])?;
            let l = load(&c)?;
            let h = approach1::hand_loads(
                &l.model,
                &l.markers,
                &l.cycle,
                c.box_mass,
                &hands(&c),
                &c.model,
                &c.markers,
            )?;
            mkdir(&c.out)?;
            loads::write_merged(
                &h,
                grf.as_deref(),
                &c.out.join("external_loads.xml"),
                &c.out.join("external_loads.mot"),
            )?;
            print_cycle(&l.cycle)?;
        }
        Command::Approach2(c) => {
            check_outputs(&c, &[], &["model_so_handling.osim"])?;
            let l = load(&c)?;
            let m = approach2::add_box_mass(&l.model, c.box_mass, &hands(&c), &c.model)?;
            mkdir(&c.out)?;
            msk_model::osim::write(&m, &c.out.join("model_so_handling.osim"))?;
            print_cycle(&l.cycle)?;
        }
        Command::Approach3 {
            common,
            coordinates,
            weld_average,
        } => welded_cmd(&common, &coordinates, true, weld_average)?,
        Command::Approach4 {
            common,
            coordinates,
            weld_average,
        } => welded_cmd(&common, &coordinates, false, weld_average)?,
        Command::Approach5 {
            common: c,
            grf,
            grip,
            gcv,
        } => {
            let grf_files = loads_inputs(grf.as_deref());
            let extra: Vec<(&str, &Path)> =
                grf_files.iter().map(|p| ("--grf", p.as_path())).collect();
            check_outputs(&c, &extra, &["external_loads.xml", "external_loads.mot"])?;
            let l = load(&c)?;
            let mut options = Options::default();
            options.bounds.delta = Vector3::new(grip[0], grip[1], grip[2]);
            if gcv {
                options.smoothing = FitMode::Gcv;
            }
            let r = run_approach5(
                &spec(&c),
                l.model.gravity,
                &l.markers,
                l.cycle.handling(),
                &options,
                &c.markers,
            )?;
            let h = hands(&c);
            if h.bodies.len() != 2 {
                return Err(EhfmError::input(&c.model, "approach 5 needs two hands"));
            }
            mkdir(&c.out)?;
            let hl = r.hand_loads([&h.bodies[0], &h.bodies[1]]);
            loads::write_merged(
                &hl,
                grf.as_deref(),
                &c.out.join("external_loads.xml"),
                &c.out.join("external_loads.mot"),
            )?;
            print_cycle(&l.cycle)?;
            print(&format!(
                "forward simulation: worst box marker distance {:.3} mm\n",
                r.worst_distance() * 1e3
            ))?;
        }
    }
    Ok(())
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => msk_cli::fail("msk-ehfm", e.exit(), &e),
    }
}
