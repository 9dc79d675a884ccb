//! Every statistic against SciPy / pingouin / NumPy on the fixed data in
//! tests/data (produced by tools/normalize_expected/generate.py).
//!
//! Tolerance: 1e-10 on statistics and 1e-8 on p-values, relative for
//! magnitudes above 1 (|got - want| <= tol * max(1, |want|)).

use msk_normalize::bodyweight::{normalize_and_test, Method};
use msk_normalize::dtw::dtw;
use msk_normalize::fit::{power_fit, power_fit_loglog};
use msk_normalize::icc::icc_a1;
use msk_normalize::io::{read_table, DataTable};
use msk_normalize::stats::{linregress, pearson, trend_through_origin};
use msk_normalize::timenorm::resample;
use msk_normalize::xcorr::{xcorr_coeff, xcorr_peak};
use serde_json::Value;
use std::path::PathBuf;

const STAT: f64 = 1e-10;
const PVAL: f64 = 1e-8;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn expected() -> Value {
    let text = std::fs::read_to_string(data("expected.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn table(name: &str) -> DataTable {
    read_table(&data(name)).unwrap()
}

fn col(t: &DataTable, name: &str) -> Vec<f64> {
    t.column(name)
        .unwrap()
        .iter()
        .cloned()
        .filter(|v| !v.is_nan())
        .collect()
}

/// Asserts closeness and returns the scaled deviation, for the summary line.
fn close(what: &str, got: f64, want: &Value, tol: f64) -> f64 {
    let want = want
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: expected value missing"));
    let dev = (got - want).abs() / want.abs().max(1.0);
    assert!(
        dev <= tol,
        "{what}: got {got:e}, SciPy {want:e}, deviation {dev:e} > {tol:e}"
    );
    dev
}

#[test]
fn pearson_and_linregress_match_scipy() {
    let e = expected();
    let bw = table("bodyweight.csv");
    let pairs = table("pairs.csv");
    let mut cases: Vec<(String, Vec<f64>, Vec<f64>, &Value)> = Vec::new();
    for c in ["standing", "linear", "power", "weak"] {
        cases.push((c.into(), col(&bw, "bw"), col(&bw, c), &e["bodyweight"][c]));
    }
    cases.push((
        "n3".into(),
        col(&pairs, "x3"),
        col(&pairs, "y3"),
        &e["pairs"]["n3"],
    ));
    cases.push((
        "neg".into(),
        col(&pairs, "x8"),
        col(&pairs, "yneg"),
        &e["pairs"]["neg"],
    ));
    cases.push((
        "null".into(),
        col(&pairs, "x8"),
        col(&pairs, "ynull"),
        &e["pairs"]["null"],
    ));
    let (mut ds, mut dp) = (0.0_f64, 0.0_f64);
    for (name, x, y, want) in &cases {
        let p = pearson(x, y).unwrap();
        ds = ds.max(close(
            &format!("{name} r"),
            p.r,
            &want["pearson"]["r"],
            STAT,
        ));
        dp = dp.max(close(
            &format!("{name} p"),
            p.p,
            &want["pearson"]["p"],
            PVAL,
        ));
        let l = linregress(x, y).unwrap();
        let w = &want["linregress"];
        ds = ds.max(close(&format!("{name} slope"), l.slope, &w["slope"], STAT));
        ds = ds.max(close(
            &format!("{name} intercept"),
            l.intercept,
            &w["intercept"],
            STAT,
        ));
        ds = ds.max(close(&format!("{name} r"), l.r, &w["r"], STAT));
        ds = ds.max(close(
            &format!("{name} stderr"),
            l.slope_stderr,
            &w["slope_stderr"],
            STAT,
        ));
        ds = ds.max(close(
            &format!("{name} intercept stderr"),
            l.intercept_stderr,
            &w["intercept_stderr"],
            STAT,
        ));
        dp = dp.max(close(&format!("{name} regression p"), l.p, &w["p"], PVAL));
    }
    eprintln!("pearson/linregress: max deviation {ds:.2e} (statistics), {dp:.2e} (p-values)");
}

#[test]
fn power_fits_match_curve_fit_and_loglog() {
    let e = expected();
    let bw = table("bodyweight.csv");
    let x = col(&bw, "bw");
    let (mut ds, mut dp, mut dse) = (0.0_f64, 0.0_f64, 0.0_f64);
    for c in ["standing", "linear", "power", "weak"] {
        let w = &e["bodyweight"][c]["power"];
        let y = col(&bw, c);
        let f = power_fit(&x, &y).unwrap();
        ds = ds.max(close(&format!("{c} a"), f.a, &w["a"], STAT));
        ds = ds.max(close(&format!("{c} b"), f.b, &w["b"], STAT));
        // curve_fit's own stopping point, about 1e-9 from the optimum (README).
        dse = dse.max(close(
            &format!("{c} curve_fit a"),
            f.a,
            &w["curve_fit_a"],
            1e-7,
        ));
        dse = dse.max(close(
            &format!("{c} curve_fit b"),
            f.b,
            &w["curve_fit_b"],
            1e-7,
        ));
        ds = ds.max(close(
            &format!("{c} R2"),
            f.r_squared,
            &w["r_squared"],
            STAT,
        ));
        ds = ds.max(close(&format!("{c} F"), f.f, &w["f"], STAT));
        dp = dp.max(close(&format!("{c} p"), f.p, &w["p"], PVAL));
        // curve_fit's pcov comes from an SVD of the badly scaled (a, b)
        // Jacobian; agreement there is limited by SciPy's side.
        dse = dse.max(close(
            &format!("{c} a stderr"),
            f.a_stderr,
            &w["a_stderr"],
            1e-6,
        ));
        dse = dse.max(close(
            &format!("{c} b stderr"),
            f.b_stderr,
            &w["b_stderr"],
            1e-6,
        ));
        let l = power_fit_loglog(&x, &y).unwrap();
        ds = ds.max(close(&format!("{c} loglog a"), l.a, &w["loglog_a"], STAT));
        ds = ds.max(close(&format!("{c} loglog b"), l.b, &w["loglog_b"], STAT));
        ds = ds.max(close(
            &format!("{c} loglog R2"),
            l.r_squared,
            &w["loglog_r_squared"],
            STAT,
        ));
        dp = dp.max(close(&format!("{c} loglog p"), l.p, &w["loglog_p"], PVAL));
    }
    eprintln!(
        "power fits: max deviation {ds:.2e} (coefficients vs polished optimum, R2, F), {dp:.2e} (p), {dse:.2e} (vs curve_fit's raw a, b and pcov stderr)"
    );
}

#[test]
fn normalizations_and_their_correlation_tests_match() {
    let e = expected();
    let bw = table("bodyweight.csv");
    let x = col(&bw, "bw");
    let standing = col(&bw, "standing");
    let (mut ds, mut dp) = (0.0_f64, 0.0_f64);
    for c in ["standing", "linear", "power", "weak"] {
        let y = col(&bw, c);
        let w = &e["bodyweight"][c]["normalization"];
        for m in [
            Method::Raw,
            Method::Bwdn,
            Method::Sdn,
            Method::Bwon,
            Method::Bwpcn,
            Method::BwpcnLogLog,
        ] {
            let want = &w[m.name()];
            let got = normalize_and_test(m, &x, &y, Some(&standing));
            if want.is_null() {
                // SDN of the standing force itself: constant, N/A in table C.1.
                assert!(got.is_err(), "{c} {}: expected N/A", m.name());
                continue;
            }
            let o = got.unwrap();
            let what = format!("{c} {}", m.name());
            ds = ds.max(close(
                &format!("{what} r"),
                o.correlation.r,
                &want["r"],
                STAT,
            ));
            dp = dp.max(close(
                &format!("{what} p"),
                o.correlation.p,
                &want["p"],
                PVAL,
            ));
            assert_eq!(o.success, want["p"].as_f64().unwrap() >= 0.05, "{what}");
        }
        close(
            &format!("{c} BWON b"),
            normalize_and_test(Method::Bwon, &x, &y, None)
                .unwrap()
                .coefficient
                .unwrap(),
            &w["bwon_b"],
            STAT,
        );
    }
    eprintln!("normalization tests: max deviation {ds:.2e} (r), {dp:.2e} (p)");
}

#[test]
fn icc_matches_pingouin() {
    let e = expected();
    let t = table("icc.csv");
    let raters: Vec<Vec<f64>> = t.columns.clone();
    let i = icc_a1(&raters, 0.05).unwrap();
    let w = &e["icc"];
    let mut ds = close("ICC", i.icc, &w["icc"], STAT);
    ds = ds.max(close("ICC F", i.f, &w["f"], STAT));
    ds = ds.max(close("ICC CI low", i.ci_low, &w["ci_low"], STAT));
    ds = ds.max(close("ICC CI high", i.ci_high, &w["ci_high"], STAT));
    assert_eq!(i.df1, w["df1"].as_f64().unwrap());
    assert_eq!(i.df2, w["df2"].as_f64().unwrap());
    let dp = close("ICC p", i.p, &w["p"], PVAL);
    // pingouin's own (rounded) interval, to its two decimals.
    close(
        "pingouin CI low",
        (i.ci_low * 100.0).round() / 100.0,
        &w["pingouin_ci95"][0],
        1e-12,
    );
    close(
        "pingouin CI high",
        (i.ci_high * 100.0).round() / 100.0,
        &w["pingouin_ci95"][1],
        1e-12,
    );
    eprintln!("ICC(A,1): max deviation {ds:.2e} (ICC, F, CI), {dp:.2e} (p)");
}

#[test]
fn trend_matches_least_squares_through_origin() {
    let e = expected();
    let t = table("trend.csv");
    let r = trend_through_origin(&col(&t, "approach2"), &col(&t, "approach4")).unwrap();
    let w = &e["trend"];
    let mut ds = close("slope", r.slope, &w["slope"], STAT);
    ds = ds.max(close(
        "slope stderr",
        r.slope_stderr,
        &w["slope_stderr"],
        STAT,
    ));
    ds = ds.max(close("t", r.t_vs_one, &w["t_vs_one"], STAT));
    ds = ds.max(close("R2", r.r_squared, &w["r_squared"], STAT));
    let dp = close("p vs 1", r.p_vs_one, &w["p_vs_one"], PVAL);
    eprintln!("trend: max deviation {ds:.2e}, p {dp:.2e}");
}

#[test]
fn xcorr_dtw_and_timenorm_match_numpy() {
    let e = expected();
    let t = table("xcorr.csv");
    let (x, y) = (col(&t, "implant"), col(&t, "model"));
    let c = xcorr_coeff(&x, &y).unwrap();
    let want = e["xcorr"]["coefficients"].as_array().unwrap();
    assert_eq!(c.len(), want.len());
    let mut ds = 0.0_f64;
    for (k, (g, w)) in c.iter().zip(want).enumerate() {
        ds = ds.max(close(&format!("xcorr lag index {k}"), *g, w, STAT));
    }
    let p = xcorr_peak(&x, &y, None).unwrap();
    ds = ds.max(close(
        "xcorr peak",
        p.coefficient,
        &e["xcorr"]["peak"],
        STAT,
    ));
    assert_eq!(p.lag as i64, e["xcorr"]["lag"].as_i64().unwrap());

    let xs: Vec<f64> = x.iter().step_by(3).cloned().collect();
    let ys: Vec<f64> = y.iter().step_by(2).cloned().collect();
    ds = ds.max(close(
        "DTW distance",
        dtw(&xs, &ys).unwrap().distance,
        &e["dtw"]["distance"],
        STAT,
    ));

    let tn = table("timenorm.csv");
    let w = &e["timenorm"];
    let r = resample(
        &col(&tn, "time"),
        &col(&tn, "force"),
        w["start"].as_f64().unwrap(),
        w["end"].as_f64().unwrap(),
        101,
    )
    .unwrap();
    for (i, (g, w)) in r.iter().zip(w["values"].as_array().unwrap()).enumerate() {
        ds = ds.max(close(&format!("timenorm point {i}"), *g, w, STAT));
    }
    eprintln!("xcorr, DTW, time normalization: max deviation {ds:.2e}");
}
