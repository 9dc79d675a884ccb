//! Thelen2003Muscle's curves (`OpenSim/Actuators/Thelen2003Muscle.cpp`
//! calcfal, calcfpe, calcfse, calcdlceN, calcDdlceDaFalFv, calcfvInv).

use super::MuscleError;

/// The class-specific properties of a Thelen2003Muscle.
#[derive(Debug, Clone, PartialEq)]
pub struct ThelenParams {
    /// Shared muscle properties.
    pub geometry: super::MuscleGeometry,
    /// `FmaxTendonStrain` (default 0.04).
    pub fmax_tendon_strain: f64,
    /// `FmaxMuscleStrain` (default 0.6).
    pub fmax_muscle_strain: f64,
    /// `KshapeActive` (default 0.45).
    pub kshape_active: f64,
    /// `KshapePassive` (default 5).
    pub kshape_passive: f64,
    /// `Af` (default 0.25).
    pub af: f64,
    /// `Flen` (default 1.4).
    pub flen: f64,
    /// `fv_linear_extrap_threshold` (default 0.95).
    pub fv_linear_extrap_threshold: f64,
    /// `maximum_pennation_angle` (default acos(0.1)).
    pub maximum_pennation_angle: f64,
    /// `minimum_activation` (default 0.01).
    pub minimum_activation: f64,
}

/// Tolerance and iteration limit `calcActiveFiberForceAlongTendon` passes
/// to `calcfvInv`.
pub const FV_INV_TOL: f64 = 1e-6;
/// See [`FV_INV_TOL`].
pub const FV_INV_MAX_ITER: usize = 100;

impl ThelenParams {
    /// Checks of `extendFinalizeFromProperties`.
    pub fn validate(&self) -> Result<(), MuscleError> {
        let checks = [
            (
                self.fmax_tendon_strain > 0.0,
                "FmaxTendonStrain must be > 0",
            ),
            (
                self.fmax_muscle_strain > 0.0,
                "FmaxMuscleStrain must be > 0",
            ),
            (self.kshape_active > 0.0, "KshapeActive must be > 0"),
            (self.kshape_passive > 0.0, "KshapePassive must be > 0"),
            (self.af > 0.0, "Af must be > 0"),
            (self.flen > 1.0, "Flen must be > 1"),
            (
                self.fv_linear_extrap_threshold > 1.0 / self.flen,
                "fv_linear_extrap_threshold must be > 1/Flen",
            ),
        ];
        match checks.iter().find(|(ok, _)| !ok) {
            Some((_, m)) => Err(MuscleError::Curve {
                curve: "Thelen2003Muscle",
                message: (*m).to_string(),
            }),
            None => Ok(()),
        }
    }

    /// f_L = exp(-(l~-1)^2 / KshapeActive) and its derivative.
    pub fn active_force_length(&self, l: f64) -> [f64; 2] {
        let k = self.kshape_active;
        let t = l - 1.0;
        let f = (-(t * t) / k).exp();
        [f, -2.0 * t / k * f]
    }

    /// f_PE = (exp(kPE (l~-1)/e0) - 1)/(exp(kPE) - 1) for l~ > 1, else 0.
    pub fn passive_force_length(&self, l: f64) -> [f64; 2] {
        if l <= 1.0 {
            return [0.0, 0.0];
        }
        let (e0, kpe) = (self.fmax_muscle_strain, self.kshape_passive);
        let t = (kpe * (l - 1.0) / e0).exp();
        let d = kpe.exp() - 1.0;
        [(t - 1.0) / d, kpe / e0 * t / d]
    }

    /// Tendon force f_SE(strain): exponential toe to e_toe, then linear.
    pub fn tendon_force_length(&self, strain: f64) -> [f64; 2] {
        let e0 = self.fmax_tendon_strain;
        let k_toe = 3.0_f64;
        let f_toe = 33.0 / 100.0;
        let e3 = 3.0_f64.exp();
        let e_toe = (99.0 * e0 * e3) / (166.0 * e3 - 67.0);
        let k_lin = (67.0 / 100.0) / (e0 - e_toe);
        if strain > e_toe {
            [k_lin * (strain - e_toe) + f_toe, k_lin]
        } else if strain > 0.0 {
            let c = f_toe / (k_toe.exp() - 1.0);
            let ex = (k_toe * strain / e_toe).exp();
            [c * (ex - 1.0), c * k_toe / e_toe * ex]
        } else {
            [0.0, 0.0]
        }
    }

