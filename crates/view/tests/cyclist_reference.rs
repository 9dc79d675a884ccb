//! The 520-muscle spine model (`spine-models/fatls_cyclist` of the
//! reference data; its mesh files are absent, so bodies are simple
//! shapes): a synthetic motion exported and read back, body poses and
//! every muscle's polyline against msk-model. Skipped visibly without the
//! reference folder (a failure with MSK_REQUIRE_REFERENCE=1).

use std::path::{Path, PathBuf};

use msk_mechanics::kinematics::{self, Data};
use msk_mechanics::motion::{MotionOptions, StatesMotion};
use msk_model::model::MotionType;
use msk_muscle::path::{evaluate_path, PathSet, PathWorkspace};
use msk_test_support::reference::reference_file;
use msk_view::export::{export, Extras};
use msk_view::inputs::{attach_meshes, outline, read_model};
use msk_view::pose::Poser;
use serde_json::Value;

/// Default coordinates with a 0.2 rad (or 2 cm) sine on each free one, `frames` frames at 100 Hz.
pub fn synthetic_motion(model: &msk_model::Model, dir: &Path, frames: usize) -> PathBuf {
    let path = dir.join("motion.mot");
    let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
    let mut s = format!(
        "motion\nversion=1\nnRows={frames}\nnColumns={}\ninDegrees=no\nendheader\ntime\t{}\n",
        names.len() + 1,
        names.join("\t")
    );
    for i in 0..frames {
        let t = i as f64 * 0.01;
        s.push_str(&format!("{t}"));
        for (k, c) in model.coordinates.iter().enumerate() {
            let amp = if c.locked {
                0.0
            } else if c.motion_type == MotionType::Translational {
                0.02
            } else {
                0.2
            };
            let v = c.default_value + amp * (2.0 * t + 0.3 * k as f64).sin();
            s.push_str(&format!("\t{v}"));
        }
        s.push('\n');
    }
    std::fs::write(&path, s).unwrap();
    path
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
fn cyclist_520_muscles_read_back() {
    let Some(model_path) = reference_file(
        "msk-view cyclist_520_muscles_read_back",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
    ) else {
        return;
    };
    let (model, _) = read_model(&model_path).unwrap();
    let mut o = outline(&model);
    assert_eq!(o.muscles.len(), 520);
    // Its 132 mesh files are absent: each of the 77 visible ones is named
    // (55 are hidden), every body keeps its simple shapes and there is no
    // /meshes topic.
    let warnings = attach_meshes(&mut o, &model, &model_path);
    assert_eq!(warnings.len(), 77, "{:?}", warnings.first());
    assert!(warnings[0].contains("r_pelvis.vtp"), "{}", warnings[0]);
    assert!(o.bodies.iter().all(|b| b.meshes.is_empty()));
    let dir = tempfile::tempdir().unwrap();
    let frames = 60;
    let coords = synthetic_motion(&model, dir.path(), frames);
    let mut poser = Poser::new(&model, &coords, None, None).unwrap();
    let (bytes, summary) = export(&o, &mut poser, &Extras::default()).unwrap();
    for topic in ["/tf", "/bodies", "/muscles", "/markers/model"] {
        assert_eq!(summary.messages[topic], frames as u64, "{topic}");
    }
    assert!(!summary.messages.contains_key("/meshes"));
    let motion = StatesMotion::read(&model, &coords, &MotionOptions::default(), None)
        .unwrap()
        .motion;
    let paths = PathSet::new(&model).unwrap();
    let mut ws = PathWorkspace::new(&model);
    let mut data = Data::new(&model);
    let mut tf = Vec::new();
    let mut muscles = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        match m.channel.topic.as_str() {
            "/tf" => {
                assert_eq!(schema.name, "foxglove.FrameTransforms");
                tf.push(serde_json::from_slice::<Value>(&m.data).unwrap());
            }
            "/muscles" => {
                assert_eq!(schema.name, "foxglove.SceneUpdate");
                muscles.push(serde_json::from_slice::<Value>(&m.data).unwrap());
            }
            _ => {}
        }
    }
    assert_eq!(tf.len(), frames);
    for k in [0, frames / 2, frames - 1] {
        kinematics::update_positions(&model, &mut data, motion.q(k));
        for (b, t) in tf[k]["transforms"].as_array().unwrap().iter().enumerate() {
            let p = data.body_pose[b + 1].translation.vector;
            let tr = &t["translation"];
            for (a, e) in [(f(&tr["x"]), p.x), (f(&tr["y"]), p.y), (f(&tr["z"]), p.z)] {
                assert!((a - e).abs() < 1e-12);
            }
        }
        let entities = muscles[k]["entities"].as_array().unwrap();
        assert_eq!(entities.len(), 520);
        for (e, path) in entities.iter().zip(&paths.paths) {
            let state = evaluate_path(&model, &data, path, &mut ws);
            let pts = e["lines"][0]["points"].as_array().unwrap();
            assert_eq!(pts.len(), state.points.len(), "{}", path.name);
            for (p, q) in pts.iter().zip(state.points) {
                assert!(
                    (f(&p["x"]) - q.x).abs() <= 0.5e-6 + 1e-12
                        && (f(&p["y"]) - q.y).abs() <= 0.5e-6 + 1e-12
                        && (f(&p["z"]) - q.z).abs() <= 0.5e-6 + 1e-12
                );
            }
        }
    }
}
