//! SCSO's solve (p = 2) on msk-so's dual active-set solver, with the
//! stability rows' multipliers confined to an interval.
//!
//! The relaxed problem (a slack of cost `c` per stability row: the exact
//! penalty) has the optimality conditions of SO plus, per stability row
//! with multiplier `v_k in [0, c]`: `v_k = 0` and the row met, or
//! `0 < v_k < c` and the margin at its level, or `v_k = c` and the margin
//! at or below it (the slack takes the deficit). These are the conditions
//! of SO's dual with the stability rows `G_k x = h_k`
//! ([`ScsoSystem::stability_eq`], `y_k = -v_k`) as equality rows whose
//! multipliers range over `[-c, 0]`, which msk-so's dual solver takes
//! directly ([`msk_so::DualActiveSet::set_multiplier_bounds`]): inside its
//! Newton iteration a row at 0 is not enforced, a row inside is enforced,
//! a row at `-c` has its multiplier's pull kept and its deficit left to
//! the slack, and rows move between these states as the gradient asks. So
//! one dual solve gives the relaxed optimum, and its multipliers (the rows'
//! states with them) carry over to the next frame, where they rarely
//! change.
//!
//! With `c` infinite the same solve is SCSO itself: where stability
//! cannot be met the dual is unbounded and the multiplier limit stops it
//! (the check of a frame whose deficits are too small to prove
//! infeasibility, see [`ScsoSystem::penalty_bound`]). A solve that does
//! not finish is reported as not solved; the caller then takes the
//! relaxed problem to the interior point.

use msk_so::{DualActiveSet, DualSettings, FrameData, FrameOutcome, FrameStatus, Solution};
use msk_so::{SoError, Solver, SolverStatus};

use crate::system::ScsoSystem;

/// Multiplier limit of the dual solves relative to the slack cost: where
/// stability cannot be met with the cap lifted, the dual is unbounded and
/// the stability multipliers pass the cap long before msk-so's default
/// limit.
const LIMIT_PER_CAP: f64 = 100.0;

/// Newton iterations of one dual solve: a frame whose rows all change
/// state from SO's start takes about twice a warm SO frame's.
const MAX_ITERATIONS: u32 = 100;

/// Relative tolerance of the dual solves on the enforced rows (msk-so's
/// default is 1e-12). With stability multipliers at the slack cost (1e4)
/// SO's multipliers reach 1e4-1e5 and the residual's rounding floor is 3
/// to 20 times 1e-12 (gait2392's stability-infeasible hip frames), so at
/// 1e-12 those solves ended in steps that could not reduce it (a third of
/// gait2392's SCSO solve time). 1e-11 of the largest joint moment (7e-9
/// N m on gait2392) is still far inside the rows' own tolerance
/// ([`crate::evaluate::ROW_TOLERANCE`], 1e-9 of `1 + |EW|`).
const TOLERANCE: f64 = 1e-11;

/// Relative residual of the enforced rows at which a solve that stalled
/// is taken as solved. With multipliers at the slack cost (1e4) SO's
/// multipliers grow to 1e3-1e4 and msk-so's dual stalls at its rounding
/// floor above its 1e-12 tolerance (gait2392's stability-infeasible hip
/// frames: margins met to 1e-8).
const STALL_ACCEPT: f64 = 1e-9;

/// Infeasibility rays kept for [`StabilityActiveSet::ray_proves_infeasible`]
/// (the most recent ones). On gait2392's hips one ray proves 103 of the 176
/// stability-infeasible frames of four passes, 4 rays 116, 8 rays 138;
/// each test is two passes over the columns, and from 2 to 8 rays the time
/// per frame is the same to 1%.
const RAYS: usize = 4;

/// Where a frame's solve starts.
#[derive(Debug, Clone, Copy)]
pub enum Start<'a> {
    /// The previous frame's multipliers.
    Previous,
    /// SO's solution of the same frame: its multipliers, the stability
    /// ones 0.
    So(&'a Solution),
}

