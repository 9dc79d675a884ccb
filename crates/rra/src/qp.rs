//! The control problem of one interval: ActuatorForceTarget's cost
//! (`ActuatorForceTarget::computePerformanceVectors`, `prepareToOptimize`)
//!
//! ```text
//! min_f  sum_i w_i (a_i(f) - a_des,i)^2 + sum_j (f_j / F0_j)^2,   lo <= f <= hi
//! ```
//!
//! with `a(f) = a0 + A f` linear in the actuator forces. OpenSim first
//! solves the unbounded least squares (`dgelss`) and keeps it when it lies
//! within the bounds, else runs IPOPT on the bounded problem; both reach
//! the minimizer of this strictly convex quadratic, which a primal
//! active-set method on the normal equations finds exactly (every step
//! solves the free variables' system by Cholesky). Buffers are owned by
//! [`BoxQp`], so a solve allocates nothing.

use msk_mechanics::dense::{cholesky, cholesky_solve};

/// Why the bounded least squares did not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QpError {
    /// The free variables' matrix lost positive definiteness.
    #[error("the control problem's normal matrix is not positive definite")]
    NotPositiveDefinite,
    /// The active set kept changing.
    #[error("the active-set iteration did not converge in {0} iterations")]
    NoConvergence(usize),
}

/// Workspace of a box-constrained quadratic `min 0.5 x'Hx - g'x`.
#[derive(Debug, Clone)]
pub struct BoxQp {
    n: usize,
    free: Vec<bool>,
    idx: Vec<usize>,
    hff: Vec<f64>,
    rhs: Vec<f64>,
    target: Vec<f64>,
}

impl BoxQp {
    /// A workspace for `n` variables.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            free: vec![true; n],
            idx: Vec::with_capacity(n),
            hff: vec![0.0; n * n],
            rhs: vec![0.0; n],
            target: vec![0.0; n],
        }
    }

    /// Minimize `0.5 x'Hx - g'x` over `lo <= x <= hi` (`h` n x n, symmetric
    /// positive definite, column-major). `x` is the start (clamped into
    /// the box) and the result.
    pub fn solve(
        &mut self,
        h: &[f64],
        g: &[f64],
        lo: &[f64],
        hi: &[f64],
        x: &mut [f64],
    ) -> Result<(), QpError> {
        let n = self.n;
        for i in 0..n {
            x[i] = x[i].clamp(lo[i], hi[i]);
            self.free[i] = !(lo[i] == hi[i]);
        }
        let max_iter = 10 * n + 20;
        for _ in 0..max_iter {
            // Solve for the free variables with the fixed ones held.
            self.idx.clear();
            self.idx.extend((0..n).filter(|&i| self.free[i]));
            let m = self.idx.len();
            for (a, &i) in self.idx.iter().enumerate() {
                let mut r = g[i];
                for j in 0..n {
                    if !self.free[j] {
                        r -= h[j * n + i] * x[j];
                    }
                }
                self.rhs[a] = r;
                for (b, &j) in self.idx.iter().enumerate() {
                    self.hff[b * m + a] = h[j * n + i];
                }
            }
            if m > 0 {
                if !cholesky(&mut self.hff[..m * m], m) {
                    return Err(QpError::NotPositiveDefinite);
                }
                cholesky_solve(&self.hff[..m * m], m, &mut self.rhs[..m]);
            }
            self.target[..n].copy_from_slice(x);
            for (a, &i) in self.idx.iter().enumerate() {
                self.target[i] = self.rhs[a];
            }
            // Step towards the free solution until a bound blocks it.
            let mut alpha = 1.0;
            let mut blocking = None;
            for &i in &self.idx {
                let d = self.target[i] - x[i];
                if d > 0.0 && self.target[i] > hi[i] {
                    let a = (hi[i] - x[i]) / d;
                    if a < alpha {
                        alpha = a;
                        blocking = Some(i);
                    }
                } else if d < 0.0 && self.target[i] < lo[i] {
                    let a = (lo[i] - x[i]) / d;
                    if a < alpha {
                        alpha = a;
                        blocking = Some(i);
                    }
                }
            }
            for &i in &self.idx {
                x[i] += alpha * (self.target[i] - x[i]);
            }
            if let Some(i) = blocking {
                x[i] = if self.target[i] > hi[i] { hi[i] } else { lo[i] };
                self.free[i] = false;
                continue;
            }
            // At the free optimum: release the bound with the most
            // negative multiplier, if any.
            let mut worst = 0.0;
            let mut release = None;
            for i in (0..n).filter(|&i| !self.free[i] && lo[i] < hi[i]) {
                let mut grad = -g[i];
                for j in 0..n {
                    grad += h[j * n + i] * x[j];
                }
                // At a lower bound optimality needs grad >= 0, at an upper grad <= 0.
                let violation = if x[i] <= lo[i] { -grad } else { grad };
                if violation > worst {
                    worst = violation;
                    release = Some(i);
                }
            }
            match release {
                Some(i) => self.free[i] = true,
                None => return Ok(()),
            }
        }
        Err(QpError::NoConvergence(max_iter))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unbounded_minimum_and_one_active_bound() {
        // H = diag(2, 2), g = (2, 4): minimum at (1, 2).
        let h = [2.0, 0.0, 0.0, 2.0];
        let g = [2.0, 4.0];
        let mut qp = BoxQp::new(2);
        let mut x = [0.0, 0.0];
        let inf = f64::INFINITY;
        qp.solve(&h, &g, &[-inf, -inf], &[inf, inf], &mut x)
            .unwrap();
        assert!((x[0] - 1.0).abs() < 1e-12 && (x[1] - 2.0).abs() < 1e-12);
        let mut x = [0.0, 0.0];
        qp.solve(&h, &g, &[-inf, -inf], &[inf, 1.5], &mut x)
            .unwrap();
        assert!(
            (x[0] - 1.0).abs() < 1e-12 && (x[1] - 1.5).abs() < 1e-12,
            "{x:?}"
        );
    }

    #[test]
    fn coupled_variables_match_a_brute_force_search() {
        let h = [4.0, 1.0, 1.0, 3.0];
        let g = [1.0, -2.0];
        let (lo, hi) = ([0.0, -0.5], [1.0, 1.0]);
        let mut x = [0.5, 0.5];
        BoxQp::new(2).solve(&h, &g, &lo, &hi, &mut x).unwrap();
        let f = |a: f64, b: f64| 0.5 * (4.0 * a * a + 2.0 * a * b + 3.0 * b * b) - a + 2.0 * b;
        let mut best = (f64::INFINITY, 0.0, 0.0);
        for i in 0..=200 {
            for j in 0..=300 {
                let (a, b) = (i as f64 / 200.0, -0.5 + j as f64 / 200.0);
                if b <= 1.0 && f(a, b) < best.0 {
                    best = (f(a, b), a, b);
                }
            }
        }
        assert!(f(x[0], x[1]) <= best.0 + 1e-9, "{x:?} vs {best:?}");
        assert!((x[0] - best.1).abs() < 1e-2 && (x[1] - best.2).abs() < 1e-2);
    }
}
