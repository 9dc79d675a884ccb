//! The fibre state `Model::equilibrateMuscles` gives an elastic-tendon
//! muscle (`computeInitialFiberEquilibrium`), what AnalyzeTool does every
//! frame when `solve_for_equilibrium_for_auxiliary_states` is on.
//!
//! - Thelen2003Muscle: `initMuscleState` (`OpenSim/Actuators/Thelen2003Muscle.cpp`):
//!   Newton on the fibre length with a halving line search, the path's
//!   lengthening speed shared between fibre and tendon by their
//!   stiffnesses, tolerance max(1e-8 F0, 10 SignificantReal), 20 iterations.
//! - Millard2012EquilibriumMuscle: `computeFiberEquilibrium(s, false)`, i.e.
//!   `estimateMuscleFiberState` with a static solution (f_V = 1, no
//!   damping force), 200 iterations.
//!
//! A fibre stopped at its minimum length is a solution with a warning in
//! OpenSim; here it is returned as the state. Not ported: DeGroote's
//! equilibrium (its normalized tendon force state keeps its value).

use super::dynamics::StatefulMuscle;
use super::pennation::{FixedWidthPennation, SIGNIFICANT_REAL};
use super::{MuscleError, MuscleModel, ThelenParams};

/// `SimTK::SqrtEps`.
const SQRT_EPS: f64 = 1.4901161193847656e-8;

/// The outcome of an equilibrium solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Equilibrium {
    /// Converged to this fibre state.
    Converged(f64),
    /// Stopped at the minimum fibre length (OpenSim warns and uses it).
    AtLowerBound(f64),
}

impl Equilibrium {
    /// The fibre state either way.
    pub fn state(self) -> f64 {
        match self {
            Self::Converged(x) | Self::AtLowerBound(x) => x,
        }
    }
}

/// d(alpha)/d(l_f) of the fixed-width pennation model.
fn dphi_dlce(pen: &FixedWidthPennation, lce: f64) -> f64 {
    let h = pen.height / lce;
    (-h / lce) / (1.0 - h * h).sqrt()
}

impl StatefulMuscle {
    /// The equilibrium fibre state at this path length, lengthening speed
    /// and activation state. A rigid tendon has none: its default state is
    /// returned.
    pub fn equilibrium(
        &self,
        length: f64,
        speed: f64,
        activation: f64,
    ) -> Result<Equilibrium, MuscleError> {
        if self.ignore_tendon_compliance {
            return Ok(Equilibrium::Converged(self.default_fiber_state));
        }
        let a = activation.clamp(self.minimum_activation, 1.0);
        match &self.model {
            MuscleModel::Thelen(_) => self.thelen_equilibrium(length, speed, a),
            MuscleModel::Millard(_) => self.millard_static_equilibrium(length, a),
            MuscleModel::DeGroote(_) => Err(MuscleError::Curve {
                curve: "DeGrooteFregly2016Muscle",
                message: "the fibre equilibrium solve is not ported".into(),
            }),
        }
    }

    fn thelen_equilibrium(&self, ml: f64, dml: f64, ma: f64) -> Result<Equilibrium, MuscleError> {
        let MuscleModel::Thelen(t) = &self.model else {
            unreachable!()
        };
        let tol = (1e-8 * t.geometry.max_isometric_force).max(10.0 * SIGNIFICANT_REAL);
        let mut it = ThelenIterate::new(t, self.model.pennation(), ml, dml, ma, tol);
        let lmin = it.pen.minimum_fiber_length;
        it.partials();
        it.velocity()?;
        it.force_error();
        it.partials();
        let (mut ferr_prev, mut lce_prev) = (it.ferr, it.lce);
        let mut iter = 0;
        while it.ferr.abs() > tol && iter < 20 {
            let dferr_dlce = it.dfmat_dlce - it.dft_dlce;
            let mut h = 1.0;
            while it.ferr.abs() >= ferr_prev.abs() {
                let delta = -h * ferr_prev / dferr_dlce;
                let lce = if delta.abs() > SIGNIFICANT_REAL {
                    lce_prev + delta
                } else {
                    // Stagnated: approach from the other side.
                    h = 0.0;
                    lce_prev - delta.signum() * SQRT_EPS
                };
                it.set_fiber_length(lce.max(lmin));
                it.force_error();
                if h <= SQRT_EPS {
                    break;
                }
                h *= 0.5;
            }
            (ferr_prev, lce_prev) = (it.ferr, it.lce);
            it.partials();
            it.velocity()?;
            iter += 1;
        }
        if it.ferr.abs() < tol {
            Ok(Equilibrium::Converged(it.lce))
        } else if it.lce <= lmin {
            Ok(Equilibrium::AtLowerBound(lmin))
        } else {
            Err(MuscleError::NoConvergence {
                what: "Thelen2003Muscle fibre equilibrium",
                value: ml,
            })
        }
    }

