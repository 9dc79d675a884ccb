//! The limited-memory BFGS approximation of the Lagrangian's Hessian
//! (`LimMemQuasiNewtonUpdater` with IPOPT's defaults: BFGS,
//! `B_0 = sigma I` with `sigma = s'y / s's` of the newest pair, history
//! from the options, reset after two successive skips).
//!
//! `W = sigma I + V V' - U U'` is kept as the dense matrix it equals:
//! `V = Y D^-1/2`, `U = sigma S C + V Lbar` with `M = Lt Lt' + sigma S'S
//! = C^-T C^-1`, `Lt = L D^-1/2`, `Lbar = Lt' C`, `D` the `s_i'y_i`, `L`
//! the strictly lower `s_i'y_j`. It is rebuilt on every accepted update
//! and kept on a skipped one.

use nalgebra::{DMatrix, DVector};

use super::{Evals, Iterate};

/// `sigma_safe_min`, `sigma_safe_max`.
const SIGMA_SAFE_MIN: f64 = 1e-8;
const SIGMA_SAFE_MAX: f64 = 1e8;
/// `limited_memory_max_skipping`.
const MAX_SKIPPING: usize = 2;
/// `limited_memory_init_val`.
const INIT_VAL: f64 = 1.0;

pub(crate) struct LimMem {
    n: usize,
    history: usize,
    s: Vec<DVector<f64>>,
    y: Vec<DVector<f64>>,
    sigma: f64,
    skipped: usize,
    last: Option<(DVector<f64>, DVector<f64>, DMatrix<f64>)>,
    w: DMatrix<f64>,
}

impl LimMem {
    pub(crate) fn new(n: usize, history: usize) -> Self {
        Self {
            n,
            history,
            s: Vec::new(),
            y: Vec::new(),
            sigma: INIT_VAL,
            skipped: 0,
            last: None,
            w: DMatrix::identity(n, n),
        }
    }

    /// The current approximation.
    pub(crate) fn w(&self) -> &DMatrix<f64> {
        &self.w
    }

    /// Its diagonal part `B_0 = sigma I`.
    pub(crate) fn sigma(&self) -> f64 {
        self.sigma
    }

    /// `UpdateHessian` at the current iterate.
    pub(crate) fn update(&mut self, curr: &Iterate, ev: &Evals, info: &mut String) {
        let Some((last_x, last_grad, last_jac)) = self.last.as_ref() else {
            self.reset(curr, ev);
            return;
        };
        if self.skipped >= MAX_SKIPPING {
            info.push_str("Wr");
            self.reset(curr, ev);
            return;
        }
        let s_new = &curr.x - last_x;
        // y = grad L(x_k, y_k) - grad L(x_{k-1}, y_k)
        let mut y_new = &ev.grad - last_grad;
        if !curr.y.is_empty() {
            y_new += ev.jac.tr_mul(&curr.y);
            y_new -= last_jac.tr_mul(&curr.y);
        }
        let mut skipping = false;
        if s_new.amax() < 100.0 * f64::EPSILON {
            skipping = true;
            info.push_str("WS");
        }
        let mut rebuilt = false;
        if !skipping {
            let s_ty = s_new.dot(&y_new);
            let tol = f64::EPSILON.sqrt();
            if s_ty <= tol * s_new.norm() * y_new.norm() {
                skipping = true;
            } else {
                if self.s.len() == self.history {
                    self.s.remove(0);
                    self.y.remove(0);
                }
                self.s.push(s_new.clone());
                self.y.push(y_new.clone());
                self.sigma = s_ty / s_new.norm_squared();
                if !(SIGMA_SAFE_MIN..=SIGMA_SAFE_MAX).contains(&self.sigma) {
                    self.sigma = self.sigma.clamp(SIGMA_SAFE_MIN, SIGMA_SAFE_MAX);
                    info.push_str("Wp");
                }
                if self.history > 0 {
                    match self.compact() {
                        Some(w) => {
                            self.w = w;
                            rebuilt = true;
                        }
                        // IPOPT skips the update when M is not positive
                        // definite, keeping the pairs already stored.
                        None => skipping = true,
                    }
                } else {
                    self.w = DMatrix::identity(self.n, self.n) * self.sigma;
                    rebuilt = true;
                }
            }
        }
        if rebuilt {
            self.skipped = 0;
        }
        if skipping {
            info.push_str("Ws");
            self.skipped += 1;
        }
        self.last = Some((curr.x.clone(), ev.grad.clone(), ev.jac.clone()));
    }

    fn reset(&mut self, curr: &Iterate, ev: &Evals) {
        self.last = Some((curr.x.clone(), ev.grad.clone(), ev.jac.clone()));
        self.s.clear();
        self.y.clear();
        self.skipped = 0;
        self.sigma = INIT_VAL;
        self.w = DMatrix::identity(self.n, self.n) * self.sigma;
    }

    /// `sigma I + V V' - U U'` from the stored pairs, `None` if `M` is
    /// not positive definite.
    fn compact(&self) -> Option<DMatrix<f64>> {
        let k = self.s.len();
        let n = self.n;
        let s = DMatrix::from_columns(&self.s);
        let y = DMatrix::from_columns(&self.y);
        let d: Vec<f64> = (0..k).map(|i| self.s[i].dot(&self.y[i])).collect();
        let dinv_sqrt: Vec<f64> = d.iter().map(|v| 1.0 / v.sqrt()).collect();
        // V = Y D^-1/2
        let mut v = y.clone();
        for (j, mut col) in v.column_iter_mut().enumerate() {
            col *= dinv_sqrt[j];
        }
        // Lt = L D^-1/2, L_ij = s_i'y_j for i > j
        let mut lt = DMatrix::zeros(k, k);
        for j in 0..k {
            for i in (j + 1)..k {
                lt[(i, j)] = self.s[i].dot(&self.y[j]) * dinv_sqrt[j];
            }
        }
        let mut m = &lt * lt.transpose();
        m += self.sigma * (s.transpose() * &s);
        let chol = m.cholesky()?;
        // J J' = M; C = J^-T
        let jl = chol.l();
        let c = jl
            .transpose()
            .solve_upper_triangular(&DMatrix::identity(k, k))?;
        let lbar = lt.transpose() * &c;
        let u = self.sigma * (&s * &c) + &v * lbar;
        let mut w = DMatrix::identity(n, n) * self.sigma;
        w += &v * v.transpose();
        w -= &u * u.transpose();
        Some(w)
    }
}
