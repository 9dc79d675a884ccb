//! Acceptance 5: muscle curves at the sample points OpenSim's own tests and
//! sources publish, with OpenSim's tolerance there (`sqrt(SimTK::Eps)`).
//!
//! Millard2012EquilibriumMuscle's default curves against
//! opensim-core @ 0435b081 `OpenSim/Actuators/Test/testSerializableMuscleCurves.cpp`
//! (the "default property values" and "Services for connectivity"
//! sections of each curve; line numbers at each check). Thelen2003Muscle's
//! tendon curve against the paper's constants quoted in
//! `OpenSim/Actuators/Thelen2003Muscle.cpp` l.1278-1282, and its smoothness
//! where OpenSim's is smooth (C1 at the toe and at the force-velocity
//! extrapolation threshold, by one-sided differences). DeGrooteFregly2016's
//! published values are in muscle_curves_degroote.rs; the Bezier curves'
//! C2 continuity at segment joins in muscle_curves_bezier.rs.

use msk_muscle::millard::{
    ActiveForceLengthCurve, FiberForceLengthCurve, ForceVelocityCurve, ForceVelocityInverseCurve,
    TendonForceLengthCurve,
};
use msk_muscle::{MuscleGeometry, ThelenParams};

/// `sqrt(SimTK::Eps)`, the tolerance of testSerializableMuscleCurves.cpp.
const TOL: f64 = 1.4901161193847656e-8;

fn eq(what: &str, got: f64, expected: f64) {
    assert!(
        (got - expected).abs() <= TOL,
        "{what}: {got} (OpenSim's test expects {expected})"
    );
}

#[test]
fn millard_active_force_length_defaults() {
    let c = ActiveForceLengthCurve::from_element(None).expect("default curve");
    // l.122-127: the default properties.
    assert_eq!(c.min_norm_active_fiber_length, 0.47 - 0.0259);
    assert_eq!(c.transition_norm_fiber_length, 0.73);
    assert_eq!(c.max_norm_active_fiber_length, 1.8123);
    assert_eq!(c.shallow_ascending_slope, 0.8616);
    assert_eq!(c.minimum_value, 0.1);
    let [y, dy, _] = c.curve.eval(1.0);
    eq("fal(1) (l.149-150)", y, 1.0);
    eq("fal'(1) (l.152-153)", dy, 0.0);
    // l.156-158: the domain is [min, max] active fibre length.
    assert_eq!(c.curve.domain(), [0.47 - 0.0259, 1.8123]);
}

#[test]
fn millard_force_velocity_defaults() {
    let c = ForceVelocityCurve::from_element(None).expect("default curve");
    let [y, dy, d2y] = c.curve.eval(0.0);
    eq("fv(0) (l.292-293)", y, 1.0);
    eq("fv'(0) (l.295-296)", dy, 5.0);
    eq("fv''(0) (l.297-298)", d2y, 0.0);
    // l.301-303.
    assert_eq!(c.curve.domain(), [-1.0, 1.0]);
}

#[test]
fn millard_force_velocity_inverse_defaults() {
    let c = ForceVelocityInverseCurve::from_element(None).expect("default curve");
    let [y, dy, d2y] = c.curve.eval(1.0);
    eq("fvinv(1) (l.432-433)", y, 0.0);
    eq("fvinv'(1) (l.435-436)", dy, 1.0 / 5.0);
    eq("fvinv''(1) (l.437-438)", d2y, 0.0);
    // l.441-443: the domain is [0, max eccentric multiplier 1.4].
    assert_eq!(c.curve.domain(), [0.0, 1.4]);
}

#[test]
fn millard_tendon_force_length_defaults() {
    let c = TendonForceLengthCurve::from_element(None).expect("default curve");
    // l.541-555: the properties in use.
    let e0 = 0.049;
    eq("strain at one norm force", c.strain_at_one_norm_force, e0);
    eq(
        "stiffness in use",
        c.stiffness_at_one_norm_force,
        1.375 / e0,
    );
    eq("norm force at toe end", c.norm_force_at_toe_end, 2.0 / 3.0);
    eq("curviness in use", c.curviness, 0.5);
    // l.566-585.
    let (l0, l1) = (1.0, 1.0 + e0);
    let [y0, dy0, d2y0] = c.curve.eval(l0);
    let [y1, dy1, d2y1] = c.curve.eval(l1);
    eq("fse(1) (l.572-573)", y0, 0.0);
    eq("fse(1 + e0) (l.574-575)", y1, 1.0);
    eq("fse'(1) (l.577-578)", dy0, 0.0);
    eq("fse'(1 + e0) (l.579-580)", dy1, 1.375 / e0);
    eq("fse''(1) (l.582-583)", d2y0, 0.0);
    eq("fse''(1 + e0) (l.584-585)", d2y1, 0.0);
    // l.596-603: the curve's domain ends at the toe end (2/3 force).
    let [a, b] = c.curve.domain();
    eq("fse at domain start (l.602)", c.curve.eval(a)[0], 0.0);
    eq("fse at domain end (l.603)", c.curve.eval(b)[0], 2.0 / 3.0);
}

