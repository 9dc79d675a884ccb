//! A projected semismooth Newton solver on the dual of SCSO's problems
//! (p = 2), used while msk-so's dual active-set solver does not take
//! inequality rows and penalized slacks: it warm-starts, so a frame costs
//! a few factorizations instead of an interior point's 25.
//!
//! The problem `min sum w_j a_j^2 + sum c_s s  s.t.  A a = b,
//! G a + sigma s <= h, lo <= a <= hi, s >= 0` (each slack `s` one entry
//! `sigma < 0` in one inequality row) has, with multipliers
//! `lambda = (y, v)`, `C = [A; -G]` over the activation columns and
//! `d = [b; -h]`, the concave piecewise-quadratic dual
//!
//! ```text
//! g(lambda) = sum_j (w_j a_j^2 - r_j a_j) + d'lambda,  r = C'lambda,
//! a_j(lambda) = clamp(r_j / (2 w_j), lo_j, hi_j),      grad g = d - C a,
//! ```
//!
//! over the box `v >= 0`, `v_k <= c_s / |sigma|` for a row with a slack
//! (the slack caps its multiplier). Each iteration fixes the multipliers
//! at a bound whose gradient points out of the box (Bertsekas 1982),
//! factors the generalized Hessian `C_F D C_F'` (F: activations strictly
//! inside their bounds, `D = 1 / 2w`; dense, the problems have at most a
//! few hundred rows) over the others, and steps along the projection arc
//! with an Armijo search. Once the active sets are right the step is
//! exact. An unbounded dual (equilibrium unreachable) or a stalled search
//! is reported `Failed`, leaving the frame to clarabel.
//!
//! Refused at construction: p != 2, free variables, an activation without
//! cost, a slack outside one inequality row.

// Index loops mirror the algebra (several arrays share an index).
#![allow(clippy::needless_range_loop)]

use msk_so::dense::{cholesky_in_place, cholesky_solve};
use msk_so::{FrameData, Problem, SoError, Solution, Solver, SolverStatus, VarKind};

/// Relative tolerance on the rows (as msk-so's solvers: `1e-12 max(1,
/// max |b|, max |h|)`).
const TOLERANCE: f64 = 1e-12;
/// Newton iterations before giving up.
const MAX_ITERATIONS: u32 = 20;
/// `max |lambda|` beyond which the dual is taken as unbounded.
const MULTIPLIER_LIMIT: f64 = 1e9;

/// One slack: its variable, inequality row, entry handle and cost.
#[derive(Debug, Clone, Copy)]
struct Slack {
    var: usize,
    row: usize,
    entry: usize,
    cost: f64,
}

/// The solver for one problem pattern (one per thread: it keeps the last
/// frame's multipliers as the next start).
pub struct BoxDual {
    m: usize,
    nr: usize,
    /// Activation variables.
    act: Vec<usize>,
    w2: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// Per activation (index into `act`): its entries of C as
    /// `col_row[col_start[i]..col_start[i + 1]]`, values in `col_val`.
    col_start: Vec<usize>,
    col_row: Vec<usize>,
    /// Entry handle, and whether in A (else G, negated).
    col_src: Vec<(usize, bool)>,
    col_val: Vec<f64>,
    slacks: Vec<Slack>,
    /// Each slack's entry this frame.
    sigma: Vec<f64>,
    cap: Vec<f64>,
    d: Vec<f64>,
    lam: Vec<f64>,
    trial: Vec<f64>,
    grad: Vec<f64>,
    dir: Vec<f64>,
    r: Vec<f64>,
    a: Vec<f64>,
    inside: Vec<bool>,
    fixed: Vec<bool>,
    hess: Vec<f64>,
    warm: bool,
}

