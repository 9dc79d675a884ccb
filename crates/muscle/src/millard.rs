//! Millard2012EquilibriumMuscle's four curve objects, built with OpenSim's
//! `SmoothSegmentedFunctionFactory` recipes
//! (`OpenSim/Common/SmoothSegmentedFunctionFactory.cpp`) from the properties
//! and defaults of `OpenSim/Actuators/ActiveForceLengthCurve.cpp`,
//! `ForceVelocityCurve.cpp`, `ForceVelocityInverseCurve.cpp`,
//! `FiberForceLengthCurve.cpp` and `TendonForceLengthCurve.cpp`.

use super::bezier::{corner_control_points, Ctrl, SmoothSegmentedFunction};
use super::MuscleError;
use msk_formats::xml::Element;

/// `SmoothSegmentedFunctionFactory::scaleCurviness`.
fn scale_curviness(c: f64) -> f64 {
    0.1 + 0.8 * c
}

fn corner(
    what: &'static str,
    p0: (f64, f64, f64),
    p1: (f64, f64, f64),
    c: f64,
) -> Result<(Ctrl, Ctrl), MuscleError> {
    corner_control_points(p0.0, p0.1, p0.2, p1.0, p1.1, p1.2, c).ok_or(MuscleError::Curve {
        curve: what,
        message: format!(
            "the tangents at ({}, {}) slope {} and ({}, {}) slope {} do not form a corner",
            p0.0, p0.1, p0.2, p1.0, p1.1, p1.2
        ),
    })
}

/// Reads the numeric child `tag` of a curve element, `None` when absent or
/// empty (OpenSim's optional properties).
fn optional(el: Option<&Element>, tag: &str) -> Result<Option<f64>, MuscleError> {
    let Some(c) = el.and_then(|e| e.child(tag)) else {
        return Ok(None);
    };
    if c.text.trim().is_empty() {
        return Ok(None);
    }
    msk_formats::xml::parse_f64(&c.text)
        .map(Some)
        .ok_or_else(|| MuscleError::Property {
            property: tag.to_string(),
            line: c.line,
            message: format!("expected a number, found {:?}", c.text),
        })
}

fn or_default(el: Option<&Element>, tag: &str, default: f64) -> Result<f64, MuscleError> {
    Ok(optional(el, tag)?.unwrap_or(default))
}

/// The three optional properties of the fibre and tendon curves must be all
/// set or all absent (`ensureCurveUpToDate` of both classes).
fn all_or_none<const N: usize>(
    el: Option<&Element>,
    curve: &'static str,
    tags: [&str; N],
) -> Result<Option<[f64; N]>, MuscleError> {
    let vals: Vec<Option<f64>> = tags
        .iter()
        .map(|t| optional(el, t))
        .collect::<Result<_, _>>()?;
    if vals.iter().all(Option::is_some) {
        Ok(Some(std::array::from_fn(|i| vals[i].unwrap_or(f64::NAN))))
    } else if vals.iter().all(Option::is_none) {
        Ok(None)
    } else {
        Err(MuscleError::Curve {
            curve,
            message: format!("optional properties {tags:?} must be all set or all empty"),
        })
    }
}

/// `ActiveForceLengthCurve`: f_L(l~).
#[derive(Debug, Clone, PartialEq)]
pub struct ActiveForceLengthCurve {
    /// `min_norm_active_fiber_length` (default 0.47 - 0.0259).
    pub min_norm_active_fiber_length: f64,
    /// `transition_norm_fiber_length` (default 0.73).
    pub transition_norm_fiber_length: f64,
    /// `max_norm_active_fiber_length` (default 1.8123).
    pub max_norm_active_fiber_length: f64,
    /// `shallow_ascending_slope` (default 0.8616).
    pub shallow_ascending_slope: f64,
    /// `minimum_value` (default 0.1).
    pub minimum_value: f64,
    /// The built curve.
    pub curve: SmoothSegmentedFunction,
}

impl ActiveForceLengthCurve {
    /// From a `<ActiveForceLengthCurve>` element (defaults when absent).
    pub fn from_element(el: Option<&Element>) -> Result<Self, MuscleError> {
        Self::new(
            or_default(el, "min_norm_active_fiber_length", 0.47 - 0.0259)?,
            or_default(el, "transition_norm_fiber_length", 0.73)?,
            or_default(el, "max_norm_active_fiber_length", 1.8123)?,
            or_default(el, "shallow_ascending_slope", 0.8616)?,
            or_default(el, "minimum_value", 0.1)?,
        )
    }

