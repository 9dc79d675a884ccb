//! The primal-dual system (`PDFullSpaceSolver`, `PDPerturbationHandler`,
//! the low-rank augmented-system solver over LAPACK).
//!
//! The full system in `(dx, dy, dz_L, dz_U)`
//!
//! ```text
//! (W + dx I) dx + J' dy - P_L dz_L + P_U dz_U = r_x
//!  J dx - dc dy                               = r_y
//!  Z_L P_L' dx + S_L dz_L                     = r_zL
//! -Z_U P_U' dx + S_U dz_U                     = r_zU
//! ```
//!
//! is reduced to the augmented system `[W + Sigma + dx I, J'; J, -dc I]`,
//! solved, and refined on the full system (at least one step, until the
//! residual ratio is below 1e-10). A new matrix goes through IPOPT's
//! inertia correction: its perturbations `dx`, `dc` start at the values
//! the handler chooses and grow until the inertia is `(n, m, 0)`. The
//! inertia test is IPOPT's in substance: the base matrix (the diagonal
//! `B_0 + Sigma` of the limited-memory Hessian) must have `m` negative
//! eigenvalues, i.e. its Schur complement be positive definite, and the
//! low-rank update must keep it so, which for the positive definite BFGS
//! matrix is the Cholesky test of `W + Sigma + dx I`. The solve itself is
//! a dense LU of the whole augmented matrix (IPOPT: LAPACK's `dgetrf` of
//! the base matrix and the Sherman-Morrison-Woodbury formula for the
//! update, the same solution up to rounding).

use nalgebra::{DMatrix, DVector};

use super::{Nlp, Solver, Unsupported};

/// A primal-dual vector: x, y (equality multipliers), z_L, z_U.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Kvec {
    pub x: DVector<f64>,
    pub y: DVector<f64>,
    pub zl: DVector<f64>,
    pub zu: DVector<f64>,
}

impl Kvec {
    pub(crate) fn amax(&self) -> f64 {
        self.x
            .amax()
            .max(self.y.amax())
            .max(self.zl.amax())
            .max(self.zu.amax())
    }

    pub(crate) fn scaled(&self, a: f64) -> Self {
        Self {
            x: &self.x * a,
            y: &self.y * a,
            zl: &self.zl * a,
            zu: &self.zu * a,
        }
    }

    /// `self += a * other`.
    pub(crate) fn axpy(&mut self, a: f64, other: &Kvec) {
        self.x.axpy(a, &other.x, 1.0);
        self.y.axpy(a, &other.y, 1.0);
        self.zl.axpy(a, &other.zl, 1.0);
        self.zu.axpy(a, &other.zu, 1.0);
    }
}

/// Structural degeneracy as the perturbation handler has found it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Degen {
    NotYet,
    No,
    Yes,
}

/// The handler's test of the current matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Test {
    None,
    C0X0,
    Cpos0,
    C0Xpos,
    CposXpos,
}

/// Why a factorization was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Factor {
    Ok,
    Singular,
    /// Wrong inertia, with fewer negative eigenvalues than `m` or not.
    WrongInertia {
        fewer: bool,
    },
}

/// Perturbation handler state and the factorization of the current matrix.
pub(crate) struct Kkt {
    n: usize,
    m: usize,
    hess_degenerate: Degen,
    jac_degenerate: Degen,
    degen_iters: usize,
    test: Test,
    delta_x_curr: f64,
    delta_c_curr: f64,
    delta_x_last: f64,
    delta_c_last: f64,
    wrong_inertia_called: bool,
    /// Which matrix the factorization belongs to: (iteration, iterate version).
    key: Option<(usize, u64)>,
    lu: Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>>,
}

