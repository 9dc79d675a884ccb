//! The two distributions the tests need, Student's t and Fisher's F, as thin
//! wrappers over `statrs`. They exist so that a NaN statistic or an invalid
//! degree of freedom (which degenerate data can produce) yields a NaN p-value
//! instead of the panic `statrs` raises inside `beta_reg` and `inverse_cdf`.
//! Accuracy against SciPy is checked in `tests/against_scipy.rs`.

use statrs::distribution::{ContinuousCDF, FisherSnedecor, StudentsT};

/// Two-sided p-value of Student's t statistic with `df` degrees of freedom.
pub fn t_two_sided_p(t: f64, df: f64) -> f64 {
    match StudentsT::new(0.0, 1.0, df) {
        // The upper tail of |t| avoids the cancellation of 1 - cdf.
        Ok(dist) if !t.is_nan() => 2.0 * dist.sf(t.abs()),
        _ => f64::NAN,
    }
}

/// Survival function P(F > f) of Fisher's F distribution.
pub fn f_sf(f: f64, d1: f64, d2: f64) -> f64 {
    match FisherSnedecor::new(d1, d2) {
        Ok(dist) if !f.is_nan() => dist.sf(f),
        _ => f64::NAN,
    }
}

/// Quantile of Fisher's F distribution: the f with P(F <= f) = q, 0 < q < 1.
pub fn f_ppf(q: f64, d1: f64, d2: f64) -> f64 {
    match FisherSnedecor::new(d1, d2) {
        Ok(dist) if q > 0.0 && q < 1.0 => dist.inverse_cdf(q),
        _ => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn f_ppf_inverts_f_sf() {
        for &(d1, d2) in &[(1.0, 9.0), (7.0, 21.0), (3.3, 40.7)] {
            let f = f_ppf(0.975, d1, d2);
            assert!((1.0 - f_sf(f, d1, d2) - 0.975).abs() < 1e-13);
        }
    }

    #[test]
    fn t_with_one_df_is_cauchy() {
        // Two-sided Cauchy tail: 1 - 2 atan(t) / pi.
        for &t in &[0.3, 1.0, 4.0] {
            let p = 1.0 - 2.0 * f64::atan(t) / PI;
            assert!((t_two_sided_p(t, 1.0) - p).abs() < 1e-14);
        }
    }

    #[test]
    fn f_with_one_and_df_is_t_squared() {
        // F(1, df) is the square of t(df): P(F > t^2) = P(|T| > t).
        for &(t, df) in &[(0.5, 3.0), (2.0, 10.0), (6.0, 25.0)] {
            let diff = f_sf(t * t, 1.0, df) - t_two_sided_p(t, df);
            assert!(diff.abs() < 1e-14, "t = {t}, df = {df}: {diff:e}");
        }
    }

    #[test]
    fn degenerate_arguments_give_nan_not_a_panic() {
        assert!(t_two_sided_p(f64::NAN, 5.0).is_nan());
        assert!(t_two_sided_p(1.0, 0.0).is_nan());
        assert!(f_sf(f64::NAN, 1.0, 5.0).is_nan());
        assert!(f_sf(2.0, 1.0, -1.0).is_nan());
        assert!(f_ppf(1.0, 1.0, 5.0).is_nan());
        assert!(f_ppf(0.9, f64::NAN, 5.0).is_nan());
    }

    #[test]
    fn infinite_statistics_have_zero_p() {
        assert_eq!(t_two_sided_p(f64::INFINITY, 5.0), 0.0);
        assert_eq!(f_sf(f64::INFINITY, 2.0, 5.0), 0.0);
    }
}
