//! # msk-ehfm: the five hand-load modelling approaches
//!
//! External hand forces and moments (EHF&M) during box lifting, modelled
//! the five ways of thesis chapter 4.3.4 (Akhavanfar et al.), each a
//! function that writes the files the later stages (IK, ID, SO, JRA) read:
//!
//! - [`cycle`]: the motion cycle (thesis 6.3.4.1, figure 4.1): the instants
//!   the load starts and stops moving, from hand accelerations crossing a
//!   threshold (0.6 m/s^2), and the pre-handling, handling and
//!   post-handling phases.
//! - [`onset`]: load on and off refined by a hinge model of the start
//!   from rest fitted to the raw hand markers (no smoothing bias).
//! - [`approach1`]: a gravity-oriented half-load on each hand during
//!   handling, as ExternalLoads merged with the force plates (4.3.4.1).
//! - [`approach2`]: half the box mass added to each hand (4.3.4.2) and the
//!   implied hand force `-m/2 (a_hand - g)` (B-SI.7).
//! - [`welded`]: approaches 3 and 4 (4.3.4.3, 4.3.4.4): two half-box
//!   bodies welded to the hands (equations 4.4, 4.5), with or without the
//!   WeldConstraint between the halves.
//! - [`weld_frame`]: the welds from the whole handling phase
//!   (`--weld-average`): the IK frame whose welds fit approach-3 IK best.
//! - [`approach5`]: the box alone on a free joint, the wrench its centre of
//!   mass needs (equations 4.8, 4.9 plus the gyroscopic term), the handle
//!   forces and centres of pressure ([`handles`], equation 4.10), a forward
//!   simulation of the box without feedback (B-SI.4), and ExternalLoads
//!   applying the opposite forces to the hands (4.3.4.5).
//! - [`compare`]: the approaches side by side on a trial: peaks, equation
//!   4.11 against approach 1, pelvis residual RMS, the spread (4.4).
//! - [`agreement`]: the approaches across tasks: ICC(A,1) of the maximum
//!   and mean reaction (4.4.1), y = a x trend lines against a reference
//!   approach (D-SI.6), table D.2's largest slope and adjusted safe limit.
//! - [`boxspec`]: the box (mass, size, handles, markers) and its pose from
//!   markers.
//! - [`trial`]: a trial loaded for the approaches (model, markers, motion
//!   cycle), approach 3 and 4's welded models, the handling window of a
//!   phases file: what the binary and in-process chains share.

pub mod agreement;
pub mod approach1;
pub mod approach2;
pub mod approach5;
pub mod boxspec;
pub mod compare;
pub mod cycle;
pub mod handles;
pub mod loads;
pub mod onset;
pub mod trial;
pub mod weld_frame;
pub mod welded;

use std::path::PathBuf;

/// Why an approach could not run.
#[derive(Debug, thiserror::Error)]
pub enum EhfmError {
    /// A data file could not be read or written.
    #[error(transparent)]
    Format(#[from] msk_formats::FormatError),
    /// A model could not be read or written.
    #[error(transparent)]
    Model(#[from] msk_model::osim::OsimError),
    /// An input lacks something the approach needs (named in the message).
    #[error("{}: {message}", source_name.display())]
    Input {
        /// The file (or model) at fault.
        source_name: PathBuf,
        /// What is missing and what was expected.
        message: String,
    },
    /// An output would replace one of the run's inputs (bad input).
    #[error(transparent)]
    Output(#[from] msk_cli::OutputClash),
    /// Inverse kinematics of the box failed.
    #[error(transparent)]
    Ik(#[from] msk_ik::IkError),
    /// The computation failed (no feasible handle forces, non-finite values).
    #[error("{0}")]
    Computation(String),
}

impl EhfmError {
    /// A bad-input error about `source`.
    pub fn input(source: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::Input {
            source_name: source.into(),
            message: message.into(),
        }
    }

    /// How the run ends ([`msk_cli`]): a failed computation or an output
    /// that could not be written is a failure, anything else bad input.
    pub fn exit(&self) -> msk_cli::Exit {
        match self {
            Self::Computation(_)
            | Self::Format(msk_formats::FormatError::Write { .. })
            | Self::Model(msk_model::osim::OsimError::Write { .. }) => msk_cli::Exit::Failure,
            Self::Ik(e) if !e.is_bad_input() => msk_cli::Exit::Failure,
            _ => msk_cli::Exit::BadInput,
        }
    }
}
