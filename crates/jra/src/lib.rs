//! # msk-jra: joint reaction analysis
//!
//! The force and moment each selected joint transmits, as OpenSim's
//! `JointReaction` analysis reports it (`OpenSim/Analyses/JointReaction.cpp`,
//! Simbody's `findMobilizerReactionOnBodyAtMInGround` /
//! `findMobilizerReactionOnParentAtFInGround`):
//!
//! - on the child body at the joint's child-frame origin M, or on the
//!   parent body at the parent-frame origin F (the opposite force, its
//!   moment shifted from M to F);
//! - including the generalized (mobility) forces that act on the joint
//!   (coordinate actuators, coordinate limit forces, MovingPathPoint
//!   terms), as Simbody's mobilizer reaction does;
//! - re-expressed (not shifted) in ground, a body, a joint offset frame, or
//!   the keyword `child`/`parent`, which mean the joint frame's **base
//!   body** (opensim-core#3426); the point of application is the frame
//!   origin as a station of the expressed-in frame.
//!
//! The reactions are the per-joint spatial forces of the recursive
//! Newton-Euler pass of [`msk_mechanics::dynamics::inverse_dynamics`], under
//! gravity, the model's passive forces, external loads and the actuator
//! forces of a force file (muscle tensions along their paths). The
//! accelerations are the coordinates' spline derivatives
//! ([`Accelerations::Kinematics`], the default of `--model` runs) or, as
//! OpenSim does, the forward dynamics of the applied forces, `M qddot =
//! tau_applied - bias`, with the constraints enforced
//! ([`Accelerations::ForwardDynamics`], the default with an AnalyzeTool
//! setup).
//!
//! With a force file, [`balance`] checks that the forces produce the
//! motion msk-jra computes and [`upstream`] that the settings recorded in
//! the file's header (msk-so's) are msk-jra's own.
//!
//! - [`selection`]: joints, bodies and frames resolved from names.
//! - [`actuators`]: the model's actuators, the force file, and the body
//!   and generalized forces each actuator applies.
//! - [`solver::JointReaction`]: the per-frame solver (allocation-free).
//! - [`constrained`]: forward dynamics with constraints (Lagrange multipliers).
//! - [`balance`]: the generalized forces the given forces leave unbalanced.
//! - [`upstream`]: the force file's recorded settings against msk-jra's.
//! - [`output`]: OpenSim's column labels and the spine helpers
//!   (resultant, compression and shear).
//! - [`tool`]: a whole trial from files (`msk-jra`), and the AnalyzeTool
//!   setup.

pub mod actuators;
pub mod balance;
pub mod constrained;
pub mod output;
pub mod selection;
pub mod solver;
pub mod tool;
pub mod upstream;

pub use actuators::{ActuatorForces, ActuatorSet};
pub use balance::{BalanceCheck, BalanceReport, CoordinateBalance};
pub use output::{Decompose, OutputOptions};
pub use selection::{ExpressFrame, ReactionKey};
pub use solver::{Accelerations, JointReaction, Reaction};

use std::path::PathBuf;

/// Why a joint reaction analysis could not run.
#[derive(Debug, thiserror::Error)]
pub enum JraError {
    /// A data or setup file could not be read or is malformed.
    #[error(transparent)]
    Format(Box<msk_formats::FormatError>),
    /// The model file could not be read.
    #[error(transparent)]
    Model(Box<msk_model::osim::OsimError>),
    /// The coordinates could not be turned into a motion.
    #[error(transparent)]
    Motion(Box<msk_mechanics::motion::MotionError>),
    /// The external loads could not be resolved.
    #[error(transparent)]
    Loads(Box<msk_mechanics::loads::LoadError>),
    /// A muscle path of the model is invalid.
    #[error(transparent)]
    Path(Box<msk_muscle::path::PathError>),
    /// An input file does not hold what the analysis needs.
    #[error("{}: {message}", path.display())]
    Input {
        /// The file at fault.
        path: PathBuf,
        /// What was found and what was expected.
        message: String,
    },
    /// The model cannot be analysed as it is (e.g. couplers that form a loop).
    #[error("{0}")]
    InvalidModel(String),
    /// A joint, body or frame name does not exist in the model.
    #[error("{0}")]
    Selection(String),
    /// The command line or settings are inconsistent.
    #[error("{0}")]
    Usage(String),
    /// An output could not be written (e.g. its directory not created).
    #[error("{}: {message}", path.display())]
    Output {
        /// The file or directory.
        path: PathBuf,
        /// What failed.
        message: String,
    },
    /// The computation failed (singular mass matrix, non-finite results).
    #[error("{0}")]
    Computation(String),
}

impl JraError {
    /// How the run ends ([`msk_cli`]): a failed computation or an output
    /// that could not be written is a failure, anything else bad input.
    pub fn exit(&self) -> msk_cli::Exit {
        match self {
            Self::Format(e) if matches!(**e, msk_formats::FormatError::Write { .. }) => {
                msk_cli::Exit::Failure
            }
            Self::Computation(_) | Self::Output { .. } => msk_cli::Exit::Failure,
            _ => msk_cli::Exit::BadInput,
        }
    }
}

impl From<msk_formats::FormatError> for JraError {
    fn from(e: msk_formats::FormatError) -> Self {
        Self::Format(Box::new(e))
    }
}

impl From<msk_model::osim::OsimError> for JraError {
    fn from(e: msk_model::osim::OsimError) -> Self {
        Self::Model(Box::new(e))
    }
}

impl From<msk_mechanics::motion::MotionError> for JraError {
    fn from(e: msk_mechanics::motion::MotionError) -> Self {
        Self::Motion(Box::new(e))
    }
}

impl From<msk_mechanics::loads::LoadError> for JraError {
    fn from(e: msk_mechanics::loads::LoadError) -> Self {
        Self::Loads(Box::new(e))
    }
}

impl From<msk_muscle::path::PathError> for JraError {
    fn from(e: msk_muscle::path::PathError) -> Self {
        Self::Path(Box::new(e))
    }
}
