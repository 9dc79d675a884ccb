//! # msk-rra: residual reduction as OpenSim's RRATool computes it
//!
//! The pelvis residuals that inverse dynamics leaves are reduced in two
//! steps (opensim-core `OpenSim/Tools/RRATool.cpp`, `RRATool::run`):
//!
//! 1. the average residuals of an inverse dynamics over the desired
//!    kinematics give a shift of one body's mass centre (the torso's) that
//!    removes the average residual moments MX and MZ, and a recommended
//!    mass change that would remove the average FY ([`residuals`]);
//! 2. on the adjusted model, computed-muscle-control tracking of the
//!    desired kinematics with the RRA actuators (residual forces and
//!    moments at the pelvis, coordinate actuators elsewhere) lets the
//!    kinematics deviate where the penalized residuals cannot follow
//!    ([`track`], `CMC::computeControls`, `ActuatorForceTarget`), under
//!    forward integration with the external loads ([`plant`]).
//!
//! Modules:
//!
//! - [`setup`]: the RRATool, CMC_TaskSet and ControlSet files.
//! - [`desired`]: padding, OpenSim's FIR low-pass and the tracking splines.
//! - [`plant`]: actuators, external loads, forward dynamics (CRBA + RNEA).
//! - [`qp`]: the bounded least squares of each control interval.
//! - [`track`]: the control loop and Merson integration.
//! - [`residuals`]: residual averages, mass-centre shift, mass recommendation.
//! - [`tool`]: the whole run from in-memory inputs; [`output`]: its files.
//!
//! RRATool runs one adjustment and one tracking pass; a further pass (as
//! the OpenSim documentation suggests doing by hand) is a second run on
//! the adjusted model and kinematics.

pub mod desired;
pub mod output;
pub mod plant;
pub mod qp;
pub mod residuals;
pub mod setup;
pub mod tool;
pub mod track;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RraError {
    /// Bad input or usage: files, settings or a model RRA cannot run on.
    #[error("{0}")]
    Input(String),
    /// A file could not be read or parsed.
    #[error(transparent)]
    Format(#[from] msk_formats::FormatError),
    /// A model could not be read.
    #[error(transparent)]
    Osim(#[from] msk_model::osim::OsimError),
    /// The external loads do not fit the model.
    #[error(transparent)]
    Loads(#[from] msk_mechanics::loads::LoadError),
    /// An XML file (tasks, constraints) is malformed.
    #[error(transparent)]
    Xml(#[from] msk_formats::xml::XmlError),
    /// The computation did not complete (diverging integration, control
    /// problem without a solution) or an output could not be written.
    #[error("{0}")]
    Failure(String),
}

impl RraError {
    /// Whether the error is bad input (exit 2) rather than a failed run (exit 1).
    pub fn is_input(&self) -> bool {
        !matches!(
            self,
            Self::Failure(_)
                | Self::Osim(msk_model::osim::OsimError::Write { .. })
                | Self::Format(msk_formats::FormatError::Write { .. })
        )
    }
}
