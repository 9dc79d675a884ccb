//! OpenSim's `GCVSpline` function and `GCVSplineSet` on top of GCVSPL
//! (`OpenSim/Common/GCVSpline.cpp`, `GCVSplineSet.cpp`).

use msk_model::function::{Function, GcvSpline, Knots};
use msk_signal::gcvspl::{FitMode, GcvSplineSet, Spline};

fn samples(n: usize) -> (Vec<f64>, Vec<f64>) {
    let x: Vec<f64> = (0..n).map(|i| 0.01 * i as f64).collect();
    let y = x
        .iter()
        .map(|&t| (9.0 * t).sin() + 0.3 * (23.0 * t).cos())
        .collect();
    (x, y)
}

#[test]
fn gcvspline_function_evaluates_like_the_fitted_spline() {
    let (x, y) = samples(40);
    for half_order in 1..=4 {
        let degree = 2 * half_order - 1;
        // createSimTKFunction: error variance >= 0 -> fitFromErrorVariance.
        let f = GcvSpline::fit(half_order, 0.0, x.clone(), y.clone()).expect("fit");
        let s = Spline::fit(degree, &x, &y, None, FitMode::ErrorVariance(0.0)).expect("fit");
        assert_eq!(f.coefficients, s.coefficients());
        assert!(f.weights.iter().all(|&w| w == 1.0));
        let function = Function::GcvSpline(f.clone());
        for t in [-0.1, 0.0, 0.123, 0.2, 0.39, 0.5] {
            assert_eq!(f.eval(t), s.eval3(t));
            assert_eq!(function.eval(t), s.eval3(t));
        }
    }
    // Negative error variance -> fitFromGCV.
    let f = GcvSpline::fit(3, -1.0, x.clone(), y.clone()).expect("fit");
    let s = Spline::fit(5, &x, &y, None, FitMode::Gcv).expect("fit");
    assert_eq!(f.coefficients, s.coefficients());
}

#[test]
fn refit_replaces_stored_coefficients_as_opensim_does() {
    // OpenSim refits from x, y and error_variance on first evaluation;
    // coefficients read from a file are overwritten.
    let (x, y) = samples(12);
    let mut stored = GcvSpline {
        half_order: 3,
        error_variance: 0.0,
        knots: Knots {
            x: x.clone(),
            y: y.clone(),
        },
        weights: vec![1.0; 12],
        coefficients: vec![0.0; 12],
    };
    assert_eq!(stored.eval(0.05), [0.0; 3]);
    stored.refit().expect("refit");
    let s = Spline::fit(5, &x, &y, None, FitMode::ErrorVariance(0.0)).expect("fit");
    assert_eq!(stored.eval(0.05), s.eval3(0.05));
    assert!((stored.eval(x[7])[0] - y[7]).abs() < 1e-12);
}

#[test]
fn inconsistent_stored_data_evaluates_to_nan() {
    let (x, y) = samples(12);
    let mut f = GcvSpline::fit(2, 0.0, x, y).expect("fit");
    f.coefficients.pop();
    assert!(f.eval(0.05).iter().all(|v| v.is_nan()));
    let mut g = GcvSpline::fit(2, 0.0, f.knots.x.clone(), f.knots.y.clone()).expect("fit");
    g.half_order = 5;
    assert!(g.eval(0.05).iter().all(|v| v.is_nan()));
    g.half_order = 0;
    assert!(g.eval(0.05).iter().all(|v| v.is_nan()));
    assert!(g.refit().is_err());
}

#[test]
fn spline_set_fits_each_column_on_its_own() {
    let (t, a) = samples(50);
    let b: Vec<f64> = t.iter().map(|&v| 2.0 - v * v).collect();
    let c: Vec<f64> = t.iter().map(|&v| (4.0 * v).exp()).collect();
    let set =
        GcvSplineSet::interpolate(5, &t, [a.as_slice(), b.as_slice(), c.as_slice()]).expect("set");
    assert_eq!(set.len(), 3);
    assert_eq!((set.min_x(), set.max_x()), (t[0], t[49]));
    for (s, col) in set.splines().iter().zip([&a, &b, &c]) {
        let alone = Spline::fit(5, &t, col, None, FitMode::ErrorVariance(0.0)).expect("fit");
        assert_eq!(s, &alone);
    }
    // Row-major table gives the same set.
    let rows: Vec<f64> = (0..50).flat_map(|i| [a[i], b[i], c[i]]).collect();
    let from_rows =
        GcvSplineSet::fit_rows(5, &t, &rows, 3, FitMode::ErrorVariance(0.0)).expect("rows");
    assert_eq!(from_rows, set);
    // Per-frame evaluation into a preallocated row.
    let mut out = [0.0; 3];
    set.eval_into(0.2345, 2, &mut out);
    for (o, s) in out.iter().zip(set.splines()) {
        assert_eq!(*o, s.derivative(0.2345, 2));
    }
    // The quadratic column is reproduced exactly (degree < half order 3).
    set.eval_into(0.31, 2, &mut out);
    assert!((out[1] + 2.0).abs() < 1e-8, "{}", out[1]);
}