/// `delta_xs_init`, `_min`, `_max`, growth factors, `delta_cd`.
const DELTA_XS_INIT: f64 = 1e-4;
const DELTA_XS_MIN: f64 = 1e-20;
const DELTA_XS_MAX: f64 = 1e20;
const DELTA_XS_FIRST_INC: f64 = 100.0;
const DELTA_XS_INC: f64 = 8.0;
const DELTA_XS_DEC: f64 = 1.0 / 3.0;
const DELTA_CD_VAL: f64 = 1e-8;
const DELTA_CD_EXP: f64 = 0.25;
const DEGEN_ITERS_MAX: usize = 3;
/// Iterative refinement settings.
const MIN_REFINEMENT_STEPS: usize = 1;
const MAX_REFINEMENT_STEPS: usize = 10;
const RESIDUAL_RATIO_MAX: f64 = 1e-10;
const RESIDUAL_RATIO_SINGULAR: f64 = 1e-5;
const RESIDUAL_IMPROVEMENT_FACTOR: f64 = 0.999999999;

impl Kkt {
    pub(crate) fn new(n: usize, m: usize) -> Self {
        Self {
            n,
            m,
            hess_degenerate: Degen::NotYet,
            jac_degenerate: Degen::NotYet,
            degen_iters: 0,
            test: Test::None,
            delta_x_curr: 0.0,
            delta_c_curr: 0.0,
            delta_x_last: 0.0,
            delta_c_last: 0.0,
            wrong_inertia_called: false,
            key: None,
            lu: None,
        }
    }

    fn delta_cd(mu: f64) -> f64 {
        DELTA_CD_VAL * mu.powf(DELTA_CD_EXP)
    }

    /// `finalize_test`.
    fn finalize_test(&mut self, info: &mut String) {
        match self.test {
            Test::None => {}
            Test::C0X0 => {
                if self.hess_degenerate == Degen::NotYet && self.jac_degenerate == Degen::NotYet {
                    self.hess_degenerate = Degen::No;
                    self.jac_degenerate = Degen::No;
                    info.push_str("Nhj ");
                } else if self.hess_degenerate == Degen::NotYet {
                    self.hess_degenerate = Degen::No;
                    info.push_str("Nh ");
                } else if self.jac_degenerate == Degen::NotYet {
                    self.jac_degenerate = Degen::No;
                    info.push_str("Nj ");
                }
            }
            Test::Cpos0 => {
                if self.hess_degenerate == Degen::NotYet {
                    self.hess_degenerate = Degen::No;
                    info.push_str("Nh ");
                }
                if self.jac_degenerate == Degen::NotYet {
                    self.degen_iters += 1;
                    if self.degen_iters >= DEGEN_ITERS_MAX {
                        self.jac_degenerate = Degen::Yes;
                        info.push_str("Dj ");
                    }
                    info.push('L');
                }
            }
            Test::C0Xpos => {
                if self.jac_degenerate == Degen::NotYet {
                    self.jac_degenerate = Degen::No;
                    info.push_str("Nj ");
                }
                if self.hess_degenerate == Degen::NotYet {
                    self.degen_iters += 1;
                    if self.degen_iters >= DEGEN_ITERS_MAX {
                        self.hess_degenerate = Degen::Yes;
                        info.push_str("Dh ");
                    }
                }
            }
            Test::CposXpos => {
                self.degen_iters += 1;
                if self.degen_iters >= DEGEN_ITERS_MAX {
                    self.hess_degenerate = Degen::Yes;
                    self.jac_degenerate = Degen::Yes;
                    info.push_str("Dhj ");
                }
                info.push('L');
            }
        }
    }

    /// `ConsiderNewSystem`: the first perturbation to try.
    fn consider_new_system(&mut self, mu: f64, info: &mut String) -> Result<(), Unsupported> {
        self.finalize_test(info);
        if self.delta_x_curr > 0.0 {
            self.delta_x_last = self.delta_x_curr;
        }
        if self.delta_c_curr > 0.0 {
            self.delta_c_last = self.delta_c_curr;
        }
        self.test = if self.hess_degenerate == Degen::NotYet || self.jac_degenerate == Degen::NotYet
        {
            Test::C0X0
        } else {
            Test::None
        };
        if self.jac_degenerate == Degen::Yes {
            self.delta_c_curr = Self::delta_cd(mu);
            info.push('l');
        } else {
            self.delta_c_curr = 0.0;
        }
        if self.hess_degenerate == Degen::Yes {
            self.delta_x_curr = 0.0;
            self.deltas_for_wrong_inertia(info)?;
        } else {
            self.delta_x_curr = 0.0;
        }
        self.wrong_inertia_called = false;
        Ok(())
    }