impl BoxDual {
    /// Prepare the solver for `problem`.
    pub fn new(problem: &Problem) -> Result<Self, SoError> {
        if problem.exponent != 2.0 {
            return Err(SoError::Solver("box dual: p = 2 only".into()));
        }
        let m = problem.eq_rows.len();
        let k = problem.ineq_rows.len();
        let nr = m + k;
        let mut act = Vec::new();
        let mut slacks = Vec::new();
        for (j, v) in problem.vars.iter().enumerate() {
            match v.kind {
                VarKind::Activation if v.cost > 0.0 => act.push(j),
                VarKind::Slack
                    if problem.eq.column(j).next().is_none()
                        && problem.ineq.column(j).count() == 1
                        && v.lower == 0.0
                        && v.upper == f64::INFINITY
                        && v.cost >= 0.0 =>
                {
                    let (row, entry) = problem.ineq.column(j).next().unwrap_or((0, 0));
                    slacks.push(Slack {
                        var: j,
                        row,
                        entry,
                        cost: v.cost,
                    });
                }
                _ => {
                    return Err(SoError::Solver(format!(
                        "box dual: variable {:?} is neither a weighted activation nor a \
                         single-row slack",
                        v.name
                    )))
                }
            }
        }
        let mut col_start = vec![0];
        let mut col_row = Vec::new();
        let mut col_src = Vec::new();
        for &j in &act {
            for (row, e) in problem.eq.column(j) {
                col_row.push(row);
                col_src.push((e, true));
            }
            for (row, e) in problem.ineq.column(j) {
                col_row.push(m + row);
                col_src.push((e, false));
            }
            col_start.push(col_row.len());
        }
        let na = act.len();
        let z = |k: usize| vec![0.0; k];
        Ok(Self {
            m,
            nr,
            w2: act.iter().map(|&j| 2.0 * problem.vars[j].cost).collect(),
            lo: act.iter().map(|&j| problem.vars[j].lower).collect(),
            hi: act.iter().map(|&j| problem.vars[j].upper).collect(),
            col_val: z(col_row.len()),
            col_start,
            col_row,
            col_src,
            sigma: vec![0.0; slacks.len()],
            slacks,
            cap: vec![f64::INFINITY; k],
            d: z(nr),
            lam: z(nr),
            trial: z(nr),
            grad: z(nr),
            dir: z(nr),
            r: z(na),
            a: z(na),
            inside: vec![false; na],
            fixed: vec![false; nr],
            hess: z(nr * nr),
            warm: false,
            act,
        })
    }

    /// `a(lambda)`, `r`, the interior set; returns `g(lambda)` and fills
    /// `grad` when asked.
    fn primal(&mut self, lam_trial: bool, with_grad: bool) -> f64 {
        let lam = if lam_trial { &self.trial } else { &self.lam };
        let mut g: f64 = self.d.iter().zip(lam).map(|(d, l)| d * l).sum();
        if with_grad {
            self.grad.copy_from_slice(&self.d);
        }
        for i in 0..self.act.len() {
            let cols = self.col_start[i]..self.col_start[i + 1];
            let mut r = 0.0;
            for c in cols.clone() {
                r += self.col_val[c] * lam[self.col_row[c]];
            }
            let u = r / self.w2[i];
            let a = u.clamp(self.lo[i], self.hi[i]);
            g += 0.5 * self.w2[i] * a * a - r * a;
            if with_grad {
                self.r[i] = r;
                self.a[i] = a;
                self.inside[i] = u > self.lo[i] && u < self.hi[i];
                if a != 0.0 {
                    for c in cols {
                        self.grad[self.col_row[c]] -= self.col_val[c] * a;
                    }
                }
            }
        }
        g
    }

    /// Whether the rows hold: equality residuals and the inequality
    /// rows' complementarity with their multipliers' box.
    fn converged(&self, tol: f64) -> bool {
        (0..self.m).all(|r| self.grad[r].abs() <= tol)
            && (self.m..self.nr).all(|r| {
                let (v, g, cap) = (self.lam[r], self.grad[r], self.cap[r - self.m]);
                if v <= 0.0 {
                    g <= tol
                } else if v >= cap {
                    g >= -tol
                } else {
                    g.abs() <= tol
                }
            })
    }

