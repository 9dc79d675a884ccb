//! # msk-test-support: locating OpenSim's reference data for tests
//!
//! Not part of the public library (`publish = false`); crates use it as a
//! dev-dependency. See [`reference`], [`cli`] for what the binaries'
//! exit-code tests share, [`alloc`] (the allocation counter of the
//! no-allocation tests) and [`matrices`] (test matrices of the dense solvers).

pub mod alloc;
pub mod cli;
pub mod matrices;
pub mod reference;