    /// `get_deltas_for_wrong_inertia`.
    fn deltas_for_wrong_inertia(&mut self, info: &mut String) -> Result<(), Unsupported> {
        if self.delta_x_curr == 0.0 {
            self.delta_x_curr = if self.delta_x_last == 0.0 {
                DELTA_XS_INIT
            } else {
                DELTA_XS_MIN.max(self.delta_x_last * DELTA_XS_DEC)
            };
        } else if self.delta_x_last == 0.0 || 1e5 * self.delta_x_last < self.delta_x_curr {
            self.delta_x_curr *= DELTA_XS_FIRST_INC;
        } else {
            self.delta_x_curr *= DELTA_XS_INC;
        }
        if self.delta_x_curr > DELTA_XS_MAX {
            self.delta_x_last = 0.0;
            info.push_str("dx");
            return Err(Unsupported(
                "the Hessian perturbation grew beyond its maximum (IPOPT would enter the restoration phase)"
                    .into(),
            ));
        }
        self.wrong_inertia_called = true;
        Ok(())
    }

    /// `PerturbForSingularity`.
    fn perturb_for_singularity(&mut self, mu: f64, info: &mut String) -> Result<(), Unsupported> {
        if self.hess_degenerate == Degen::NotYet || self.jac_degenerate == Degen::NotYet {
            match self.test {
                Test::C0X0 => {
                    if self.jac_degenerate == Degen::NotYet {
                        self.delta_c_curr = Self::delta_cd(mu);
                        self.test = Test::Cpos0;
                    } else {
                        self.deltas_for_wrong_inertia(info)?;
                        self.test = Test::C0Xpos;
                    }
                }
                Test::Cpos0 => {
                    self.delta_c_curr = 0.0;
                    self.deltas_for_wrong_inertia(info)?;
                    self.test = Test::C0Xpos;
                }
                Test::C0Xpos => {
                    self.delta_c_curr = Self::delta_cd(mu);
                    self.deltas_for_wrong_inertia(info)?;
                    self.test = Test::CposXpos;
                }
                Test::CposXpos => self.deltas_for_wrong_inertia(info)?,
                Test::None => {}
            }
        } else if self.delta_c_curr > 0.0 || self.wrong_inertia_called {
            self.deltas_for_wrong_inertia(info)?;
        } else {
            self.delta_c_curr = Self::delta_cd(mu);
            info.push('L');
        }
        Ok(())
    }

    /// `PerturbForWrongInertia`.
    fn perturb_for_wrong_inertia(&mut self, mu: f64, info: &mut String) -> Result<(), Unsupported> {
        self.finalize_test(info);
        match self.deltas_for_wrong_inertia(info) {
            Ok(()) => Ok(()),
            Err(_) if self.delta_c_curr == 0.0 => {
                self.delta_c_curr = Self::delta_cd(mu);
                self.delta_x_curr = 0.0;
                self.test = Test::None;
                if self.hess_degenerate == Degen::Yes {
                    self.hess_degenerate = Degen::NotYet;
                }
                self.deltas_for_wrong_inertia(info)
            }
            Err(e) => Err(e),
        }
    }

