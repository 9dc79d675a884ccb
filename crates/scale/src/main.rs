//! `msk-scale`: scale a model to a subject (see [`msk_scale::cli`]).
//!
//! Exit codes: 0 success, 2 bad input or usage, 1 failure during computation.

use std::process::ExitCode;

use clap::Parser;
use msk_cli::Exit;

fn main() -> ExitCode {
    let cli = match msk_scale::cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                Exit::BadInput
            } else {
                Exit::Success
            }
            .into();
        }
    };
    match msk_scale::cli::run_cli(&cli) {
        Ok(summary) => {
            for w in &summary.warnings {
                eprintln!("warning: {w}");
            }
            if let Some(run) = &summary.run {
                for m in &run.measurements {
                    eprintln!("measurement {}: factor {:.6}", m.name, m.factor);
                }
                if let Some(p) = &run.placement {
                    eprintln!(
                        "static pose: marker RMS {:.3} mm, max {:.3} mm; {} markers moved",
                        p.errors[1] * 1e3,
                        p.errors[2] * 1e3,
                        p.moved_markers
                    );
                }
            }
            eprintln!(
                "msk-scale: wrote {}",
                summary
                    .written
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            ExitCode::SUCCESS
        }
        Err(e) => msk_cli::fail("msk-scale", Exit::input_or_failure(e.is_bad_input()), &e),
    }
}
