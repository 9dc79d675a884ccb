//! Millard2012EquilibriumMuscle's quintic Bézier curves: the properties
//! OpenSim's OpenSim/Common/Test/testSmoothSegmentedFunctionFactory.cpp
//! checks (C2 continuity at segment joins, derivatives against finite
//! differences, monotonicity, the curve passing through the points and
//! slopes the factory specifies), with OpenSim's default parameters
//! (ActiveForceLengthCurve.cpp l.83-90, ForceVelocityCurve.cpp l.103-112,
//! FiberForceLengthCurve.cpp, TendonForceLengthCurve.cpp constructors).

use msk_muscle::bezier::{bezier_dydx, SmoothSegmentedFunction};
use msk_muscle::millard::{
    ActiveForceLengthCurve, FiberForceLengthCurve, ForceVelocityCurve, ForceVelocityInverseCurve,
    ForceVelocityShape, TendonForceLengthCurve,
};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

fn defaults() -> Vec<(&'static str, SmoothSegmentedFunction)> {
    vec![
        (
            "fal",
            ActiveForceLengthCurve::from_element(None).unwrap().curve,
        ),
        ("fv", ForceVelocityCurve::from_element(None).unwrap().curve),
        (
            "fvinv",
            ForceVelocityInverseCurve::from_element(None).unwrap().curve,
        ),
        (
            "fpe",
            FiberForceLengthCurve::from_element(None).unwrap().curve,
        ),
        (
            "fse",
            TendonForceLengthCurve::from_element(None).unwrap().curve,
        ),
    ]
}

/// Value and slope at a point, with the slope the factory specified.
fn passes(curve: &SmoothSegmentedFunction, x: f64, y: f64, dydx: f64) {
    let [v, d, _] = curve.eval(x);
    assert!(close(v, y, 1e-12), "f({x}) = {v}, expected {y}");
    assert!(close(d, dydx, 1e-9), "f'({x}) = {d}, expected {dydx}");
}

#[test]
fn c2_across_segment_joins() {
    for (name, curve) in defaults() {
        let segs: Vec<_> = curve.control_points().collect();
        for w in segs.windows(2) {
            let left = bezier_dydx(1.0, w[0].0, w[0].1);
            let right = bezier_dydx(0.0, w[1].0, w[1].1);
            for k in 0..3 {
                assert!(
                    close(left[k], right[k], 1e-10),
                    "{name}: derivative {k} jumps at x = {}: {} vs {}",
                    w[0].0[5],
                    left[k],
                    right[k]
                );
            }
            // Evaluating through x (Newton for u) from both sides agrees too.
            let (x, d) = (w[0].0[5], 1e-9);
            let (a, b) = (curve.eval(x - d), curve.eval(x + d));
            assert!(
                (b[0] - a[0] - 2.0 * d * a[1]).abs() < 1e-13,
                "{name} at {x}"
            );
            assert!(close(a[1], b[1], 1e-6), "{name} at {x}");
        }
        // C2 into the linear extrapolation: second derivative is 0 at the ends.
        let [x0, x1] = curve.domain();
        assert!(
            curve.eval(x0)[2].abs() < 1e-8 && curve.eval(x1)[2].abs() < 1e-8,
            "{name}"
        );
        assert!(
            close(curve.eval(x0 - 1e-9)[1], curve.eval(x0 + 1e-9)[1], 1e-6),
            "{name}"
        );
        assert!(
            close(curve.eval(x1 - 1e-9)[1], curve.eval(x1 + 1e-9)[1], 1e-6),
            "{name}"
        );
    }
}

#[test]
fn derivatives_match_finite_differences() {
    for (name, curve) in defaults() {
        let [x0, x1] = curve.domain();
        // The tendon's domain is 0.037 wide: scale the step with it.
        let h = 2e-7 * (x1 - x0);
        let mut worst = [0.0_f64; 2];
        // Off the knots: the third derivative jumps there (the curves are
        // C2, not C3), which makes a central difference of f' O(h) wrong.
        for i in 0..400 {
            let x = x0 + (x1 - x0) * (i as f64 + 0.37) / 400.0;
            let [_, d1, d2] = curve.eval(x);
            let (p, m) = (curve.eval(x + h), curve.eval(x - h));
            let fd1 = (p[0] - m[0]) / (2.0 * h);
            let fd2 = (p[1] - m[1]) / (2.0 * h);
            worst[0] = worst[0].max((d1 - fd1).abs() / (1.0 + fd1.abs()));
            worst[1] = worst[1].max((d2 - fd2).abs() / (1.0 + fd2.abs()));
        }
        assert!(
            worst[0] < 1e-6 && worst[1] < 1e-4,
            "{name}: worst errors {worst:?}"
        );
    }
}

