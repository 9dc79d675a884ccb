//! Acceptance 4's runtime: static optimization of approach 3 (the closed
//! chain: half boxes welded to the hands and to each other) against
//! approach 4 (the same model without the WeldConstraint), per frame, on
//! the fixture's fast stoop lift over the whole handling phase (true
//! coordinates, 6 Hz low-pass, plates, pelvis residual actuators). Frames
//! are solved one after another on one workspace (no thread pool), best of
//! five passes. OpenSim's ratio was 16 (thesis 4.3.4.3).
//!
//! `cargo bench -p msk-ehfm --bench closed_chain`

use std::path::{Path, PathBuf};
use std::time::Instant;

use msk_ehfm::approach1::Hands;
use msk_ehfm::boxspec::BoxSpec;
use msk_ehfm::welded::weld_box;
use msk_formats::{read_storage, read_trc};
use msk_mechanics::loads::LoadSet;
use msk_mechanics::motion::{Motion, MotionOptions};
use msk_model::model::Model;
use msk_so::{frames, FrameOutcome, Frames, ModelSo, SoOptions, StateOptions};

#[path = "../tests/support/residuals.rs"]
mod residuals;
use residuals::with_residuals;

/// Best wall time of five sequential passes over `fr` (s).
fn time_so(model: &Model, grf: &Path, fr: &Frames) -> f64 {
    let so = ModelSo::new(
        model,
        LoadSet::read(model, grf).expect("plates"),
        SoOptions::default(),
    )
    .expect("SO model");
    let mut ws = so.workspace().expect("workspace");
    let mut out = FrameOutcome::new(so.system().problem());
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let start = Instant::now();
        for i in 0..fr.time.len() {
            let (q, qd, qdd) = fr.state(i);
            so.solve_frame(&mut ws, fr.time[i], q, qd, qdd, &mut out)
                .expect("frame");
        }
        best = best.min(start.elapsed().as_secs_f64());
    }
    best
}

fn main() {
    let fx = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let name = "stoop_fast";
    let model_path = fx.join("models/lifting_75kg.osim");
    let base = msk_model::osim::read(&model_path).expect("model").model;
    let coords = fx.join(format!("trials/{name}_coordinates.mot"));
    let grf = fx.join(format!("trials/{name}_grf.xml"));
    let markers = read_trc(&fx.join(format!("trials/{name}_markers.trc")))
        .expect("markers")
        .to_meters();
    let events: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(fx.join(format!("trials/{name}_events.json"))).expect("events"),
    )
    .expect("events JSON");
    let c = &events["hand_threshold_crossings_s"];
    let (on, off) = (
        c["lift"][0].as_f64().expect("load on"),
        c["lowering"][1].as_f64().expect("load off"),
    );
    let motion = Motion::read(&base, &coords, &MotionOptions::default()).expect("motion");
    let i1 = motion.time.iter().position(|&t| t >= on).expect("load on");
    let spec = BoxSpec::standard();
    let columns = spec
        .marker_columns(&markers.marker_names)
        .expect("box markers");
    let row = markers.nearest_row(motion.time[i1]).expect("row");
    let weld = |constraint| {
        with_residuals(
            weld_box(
                &base,
                motion.q(i1),
                &spec,
                markers.frame(row),
                &columns,
                &Hands::default(),
                constraint,
                &model_path,
            )
            .expect("weld")
            .model,
        )
    };
    let (closed, open) = (weld(true), weld(false));
    let table = read_storage(&coords).expect("coordinates");
    let options = StateOptions {
        lowpass: Some(6.0),
        time_range: Some([on, off]),
        ..StateOptions::default()
    };
    let fr = frames(&closed, &table, &coords, &options).expect("frames");
    let n = fr.time.len() as f64;
    let t3 = time_so(&closed, &grf, &fr);
    let t4 = time_so(&open, &grf, &fr);
    println!(
        "{name}, {} handling frames: SO approach 3 (closed chain) {:.3} ms/frame, approach 4 {:.3} ms/frame, ratio {:.2}",
        fr.time.len(),
        1e3 * t3 / n,
        1e3 * t4 / n,
        t3 / t4
    );
}