    /// `createFiberActiveForceLengthCurve(x0, x1, 1, x3, ylow, dydx, 1)`.
    pub fn new(x0: f64, x1: f64, x3: f64, dydx: f64, ylow: f64) -> Result<Self, MuscleError> {
        const NAME: &str = "ActiveForceLengthCurve";
        let x2 = 1.0;
        let root_eps = f64::EPSILON.sqrt();
        let bad = |m: &str| MuscleError::Curve {
            curve: NAME,
            message: m.to_string(),
        };
        if !(x0 >= 0.0 && x1 > x0 + root_eps && x2 > x1 + root_eps && x3 > x2 + root_eps) {
            return Err(bad("need 0 <= x0 < x1 < 1 < x3"));
        }
        if !(0.0..1.0).contains(&ylow) {
            return Err(bad("minimum_value must be in [0, 1)"));
        }
        if !(dydx >= 0.0 && dydx < (1.0 - ylow) / (x2 - x1)) {
            return Err(bad(
                "shallow_ascending_slope must be in [0, (1-ylow)/(1-x1))",
            ));
        }
        let c = scale_curviness(1.0);
        let x_delta = 0.05 * x2;
        let xs = x2 - x_delta;
        let (y0, dydx0) = (0.0, 0.0);
        let y1 = 1.0 - dydx * (xs - x1);
        let dydx01 = 1.25 * (y1 - y0) / (x1 - x0);
        let x01 = x0 + 0.5 * (x1 - x0);
        let y01 = y0 + 0.5 * (y1 - y0);
        let x1s = x1 + 0.5 * (xs - x1);
        let y1s = y1 + 0.5 * (1.0 - y1);
        let dydx1s = dydx;
        let (y2, dydx2, y3, dydx3) = (1.0, 0.0, 0.0, 0.0);
        let x23 = (x2 + x_delta) + 0.5 * (x3 - (x2 + x_delta));
        let y23 = y2 + 0.5 * (y3 - y2);
        let dydx23 = (y3 - y2) / ((x3 - x_delta) - (x2 + x_delta));
        // OpenSim passes ylow (not y0) as the start and end values.
        let ctrl = [
            corner(NAME, (x0, ylow, dydx0), (x01, y01, dydx01), c)?,
            corner(NAME, (x01, y01, dydx01), (x1s, y1s, dydx1s), c)?,
            corner(NAME, (x1s, y1s, dydx1s), (x2, y2, dydx2), c)?,
            corner(NAME, (x2, y2, dydx2), (x23, y23, dydx23), c)?,
            corner(NAME, (x23, y23, dydx23), (x3, ylow, dydx3), c)?,
        ];
        Ok(Self {
            min_norm_active_fiber_length: x0,
            transition_norm_fiber_length: x1,
            max_norm_active_fiber_length: x3,
            shallow_ascending_slope: dydx,
            minimum_value: ylow,
            curve: SmoothSegmentedFunction::new(&ctrl, [x0, x3], [ylow, ylow], [0.0, 0.0]),
        })
    }
}

/// Parameters shared by `ForceVelocityCurve` and `ForceVelocityInverseCurve`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceVelocityShape {
    /// `concentric_slope_at_vmax`.
    pub concentric_slope_at_vmax: f64,
    /// `concentric_slope_near_vmax`.
    pub concentric_slope_near_vmax: f64,
    /// `isometric_slope`.
    pub isometric_slope: f64,
    /// `eccentric_slope_at_vmax`.
    pub eccentric_slope_at_vmax: f64,
    /// `eccentric_slope_near_vmax`.
    pub eccentric_slope_near_vmax: f64,
    /// `max_eccentric_velocity_force_multiplier`.
    pub max_eccentric_velocity_force_multiplier: f64,
    /// `concentric_curviness`.
    pub concentric_curviness: f64,
    /// `eccentric_curviness`.
    pub eccentric_curviness: f64,
}

