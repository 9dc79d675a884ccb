//! A muscle's forces, velocities and powers at a state, as OpenSim's
//! `Muscle` interface computes them (`calcMuscleLengthInfo`,
//! `calcFiberVelocityInfo`, `calcMuscleDynamicsInfo`, `calcMusclePower`) for
//! MuscleAnalysis.
//!
//! A state is the path's length and lengthening speed, the activation
//! state and, for an elastic tendon, the fibre's state: the fibre length
//! (Thelen2003Muscle, Millard2012EquilibriumMuscle) or the normalized
//! tendon force (DeGrooteFregly2016Muscle, explicit tendon dynamics).
//! [`StatefulMuscle`] holds the curves and the state properties OpenSim
//! reads with its defaults (`default_activation`, `minimum_activation`,
//! `default_fiber_length`, `fiber_damping`, ...); an AnalyzeTool run with
//! only a coordinates file evaluates every muscle at those defaults.
//!
//! Sources (opensim-core @ 0435b081): `OpenSim/Actuators/Thelen2003Muscle.cpp`
//! (length, velocity and dynamics infos; fibre clamped at its minimum when
//! shortening), `Millard2012EquilibriumMuscle.cpp` (rigid, elastic undamped
//! and elastic damped fibre velocity; the finalize-time curve adjustments:
//! the active force-length minimum is 0 with damping or a rigid tendon, at
//! least 0.1 without, and the inverse force-velocity curve's end slopes are
//! half the near-vmax slopes), `DeGrooteFregly2016Muscle.cpp` (helpers
//! `calc...InfoHelper`; activation not clamped).
//!
//! Thelen2003Muscle with `ignore_tendon_compliance` is rejected by OpenSim
//! 4.6 ("not currently implemented"); here it gets the rigid-tendon fibre
//! kinematics and Thelen's activation-dependent force-velocity relation, the
//! relation OpenSim's `calcInextensibleTendonActiveFiberForce` uses.

use super::millard::{ActiveForceLengthCurve, ForceVelocityCurve, ForceVelocityInverseCurve};
use super::pennation::SIGNIFICANT_REAL;
use super::{MuscleError, MuscleModel};
use msk_model::model::{Force, ForceKind};

/// Millard's `MIN_NONZERO_DAMPING_COEFFICIENT`: below it the fibre is undamped.
const MIN_NONZERO_DAMPING: f64 = 0.001;

/// The fibre's state variable of an elastic-tendon muscle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FiberStateVariable {
    /// Rigid tendon: no state, the fibre follows the path.
    None,
    /// `fiber_length` (m).
    FiberLength,
    /// `normalized_tendon_force` (DeGroote).
    NormalizedTendonForce,
}

impl FiberStateVariable {
    /// The state's name in a states file (`<muscle>.<name>` or
    /// `/forceset/<muscle>/<name>`).
    pub fn name(self) -> Option<&'static str> {
        match self {
            Self::None => None,
            Self::FiberLength => Some("fiber_length"),
            Self::NormalizedTendonForce => Some("normalized_tendon_force"),
        }
    }
}

/// A muscle's curves with its state properties and the curves adjusted
/// as the class adjusts them when the model is finalized.
#[derive(Debug, Clone, PartialEq)]
pub struct StatefulMuscle {
    /// Curves and parameters.
    pub model: MuscleModel,
    /// `default_activation` (Thelen, Millard 0.05; DeGroote 0.5).
    pub default_activation: f64,
    /// Lower activation bound (`minimum_activation`: Thelen, Millard 0.01;
    /// DeGroote 0, its activation is not clamped).
    pub minimum_activation: f64,
    /// `ignore_activation_dynamics`: the activation is then the control,
    /// which an AnalyzeTool run without controls leaves at 0.
    pub ignore_activation_dynamics: bool,
    /// `ignore_tendon_compliance`.
    pub ignore_tendon_compliance: bool,
    /// `default_fiber_length` (0.1 m), or DeGroote's
    /// `default_normalized_tendon_force` (0.5).
    pub default_fiber_state: f64,
    /// `fiber_damping` (Millard 0.1, DeGroote 0); Millard's below 0.001 is 0.
    pub fiber_damping: f64,
    millard: Option<Box<MillardAdjusted>>,
}

/// Millard's curves as `extendFinalizeFromProperties` leaves them.
#[derive(Debug, Clone, PartialEq)]
struct MillardAdjusted {
    active_force_length: ActiveForceLengthCurve,
    force_velocity: ForceVelocityCurve,
    force_velocity_inverse: ForceVelocityInverseCurve,
}

