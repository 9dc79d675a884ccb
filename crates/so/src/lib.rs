//! # msk-so: static optimization
//!
//! Per frame, find the actuator activations `a` that minimise
//! `sum w_i |a_i|^p` while the actuators' generalized forces equal the
//! inverse-dynamics ones at every free coordinate (OpenSim's
//! StaticOptimization, solved as an exact convex problem in torque space).
//!
//! - [`problem`]: the problem pattern ([`ProblemBuilder`]), per-frame values
//!   ([`FrameData`]) and the [`Solver`] trait; extensions (scso) add
//!   inequality rows.
//! - [`clarabel_qp`]: clarabel (QP for p = 2, power cones for other p).
//! - [`ipm`]: a structured interior-point solver for p = 2.
//! - [`system`]: actuators, constraint forces and coordinates in
//!   generalized-force terms, the layer a model fills per frame.
//! - [`frame`]: one frame end to end, with the least-violating fallback for
//!   infeasible frames.

pub mod clarabel_qp;
pub mod dense;
pub mod error;
pub mod frame;
pub mod ipm;
pub mod problem;
pub mod system;

pub use clarabel_qp::ClarabelSolver;
pub use error::SoError;
pub use frame::{FrameOutcome, FrameSolver, FrameStatus, SolverChoice};
pub use ipm::{IpmSettings, StructuredIpm};
pub use problem::{
    Entry, FrameData, Problem, ProblemBuilder, Solution, Solver, SolverStatus, VarKind,
};
pub use system::{SoSystem, SoSystemBuilder};
