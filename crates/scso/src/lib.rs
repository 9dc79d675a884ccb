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
//! - [`system`]: msk-so's [`msk_so::ModelSo`] (SO's rows, actuators,
//!   constraint forces) and the SCSO and least-violating problems that
//!   extend its pattern without reordering it.
//! - [`evaluate`]: one frame: msk-so fills the SO rows and hands each
//!   evaluated muscle path to the GS computation
//!   ([`msk_so::ModelSo::fill_with`]: one path evaluation per muscle), EW
//!   from the same kinematics, and the solves (SO's solution is reused
//!   when it already meets every row: exact, SO's optimum is then SCSO's).
//!   [`Workspace::profile`] times each part ([`PartTimes`]).
//! - [`solvers`]: which solver takes a frame (for p = 2 msk-so's dual
//!   solver with bounded stability multipliers by default and with
//!   `--solver dual`; the relaxed problem's
//!   structured interior point when it does not finish or with `--solver
//!   structured`; clarabel last) and where the solve starts
//!   ([`WarmStart`]: SO's solution of the same frame, or the previous
//!   frame).
//! - [`active_set`]: the relaxed problem as SO's dual with the stability
//!   rows' multipliers confined to `[0, c]`
//!   ([`msk_so::DualActiveSet::set_multiplier_bounds`]): each row slack,
//!   enforced, or capped at the slack cost, decided inside msk-so's Newton
//!   iteration; the relaxed problem's exact optimum in one solve, warm
//!   from frame to frame. A frame whose small deficit does not prove
//!   stability unreachable is checked with the cap lifted, unless an
//!   earlier frame's infeasibility ray proves it
//!   ([`msk_so::DualActiveSet::proves_infeasible`]).
//! - [`run`]: whole trials and the result tables. The solvers' warm starts
//!   are reset at the frames where msk-so's `ModelSo::run` starts a chunk
//!   (every `FRAMES_PER_CHUNK`), so SO's reference solves are msk-so's own
//!   (acceptance 1 exact with warm-started SO).
//! - [`cli`]: the `msk-scso` command (msk-so's options, `--setup`
//!   included, plus the stability options).
//!
//! Results against the thesis (acceptance figures, timings) are produced
//! by the tests under `tests/` and `cargo bench -p msk-scso`.

pub mod active_set;
pub mod cli;
pub mod error;
pub mod evaluate;
pub mod geometry;
pub mod run;
pub mod solvers;
pub mod spec;
pub mod system;

pub use error::ScsoError;
pub use evaluate::{PartTimes, ScsoStatus, Workspace};
pub use geometry::{Axis, AxisFrame};
pub use solvers::WarmStart;
pub use spec::{StabilityRow, StabilitySpec};
pub use system::ScsoSystem;