impl ForceVelocityShape {
    fn from_element(el: Option<&Element>, slope_at_vmax_default: f64) -> Result<Self, MuscleError> {
        Ok(Self {
            concentric_slope_at_vmax: or_default(
                el,
                "concentric_slope_at_vmax",
                slope_at_vmax_default,
            )?,
            concentric_slope_near_vmax: or_default(el, "concentric_slope_near_vmax", 0.25)?,
            isometric_slope: or_default(el, "isometric_slope", 5.0)?,
            eccentric_slope_at_vmax: or_default(
                el,
                "eccentric_slope_at_vmax",
                slope_at_vmax_default,
            )?,
            eccentric_slope_near_vmax: or_default(el, "eccentric_slope_near_vmax", 0.15)?,
            max_eccentric_velocity_force_multiplier: or_default(
                el,
                "max_eccentric_velocity_force_multiplier",
                1.4,
            )?,
            concentric_curviness: or_default(el, "concentric_curviness", 0.6)?,
            eccentric_curviness: or_default(el, "eccentric_curviness", 0.9)?,
        })
    }

    /// The four corners of `createFiberForceVelocityCurve` (shared with the
    /// inverse curve, which swaps x and y).
    fn control_points(&self, name: &'static str) -> Result<[(Ctrl, Ctrl); 4], MuscleError> {
        let s = self;
        let fmax_e = s.max_eccentric_velocity_force_multiplier;
        if fmax_e.is_nan() || fmax_e <= 1.0 {
            return Err(MuscleError::Curve {
                curve: name,
                message: "max_eccentric_velocity_force_multiplier must exceed 1".into(),
            });
        }
        let cc = scale_curviness(s.concentric_curviness);
        let ce = scale_curviness(s.eccentric_curviness);
        let (xc, yc) = (-1.0, 0.0);
        let xnc = -0.9;
        let ync = yc
            + 0.5 * s.concentric_slope_near_vmax * (xnc - xc)
            + 0.5 * s.concentric_slope_at_vmax * (xnc - xc);
        let (xi, yi) = (0.0, 1.0);
        let (xe, ye) = (1.0, fmax_e);
        let xne = 0.9;
        let yne = ye
            + 0.5 * s.eccentric_slope_near_vmax * (xne - xe)
            + 0.5 * s.eccentric_slope_at_vmax * (xne - xe);
        Ok([
            corner(
                name,
                (xc, yc, s.concentric_slope_at_vmax),
                (xnc, ync, s.concentric_slope_near_vmax),
                cc,
            )?,
            corner(
                name,
                (xnc, ync, s.concentric_slope_near_vmax),
                (xi, yi, s.isometric_slope),
                cc,
            )?,
            corner(
                name,
                (xi, yi, s.isometric_slope),
                (xne, yne, s.eccentric_slope_near_vmax),
                ce,
            )?,
            corner(
                name,
                (xne, yne, s.eccentric_slope_near_vmax),
                (xe, ye, s.eccentric_slope_at_vmax),
                ce,
            )?,
        ])
    }
}

/// `ForceVelocityCurve`: f_V(v~), v~ in units of v_max (lengthening > 0).
#[derive(Debug, Clone, PartialEq)]
pub struct ForceVelocityCurve {
    /// Its parameters.
    pub shape: ForceVelocityShape,
    /// The built curve.
    pub curve: SmoothSegmentedFunction,
}

impl ForceVelocityCurve {
    /// From a `<ForceVelocityCurve>` element (defaults when absent).
    pub fn from_element(el: Option<&Element>) -> Result<Self, MuscleError> {
        Self::new(ForceVelocityShape::from_element(el, 0.0)?)
    }

    /// `createFiberForceVelocityCurve`.
    pub fn new(shape: ForceVelocityShape) -> Result<Self, MuscleError> {
        let ctrl = shape.control_points("ForceVelocityCurve")?;
        let curve = SmoothSegmentedFunction::new(
            &ctrl,
            [-1.0, 1.0],
            [0.0, shape.max_eccentric_velocity_force_multiplier],
            [
                shape.concentric_slope_at_vmax,
                shape.eccentric_slope_at_vmax,
            ],
        );
        Ok(Self { shape, curve })
    }
}

/// `ForceVelocityInverseCurve`: v~(f_V). Its default end slopes are 0.1, not
/// 0, so that the inverse is finite.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceVelocityInverseCurve {
    /// Its parameters.
    pub shape: ForceVelocityShape,
    /// The built curve.
    pub curve: SmoothSegmentedFunction,
}

