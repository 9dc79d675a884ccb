//! # msk-muscle: muscle models and muscle paths
//!
//! - the crate root: muscle models, force curves and rigid-tendon fibre
//!   kinematics, as OpenSim 4.6 evaluates them for static optimization and
//!   MuscleAnalysis (below);
//! - [`path`]: path geometry, lengths, speeds and moment arms of muscles and
//!   ligaments (`GeometryPath`, `MomentArmSolver`);
//! - [`wrap`]: wrap objects (sphere, cylinder, ellipsoid, torus) applied to
//!   a path as OpenSim's `PathWrap` does.
//!
//!
//! Classes and where their formulas come from (opensim-core @ 0435b081):
//! - `Thelen2003Muscle` ([`ThelenParams`], `OpenSim/Actuators/Thelen2003Muscle.cpp`):
//!   Gaussian active force-length, exponential passive and tendon curves,
//!   and a force-velocity relation defined through its inverse (Thelen's
//!   eq. 6/7, `calcdlceN`) that is inverted by Newton (`calcfvInv`).
//! - `Millard2012EquilibriumMuscle` ([`MillardCurves`]): quintic Bézier
//!   curves ([`bezier`], [`millard`]) built from the curve objects stored in
//!   the model.
//! - `DeGrooteFregly2016Muscle` ([`DeGrooteParams`]): analytic curves.
//!
//! Thelen and Millard share the fixed-width pennation model ([`pennation`]);
//! DeGroote computes the same geometry inline without clamping.
//!
//! [`dynamics`] evaluates a muscle's forces, velocities and powers at a
//! state (activation and fibre state, with each class's defaults), as
//! MuscleAnalysis reports them; [`equilibrium`] solves the fibre state of
//! an elastic tendon as `Model::equilibrateMuscles` does.
//!
//! `Schutte1993Muscle_Deprecated` has its own type, [`SchutteMuscle`]
//! (curves and the isometric equilibrium fibre length), outside
//! [`MuscleModel`].
//!
//! Not supported (from_force answers [`MuscleError::UnsupportedClass`]):
//! `Schutte1993Muscle_Deprecated`, `Delp1990Muscle_Deprecated` and
//! `Thelen2003Muscle_Deprecated`. Their curves are functions stored in the
//! model (`active_force_length_curve`, `passive_force_length_curve`,
//! `tendon_force_length_curve`, `force_velocity_curve`, SimmSpline-like),
//! and for SO OpenSim calls
//! `ActivationFiberLengthMuscle_Deprecated::calcInextensibleTendonActiveFiberForce`
//! (`OpenSim/Simulation/Model/ActivationFiberLengthMuscle_Deprecated.cpp`
//! l.403): `computeIsometricForce(s, a)` (an elastic-tendon equilibrium
//! solve of each class) times `evaluateForceLengthVelocityCurve(1, 1, v)`
//! with `v = -cos(alpha_opt) L' / (v_max l_opt)`. Schutte's isometric
//! solver is ported ([`SchutteMuscle::isometric_equilibrium`], used by
//! MuscleAnalysis); that SO force multiplier is not.

pub mod bezier;
pub mod degroote;
pub mod dynamics;
pub mod equilibrium;
pub mod millard;
pub mod path;
pub mod pennation;
pub mod schutte;
pub mod thelen;
pub mod wrap;

pub use degroote::DeGrooteParams;
pub use dynamics::{FiberStateVariable, MuscleDynamics, StatefulMuscle};
pub use millard::MillardCurves;
pub use pennation::FixedWidthPennation;
pub use schutte::SchutteMuscle;
pub use thelen::ThelenParams;

use msk_model::model::{Force, ForceKind, Muscle};
use pennation::SIGNIFICANT_REAL;

