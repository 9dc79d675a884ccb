//! # msk-test-support: locating OpenSim's reference data for tests
//!
//! Not part of the public library (`publish = false`); crates use it as a
//! dev-dependency. See [`reference`].

pub mod reference;