/// The dual solver of SCSO's problem and its scratch (one per thread).
pub struct StabilityActiveSet {
    dual: DualActiveSet,
    frame: FrameData,
    sol: Solution,
    /// Multiplier bounds per row of [`ScsoSystem::stability_eq`] (SO's
    /// rows free, the stability rows `[0, c]` on `v`).
    bounds: Vec<(f64, f64)>,
    /// `y` of the last relaxed solve: the next frame's start after a
    /// solve with the cap lifted.
    last_y: Vec<f64>,
    /// Row scratch of the dual problem.
    resid: Vec<f64>,
    /// SO's rows (the stability rows follow).
    me: usize,
    /// Whether the dual's multipliers are a start.
    warm: bool,
    /// The direction along which the last failed solve with the cap
    /// lifted found the dual unbounded (see
    /// [`StabilityActiveSet::ray_proves_infeasible`]), when there is one.
    rays: Vec<Vec<f64>>,
    /// Rays kept (at most [`RAYS`]), and the slot the next one takes.
    n_rays: usize,
    next_ray: usize,
}

impl StabilityActiveSet {
    /// The solver for `system`'s SCSO problem (p = 2).
    pub fn new(system: &ScsoSystem<'_>) -> Result<Self, SoError> {
        let p = &system.stability_eq;
        let settings = DualSettings {
            multiplier_limit: LIMIT_PER_CAP * system.penalty,
            max_iterations: MAX_ITERATIONS,
            tolerance: TOLERANCE,
        };
        let k = system.spec.rows.len();
        let m = p.eq_rows.len();
        Ok(Self {
            dual: DualActiveSet::new(p, settings)?,
            frame: p.frame(),
            sol: Solution::new(p),
            bounds: vec![(f64::NEG_INFINITY, f64::INFINITY); m],
            last_y: vec![0.0; m],
            resid: vec![0.0; m],
            me: m - k,
            warm: false,
            rays: vec![vec![0.0; m]; RAYS],
            n_rays: 0,
            next_ray: 0,
        })
    }

    /// Forget the start (a chunk's first frame).
    pub fn reset(&mut self) {
        self.warm = false;
        self.dual.reset();
    }

    /// Whether the next frame can start from this one.
    pub fn is_warm(&self) -> bool {
        self.warm
    }

    /// Solve the filled `scso` frame with slack cost
    /// `cap` (infinite: SCSO itself) from `start` (taken only when there
    /// is no warm start or it is [`Start::So`]) into `out` (a
    /// [`FrameOutcome`] of `system.scso`: `v` the stability multipliers);
    /// whether it solved. With `cap` infinite the dual's start is restored
    /// afterwards, so the next frame starts from the relaxed solve's.
    pub fn solve(
        &mut self,
        system: &ScsoSystem<'_>,
        scso: &FrameData,
        cap: f64,
        start: Start<'_>,
        out: &mut FrameOutcome,
    ) -> bool {
        system.eq_frame(scso, &mut self.frame);
        let me = self.me;
        match start {
            Start::So(so) => {
                self.last_y[..me].copy_from_slice(&so.y);
                self.last_y[me..].fill(0.0);
                self.dual.warm_start(&self.last_y, &[]);
            }
            Start::Previous if !self.warm => self.dual.reset(),
            Start::Previous => {}
        }
        for b in &mut self.bounds[me..] {
            *b = (-cap, 0.0);
        }
        let uncapped = cap.is_infinite();
        let solved = self.dual.set_multiplier_bounds(&self.bounds).is_ok()
            && self.dual.solve(&self.frame, &mut self.sol).is_ok()
            && self.accept(system, cap);
        out.iterations = self.sol.iterations;
        if solved {
            self.write(system, scso, out);
        }
        if uncapped {
            let slot = &mut self.rays[self.next_ray];
            if !solved && self.dual.infeasibility_ray(slot) {
                self.n_rays = (self.n_rays + 1).min(RAYS);
                self.next_ray = (self.next_ray + 1) % RAYS;
            }
            self.dual.warm_start(&self.last_y, &[]);
        } else {
            if solved {
                self.last_y.copy_from_slice(&self.sol.y);
            }
            self.warm = solved;
        }
        solved
    }

