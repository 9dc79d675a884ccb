//! The exact line search of the dual active-set method: `g` is piecewise
//! quadratic along a direction (its pieces end where an activation reaches
//! or leaves a bound), so the maximizer is found by walking the sorted
//! breakpoints; and the uncapped search along the factor's empty rows
//! alone ([`DualActiveSet::flat_step`]).

use super::DualActiveSet;

impl DualActiveSet {
    /// The step in [0, 1] maximizing g along `dy`: g' along the line is
    /// piecewise linear and decreasing, with breakpoints where an
    /// activation reaches or leaves a bound. Returns 0 without ascent and
    /// infinity when g rises without bound along `dy` (no activation ever
    /// enters: the frame is infeasible). The step is capped at 1: longer
    /// steps help along directions the regularization shortens, but mixed
    /// with the others they zigzag.
    ///
    /// With free variables the function followed is the Lagrangian
    /// `g(y) - f'C_f'y` at the step's free values `f`: `dy` leaves
    /// `C_f'y` unchanged up to rounding, which near the solution is what
    /// g's own slope is made of.
    pub(super) fn line_search(&mut self, cap: f64) -> f64 {
        let mut sf = 0.0;
        for (f, &j) in self.nm.free.iter().enumerate() {
            let s: f64 = self.nm.column(j).map(|(row, c)| c * self.dy[row]).sum();
            sf += s * self.df[f];
        }
        let d0: f64 = self
            .dy
            .iter()
            .zip(&self.grad)
            .map(|(d, g)| d * g)
            .sum::<f64>()
            - sf;
        // Also catches NaN.
        if d0.is_nan() || d0 <= 0.0 {
            return 0.0;
        }
        self.events.clear();
        // g' at infinity (g' falls by c over each column's interior
        // stretch) and whether some column stays interior for good:
        // whether g is bounded along dy, without sorting the breakpoints
        // beyond `cap`.
        let (mut slope, mut drop, mut forever) = (0.0, 0.0, false);
        for &j in &self.act {
            let s: f64 = self.nm.column(j).map(|(row, c)| c * self.dy[row]).sum();
            if s == 0.0 {
                continue;
            }
            let (w2, r) = (self.w2[j], self.r[j] - self.q[j]);
            let c = s * s / w2;
            let ta = (self.lo[j] * w2 - r) / s;
            let tb = (self.hi[j] * w2 - r) / s;
            let (t_in, t_out) = if s > 0.0 { (ta, tb) } else { (tb, ta) };
            if t_out <= 0.0 || t_in >= t_out {
                continue;
            }
            if t_in <= 0.0 {
                slope -= c;
            } else if t_in <= cap {
                self.events.push((t_in, -c));
            }
            if !t_out.is_finite() {
                forever = true;
            } else {
                drop += c * (t_out - t_in.max(0.0));
                if t_out <= cap {
                    self.events.push((t_out, c));
                }
            }
        }
        self.events.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let (mut t, mut d) = (0.0, d0);
        for &(te, dc) in &self.events {
            let next = d + slope * (te - t);
            if next <= 0.0 {
                return (t + d / -slope).min(cap);
            }
            d = next;
            t = te;
            slope += dc;
        }
        if slope < 0.0 && (t + d / -slope) < cap {
            t + d / -slope
        } else if forever || d0 - drop <= 0.0 {
            // The maximum is at `cap` or beyond it.
            cap
        } else {
            // g' stays positive for good (it only falls, to d0 - drop).
            f64::INFINITY
        }
    }

    /// Move the multipliers of the factor's empty rows (no interior
    /// column crosses them) to the maximizer of g along their Newton
    /// components. On such a row g is linear in `y_r` up to the next
    /// breakpoint, with slope the row's residual; the regularized Newton
    /// step there is `residual / (regularization)`, only a direction, and
    /// the step cap of 1 would make the multiplier crawl by that much per
    /// iteration and stall before the breakpoint (a row crossed only by
    /// saturated muscles). The rows are decoupled from the others in the
    /// generalized Hessian (no interior column links them), so the exact
    /// search along them alone, uncapped, ends at or past the breakpoint
    /// where a column enters and the row gains curvature; no free column
    /// crosses them (it would count in their diagonal), so `C_f'y` stays.
    /// Returns false when g rises without bound along them (no crossing
    /// column ever enters: the frame is infeasible).
    pub(super) fn flat_step(&mut self) -> bool {
        let mut any = false;
        for (d, &e) in self.dy.iter_mut().zip(&self.empty) {
            if !e {
                *d = 0.0;
            } else if *d != 0.0 {
                any = true;
            }
        }
        if !any {
            return true;
        }
        self.primal(false);
        self.df.fill(0.0);
        let t = self.line_search(f64::INFINITY);
        if !t.is_finite() {
            self.keep_ray();
            return false;
        }
        for (y, d) in self.y.iter_mut().zip(&self.dy) {
            *y += t * d;
        }
        true
    }
}
