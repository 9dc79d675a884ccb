//! `msk-ik`: inverse kinematics (see [`msk_ik::cli`]).
//!
//! Exit codes: [`msk_cli`] (0 success, 2 bad input or usage, 1 a failed
//! computation or an output that could not be written).

use std::process::ExitCode;

use clap::Parser;
use msk_cli::Exit;

fn main() -> ExitCode {
    let cli = msk_ik::cli::Cli::parse();
    match msk_ik::cli::run_cli(&cli) {
        Ok(summary) => {
            for w in &summary.warnings {
                eprintln!("warning: {w}");
            }
            let frames = summary.run.times.len();
            let worst = summary
                .run
                .errors
                .iter()
                .map(|e| e[1])
                .fold(0.0f64, f64::max);
            eprintln!(
                "msk-ik: {frames} frames, worst marker RMS {:.3} mm; wrote {}",
                worst * 1e3,
                summary
                    .written
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            ExitCode::SUCCESS
        }
        Err(e) => msk_cli::fail("msk-ik", Exit::input_or_failure(e.is_bad_input()), &e),
    }
}
