//! SCSO's solve as an outer active set on its few stability rows over
//! msk-so's dual active-set solver (p = 2).
//!
//! The relaxed problem (a slack of cost `c` per stability row: the exact
//! penalty) has the optimality conditions of SO plus, per stability row
//! with multiplier `v_k in [0, c]`: `v_k = 0` and the row met, or
//! `0 < v_k < c` and the margin at its level, or `v_k = c` and the margin
//! at or below it (the slack takes the deficit). So each row is in one of
//! three states, and with the states known the problem is SO with some
//! rows added as equalities and some multipliers pinned
//! ([`msk_so::DualActiveSet::set_fixed_multipliers`] on
//! [`ScsoSystem::stability_eq`], where a stability row `G_k x = h_k` has
//! `y_k = -v_k`):
//! - `Inactive`: `v_k = 0` pinned (row not enforced);
//! - `Active`: the row enforced as an equality, `v_k` free;
//! - `Capped`: `v_k = c` pinned (row not enforced: stability unreachable
//!   there, the slack takes the deficit).
//!
//! After each inner solve: an `Active` row with `v < 0` becomes
//! `Inactive`, with `v > c` `Capped`; an `Inactive` row the solution
//! violates, or a `Capped` one whose margin exceeds its level, becomes
//! `Active`; an inner solve that fails (a row that cannot be met as an
//! equality makes the dual unbounded) caps the `Active` row with the
//! largest multiplier, or else the largest deficit. No change: the
//! conditions above hold, and the answer is the relaxed problem's
//! optimum (the same point as the interior point's, exactly). The states
//! and the dual's multipliers carry over to the next frame, where they
//! rarely change. More than [`MAX_OUTER`]`(k)` outer iterations, or a
//! failure with no row to cap, is reported as not solved (the caller
//! then takes the relaxed problem to the interior point).
//!
//! With `c` infinite the same loop solves SCSO itself (no `Capped` row):
//! the check of a frame whose deficits are too small to prove
//! infeasibility (see [`ScsoSystem::penalty_bound`]).

use msk_so::{DualActiveSet, DualSettings, FrameData, FrameOutcome, FrameStatus, Solution};
use msk_so::{SoError, Solver, SolverStatus};

use crate::evaluate::ROW_TOLERANCE;
use crate::system::ScsoSystem;

/// A stability row's state in the outer loop (see the module's docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowState {
    /// Multiplier pinned at 0, row not enforced.
    Inactive,
    /// Row enforced as an equality.
    Active,
    /// Multiplier pinned at the slack cost, row not enforced.
    Capped,
}

/// Outer iterations allowed for `k` stability rows (one change per
/// iteration; each row changes state about twice in the worst ordinary
/// frame).
pub fn max_outer(k: usize) -> u32 {
    3 * k as u32 + 4
}

/// Multiplier limit of the inner solves relative to the slack cost: a
/// row that cannot be met as an equality makes the dual unbounded, and
/// its multiplier passes the cap long before msk-so's default limit.
const LIMIT_PER_CAP: f64 = 100.0;

/// Relative residual of the enforced rows at which an inner solve that
/// stalled is taken as solved. With a multiplier pinned at the slack
/// cost (1e4) SO's multipliers grow to 1e3-1e4 and msk-so's dual stalls
/// at its rounding floor above its 1e-12 tolerance (gait2392's
/// stability-infeasible hip frames: margins met to 1e-8).
const STALL_ACCEPT: f64 = 1e-9;

/// Where a frame's solve starts.
#[derive(Debug, Clone, Copy)]
pub enum Start<'a> {
    /// The previous frame's states and multipliers.
    Previous,
    /// SO's solution of the same frame: rows it violates `Active`, the
    /// others `Inactive`, multipliers SO's (stability ones 0).
    So(&'a Solution),
}

/// The outer active set and its inner solver (one per thread).
pub struct StabilityActiveSet {
    dual: DualActiveSet,
    frame: FrameData,
    sol: Solution,
    /// `y` of the last solved inner problem (the restart after a failed
    /// one, whose multipliers grew along the unbounded ray).
    last_y: Vec<f64>,
    state: Vec<RowState>,
    saved: Vec<RowState>,
    fixed: Vec<Option<f64>>,
    margin: Vec<f64>,
    /// Row scratch of the inner problem.
    resid: Vec<f64>,
    /// SO's rows (the stability rows follow).
    me: usize,
    /// Whether `state` and the dual's multipliers are a start.
    warm: bool,
    /// Outer iterations of the last solve.
    pub outer_iterations: u32,
}