    /// Factor `[W + Sigma + dx I, J'; J, -dc I]` and test its inertia.
    fn factor(
        &mut self,
        w: &DMatrix<f64>,
        b0: f64,
        sigma: &DVector<f64>,
        jac: &DMatrix<f64>,
    ) -> Factor {
        let (n, m) = (self.n, self.m);
        let (dx, dc) = (self.delta_x_curr, self.delta_c_curr);
        // Base matrix: diagonal B_0 + Sigma + dx; its Schur complement
        // must be positive definite for m negative eigenvalues.
        if m > 0 {
            let h0 = sigma.map(|s| b0 + s + dx);
            let mut jh = jac.clone();
            for (j, mut col) in jh.column_iter_mut().enumerate() {
                col /= h0[j];
            }
            let mut schur = &jh * jac.transpose();
            for i in 0..m {
                schur[(i, i)] += dc;
            }
            if schur.cholesky().is_none() {
                return Factor::WrongInertia { fewer: true };
            }
        }
        let mut k = DMatrix::zeros(n + m, n + m);
        k.view_mut((0, 0), (n, n)).copy_from(w);
        for i in 0..n {
            k[(i, i)] += sigma[i] + dx;
        }
        k.view_mut((n, 0), (m, n)).copy_from(jac);
        k.view_mut((0, n), (n, m)).copy_from(&jac.transpose());
        for i in 0..m {
            k[(n + i, n + i)] = -dc;
        }
        let lu = k.lu();
        if !lu.is_invertible() {
            return Factor::Singular;
        }
        let mut h = w.clone();
        for i in 0..n {
            h[(i, i)] += sigma[i] + dx;
        }
        if h.cholesky().is_none() {
            return Factor::WrongInertia { fewer: false };
        }
        self.lu = Some(lu);
        Factor::Ok
    }
}

/// The `y` of `[I J'; J 0] [s; y] = [rhs; 0]`, or `None` if `J` has
/// dependent rows (the inertia test IPOPT applies to that system).
pub(crate) fn least_squares_y(jac: &DMatrix<f64>, rhs: &DVector<f64>) -> Option<DVector<f64>> {
    let jjt = jac * jac.transpose();
    let chol = jjt.cholesky()?;
    Some(chol.solve(&(jac * rhs)))
}