/// Everything MuscleAnalysis reports of one muscle at one state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MuscleDynamics {
    /// The activation used (clamped as the class clamps it).
    pub activation: f64,
    /// Path length (m).
    pub length: f64,
    /// Fibre length (m).
    pub fiber_length: f64,
    /// Tendon length (m).
    pub tendon_length: f64,
    /// Fibre length / optimal fibre length.
    pub normalized_fiber_length: f64,
    /// Pennation angle (rad).
    pub pennation_angle: f64,
    /// The class's cosine of the pennation angle (DeGroote's is the fibre
    /// length along the tendon over the fibre length, negative when the
    /// path is shorter than the tendon).
    pub cos_pennation: f64,
    /// Fibre velocity (m/s, lengthening positive).
    pub fiber_velocity: f64,
    /// Fibre velocity / (v_max l_opt).
    pub normalized_fiber_velocity: f64,
    /// Pennation angular velocity (rad/s).
    pub pennation_angular_velocity: f64,
    /// Tendon force (N): the muscle's actuation.
    pub tendon_force: f64,
    /// Fibre force (N), active plus passive.
    pub fiber_force: f64,
    /// Active fibre force (N).
    pub active_fiber_force: f64,
    /// Passive fibre force (N), elastic plus damping.
    pub passive_fiber_force: f64,
    /// Active fibre force times cos(pennation).
    pub active_fiber_force_along_tendon: f64,
    /// Passive fibre force times cos(pennation).
    pub passive_fiber_force_along_tendon: f64,
    /// Power of the active (and damping) fibre force (W).
    pub fiber_active_power: f64,
    /// Power of the elastic fibre force (W).
    pub fiber_passive_power: f64,
    /// Power of the tendon force (W).
    pub tendon_power: f64,
    /// -lengthening speed x tendon force (W).
    pub muscle_actuator_power: f64,
}

/// A boolean property of a muscle (`true`/`false` text, or a number).
fn flag(force: &Force, name: &str, default: bool) -> bool {
    let ForceKind::Muscle(m) = &force.kind else {
        return default;
    };
    if let Some(v) = m.parameter(name) {
        return v != 0.0;
    }
    match force.extra.iter().find(|e| e.tag == name) {
        Some(e) => matches!(e.text.trim().to_ascii_lowercase().as_str(), "true" | "1"),
        None => default,
    }
}

impl StatefulMuscle {
    /// The muscle of a force element, with OpenSim's class defaults where
    /// a property is absent.
    pub fn from_force(force: &Force) -> Result<Self, MuscleError> {
        let model = MuscleModel::from_force(force)?;
        let ForceKind::Muscle(m) = &force.kind else {
            unreachable!("MuscleModel::from_force accepts muscles only");
        };
        let p = |name: &str, default: f64| m.parameter(name).unwrap_or(default);
        let rigid = m.ignore_tendon_compliance;
        let (default_activation, minimum_activation, default_fiber_state, fiber_damping) =
            match &model {
                MuscleModel::Thelen(t) => (
                    p("default_activation", 0.05),
                    t.minimum_activation,
                    p("default_fiber_length", 0.1),
                    0.0,
                ),
                MuscleModel::Millard(_) => {
                    let damping = p("fiber_damping", 0.1);
                    (
                        p("default_activation", 0.05),
                        p("minimum_activation", 0.01).clamp(0.0, 1.0),
                        p("default_fiber_length", 0.1),
                        if damping < MIN_NONZERO_DAMPING {
                            0.0
                        } else {
                            damping
                        },
                    )
                }
                MuscleModel::DeGroote(d) => (
                    p("default_activation", 0.5),
                    0.0,
                    p("default_normalized_tendon_force", 0.5),
                    d.fiber_damping,
                ),
            };
        let millard = match &model {
            MuscleModel::Millard(c) => {
                let fal = &c.active_force_length;
                let mut fv = c.force_velocity.shape;
                // extendFinalizeFromProperties: the classic (undamped,
                // elastic) model needs a strictly positive f_L and f_V
                // slopes; the damped and rigid ones allow a zero f_L.
                let undamped_elastic = !rigid && fiber_damping == 0.0;
                let minimum_value = if undamped_elastic {
                    fal.minimum_value.max(0.1)
                } else {
                    0.0
                };
                if undamped_elastic {
                    fv.concentric_slope_at_vmax = fv
                        .concentric_slope_at_vmax
                        .max(0.5 * fv.concentric_slope_near_vmax);
                    fv.eccentric_slope_at_vmax = fv
                        .eccentric_slope_at_vmax
                        .max(0.5 * fv.eccentric_slope_near_vmax);
                }
                let mut inverse = fv;
                inverse.concentric_slope_at_vmax = 0.5 * fv.concentric_slope_near_vmax;
                inverse.eccentric_slope_at_vmax = 0.5 * fv.eccentric_slope_near_vmax;
                let named = |e: MuscleError| MuscleError::InMuscle {
                    muscle: force.name.clone(),
                    source: Box::new(e),
                };
                Some(Box::new(MillardAdjusted {
                    active_force_length: ActiveForceLengthCurve::new(
                        fal.min_norm_active_fiber_length,
                        fal.transition_norm_fiber_length,
                        fal.max_norm_active_fiber_length,
                        fal.shallow_ascending_slope,
                        minimum_value,
                    )
                    .map_err(named)?,
                    force_velocity: ForceVelocityCurve::new(fv).map_err(named)?,
                    force_velocity_inverse: ForceVelocityInverseCurve::new(inverse)
                        .map_err(named)?,
                }))
            }
            _ => None,
        };
        Ok(Self {
            model,
            default_activation,
            minimum_activation,
            ignore_activation_dynamics: flag(force, "ignore_activation_dynamics", false),
            ignore_tendon_compliance: rigid,
            default_fiber_state,
            fiber_damping,
            millard,
        })
    }

