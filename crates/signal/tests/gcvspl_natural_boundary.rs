//! What GCVSPL's natural boundary conditions imply: a spline of degree
//! `2m - 1` has `s^(j) = 0` for `j = m..2m-2` at both end knots, continues
//! outside the knots as a polynomial of degree `m - 1` (SPLDER evaluates
//! that, as Simbody does), and so reproduces polynomials of degree `< m`
//! exactly, whatever the smoothing, but not those of degree `m`.

use msk_signal::gcvspl::{FitMode, Spline};

fn knots() -> Vec<f64> {
    (0..30)
        .map(|i| -1.0 + 0.1 * i as f64 + 0.03 * (i as f64 * 0.9).cos())
        .collect()
}

/// `sum c_j t^j` and its derivatives.
fn poly(c: &[f64], t: f64, order: usize) -> f64 {
    let mut sum = 0.0;
    for (j, &cj) in c.iter().enumerate().skip(order) {
        let falling: f64 = (j - order + 1..=j).map(|k| k as f64).product();
        sum += cj * falling * t.powi((j - order) as i32);
    }
    sum
}

const COEFFS: [f64; 4] = [0.7, -1.3, 0.45, 0.8];

#[test]
fn polynomials_below_half_order_are_reproduced_for_any_smoothing() {
    let x = knots();
    for degree in [1usize, 3, 5, 7] {
        let m = degree.div_ceil(2);
        let c = &COEFFS[..m];
        let y: Vec<f64> = x.iter().map(|&t| poly(c, t, 0)).collect();
        // Very large p (towards GCVSPL's ceiling p el = 1e15) makes the band
        // system ill-conditioned and the reproduction only as good as ~1e-8.
        for mode in [
            FitMode::ErrorVariance(0.0),
            // About 100 times the p GCV picks here: real smoothing.
            FitMode::SmoothingParameter(10f64.powi(1 - degree as i32)),
            FitMode::Gcv,
            FitMode::DegreesOfFreedom(10.0),
        ] {
            let s = Spline::fit(degree, &x, &y, None, mode).expect("fit");
            let mut worst: f64 = 0.0;
            for i in 0..=300 {
                // Inside and 0.5 beyond each end.
                let t = -1.5 + 4.0 * i as f64 / 300.0;
                for order in 0..m {
                    worst = worst.max((s.derivative(t, order) - poly(c, t, order)).abs());
                }
            }
            let p = s.stats().smoothing_parameter;
            println!("degree {degree} {mode:?}: p = {p:.1e}, max error {worst:.1e}");
            assert!(worst < 1e-9, "degree {degree} {mode:?}: {worst:e}");
        }
    }
}

#[test]
fn polynomials_of_half_order_are_not_reproduced() {
    // A natural cubic cannot follow a parabola to its ends (s'' = 0 there),
    // nor a natural quintic a cubic (s''' = 0): the end conditions are
    // natural, not "not-a-knot" or clamped.
    let x = knots();
    for degree in [3usize, 5, 7] {
        let m = degree.div_ceil(2);
        let mut c = [0.0; 5];
        c[m] = 1.0;
        let y: Vec<f64> = x.iter().map(|&t| poly(&c, t, 0)).collect();
        let s = Spline::fit(degree, &x, &y, None, FitMode::ErrorVariance(0.0)).expect("fit");
        let end = s.derivative(x[0], m);
        assert!(end.abs() < 1e-8, "degree {degree}: s^({m})(x_1) = {end}");
        assert!(poly(&c, x[0], m) > 1.0);
    }
}

#[test]
fn end_derivatives_of_orders_m_to_2m_minus_2_vanish() {
    let x = knots();
    let y: Vec<f64> = x.iter().map(|&t| (2.0 * t).sin() + t.exp()).collect();
    for degree in [3usize, 5, 7] {
        let m = degree.div_ceil(2);
        let s = Spline::fit(degree, &x, &y, None, FitMode::ErrorVariance(0.0)).expect("fit");
        let n = x.len();
        for order in m..=2 * m - 2 {
            let scale = s.derivative(x[n / 2], order).abs().max(1.0);
            let left = s.derivative(x[0], order);
            // Left limit at the last knot: inside the last interval.
            let right = s.derivative(x[n - 1] - 1e-9, order);
            assert!(
                left.abs() < 1e-9 * scale,
                "degree {degree} order {order}: {left}"
            );
            assert!(
                right.abs() < 1e-5 * scale,
                "degree {degree} order {order}: {right}"
            );
        }
    }
}

#[test]
fn outside_the_knots_the_spline_continues_as_its_end_taylor_polynomial() {
    let x = knots();
    let y: Vec<f64> = x.iter().map(|&t| (3.0 * t).cos() * (1.0 + t * t)).collect();
    let n = x.len();
    for degree in [1usize, 3, 5, 7] {
        let m = degree.div_ceil(2);
        let s = Spline::fit(degree, &x, &y, None, FitMode::ErrorVariance(0.0)).expect("fit");
        for (end, beyond) in [(x[0], [-0.2, -1.0, -5.0]), (x[n - 1], [0.2, 1.0, 5.0])] {
            // Derivatives up to m - 1 at the end knot (continuous there).
            let d: Vec<f64> = (0..m).map(|j| s.derivative(end, j)).collect();
            for dt in beyond {
                let t = end + dt;
                let mut taylor = 0.0;
                let mut factorial = 1.0;
                for (j, dj) in d.iter().enumerate() {
                    if j > 0 {
                        factorial *= j as f64;
                    }
                    taylor += dj * dt.powi(j as i32) / factorial;
                }
                let v = s.eval(t);
                assert!(
                    (v - taylor).abs() < 1e-9 * (1.0 + taylor.abs()),
                    "degree {degree} at {t}: {v} vs {taylor}"
                );
                for order in m..=degree {
                    assert_eq!(s.derivative(t, order), 0.0, "degree {degree} order {order}");
                }
            }
        }
    }
    // SPLDER takes t = x_n as outside: the linear spline's slope there is 0,
    // while at x_1 it is the first interval's slope.
    let s = Spline::fit(1, &x, &y, None, FitMode::ErrorVariance(0.0)).expect("fit");
    assert_eq!(s.derivative(x[n - 1], 1), 0.0);
    let slope = (y[1] - y[0]) / (x[1] - x[0]);
    assert!((s.derivative(x[0], 1) - slope).abs() < 1e-9);
}