impl<P: Nlp> Solver<'_, P> {
    /// `PDFullSpaceSolver::Solve(alpha, 0, rhs, res, allow_inexact,
    /// improve_solution)`: `alpha K^-1 rhs`; `start` is the solution to
    /// refine (improve_solution), already for `K^-1 rhs`.
    pub(crate) fn pd_solve(
        &mut self,
        alpha: f64,
        rhs: &Kvec,
        allow_inexact: bool,
        start: Option<Kvec>,
    ) -> Result<Kvec, Unsupported> {
        // improve_solution: the given solution skips the first solve.
        let mut res = match start {
            Some(start) => start,
            None => self.solve_once(rhs)?,
        };
        if !allow_inexact {
            let mut resid = self.residuals(rhs, &res);
            let mut ratio = residual_ratio(rhs, &res, &resid);
            let mut ratio_old = ratio;
            let mut num = 0;
            while num < MIN_REFINEMENT_STEPS || ratio > RESIDUAL_RATIO_MAX {
                let corr = self.solve_once(&resid)?;
                res.axpy(-1.0, &corr);
                resid = self.residuals(rhs, &res);
                ratio = residual_ratio(rhs, &res, &resid);
                num += 1;
                if num > MIN_REFINEMENT_STEPS
                    && (num > MAX_REFINEMENT_STEPS
                        || ratio > RESIDUAL_IMPROVEMENT_FACTOR * ratio_old)
                {
                    // The LAPACK interface cannot improve its quality, so
                    // IPOPT pretends the system is singular unless the
                    // residual is already small.
                    if ratio < RESIDUAL_RATIO_SINGULAR {
                        self.info.string.push('S');
                        break;
                    }
                    return Err(Unsupported(format!(
                        "iterative refinement failed (residual ratio {ratio:e}); IPOPT would perturb the system as singular"
                    )));
                }
                ratio_old = ratio;
            }
        }
        Ok(res.scaled(alpha))
    }

    /// `SolveOnce`: reduce to the augmented system, factor if the matrix
    /// is new, solve, recover the bound-multiplier steps.
    fn solve_once(&mut self, rhs: &Kvec) -> Result<Kvec, Unsupported> {
        let (sl, su) = self.curr_slacks();
        let key = (self.iter, self.curr_version());
        if self.kkt.key != Some(key) {
            self.new_factorization()?;
            self.kkt.key = Some(key);
        }
        let (n, m) = (self.n, self.m);
        let mut b = DVector::zeros(n + m);
        b.rows_mut(0, n).copy_from(&rhs.x);
        for (k, &i) in self.bidx.iter().enumerate() {
            b[i] += rhs.zl[k] / sl[k];
            b[i] -= rhs.zu[k] / su[k];
        }
        b.rows_mut(n, m).copy_from(&rhs.y);
        let lu = self
            .kkt
            .lu
            .as_ref()
            .ok_or_else(|| Unsupported("no factorization of the primal-dual system".into()))?;
        let sol = lu
            .solve(&b)
            .ok_or_else(|| Unsupported("the primal-dual system is singular".into()))?;
        let dx = sol.rows(0, n).into_owned();
        let dy = sol.rows(n, m).into_owned();
        let nb = self.bidx.len();
        let mut dzl = DVector::zeros(nb);
        let mut dzu = DVector::zeros(nb);
        for (k, &i) in self.bidx.iter().enumerate() {
            dzl[k] = (rhs.zl[k] - self.curr.zl[k] * dx[i]) / sl[k];
            dzu[k] = (rhs.zu[k] + self.curr.zu[k] * dx[i]) / su[k];
        }
        Ok(Kvec {
            x: dx,
            y: dy,
            zl: dzl,
            zu: dzu,
        })
    }

    /// The perturbation loop of `SolveOnce` for a matrix not seen before.
    fn new_factorization(&mut self) -> Result<(), Unsupported> {
        let mu = self.mu;
        self.kkt.consider_new_system(mu, &mut self.info.string)?;
        let sigma = self.curr_sigma_x();
        loop {
            let status =
                self.kkt
                    .factor(self.hess.w(), self.hess.sigma(), &sigma, &self.curr_ev.jac);
            match status {
                Factor::Ok => break,
                Factor::Singular if self.m > 0 => self
                    .kkt
                    .perturb_for_singularity(mu, &mut self.info.string)?,
                Factor::WrongInertia { fewer: true } => {
                    self.kkt
                        .perturb_for_singularity(mu, &mut self.info.string)?;
                    self.info.string.push('a');
                }
                Factor::WrongInertia { .. } | Factor::Singular => self
                    .kkt
                    .perturb_for_wrong_inertia(mu, &mut self.info.string)?,
            }
        }
        self.info.regu_x = self.kkt.delta_x_curr;
        Ok(())
    }

    /// Residual of the full system, `K res - rhs` (`ComputeResiduals`).
    fn residuals(&self, rhs: &Kvec, res: &Kvec) -> Kvec {
        let (sl, su) = self.curr_slacks();
        let (dx, dc) = (self.kkt.delta_x_curr, self.kkt.delta_c_curr);
        let jac = &self.curr_ev.jac;
        let mut rx = self.hess.w() * &res.x;
        if self.m > 0 {
            rx += jac.tr_mul(&res.y);
        }
        for (k, &i) in self.bidx.iter().enumerate() {
            rx[i] += -res.zl[k] + res.zu[k];
        }
        rx += dx * &res.x - &rhs.x;
        let ry = jac * &res.x - dc * &res.y - &rhs.y;
        let nb = self.bidx.len();
        let mut rzl = DVector::zeros(nb);
        let mut rzu = DVector::zeros(nb);
        for (k, &i) in self.bidx.iter().enumerate() {
            rzl[k] = sl[k] * res.zl[k] + self.curr.zl[k] * res.x[i] - rhs.zl[k];
            rzu[k] = su[k] * res.zu[k] - self.curr.zu[k] * res.x[i] - rhs.zu[k];
        }
        Kvec {
            x: rx,
            y: ry,
            zl: rzl,
            zu: rzu,
        }
    }
}

/// `ComputeResidualRatio`.
fn residual_ratio(rhs: &Kvec, res: &Kvec, resid: &Kvec) -> f64 {
    let (nrm_rhs, nrm_res, nrm_resid) = (rhs.amax(), res.amax(), resid.amax());
    if nrm_rhs + nrm_res == 0.0 {
        nrm_resid
    } else {
        nrm_resid / (nrm_res.min(1e6 * nrm_rhs) + nrm_rhs)
    }
}