    /// The fibre's state variable, if the tendon is elastic.
    pub fn fiber_state(&self) -> FiberStateVariable {
        match (&self.model, self.ignore_tendon_compliance) {
            (_, true) => FiberStateVariable::None,
            (MuscleModel::DeGroote(_), false) => FiberStateVariable::NormalizedTendonForce,
            (_, false) => FiberStateVariable::FiberLength,
        }
    }

    /// The activation a run without a states file uses: the default
    /// activation, or the control (0) when activation dynamics are ignored.
    pub fn initial_activation(&self) -> f64 {
        if self.ignore_activation_dynamics {
            0.0
        } else {
            self.default_activation
        }
    }

    fn clamp_activation(&self, a: f64) -> f64 {
        match self.model {
            MuscleModel::DeGroote(_) => a,
            _ => a.clamp(self.minimum_activation, 1.0),
        }
    }

    /// Forces, velocities and powers at path length `length` and
    /// lengthening speed `speed`, activation state `activation`, and fibre
    /// state `fiber_state` (ignored with a rigid tendon).
    pub fn evaluate(
        &self,
        length: f64,
        speed: f64,
        activation: f64,
        fiber_state: f64,
    ) -> Result<MuscleDynamics, MuscleError> {
        let a = self.clamp_activation(activation);
        let mut d = match (&self.model, self.ignore_tendon_compliance) {
            (MuscleModel::Thelen(_), true) => self.thelen_rigid(length, speed, a)?,
            (MuscleModel::Thelen(_), false) => self.thelen_elastic(length, speed, a, fiber_state),
            (MuscleModel::Millard(_), rigid) => {
                self.millard(length, speed, a, fiber_state, rigid)?
            }
            (MuscleModel::DeGroote(p), rigid) => p.dynamics(length, speed, a, fiber_state, rigid),
        };
        d.activation = a;
        d.length = length;
        d.active_fiber_force_along_tendon = d.active_fiber_force * d.cos_pennation;
        d.passive_fiber_force_along_tendon = d.passive_fiber_force * d.cos_pennation;
        d.muscle_actuator_power = -speed * d.tendon_force;
        Ok(d)
    }

