//! `Schutte1993Muscle_Deprecated`: its stored force curves and the
//! elastic-tendon isometric equilibrium that OpenSim uses for its fibre
//! length when an AnalyzeTool equilibrates muscles.
//!
//! Sources (opensim-core @ 0435b081): `OpenSim/Actuators/Schutte1993Muscle_Deprecated.cpp`
//! (`computeIsometricForce`, `calcTendonForce`, `calcNonzeroPassiveForce`)
//! and `OpenSim/Simulation/Model/ActivationFiberLengthMuscle_Deprecated.cpp`
//! (`computeInitialFiberEquilibrium` = `computeIsometricForce(s, a)`,
//! `calcPennation`). `AnalyzeTool::run` with
//! `solve_for_equilibrium_for_auxiliary_states` calls
//! `Model::equilibrateMuscles` every frame, so MuscleAnalysis reports this
//! equilibrium fibre length at the frame's activation, not the fibre
//! length state of the states file.
//!
//! What it assumes: the three curves are SimmSpline-like functions
//! (`SimmSpline`, `NaturalCubicSpline`), in either XML spelling; an absent
//! passive curve means OpenSim's default exponential.

use super::{MuscleError, MuscleGeometry};
use msk_formats::xml::{parse_f64_list, Element};
use msk_model::function::Function;
use msk_model::model::{Force, ForceKind};
use std::f64::consts::FRAC_PI_2;

/// `MAX_ITERATIONS` of `computeIsometricForce`.
const MAX_ITERATIONS: usize = 100;
/// `ERROR_LIMIT` of `computeIsometricForce` (N).
const ERROR_LIMIT: f64 = 0.01;
/// `ROUNDOFF_ERROR` of `SimmMacros.h`.
const ROUNDOFF_ERROR: f64 = 0.0000000000002;
/// Tendon constants of `computeIsometricForce`'s stiffness floor.
const TENDON_ELASTIC_MODULUS: f64 = 1200.0;
const TENDON_MAX_STRESS: f64 = 32.0;

/// A `Schutte1993Muscle_Deprecated`.
#[derive(Debug, Clone, PartialEq)]
pub struct SchutteMuscle {
    /// Shared properties.
    pub geometry: MuscleGeometry,
    /// Normalized tendon force against tendon strain.
    pub tendon_force_length: Function,
    /// Normalized active force against normalized fibre length.
    pub active_force_length: Function,
    /// Normalized passive force against normalized fibre length; `None`
    /// means the default `exp(8 (l - 1)) / exp(4)`.
    pub passive_force_length: Option<Function>,
}

/// Result of [`SchutteMuscle::isometric_equilibrium`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsometricState {
    /// Fibre length (m).
    pub fiber_length: f64,
    /// Tendon force (N) at the last iterate.
    pub tendon_force: f64,
}

/// The function held by property `prop` in `extra`: `<prop><Spline>` or
/// `<Spline name="prop">`.
fn curve(force: &Force, prop: &str) -> Result<Option<Function>, MuscleError> {
    let held = force.extra.iter().find_map(|e| {
        if e.tag == prop {
            e.children.first()
        } else if e.attr("name") == Some(prop) {
            Some(e)
        } else {
            None
        }
    });
    let Some(e) = held else {
        return Ok(None);
    };
    let numbers = |tag: &str| -> Result<Vec<f64>, MuscleError> {
        let bad = |message: String| MuscleError::Property {
            property: format!("{prop}/{}/{tag}", e.tag),
            line: e.line,
            message,
        };
        let text = e.child_text(tag).ok_or_else(|| bad("missing".into()))?;
        parse_f64_list(text).ok_or_else(|| bad(format!("expected numbers, got `{text}`")))
    };
    match e.tag.as_str() {
        "SimmSpline" | "NaturalCubicSpline" | "natCubicSpline" => {
            Function::simm_spline(numbers("x")?, numbers("y")?)
                .map(Some)
                .map_err(|err| MuscleError::Property {
                    property: prop.to_string(),
                    line: e.line,
                    message: err.to_string(),
                })
        }
        other => Err(MuscleError::Property {
            property: prop.to_string(),
            line: e.line,
            message: format!("expected a SimmSpline or NaturalCubicSpline, got <{other}>"),
        }),
    }
}

fn first_line(force: &Force) -> usize {
    force.extra.first().map_or(0, |e: &Element| e.line)
}

impl SchutteMuscle {
    /// The muscle of a `Schutte1993Muscle_Deprecated` force.
    pub fn from_force(force: &Force) -> Result<Self, MuscleError> {
        let ForceKind::Muscle(m) = &force.kind else {
            return Err(MuscleError::NotAMuscle {
                force: force.name.clone(),
                class: force.class.clone(),
            });
        };
        let named = |e: MuscleError| MuscleError::InMuscle {
            muscle: force.name.clone(),
            source: Box::new(e),
        };
        if force.class != "Schutte1993Muscle_Deprecated" && force.class != "Schutte1993Muscle" {
            return Err(MuscleError::UnsupportedClass {
                muscle: force.name.clone(),
                class: force.class.clone(),
            });
        }
        let required = |prop: &str| -> Result<Function, MuscleError> {
            curve(force, prop)?.ok_or_else(|| MuscleError::Property {
                property: prop.to_string(),
                line: first_line(force),
                message: "missing (the class has no default for it here)".into(),
            })
        };
        Ok(Self {
            geometry: MuscleGeometry::of(m),
            tendon_force_length: required("tendon_force_length_curve").map_err(named)?,
            active_force_length: required("active_force_length_curve").map_err(named)?,
            passive_force_length: curve(force, "passive_force_length_curve").map_err(named)?,
        })
    }