    /// Whether the ray of an earlier frame's failed check proves the
    /// frame of the last (capped, solved) solve stability-infeasible: the
    /// dual with the cap lifted rises without bound from that solve's
    /// multipliers along it (one pass over the columns, no
    /// factorization; [`msk_so::DualActiveSet::proves_infeasible`]).
    /// Consecutive infeasible frames share their ray more often than not
    /// (gait2392's hip frames), and each one it proves saves the check's
    /// solve.
    pub fn ray_proves_infeasible(&mut self) -> bool {
        if self.n_rays == 0 || !self.warm {
            return false;
        }
        let me = self.me;
        for b in &mut self.bounds[me..] {
            *b = (f64::NEG_INFINITY, 0.0);
        }
        let proven = self.dual.set_multiplier_bounds(&self.bounds).is_ok()
            && self.rays[..self.n_rays]
                .iter()
                .any(|ray| self.dual.proves_infeasible(&self.frame, &self.last_y, ray));
        if proven {
            // As after a check by a solve: the next frame starts here.
            self.dual.warm_start(&self.last_y, &[]);
        }
        proven
    }

    /// Whether the last dual solve is an answer: solved, or stalled at
    /// the rounding floor ([`STALL_ACCEPT`]).
    fn accept(&mut self, system: &ScsoSystem<'_>, cap: f64) -> bool {
        match self.sol.status {
            SolverStatus::Solved => true,
            SolverStatus::MaxIterations => {
                let ok = self.enforced_residual(system, cap) <= STALL_ACCEPT;
                if ok {
                    self.sol.status = SolverStatus::Solved;
                }
                ok
            }
            _ => false,
        }
    }

    /// `max |b - A x|` over the enforced rows (SO's, and the stability
    /// rows whose multiplier is strictly inside `(0, cap)`) relative to
    /// `max(1, max |b|)`.
    fn enforced_residual(&mut self, system: &ScsoSystem<'_>, cap: f64) -> f64 {
        let me = self.me;
        let p = &system.stability_eq;
        p.eq_product(&self.frame, &self.sol.x, &mut self.resid);
        let mut worst: f64 = 0.0;
        for (r, (ax, b)) in self.resid.iter().zip(&self.frame.b).enumerate() {
            let v = -self.sol.y[r];
            if r < me || (v > 0.0 && v < cap) {
                worst = worst.max((b - ax).abs());
            }
        }
        worst / self.frame.b.iter().fold(1.0f64, |a, b| a.max(b.abs()))
    }

    /// The dual's answer as the SCSO problem's.
    fn write(&self, system: &ScsoSystem<'_>, scso: &FrameData, out: &mut FrameOutcome) {
        let me = self.me;
        let s = &mut out.solution;
        s.x.copy_from_slice(&self.sol.x);
        s.y.copy_from_slice(&self.sol.y[..me]);
        for (v, y) in s.v.iter_mut().zip(&self.sol.y[me..]) {
            *v = -y;
        }
        s.z_lower.copy_from_slice(&self.sol.z_lower);
        s.z_upper.copy_from_slice(&self.sol.z_upper);
        s.status = SolverStatus::Solved;
        s.iterations = self.sol.iterations;
        out.status = FrameStatus::Solved;
        out.main_status = SolverStatus::Solved;
        out.main_iterations = out.iterations;
        system.scso.eq_product(scso, &s.x, &mut out.violation);
        let mut worst: f64 = 0.0;
        for (r, b) in out.violation.iter_mut().zip(&scso.b) {
            *r = b - *r;
            worst = worst.max(r.abs());
        }
        out.residual = worst / scso.b.iter().fold(1.0f64, |a, b| a.max(b.abs()));
    }
}