impl ForceVelocityInverseCurve {
    /// From a `<ForceVelocityInverseCurve>` element (defaults when absent).
    pub fn from_element(el: Option<&Element>) -> Result<Self, MuscleError> {
        Self::new(ForceVelocityShape::from_element(el, 0.1)?)
    }

    /// `createFiberForceVelocityInverseCurve`.
    pub fn new(shape: ForceVelocityShape) -> Result<Self, MuscleError> {
        const NAME: &str = "ForceVelocityInverseCurve";
        if !(shape.concentric_slope_at_vmax > 0.0 && shape.eccentric_slope_at_vmax > 0.0) {
            return Err(MuscleError::Curve {
                curve: NAME,
                message: "the slopes at vmax must be positive to be inverted".into(),
            });
        }
        let ctrl = shape.control_points(NAME)?;
        let curve = SmoothSegmentedFunction::swapped(
            &ctrl,
            [-1.0, 1.0],
            [0.0, shape.max_eccentric_velocity_force_multiplier],
            [
                shape.concentric_slope_at_vmax,
                shape.eccentric_slope_at_vmax,
            ],
        );
        Ok(Self { shape, curve })
    }
}

/// `FiberForceLengthCurve`: passive f_PE(l~).
#[derive(Debug, Clone, PartialEq)]
pub struct FiberForceLengthCurve {
    /// `strain_at_zero_force` (default 0).
    pub strain_at_zero_force: f64,
    /// `strain_at_one_norm_force` (default 0.7).
    pub strain_at_one_norm_force: f64,
    /// `stiffness_at_low_force` in use (default 0.2).
    pub stiffness_at_low_force: f64,
    /// `stiffness_at_one_norm_force` in use (default 2/(e1-e0)).
    pub stiffness_at_one_norm_force: f64,
    /// `curviness` in use (default 0.75).
    pub curviness: f64,
    /// The built curve.
    pub curve: SmoothSegmentedFunction,
}

impl FiberForceLengthCurve {
    /// From a `<FiberForceLengthCurve>` element (defaults when absent).
    pub fn from_element(el: Option<&Element>) -> Result<Self, MuscleError> {
        let e0 = or_default(el, "strain_at_zero_force", 0.0)?;
        let e1 = or_default(el, "strain_at_one_norm_force", 0.7)?;
        let opt = all_or_none(
            el,
            "FiberForceLengthCurve",
            [
                "stiffness_at_low_force",
                "stiffness_at_one_norm_force",
                "curviness",
            ],
        )?;
        let [k_low, k_iso, c] = opt.unwrap_or([0.2, 2.0 / (e1 - e0), 0.75]);
        Self::new(e0, e1, k_low, k_iso, c)
    }

    /// `createFiberForceLengthCurve(eZero, eIso, kLow, kIso, curviness)`.
    pub fn new(
        e_zero: f64,
        e_iso: f64,
        k_low: f64,
        k_iso: f64,
        curviness: f64,
    ) -> Result<Self, MuscleError> {
        const NAME: &str = "FiberForceLengthCurve";
        if !(e_iso > e_zero
            && k_iso > 1.0 / (e_iso - e_zero)
            && k_low > 0.0
            && k_low < 1.0 / (e_iso - e_zero))
        {
            return Err(MuscleError::Curve {
                curve: NAME,
                message: format!(
                    "need eIso > eZero, kLow < 1/(eIso-eZero) < kIso (eZero {e_zero}, eIso {e_iso}, kLow {k_low}, kIso {k_iso})"
                ),
            });
        }
        let c = scale_curviness(curviness);
        let x_zero = 1.0 + e_zero;
        let x_iso = 1.0 + e_iso;
        let delta_x = (0.1 * (1.0 / k_iso)).min(0.1 * (x_iso - x_zero));
        let x_low = x_zero + delta_x;
        let x_foot = x_zero + 0.5 * (x_low - x_zero);
        let y_low = k_low * (x_low - x_foot);
        let ctrl = [
            corner(NAME, (x_zero, 0.0, 0.0), (x_low, y_low, k_low), c)?,
            corner(NAME, (x_low, y_low, k_low), (x_iso, 1.0, k_iso), c)?,
        ];
        Ok(Self {
            strain_at_zero_force: e_zero,
            strain_at_one_norm_force: e_iso,
            stiffness_at_low_force: k_low,
            stiffness_at_one_norm_force: k_iso,
            curviness,
            curve: SmoothSegmentedFunction::new(&ctrl, [x_zero, x_iso], [0.0, 1.0], [0.0, k_iso]),
        })
    }
}