    /// Thelen with its fibre-length state (`calcFiberVelocityInfo`: the
    /// fibre velocity inverts the force-velocity relation at the tendon's
    /// force).
    fn thelen_elastic(&self, length: f64, speed: f64, a: f64, state: f64) -> MuscleDynamics {
        let MuscleModel::Thelen(t) = &self.model else {
            unreachable!()
        };
        let g = t.geometry;
        let pen = self.model.pennation();
        let lf = pen.clamp_fiber_length(state);
        let ln = lf / g.optimal_fiber_length;
        let phi = pen.pennation_angle(lf);
        let (sin, cos) = phi.sin_cos();
        let lt = length - lf * cos;
        let fse = t.tendon_force_length(lt / g.tendon_slack_length - 1.0)[0];
        let fal = t.active_force_length(ln)[0];
        let fpe = t.passive_force_length(ln)[0];
        let afalfv = fse / cos - fpe;
        let mut fv = afalfv / (a * fal);
        let mut vn = t.fiber_velocity_from_force(a, fal, afalfv);
        let mut v = vn * g.max_speed();
        let mut dphi = pennation_angular_velocity(&self.model, phi, lf, v);
        let mut dtl = speed - v * cos + lf * sin * dphi;
        let clamped = state <= pen.minimum_fiber_length && vn <= 0.0;
        if clamped {
            (v, vn, dphi, dtl, fv) = (0.0, 0.0, 0.0, speed, 1.0);
        }
        let f0 = g.max_isometric_force;
        let (active, total) = if clamped {
            (0.0, 0.0)
        } else {
            (a * fal * fv * f0, (a * fal * fv + fpe) * f0)
        };
        MuscleDynamics {
            fiber_length: lf,
            tendon_length: lt,
            normalized_fiber_length: ln,
            pennation_angle: phi,
            cos_pennation: cos,
            fiber_velocity: v,
            normalized_fiber_velocity: vn,
            pennation_angular_velocity: dphi,
            tendon_force: fse * f0,
            fiber_force: total,
            active_fiber_force: active,
            passive_fiber_force: fpe * f0,
            fiber_active_power: -active * v,
            fiber_passive_power: -fpe * f0 * v,
            tendon_power: -fse * f0 * dtl,
            ..MuscleDynamics::default()
        }
    }

    /// Thelen with a rigid tendon (not in OpenSim 4.6, see the module docs).
    fn thelen_rigid(&self, length: f64, speed: f64, a: f64) -> Result<MuscleDynamics, MuscleError> {
        let MuscleModel::Thelen(t) = &self.model else {
            unreachable!()
        };
        let g = t.geometry;
        let pen = self.model.pennation();
        let s = self.model.rigid_tendon_fiber(length, speed);
        let fal = t.active_force_length(s.normalized_fiber_length)[0];
        let fpe = t.passive_force_length(s.normalized_fiber_length)[0];
        let unclamped = pen.fiber_length(length, g.tendon_slack_length);
        let clamped = unclamped <= pen.minimum_fiber_length && s.fiber_velocity <= 0.0;
        let (mut v, mut vn, mut fv) = (s.fiber_velocity, s.normalized_fiber_velocity, 1.0);
        if clamped {
            (v, vn) = (0.0, 0.0);
        } else {
            fv = t.force_velocity_inverse(a, fal, vn)?;
        }
        let f0 = g.max_isometric_force;
        let (active, total) = if clamped {
            (0.0, 0.0)
        } else {
            (a * fal * fv * f0, (a * fal * fv + fpe) * f0)
        };
        let dphi = pennation_angular_velocity(&self.model, s.pennation_angle, s.fiber_length, v);
        Ok(MuscleDynamics {
            fiber_length: s.fiber_length,
            tendon_length: s.tendon_length,
            normalized_fiber_length: s.normalized_fiber_length,
            pennation_angle: s.pennation_angle,
            cos_pennation: s.cos_pennation,
            fiber_velocity: v,
            normalized_fiber_velocity: vn,
            pennation_angular_velocity: dphi,
            tendon_force: total * s.cos_pennation,
            fiber_force: total,
            active_fiber_force: active,
            passive_fiber_force: fpe * f0,
            fiber_active_power: -active * v,
            fiber_passive_power: -fpe * f0 * v,
            tendon_power: 0.0,
            ..MuscleDynamics::default()
        })
    }

