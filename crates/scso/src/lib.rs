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
//! - Acceptance 6 (`cargo bench -p msk-scso`, shared 2-core machine;
//!   figures vary by 20-40% between runs). A frame whose SO solution
//!   violates a row costs one solve of the stability-relaxed problem
//!   (exact penalty; see [`system::ScsoSystem::penalty_bound`] for why a
//!   slack above `max cost / penalty` proves infeasibility), clarabel only
//!   when that does not finish. Timed pass at load 1.7-2.3, ms per frame,
//!   gait2392 hips / cyclist lumbar (with reserves, msk-so's bench
//!   frames): SO 0.100 / 5.06 (msk-so's dual active-set solver, warm; it
//!   was 0.23 / 29 with the interior point). SCSO's parts
//!   (`Workspace::profile`): SO fill 0.075 / 1.16, stability geometry
//!   0.009 / 0.126 (0.020 / 0.20 when SCSO evaluated every crossing path a
//!   second time), EW 0.005 / 0.003 (0.008 before EW was taken once per
//!   joint), SO's reference solve 0.032 / 3.9, the relaxed solve 0.369 /
//!   11.9 (structured interior point, 25 / 26 iterations). Ratios SCSO
//!   over SO: frame by frame 4.9 / 3.4, SCSO alone
//!   (`Workspace::so_reference` off) 4.6 / 2.55; whole trials as the
//!   CLIs run them on one thread 4.6 / 3.2 (alone 4.3 / 2.5). The cyclist
//!   without reserves (every frame the least-violating problem: nothing
//!   balances its floating pelvis; the case earlier sessions benched):
//!   2.3 (alone 1.4). Before this session's changes, with the interior
//!   point for SO too: 2.5-2.9 / 1.9-2.2 (alone 1.9-2.3 / 1.25-1.6). The
//!   1.5 target needs the relaxed solve at about SO's own warm solve
//!   cost. `--solver dual` ([`dual_box`]: exact, 4 to 9 iterations on
//!   gait2392's stable frames from SO's multipliers) is no faster yet:
//!   stability-infeasible frames (multipliers at their cap) exhaust it and
//!   go on to the interior point, and on the cyclist it takes 37
//!   iterations (ratios 5.1-5.3 / 4.2-4.5). [`solvers`] takes msk-so's
//!   dual solver for these problems as soon as it handles penalized
//!   slacks exactly.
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