    /// The Newton direction into `dir`; `all`: every activation inside
    /// (the cold start's least-norm step).
    fn newton(&mut self, all: bool) {
        let nr = self.nr;
        for r in self.m..nr {
            let (v, g, cap) = (self.lam[r], self.grad[r], self.cap[r - self.m]);
            self.fixed[r] = (v <= 0.0 && g < 0.0) || (v >= cap && g > 0.0);
        }
        let h = &mut self.hess;
        h.fill(0.0);
        for i in 0..self.act.len() {
            if !(all || self.inside[i]) {
                continue;
            }
            let dj = 1.0 / self.w2[i];
            let cols = self.col_start[i]..self.col_start[i + 1];
            for c1 in cols.clone() {
                let (r1, v1) = (self.col_row[c1], self.col_val[c1] * dj);
                for c2 in cols.clone() {
                    let r2 = self.col_row[c2];
                    if r2 <= r1 {
                        h[r1 * nr + r2] += v1 * self.col_val[c2];
                    }
                }
            }
        }
        let mean = (0..nr).map(|r| h[r * nr + r]).sum::<f64>() / nr.max(1) as f64;
        let scale = if mean > 0.0 { mean } else { 1.0 };
        for r in 0..nr {
            if self.fixed[r] {
                for c in 0..nr {
                    h[r * nr + c] = 0.0;
                    h[c * nr + r] = 0.0;
                }
                h[r * nr + r] = 1.0;
                self.dir[r] = 0.0;
            } else {
                // Rows no interior activation crosses: a small diagonal
                // lets their multiplier move along the gradient until an
                // activation enters.
                let diag = &mut h[r * nr + r];
                *diag += if *diag <= 1e-12 * scale {
                    1e-8 * scale
                } else {
                    1e-14 * scale
                };
                self.dir[r] = self.grad[r];
            }
        }
        cholesky_in_place(h, nr);
        cholesky_solve(h, nr, &mut self.dir);
    }

    /// `trial = P(lam + t dir)`.
    fn project(&mut self, t: f64) {
        for r in 0..self.nr {
            let x = self.lam[r] + t * self.dir[r];
            self.trial[r] = if r < self.m {
                x
            } else {
                x.clamp(0.0, self.cap[r - self.m])
            };
        }
    }

    fn write(&self, out: &mut Solution) {
        out.x.fill(0.0);
        out.z_lower.fill(0.0);
        out.z_upper.fill(0.0);
        for (i, &j) in self.act.iter().enumerate() {
            let a = self.a[i];
            out.x[j] = a;
            let g = self.w2[i] * a - self.r[i];
            if a == self.lo[i] {
                out.z_lower[j] = g.max(0.0);
            } else if a == self.hi[i] {
                out.z_upper[j] = (-g).max(0.0);
            }
        }
        for (s, &sigma) in self.slacks.iter().zip(&self.sigma) {
            let r = self.m + s.row;
            // grad_r = G_r a - h_r over the activations.
            out.x[s.var] = if sigma < 0.0 {
                (self.grad[r] / -sigma).max(0.0)
            } else {
                0.0
            };
            out.z_lower[s.var] = (s.cost + sigma * self.lam[r]).max(0.0);
        }
        out.y.copy_from_slice(&self.lam[..self.m]);
        out.v.copy_from_slice(&self.lam[self.m..]);
    }
}

impl Solver for BoxDual {
    fn solve(&mut self, frame: &FrameData, out: &mut Solution) -> Result<(), SoError> {
        for (v, &(e, eq)) in self.col_val.iter_mut().zip(&self.col_src) {
            *v = if eq { frame.eq[e] } else { -frame.ineq[e] };
        }
        self.cap.fill(f64::INFINITY);
        for (s, sg) in self.slacks.iter().zip(self.sigma.iter_mut()) {
            let sigma = frame.ineq[s.entry];
            *sg = sigma;
            if sigma < 0.0 {
                self.cap[s.row] = self.cap[s.row].min(s.cost / -sigma);
            }
        }
        self.d[..self.m].copy_from_slice(&frame.b);
        for (d, h) in self.d[self.m..].iter_mut().zip(&frame.h) {
            *d = -h;
        }
        let scale = frame
            .b
            .iter()
            .chain(&frame.h)
            .fold(1.0f64, |a, b| a.max(b.abs()));
        let tol = TOLERANCE * scale;
        let cold = !self.warm;
        if cold {
            self.lam.fill(0.0);
        }
        for r in self.m..self.nr {
            self.lam[r] = self.lam[r].clamp(0.0, self.cap[r - self.m]);
        }
        let mut it = 0;
        out.status = SolverStatus::MaxIterations;
        let mut g0 = self.primal(false, true);
        loop {
            if !g0.is_finite() {
                out.status = SolverStatus::Failed;
                break;
            }
            if self.converged(tol) {
                out.status = SolverStatus::Solved;
                break;
            }
            if self.lam.iter().any(|l| l.abs() > MULTIPLIER_LIMIT) {
                out.status = SolverStatus::Failed;
                break;
            }
            if it >= MAX_ITERATIONS {
                break;
            }
            self.newton(cold && it == 0);
            it += 1;
            let mut t = 1.0;
            let mut accepted = false;
            for _ in 0..50 {
                self.project(t);
                let gain: f64 = (0..self.nr)
                    .map(|r| self.grad[r] * (self.trial[r] - self.lam[r]))
                    .sum();
                let g = self.primal(true, false);
                if g >= g0 + 1e-4 * gain && gain >= 0.0 {
                    accepted = g > g0 || gain > 0.0;
                    break;
                }
                t *= 0.5;
            }
            if !accepted {
                out.status = SolverStatus::Failed;
                break;
            }
            std::mem::swap(&mut self.lam, &mut self.trial);
            g0 = self.primal(false, true);
        }
        out.iterations = it;
        self.write(out);
        self.warm = out.status == SolverStatus::Solved;
        Ok(())
    }

