//! Infeasibility rays: a direction `d` of the multipliers along which the
//! dual function rises without bound, within the multipliers' bounds and
//! with `C_f'd = 0`, proves the frame's primal infeasible (weak duality:
//! every feasible point's cost bounds the dual from above). The solver
//! keeps the direction on which it found its dual unbounded
//! ([`DualActiveSet::infeasibility_ray`]), and a caller can test such a
//! direction on another frame ([`DualActiveSet::proves_infeasible`]) with
//! two passes over the columns, no factorization and no sorting:
//! consecutive frames that cannot be met usually fail along nearly the
//! same direction (msk-scso's stability-infeasible frames).

use super::DualActiveSet;
use crate::problem::FrameData;

/// `|C_f'd|` allowed relative to `|C_f| |d|` (the free variables' rows
/// of a Newton direction hold to rounding).
const FREE_ROWS: f64 = 1e-10;

/// A bounded row's component of a ray, relative to its largest, below
/// which it is rounding (dropped before the test).
const NEGLIGIBLE: f64 = 1e-12;

impl DualActiveSet {
    /// Keep `dy` as the ray of this solve.
    pub(super) fn keep_ray(&mut self) {
        self.ray.copy_from_slice(&self.dy);
        self.has_ray = true;
    }

    /// Whether the last solve found the dual unbounded (the frame
    /// infeasible); if so the direction is written to `out`, in the
    /// caller's rows (an equality row's `y`, an inequality row's `v`).
    pub fn infeasibility_ray(&self, out: &mut [f64]) -> bool {
        if !self.has_ray || out.len() != self.ray.len() {
            return false;
        }
        flip_inequalities(self.me, &self.ray, out);
        true
    }

    /// Whether `frame` is proven infeasible by the dual rising without
    /// bound from the multipliers `y` along `ray` (both in the caller's
    /// rows, as [`DualActiveSet::infeasibility_ray`]): `ray` must keep
    /// within the current multiplier bounds from `y` and leave `C_f'y`
    /// unchanged, or the answer is false. Leaves the warm start alone.
    pub fn proves_infeasible(&mut self, frame: &FrameData, y: &[f64], ray: &[f64]) -> bool {
        let m = self.y.len();
        if y.len() != m || ray.len() != m {
            return false;
        }
        self.load(frame);
        self.saved_y.copy_from_slice(&self.y);
        flip_inequalities(self.me, y, &mut self.y);
        flip_inequalities(self.me, ray, &mut self.dy);
        // A row held in the solve that found the ray can carry a rounding
        // component of it; the direction tested is the one without.
        let size = self.dy.iter().fold(0.0f64, |a, d| a.max(d.abs()));
        for &k in &self.bounded {
            if self.dy[k].abs() <= NEGLIGIBLE * size {
                self.dy[k] = 0.0;
            }
        }
        let inside = (0..m).all(|k| {
            let (lo, hi) = self.bounds[k];
            let (v, d) = (self.y[k], self.dy[k]);
            let away = d == 0.0 || (d > 0.0 && hi.is_infinite()) || (d < 0.0 && lo.is_infinite());
            v >= lo && v <= hi && away
        });
        let proven = inside && self.keeps_free_rows() && {
            self.df.fill(0.0);
            self.primal(false);
            // With a step cap of 0 the search sorts no breakpoint and only
            // decides whether g is bounded along the ray.
            self.line_search(0.0).is_infinite()
        };
        self.y.copy_from_slice(&self.saved_y);
        proven
    }

    /// Whether `C_f'dy = 0` to rounding.
    fn keeps_free_rows(&self) -> bool {
        self.nm.free.iter().all(|&j| {
            let (mut s, mut scale) = (0.0f64, 0.0f64);
            for (row, c) in self.nm.column(j) {
                s += c * self.dy[row];
                scale += (c * self.dy[row]).abs();
            }
            s.abs() <= FREE_ROWS * scale.max(f64::MIN_POSITIVE)
        })
    }
}

/// `out` = `src` with the rows from `me` on negated: internal multipliers
/// (`y`, `y = -v` on inequality rows) to the caller's and back.
fn flip_inequalities(me: usize, src: &[f64], out: &mut [f64]) {
    for (k, (o, x)) in out.iter_mut().zip(src).enumerate() {
        *o = if k < me { *x } else { -*x };
    }
}
