//! # msk-signal: signal processing on sampled data
//!
//! Slice-based numerics that know nothing about models or files:
//!
//! - [`gcvspl`]: Woltring's generalized cross-validatory spline (GCVSPL), as
//!   OpenSim uses it through Simbody to differentiate coordinates and loads.
//! - [`filter`]: OpenSim's padding, resampling and forward-backward
//!   Butterworth low-pass filter.
//!
//! Inputs are time vectors and sample slices; outputs are fitted splines,
//! coefficients or filtered samples. Callers (the model's motion layer, the
//! load evaluator, the file comparison) decide which columns to process.

pub mod filter;
pub mod gcvspl;
