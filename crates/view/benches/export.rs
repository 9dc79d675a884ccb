//! MCAP export cost against the SO of the same trial, in the same run.
//!
//! Cases:
//! - `lifting_697_frames`: the stoop_natural fixture (lifting_75kg, 58
//!   muscles): coordinates low-passed at 6 Hz, force plates, the
//!   pipeline's residual actuators. SO is msk-so's own `cli::run` on these
//!   inputs; the export reads what it wrote (activations, forces) plus
//!   the markers, the plates and the coordinates.
//! - `cyclist_520_muscles_300_frames`: the 520-muscle cyclist spine model
//!   (reference folder; skipped when absent) on the trunk flexion trial
//!   `msk-fixtures spine-trial` generates (its coordinates, loads and
//!   residuals; SO with `--allow-infeasible`, as `make bench-spine` runs it).
//!
//! First, per case, [`PAIRS`] alternating SO / export runs (inputs read,
//! outputs written, as the binaries do; model loading included on both
//! sides): median wall and CPU seconds (the process's threads' CPU time
//! from /proc), their ratio export / SO, and the file size. Then criterion
//! times each export and the lifting SO.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Parser;
use criterion::{criterion_group, criterion_main, Criterion};
use msk_test_support::reference::reference_file;
use msk_view::carried_box::carried_box;
use msk_view::export::{export, Extras};
use msk_view::inputs::{attach_meshes, outline, read_markers, read_model, read_series};
use msk_view::pose::Poser;

/// SO / export pairs per case.
const PAIRS: usize = 5;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Case {
    name: &'static str,
    model: PathBuf,
    coordinates: PathBuf,
    loads: PathBuf,
    markers: Option<PathBuf>,
    actuators: PathBuf,
    dir: tempfile::TempDir,
}

impl Case {
    fn so_args(&self) -> Vec<String> {
        let p = |p: &Path| p.display().to_string();
        vec![
            "msk-so".into(),
            "--model".into(),
            p(&self.model),
            "--coordinates".into(),
            p(&self.coordinates),
            "--external-loads".into(),
            p(&self.loads),
            "--actuators".into(),
            p(&self.actuators),
            "--lowpass".into(),
            "6".into(),
            "--allow-infeasible".into(),
            "--prefix".into(),
            "so".into(),
            "--out-dir".into(),
            p(self.dir.path()),
        ]
    }

    /// SO as `msk-so` runs it (outputs into the case's folder).
    fn so(&self) {
        let args = msk_so::cli::Args::parse_from(self.so_args());
        let c = msk_so::cli::config(&args).expect("SO inputs");
        let dir = self.dir.path();
        msk_so::cli::run(&c, true, dir).unwrap_or_else(|_| panic!("SO of {}", self.name));
    }

    fn so_output(&self, name: &str) -> PathBuf {
        self.dir
            .path()
            .join(format!("so_StaticOptimization_{name}.sto"))
    }

    /// The export as `msk-view mcap` runs it; returns the file size.
    fn export(&self) -> usize {
        let (model, _) = read_model(&self.model).expect("model");
        let mut o = outline(&model);
        attach_meshes(&mut o, &model, &self.model);
        let mut poser =
            Poser::new(&model, &self.coordinates, Some(6.0), Some(&self.loads)).expect("inputs");
        let activations = read_series(&self.so_output("activation")).expect("activations");
        let markers = self
            .markers
            .as_deref()
            .map(|p| read_markers(p).expect("trc"));
        let extras = Extras {
            carried_box: markers.as_ref().and_then(carried_box),
            markers,
            signals: vec![
                (
                    "coordinates".into(),
                    read_series(&self.coordinates).expect("coordinates"),
                ),
                (
                    "forces".into(),
                    read_series(&self.so_output("force")).expect("forces"),
                ),
                ("activations".into(), activations.clone()),
            ],
            activations: Some(activations),
            joint_loads: None,
        };
        let (bytes, _) = export(&o, &mut poser, &extras).expect("export");
        let out = self.dir.path().join("trial.mcap");
        std::fs::write(&out, &bytes).expect("write");
        bytes.len()
    }
}