/// Why a muscle model could not be built or evaluated.
#[derive(Debug, thiserror::Error)]
pub enum MuscleError {
    /// The force is not a muscle.
    #[error("force {force:?} ({class}) is not a muscle")]
    NotAMuscle {
        /// Force name.
        force: String,
        /// Its class.
        class: String,
    },
    /// A muscle class whose curves are not ported.
    #[error("muscle {muscle:?}: class {class} is not supported (supported: Thelen2003Muscle, Millard2012EquilibriumMuscle, DeGrooteFregly2016Muscle)")]
    UnsupportedClass {
        /// Muscle name.
        muscle: String,
        /// Its class.
        class: String,
    },
    /// A property of a curve element is not a number.
    #[error("line {line}: <{property}>: {message}")]
    Property {
        /// Property tag.
        property: String,
        /// Line of the element.
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// Curve parameters that OpenSim rejects.
    #[error("{curve}: {message}")]
    Curve {
        /// Curve or class.
        curve: &'static str,
        /// What was wrong.
        message: String,
    },
    /// An iteration did not converge (OpenSim throws there too).
    #[error("{what} did not converge at {value}")]
    NoConvergence {
        /// What was solved.
        what: &'static str,
        /// Its input.
        value: f64,
    },
    /// The same errors, naming the muscle.
    #[error("muscle {muscle:?}: {source}")]
    InMuscle {
        /// Muscle name.
        muscle: String,
        /// The error.
        #[source]
        source: Box<MuscleError>,
    },
}

/// Properties every muscle class has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleGeometry {
    /// F0 (N).
    pub max_isometric_force: f64,
    /// Optimal fibre length (m).
    pub optimal_fiber_length: f64,
    /// Tendon slack length (m).
    pub tendon_slack_length: f64,
    /// Pennation angle at optimal fibre length (rad).
    pub pennation_angle_at_optimal: f64,
    /// Maximum contraction velocity (optimal fibre lengths per second).
    pub max_contraction_velocity: f64,
}

impl MuscleGeometry {
    fn of(m: &Muscle) -> Self {
        Self {
            max_isometric_force: m.max_isometric_force,
            optimal_fiber_length: m.optimal_fiber_length,
            tendon_slack_length: m.tendon_slack_length,
            pennation_angle_at_optimal: m.pennation_angle_at_optimal,
            max_contraction_velocity: m.max_contraction_velocity,
        }
    }

    /// Maximum fibre speed v_max l_opt (m/s).
    pub fn max_speed(&self) -> f64 {
        self.max_contraction_velocity * self.optimal_fiber_length
    }
}

/// Fibre kinematics with a rigid tendon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiberState {
    /// Musculotendon (path) length L_mt the state was computed from (m).
    pub musculotendon_length: f64,
    /// Musculotendon lengthening speed (m/s).
    pub lengthening_speed: f64,
    /// Fibre length l_f (m).
    pub fiber_length: f64,
    /// l_f / l_opt.
    pub normalized_fiber_length: f64,
    /// Pennation angle (rad).
    pub pennation_angle: f64,
    /// cos of the pennation angle.
    pub cos_pennation: f64,
    /// Fibre velocity (m/s, lengthening positive).
    pub fiber_velocity: f64,
    /// Fibre velocity / (v_max l_opt).
    pub normalized_fiber_velocity: f64,
    /// Tendon length L_mt - l_f cos(alpha) (m).
    pub tendon_length: f64,
}

/// A muscle's curves and parameters, by OpenSim class.
#[derive(Debug, Clone, PartialEq)]
pub enum MuscleModel {
    /// `Thelen2003Muscle`.
    Thelen(ThelenParams),
    /// `Millard2012EquilibriumMuscle`.
    Millard(Box<MillardCurves>),
    /// `DeGrooteFregly2016Muscle`.
    DeGroote(DeGrooteParams),
}

fn flag(force: &Force, m: &Muscle, name: &str, default: bool) -> bool {
    if let Some(v) = m.parameter(name) {
        return v != 0.0;
    }
    match force.extra.iter().find_map(|e| e.find(name)) {
        Some(e) => matches!(e.text.trim().to_ascii_lowercase().as_str(), "true" | "1"),
        None => default,
    }
}

impl MuscleModel {
    /// The model of a muscle force, from its class name, its numeric
    /// parameters and (Millard) its curve elements in `Force::extra`;
    /// OpenSim's constructor defaults where a property is absent.
    pub fn from_force(force: &Force) -> Result<Self, MuscleError> {
        let ForceKind::Muscle(m) = &force.kind else {
            return Err(MuscleError::NotAMuscle {
                force: force.name.clone(),
                class: force.class.clone(),
            });
        };
        Self::build(force, m).map_err(|e| MuscleError::InMuscle {
            muscle: force.name.clone(),
            source: Box::new(e),
        })
    }