    fn reset(&mut self) {
        self.warm = false;
    }

    fn warm_start(&mut self, y: &[f64], v: &[f64]) {
        if y.len() == self.m
            && v.len() == self.nr - self.m
            && y.iter().chain(v).all(|x| x.is_finite())
        {
            self.lam[..self.m].copy_from_slice(y);
            self.lam[self.m..].copy_from_slice(v);
            self.warm = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use msk_so::ProblemBuilder;

    /// `min a1^2 + a2^2  s.t.  a1 + a2 = 1,  a1 >= 0.8 (- s),  0 <= a <= 1`
    /// with the row's slack costing `c`: the multiplier of `a1 >= 0.8` is
    /// 1.2 at the optimum (a = 0.8, 0.2), so a slack costing 10 leaves it
    /// met, and one costing 0.5 caps the multiplier there: `a1 - a2 =
    /// 0.25`, a = (0.625, 0.375), s = 0.175.
    fn solve(c: f64, warm: Option<(&[f64], &[f64])>) -> Solution {
        let mut b = ProblemBuilder::new(2.0);
        let a1 = b.add_activation("a1", [0.0, 1.0]);
        let a2 = b.add_activation("a2", [0.0, 1.0]);
        let s = b.add_slack("s", [0.0, f64::INFINITY], c);
        b.add_eq_row("sum");
        b.add_ineq_row("a1_min");
        let e = [b.eq_entry(0, a1), b.eq_entry(0, a2)];
        let g = [b.ineq_entry(0, a1), b.ineq_entry(0, s)];
        let p = b.build().unwrap();
        let mut f = p.frame();
        f.set_eq(e[0], 1.0);
        f.set_eq(e[1], 1.0);
        f.b[0] = 1.0;
        f.set_ineq(g[0], -1.0);
        f.set_ineq(g[1], -1.0);
        f.h[0] = -0.8;
        let mut solver = BoxDual::new(&p).unwrap();
        if let Some((y, v)) = warm {
            solver.warm_start(y, v);
        }
        let mut out = Solution::new(&p);
        solver.solve(&f, &mut out).unwrap();
        assert_eq!(out.status, SolverStatus::Solved);
        out
    }

    #[test]
    fn met_row_and_capped_multiplier_match_closed_form() {
        // The solver's tolerance is 1e-12 relative (the regularization
        // leaves about 2e-14 here).
        let near = |a: f64, b: f64| (a - b).abs() < 1e-12;
        for warm in [None, Some((&[3.0][..], &[7.0][..]))] {
            let x = solve(10.0, warm);
            let ok = near(x.x[0], 0.8) && near(x.x[1], 0.2) && near(x.x[2], 0.0);
            assert!(ok && near(x.y[0], 0.4) && near(x.v[0], 1.2), "{:?}", x);
            let x = solve(0.5, warm);
            let ok = near(x.x[0], 0.625) && near(x.x[1], 0.375) && near(x.x[2], 0.175);
            assert!(ok && near(x.y[0], 0.75) && near(x.v[0], 0.5), "{:?}", x);
        }
    }

    #[test]
    fn refuses_free_variables() {
        let mut b = ProblemBuilder::new(2.0);
        let f = b.add_free("f");
        b.add_eq_row("r");
        b.eq_entry(0, f);
        assert!(BoxDual::new(&b.build().unwrap()).is_err());
    }
}
