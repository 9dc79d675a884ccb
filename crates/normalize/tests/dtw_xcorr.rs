//! Acceptance 4: the DTW mean of time-shifted copies of one curve recovers
//! that curve; cross-correlation of a curve with itself is 1 and with its
//! negative -1.

use msk_normalize::dtw::{dtw_mean, dtw_mean_of_subjects};
use msk_normalize::xcorr::xcorr_peak;

/// A force-like cycle on 101 points: a baseline and one broad peak.
fn curve(shift: f64) -> Vec<f64> {
    (0..101)
        .map(|i| {
            let s = i as f64 - 50.0 - shift;
            800.0 + 1200.0 * (-(s / 14.0).powi(2)).exp()
        })
        .collect()
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn dtw_mean_recovers_the_unshifted_curve() {
    let truth = curve(0.0);
    let copies: Vec<Vec<f64>> = [-6.0, -3.0, 0.0, 3.0, 6.0]
        .iter()
        .map(|&s| curve(s))
        .collect();
    let mean = dtw_mean(&copies).unwrap();
    let err = max_abs_diff(&mean, &truth);
    // Linear resampling of merged half-sample times costs about h²/8 f''.
    assert!(err < 0.005 * 1200.0, "max deviation {err} N");
    // The arithmetic mean smears the peak: DTW must do much better.
    let plain: Vec<f64> = (0..101)
        .map(|i| copies.iter().map(|c| c[i]).sum::<f64>() / 5.0)
        .collect();
    assert!(max_abs_diff(&plain, &truth) > 10.0 * err);
}

#[test]
fn subject_means_are_averaged_with_equal_weight() {
    // Subject A has three trials, subject B one; shifts cancel between subjects.
    let a = vec![curve(-4.0), curve(-4.0), curve(-4.0)];
    let b = vec![curve(4.0)];
    let mean = dtw_mean_of_subjects(&[a, b]).unwrap();
    assert!(max_abs_diff(&mean, &curve(0.0)) < 0.005 * 1200.0);
}

#[test]
fn cross_correlation_of_a_curve_with_itself_and_its_negative() {
    let x = curve(0.0);
    let neg: Vec<f64> = x.iter().map(|v| -v).collect();
    let p = xcorr_peak(&x, &x, None).unwrap();
    assert!((p.coefficient - 1.0).abs() < 1e-14 && p.lag == 0);
    let q = xcorr_peak(&x, &neg, None).unwrap();
    assert!((q.coefficient + 1.0).abs() < 1e-14 && q.lag == 0);
}
