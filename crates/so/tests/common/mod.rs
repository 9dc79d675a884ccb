//! Helpers shared by the solver tests: a seeded generator, random
//! problems ([`random`]), costs and KKT checks.
#![allow(dead_code)]

pub mod random;

use msk_so::{FrameData, Problem, Solution, VarKind};

/// A small deterministic generator (PCG-like LCG), uniform in [0, 1).
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

/// Largest violation of the p = 2 KKT conditions, each relative to its
/// scale: (stationarity, complementarity as max slack * multiplier over
/// 1 + |objective|, primal feasibility).
pub fn kkt_violation(problem: &Problem, frame: &FrameData, s: &Solution) -> (f64, f64, f64) {
    let n = problem.n();
    let mut grad = vec![0.0; n];
    let mut scale = vec![1.0f64; n];
    for (j, v) in problem.vars.iter().enumerate() {
        grad[j] = match v.kind {
            VarKind::Activation => 2.0 * v.cost * s.x[j],
            VarKind::Slack => v.cost,
            VarKind::Free => 0.0,
        } - s.z_lower[j]
            + s.z_upper[j];
        scale[j] = scale[j]
            .max(grad[j].abs())
            .max(s.z_lower[j])
            .max(s.z_upper[j]);
        for (r, e) in problem.eq.column(j) {
            let t = frame.eq[e] * s.y[r];
            grad[j] -= t;
            scale[j] = scale[j].max(t.abs());
        }
        for (r, e) in problem.ineq.column(j) {
            let t = frame.ineq[e] * s.v[r];
            grad[j] += t;
            scale[j] = scale[j].max(t.abs());
        }
    }
    let stat = (0..n).map(|j| grad[j].abs() / scale[j]).fold(0.0, f64::max);
    let obj = 1.0 + total_cost(problem, &s.x).abs();
    let mut comp: f64 = 0.0;
    let mut feas: f64 = 0.0;
    for (j, v) in problem.vars.iter().enumerate() {
        let x = s.x[j];
        feas = feas.max(v.lower - x).max(x - v.upper);
        if v.lower.is_finite() {
            comp = comp.max((x - v.lower) * s.z_lower[j] / obj);
            feas = feas.max(-s.z_lower[j]);
        }
        if v.upper.is_finite() {
            comp = comp.max((v.upper - x) * s.z_upper[j] / obj);
            feas = feas.max(-s.z_upper[j]);
        }
    }
    let mut ax = vec![0.0; problem.eq_rows.len()];
    problem.eq_product(frame, &s.x, &mut ax);
    let bs = frame.b.iter().fold(1.0f64, |a, b| a.max(b.abs()));
    for (a, b) in ax.iter().zip(&frame.b) {
        feas = feas.max((a - b).abs() / bs);
    }
    let mut gx = vec![0.0; problem.ineq_rows.len()];
    ineq_product(problem, frame, &s.x, &mut gx);
    for (r, g) in gx.iter().enumerate() {
        let slack = frame.h[r] - g;
        feas = feas.max(-slack / (1.0 + frame.h[r].abs()));
        comp = comp.max(slack * s.v[r] / obj);
        feas = feas.max(-s.v[r]);
    }
    (stat, comp, feas)
}

/// The cost of a solution of `p` (activations and slacks).
pub fn total_cost(p: &Problem, x: &[f64]) -> f64 {
    p.vars
        .iter()
        .zip(x)
        .map(|(v, x)| match v.kind {
            VarKind::Activation => v.cost * x * x,
            VarKind::Slack => v.cost * x,
            VarKind::Free => 0.0,
        })
        .sum()
}

/// `out = G x`, the inequality rows' values at `x`.
pub fn ineq_product(p: &Problem, f: &FrameData, x: &[f64], out: &mut [f64]) {
    out.fill(0.0);
    for (j, &xj) in x.iter().enumerate().take(p.n()) {
        for (r, e) in p.ineq.column(j) {
            out[r] += f.ineq[e] * xj;
        }
    }
}
