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
//! - [`solvers`]: which solver takes a frame (for p = 2 the outer active
//!   set by default and with `--solver dual`; the relaxed problem's
//!   structured interior point when it does not finish or with `--solver
//!   structured`; clarabel last) and where the solve starts
//!   ([`WarmStart`]: SO's solution of the same frame, or the previous
//!   frame).
//! - [`active_set`]: an outer active set on the few stability rows
//!   (inactive, enforced, or multiplier capped at the slack cost) over
//!   msk-so's dual active-set solver with pinned multipliers
//!   ([`msk_so::DualActiveSet::set_fixed_multipliers`]): the relaxed
//!   problem's exact optimum, warm from frame to frame.
//! - [`run`]: whole trials and the result tables. The solvers' warm starts
//!   are reset at the frames where msk-so's `ModelSo::run` starts a chunk
//!   (every `FRAMES_PER_CHUNK`), so SO's reference solves are msk-so's own
//!   (acceptance 1 exact with warm-started SO).
//! - [`cli`]: the `msk-scso` command (msk-so's options, `--setup`
//!   included, plus the stability options).
//!
//! ## Results (tests under `tests/`, bench under `benches/`)
//!
//! - Acceptance 1: with no rows, activations equal msk-so's exactly (0.0)
//!   on arm26 (61 frames), gait2392 with its residuals (151 frames) and
//!   the trunk fixture; with every row present at level -1e6 also 0.0
//!   (SO reused), and forced through the solver 3.8e-11 (arm26), 1.2e-12
//!   (trunk), 2.8e-6 (gait2392, flex_hal_l at a = 0.0101, the interior
//!   point's precision near a bound against SO's exact dual solution, with
//!   `--solver structured`; the default's outer active set is exact).
//! - Simulation 1, t = 4 (upright, 10 deg twist) is beyond the trunk
//!   fixture's muscles for SO itself (Farkas certificate in
//!   `tests/twisted_upright.rs`; 2.6 N m unbalanced): SCSO reports it
//!   EquilibriumInfeasible, status 2.
//! - Acceptance 5, hips x and z, q = 15, gait2392 walk (151 frames): SO
//!   violates hip stability in all 151 frames (hip_r_x 102, hip_r_z 149,
//!   hip_l_x 87, hip_l_z 120); SCSO meets every row in 107 frames, 44 are
//!   stability-infeasible (hip z in stance; least-violating, moments
//!   balanced). Mean activations rise most in the hip flexors and
//!   adductors (iliacus_r 0.148 -> 0.680, psoas_r 0.162 -> 0.658,
//!   rect_fem_r 0.035 -> 0.499, add_long_r 0.032 -> 0.466); the sum of
//!   mean muscle activations goes 7.54 -> 22.13.
//! - Acceptance 6 (`cargo bench -p msk-scso`, shared 2-core machine,
//!   load 2.6-4.0 for the figures below; they vary by 20-40% between
//!   runs). A frame whose SO solution violates a row goes to the outer
//!   active set ([`active_set`]); the relaxed problem's interior point
//!   (then clarabel) only when that does not finish. Timed pass, ms per
//!   frame, gait2392 hips / cyclist lumbar (with reserves, msk-so's bench
//!   frames): SO 0.118 / 4.26 (msk-so's dual, warm). SCSO's parts
//!   (`Workspace::profile`): SO fill 0.075 / 1.14, stability geometry
//!   0.009 / 0.124, EW 0.005 / 0.003, SO's reference solve 0.032 / 2.97,
//!   SCSO solve 0.098 / 5.76 with the outer active set (1.42 / 1.89 outer
//!   iterations, 6.0 / 20.5 inner factorizations per frame; no frame left
//!   to the interior point, the 44 stability-infeasible gait2392 frames
//!   included) against 0.37 / 12-17 with the relaxed problem's interior
//!   point (25 / 26 iterations) in the same run. Ratios SCSO over SO,
//!   frame by frame: 1.87 / 2.42 (interior point 4.16 / 4.07), SCSO alone
//!   (`Workspace::so_reference` off) 2.17 / 1.68 (3.87 / 3.31); criterion
//!   2.10 / 2.66 (alone 1.70 / 1.83); whole trials as the CLIs run them on
//!   one thread 2.18 / 2.26 (alone 1.91 / 1.71). Before the active set
//!   (previous session, load 1.7-2.3): 4.9 / 3.4 (alone 4.6 / 2.55). The
//!   1.5 target is not met yet: the cyclist's inner solves take 20 warm
//!   factorizations per frame against SO's 13, and SO's reference solve
//!   is itself 0.3 / 0.7 of an SO frame. The cyclist without reserves
//!   (every frame the least-violating problem: nothing balances its
//!   floating pelvis, so the active set fails at once and the interior
//!   point and clarabel take it): 2.05 (alone 1.21).
//!
//! - `tools/bench/bench.sh` lifting row (stoop_natural, 697 frames, L5/S1
//!   to L1/L2 x and z, q = 5): SO violates stability in 576 frames, SCSO
//!   meets every row in every frame.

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