    fn build(force: &Force, m: &Muscle) -> Result<Self, MuscleError> {
        let geometry = MuscleGeometry::of(m);
        let p = |name: &str, default: f64| m.parameter(name).unwrap_or(default);
        let max_pennation_default = 0.1_f64.acos();
        match force.class.as_str() {
            "Thelen2003Muscle" => {
                let t = ThelenParams {
                    geometry,
                    fmax_tendon_strain: p("FmaxTendonStrain", 0.04),
                    fmax_muscle_strain: p("FmaxMuscleStrain", 0.6),
                    kshape_active: p("KshapeActive", 0.45),
                    kshape_passive: p("KshapePassive", 5.0),
                    af: p("Af", 0.25),
                    flen: p("Flen", 1.4),
                    fv_linear_extrap_threshold: p("fv_linear_extrap_threshold", 0.95),
                    maximum_pennation_angle: p("maximum_pennation_angle", max_pennation_default),
                    minimum_activation: p("minimum_activation", 0.01),
                };
                t.validate()?;
                Ok(Self::Thelen(t))
            }
            "Millard2012EquilibriumMuscle" => {
                let el = |tag: &str| force.extra.iter().find_map(|e| e.find(tag));
                Ok(Self::Millard(Box::new(MillardCurves {
                    geometry,
                    maximum_pennation_angle: p("maximum_pennation_angle", max_pennation_default),
                    active_force_length: millard::ActiveForceLengthCurve::from_element(el(
                        "ActiveForceLengthCurve",
                    ))?,
                    force_velocity: millard::ForceVelocityCurve::from_element(el(
                        "ForceVelocityCurve",
                    ))?,
                    fiber_force_length: millard::FiberForceLengthCurve::from_element(el(
                        "FiberForceLengthCurve",
                    ))?,
                    tendon_force_length: millard::TendonForceLengthCurve::from_element(el(
                        "TendonForceLengthCurve",
                    ))?,
                })))
            }
            "DeGrooteFregly2016Muscle" => Ok(Self::DeGroote(DeGrooteParams {
                geometry,
                active_force_width_scale: p("active_force_width_scale", 1.0),
                passive_fiber_strain_at_one_norm_force: p(
                    "passive_fiber_strain_at_one_norm_force",
                    0.6,
                ),
                tendon_strain_at_one_norm_force: p("tendon_strain_at_one_norm_force", 0.049),
                ignore_passive_fiber_force: flag(force, m, "ignore_passive_fiber_force", false),
                fiber_damping: p("fiber_damping", 0.0),
            })),
            other => Err(MuscleError::UnsupportedClass {
                muscle: force.name.clone(),
                class: other.to_string(),
            }),
        }
    }

