//! `msk-ik`: inverse kinematics (see [`msk_ik::cli`]).
//!
//! Exit codes: 0 success, 2 bad input or usage, 1 failure during computation.

use std::process::ExitCode;

use clap::Parser;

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
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(if e.is_bad_input() { 2 } else { 1 })
        }
    }
}
