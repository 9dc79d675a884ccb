//! # msk-scso: stability-constrained static optimization
//!
//! Static optimization ([`msk_so`]) with one more family of linear
//! inequality rows (thesis chapter 3, appendix A-SI.1; Potvin and Brown
//! 2005): at every selected joint axis the muscles' geometric stability
//! must exceed the external work,
//!
//! ```text
//! S_u = sum_m GS_m F_m - EW_u >= level_u,   F_m = a_m F_opt,m
//! GS_m = (A_perp . B_perp - r_u^2) / l_m + q_m r_u^2 / L_m
//! EW_u = sum over included loads of (F.u)(u.d) - F.d
//! ```
//!
//! - [`geometry`]: GS and EW, which path points are A and B, how l is
//!   measured, and the inclusion algorithm (figure A.1).
//! - [`spec`]: the selected joint axes, levels and stiffness coefficients.
//! - [`system`]: the SO, SCSO and least-violating problems of a model,
//!   declared once with [`msk_so::SoSystemBuilder`].
//! - [`evaluate`]: one frame: inverse dynamics, paths, GS, EW, solves.
//! - [`run`]: whole trials and the result tables.
//! - [`cli`]: the `msk-scso` command.

pub mod cli;
pub mod error;
pub mod evaluate;
pub mod geometry;
pub mod run;
pub mod spec;
pub mod system;

pub use error::ScsoError;
pub use evaluate::{ScsoStatus, Workspace};
pub use geometry::{Axis, AxisFrame};
pub use spec::{StabilityRow, StabilitySpec};
pub use system::ScsoSystem;
