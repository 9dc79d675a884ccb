//! `GcvSplineSet` fits several columns at once in SIMD-friendly lanes with
//! their own search states; each column must come out bit for bit as the
//! one-column `Fitter` (the port checked against Simbody in
//! gcvspl_simbody_golden.rs) fits it: coefficients and all six statistics.
//! Checked on OpenSim's own data: ground reactions (degree 3, as
//! ExternalForce splines them) and IK coordinates (degree 5, as
//! GCVSplineSet splines them), in every fit mode.

use msk_formats::read_storage;
use msk_signal::gcvspl::{FitMode, Fitter, GcvSplineSet};
use msk_test_support::reference::reference_file;

fn columns(data: &[f64], rows: usize, n_columns: usize) -> Vec<Vec<f64>> {
    (0..n_columns)
        .map(|j| (0..rows).map(|i| data[i * n_columns + j]).collect())
        .collect()
}

fn bits(stats: &msk_signal::gcvspl::FitStats) -> [u64; 6] {
    [
        stats.gcv,
        stats.mean_squared_residual,
        stats.residual_dof,
        stats.smoothing_parameter,
        stats.true_mse,
        stats.error_variance,
    ]
    .map(f64::to_bits)
}

/// Fit `cols` as a set and one by one; count columns whose search ended
/// off GCVSPL's floor `p = 0` (so a real golden-section search ran).
fn check(label: &str, degree: usize, time: &[f64], cols: &[Vec<f64>], mode: FitMode) -> usize {
    let set = GcvSplineSet::fit(degree, time, cols.iter().map(Vec::as_slice), mode).expect("set");
    assert_eq!(set.len(), cols.len());
    let mut fitter = Fitter::new(degree, time, None).expect("fitter");
    let mut searched = 0;
    for (j, (y, spline)) in cols.iter().zip(set.splines()).enumerate() {
        let single = fitter.fit(y, mode).expect("single");
        assert_eq!(
            bits(single.stats()),
            bits(spline.stats()),
            "{label} degree {degree} {mode:?} column {j}: statistics differ"
        );
        let same = single
            .coefficients()
            .iter()
            .zip(spline.coefficients())
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(
            same,
            "{label} degree {degree} {mode:?} column {j}: coefficients differ"
        );
        if single.stats().smoothing_parameter > 0.0 {
            searched += 1;
        }
    }
    searched
}

#[test]
fn ground_reaction_columns_interpolate_as_single_fits() {
    let Some(path) = reference_file(
        "ground_reaction_columns_interpolate_as_single_fits",
        "opensim-core/inversedynamics/subject01_walk1_grf.mot",
    ) else {
        return;
    };
    let table = read_storage(&path).expect("GRF file");
    // The first 1500 of 9009 rows keep the debug-build test short; all 18
    // columns, so constant, zero and active columns are all included.
    let rows = 1500;
    let cols = columns(&table.data, rows, table.labels.len());
    let searched = check(
        "grf",
        3,
        &table.time[..rows],
        &cols,
        FitMode::ErrorVariance(0.0),
    );
    println!(
        "grf: {searched} of {} columns ended above p = 0",
        cols.len()
    );
    assert!(
        searched > 0,
        "no column exercised the golden-section search"
    );
}

#[test]
fn coordinate_columns_fit_as_single_fits_in_every_mode() {
    let Some(path) = reference_file(
        "coordinate_columns_fit_as_single_fits_in_every_mode",
        "opensim-core/inversedynamics/subject01_walk1_ik.mot",
    ) else {
        return;
    };
    let table = read_storage(&path).expect("IK file");
    let cols = columns(&table.data, table.time.len(), table.labels.len());
    for (degree, mode) in [
        (5, FitMode::ErrorVariance(0.0)),
        (3, FitMode::ErrorVariance(0.0)),
        (7, FitMode::ErrorVariance(0.0)),
        (1, FitMode::ErrorVariance(0.0)),
        (5, FitMode::Gcv),
        (5, FitMode::DegreesOfFreedom(20.0)),
        (3, FitMode::SmoothingParameter(1e-6)),
    ] {
        let searched = check("ik", degree, &table.time, &cols, mode);
        println!("ik degree {degree} {mode:?}: {searched} columns ended above p = 0");
    }
}

#[test]
fn fewer_columns_than_lanes_and_one_column() {
    let x: Vec<f64> = (0..50).map(|i| i as f64 * 0.02).collect();
    let cols: Vec<Vec<f64>> = (0..3)
        .map(|j| x.iter().map(|&t| (3.0 * t + j as f64).sin()).collect())
        .collect();
    for n in [1, 3] {
        check("synthetic", 5, &x, &cols[..n], FitMode::ErrorVariance(0.0));
        check("synthetic", 3, &x, &cols[..n], FitMode::Gcv);
    }
}