    fn millard_static_equilibrium(&self, ml: f64, ma: f64) -> Result<Equilibrium, MuscleError> {
        let MuscleModel::Millard(c) = &self.model else {
            unreachable!()
        };
        let fal_curve = self
            .millard_active_force_length()
            .expect("a Millard muscle keeps its adjusted curves");
        let g = c.geometry;
        let pen = self.model.pennation();
        let lmin = MuscleModel::millard_minimum_fiber_length(c, &pen);
        let (tsl, ofl, fiso) = (
            g.tendon_slack_length,
            g.optimal_fiber_length,
            g.max_isometric_force,
        );
        let tol = (1e-8 * fiso).max(10.0 * SIGNIFICANT_REAL);
        // Static: f_V = 1 and no fibre velocity, hence no damping force.
        let evaluate = |lce: f64| {
            let phi = pen.pennation_angle(lce);
            let (sinphi, cosphi) = phi.sin_cos();
            let tl = ml - lce * cosphi;
            let (lce_n, tl_n) = (lce / ofl, tl / tsl);
            let [fal, dfal, _] = fal_curve.curve.eval(lce_n);
            let [fpe, dfpe, _] = c.fiber_force_length.curve.eval(lce_n);
            let [fse, dfse, _] = c.tendon_force_length.curve.eval(tl_n);
            let fm = fiso * (ma * fal + fpe);
            let ferr = fm * cosphi - fse * fiso;
            let dfm_dlce = fiso * (ma * dfal + dfpe) / ofl;
            let dphi = dphi_dlce(&pen, lce);
            let dfmat_dlce = dfm_dlce * cosphi - fm * sinphi * dphi;
            let dft_dtl = dfse * fiso / tsl;
            let dtl_dlce = lce * sinphi * dphi - cosphi;
            (ferr, dfmat_dlce - dft_dtl * dtl_dlce)
        };
        let mut lce = pen.fiber_length(ml, tsl * 1.01).max(lmin);
        let (mut ferr, mut slope) = evaluate(lce);
        let (mut ferr_prev, mut lce_prev) = (ferr, lce);
        let mut iter = 0;
        while ferr.abs() > tol && iter < 200 {
            let mut h = 1.0;
            while ferr.abs() >= ferr_prev.abs() {
                let delta = -h * ferr_prev / slope;
                if delta.abs() > SIGNIFICANT_REAL {
                    lce = lce_prev + delta;
                } else {
                    lce = lce_prev - delta.signum() * SQRT_EPS;
                    h = 0.0;
                }
                lce = lce.max(lmin);
                ferr = evaluate(lce).0;
                if h <= SQRT_EPS {
                    break;
                }
                h *= 0.5;
            }
            (ferr_prev, lce_prev) = (ferr, lce);
            slope = evaluate(lce).1;
            iter += 1;
        }
        if ferr.abs() < tol {
            Ok(Equilibrium::Converged(lce.max(lmin)))
        } else if lce <= lmin {
            Ok(Equilibrium::AtLowerBound(lmin))
        } else {
            Err(MuscleError::NoConvergence {
                what: "Millard2012EquilibriumMuscle fibre equilibrium",
                value: ml,
            })
        }
    }
}

/// The variables of Thelen's `initMuscleState` loop; its lambdas are the
/// methods.
struct ThelenIterate<'a> {
    t: &'a ThelenParams,
    pen: FixedWidthPennation,
    ml: f64,
    dml: f64,
    ma: f64,
    tol: f64,
    lce: f64,
    phi: f64,
    cosphi: f64,
    tl: f64,
    fse: f64,
    fal: f64,
    fpe: f64,
    fv: f64,
    fm: f64,
    ferr: f64,
    dfmat_dlce: f64,
    dfmat_dlceat: f64,
    dft_dtl: f64,
    dft_dlce: f64,
}

