//! The dense Cholesky factorisation at IK's size on the 520-muscle spine
//! model (117 rows) and at gait2392's (about 30), against the plain
//! row-by-row loop it replaced (the baseline, measured in the same run):
//! `dense::cholesky` runs four rows' sums side by side and gives the same
//! factor to the bit (`dense::tests::interleaved_rows_factor_to_the_bit`).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use msk_mechanics::dense::cholesky;
// The row-by-row factorisation (baseline).
use msk_test_support::matrices::cholesky_rows;
use std::hint::black_box;

/// A symmetric positive definite `n x n` matrix, `M M^T + 0.1 I`.
fn spd(n: usize) -> Vec<f64> {
    msk_test_support::matrices::random_spd(n, 12345)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("cholesky");
    for n in [30, 117] {
        let a = spd(n);
        let mut w = a.clone();
        g.bench_function(BenchmarkId::new("rows_baseline", n), |b| {
            b.iter(|| {
                w.copy_from_slice(&a);
                black_box(cholesky_rows(black_box(&mut w), n))
            })
        });
        g.bench_function(BenchmarkId::new("interleaved", n), |b| {
            b.iter(|| {
                w.copy_from_slice(&a);
                black_box(cholesky(black_box(&mut w), n))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
