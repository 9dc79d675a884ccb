//! MCAP export cost: the 697-frame lifting trial (stoop_natural fixture:
//! 58 muscles, markers, ground reactions, coordinates low-passed at 6 Hz
//! as the pipeline does, synthetic activations) and the 520-muscle
//! cyclist spine model on a synthetic 697-frame motion (reference folder;
//! skipped when absent). Each case prints one export's wall time and file
//! size first; criterion then times the whole export (model loading
//! excluded: posing, path evaluation, JSON encoding, zstd chunks).
//!
//! SO on the same trial, for comparison, is the pipeline's `msk-so` run
//! (release build), timed outside this bench; see the report of issue 20.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use msk_model::model::MotionType;
use msk_test_support::reference::reference_file;
use msk_view::carried_box::carried_box;
use msk_view::export::{export, Extras};
use msk_view::inputs::{outline, read_markers, read_model, read_series};
use msk_view::pose::Poser;
use msk_view::types::ModelOutline;

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(rel)
}

fn activations(dir: &Path, muscles: &[String], frames: usize) -> PathBuf {
    let path = dir.join("activation.sto");
    let mut s = format!(
        "a\nversion=1\nnRows={frames}\nnColumns={}\ninDegrees=no\nendheader\ntime\t{}\n",
        muscles.len() + 1,
        muscles.join("\t")
    );
    for i in 0..frames {
        let t = i as f64 / 120.0;
        s.push_str(&format!("{t}"));
        for k in 0..muscles.len() {
            s.push_str(&format!("\t{}", 0.5 + 0.4 * (t + k as f64).sin()));
        }
        s.push('\n');
    }
    std::fs::write(&path, s).expect("temp file");
    path
}

fn synthetic_motion(model: &msk_model::Model, dir: &Path, frames: usize) -> PathBuf {
    let path = dir.join("motion.mot");
    let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
    let mut s = format!(
        "motion\nversion=1\nnRows={frames}\nnColumns={}\ninDegrees=no\nendheader\ntime\t{}\n",
        names.len() + 1,
        names.join("\t")
    );
    for i in 0..frames {
        let t = i as f64 / 120.0;
        s.push_str(&format!("{t}"));
        for (k, c) in model.coordinates.iter().enumerate() {
            let amp = match (c.locked, c.motion_type) {
                (true, _) => 0.0,
                (_, MotionType::Translational) => 0.02,
                _ => 0.2,
            };
            s.push_str(&format!(
                "\t{}",
                c.default_value + amp * (2.0 * t + 0.3 * k as f64).sin()
            ));
        }
        s.push('\n');
    }
    std::fs::write(&path, s).expect("temp file");
    path
}

struct Case {
    name: &'static str,
    model: msk_model::Model,
    outline: ModelOutline,
    coordinates: PathBuf,
    lowpass: Option<f64>,
    loads: Option<PathBuf>,
    extras: Extras,
    _dir: tempfile::TempDir,
}

fn run(case: &Case) -> usize {
    let mut poser = Poser::new(
        &case.model,
        &case.coordinates,
        case.lowpass,
        case.loads.as_deref(),
    )
    .expect("inputs");
    let (bytes, _) = export(&case.outline, &mut poser, &case.extras).expect("export");
    bytes.len()
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    let dir = tempfile::tempdir().expect("temp dir");
    let (model, _) = read_model(&fixture("models/lifting_75kg.osim")).expect("fixture model");
    let o = outline(&model);
    let coordinates = fixture("trials/stoop_natural_coordinates.mot");
    let act = activations(dir.path(), &o.muscles, 697);
    let markers = read_markers(&fixture("trials/stoop_natural_markers.trc")).expect("trc");
    let extras = Extras {
        carried_box: carried_box(&markers),
        markers: Some(markers),
        activations: Some(read_series(&act).expect("sto")),
        signals: vec![
            (
                "coordinates".into(),
                read_series(&coordinates).expect("mot"),
            ),
            ("activations".into(), read_series(&act).expect("sto")),
        ],
        joint_loads: None,
    };
    out.push(Case {
        name: "lifting_697_frames",
        model,
        outline: o,
        coordinates,
        lowpass: Some(6.0),
        loads: Some(fixture("trials/stoop_natural_grf.xml")),
        extras,
        _dir: dir,
    });
    if let Some(path) = reference_file(
        "bench_view_cyclist",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
    ) {
        let dir = tempfile::tempdir().expect("temp dir");
        let (model, _) = read_model(&path).expect("cyclist model");
        let o = outline(&model);
        let coordinates = synthetic_motion(&model, dir.path(), 697);
        let act = activations(dir.path(), &o.muscles, 697);
        let extras = Extras {
            activations: Some(read_series(&act).expect("sto")),
            signals: vec![("activations".into(), read_series(&act).expect("sto"))],
            ..Extras::default()
        };
        out.push(Case {
            name: "cyclist_520_muscles_697_frames",
            model,
            outline: o,
            coordinates,
            lowpass: None,
            loads: None,
            extras,
            _dir: dir,
        });
    }
    out
}

fn bench_export(c: &mut Criterion) {
    let mut group = c.benchmark_group("mcap_export");
    group.sample_size(10);
    for case in cases() {
        let start = Instant::now();
        let bytes = run(&case);
        eprintln!(
            "{}: one export {:.2} s, {:.1} MB ({} muscles)",
            case.name,
            start.elapsed().as_secs_f64(),
            bytes as f64 / 1e6,
            case.outline.muscles.len()
        );
        group.bench_function(case.name, |b| b.iter(|| black_box(run(&case))));
    }
    group.finish();
}

criterion_group!(benches, bench_export);
criterion_main!(benches);
