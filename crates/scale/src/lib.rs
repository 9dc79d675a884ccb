//! # msk-scale: scaling a generic model to a subject
//!
//! OpenSim's ScaleTool (`shared/methods/opensim_notes.md` sections 1.5.4,
//! 2.8, 3.7): the GenericModelMaker (model and marker set), the
//! ModelScaler (scaling order of measurements and manual scales,
//! marker-pair measurements on the static trial, target mass with or
//! without the mass distribution preserved) and the MarkerPlacer (IK on
//! the averaged static pose, unfixed markers moved to the observations),
//! plus mass-only scaling for population studies.
//!
//! - [`scale_set`]: the per-frame scale factors and their XML.
//! - [`measure`]: measurement scale factors from marker pairs.
//! - [`apply`]: `Model::scale` (geometry, inertia, mass, muscle lengths).
//! - [`markers`]: marker-set files.
//! - [`placer`]: marker placement; [`assembler`]: its static pose as
//!   Simbody's Assembler solves it, with [`lbfgsb`] and [`lbfgs`]
//!   (SimTKmath's L-BFGS-B and L-BFGS) for assemblies without constraint
//!   errors and [`ipopt`] (the IPOPT bundled in SimTKmath) for those with
//!   couplers, locked or prescribed coordinates; [`states`]: the static
//!   pose as the MarkerPlacer's states file.
//! - [`tool`]: the whole run and its outputs; [`cli`]: `msk-scale`.
//!
//! ```no_run
//! use msk_scale::tool::{run_setup_file, ToolOptions};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let options = ToolOptions { out_dir: Some("out".into()), ..Default::default() };
//! let run = run_setup_file("subject01_Setup_Scale.xml".as_ref(), &options)?;
//! run.write()?;
//! # Ok(()) }
//! ```
//!
//! Differences from OpenSim: a measurement naming a marker missing from
//! the model or the trial is an error (OpenSim skips the measurement);
//! marker pairs average the frames where both markers are present; the
//! default pose satisfies coupler constraints by setting dependents from
//! independents (OpenSim assembles it, which gives the same pose when the
//! defaults already satisfy them); the static-pose states are written to
//! round-trip exactly (OpenSim prints 8 decimals). The static pose is
//! solved as OpenSim's assembler solves it, so that the markers are
//! placed where OpenSim places them; weld and point constraints are not
//! replayed, and for a model with them (or a path of IPOPT the replay
//! does not take, such as its restoration phase) the pose is the exact
//! optimum, with a warning.

pub mod apply;
pub mod assembler;
pub mod cli;
pub mod error;
pub mod ipopt;
pub mod lbfgs;
pub mod lbfgsb;
pub mod markers;
pub mod measure;
pub mod placer;
pub mod scale_set;
pub mod states;
pub mod tool;

pub use error::ScaleError;
pub use scale_set::{ScaleSet, SegmentScale};
