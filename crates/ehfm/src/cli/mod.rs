//! Subcommands of `msk-ehfm` kept out of main.rs.

pub mod agreement;
