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
//! - Acceptance 6 (`cargo bench -p msk-scso`, idle 2-core machine, load
//!   0.9-1.4; SCSO over SO per frame in one run). SCSO's own cost is
//!   "SCSO alone" (`Workspace::so_reference` off, `--no-so-reference`):
//!   the thesis timed its SCSO runs against SO runs. gait2392 hips /
//!   cyclist lumbar (with reserves, msk-so's bench frames):
//!   - criterion, one frame after another: SO 92.7 us / 3.99 ms, SCSO
//!     alone 137.7 us / 5.67 ms: **1.49 / 1.42** (with the profiling
//!     build of the bench, `SCSO_BENCH_PROFILE=1`: 1.45);
//!   - whole trials as the CLIs run them on one thread: **1.45 / 1.46**;
//!   - frame by frame with the parts timed (a clock read per part, so a
//!     little high): 1.53 / 1.39. Parts (ms per frame): SO fill 0.074 /
//!     1.11, stability geometry 0.009 / 0.125, EW 0.003 / 0.002, SCSO
//!     solve 0.057 / 4.38 (4.2 / 16.1 factorizations per frame; SO's own
//!     solve is 0.024 / 3.02 with 2.2 / 13.1). gait2392's 44
//!     stability-infeasible frames per pass cost 0.202 ms against 0.117
//!     for the others (the relaxed solve with multipliers at the slack
//!     cost takes about 8 factorizations, and the check with the cap
//!     lifted is skipped on 90 of 176 by an earlier frame's ray).
//!   - With SO's reference solve as well (the CLI default: the stability
//!     file's SO columns), the frame is SO's plus SCSO's solve: 1.72-1.82
//!     / 2.04-2.11; SO's solve alone is 0.3 / 0.75 of an SO frame.
//!   - The relaxed problem's interior point in the same run: 4.8 / 3.2.
//!   - Earlier: 2.17 / 1.68 with an outer active set around whole dual
//!     solves (previous session, load 2.6-4), 4.6 / 2.55 with the
//!     interior point before that.
//!   - The cyclist without reserves (every frame the least-violating
//!     problem, nothing balances its floating pelvis; the dual fails at
//!     once and the interior point and clarabel take it): 1.42 alone.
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