impl StabilityActiveSet {
    /// The solver for `system`'s SCSO problem (p = 2).
    pub fn new(system: &ScsoSystem<'_>) -> Result<Self, SoError> {
        let p = &system.stability_eq;
        let settings = DualSettings {
            multiplier_limit: LIMIT_PER_CAP * system.penalty,
            max_iterations: 100,
            ..DualSettings::default()
        };
        let k = system.spec.rows.len();
        let m = p.eq_rows.len();
        Ok(Self {
            dual: DualActiveSet::new(p, settings)?,
            frame: p.frame(),
            sol: Solution::new(p),
            last_y: vec![0.0; m],
            state: vec![RowState::Inactive; k],
            saved: vec![RowState::Inactive; k],
            fixed: vec![None; m],
            margin: vec![0.0; k],
            resid: vec![0.0; m],
            me: m - k,
            warm: false,
            outer_iterations: 0,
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

    /// The states after the last solve.
    pub fn states(&self) -> &[RowState] {
        &self.state
    }

    /// Solve the filled `scso` frame (external work `ew`) with slack cost
    /// `cap` (infinite: SCSO itself) from `start` (taken only when there
    /// is no warm start or it is [`Start::So`]) into `out` (a
    /// [`FrameOutcome`] of `system.scso`: `v` the stability multipliers);
    /// whether it solved. With `cap` infinite the states are restored
    /// afterwards, so the next frame starts from the relaxed solve's.
    pub fn solve(
        &mut self,
        system: &ScsoSystem<'_>,
        scso: &FrameData,
        ew: &[f64],
        cap: f64,
        start: Start<'_>,
        out: &mut FrameOutcome,
    ) -> bool {
        system.eq_frame(scso, &mut self.frame);
        let k = self.state.len();
        let me = self.me;
        match start {
            Start::So(so) => {
                // SO's answer is the inner one with every row inactive:
                // the first change is the most violated row.
                system.margins(scso, ew, &so.x, &mut self.margin);
                self.state.fill(RowState::Inactive);
                let worst = (0..k)
                    .map(|i| {
                        let scale = 1.0 + ew[i].abs();
                        (i, (system.spec.rows[i].level - self.margin[i]) / scale)
                    })
                    .filter(|&(_, d)| d > ROW_TOLERANCE)
                    .max_by(|a, b| a.1.total_cmp(&b.1));
                if let Some((i, _)) = worst {
                    self.state[i] = RowState::Active;
                }
                self.last_y[..me].copy_from_slice(&so.y);
                self.last_y[me..].fill(0.0);
                self.dual.warm_start(&self.last_y, &[]);
            }
            Start::Previous if !self.warm => {
                self.state.fill(RowState::Inactive);
                self.dual.reset();
            }
            Start::Previous => {}
        }
        let uncapped = cap.is_infinite();
        if uncapped {
            self.saved.copy_from_slice(&self.state);
            for s in self.state.iter_mut() {
                if *s == RowState::Capped {
                    *s = RowState::Active;
                }
            }
        }
        let solved = self.outer(system, scso, ew, cap, out);
        if uncapped {
            self.state.copy_from_slice(&self.saved);
            self.dual.warm_start(&self.last_y, &[]);
        } else {
            self.warm = solved;
        }
        debug_assert_eq!(k, self.state.len());
        solved
    }

    /// The outer loop from the current states.
    fn outer(
        &mut self,
        system: &ScsoSystem<'_>,
        scso: &FrameData,
        ew: &[f64],
        cap: f64,
        out: &mut FrameOutcome,
    ) -> bool {
        let me = self.me;
        let mut iterations = 0;
        self.outer_iterations = 0;
        out.iterations = 0;
        for _ in 0..max_outer(self.state.len()) {
            self.outer_iterations += 1;
            for (f, s) in self.fixed[me..].iter_mut().zip(&self.state) {
                *f = match s {
                    RowState::Inactive => Some(0.0),
                    RowState::Active => None,
                    RowState::Capped => Some(-cap),
                };
            }
            if self.dual.set_fixed_multipliers(&self.fixed).is_err() {
                return false;
            }
            let ok = self.dual.solve(&self.frame, &mut self.sol).is_ok();
            iterations += self.sol.iterations;
            out.iterations = iterations;
            system.margins(scso, ew, &self.sol.x, &mut self.margin);
            if self.sol.status == SolverStatus::MaxIterations
                && self.enforced_residual(system) <= STALL_ACCEPT
            {
                self.sol.status = SolverStatus::Solved;
            }
            if !ok || self.sol.status == SolverStatus::MaxIterations {
                // A stall: no trustworthy multipliers to decide on.
                return false;
            }
            if self.sol.status != SolverStatus::Solved {
                // A row that cannot be met as an equality: cap the one
                // pulling hardest (largest multiplier, else deficit).
                let mut pick: Option<(usize, f64, f64)> = None;
                for (i, s) in self.state.iter().enumerate() {
                    if *s != RowState::Active {
                        continue;
                    }
                    let v = -self.sol.y[me + i];
                    let d = system.spec.rows[i].level - self.margin[i];
                    let better = match pick {
                        None => true,
                        Some((_, pv, pd)) => (v, d) > (pv, pd),
                    };
                    if better && v.is_finite() && d.is_finite() {
                        pick = Some((i, v, d));
                    }
                }
                let Some((i, _, _)) = pick.filter(|_| cap.is_finite()) else {
                    return false;
                };
                self.state[i] = RowState::Capped;
                self.dual.warm_start(&self.last_y, &[]);
                continue;
            }
            self.last_y.copy_from_slice(&self.sol.y);
            let Some((i, next)) = self.change(system, ew, cap) else {
                self.write(system, scso, out);
                return true;
            };
            self.state[i] = next;
        }
        false
    }

    /// The one state change after a solved inner problem, by priority: the
    /// `Active` row with the most negative multiplier becomes `Inactive`,
    /// else the one with the largest multiplier above `cap` `Capped`, else
    /// the `Capped` row with the largest surplus `Active`, else the
    /// `Inactive` row most violated (relative to `1 + |EW|`) `Active`.
    /// One at a time: the lumbar joints' rows share their muscles, and
    /// all of SO's violated rows enforced at once are nearly dependent
    /// (the cyclist's inner solves stalled with multipliers of 1e4 and
    /// both signs) while the optimum has only a few of them active.
    fn change(&self, system: &ScsoSystem<'_>, ew: &[f64], cap: f64) -> Option<(usize, RowState)> {
        let me = self.me;
        let mut best: [Option<(usize, f64)>; 4] = [None; 4];
        let mut offer = |slot: usize, i: usize, score: f64| {
            if best[slot].is_none_or(|(_, s)| score > s) {
                best[slot] = Some((i, score));
            }
        };
        for (i, s) in self.state.iter().enumerate() {
            let v = -self.sol.y[me + i];
            let scale = 1.0 + ew[i].abs();
            let surplus = (self.margin[i] - system.spec.rows[i].level) / scale;
            match s {
                RowState::Active if v < 0.0 => offer(0, i, -v),
                RowState::Active if v > cap => offer(1, i, v),
                RowState::Capped if surplus > ROW_TOLERANCE => offer(2, i, surplus),
                RowState::Inactive if surplus < -ROW_TOLERANCE => offer(3, i, -surplus),
                _ => {}
            }
        }
        let next = [
            RowState::Inactive,
            RowState::Capped,
            RowState::Active,
            RowState::Active,
        ];
        best.iter()
            .zip(next)
            .find_map(|(b, n)| b.map(|(i, _)| (i, n)))
    }

    /// `max |b - A x|` over the enforced rows (SO's and the `Active`
    /// stability rows) relative to `max(1, max |b|)`.
    fn enforced_residual(&mut self, system: &ScsoSystem<'_>) -> f64 {
        let me = self.me;
        let p = &system.stability_eq;
        p.eq_product(&self.frame, &self.sol.x, &mut self.resid);
        let mut worst: f64 = 0.0;
        for (r, (ax, b)) in self.resid.iter().zip(&self.frame.b).enumerate() {
            if r < me || self.state[r - me] == RowState::Active {
                worst = worst.max((b - ax).abs());
            }
        }
        worst / self.frame.b.iter().fold(1.0f64, |a, b| a.max(b.abs()))
    }

    /// The inner answer as the SCSO problem's.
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
        s.iterations = out.iterations;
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
