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
//! - [`solvers`]: which solver takes the SCSO and relaxed problems (msk-so's
//!   dual active-set solver when it takes them, else the structured
//!   interior point, clarabel last) and where the solve starts
//!   ([`WarmStart`]: SO's multipliers of the same frame, or the previous
//!   frame).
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
//!   (SO reused), and forced through the solver 6.4e-11 (arm26), 1.2e-12
//!   (trunk), 3.4e-6 (gait2392, glut_min1_r at a = 0.010; SO's own IPM and
//!   clarabel differ by 2.0e-6 there).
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
//!   load 4 to 7: figures vary by 20-40% between runs). A frame whose SO
//!   solution violates a row costs one solve of the stability-relaxed
//!   problem (exact penalty; see [`system::ScsoSystem::penalty_bound`]
//!   for why a slack above `max cost / penalty` proves infeasibility),
//!   clarabel only when that does not finish. Where the time goes
//!   (`Workspace::profile`, ms per frame, gait2392 / cyclist with
//!   reserves): SO fill 0.076 / 2.1-2.9, stability geometry 0.009 / 0.22-0.32
//!   (0.020 / 0.20 when SCSO evaluated every crossing path a second
//!   time), EW 0.005 / 0.004 (0.008 before EW was taken once per joint),
//!   SO's reference solve 0.031 / 8.3, the relaxed solve 0.36 / 16-24
//!   (structured interior point, 25 / 26 iterations). msk-so's dual
//!   active-set solver made SO's own frame 0.10 / 11 ms (from 0.23 / 29
//!   with the interior point), so the ratios rose: SCSO over SO, timed
//!   pass / criterion, gait2392 hips 4.7 / 4.7, cyclist lumbar 3.2 / 2.3;
//!   SCSO alone (`Workspace::so_reference` off) 4.4 / 5.8 and 1.8 / 1.9;
//!   whole trials as the CLIs run them, one thread: 4.7 and 2.9 (alone
//!   4.3 and 2.3). Meeting 1.5 needs the relaxed solve at about SO's own
//!   solve cost: msk-so's dual solver with inequality rows and penalized
//!   slacks (its phase 2), which [`solvers`] takes as soon as
//!   `DualActiveSet::new` accepts these problems, warm-started from SO's
//!   multipliers ([`WarmStart::So`]) or the previous frame. The cyclist
//!   without reserves (every frame the least-violating problem: no
//!   activations balance its floating pelvis) is kept as a third bench
//!   case: 2.2 (alone 1.4-1.75).
//!
//! - `tools/bench/bench.sh` lifting row (stoop_natural, 697 frames, L5/S1
//!   to L1/L2 x and z, q = 5): SO violates stability in 576 frames, SCSO
//!   meets every row in every frame.

pub mod cli;
pub mod dual_box;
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
