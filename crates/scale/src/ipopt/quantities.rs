//! The derived quantities of an iterate (`IpoptCalculatedQuantities`):
//! slacks, complementarity, Lagrangian gradient, barrier objective,
//! optimality error, fraction to the boundary.

use nalgebra::DVector;

use super::kkt::Kvec;
use super::{Iterate, Nlp, Solver, Unsupported, S_MAX};

impl<P: Nlp> Solver<'_, P> {
    /// Slacks `x - x_L` and `x_U - x` of the bounded variables at `x`.
    /// IPOPT moves a bound when a slack falls below machine precision
    /// (`CalculateSafeSlack`); that is not replayed.
    pub(crate) fn slacks(
        &self,
        x: &DVector<f64>,
    ) -> Result<(DVector<f64>, DVector<f64>), Unsupported> {
        let nb = self.bidx.len();
        let mut sl = DVector::zeros(nb);
        let mut su = DVector::zeros(nb);
        for (k, &i) in self.bidx.iter().enumerate() {
            sl[k] = x[i] - self.xl[k];
            su[k] = self.xu[k] - x[i];
        }
        let s_min = f64::EPSILON * self.mu.min(1.0);
        if nb > 0 && (sl.min() < s_min || su.min() < s_min) {
            return Err(Unsupported(
                "a bound slack fell to machine precision (IPOPT would move the bound)".into(),
            ));
        }
        Ok((sl, su))
    }

    /// Current slacks (the current point always has valid ones).
    pub(crate) fn curr_slacks(&self) -> (DVector<f64>, DVector<f64>) {
        let nb = self.bidx.len();
        let mut sl = DVector::zeros(nb);
        let mut su = DVector::zeros(nb);
        for (k, &i) in self.bidx.iter().enumerate() {
            sl[k] = self.curr.x[i] - self.xl[k];
            su[k] = self.xu[k] - self.curr.x[i];
        }
        (sl, su)
    }

    /// `curr_grad_lag_x`: `grad f + J' y - P_L z_L + P_U z_U`.
    pub(crate) fn curr_grad_lag_x(&self) -> DVector<f64> {
        let mut g = self.curr_ev.grad.clone();
        if self.m > 0 {
            g += self.curr_ev.jac.tr_mul(&self.curr.y);
        }
        for (k, &i) in self.bidx.iter().enumerate() {
            g[i] += -self.curr.zl[k] + self.curr.zu[k];
        }
        g
    }

    /// `curr_dual_infeasibility(NORM_MAX)`.
    pub(crate) fn curr_dual_infeasibility_max(&self) -> f64 {
        self.curr_grad_lag_x().amax()
    }

    /// `curr_complementarity(0, NORM_MAX)`.
    pub(crate) fn curr_complementarity_max(&self) -> f64 {
        let (sl, su) = self.curr_slacks();
        let a = sl.component_mul(&self.curr.zl).amax();
        let b = su.component_mul(&self.curr.zu).amax();
        a.max(b)
    }

    /// `curr_nlp_error`: dual infeasibility and complementarity scaled by
    /// the multipliers' size (`s_max` 100), constraint violation.
    pub(crate) fn curr_nlp_error(&self) -> f64 {
        let nb = self.bidx.len() as f64;
        let zsum = self.curr.zl.lp_norm(1) + self.curr.zu.lp_norm(1);
        let s_c = if nb == 0.0 {
            1.0
        } else {
            (zsum / (2.0 * nb)).max(S_MAX) / S_MAX
        };
        let nd = (self.m as f64) + 2.0 * nb;
        let s_d = if nd == 0.0 {
            1.0
        } else {
            ((self.curr.y.lp_norm(1) + zsum) / nd).max(S_MAX) / S_MAX
        };
        let dual = self.curr_dual_infeasibility_max() / s_d;
        dual.max(self.curr_ev.c.amax())
            .max(self.curr_complementarity_max() / s_c)
    }

    /// `curr_barrier_error`: as the NLP error at the current barrier
    /// parameter (complementarity `s z - mu`, primal infeasibility).
    pub(crate) fn curr_barrier_error(&self) -> f64 {
        let nb = self.bidx.len() as f64;
        let zsum = self.curr.zl.lp_norm(1) + self.curr.zu.lp_norm(1);
        let s_c = if nb == 0.0 {
            1.0
        } else {
            (zsum / (2.0 * nb)).max(S_MAX) / S_MAX
        };
        let nd = (self.m as f64) + 2.0 * nb;
        let s_d = if nd == 0.0 {
            1.0
        } else {
            ((self.curr.y.lp_norm(1) + zsum) / nd).max(S_MAX) / S_MAX
        };
        let (sl, su) = self.curr_slacks();
        let mu = self.mu;
        let compl = sl
            .component_mul(&self.curr.zl)
            .iter()
            .chain(su.component_mul(&self.curr.zu).iter())
            .fold(0.0f64, |a, v| a.max((v - mu).abs()));
        (self.curr_dual_infeasibility_max() / s_d)
            .max(self.curr_ev.c.amax())
            .max(compl / s_c)
    }

    /// `avrg_compl` of an iterate.
    pub(crate) fn avrg_compl(&self, it: &Iterate) -> f64 {
        let nb = self.bidx.len();
        if nb == 0 {
            return 0.0;
        }
        let mut sum = 0.0;
        for (k, &i) in self.bidx.iter().enumerate() {
            sum += it.zl[k] * (it.x[i] - self.xl[k]);
        }
        for (k, &i) in self.bidx.iter().enumerate() {
            sum += it.zu[k] * (self.xu[k] - it.x[i]);
        }
        sum / (2 * nb) as f64
    }

    /// `Sigma_x = P_L S_L^-1 Z_L P_L' + P_U S_U^-1 Z_U P_U'` (diagonal).
    pub(crate) fn curr_sigma_x(&self) -> DVector<f64> {
        let (sl, su) = self.curr_slacks();
        let mut sigma = DVector::zeros(self.n);
        for (k, &i) in self.bidx.iter().enumerate() {
            sigma[i] += self.curr.zl[k] / sl[k];
            sigma[i] += self.curr.zu[k] / su[k];
        }
        sigma
    }

    /// Barrier objective `f - mu (sum log s_L + sum log s_U)`.
    pub(crate) fn barrier_obj(&self, f: f64, sl: &DVector<f64>, su: &DVector<f64>) -> f64 {
        let logs: f64 =
            sl.iter().map(|v| v.ln()).sum::<f64>() + su.iter().map(|v| v.ln()).sum::<f64>();
        f - self.mu * logs
    }

    /// Current barrier objective.
    pub(crate) fn curr_barrier_obj(&self) -> f64 {
        let (sl, su) = self.curr_slacks();
        self.barrier_obj(self.curr_ev.f, &sl, &su)
    }

    /// Constraint violation for the line search (1-norm).
    pub(crate) fn curr_theta(&self) -> f64 {
        self.curr_ev.c.lp_norm(1)
    }

    /// `curr_gradBarrTDelta`: the barrier gradient along the primal step.
    pub(crate) fn curr_grad_barr_t_delta(&self, dx: &DVector<f64>) -> f64 {
        let (sl, su) = self.curr_slacks();
        let mut g = self.curr_ev.grad.clone();
        for (k, &i) in self.bidx.iter().enumerate() {
            g[i] += -self.mu / sl[k];
            g[i] += self.mu / su[k];
        }
        g.dot(dx)
    }

    /// `primal_frac_to_the_bound(tau, dx)`.
    pub(crate) fn primal_frac_to_bound(&self, tau: f64, dx: &DVector<f64>) -> f64 {
        let (sl, su) = self.curr_slacks();
        let mut alpha = 1.0f64;
        for (k, &i) in self.bidx.iter().enumerate() {
            alpha = frac_to_bound_one(alpha, sl[k], dx[i], tau);
            alpha = frac_to_bound_one(alpha, su[k], -dx[i], tau);
        }
        alpha
    }

    /// `dual_frac_to_the_bound(tau, dz_L, dz_U)`.
    pub(crate) fn dual_frac_to_bound(&self, tau: f64, d: &Kvec) -> f64 {
        frac_to_bound(&self.curr.zl, &d.zl, tau).min(frac_to_bound(&self.curr.zu, &d.zu, tau))
    }

    /// The right-hand side of the barrier problem's Newton step:
    /// Lagrangian gradient, constraints, `s z - mu`.
    pub(crate) fn barrier_rhs(&self) -> Kvec {
        let (sl, su) = self.curr_slacks();
        Kvec {
            x: self.curr_grad_lag_x(),
            y: self.curr_ev.c.clone(),
            zl: sl.component_mul(&self.curr.zl).add_scalar(-self.mu),
            zu: su.component_mul(&self.curr.zu).add_scalar(-self.mu),
        }
    }
}

/// `DenseVector::FracToBound`: the largest step in `(0, 1]` keeping
/// `v + alpha d >= (1 - tau) v`.
pub(crate) fn frac_to_bound(v: &DVector<f64>, d: &DVector<f64>, tau: f64) -> f64 {
    v.iter()
        .zip(d.iter())
        .fold(1.0, |a, (&vi, &di)| frac_to_bound_one(a, vi, di, tau))
}

fn frac_to_bound_one(alpha: f64, v: f64, d: f64, tau: f64) -> f64 {
    if d < 0.0 {
        alpha.min(-tau / d * v)
    } else {
        alpha
    }
}
