//! The open-chain step of [`Solver`] (no welds or point constraints): each
//! iteration solves the damped Gauss-Newton step
//! `(J^T J + lambda D) dz = -J^T r`, with clamped coordinates at a bound
//! whose gradient points out held (active set) and the step clipped to
//! the bounds. With loop constraints the step is the closed-loop one
//! ([`super::closed_loop`]).

use super::*;

impl Solver<'_> {
    /// `H = J^T J`, `g = J^T r`, and the active bound set.
    pub(super) fn normal_equations(&mut self) {
        let m = self.m;
        self.h.fill(0.0);
        self.g.fill(0.0);
        for row in 0..self.nres {
            let jrow = &self.jr[row * m..(row + 1) * m];
            let rv = self.r[row];
            if rv == 0.0 && jrow.iter().all(|&v| v == 0.0) {
                continue;
            }
            for i in 0..m {
                let ji = jrow[i];
                if ji == 0.0 {
                    continue;
                }
                self.g[i] += ji * rv;
                for (h, &jj) in self.h[i * m..=i * m + i].iter_mut().zip(jrow) {
                    *h += ji * jj;
                }
            }
        }
        for i in 0..m {
            for j in 0..i {
                self.h[j * m + i] = self.h[i * m + j];
            }
            self.active[i] = (self.z[i] <= self.lower[i] && self.g[i] > 0.0)
                || (self.z[i] >= self.upper[i] && self.g[i] < 0.0);
        }
        if self.ncon > 0 {
            self.loops
                .evaluate(self.model, &self.data, &self.map, &mut self.c, &mut self.cz);
        }
    }

    /// Damped step into `dz`; false if the system could not be factored at
    /// this damping.
    pub(super) fn step(&mut self) -> bool {
        if self.ncon > 0 {
            return self.constrained_step();
        }
        let m = self.m;
        let max_diag = (0..m)
            .map(|i| self.h[i * m + i])
            .fold(0.0f64, f64::max)
            .max(1e-12);
        self.a.copy_from_slice(&self.h);
        for i in 0..m {
            let d = self.h[i * m + i].max(1e-6 * max_diag);
            self.a[i * m + i] += self.lambda * d + 1e-12 * max_diag;
        }
        for i in 0..m {
            if self.active[i] {
                for j in 0..m {
                    self.a[i * m + j] = 0.0;
                    self.a[j * m + i] = 0.0;
                }
                self.a[i * m + i] = 1.0;
            }
        }
        if !cholesky(&mut self.a, m) {
            return false;
        }
        for i in 0..m {
            self.dz[i] = if self.active[i] { 0.0 } else { -self.g[i] };
        }
        cholesky_solve(&self.a, m, &mut self.dz);
        true
    }
}
