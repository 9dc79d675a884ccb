//! # msk-test-support: locating OpenSim's reference data for tests
//!
//! Not part of the public library (`publish = false`); crates use it as a
//! dev-dependency. See [`reference`] and [`alloc`] (the allocation counter
//! of the no-allocation tests).

pub mod alloc;
pub mod reference;
