//! `msk-model`: inspect OpenSim models, export their kinematics and run
//! AnalyzeTool's kinematics and muscle analyses.
//!
//! Exit codes: 0 success, 2 bad input or usage, 1 failure during computation.

mod analyze;
mod failure;
mod inspect;
mod kinematics_export;
mod muscle_analysis;
mod posture;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use failure::{Failure, InputContext};

#[derive(Parser)]
#[command(
    name = "msk-model",
    version,
    about = "Inspect OpenSim models and export their kinematics"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Counts and names of bodies, joints, coordinates, constraints, markers,
    /// muscles, other forces and wrap objects; the OpenSim version read; the
    /// components that were read but are not modelled.
    Inspect {
        /// The .osim model.
        model: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Run the PointKinematics, BodyKinematics and MuscleAnalysis analyses
    /// an AnalyzeTool setup names, with their own properties, into its
    /// results_directory (`<tool>_<analysis>_<suffix>.sto`).
    Analyze(analyze::AnalyzeArgs),
    /// Model marker positions in ground for every frame of a motion
    /// (`.trc` in metres, or `.sto` with `<marker>_tx/_ty/_tz` columns).
    Markers(kinematics_export::MarkersArgs),
    /// OpenSim's PointKinematics: position, velocity and acceleration of a
    /// point fixed on a body (`<prefix>_PointKinematics_<name>_pos|vel|acc.sto`).
    PointKinematics(kinematics_export::PointArgs),
    /// OpenSim's BodyKinematics: mass-centre positions and body-fixed XYZ
    /// angles, velocities and accelerations of bodies and of the whole body
    /// (`<prefix>_BodyKinematics_pos_global|vel_global|acc_global.sto`).
    BodyKinematics(kinematics_export::BodyArgs),
    /// OpenSim's MuscleAnalysis files (lengths, fibre kinematics, forces,
    /// powers, moment arms and moments) along a coordinates motion.
    MuscleAnalysis(muscle_analysis::MuscleAnalysisArgs),
    /// A static `.mot` for a total trunk flexion (degrees), split between
    /// the pelvis and the lumbar levels by the lumbopelvic ratio of Bruno
    /// et al. 2015 (2.5 at 12 deg to 1.0 at 121 deg; docs/study3.md).
    Posture(posture::PostureArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // clap prints help/version to stdout with exit 0, usage errors with 2.
            let _ = e.print();
            return if e.use_stderr() {
                msk_cli::Exit::BadInput
            } else {
                msk_cli::Exit::Success
            }
            .into();
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => failure.report(),
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Analyze(args) => analyze::analyze(&args),
        Command::MuscleAnalysis(args) => muscle_analysis::run(args),
        Command::Inspect { model, json } => {
            let loaded = msk_model::osim::read(&model).input("reading the model")?;
            let summary = inspect::Summary::new(&loaded.model, &loaded.warnings);
            if json {
                let text = serde_json::to_string_pretty(&summary)
                    .map_err(|e| Failure::compute(anyhow::anyhow!(e)))?;
                msk_cli::print(&format!("{text}\n")).compute("writing stdout")?;
            } else {
                for w in &loaded.warnings {
                    eprintln!("warning: {w}");
                }
                msk_cli::print(&summary.to_text()).compute("writing stdout")?;
            }
            Ok(())
        }
        Command::Markers(args) => kinematics_export::markers(&args),
        Command::PointKinematics(args) => kinematics_export::point(&args),
        Command::BodyKinematics(args) => kinematics_export::body(&args),
        Command::Posture(args) => posture::run(&args),
    }
}
