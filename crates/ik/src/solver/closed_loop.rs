//! The closed-loop step of [`Solver`]: a feasible reduced-Hessian SQP step
//! with Levenberg-Marquardt damping, on the constraint manifold:
//!
//! ```text
//! dz = argmin g.dz + dz.(H_L + lambda D) dz / 2   over  E dz = 0
//! H_L = J^T J + sum_k nu_k d2c_k/dz2,   nu = least-squares multipliers
//! ```
//!
//! where `E` holds the active bounds, the loop rows and the degenerate
//! directions (below). The iterate is feasible, so there is no normal
//! step; the trial point is projected back onto `c = 0` by Gauss-Newton
//! with minimum-norm corrections ([`Solver::project`]), so every accepted
//! iterate is feasible and costs compare fairly. The constraint curvature
//! `sum nu_k d2c_k/dz2` (the derivative of the constraint Jacobian,
//! analytic from the joint transforms: [`LoopCurvature`]) is the term plain
//! Gauss-Newton with projection leaves out: the projection bends every
//! step along the curved loop and changes `G` by `nu . c''(dz, dz) / 2`,
//! which the model must predict or the iteration is only linear and
//! Levenberg-Marquardt's damping fights the projection. The markers' own
//! second derivatives stay out (Gauss-Newton), as for open chains.
//!
//! **Degenerate loop rows.** A weld between two chains that cannot each
//! produce the same relative twist loses rank: two mirror-symmetric
//! 5-degree-of-freedom arms (spherical shoulder, parallel elbow and wrist
//! hinges, the EHF&M lifting model) holding a welded box have a rank-5
//! weld all along a symmetric lift (singular value ratio ~1e-7). Along
//! that direction `u`, `u . c ~ kappa x^2`: first-order free, but the
//! feasible set is a band `|x| < sqrt(tolerance / kappa)` (~1e-6 rad)
//! and the least-squares multiplier `g . v / sigma` is huge. Gauss-Newton
//! in the first-order null space then steps along `x`, the projection
//! throws the point back across the band, and the iteration stalls. Here
//! such a direction (singular value below `WEAK` = 1e-5 of the largest)
//! gets no multiplier; the directions `x` it pins (the range of
//! `d2(u . c)/dz2` on the null space of the other held rows) are held, and
//! the step moves them to the centre of the band by Newton on that
//! quadratic (dropped for a retry when the markers prefer another point of
//! the band).
//!
//! Acceptance uses the Lagrangian because the projection leaves the loop
//! closed only to its tolerance (~1e-12), and `G` alone moves by `-nu . c`
//! with that residual: at the end of a tight solve this noise is larger
//! than the descent left, so acceptance on `G` would be decided by
//! rounding. The Lagrangian cancels the residual's first-order effect.

use super::*;

