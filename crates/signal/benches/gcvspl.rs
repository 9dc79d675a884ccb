//! GCVSPL interpolation benchmarks, the two fits OpenSim makes on load:
//! the 18 ground-reaction columns of subject01_walk1_grf.mot (9009 rows,
//! degree 3, as ExternalForce splines them) and 30 coordinate columns of
//! 1000 frames (degree 5, as GCVSplineSet splines coordinates).

use criterion::{criterion_group, criterion_main, Criterion};
use msk_formats::read_storage;
use msk_signal::gcvspl::GcvSplineSet;
use msk_test_support::reference::reference_file;
use std::hint::black_box;

fn columns(data: &[f64], rows: usize, n_columns: usize) -> Vec<Vec<f64>> {
    (0..n_columns)
        .map(|j| (0..rows).map(|i| data[i * n_columns + j]).collect())
        .collect()
}

fn bench_grf(c: &mut Criterion) {
    let Some(path) = reference_file(
        "gcvspl bench",
        "opensim-core/inversedynamics/subject01_walk1_grf.mot",
    ) else {
        return;
    };
    let table = read_storage(&path).expect("GRF file");
    let cols = columns(&table.data, table.time.len(), table.labels.len());
    c.bench_function("gcvspl interpolate grf 18x9009 degree 3", |b| {
        b.iter(|| {
            GcvSplineSet::interpolate(3, black_box(&table.time), cols.iter().map(Vec::as_slice))
                .expect("fit")
        })
    });
}

fn bench_coordinates(c: &mut Criterion) {
    // Smooth motions with a little measurement-like ripple, 100 Hz.
    let time: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
    let cols: Vec<Vec<f64>> = (0..30)
        .map(|j| {
            let f = 1.0 + 0.1 * j as f64;
            time.iter()
                .map(|&t| (f * t).sin() + 0.01 * (37.0 * t + j as f64).cos())
                .collect()
        })
        .collect();
    c.bench_function("gcvspl interpolate coordinates 30x1000 degree 5", |b| {
        b.iter(|| {
            GcvSplineSet::interpolate(5, black_box(&time), cols.iter().map(Vec::as_slice))
                .expect("fit")
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench_grf, bench_coordinates
}
criterion_main!(benches);
