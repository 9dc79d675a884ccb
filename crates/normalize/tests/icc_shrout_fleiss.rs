//! The single-measure ICCs and their mean squares on Shrout and Fleiss'
//! (1979) table 2, against hand computation, the published values and R
//! psych's `ICC()`.

use msk_normalize::icc::{icc_a1, MeanSquares};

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

/// The same table as judges' columns, the layout of [`icc_a1`].
fn judges() -> Vec<Vec<f64>> {
    let t = shrout_fleiss();
    (0..4).map(|j| t.iter().map(|r| r[j]).collect()).collect()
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
/// 15.2917) / 18 = 6.26389: the published 11.24, 32.49, 1.02, 6.26. The
/// judges' layout gives the same mean squares.
#[test]
fn mean_squares_of_shrout_and_fleiss_table_2() {
    let m = MeanSquares::new(&shrout_fleiss()).unwrap();
    close("BMS", m.bms, 56.208_333_333_333_33 / 5.0, 1e-12);
    close("JMS", m.jms, 97.458_333_333_333_33 / 3.0, 1e-12);
    close("EMS", m.ems, 15.291_666_666_666_67 / 15.0, 1e-12);
    close("WMS", m.wms, 112.75 / 18.0, 1e-12);
    assert_eq!((m.n, m.k), (6, 4));
    let c = MeanSquares::of_raters(&judges()).unwrap();
    for (what, a, b) in [
        ("BMS", c.bms, m.bms),
        ("JMS", c.jms, m.jms),
        ("EMS", c.ems, m.ems),
        ("WMS", c.wms, m.wms),
    ] {
        close(what, a, b, 1e-12);
    }
    assert_eq!((c.n, c.k), (6, 4));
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
    let by_targets = MeanSquares::new(&shrout_fleiss())
        .unwrap()
        .icc_absolute(0.05)
        .unwrap();
    for i in [icc_a1(&judges(), 0.05).unwrap(), by_targets] {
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
fn degenerate_tables_are_errors_not_panics() {
    assert!(MeanSquares::new(&[vec![1.0, 2.0], vec![3.0]]).is_err());
    assert!(MeanSquares::new(&[vec![1.0, 2.0]]).is_err());
    assert!(MeanSquares::new(&[vec![1.0, f64::NAN], vec![3.0, 4.0]]).is_err());
    assert!(MeanSquares::of_raters(&[vec![1.0, 2.0], vec![3.0]]).is_err());
    assert!(MeanSquares::of_raters(&[vec![1.0, 2.0]]).is_err());
    assert!(icc_a1(&[vec![1.0, 2.0], vec![1.0, 2.0]], 1.5).is_err());
    assert!(icc_a1(&[vec![3.0, 3.0], vec![3.0, 3.0]], 0.05).is_err());
}
