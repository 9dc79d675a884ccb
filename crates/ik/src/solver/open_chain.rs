//! The open-chain step of [`Solver`] (no welds or point constraints): each
//! iteration solves the damped Gauss-Newton step
//! `(J^T J + lambda D) dz = -J^T r`, with clamped coordinates at a bound
//! whose gradient points out held (active set) and the step clipped to
//! the bounds. With loop constraints the step is the closed-loop one
//! ([`super::closed_loop`]).

use super::*;

impl Solver<'_> {
    /// `H = J^T J`, `g = J^T r`, and the active bound set. A marker's
    /// three rows of `J` share their nonzero columns (the coordinates that
    /// move it); they are added to `H` together, each entry taking the
    /// three products in row order as the row-by-row sum does (the
    /// products with a zero entry add exact zeros), so `H` and `g` are the
    /// dense sums with a third of the passes over `H`.
    pub(super) fn normal_equations(&mut self) {
        let m = self.m;
        self.h.fill(0.0);
        self.g.fill(0.0);
        let markers = 3 * self.tasks.markers.len();
        for row in (0..markers).step_by(3) {
            let j0 = &self.jr[row * m..(row + 1) * m];
            let j1 = &self.jr[(row + 1) * m..(row + 2) * m];
            let j2 = &self.jr[(row + 2) * m..(row + 3) * m];
            let (r0, r1, r2) = (self.r[row], self.r[row + 1], self.r[row + 2]);
            for i in 0..m {
                let (a0, a1, a2) = (j0[i], j1[i], j2[i]);
                if a0 == 0.0 && a1 == 0.0 && a2 == 0.0 {
                    continue;
                }
                // g in the row-by-row order, skipping zero entries as it does.
                for (a, r) in [(a0, r0), (a1, r1), (a2, r2)] {
                    if a != 0.0 {
                        self.g[i] += a * r;
                    }
                }
                let h = &mut self.h[i * m..i * m + i + 1];
                for (k, x) in h.iter_mut().enumerate() {
                    let mut v = *x;
                    v += a0 * j0[k];
                    v += a1 * j1[k];
                    v += a2 * j2[k];
                    *x = v;
                }
            }
        }
        for row in markers..self.nres {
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
        envelope(&self.a, m, &mut self.first);
        if !cholesky(&mut self.a, m, &self.first) {
            return false;
        }
        for i in 0..m {
            self.dz[i] = if self.active[i] { 0.0 } else { -self.g[i] };
        }
        cholesky_solve(&self.a, m, &self.first, &mut self.dz);
        true
    }
}
