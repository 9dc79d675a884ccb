//! # msk-test-support: locating OpenSim's reference data for tests
//!
//! Not part of the public library (`publish = false`); crates use it as a
//! dev-dependency. See [`reference`], and [`cli`] for what the binaries'
//! exit-code tests share.

pub mod cli;
pub mod reference;
