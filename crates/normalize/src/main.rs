//! `msk-normalize`: time and body-weight normalization of spinal loads and
//! the statistics used to compare curves (thesis chapters 4 to 6).
//!
//! Exit codes: [`msk_cli`] (0 success, 2 bad input or usage, 1 a failed
//! computation or an output that could not be written).

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let bad_input = e
                .chain()
                .find_map(|c| c.downcast_ref::<msk_normalize::NormalizeError>())
                .is_none_or(|n| n.is_bad_input());
            let exit = msk_cli::Exit::input_or_failure(bad_input);
            msk_cli::fail("msk-normalize", exit, &format!("{e:#}"))
        }
    }
}
