//! The smoothing modes of `SimTK::SplineFitter`, after Simbody's
//! `SimTKmath/tests/TestSpline.cpp` (`testSplineFitter`, `testSpline`,
//! `testRealSpline`). Simbody draws its noise from its own generator; ours
//! is a fixed deterministic sequence of the same standard deviation (0.5).

use msk_signal::gcvspl::{FitMode, Spline};

/// TESTTOL of TestSpline.cpp.
const TESTTOL: f64 = 1e-9;

/// Deterministic approximately Gaussian noise (Irwin-Hall of 12 uniforms
/// from a 64-bit LCG), standard deviation `sigma`.
fn noise(count: usize, sigma: f64, seed: u64) -> Vec<f64> {
    let mut state = seed;
    let mut uniform = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| sigma * ((0..12).map(|_| uniform()).sum::<f64>() - 6.0))
        .collect()
}

type Truth = fn(f64) -> f64;

fn truths() -> [Truth; 3] {
    [|t| t.sin(), |t| 3.0 * (2.0 * t).sin(), |t| t.cos()]
}

fn mean_abs(a: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = a.fold((0.0, 0), |(s, n), v| (s + v.abs(), n + 1));
    s / n as f64
}

#[test]
fn gcv_then_same_p_or_same_dof_give_the_same_spline() {
    let n = 100;
    let x: Vec<f64> = (0..n).map(|i| i as f64 * 0.1).collect();
    for (k, truth) in truths().into_iter().enumerate() {
        let e = noise(n, 0.5, 17 + k as u64);
        let y: Vec<f64> = x.iter().zip(&e).map(|(&t, &d)| truth(t) + d).collect();
        let gcv = Spline::fit(3, &x, &y, None, FitMode::Gcv).expect("gcv");
        let st = *gcv.stats();

        // Smoothing reduced the error, at the knots and in the coefficients
        // (which TestSpline.cpp compares).
        let original = mean_abs(e.iter().copied());
        let fitted = mean_abs(x.iter().map(|&t| gcv.eval(t) - truth(t)));
        let coeffs = mean_abs(x.iter().zip(gcv.coefficients()).map(|(&t, c)| c - truth(t)));
        println!(
            "column {k}: mean|noise| {original:.3}, fitted {fitted:.3}, coefficients {coeffs:.3}; \
             p {:.3e}, residual dof {:.2}, variance estimate {:.3}, true MSE {:.4}, GCV {:.4}",
            st.smoothing_parameter, st.residual_dof, st.error_variance, st.true_mse, st.gcv
        );
        assert!(fitted < original && coeffs < original);
        // The Gauss-Markov variance estimate is near the true 0.25.
        assert!(
            (st.error_variance / 0.25 - 1.0).abs() < 0.35,
            "{}",
            st.error_variance
        );
        assert!(st.residual_dof > 0.0 && st.residual_dof < n as f64);

        let same_p = Spline::fit(
            3,
            &x,
            &y,
            None,
            FitMode::SmoothingParameter(st.smoothing_parameter),
        )
        .expect("p");
        let same_dof =
            Spline::fit(3, &x, &y, None, FitMode::DegreesOfFreedom(st.residual_dof)).expect("dof");
        for other in [&same_p, &same_dof] {
            for (a, b) in other.coefficients().iter().zip(gcv.coefficients()) {
                assert!((a - b).abs() < TESTTOL, "{a} vs {b}");
            }
        }
        assert!((same_dof.stats().residual_dof - st.residual_dof).abs() < 1e-4);

        // Smoothing parameter 0 reproduces the noisy data.
        let none = Spline::fit(3, &x, &y, None, FitMode::SmoothingParameter(0.0)).expect("p = 0");
        for (&t, &v) in x.iter().zip(&y) {
            assert!((none.eval(t) - v).abs() < TESTTOL);
        }

        // Knowing the variance gives a fit as good as GCV's here.
        let known = Spline::fit(3, &x, &y, None, FitMode::ErrorVariance(0.25)).expect("variance");
        let fitted_known = mean_abs(x.iter().map(|&t| known.eval(t) - truth(t)));
        assert!(fitted_known < original, "{fitted_known}");
    }
}

#[test]
fn weights_pull_the_fit_towards_heavy_samples() {
    let n = 50;
    let x: Vec<f64> = (0..n).map(|i| i as f64 * 0.1).collect();
    let e = noise(n, 0.3, 5);
    let y: Vec<f64> = x.iter().zip(&e).map(|(&t, &d)| t.sin() + d).collect();
    let p = FitMode::SmoothingParameter(1e-2);
    let plain = Spline::fit(3, &x, &y, None, p).expect("fit");
    let mut w = vec![1.0; n];
    w[20] = 1e4;
    let weighted = Spline::fit(3, &x, &y, Some(&w), p).expect("fit");
    let (r0, r1) = (
        (plain.eval(x[20]) - y[20]).abs(),
        (weighted.eval(x[20]) - y[20]).abs(),
    );
    assert!(r1 < 0.05 * r0, "{r1} vs {r0}");
}

/// `testRealSpline` / `testSpline`: splines from given coefficients.
#[test]
fn linear_and_cubic_splines_from_control_points() {
    let x = vec![0.0, 1.0, 2.0, 5.0, 10.0];
    let c = vec![0.0, 1.0, 2.0, 1.0, 0.0];
    let linear = Spline::from_coefficients(1, x.clone(), c.clone()).expect("linear");
    for (&t, &v) in x.iter().zip(&c) {
        assert!((linear.eval(t) - v).abs() < TESTTOL);
    }
    for i in 0..x.len() - 1 {
        for j in 0..10 {
            let fract = (j as f64 + 1.0) / 12.0;
            let t = x[i] + fract * (x[i + 1] - x[i]);
            let slope = (c[i + 1] - c[i]) / (x[i + 1] - x[i]);
            assert!((linear.eval(t) - (c[i] + fract * (c[i + 1] - c[i]))).abs() < TESTTOL);
            assert!((linear.derivative(t, 1) - slope).abs() < TESTTOL);
        }
    }
    let cubic = Spline::from_coefficients(3, x.clone(), c.clone()).expect("cubic");
    let delta = 1e-7;
    for i in 0..x.len() - 1 {
        for j in 0..10 {
            let t = x[i] + (j as f64 + 1.0) / 12.0 * (x[i + 1] - x[i]);
            let fd = (cubic.eval(t + delta) - cubic.eval(t - delta)) / (2.0 * delta);
            assert!((cubic.derivative(t, 1) - fd).abs() < 1e-4, "at {t}");
        }
    }
    let fitted = Spline::fit(3, &x, &c, None, FitMode::Gcv).expect("gcv");
    assert_eq!(fitted.degree(), 3);
}
