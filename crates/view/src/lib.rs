//! # msk-view: see a trial
//!
//! Two views of the files the stages already write:
//!
//! - [`export`]: one `.mcap` file that Foxglove opens with no
//!   configuration (body poses, bodies, muscles coloured by activation,
//!   markers, the lifted box, loads as arrows, and every stage's columns
//!   by name).
//! - [`report`]: one self-contained HTML page per trial folder, and one
//!   for the EHF&M comparison across approaches and trials, plots drawn by
//!   msk-plot.
//!
//! Only [`inputs`] and [`pose`] use msk-model; the rest works on the plain
//! types of [`types`].

pub mod carried_box;
pub mod export;
pub mod foxglove;
pub mod inputs;
pub mod json;
pub mod mesh;
pub mod pose;
pub mod report;
pub mod types;

/// Why an export or report failed.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// An input file is missing, unreadable or does not hold what is needed.
    #[error("{0}")]
    Input(String),
    /// The output could not be computed or encoded.
    #[error("{0}")]
    Compute(String),
    /// The output could not be written.
    #[error("{0}")]
    Write(String),
}
