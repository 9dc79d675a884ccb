//! Per-frame static-optimization solve time on synthetic problems shaped
//! like the project's models: clarabel vs the structured interior point.
//!
//! - `cyclist`: 520 muscles spanning 3-30 of 117 coordinates (spine
//!   muscles cross many joints), plus 30 reserves;
//! - `gait2392`: 92 muscles spanning 1-6 of 30 coordinates, plus 30
//!   reserves (the gait2392_so_jra residual set);
//! - `scaling`: 100-800 muscles on 117 coordinates.
//!
//! Each iteration solves the next of 16 frames (values perturbed by a few
//! percent, as between consecutive frames of a trial); the pattern and the
//! workspaces are set up once, as the CLI does.

#![allow(clippy::needless_range_loop)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use msk_so::{
    FrameData, FrameOutcome, FrameSolver, FrameStatus, SoSystem, SoSystemBuilder, SolverChoice,
};

struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

fn synthetic(
    muscles: usize,
    rows: usize,
    span: (usize, usize),
    reserves: usize,
    seed: u64,
) -> (SoSystem, Vec<FrameData>) {
    let mut rng = Rng(seed);
    let names: Vec<String> = (0..rows).map(|r| format!("q{r}")).collect();
    let mut sb = SoSystemBuilder::new(&names, 2.0);
    for i in 0..muscles {
        let len = span.0 + (rng.uniform() * (span.1 - span.0 + 1) as f64) as usize;
        let start = (rng.uniform() * (rows - len.min(rows) + 1) as f64) as usize;
        let r: Vec<usize> = (start..(start + len).min(rows)).collect();
        sb.add_actuator(&format!("m{i}"), [0.0, 1.0], 1.0, &r)
            .unwrap();
    }
    for k in 0..reserves {
        sb.add_actuator(
            &format!("reserve{k}"),
            [f64::NEG_INFINITY, f64::INFINITY],
            1.0,
            &[(k * 7) % rows],
        )
        .unwrap();
    }
    let sys = sb.build().unwrap();
    let n = sys.n_actuators();
    let arms: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            sys.actuator_rows(i)
                .iter()
                .map(|_| rng.range(0.01, 0.06) * if rng.uniform() < 0.5 { -1.0 } else { 1.0 })
                .collect()
        })
        .collect();
    let f0: Vec<f64> = (0..n)
        .map(|i| {
            if i < muscles {
                rng.range(100.0, 2000.0)
            } else {
                1.0
            }
        })
        .collect();
    let x0: Vec<f64> = (0..n)
        .map(|i| {
            if i < muscles {
                rng.range(0.0, 0.3)
            } else {
                rng.range(-2.0, 2.0)
            }
        })
        .collect();
    let frames = (0..16)
        .map(|_| {
            let mut f = sys.problem().frame();
            for i in 0..n {
                let a: Vec<f64> = arms[i].iter().map(|r| r * rng.range(0.97, 1.03)).collect();
                let arms_f = a.iter().map(|r| r * f0[i] * x0[i]);
                for (&row, t) in sys.actuator_rows(i).iter().zip(arms_f) {
                    f.b[row] += t;
                }
                sys.set_actuator(&mut f, i, &a, f0[i]);
            }
            f
        })
        .collect();
    (sys, frames)
}

fn run(c: &mut Criterion, group: &str, label: &str, sys: &SoSystem, frames: &[FrameData]) {
    let mut g = c.benchmark_group(group);
    g.sample_size(20)
        .measurement_time(std::time::Duration::from_secs(4));
    for (name, choice) in [
        ("clarabel", SolverChoice::Clarabel),
        ("structured", SolverChoice::Structured),
    ] {
        let mut fs = FrameSolver::new(sys.problem(), choice, 1e6).unwrap();
        let mut out = FrameOutcome::new(sys.problem());
        for f in frames {
            fs.solve(f, &mut out).unwrap();
            assert_eq!(out.status, FrameStatus::Solved);
        }
        let mut k = 0;
        g.bench_function(BenchmarkId::new(name, label), |b| {
            b.iter(|| {
                k = (k + 1) % frames.len();
                fs.solve(&frames[k], &mut out).unwrap();
            })
        });
        eprintln!(
            "{group}/{name}/{label}: {} iterations, residual {:.1e}",
            out.iterations, out.residual
        );
    }
    g.finish();
}

fn models(c: &mut Criterion) {
    let (s, f) = synthetic(520, 117, (3, 30), 30, 1);
    run(c, "so_frame", "cyclist_520x117", &s, &f);
    let (s, f) = synthetic(92, 30, (1, 6), 30, 2);
    run(c, "so_frame", "gait2392_92x30", &s, &f);
}

fn scaling(c: &mut Criterion) {
    for m in [100, 200, 400, 800] {
        let (s, f) = synthetic(m, 117, (3, 30), 30, 3 + m as u64);
        run(c, "so_scaling", &format!("{m}x117"), &s, &f);
    }
}

criterion_group!(benches, models, scaling);
criterion_main!(benches);