    /// The OpenSim class this model is.
    pub fn class_name(&self) -> &'static str {
        match self {
            Self::Thelen(_) => "Thelen2003Muscle",
            Self::Millard(_) => "Millard2012EquilibriumMuscle",
            Self::DeGroote(_) => "DeGrooteFregly2016Muscle",
        }
    }

    /// The shared muscle properties.
    pub fn geometry(&self) -> &MuscleGeometry {
        match self {
            Self::Thelen(t) => &t.geometry,
            Self::Millard(m) => &m.geometry,
            Self::DeGroote(d) => &d.geometry,
        }
    }

    /// The fixed-width pennation model (Thelen and Millard; DeGroote uses the
    /// same width with no angle limit).
    pub fn pennation(&self) -> FixedWidthPennation {
        let g = self.geometry();
        let max = match self {
            Self::Thelen(t) => t.maximum_pennation_angle,
            Self::Millard(m) => m.maximum_pennation_angle,
            Self::DeGroote(_) => std::f64::consts::FRAC_PI_2,
        };
        FixedWidthPennation::new(g.optimal_fiber_length, g.pennation_angle_at_optimal, max)
    }

    /// Millard's minimum fibre length: the larger of the active curve's
    /// minimum and the pennation model's (`extendFinalizeFromProperties`).
    fn millard_minimum_fiber_length(m: &MillardCurves, pen: &FixedWidthPennation) -> f64 {
        let active_min =
            m.active_force_length.min_norm_active_fiber_length * m.geometry.optimal_fiber_length;
        SIGNIFICANT_REAL.max(active_min.max(pen.minimum_fiber_length))
    }

    /// Active force-length multiplier and its derivative at l~.
    pub fn active_force_length(&self, normalized_fiber_length: f64) -> [f64; 2] {
        match self {
            Self::Thelen(t) => t.active_force_length(normalized_fiber_length),
            Self::Millard(m) => {
                first_two(m.active_force_length.curve.eval(normalized_fiber_length))
            }
            Self::DeGroote(d) => d.active_force_length(normalized_fiber_length),
        }
    }

    /// Passive fibre force-length multiplier and its derivative at l~.
    pub fn passive_force_length(&self, normalized_fiber_length: f64) -> [f64; 2] {
        match self {
            Self::Thelen(t) => t.passive_force_length(normalized_fiber_length),
            Self::Millard(m) => first_two(m.fiber_force_length.curve.eval(normalized_fiber_length)),
            Self::DeGroote(d) => d.passive_force_length(normalized_fiber_length),
        }
    }

    /// Force-velocity multiplier and its derivative at normalized fibre
    /// velocity v~ (lengthening positive). Thelen's is at activation 1,
    /// obtained by inverting its velocity relation as `calcfvInv` does.
    pub fn force_velocity(&self, normalized_fiber_velocity: f64) -> Result<[f64; 2], MuscleError> {
        let v = normalized_fiber_velocity;
        match self {
            Self::Thelen(t) => {
                let fv = t.force_velocity_inverse(1.0, 1.0, v)?;
                let dv_dfm = t.fiber_velocity_from_force_derivative(1.0, 1.0, fv);
                Ok([fv, 1.0 / dv_dfm])
            }
            Self::Millard(m) => Ok(first_two(m.force_velocity.curve.eval(v))),
            Self::DeGroote(_) => Ok(DeGrooteParams::force_velocity(v)),
        }
    }

    /// Normalized fibre velocity giving this force-velocity multiplier, for
    /// the classes that define it: Thelen (its eq. 6/7 at activation 1) and
    /// DeGroote. Millard2012EquilibriumMuscle has no inverse curve (see
    /// [`millard::ForceVelocityInverseCurve`] for OpenSim's separate class).
    pub fn force_velocity_inverse(&self, force_velocity_multiplier: f64) -> Option<f64> {
        match self {
            Self::Thelen(t) => {
                Some(t.fiber_velocity_from_force(1.0, 1.0, force_velocity_multiplier))
            }
            Self::Millard(_) => None,
            Self::DeGroote(_) => Some(DeGrooteParams::force_velocity_inverse(
                force_velocity_multiplier,
            )),
        }
    }

    /// Tendon force multiplier and its derivative (per unit strain) at
    /// tendon strain (l_T / l_ts - 1).
    pub fn tendon_force_length(&self, strain: f64) -> [f64; 2] {
        match self {
            Self::Thelen(t) => t.tendon_force_length(strain),
            Self::Millard(m) => first_two(m.tendon_force_length.curve.eval(1.0 + strain)),
            Self::DeGroote(d) => d.tendon_force_length(strain),
        }
    }

    /// Fibre kinematics with a rigid tendon, as the class's own length and
    /// velocity info computes it (what MuscleAnalysis reports):
    /// l_f = sqrt(h^2 + (L_mt - l_ts)^2), h = l_opt sin(alpha_opt), clamped
    /// at the class's minimum; alpha = asin(h / l_f); v_f = L_mt' cos(alpha).
    pub fn rigid_tendon_fiber(
        &self,
        musculotendon_length: f64,
        lengthening_speed: f64,
    ) -> FiberState {
        let g = *self.geometry();
        let lts = g.tendon_slack_length;
        let (fiber_length, pennation_angle, cos_pennation, tendon_length, fiber_velocity) =
            match self {
                Self::Thelen(_) => {
                    let pen = self.pennation();
                    let lf = pen.clamp_fiber_length(pen.fiber_length(musculotendon_length, lts));
                    let a = pen.pennation_angle(lf);
                    let c = a.cos();
                    (
                        lf,
                        a,
                        c,
                        musculotendon_length - lf * c,
                        pen.fiber_velocity(c, lengthening_speed, 0.0),
                    )
                }
                Self::Millard(m) => {
                    let pen = self.pennation();
                    let lmin = Self::millard_minimum_fiber_length(m, &pen);
                    let lf = pen.fiber_length(musculotendon_length, lts).max(lmin);
                    let a = pen.pennation_angle(lf);
                    let c = a.cos();
                    let lt = musculotendon_length - lf * c;
                    // A clamped fibre leaves the tendon slack: OpenSim sets the
                    // fibre velocity to zero then (calcFiberVelocityInfo).
                    let v = if lt < lts - SIGNIFICANT_REAL {
                        0.0
                    } else {
                        pen.fiber_velocity(c, lengthening_speed, 0.0)
                    };
                    (lf, a, c, lt, v)
                }
                Self::DeGroote(_) => {
                    let width = g.optimal_fiber_length * g.pennation_angle_at_optimal.sin();
                    let along = musculotendon_length - lts;
                    let lf = (along * along + width * width).sqrt();
                    let c = along / lf;
                    ((lf), (width / lf).asin(), c, lts, lengthening_speed * c)
                }
            };
        FiberState {
            musculotendon_length,
            lengthening_speed,
            fiber_length,
            normalized_fiber_length: fiber_length / g.optimal_fiber_length,
            pennation_angle,
            cos_pennation,
            fiber_velocity,
            normalized_fiber_velocity: fiber_velocity / g.max_speed(),
            tendon_length,
        }
    }

    /// F_opt / F0 as OpenSim's StaticOptimizationTarget gets it from
    /// `calcInextensibleTendonActiveFiberForce(s, 1)`, recomputed from the
    /// state's musculotendon length and speed along each class's own path:
    /// - Thelen: 0 if l_f <= l_min, else f_L(l~) fvInv(a=1, f_L, v~) cos(alpha);
    /// - Millard: 0 if l_f <= its minimum, else f_L(l~) f_V(v~) cos(alpha'),
    ///   where alpha' = calcPennationAngle(l~) (the normalized length passed
    ///   as a length in metres: OpenSim's quirk, kept);
    /// - DeGroote: f_L(l~) f_V(v~), with no cos(alpha) (its
    ///   `mdi.activeFiberForce` is the force along the fibre).
    pub fn so_force_multiplier(&self, state: &FiberState) -> Result<f64, MuscleError> {
        let g = *self.geometry();
        let (lmt, dlmt) = (state.musculotendon_length, state.lengthening_speed);
        match self {
            Self::Thelen(t) => {
                let pen = self.pennation();
                let lf = pen.fiber_length(lmt, g.tendon_slack_length);
                if lf <= pen.minimum_fiber_length {
                    return Ok(0.0);
                }
                let phi = pen.pennation_angle(lf);
                let v = pen.fiber_velocity(phi.cos(), dlmt, 0.0);
                let ln = pen.clamp_fiber_length(lf) / g.optimal_fiber_length;
                let vn = v / g.max_speed();
                let fal = t.active_force_length(ln)[0];
                let fv = t.force_velocity_inverse(1.0, fal, vn)?;
                Ok(fal * fv * phi.cos())
            }
            Self::Millard(m) => {
                let pen = self.pennation();
                let lf = pen.fiber_length(lmt, g.tendon_slack_length);
                let phi = pen.pennation_angle(lf);
                let v = pen.fiber_velocity(phi.cos(), dlmt, 0.0);
                if v.is_nan() || lf <= Self::millard_minimum_fiber_length(m, &pen) {
                    return Ok(0.0);
                }
                let ln = lf / g.optimal_fiber_length;
                let vn = v / g.max_speed();
                let fal = m.active_force_length.curve.eval(ln)[0];
                let fv = m.force_velocity.curve.eval(vn)[0];
                let phi_quirk = pen.pennation_angle(ln);
                Ok(fal * fv * phi_quirk.cos())
            }
            Self::DeGroote(d) => {
                let s = self.rigid_tendon_fiber(lmt, dlmt);
                let fal = d.active_force_length(s.normalized_fiber_length)[0];
                let fv = DeGrooteParams::force_velocity(s.normalized_fiber_velocity)[0];
                Ok(fal * fv)
            }
        }
    }
}

fn first_two([a, b, _]: [f64; 3]) -> [f64; 2] {
    [a, b]
}