#[test]
fn millard_fiber_force_length_defaults() {
    let c = FiberForceLengthCurve::from_element(None).expect("default curve");
    // l.698-711 (OpenSim checks these to 1e-6).
    let e1 = 0.7;
    assert!((c.strain_at_one_norm_force - e1).abs() < 1e-6);
    assert!((c.stiffness_at_one_norm_force - 2.0 / (0.7 - 0.0)).abs() < 1e-6);
    assert!((c.curviness - 0.75).abs() < 1e-6);
    // l.720-740.
    let (l0, l1) = (1.0, 1.0 + e1);
    let [y0, dy0, d2y0] = c.curve.eval(l0);
    let [y1, dy1, d2y1] = c.curve.eval(l1);
    eq("fpe(1) (l.726-727)", y0, 0.0);
    eq("fpe(1 + e1) (l.728-729)", y1, 1.0);
    eq("fpe'(1) (l.731-732)", dy0, 0.0);
    eq("fpe'(1 + e1) (l.733-734)", dy1, 2.0 / 0.7);
    eq("fpe''(1) (l.737-738)", d2y0, 0.0);
    eq("fpe''(1 + e1) (l.739-740)", d2y1, 0.0);
    // l.751-753.
    assert_eq!(c.curve.domain(), [l0, l1]);
}

fn thelen() -> ThelenParams {
    // Thelen2003Muscle::constructProperties (l.177-190) with a 0.1 m fibre.
    ThelenParams {
        geometry: MuscleGeometry {
            max_isometric_force: 1000.0,
            optimal_fiber_length: 0.1,
            tendon_slack_length: 0.2,
            pennation_angle_at_optimal: 0.0,
            max_contraction_velocity: 10.0,
        },
        fmax_tendon_strain: 0.04,
        fmax_muscle_strain: 0.6,
        kshape_active: 0.45,
        kshape_passive: 5.0,
        af: 0.25,
        flen: 1.4,
        fv_linear_extrap_threshold: 0.95,
        maximum_pennation_angle: 0.1_f64.acos(),
        minimum_activation: 0.01,
    }
}

/// Thelen (2003) reports e_toe = 0.609 e0 and k_lin = 1.712 / e0 (rounded,
/// Thelen2003Muscle.cpp l.1278-1282 gives the exact forms); F_toe = 0.33
/// (l.1285).
#[test]
fn thelen_tendon_matches_the_paper_constants() {
    let t = thelen();
    let e0 = t.fmax_tendon_strain;
    // The linear region's slope is k_lin.
    let k_lin = t.tendon_force_length(0.9 * e0)[1];
    assert!(
        (k_lin * e0 - 1.712).abs() < 5e-4,
        "k_lin e0 = {}",
        k_lin * e0
    );
    // The toe ends where the linear part, extended back, reaches F_toe.
    let e_toe = 0.9 * e0 - (t.tendon_force_length(0.9 * e0)[0] - 0.33) / k_lin;
    assert!(
        (e_toe / e0 - 0.609).abs() < 5e-4,
        "e_toe / e0 = {}",
        e_toe / e0
    );
    // C1 at the toe: one-sided differences on both sides meet the slope.
    let h = 1e-7;
    let left = (t.tendon_force_length(e_toe)[0] - t.tendon_force_length(e_toe - h)[0]) / h;
    let right = (t.tendon_force_length(e_toe + h)[0] - t.tendon_force_length(e_toe)[0]) / h;
    assert!((left - right).abs() < 1e-5 * k_lin, "{left} vs {right}");
    eq("fse(e_toe)", t.tendon_force_length(e_toe)[0], 0.33);
}

/// calcdlceN (Thelen2003Muscle.cpp) extrapolates linearly beyond
/// 0.95 F_len, tangent to the curve: the velocity is C1 there. At the
/// isometric point (f_V = 1) the concentric and eccentric branches meet
/// with equal value (0), their slopes differing as in OpenSim.
#[test]
fn thelen_force_velocity_smooth_where_opensim_is() {
    let t = thelen();
    let (a, fal) = (0.8, 0.9);
    let v = |fm: f64| t.fiber_velocity_from_force(a, fal, fm);
    let fm0 = 0.95 * t.flen * a * fal;
    let h = 1e-7;
    let left = (v(fm0) - v(fm0 - h)) / h;
    let right = (v(fm0 + h) - v(fm0)) / h;
    assert!(
        (left - right).abs() < 1e-5 * right.abs(),
        "{left} vs {right}"
    );
    let slope = t.fiber_velocity_from_force_derivative(a, fal, fm0 + 0.1);
    assert!(
        (slope - right).abs() < 1e-5 * right.abs(),
        "{slope} vs {right}"
    );
    let iso = a * fal;
    assert!(v(iso).abs() < 1e-15);
    assert!((v(iso - h) - v(iso + h)).abs() < 1e-5);
}
