//! `msk-so`: static optimization from the command line (see the crate docs).

fn main() -> std::process::ExitCode {
    msk_so::cli::main()
}