impl<'a> ThelenIterate<'a> {
    fn new(
        t: &'a ThelenParams,
        pen: FixedWidthPennation,
        ml: f64,
        dml: f64,
        ma: f64,
        tol: f64,
    ) -> Self {
        let mut it = Self {
            t,
            pen,
            ml,
            dml,
            ma,
            tol,
            lce: 0.0,
            phi: 0.0,
            cosphi: 1.0,
            tl: 0.0,
            fse: 0.0,
            fal: 0.0,
            fpe: 0.0,
            fv: 1.0,
            fm: 0.0,
            ferr: f64::MAX,
            dfmat_dlce: 0.0,
            dfmat_dlceat: 0.0,
            dft_dtl: 0.0,
            dft_dlce: 0.0,
        };
        let lce = pen.fiber_length(ml, t.geometry.tendon_slack_length * 1.01);
        it.set_fiber_length(lce);
        it
    }

    /// `positionFunc` then `multipliersFunc`.
    fn set_fiber_length(&mut self, lce: f64) {
        let g = &self.t.geometry;
        self.lce = lce;
        self.phi = self.pen.pennation_angle(lce);
        self.cosphi = self.phi.cos();
        self.tl = self.ml - lce * self.cosphi;
        let lce_n = lce / g.optimal_fiber_length;
        self.fse = self
            .t
            .tendon_force_length(self.tl / g.tendon_slack_length - 1.0)[0];
        self.fal = self.t.active_force_length(lce_n)[0];
        self.fpe = self.t.passive_force_length(lce_n)[0];
    }

    /// `ferrFunc`.
    fn force_error(&mut self) {
        let fiso = self.t.geometry.max_isometric_force;
        self.fm = (self.ma * self.fal * self.fv + self.fpe) * fiso;
        self.ferr = self.fm * self.cosphi - self.fse * fiso;
    }

    /// `partialsFunc` (calcDFmDlce, calcDFmATDlce, calcDFseDtl, calcDFseDlce).
    fn partials(&mut self) {
        let g = &self.t.geometry;
        let (ofl, tsl, fiso) = (
            g.optimal_fiber_length,
            g.tendon_slack_length,
            g.max_isometric_force,
        );
        let (lce, vol) = (self.lce, self.pen.height);
        let lce_n = lce / ofl;
        let dfm_dlce = (self.ma * self.fv * self.t.active_force_length(lce_n)[1]
            + self.t.passive_force_length(lce_n)[1])
            * fiso
            / ofl;
        let (h2, l2) = (vol * vol, lce * lce);
        let dcos = h2 / (l2 * lce * (1.0 - h2 / l2).sqrt());
        self.dfmat_dlce = dfm_dlce * self.cosphi + self.fm * dcos;
        self.dfmat_dlceat = self.dfmat_dlce * self.cosphi;
        let dfse = self.t.tendon_force_length(self.tl / tsl - 1.0)[1];
        self.dft_dtl = dfse * fiso / tsl;
        let r = vol / lce;
        let dphi = -vol / (l2 * (1.0 - r * r).sqrt());
        let dtl_dlce = -self.phi.cos() + lce * self.phi.sin() * dphi;
        self.dft_dlce = dfse * dtl_dlce * fiso / tsl;
    }

    /// `velocityFunc`: the path's speed shared between tendon and fibre by
    /// their stiffnesses in series, then f_V at the fibre's share.
    fn velocity(&mut self) -> Result<(), MuscleError> {
        let k = self.dfmat_dlceat + self.dft_dtl;
        let dtl = if k.abs() > SIGNIFICANT_REAL && self.tl > self.t.geometry.tendon_slack_length {
            self.dfmat_dlceat / k * self.dml
        } else {
            self.dml
        };
        let dlce_n =
            self.pen.fiber_velocity(self.cosphi, self.dml, dtl) / self.t.geometry.max_speed();
        self.fv = self
            .t
            .force_velocity_inverse_to(self.ma, self.fal, dlce_n, self.tol, 100)?;
        Ok(())
    }
}