    /// Branch values of Thelen's eq. 6/7 for active force `fm` (b, db/dFm),
    /// and the point Fm0 where the linear extrapolation starts, if it does.
    fn fv_branch(&self, afl: f64, fm: f64) -> (f64, f64, Option<f64>) {
        let (af, flen) = (self.af, self.flen);
        let asy_e = afl * flen;
        let thresh = self.fv_linear_extrap_threshold;
        let ecc = |f: f64| {
            (
                (2.0 + 2.0 / af) * (afl * flen - f) / (flen - 1.0),
                -(2.0 + 2.0 / af) / (flen - 1.0),
            )
        };
        if fm > 0.0 && fm < asy_e * thresh {
            let (b, db) = if fm <= afl {
                (afl + fm / af, 1.0 / af)
            } else {
                ecc(fm)
            };
            (b, db, None)
        } else if fm <= 0.0 {
            (afl, 1.0 / af, Some(0.0))
        } else {
            let fm0 = thresh * asy_e;
            let (b, db) = ecc(fm0);
            (b, db, Some(fm0))
        }
    }

    /// Normalized fibre velocity for activation a, f_L and active force
    /// a f_L f_V (`calcdlceN`; lengthening positive, in units of v_max).
    pub fn fiber_velocity_from_force(&self, a: f64, fal: f64, fm: f64) -> f64 {
        let afl = a * fal;
        let g = 0.25 + 0.75 * a;
        match self.fv_branch(afl, fm) {
            (b, _, None) => g * (fm - afl) / b,
            (b, db, Some(fm0)) => {
                let v0 = g * (fm0 - afl) / b;
                let slope = g / b - (g * (fm0 - afl) / (b * b)) * db;
                v0 + slope * (fm - fm0)
            }
        }
    }

    /// d(dlceN)/dFm (`calcDdlceDaFalFv`).
    pub fn fiber_velocity_from_force_derivative(&self, a: f64, fal: f64, fm: f64) -> f64 {
        let afl = a * fal;
        let g = 0.25 + 0.75 * a;
        let (b, db, fm0) = self.fv_branch(afl, fm);
        let f = fm0.unwrap_or(fm);
        g / b - (g * (f - afl) / (b * b)) * db
    }

    /// f_V from normalized fibre velocity by Newton on Thelen's eq. 6/7,
    /// started at f_V = 1, as `calcfvInv` (same steps, so the same result).
    pub fn force_velocity_inverse(&self, a: f64, fal: f64, v: f64) -> Result<f64, MuscleError> {
        self.force_velocity_inverse_to(a, fal, v, FV_INV_TOL, FV_INV_MAX_ITER)
    }

    /// [`force_velocity_inverse`](Self::force_velocity_inverse) to another
    /// tolerance and iteration limit (`initMuscleState` passes its own).
    pub fn force_velocity_inverse_to(
        &self,
        a: f64,
        fal: f64,
        v: f64,
        tolerance: f64,
        max_iterations: usize,
    ) -> Result<f64, MuscleError> {
        let mut ferr = 1.0_f64;
        let mut iter = 0;
        let mut fm = a * fal;
        while ferr.abs() >= tolerance && iter < max_iterations {
            ferr = self.fiber_velocity_from_force(a, fal, fm) - v;
            let d = self.fiber_velocity_from_force_derivative(a, fal, fm);
            if d.abs() > super::pennation::SIGNIFICANT_REAL {
                fm -= ferr / d;
            }
            iter += 1;
        }
        if ferr.abs() < tolerance {
            Ok((fm / (a * fal)).max(0.0))
        } else {
            Err(MuscleError::NoConvergence {
                what: "Thelen2003Muscle force-velocity inverse",
                value: v,
            })
        }
    }
}
