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
//! - [`dual`]: a dual active-set (semismooth Newton) solver for p = 2,
//!   warm-started from the previous frame (the default where it applies).
//! - [`barrier`]: the central-path point at a fixed barrier parameter
//!   (`--match-ipopt`: close to where OpenSim's IPOPT stops).
//! - [`dense`], [`envelope`]: the Cholesky factorizations of its normal
//!   matrix (dense, and envelope after a bandwidth-reducing ordering).
//! - [`system`]: actuators, constraint forces and coordinates in
//!   generalized-force terms, the layer a model fills per frame.
//! - [`actuators`]: the model's actuators and their optimal forces, and
//!   merging actuator-set files into a model.
//! - [`structure`]: the free coordinates (rows) and each actuator's
//!   structural moment-arm pattern.
//! - [`cli`]: the `msk-so` command.
//! - [`output`]: the activation, force and diagnostics files, and the run
//!   settings recorded in their headers.
//! - [`records`]: the force file's columns, OpenSim's ForceReporter layout
//!   (actuators, other forces' record values, external loads).
//! - [`model_so`]: a model's rows per frame (kinematics, inverse dynamics,
//!   moment arms, weld reactions) and all frames solved in parallel.
//! - [`frames`] (re-exported from [`msk_mechanics::motion`]): the frames and
//!   their target accelerations, as OpenSim's AnalyzeTool and
//!   StaticOptimization form them.
//! - [`frame`]: one frame end to end, with the least-violating fallback for
//!   infeasible frames.

pub mod actuators;
pub mod barrier;
pub mod clarabel_qp;
pub mod cli;
pub mod dense;
pub mod dual;
pub mod envelope;
pub mod error;
pub mod frame;
pub mod ipm;
pub mod model_so;
pub(crate) mod normal;
pub mod output;
pub mod problem;
pub mod records;
pub mod structure;
pub mod system;

pub use actuators::{actuators, add_uncrossed_reserves, load_model, Actuator, ActuatorKind};
pub use barrier::{BarrierSettings, BarrierSolver, IPOPT_MU_PER_TOLERANCE};
pub use clarabel_qp::ClarabelSolver;
pub use dual::{DualActiveSet, DualSettings};
pub use error::SoError;
pub use frame::{FrameOutcome, FrameSolver, FrameStatus, SolverChoice};
pub use ipm::{Factorization, IpmSettings, StructuredIpm};
pub use model_so::{read_loads, ModelSo, SoOptions, SoRun, SoWorkspace, FRAMES_PER_CHUNK};
/// The frames static optimization solves: the shared coordinate layer of
/// [`msk_mechanics::motion`] (its [`CoordinateOptions`](msk_mechanics::motion::CoordinateOptions) under the name
/// so's callers use).
pub use msk_mechanics::motion::{
    frames, CoordinateOptions as StateOptions, Frames, TargetAcceleration,
};
pub use output::{RunSettings, SoTables};
pub use problem::{
    Entry, FrameData, Problem, ProblemBuilder, Solution, Solver, SolverStatus, VarKind,
};
pub use records::{ForceRecords, RecordScratch};
pub use structure::{structure, Structure};
pub use system::{SoSystem, SoSystemBuilder};
