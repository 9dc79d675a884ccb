//! The statistics of `msk-ehfm agreement`: the trend line through the
//! origin with its slope interval against closed forms and by coverage.
//! (The ICCs are msk-normalize's, tested there on Shrout and Fleiss'
//! table 2.)

use msk_ehfm::agreement::{icc_across_tasks, trend_line};

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: {got} vs {want} (tolerance {tol})"
    );
}

#[test]
fn an_exact_proportion_has_r2_one_and_a_zero_width_interval() {
    let x: Vec<f64> = (0..50).map(|i| 800.0 + 40.0 * i as f64).collect();
    let y: Vec<f64> = x.iter().map(|v| 1.08 * v).collect();
    let l = trend_line(&x, &y, 0.05).unwrap();
    close("slope", l.trend.slope, 1.08, 1e-14);
    close("R²", l.trend.r_squared, 1.0, 1e-14);
    assert!(l.trend.slope_stderr < 1e-12);
    assert!(l.ci[1] - l.ci[0] < 1e-10);
    assert!(l.differs_from_one);
    let same = trend_line(&x, &x, 0.05).unwrap();
    assert!(
        !same.differs_from_one,
        "a slope of exactly 1 does not differ from 1"
    );
}

/// x = 1, 2, 3, 4, y = 1.1, 1.9, 3.2, 3.9 by hand: Σx² = 30, Σxy = 30.1,
/// so a = 1.003333; residuals 0.096667, -0.106667, 0.19, -0.113333, SSE =
/// 0.069667; Σy² = 30.27, so the uncentred R² = 1 - SSE / Σy² = 0.997698
/// (the centred one would be 1 - SSE / Σ(y - ȳ)² = 0.985387); se =
/// sqrt(SSE / 3 / 30) = 0.027822; t_{0.975}(3) = 3.182446 (mpmath), so the
/// 95 % interval is [0.914791, 1.091876], which covers 1.
#[test]
fn slope_interval_matches_the_closed_form() {
    let l = trend_line(&[1.0, 2.0, 3.0, 4.0], &[1.1, 1.9, 3.2, 3.9], 0.05).unwrap();
    close("slope", l.trend.slope, 30.1 / 30.0, 1e-14);
    close(
        "R² (uncentred)",
        l.trend.r_squared,
        0.997_698_491_355_578,
        1e-12,
    );
    close("stderr", l.trend.slope_stderr, 0.027_822_186_723_442, 1e-12);
    close("CI low", l.ci[0], 0.914_790_717_990_402, 1e-9);
    close("CI high", l.ci[1], 1.091_875_948_676_265, 1e-9);
    assert!(!l.differs_from_one);
}

/// A 64-bit LCG and Box-Muller: deterministic normal noise.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// With independent normal noise the t interval is exact: over 2000
/// replicates of y = 1.08 x + N(0, 60²) on 40 points it covers 1.08 in
/// 95 % of them (binomial SD 0.5 %, so 93.5 to 96.5 % is three SDs), and
/// the slope is unbiased.
#[test]
fn with_noise_the_slope_interval_covers_the_truth_at_its_level() {
    let mut noise = Noise(20_261_213);
    let x: Vec<f64> = (0..40).map(|i| 500.0 + 75.0 * i as f64).collect();
    let (reps, mut covered, mut mean_slope) = (2000, 0usize, 0.0);
    let mut y = vec![0.0; x.len()];
    for _ in 0..reps {
        for (yi, xi) in y.iter_mut().zip(&x) {
            *yi = 1.08 * xi + 60.0 * noise.normal();
        }
        let l = trend_line(&x, &y, 0.05).unwrap();
        if l.ci[0] <= 1.08 && 1.08 <= l.ci[1] {
            covered += 1;
        }
        mean_slope += l.trend.slope / reps as f64;
    }
    let rate = covered as f64 / reps as f64;
    assert!((0.935..=0.965).contains(&rate), "coverage {rate}");
    // SD of one slope: 60 / sqrt(Σx²) = 2.9e-3; of the mean: 6.5e-5.
    close("mean slope", mean_slope, 1.08, 3e-4);
}

#[test]
fn degenerate_inputs_are_errors_not_panics() {
    assert!(trend_line(&[1.0, 2.0], &[1.0, 2.0], 0.05).is_err());
    assert!(trend_line(&[0.0; 5], &[1.0; 5], 0.05).is_err());
    assert!(trend_line(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0], 1.5).is_err());
    assert!(icc_across_tasks(&[vec![1.0, 2.0]], 0.05).is_err());
}
