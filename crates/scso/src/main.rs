//! `msk-scso`: see [`msk_scso::cli`].
fn main() -> std::process::ExitCode {
    msk_scso::cli::main()
}
