//! Rows whose multipliers range over an interval
//! ([`DualActiveSet::set_multiplier_bounds`]): the dual maximized over a
//! box in a few coordinates.
//!
//! The held set is decided from the gradient at the start of every
//! iteration: a bounded row at a bound whose gradient points out of its
//! interval (by more than the tolerance: a row at the bound within it is
//! optimal there) is held (pinned, out of the Newton system); every other
//! bounded row is free, so a row that has to move off its bound is
//! released at once. The step then follows the projected arc
//! `P(y + t dy)`, `t in [0, 1]`, with the exact search of
//! [`DualActiveSet::line_search`] segment by segment: where a free row
//! reaches a bound it is held there and the search goes on along the
//! direction without it, and it stops at the first maximum of g along
//! the arc. Dropping a component whose sign opposes its gradient (a row
//! released at its bound whose Newton component points out) only raises
//! the slope, so the arc ascends whenever the Newton direction does, and
//! g rises strictly at every iteration.

use super::DualActiveSet;

impl DualActiveSet {
    /// Free every bounded row (pinned rows of the caller stay pinned).
    pub(super) fn release_bounded(&mut self) {
        for &k in &self.bounded {
            self.fixed[k] = None;
        }
        self.fresh = false;
    }

    /// Hold or free each bounded row from the residual `rows` (the
    /// gradient of g in `y`): held at a bound where the gradient points
    /// out of the interval or into it by at most `tol`.
    pub(super) fn update_held(&mut self, tol: f64) {
        for &k in &self.bounded {
            let (lo, hi) = self.bounds[k];
            let (y, g) = (self.y[k], self.rows[k]);
            let held = if y <= lo && g <= tol {
                Some(lo)
            } else if y >= hi && g >= -tol {
                Some(hi)
            } else {
                None
            };
            if held != self.fixed[k] {
                self.fixed[k] = held;
                self.fresh = false;
            }
            if let Some(b) = held {
                self.y[k] = b;
            }
        }
    }

    /// The first free bounded row `dy` takes to a bound, and the step
    /// there (`None`: none does).
    fn next_hit(&self) -> Option<(usize, f64, f64)> {
        let mut hit: Option<(usize, f64, f64)> = None;
        for &k in &self.bounded {
            if self.fixed[k].is_some() {
                continue;
            }
            let (lo, hi) = self.bounds[k];
            let d = self.dy[k];
            let (bound, t) = if d > 0.0 && hi.is_finite() {
                (hi, (hi - self.y[k]) / d)
            } else if d < 0.0 && lo.is_finite() {
                (lo, (lo - self.y[k]) / d)
            } else {
                continue;
            };
            let t = t.max(0.0);
            if hit.is_none_or(|(_, _, th)| t < th) {
                hit = Some((k, bound, t));
            }
        }
        hit
    }

    /// Take the step along `dy`: the exact search on `[0, 1]` without
    /// free bounded rows, else along the projected arc (module docs).
    /// Returns the step taken (0: no ascent; infinite: g rises without
    /// bound, the frame is infeasible).
    pub(super) fn step(&mut self) -> f64 {
        let mut moved = 0.0;
        loop {
            let remaining = 1.0 - moved;
            let hit = self.next_hit().filter(|&(_, _, t)| t < remaining);
            let cap = hit.map_or(remaining, |(_, _, t)| t);
            let t = if cap > 0.0 {
                self.line_search(cap)
            } else {
                0.0
            };
            let Some((k, bound, t_hit)) = hit else {
                if t.is_finite() {
                    self.advance(t);
                }
                return moved + t;
            };
            if t_hit > 0.0 && t < t_hit {
                // The maximum lies before the bound (0: no ascent on this
                // segment, the arc's maximum is where it starts).
                self.advance(t);
                return moved + t;
            }
            self.advance(t_hit);
            moved += t_hit;
            self.y[k] = bound;
            self.dy[k] = 0.0;
            self.fixed[k] = Some(bound);
            self.fresh = false;
            // The next segment's search starts from here.
            self.primal(false);
        }
    }

    /// `y += t dy`.
    fn advance(&mut self, t: f64) {
        if t != 0.0 {
            for (y, d) in self.y.iter_mut().zip(&self.dy) {
                *y += t * d;
            }
        }
    }
}
