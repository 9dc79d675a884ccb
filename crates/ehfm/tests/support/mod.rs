//! Shared test helpers: the project's fixtures, in files and in memory.
#![allow(dead_code)]

use std::path::PathBuf;

use msk_fixtures::box_load::BoxLoad;
use msk_fixtures::lifting::{self, Geometry};
use msk_fixtures::motion::{Speed, Technique};
use msk_fixtures::trial::{self, Trial};
use msk_formats::{LengthUnit, MarkerTable};
use msk_model::model::Model;

/// The repository's fixtures folder.
pub fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// The six trial names.
pub const TRIALS: [&str; 6] = [
    "stoop_slow",
    "stoop_natural",
    "stoop_fast",
    "squat_slow",
    "squat_natural",
    "squat_fast",
];

/// The events sidecar of a trial.
pub fn events(name: &str) -> serde_json::Value {
    let path = fixtures().join(format!("trials/{name}_events.json"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The in-memory lifting model and a full-precision trial.
pub fn generate(name: &str) -> (Model, Trial) {
    let (t, s) = name.split_once('_').unwrap();
    let technique = if t == "stoop" {
        Technique::Stoop
    } else {
        Technique::Squat
    };
    let speed = match s {
        "slow" => Speed::Slow,
        "natural" => Speed::Natural,
        _ => Speed::Fast,
    };
    let model = lifting::build("lifting_75kg", 75.0, 1.75).unwrap();
    let g = Geometry::new(75.0, 1.75);
    let trial = trial::generate(&model, g.hand, technique, speed, &BoxLoad::standard(), 7).unwrap();
    (model, trial)
}

/// The trial's markers as a table in metres, noise-free or noisy.
pub fn marker_table(t: &Trial, noisy: bool) -> MarkerTable {
    MarkerTable::uniform(
        t.marker_names.clone(),
        t.time.clone(),
        if noisy {
            t.noisy_markers.iter().map(|&p| p.into()).collect()
        } else {
            t.markers.iter().map(|&p| p.into()).collect()
        },
        trial::RATE,
        LengthUnit::Meters,
    )
}

/// The handling phase of a generated trial: its first and last frame
/// (`i1`, `i3`) and their times.
pub struct Handling {
    /// First handling frame (t_1).
    pub i1: usize,
    /// Last handling frame.
    pub i3: usize,
    /// `[t_1, t_3]`, s.
    pub window: [f64; 2],
}

/// The trial's handling phase (the generator's, not the detected one).
pub fn handling(t: &Trial) -> Handling {
    let i1 = t.handling.iter().position(|&h| h).unwrap();
    let i3 = t.handling.iter().rposition(|&h| h).unwrap();
    Handling {
        i1,
        i3,
        window: [t.time[i1], t.time[i3]],
    }
}

/// The fixture trial's noisy markers from its `.trc` file, in metres.
pub fn trc_markers(name: &str) -> MarkerTable {
    let path = fixtures().join(format!("trials/{name}_markers.trc"));
    msk_formats::read_trc(&path).unwrap().to_meters()
}

/// IK of `model` on every marker of `markers` it has, over `window` (all
/// frames if `None`), as `msk-ik` runs it.
pub fn ik(model: &Model, markers: &MarkerTable, window: Option<[f64; 2]>) -> msk_ik::IkRun {
    let tasks =
        msk_ik::Tasks::resolve(model, &markers.marker_names, &[], None, "trc", "-").unwrap();
    let options = msk_ik::RunOptions {
        time_range: window,
        ..msk_ik::RunOptions::default()
    };
    msk_ik::run(model, markers, tasks, &options, "trc").unwrap()
}

/// A motion of coordinates only (`q` frame-major, `n` per frame; rates
/// and accelerations zero), as `handling_hand_poses` reads one.
pub fn motion(time: &[f64], q: Vec<f64>, n: usize) -> msk_mechanics::motion::Motion {
    let frames = time.len();
    msk_mechanics::motion::Motion {
        time: time.to_vec(),
        n,
        q,
        qdot: vec![0.0; n * frames],
        qddot: vec![0.0; n * frames],
        columns: vec![None; n],
    }
}
