//! `msk-model`: inspect OpenSim models and export their kinematics.
//!
//! Exit codes: 0 success, 2 bad input or usage, 1 failure during computation.

mod failure;
mod inspect;
mod muscle_analysis;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use failure::{Failure, InputContext};

#[derive(Parser)]
#[command(name = "msk-model", version, about = "Inspect OpenSim models and export their kinematics")]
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
    /// OpenSim's MuscleAnalysis files (lengths, fibre kinematics, moment
    /// arms) along a coordinates motion.
    MuscleAnalysis(muscle_analysis::MuscleAnalysisArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // clap prints help/version to stdout with exit 0, usage errors with 2.
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => failure.report(),
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::MuscleAnalysis(args) => muscle_analysis::run(args),
        Command::Inspect { model, json } => {
            let loaded = msk_model::osim::read(&model).input("reading the model")?;
            let summary = inspect::Summary::new(&loaded.model, &loaded.warnings);
            if json {
                let text = serde_json::to_string_pretty(&summary)
                    .map_err(|e| Failure::compute(anyhow::anyhow!(e)))?;
                println!("{text}");
            } else {
                for w in &loaded.warnings {
                    eprintln!("warning: {w}");
                }
                print!("{}", summary.to_text());
            }
            Ok(())
        }
    }
}