fn lifting() -> Case {
    let f = |rel: &str| root().join("fixtures").join(rel);
    Case {
        name: "lifting_697_frames",
        model: f("models/lifting_75kg.osim"),
        coordinates: f("trials/stoop_natural_coordinates.mot"),
        loads: f("trials/stoop_natural_grf.xml"),
        markers: Some(f("trials/stoop_natural_markers.trc")),
        actuators: root().join("tools/pipeline/residual_actuators.xml"),
        dir: tempfile::tempdir().expect("temp dir"),
    }
}

fn cyclist() -> Option<Case> {
    let model = reference_file(
        "bench_view_cyclist",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
    )?;
    let dir = tempfile::tempdir().expect("temp dir");
    let loaded = msk_model::osim::read(&model).expect("cyclist model");
    let trial = msk_fixtures::spine::generate(&loaded.model).expect("spine trial");
    msk_fixtures::spine::write(&loaded.model, &trial, dir.path()).expect("spine trial files");
    let t = |s: &str| dir.path().join(format!("spine_flexion_{s}"));
    Some(Case {
        name: "cyclist_520_muscles_300_frames",
        model,
        coordinates: t("coordinates.mot"),
        loads: t("loads.xml"),
        markers: Some(t("markers.trc")),
        actuators: t("residuals.xml"),
        dir,
    })
}

/// CPU seconds of this process's threads so far (Linux /proc; `None`
/// elsewhere).
fn cpu_seconds() -> Option<f64> {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        ns += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-9)
}

fn timed(f: impl FnOnce()) -> (f64, Option<f64>) {
    let (c0, t0) = (cpu_seconds(), Instant::now());
    f();
    let wall = t0.elapsed().as_secs_f64();
    (wall, cpu_seconds().zip(c0).map(|(b, a)| b - a))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Alternate SO and export [`PAIRS`] times; print medians and ratios.
fn pairs(case: &Case) {
    case.so();
    let mut bytes = case.export();
    let (mut so, mut ex, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..PAIRS {
        let s = timed(|| case.so());
        let e = timed(|| bytes = case.export());
        ratio.push((e.0 / s.0, e.1.zip(s.1).map(|(a, b)| a / b)));
        so.push(s);
        ex.push(e);
    }
    let wall = |v: &[(f64, Option<f64>)]| median(v.iter().map(|x| x.0).collect());
    let cpu = |v: &[(f64, Option<f64>)]| {
        let c: Option<Vec<f64>> = v.iter().map(|x| x.1).collect();
        c.map_or_else(|| "n/a".into(), |c| format!("{:.3}", median(c)))
    };
    eprintln!(
        "{}: export {:.3} s wall, {} s CPU; SO {:.3} s wall, {} s CPU; export / SO (median of {PAIRS} pairs) wall {:.2}, CPU {}; file {:.2} MB",
        case.name,
        wall(&ex),
        cpu(&ex),
        wall(&so),
        cpu(&so),
        median(ratio.iter().map(|r| r.0).collect()),
        ratio
            .iter()
            .map(|r| r.1)
            .collect::<Option<Vec<f64>>>()
            .map_or_else(|| "n/a".into(), |r| format!("{:.2}", median(r))),
        bytes as f64 / 1e6,
    );
}

fn bench_export(c: &mut Criterion) {
    let mut group = c.benchmark_group("mcap_export");
    group.sample_size(10);
    let lifting = lifting();
    pairs(&lifting);
    group.bench_function("lifting_697_frames/export", |b| {
        b.iter(|| black_box(lifting.export()))
    });
    group.bench_function("lifting_697_frames/so", |b| b.iter(|| lifting.so()));
    if let Some(cyclist) = cyclist() {
        pairs(&cyclist);
        group.bench_function("cyclist_520_muscles_300_frames/export", |b| {
            b.iter(|| black_box(cyclist.export()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_export);
criterion_main!(benches);
