//! Derivatives of GCVSPL splines: quintic interpolation of a smooth signal
//! against the analytic derivatives (how inverse dynamics obtains q-dot and
//! q-ddot), and every derivative order against finite differences.

use msk_signal::gcvspl::{FitMode, Spline};
use std::f64::consts::PI;

/// A sum of sines and its first two derivatives.
fn signal(t: f64) -> [f64; 3] {
    let (a, b) = (2.0 * PI * 1.3, 2.0 * PI * 3.1);
    [
        (a * t).sin() + 0.5 * (b * t + 0.4).sin(),
        a * (a * t).cos() + 0.5 * b * (b * t + 0.4).cos(),
        -a * a * (a * t).sin() - 0.5 * b * b * (b * t + 0.4).sin(),
    ]
}

/// Max errors of value, d1, d2 on [0, 1] sampled with `intervals` steps,
/// over the interior (10 % trimmed at each end) and over the whole range.
fn errors(intervals: usize) -> ([f64; 3], [f64; 3]) {
    let h = 1.0 / intervals as f64;
    let x: Vec<f64> = (0..=intervals).map(|i| i as f64 * h).collect();
    let y: Vec<f64> = x.iter().map(|&t| signal(t)[0]).collect();
    let s = Spline::fit(5, &x, &y, None, FitMode::ErrorVariance(0.0)).expect("fit");
    let mut interior = [0.0f64; 3];
    let mut all = [0.0f64; 3];
    for i in 0..=2000 {
        let t = i as f64 / 2000.0;
        let (got, want) = (s.eval3(t), signal(t));
        for d in 0..3 {
            let e = (got[d] - want[d]).abs();
            all[d] = all[d].max(e);
            if (0.1..=0.9).contains(&t) {
                interior[d] = interior[d].max(e);
            }
        }
    }
    (interior, all)
}

#[test]
fn quintic_derivatives_converge_to_the_analytic_ones() {
    let steps = [25, 50, 100, 200];
    let results: Vec<_> = steps.iter().map(|&n| errors(n)).collect();
    println!("h        | interior: value     d1        d2       | whole range: value d1 d2");
    for (n, (inner, all)) in steps.iter().zip(&results) {
        println!(
            "1/{n:<6} | {:.2e} {:.2e} {:.2e} | {:.2e} {:.2e} {:.2e}",
            inner[0], inner[1], inner[2], all[0], all[1], all[2]
        );
    }
    // The peak |f''| is about 230; at 100 samples per second (OpenSim's
    // usual motion rate) the interior second derivative is within 1e-2 of it.
    let (inner100, _) = results[2];
    assert!(inner100[1] < 1e-4, "d1 at h = 1/100: {:e}", inner100[1]);
    assert!(inner100[2] < 1e-2, "d2 at h = 1/100: {:e}", inner100[2]);
    // Interior convergence: at least 4th order for d1 and 3rd for d2 per
    // halving of the step (quintic interpolation gives h^5 and h^4 there).
    for w in results.windows(2) {
        let (a, b) = (w[0].0, w[1].0);
        assert!(a[1] / b[1] > 16.0, "d1 ratio {}", a[1] / b[1]);
        assert!(a[2] / b[2] > 8.0, "d2 ratio {}", a[2] / b[2]);
    }
    // Near the ends the natural conditions (f''' = f'''' = 0) cost accuracy,
    // but the whole-range errors still fall with the step.
    for w in results.windows(2) {
        assert!(w[1].1[1] < w[0].1[1] && w[1].1[2] < w[0].1[2]);
    }
}

/// Every derivative order against a central difference of the order below,
/// at points between knots, for every degree; orders above the degree are 0.
#[test]
fn derivatives_agree_with_finite_differences() {
    let x: Vec<f64> = (0..16)
        .map(|i| 0.3 * i as f64 + 0.05 * (i as f64 * 2.1).sin())
        .collect();
    let y: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(i, &t)| t.cos() + 0.1 * ((3 * i) as f64).sin())
        .collect();
    let eps = 1e-6;
    let mut report = Vec::new();
    for degree in [1, 3, 5, 7] {
        for mode in [FitMode::ErrorVariance(0.0), FitMode::Gcv] {
            let s = Spline::fit(degree, &x, &y, None, mode).expect("fit");
            for order in 1..=degree {
                let mut worst: f64 = 0.0;
                for k in 0..x.len() - 1 {
                    // Points well inside each interval, and outside the range.
                    for t in [0.3, 0.5, 0.8]
                        .map(|f| x[k] + f * (x[k + 1] - x[k]))
                        .into_iter()
                        .chain([x[0] - 0.7, x[15] + 0.9])
                    {
                        let fd = (s.derivative(t + eps, order - 1)
                            - s.derivative(t - eps, order - 1))
                            / (2.0 * eps);
                        let d = s.derivative(t, order);
                        let scale = 1.0 + d.abs();
                        worst = worst.max((fd - d).abs() / scale);
                    }
                }
                report.push(format!(
                    "degree {degree} {mode:?} order {order}: {worst:.1e}"
                ));
                assert!(worst < 1e-5, "degree {degree} order {order}: {worst:e}");
            }
            assert_eq!(s.derivative(1.234, degree + 1), 0.0);
            let t = 1.234;
            assert_eq!(
                s.eval3(t),
                [s.eval(t), s.derivative(t, 1), s.derivative(t, 2)]
            );
        }
    }
    println!("{}", report.join("\n"));
}
