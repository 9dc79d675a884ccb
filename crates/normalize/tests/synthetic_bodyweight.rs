//! Acceptance 2: synthetic forces y = a x + b and y = a x^b with noise for
//! 11 body weights (50 to 100 kg): the fits recover a and b, BWON and BWPCN
//! pass the correlation test, BWDN and SDN fail where the intercept is
//! large, with the signs of tables C.1 to C.5 (negative r for BWDN when
//! standing, b > 0; positive r in flexion, b < 0).

use msk_normalize::bodyweight::{normalize_and_test, Method};
use msk_normalize::fit::{power_fit, power_fit_loglog};
use msk_normalize::stats::linregress;

/// Body weights in newtons, 50 to 100 kg in steps of 5 kg (g = 9.8, as the
/// thesis's 490 to 980 N).
fn body_weights() -> Vec<f64> {
    (0..11).map(|i| 9.8 * (50.0 + 5.0 * i as f64)).collect()
}

/// Deterministic standard normal deviates (splitmix64 + Box-Muller).
fn noise(seed: u64, n: usize) -> Vec<f64> {
    let mut s = seed;
    let mut uniform = || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let (u1, u2) = (uniform().max(1e-300), uniform());
            (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        })
        .collect()
}

fn linear_forces(a: f64, b: f64, sd: f64, seed: u64) -> Vec<f64> {
    body_weights()
        .iter()
        .zip(noise(seed, 11))
        .map(|(x, e)| a * x + b + sd * e)
        .collect()
}

#[test]
fn linear_fit_recovers_slope_and_intercept() {
    let x = body_weights();
    for (seed, (a, b)) in [(1, (0.9, 350.0)), (2, (2.1, -300.0)), (3, (3.4, -590.0))] {
        let y = linear_forces(a, b, 3.0, seed);
        let f = linregress(&x, &y).unwrap();
        assert!((f.slope - a).abs() < 0.03, "a = {a}: fitted {}", f.slope);
        assert!(
            (f.intercept - b).abs() < 25.0,
            "b = {b}: fitted {}",
            f.intercept
        );
        assert!(f.r_squared > 0.99 && f.p < 0.05);
    }
}

#[test]
fn power_fits_recover_coefficient_and_exponent() {
    let x = body_weights();
    let (a, b) = (0.31, 1.21);
    let y: Vec<f64> = x
        .iter()
        .zip(noise(7, 11))
        .map(|(x, e)| a * x.powf(b) + 3.0 * e)
        .collect();
    let f = power_fit(&x, &y).unwrap();
    assert!((f.b - b).abs() < 0.02, "b fitted {}", f.b);
    assert!((f.a / a - 1.0).abs() < 0.15, "a fitted {}", f.a);
    assert!(f.r_squared > 0.99 && f.p < 0.05);
    let l = power_fit_loglog(&x, &y).unwrap();
    assert!((l.b - b).abs() < 0.02, "log-log b fitted {}", l.b);
}

#[test]
fn bwdn_fails_and_offset_normalizations_pass_with_a_large_intercept() {
    let x = body_weights();
    // Standing forces (SDN's divisor): y = 0.55 x + 120 + noise.
    let standing = linear_forces(0.55, 120.0, 2.0, 11);
    // Standing: positive intercept, BWDN over-corrects (negative r, Flex 0 of C.1).
    let stand = normalize_and_test(Method::Bwdn, &x, &standing, None).unwrap();
    assert!(!stand.success && stand.correlation.r < -0.8, "{stand:?}");
    // Flexion: negative intercept, BWDN and SDN leave a positive correlation.
    for (seed, (a, b)) in [(21, (2.1, -300.0)), (22, (3.0, -560.0))] {
        let y = linear_forces(a, b, 3.0, seed);
        let bwdn = normalize_and_test(Method::Bwdn, &x, &y, None).unwrap();
        assert!(!bwdn.success && bwdn.correlation.r > 0.9, "BWDN {bwdn:?}");
        let sdn = normalize_and_test(Method::Sdn, &x, &y, Some(&standing)).unwrap();
        assert!(!sdn.success && sdn.correlation.r > 0.9, "SDN {sdn:?}");
        let bwon = normalize_and_test(Method::Bwon, &x, &y, None).unwrap();
        assert!(bwon.success, "BWON {bwon:?}");
        assert!((bwon.coefficient.unwrap() - b).abs() < 25.0);
        let bwpcn = normalize_and_test(Method::Bwpcn, &x, &y, None).unwrap();
        assert!(bwpcn.success, "BWPCN {bwpcn:?}");
        let loglog = normalize_and_test(Method::BwpcnLogLog, &x, &y, None).unwrap();
        assert!(loglog.success, "BWPCN log-log {loglog:?}");
        // The raw forces are correlated with body weight (r = 1.00 in C.1).
        let raw = normalize_and_test(Method::Raw, &x, &y, None).unwrap();
        assert!(raw.correlation.r > 0.99 && !raw.success);
    }
}

#[test]
fn bwdn_passes_when_there_is_no_intercept() {
    // y = a x: division is the right model (the Flex 70-90 deg L4L5 case of C.4).
    let x = body_weights();
    let y = linear_forces(2.5, 0.0, 3.0, 31);
    assert!(
        normalize_and_test(Method::Bwdn, &x, &y, None)
            .unwrap()
            .success
    );
}

#[test]
fn bwpcn_passes_on_power_law_forces_where_bwdn_fails() {
    let x = body_weights();
    let y: Vec<f64> = x
        .iter()
        .zip(noise(41, 11))
        .map(|(x, e)| 0.31 * x.powf(1.21) + 3.0 * e)
        .collect();
    assert!(
        !normalize_and_test(Method::Bwdn, &x, &y, None)
            .unwrap()
            .success
    );
    assert!(
        normalize_and_test(Method::Bwpcn, &x, &y, None)
            .unwrap()
            .success
    );
    assert!(
        normalize_and_test(Method::BwpcnLogLog, &x, &y, None)
            .unwrap()
            .success
    );
}
