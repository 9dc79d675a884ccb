//! The statistics of `msk-ehfm agreement`: the ICCs on Shrout and Fleiss'
//! (1979) table 2, and the trend line through the origin with its slope
//! interval against closed forms and by coverage.

use msk_ehfm::agreement::icc::MeanSquares;
use msk_ehfm::agreement::{icc_across_tasks, trend_line};

/// Shrout and Fleiss (1979), table 2: 6 targets (rows) x 4 judges.
fn shrout_fleiss() -> Vec<Vec<f64>> {
    [
        [9.0, 2.0, 5.0, 8.0],
        [6.0, 1.0, 3.0, 2.0],
        [8.0, 4.0, 6.0, 8.0],
        [7.0, 1.0, 2.0, 6.0],
        [10.0, 5.0, 6.0, 9.0],
        [6.0, 2.0, 4.0, 7.0],
    ]
    .iter()
    .map(|r| r.to_vec())
    .collect()
}

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: {got} vs {want} (tolerance {tol})"
    );
}

/// By hand: grand mean 127 / 24 = 5.291667; target means 6, 3, 6.5, 4,
/// 7.5, 4.75; judge means 7.6667, 2.5, 4.3333, 6.6667. SS targets =
/// 4 Σ(target mean - grand)² = 56.2083 (5 df), SS judges = 6 Σ(...)² =
/// 97.4583 (3 df), SS total 168.9583, SS residual 15.2917 (15 df), so
/// BMS = 11.2417, JMS = 32.4861, EMS = 1.01944, WMS = (97.4583 +
/// 15.2917) / 18 = 6.26389: the published 11.24, 32.49, 1.02, 6.26.
#[test]
fn mean_squares_of_shrout_and_fleiss_table_2() {
    let m = MeanSquares::new(&shrout_fleiss()).unwrap();
    close("BMS", m.bms, 56.208_333_333_333_33 / 5.0, 1e-12);
    close("JMS", m.jms, 97.458_333_333_333_33 / 3.0, 1e-12);
    close("EMS", m.ems, 15.291_666_666_666_67 / 15.0, 1e-12);
    close("WMS", m.wms, 112.75 / 18.0, 1e-12);
    assert_eq!((m.n, m.k), (6, 4));
}

/// ICC(2,1) = (BMS - EMS) / (BMS + 3 EMS + 4 (JMS - EMS) / 6) =
/// 10.222222 / 35.277778 = 0.289764 (published 0.29). McGraw and Wong's
/// interval (case 2A) by hand: Fj = JMS / EMS = 31.866485, c = n (1 +
/// (k - 1) ICC) - k ICC = 10.056693, Satterthwaite v = (n - 1)(k - 1)
/// (k ICC Fj + c)² / ((n - 1) k² ICC² Fj² + c²) = 4.785144; with the F
/// quantiles F*_U = F_{0.975}(5, v) = 7.498628 and F*_L = F_{0.975}(v, 5) =
/// 7.190737 (mpmath, 30 digits) and D = k JMS + (kn - k - n) EMS, lower =
/// n (BMS - F*_U EMS) / (F*_U D + n BMS) = 0.0187865 and upper =
/// n (F*_L BMS - EMS) / (D + n F*_L BMS) = 0.761084. F = BMS / EMS =
/// 11.027248 on (5, 15), p = 1.345665e-4. R psych's ICC() on this table
/// prints 0.29 [0.019, 0.76], F 11.0, p 0.00013.
#[test]
fn icc_a1_of_shrout_and_fleiss_table_2() {
    let i = icc_across_tasks(&shrout_fleiss(), 0.05).unwrap();
    close(
        "ICC(2,1)",
        i.icc,
        10.222_222_222_222_222 / 35.277_777_777_777_78,
        1e-12,
    );
    assert_eq!(format!("{:.2}", i.icc), "0.29");
    close("F", i.f, 11.027_247_956_403_27, 1e-9);
    assert_eq!((i.df1, i.df2), (5.0, 15.0));
    close("p", i.p, 1.345_665_164_843_369e-4, 1e-12);
    close("CI low", i.ci_low, 0.018_786_513_374_712, 1e-8);
    close("CI high", i.ci_high, 0.761_084_369_648_953, 1e-8);
    assert_eq!(
        (format!("{:.3}", i.ci_low), format!("{:.2}", i.ci_high)),
        ("0.019".into(), "0.76".into())
    );
    assert_eq!((i.n, i.k), (6, 4));
}

/// ICC(3,1) = (BMS - EMS) / (BMS + 3 EMS) = 10.222222 / 14.3 = 0.714841
/// (published 0.71); F = 11.027248, F_L = F / F_{0.975}(5, 15) = F /
/// 3.576415 = 3.083324, F_U = F F_{0.975}(15, 5) = F x 6.427728 = 70.880152,
/// bounds (F - 1) / (F + 3) = 0.342465 and 0.945858 (psych: 0.342, 0.95).
/// ICC(1,1) = (BMS - WMS) / (BMS + 3 WMS) = 4.977778 / 30.033333 =
/// 0.165742 (published 0.17); F = BMS / WMS = 1.794678, F_{0.975}(5, 18) =
/// 3.381968, F_{0.975}(18, 5) = 6.361883: bounds -0.132932 and 0.722560
/// (psych: -0.133, 0.72).
#[test]
fn icc_c1_and_icc_1_of_shrout_and_fleiss_table_2() {
    let m = MeanSquares::new(&shrout_fleiss()).unwrap();
    let c = m.icc_consistency(0.05);
    close("ICC(3,1)", c.icc, 10.222_222_222_222_222 / 14.3, 1e-12);
    assert_eq!(format!("{:.2}", c.icc), "0.71");
    close("ICC(3,1) low", c.ci[0], 0.342_464_765_033_925, 1e-8);
    close("ICC(3,1) high", c.ci[1], 0.945_858_259_955_360, 1e-8);
    let o = m.icc_one_way(0.05);
    close(
        "ICC(1,1)",
        o.icc,
        4.977_777_777_777_778 / 30.033_333_333_333_33,
        1e-12,
    );
    assert_eq!(format!("{:.2}", o.icc), "0.17");
    close("ICC(1,1) low", o.ci[0], -0.132_932_324_874_751, 1e-8);
    close("ICC(1,1) high", o.ci[1], 0.722_560_062_328_121, 1e-8);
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
    assert!(MeanSquares::new(&[vec![1.0, 2.0], vec![3.0]]).is_err());
}