#[test]
fn monotone_where_expected() {
    let fal = ActiveForceLengthCurve::from_element(None).unwrap();
    let check = |curve: &SmoothSegmentedFunction, a: f64, b: f64, sign: f64, name: &str| {
        let mut last = curve.eval(a)[0];
        for i in 1..=500 {
            let y = curve.eval(a + (b - a) * i as f64 / 500.0)[0];
            assert!(
                sign * (y - last) >= -1e-15,
                "{name} not monotone near {}",
                a + (b - a) * i as f64 / 500.0
            );
            last = y;
        }
    };
    check(
        &fal.curve,
        fal.min_norm_active_fiber_length,
        1.0,
        1.0,
        "fal ascending",
    );
    check(
        &fal.curve,
        1.0,
        fal.max_norm_active_fiber_length,
        -1.0,
        "fal descending",
    );
    for (name, curve) in defaults().into_iter().skip(1).take(4) {
        let [x0, x1] = curve.domain();
        check(&curve, x0 - 0.1, x1 + 0.1, 1.0, name);
    }
}

#[test]
fn active_force_length_specified_points() {
    let c = ActiveForceLengthCurve::from_element(None).unwrap();
    let (x0, x1, x3, dydx, ylow) = (0.47 - 0.0259, 0.73, 1.8123, 0.8616, 0.1);
    // SmoothSegmentedFunctionFactory.cpp createFiberActiveForceLengthCurve.
    let xs = 1.0 - 0.05;
    let y1 = 1.0 - dydx * (xs - x1);
    let x01 = x0 + 0.5 * (x1 - x0);
    let x1s = x1 + 0.5 * (xs - x1);
    let x23 = 1.05 + 0.5 * (x3 - 1.05);
    passes(&c.curve, x0, ylow, 0.0);
    passes(&c.curve, x01, 0.5 * y1, 1.25 * y1 / (x1 - x0));
    passes(&c.curve, x1s, y1 + 0.5 * (1.0 - y1), dydx);
    passes(&c.curve, 1.0, 1.0, 0.0);
    passes(&c.curve, x23, 0.5, -1.0 / ((x3 - 0.05) - 1.05));
    passes(&c.curve, x3, ylow, 0.0);
    // Flat minimum outside the active range.
    assert_eq!(c.curve.eval(0.2)[0], ylow);
    assert_eq!(c.curve.eval(2.5)[0], ylow);
}

#[test]
fn force_velocity_specified_points() {
    let c = ForceVelocityCurve::from_element(None).unwrap();
    passes(&c.curve, -1.0, 0.0, 0.0);
    passes(&c.curve, -0.9, 0.5 * 0.25 * 0.1, 0.25);
    passes(&c.curve, 0.0, 1.0, 5.0);
    passes(&c.curve, 0.9, 1.4 - 0.5 * 0.15 * 0.1, 0.15);
    passes(&c.curve, 1.0, 1.4, 0.0);
    assert_eq!(c.curve.eval(-1.5)[0], 0.0);
    assert_eq!(c.curve.eval(1.5)[0], 1.4);
}

#[test]
fn force_velocity_inverse_inverts_the_same_shape() {
    // With non-zero end slopes the forward curve is invertible; the inverse
    // class with the same parameters is its exact inverse.
    let shape = ForceVelocityInverseCurve::from_element(None).unwrap().shape;
    let fwd = ForceVelocityCurve::new(shape).unwrap();
    let inv = ForceVelocityInverseCurve::new(shape).unwrap();
    for i in 0..=40 {
        let v = -1.2 + 2.4 * i as f64 / 40.0;
        let f = fwd.curve.eval(v)[0];
        assert!(close(inv.curve.eval(f)[0], v, 1e-10), "v {v}");
    }
    let bad = ForceVelocityShape {
        concentric_slope_at_vmax: 0.0,
        ..shape
    };
    assert!(ForceVelocityInverseCurve::new(bad).is_err());
}

#[test]
fn fiber_and_tendon_specified_points() {
    let fpe = FiberForceLengthCurve::from_element(None).unwrap();
    let k_iso = 2.0 / 0.7;
    assert!(close(fpe.stiffness_at_one_norm_force, k_iso, 1e-15));
    passes(&fpe.curve, 1.0, 0.0, 0.0);
    passes(&fpe.curve, 1.7, 1.0, k_iso);
    assert_eq!(fpe.curve.eval(0.8)[0], 0.0);

    let fse = TendonForceLengthCurve::from_element(None).unwrap();
    let (e0, k) = (0.049, 1.375 / 0.049);
    let x_toe = (2.0 / 3.0 - 1.0) / k + 1.0 + e0;
    passes(&fse.curve, 1.0, 0.0, 0.0);
    passes(&fse.curve, x_toe, 2.0 / 3.0, k);
    // Linear beyond the toe, reaching 1 at the strain at one norm force.
    passes(&fse.curve, 1.0 + e0, 1.0, k);
}

#[test]
fn rejects_what_opensim_rejects() {
    assert!(ActiveForceLengthCurve::new(0.8, 0.7, 1.8, 0.5, 0.1).is_err());
    assert!(ActiveForceLengthCurve::new(0.44, 0.73, 1.8, 5.0, 0.1).is_err());
    assert!(FiberForceLengthCurve::new(0.0, 0.7, 0.2, 1.0, 0.75).is_err());
    assert!(TendonForceLengthCurve::new(0.049, 10.0, 0.66, 0.5).is_err());
}
