//! Interpolation (error variance 0, GCVSPL mode 3, as OpenSim fits
//! coordinates and ExternalForce data) reproduces the samples, and the
//! numbers of OpenSim's own `OpenSim/Common/Test/testGCVSpline.cpp`.

use msk_signal::gcvspl::{FitMode, Spline};
use std::f64::consts::PI;

/// Irregular knots: spacing varies by a factor of about 3.
fn irregular(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let s = i as f64;
            0.05 * s + 0.015 * (1.3 * s).sin()
        })
        .collect()
}

#[test]
fn interpolating_splines_pass_through_the_samples() {
    let x = irregular(60);
    let y: Vec<f64> = x
        .iter()
        .map(|&t| 3.0 * (2.0 * t).sin() + (7.0 * t).cos() + 0.2 * t * t)
        .collect();
    for degree in [1, 3, 5, 7] {
        let s = Spline::fit(degree, &x, &y, None, FitMode::ErrorVariance(0.0)).expect("fit");
        let scale = y.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let worst = x
            .iter()
            .zip(&y)
            .map(|(&t, &v)| (s.eval(t) - v).abs() / scale)
            .fold(0.0, f64::max);
        println!(
            "degree {degree}: max |s(x_i) - y_i| / max|y| = {worst:.2e}, p = {:e}, dof = {:e}",
            s.stats().smoothing_parameter,
            s.stats().residual_dof
        );
        assert!(worst < 1e-12, "degree {degree}: {worst:e}");
        // GCVSPL halves p towards its floor (p el = 1e-15); once rounding
        // makes the criterion noisy it may stop a little above it, which is
        // still interpolation: the residual carries no degrees of freedom.
        assert!(s.stats().residual_dof < 1e-8, "degree {degree}");
    }
}

#[test]
fn zero_smoothing_parameter_also_interpolates() {
    let x = irregular(25);
    let y: Vec<f64> = x.iter().map(|&t| (5.0 * t).sin()).collect();
    for degree in [1, 3, 5, 7] {
        let s = Spline::fit(degree, &x, &y, None, FitMode::SmoothingParameter(0.0)).expect("fit");
        for (&t, &v) in x.iter().zip(&y) {
            assert!((s.eval(t) - v).abs() < 1e-12, "degree {degree} at {t}");
        }
    }
}

/// `testGCVSpline.cpp`: 101 samples of sin(2 pi t) on [0, 1], quintic.
#[test]
fn opensim_test_gcvspline_sine() {
    let size = 101;
    let omega = 2.0 * PI;
    let dt = 1.0 / (size - 1) as f64;
    let x: Vec<f64> = (0..size).map(|i| dt * i as f64).collect();
    let y: Vec<f64> = x.iter().map(|&t| (omega * t).sin()).collect();
    let gcv = msk_signal::gcvspl::opensim_coefficients(3, 0.0, &x, &y).expect("fit");
    let eval = |t: f64| msk_signal::gcvspl::eval_stored(3, &x, &gcv, t);

    // "Should obtain the input samples exactly" (SimTK::SignificantReal).
    let significant = f64::EPSILON.powf(7.0 / 8.0);
    let knots = (0..size)
        .map(|i| (eval(x[i])[0] - y[i]).abs())
        .fold(0.0, f64::max);
    assert!(knots <= significant, "{knots:e}");

    // Half-step points within dt^2.
    let mid = (0..2 * size - 1)
        .map(|i| {
            let t = dt / 2.0 * i as f64;
            (eval(t)[0] - (omega * t).sin()).abs()
        })
        .fold(0.0, f64::max);
    assert!(mid <= dt * dt, "{mid:e}");

    // First derivative at interior samples within omega dt^2.
    let d1 = (5..size - 5)
        .map(|i| (eval(x[i])[1] - omega * (omega * x[i]).cos()).abs())
        .fold(0.0, f64::max);
    assert!(d1 <= omega * dt * dt, "{d1:e}");

    // A second fit of the same data gives the same derivatives.
    let again = msk_signal::gcvspl::opensim_coefficients(3, 0.0, &x, &y).expect("fit");
    for &t in &x {
        assert_eq!(
            eval(t)[1],
            msk_signal::gcvspl::eval_stored(3, &x, &again, t)[1]
        );
    }
    println!(
        "testGCVSpline: knots {knots:.2e} (limit {significant:.2e}), \
         half steps {mid:.2e} (limit {:.2e}), d1 {d1:.2e} (limit {:.2e})",
        dt * dt,
        omega * dt * dt
    );
}
