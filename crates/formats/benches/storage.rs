//! Writing a wide `.sto` as every stage does (OpenSim's `%16.8lf`): a
//! muscle analysis table of 520 columns by 100 frames, against the same
//! values through `core::fmt` (`{:>16.8}`), the baseline in the same run.

use criterion::{criterion_group, criterion_main, Criterion};
use msk_formats::storage::write_storage_to;
use msk_formats::{Table, WriteOptions};
use std::fmt::Write as _;
use std::hint::black_box;

const COLUMNS: usize = 520;
const FRAMES: usize = 100;

/// Values of a muscle analysis' size: lengths, forces, zeros, negatives.
fn table() -> Table {
    let labels = (0..COLUMNS).map(|j| format!("muscle_{j}")).collect();
    let mut t = Table::new("MuscleAnalysis", labels);
    for i in 0..FRAMES {
        t.time.push(i as f64 * 0.01);
        for j in 0..COLUMNS {
            let phase = (i as f64 * 0.05 + j as f64 * 0.37).sin();
            let value = match j % 4 {
                0 => 0.1 + 0.05 * phase,
                1 => 850.0 * phase,
                2 => 0.0,
                _ => -3.2e-4 * phase,
            };
            t.data.push(value);
        }
    }
    t
}

fn bench_write(c: &mut Criterion) {
    let t = table();
    let options = WriteOptions::default();
    let mut out = Vec::with_capacity(16 * COLUMNS * FRAMES * 2);
    c.bench_function("sto write 520x100 fixed 8 decimals", |b| {
        b.iter(|| {
            out.clear();
            write_storage_to(&mut out, black_box(&t), &options).expect("in memory");
            out.len()
        })
    });
    let mut text = String::with_capacity(16 * COLUMNS * FRAMES * 2);
    c.bench_function("baseline core::fmt 520x100 {:>16.8}", |b| {
        b.iter(|| {
            text.clear();
            for (i, row) in t.data.chunks(COLUMNS).enumerate() {
                let _ = write!(text, "{:>16.8}", t.time[i]);
                for v in row {
                    text.push('\t');
                    let _ = write!(text, "{:>16.8}", black_box(*v));
                }
                text.push('\n');
            }
            text.len()
        })
    });
}

criterion_group!(benches, bench_write);
criterion_main!(benches);
