//! # msk-uncertainty: how sure is the L5/S1 estimate?
//!
//! A whole msk trial runs in seconds, so its spinal loads can be reported
//! with their uncertainty: the trial's chain (IK, hand loads, SO, JRA,
//! time normalization) runs in process ([`chain`]) many times over inputs
//! drawn from documented spreads ([`sources`]), and the outputs are
//! distributions instead of single curves ([`mc`], [`stats`], [`output`]):
//! per point of the cycle the median and the 2.5/25/75/97.5 % bands of
//! the L5/S1, L4/L5 and L1/L2 compression and shear; each peak's
//! distribution, 95 % interval and probability of exceeding 3400 N; and
//! the first-order and total Sobol indices of every source (Saltelli
//! 2010, Jansen 1999).
//!
//! Results depend on the seed only: each run's streams are keyed by the
//! seed, its row and matrix ([`rng`]), never by the thread running it.

pub mod chain;
pub mod mc;
pub mod output;
pub mod rng;
pub mod sources;
pub mod stats;

/// Why a run or the stage failed.
#[derive(Debug, thiserror::Error)]
pub enum UncertaintyError {
    /// A data file could not be read or written.
    #[error(transparent)]
    Format(#[from] msk_formats::FormatError),
    /// The model could not be read.
    #[error(transparent)]
    Osim(#[from] msk_model::osim::OsimError),
    /// Inverse kinematics failed.
    #[error("IK: {0}")]
    Ik(#[from] msk_ik::IkError),
    /// The motion cycle or the hand loads failed.
    #[error("EHF&M: {0}")]
    Ehfm(#[from] msk_ehfm::EhfmError),
    /// The plates could not be filtered.
    #[error("plates: {0}")]
    Filter(#[from] msk_id::filter_loads::FilterLoadsError),
    /// The coordinates could not be processed.
    #[error(transparent)]
    Motion(#[from] msk_mechanics::motion::MotionError),
    /// Static optimization failed.
    #[error("SO: {0}")]
    So(#[from] msk_so::SoError),
    /// Stability-constrained SO failed.
    #[error("SCSO: {0}")]
    Scso(#[from] msk_scso::ScsoError),
    /// The joint reaction analysis failed.
    #[error("JRA: {0}")]
    Jra(#[from] msk_jra::JraError),
    /// Time or body-weight normalization failed.
    #[error(transparent)]
    Normalize(#[from] msk_normalize::NormalizeError),
    /// A plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] msk_plot::PlotError),
    /// An output would replace an input.
    #[error(transparent)]
    Output(#[from] msk_cli::OutputClash),
    /// Bad input or usage.
    #[error("{0}")]
    Input(String),
    /// A computation failed.
    #[error("{0}")]
    Computation(String),
}

impl UncertaintyError {
    /// How the binary ends ([`msk_cli`]).
    pub fn exit(&self) -> msk_cli::Exit {
        match self {
            Self::Input(_) | Self::Output(_) => msk_cli::Exit::BadInput,
            Self::Format(msk_formats::FormatError::Write { .. }) => msk_cli::Exit::Failure,
            Self::Format(_) | Self::Osim(_) => msk_cli::Exit::BadInput,
            Self::Ehfm(e) => e.exit(),
            _ => msk_cli::Exit::Failure,
        }
    }
}