    /// `calcNonzeroPassiveForce` at zero fibre velocity.
    pub fn passive_force(&self, normalized_fiber_length: f64) -> f64 {
        match &self.passive_force_length {
            Some(f) => f.value(normalized_fiber_length),
            None => (8.0 * (normalized_fiber_length - 1.0)).exp() / 4f64.exp(),
        }
    }

    /// `ActivationFiberLengthMuscle_Deprecated::calcPennation`.
    pub fn pennation(&self, fiber_length: f64) -> f64 {
        if fiber_length < f64::EPSILON {
            return 0.0;
        }
        let g = &self.geometry;
        let value = g.optimal_fiber_length * g.pennation_angle_at_optimal.sin() / fiber_length;
        if value.is_nan() || value <= 0.0 {
            0.0
        } else if value >= 1.0 {
            FRAC_PI_2
        } else {
            value.asin()
        }
    }

    /// `computeIsometricForce(s, activation)` at musculotendon length
    /// `length`: OpenSim's secant/stiffness iteration to a force balance
    /// within 0.01 N (at most 100 iterations, then the last iterate, as
    /// OpenSim does without complaint).
    pub fn isometric_equilibrium(&self, length: f64, activation: f64) -> IsometricState {
        let g = &self.geometry;
        let (lopt, lts, f0) = (
            g.optimal_fiber_length,
            g.tendon_slack_length,
            g.max_isometric_force,
        );
        if lopt < ROUNDOFF_ERROR {
            return IsometricState {
                fiber_length: 0.0,
                tendon_force: 0.0,
            };
        }
        let muscle_width = lopt * g.pennation_angle_at_optimal.sin();
        let active = |l: f64| self.active_force_length.value(l / lopt);
        if lts < ROUNDOFF_ERROR {
            let cos_factor = (muscle_width / length).atan().cos();
            let fiber_length = length / cos_factor;
            let a = (active(fiber_length) * activation * f0).max(0.0);
            let p = self.passive_force(fiber_length / lopt) * f0;
            return IsometricState {
                fiber_length,
                tendon_force: (a + p) * cos_factor,
            };
        }
        if length < lts {
            return IsometricState {
                fiber_length: muscle_width,
                tendon_force: 0.0,
            };
        }
        let mut fiber_length = lopt;
        let mut cos_factor = self.pennation(fiber_length).cos();
        let mut tendon_length = length - fiber_length * cos_factor;
        if tendon_length < lts {
            tendon_length = lts;
            cos_factor = (muscle_width / (length - tendon_length)).atan().cos();
            fiber_length = (length - tendon_length) / cos_factor;
            if fiber_length < muscle_width {
                fiber_length = muscle_width;
            }
        }
        let dsign = |x: f64| if x >= 0.0 { 1 } else { -1 };
        let mut old_fiber_length = f64::NAN;
        let mut error_force = 0.0;
        let mut tendon_force = 0.0;
        for i in 0..MAX_ITERATIONS {
            let active_force = (active(fiber_length) * activation).max(0.0);
            let passive_force = self.passive_force(fiber_length / lopt).max(0.0);
            let fiber_force = (active_force + passive_force) * f0 * cos_factor;
            let tendon_strain = tendon_length / lts - 1.0;
            let tendon_curve = self.tendon_force_length.value(tendon_strain);
            tendon_force = if tendon_strain < 0.0 {
                0.0
            } else {
                tendon_curve * f0
            };
            let mut old_error_force = error_force;
            error_force = tendon_force - fiber_force;
            if error_force.abs() <= ERROR_LIMIT {
                break;
            }
            if i == 0 {
                old_error_force = error_force;
            }
            if dsign(error_force) != dsign(old_error_force) {
                let percent = error_force.abs() / (error_force.abs() + old_error_force.abs());
                let tmp = old_fiber_length;
                old_fiber_length = fiber_length;
                fiber_length += percent * (tmp - fiber_length);
            } else {
                // OpenSim evaluates the tendon curve here even at negative
                // strain (no clamp), and floors the stiffness.
                let min_tendon_stiffness =
                    (active_force + passive_force) * TENDON_ELASTIC_MODULUS * f0
                        / (TENDON_MAX_STRESS * lts);
                let tendon_stiffness = (tendon_curve * f0 / lts).max(min_tendon_stiffness);
                let fiber_stiffness =
                    f0 / lopt * (active(fiber_length) + self.passive_force(fiber_length / lopt));
                let mut length_change =
                    (error_force / (fiber_stiffness / cos_factor + tendon_stiffness)).abs();
                if (length_change / lopt).abs() > 0.5 {
                    length_change = 0.5 * lopt;
                }
                old_fiber_length = fiber_length;
                if error_force > 0.0 {
                    fiber_length += length_change;
                } else {
                    fiber_length -= length_change;
                }
            }
            cos_factor = self.pennation(fiber_length).cos();
            tendon_length = length - fiber_length * cos_factor;
            if tendon_length < lts {
                tendon_length = lts;
                cos_factor = (muscle_width / (length - tendon_length)).atan().cos();
                fiber_length = (length - tendon_length) / cos_factor;
            }
        }
        IsometricState {
            fiber_length,
            tendon_force,
        }
    }
}