impl Solver<'_> {
    /// Project `z_trial` onto the loop constraints by Gauss-Newton with
    /// minimum-norm corrections, `dz = -sum_i a_i (u_i . c) / |a_i|^2`
    /// over the eigenvectors `u_i` of `C C^T` with `a_i = C^T u_i` (each
    /// `|a_i|` computed directly, not from the squared eigenvalue, so a
    /// singular value of 1e-7 keeps its digits). A degenerate direction
    /// (`|a_i|` below [`WEAK`] of the largest) is corrected only while its
    /// residual exceeds the tolerance: at the centre of its thin band
    /// `a_i` vanishes and a Newton step on what is left of `u_i . c`
    /// (second-order terms of the other directions) would jump far along
    /// the loop. Returns the final error.
    pub(super) fn project(&mut self) -> f64 {
        let (m, nc) = (self.m, self.ncon);
        let tol = self.settings.constraint_tolerance;
        let mut err = f64::INFINITY;
        for _ in 0..50 {
            self.map.expand(&self.z_trial, &mut self.q);
            kinematics::update_positions(self.model, &mut self.data, &self.q);
            self.loops
                .evaluate(self.model, &self.data, &self.map, &mut self.c, &mut self.cz);
            let e = max_abs(&self.c);
            if e.is_nan() || (e >= err * 0.9 && e <= tol) {
                return e;
            }
            err = e;
            let largest = gram_eigen(&self.cz, nc, m, &mut self.s_nc, &mut self.u_nc);
            let mut moved = false;
            for i in 0..nc {
                let uc: f64 = (0..nc).map(|r| self.u_nc[r * nc + i] * self.c[r]).sum();
                // NaN counts as weak: never divided by.
                let weak = self.s_nc[i * nc + i].partial_cmp(&(WEAK * WEAK * largest))
                    != Some(std::cmp::Ordering::Greater);
                if uc.abs() <= if weak { tol } else { tol * 1e-2 } {
                    continue;
                }
                for (k, a) in self.t.iter_mut().enumerate() {
                    *a = (0..nc)
                        .map(|r| self.u_nc[r * nc + i] * self.cz[r * m + k])
                        .sum();
                }
                let norm2: f64 = self.t.iter().map(|a| a * a).sum();
                if norm2.is_nan() || norm2 <= 0.0 {
                    continue;
                }
                let f = uc / norm2;
                for (z, &a) in self.z_trial.iter_mut().zip(&self.t) {
                    *z -= f * a;
                }
                moved = true;
            }
            if !moved {
                return e;
            }
        }
        self.map.expand(&self.z_trial, &mut self.q);
        kinematics::update_positions(self.model, &mut self.data, &self.q);
        self.loops.residual(&self.data, &mut self.c);
        max_abs(&self.c)
    }

    /// The normal equations at `z` and, with loop constraints, the held
    /// directions, the multipliers and the constraint curvature (see
    /// [`Self::constrained_step`]).
    ///
    /// The loop rows are split by the eigen-decomposition of `C C^T` (on
    /// the unknowns not held at a bound): a direction `u` with singular
    /// value below [`WEAK`] of the largest is degenerate, `u . c` vanishing
    /// to second order only. Two mirror-symmetric 5-degree-of-freedom
    /// arms holding a welded box are like this all along a symmetric
    /// lift: each arm misses the same relative twist, so the weld's six
    /// rows have rank five (singular value ratio ~1e-7) and `u . c ~
    /// kappa x^2` pins the coordinates `x` in the range of its Hessian on
    /// the null space. Those directions are held (the feasible set is thin
    /// there, of width `sqrt(tolerance / kappa)`), and `u` gets no
    /// multiplier (it would be `g . v / sigma`: huge and meaningless).
    pub(super) fn linearize(&mut self) {
        self.normal_equations();
        let (m, nc) = (self.m, self.ncon);
        if nc == 0 {
            return;
        }
        for (k, row) in self.cz_free.chunks_exact_mut(m).enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = if self.active[j] {
                    0.0
                } else {
                    self.cz[k * m + j]
                };
            }
        }
        let largest = gram_eigen(&self.cz_free, nc, m, &mut self.s_nc, &mut self.u_nc);
        let mut k = 0;
        for i in 0..m {
            if self.active[i] {
                let row = &mut self.held[k * m..(k + 1) * m];
                row.fill(0.0);
                row[i] = 1.0;
                k += 1;
            }
        }
        self.nu.fill(0.0);
        self.weak.clear();
        for i in 0..nc {
            let e = self.s_nc[i * nc + i];
            if e.is_nan() || e <= WEAK * WEAK * largest {
                self.weak.push(i);
                continue;
            }
            // Row u_i^T C' and the least-squares multiplier along it.
            let row = &mut self.held[k * m..(k + 1) * m];
            row.fill(0.0);
            for r in 0..nc {
                let u = self.u_nc[r * nc + i];
                for (x, &c) in row.iter_mut().zip(&self.cz_free[r * m..(r + 1) * m]) {
                    *x += u * c;
                }
            }
            let mu = -row.iter().zip(&self.g).map(|(a, b)| a * b).sum::<f64>() / e;
            for r in 0..nc {
                self.nu[r] += self.u_nc[r * nc + i] * mu;
            }
            k += 1;
        }
        self.nu_c = self.multiplied_residual();
        self.constraint_curvature();
        self.dz_normal.fill(0.0);
        self.centre = false;
        self.has_centre = false;
        if !self.weak.is_empty() {
            self.basis.factor(&self.held, k);
            let floor = 1e-6 * largest.sqrt();
            for w in 0..self.weak.len() {
                self.mm
                    .copy_from_slice(&self.weak_hessian[w * m * m..(w + 1) * m * m]);
                self.basis.reduce_matrix(&mut self.mm, 0.0, &mut self.t);
                symmetric_eigen(&mut self.mm, m, &mut self.mm_vectors);
                let top = (0..m)
                    .map(|j| self.mm[j * m + j].abs())
                    .fold(0.0f64, f64::max);
                if top <= floor {
                    continue;
                }
                let gradient = &self.weak_base[w * m..(w + 1) * m];
                for j in 0..m {
                    let curvature = self.mm[j * m + j];
                    if curvature.abs() > 1e-4 * top && k < 2 * m + nc {
                        let mut along = 0.0;
                        for (i, &gi) in gradient.iter().enumerate() {
                            let e = self.mm_vectors[i * m + j];
                            self.held[k * m + i] = e;
                            along += e * gi;
                        }
                        // Newton on the quadratic model of `u . c` along
                        // `e` (the doubled step of a double root), capped.
                        let d = (-along / curvature).clamp(-1e-2, 1e-2);
                        for i in 0..m {
                            self.dz_normal[i] += d * self.mm_vectors[i * m + j];
                        }
                        self.has_centre |= d != 0.0;
                        self.centre = self.has_centre;
                        k += 1;
                    }
                }
            }
        }
        self.basis.factor(&self.held, k);
    }

    /// `nu . c` with the residual in `c`.
    pub(super) fn multiplied_residual(&self) -> f64 {
        self.nu.iter().zip(&self.c).map(|(a, b)| a * b).sum()
    }

    /// `sum_k nu_k d2c_k/dz2` into `curvature`, and `d2(u . c)/dz2` for
    /// each degenerate direction `u`, from the derivative of the
    /// constraint Jacobian at `z` ([`LoopCurvature`]; the pose and the map
    /// are at `z`). Only the unknowns that move the loop count (columns of
    /// `C` above `1e-6` of the largest): the others, such as the trunk
    /// carrying a whole closed chain, change `C` only in proportion to
    /// `c`, which is zero here, and a pair with one of them takes the
    /// other's column (see [`symmetrize`]).
    pub(super) fn constraint_curvature(&mut self) {
        let (m, nc, nw) = (self.m, self.ncon, self.weak.len());
        let column_norm = |cz: &[f64], j: usize| -> f64 {
            (0..nc)
                .map(|k| cz[k * m + j] * cz[k * m + j])
                .sum::<f64>()
                .sqrt()
        };
        let largest = (0..m)
            .map(|j| column_norm(&self.cz, j))
            .fold(0.0f64, f64::max);
        for j in 0..m {
            self.computed[j] = column_norm(&self.cz, j) > 1e-6 * largest;
        }
        for i in 0..m {
            for (w, &e) in self.weak.iter().enumerate() {
                self.weak_base[w * m + i] = (0..nc)
                    .map(|k| self.u_nc[k * nc + e] * self.cz[k * m + i])
                    .sum();
            }
        }
        let (nu, u_nc, weak) = (&self.nu, &self.u_nc, &self.weak);
        let (model, data, map, q) = (self.model, &self.data, &self.map, &self.q);
        self.loop_curvature.evaluate(
            &self.loops,
            model,
            data,
            map,
            q,
            |_, r| nu[r],
            1,
            &mut self.curvature,
        );
        self.loop_curvature.evaluate(
            &self.loops,
            model,
            data,
            map,
            q,
            |w, r| u_nc[r * nc + weak[w]],
            nw,
            &mut self.weak_hessian[..nw * m * m],
        );
        let computed = &self.computed;
        for w in 0..=nw {
            let mat = if w == nw {
                &mut self.curvature[..]
            } else {
                &mut self.weak_hessian[w * m * m..(w + 1) * m * m]
            };
            symmetrize(mat, m, computed);
        }
    }

    /// The damped SQP step on the loop constraints: `dz` in the null space
    /// of the held directions (active bounds, loop rows, degenerate
    /// directions) minimising `g.dz + dz.(H_L + lambda D) dz / 2` with
    /// `H_L = J^T J + sum nu_k d2c_k/dz2`, the Hessian of the Lagrangian
    /// with the markers' own second derivatives left out (Gauss-Newton).
    /// The iterate is feasible, so there is no normal step: the
    /// projection that follows restores `c = 0` to second order. False
    /// when `H_L + lambda D` is not positive definite on the null space
    /// (the damping must grow).
    pub(super) fn constrained_step(&mut self) -> bool {
        let m = self.m;
        let max_diag = (0..m)
            .map(|i| self.h[i * m + i])
            .fold(0.0f64, f64::max)
            .max(1e-12);
        for ((a, &h), &k) in self.a.iter_mut().zip(&self.h).zip(&self.curvature) {
            *a = h + k;
        }
        for i in 0..m {
            let d = self.h[i * m + i].max(1e-6 * max_diag);
            self.a[i * m + i] += self.lambda * d + 1e-12 * max_diag;
        }
        if !self.centre {
            self.dz_normal.fill(0.0);
        }
        for i in 0..m {
            let ad: f64 = (0..m).map(|j| self.a[i * m + j] * self.dz_normal[j]).sum();
            self.dz[i] = -self.g[i] - ad;
        }
        self.basis.project_out(&mut self.dz);
        let scale = (0..m)
            .map(|i| self.a[i * m + i].abs())
            .fold(0.0f64, f64::max)
            .max(1e-12);
        self.basis.reduce_matrix(&mut self.a, scale, &mut self.t);
        envelope(&self.a, m, &mut self.first);
        if !cholesky(&mut self.a, m, &self.first) {
            return false;
        }
        cholesky_solve(&self.a, m, &self.first, &mut self.dz);
        self.basis.project_out(&mut self.dz);
        for (d, &n) in self.dz.iter_mut().zip(&self.dz_normal) {
            *d += n;
        }
        true
    }
}