    /// Millard2012EquilibriumMuscle, rigid or elastic, damped or not.
    fn millard(
        &self,
        length: f64,
        speed: f64,
        a: f64,
        state: f64,
        rigid: bool,
    ) -> Result<MuscleDynamics, MuscleError> {
        let (MuscleModel::Millard(c), Some(adj)) = (&self.model, &self.millard) else {
            unreachable!()
        };
        let g = c.geometry;
        let pen = self.model.pennation();
        let lmin = MuscleModel::millard_minimum_fiber_length(c, &pen);
        let lts = g.tendon_slack_length;
        let lf = if rigid {
            pen.fiber_length(length, lts).max(lmin)
        } else {
            state.max(lmin)
        };
        let ln = lf / g.optimal_fiber_length;
        let phi = pen.pennation_angle(lf);
        let (sin, cos) = phi.sin_cos();
        let lt = length - lf * cos;
        let fal = adj.active_force_length.curve.eval(ln)[0];
        let fpe = c.fiber_force_length.curve.eval(ln)[0];
        let f0 = g.max_isometric_force;
        let beta = self.fiber_damping;
        let fse = (!rigid).then(|| c.tendon_force_length.curve.eval(lt / lts)[0]);
        let vmax = g.max_speed();
        let (mut v, mut vn, mut fv) = match fse {
            None if lt < lts - SIGNIFICANT_REAL => (0.0, 0.0, 1.0),
            None => {
                let v = pen.fiber_velocity(cos, speed, 0.0);
                (v, v / vmax, adj.force_velocity.curve.eval(v / vmax)[0])
            }
            Some(fse) if beta == 0.0 => {
                let fv = (fse / cos - fpe) / (a * fal);
                let vn = adj.force_velocity_inverse.curve.eval(fv)[0];
                (vn * vmax, vn, fv)
            }
            Some(fse) => {
                let (vn, fv) = damped_fiber_velocity(adj, f0, a, fal, fpe, fse, beta, cos)?;
                (vn * vmax, vn, fv)
            }
        };
        let mut dphi = pennation_angular_velocity(&self.model, phi, lf, v);
        let mut dtl = if rigid {
            0.0
        } else {
            speed - v * cos + lf * sin * dphi
        };
        let clamped = (lf <= lmin && v <= 0.0) || lf < lmin;
        if clamped {
            (v, vn, dphi, dtl, fv) = (0.0, 0.0, 0.0, speed, 1.0);
        }
        // A clamped fibre carries no force at all (calcMuscleDynamicsInfo).
        let (mut active, mut elastic, mut damping, mut total) = (0.0, 0.0, 0.0, 0.0);
        if !clamped {
            active = f0 * a * fal * fv;
            elastic = f0 * fpe;
            damping = f0 * beta * vn;
            total = active + elastic + damping;
            // A rigid tendon cannot push: the damping saturates instead.
            if rigid && total < 0.0 {
                total = 0.0;
                damping = -active - elastic;
            }
        }
        let tendon_force = match fse {
            Some(fse) => fse * f0,
            None => total * cos,
        };
        Ok(MuscleDynamics {
            fiber_length: lf,
            tendon_length: lt,
            normalized_fiber_length: ln,
            pennation_angle: phi,
            cos_pennation: cos,
            fiber_velocity: v,
            normalized_fiber_velocity: vn,
            pennation_angular_velocity: dphi,
            tendon_force,
            fiber_force: total,
            active_fiber_force: active,
            passive_fiber_force: elastic + damping,
            fiber_active_power: -(active + damping) * v,
            fiber_passive_power: -elastic * v,
            tendon_power: -tendon_force * dtl,
            ..MuscleDynamics::default()
        })
    }

    /// The adjusted Millard curves (`None` for other classes).
    pub(crate) fn millard_active_force_length(&self) -> Option<&ActiveForceLengthCurve> {
        self.millard.as_ref().map(|m| &m.active_force_length)
    }
}

/// `calcPennationAngularVelocity`: -(v / l_f) tan(alpha), zero without pennation.
fn pennation_angular_velocity(model: &MuscleModel, phi: f64, lf: f64, v: f64) -> f64 {
    if model.geometry().pennation_angle_at_optimal > f64::EPSILON {
        -(v / lf) * phi.tan()
    } else {
        0.0
    }
}

/// Millard's `calcDampedNormFiberVelocity`: Newton on the damped
/// equilibrium for the normalized fibre velocity; returns (v~, f_V).
#[allow(clippy::too_many_arguments)]
fn damped_fiber_velocity(
    adj: &MillardAdjusted,
    f0: f64,
    a: f64,
    fal: f64,
    fpe: f64,
    fse: f64,
    beta: f64,
    cos: f64,
) -> Result<(f64, f64), MuscleError> {
    let tol = (1e-10 * f0).max(100.0 * SIGNIFICANT_REAL);
    let start = (fse / cos.max(0.01) - fpe) / (a.max(0.01) * fal.max(0.01));
    let mut vn = adj.force_velocity_inverse.curve.eval(start)[0].clamp(-1.0, 1.0);
    let mut fv = start;
    let mut err = f64::INFINITY;
    for _ in 0..20 {
        if err.abs() <= tol {
            break;
        }
        let [value, slope, _] = adj.force_velocity.curve.eval(vn);
        fv = value;
        let fiber = f0 * (a * fal * fv + fpe + beta * vn);
        err = fiber * cos - fse * f0;
        let derr = f0 * (a * fal * slope + beta) * cos;
        if err.abs() > tol && derr.abs() > SIGNIFICANT_REAL {
            vn -= err / derr;
        }
    }
    if err.abs() <= tol {
        Ok((vn, fv))
    } else {
        Err(MuscleError::NoConvergence {
            what: "Millard2012EquilibriumMuscle damped fibre velocity",
            value: fse,
        })
    }
}
