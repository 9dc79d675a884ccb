//! Bad input gives typed errors (GCVSPL's IER = 1, 2, 3 and what it does
//! not check: NaN, length mismatches, unsupported degrees).

use msk_signal::gcvspl::{FitMode, GcvError, GcvSplineSet, Spline};

fn line(n: usize) -> (Vec<f64>, Vec<f64>) {
    let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let y = x.iter().map(|v| 2.0 * v).collect();
    (x, y)
}

const INTERP: FitMode = FitMode::ErrorVariance(0.0);

#[test]
fn too_few_knots() {
    for degree in [1usize, 3, 5, 7] {
        let (x, y) = line(degree);
        let err = Spline::fit(degree, &x, &y, None, INTERP).unwrap_err();
        assert_eq!(
            err,
            GcvError::TooFewPoints {
                got: degree,
                need: degree + 1,
                degree
            }
        );
        let (x, y) = line(degree + 1);
        assert!(Spline::fit(degree, &x, &y, None, INTERP).is_ok());
    }
}

#[test]
fn unsupported_degrees() {
    let (x, y) = line(20);
    for degree in [0usize, 2, 4, 9] {
        assert_eq!(
            Spline::fit(degree, &x, &y, None, INTERP).unwrap_err(),
            GcvError::InvalidDegree(degree)
        );
    }
}

#[test]
fn knots_must_increase_strictly() {
    let (mut x, y) = line(10);
    x[4] = x[3];
    let err = Spline::fit(3, &x, &y, None, INTERP).unwrap_err();
    assert_eq!(
        err,
        GcvError::NotIncreasing {
            index: 4,
            value: 3.0,
            previous: 3.0
        }
    );
    assert!(err.to_string().contains("x[4] = 3 follows 3"), "{err}");
    x[4] = 1.0;
    assert!(matches!(
        Spline::fit(3, &x, &y, None, INTERP),
        Err(GcvError::NotIncreasing { index: 4, .. })
    ));
}

#[test]
fn nan_and_infinity() {
    let (mut x, mut y) = line(10);
    y[6] = f64::NAN;
    assert!(matches!(
        Spline::fit(5, &x, &y, None, INTERP),
        Err(GcvError::NotFinite {
            what: "y",
            index: 6,
            ..
        })
    ));
    y[6] = 12.0;
    x[2] = f64::INFINITY;
    assert!(matches!(
        Spline::fit(5, &x, &y, None, INTERP),
        Err(GcvError::NotFinite {
            what: "x",
            index: 2,
            ..
        })
    ));
    x[2] = f64::NAN;
    assert!(matches!(
        Spline::fit(5, &x, &y, None, INTERP),
        Err(GcvError::NotFinite {
            what: "x",
            index: 2,
            ..
        })
    ));
    // Evaluation at NaN is NaN, not a panic.
    let (x, y) = line(10);
    let s = Spline::fit(5, &x, &y, None, INTERP).expect("fit");
    assert!(s.eval3(f64::NAN).iter().all(|v| v.is_nan()));
}

#[test]
fn weights_and_lengths() {
    let (x, y) = line(10);
    assert_eq!(
        Spline::fit(3, &x, &y[..9], None, INTERP).unwrap_err(),
        GcvError::LengthMismatch {
            what: "y",
            got: 9,
            expected: 10
        }
    );
    let mut w = vec![1.0; 10];
    w[3] = 0.0;
    assert_eq!(
        Spline::fit(3, &x, &y, Some(&w), INTERP).unwrap_err(),
        GcvError::BadWeight {
            index: 3,
            value: 0.0
        }
    );
    assert!(matches!(
        Spline::fit(3, &x, &y, Some(&w[..4]), INTERP),
        Err(GcvError::LengthMismatch {
            what: "weights",
            ..
        })
    ));
    assert!(matches!(
        Spline::from_coefficients(3, x.clone(), vec![0.0; 3]),
        Err(GcvError::LengthMismatch {
            what: "coefficients",
            ..
        })
    ));
}

#[test]
fn mode_values_out_of_range() {
    let (x, y) = line(10);
    for mode in [
        FitMode::ErrorVariance(-1.0),
        FitMode::SmoothingParameter(-1e-3),
        FitMode::SmoothingParameter(f64::NAN),
        FitMode::DegreesOfFreedom(-0.5),
        // n - m = 10 - 2 for a cubic.
        FitMode::DegreesOfFreedom(8.5),
    ] {
        // Compared by debug text: the NaN case is not equal to itself.
        match Spline::fit(3, &x, &y, None, mode) {
            Err(GcvError::BadModeValue { mode: got }) => {
                assert_eq!(format!("{got:?}"), format!("{mode:?}"))
            }
            other => panic!("{mode:?}: {other:?}"),
        }
    }
    assert!(Spline::fit(3, &x, &y, None, FitMode::DegreesOfFreedom(8.0)).is_ok());
}

#[test]
fn set_errors_name_the_column() {
    let (x, y) = line(10);
    let mut bad = y.clone();
    bad[1] = f64::NAN;
    let err = GcvSplineSet::interpolate(5, &x, [y.as_slice(), bad.as_slice()]).unwrap_err();
    match &err {
        GcvError::InColumn { column, source } => {
            assert_eq!(*column, 1);
            assert!(matches!(**source, GcvError::NotFinite { index: 1, .. }));
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(err.to_string().starts_with("column 1: y[1] = NaN"), "{err}");
}