/// `TendonForceLengthCurve`: f_T(l~_T), l~_T = 1 + strain.
#[derive(Debug, Clone, PartialEq)]
pub struct TendonForceLengthCurve {
    /// `strain_at_one_norm_force` (default 0.049).
    pub strain_at_one_norm_force: f64,
    /// `stiffness_at_one_norm_force` in use (default 1.375/e0).
    pub stiffness_at_one_norm_force: f64,
    /// `norm_force_at_toe_end` in use (default 2/3).
    pub norm_force_at_toe_end: f64,
    /// `curviness` in use (default 0.5).
    pub curviness: f64,
    /// The built curve (argument: normalized tendon length).
    pub curve: SmoothSegmentedFunction,
}

impl TendonForceLengthCurve {
    /// From a `<TendonForceLengthCurve>` element (defaults when absent).
    pub fn from_element(el: Option<&Element>) -> Result<Self, MuscleError> {
        let e0 = or_default(el, "strain_at_one_norm_force", 0.049)?;
        let opt = all_or_none(
            el,
            "TendonForceLengthCurve",
            [
                "stiffness_at_one_norm_force",
                "norm_force_at_toe_end",
                "curviness",
            ],
        )?;
        let [k_iso, f_toe, c] = opt.unwrap_or([1.375 / e0, 2.0 / 3.0, 0.5]);
        Self::new(e0, k_iso, f_toe, c)
    }

    /// `createTendonForceLengthCurve(eIso, kIso, fToe, curviness)`.
    pub fn new(e_iso: f64, k_iso: f64, f_toe: f64, curviness: f64) -> Result<Self, MuscleError> {
        const NAME: &str = "TendonForceLengthCurve";
        if !(e_iso > 0.0
            && f_toe > 0.0
            && f_toe < 1.0
            && k_iso > 1.0 / e_iso
            && (0.0..=1.0).contains(&curviness))
        {
            return Err(MuscleError::Curve {
                curve: NAME,
                message: format!("need eIso > 0, 0 < fToe < 1, kIso > 1/eIso (eIso {e_iso}, kIso {k_iso}, fToe {f_toe})"),
            });
        }
        let c = scale_curviness(curviness);
        let x_iso = 1.0 + e_iso;
        let y_toe = f_toe;
        let x_toe = (y_toe - 1.0) / k_iso + x_iso;
        let x_foot = 1.0 + (x_toe - 1.0) / 10.0;
        let y_foot = 0.0;
        let y_toe_mid = y_toe * 0.5;
        let x_toe_mid = (y_toe_mid - 1.0) / k_iso + x_iso;
        let dydx_toe_mid = (y_toe_mid - y_foot) / (x_toe_mid - x_foot);
        let x_toe_ctrl = x_foot + 0.5 * (x_toe_mid - x_foot);
        let y_toe_ctrl = y_foot + dydx_toe_mid * (x_toe_ctrl - x_foot);
        let ctrl = [
            corner(
                NAME,
                (1.0, 0.0, 0.0),
                (x_toe_ctrl, y_toe_ctrl, dydx_toe_mid),
                c,
            )?,
            corner(
                NAME,
                (x_toe_ctrl, y_toe_ctrl, dydx_toe_mid),
                (x_toe, y_toe, k_iso),
                c,
            )?,
        ];
        Ok(Self {
            strain_at_one_norm_force: e_iso,
            stiffness_at_one_norm_force: k_iso,
            norm_force_at_toe_end: f_toe,
            curviness,
            curve: SmoothSegmentedFunction::new(&ctrl, [1.0, x_toe], [0.0, y_toe], [0.0, k_iso]),
        })
    }
}

/// The curves of one Millard2012EquilibriumMuscle, and its own parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct MillardCurves {
    /// Shared muscle properties.
    pub geometry: super::MuscleGeometry,
    /// `maximum_pennation_angle` (default acos(0.1)).
    pub maximum_pennation_angle: f64,
    /// Active force-length.
    pub active_force_length: ActiveForceLengthCurve,
    /// Force-velocity.
    pub force_velocity: ForceVelocityCurve,
    /// Passive fibre force-length.
    pub fiber_force_length: FiberForceLengthCurve,
    /// Tendon force-length.
    pub tendon_force_length: TendonForceLengthCurve,
}
