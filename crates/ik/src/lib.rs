//! # msk-ik: inverse kinematics with hard constraints
//!
//! Reads a model, a `.trc` marker file and an IKTaskSet (or an
//! InverseKinematicsTool setup) and writes the motion (`.mot`, degrees),
//! the marker errors and optionally the model marker locations, as
//! OpenSim's `InverseKinematicsTool` does (`shared/methods/opensim_notes.md`
//! sections 0.1, 0.2, 1.2, 1.5.1, 2.2).
//!
//! - [`tasks`]: marker and coordinate tasks resolved against model and data.
//! - [`constraints`]: coupler elimination and weld/point loop constraints.
//! - [`solver`]: the per-frame solver: Levenberg-Marquardt, and on closed
//!   loops a feasible SQP step with the constraint curvature and the
//!   degenerate loop directions held (why, and how OpenSim's Simbody
//!   Assembler differs, in its docs).
//! - [`basis`]: orthonormal row bases and small symmetric eigenproblems
//!   for the constraint rows.
//! - [`tool`]: the frame loop and the output tables.
//! - [`cli`]: the `msk-ik` command line (setup files, flags, outputs).
//!
//! What it assumes: the objective is Simbody's Assembler objective
//! (markers normalised by the sum of the observed weights, coordinate
//! goals unnormalised); constraints are always hard (OpenSim ignores
//! `constraint_weight`). What it does not do: orientation (IMU) tasks, and
//! bounds on coupler-dependent coordinates (only free coordinates are
//! clamped).
//!
//! ```no_run
//! use msk_ik::{tasks::Tasks, tool::{run, RunOptions}};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let model = msk_model::osim::read("model.osim".as_ref())?.model;
//! let markers = msk_formats::read_trc("trial.trc".as_ref())?.to_meters();
//! let tasks = Tasks::resolve(&model, &markers.marker_names, &[], None, "trial.trc", "-")?;
//! let result = run(&model, &markers, tasks, &RunOptions::default(), "trial.trc")?;
//! println!("{} frames", result.times.len());
//! # Ok(()) }
//! ```

pub mod basis;
pub mod cli;
pub mod constraints;
pub mod error;
pub mod solver;
pub mod tasks;
pub mod tool;

pub use error::IkError;
pub use solver::{FrameReport, FrameStatus, Settings, Solver};
pub use tasks::Tasks;
pub use tool::{run, IkRun, RunOptions};
