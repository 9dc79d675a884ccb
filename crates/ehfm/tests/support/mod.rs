//! Shared test helpers: the project's fixtures, in files and in memory.
#![allow(dead_code)]

use std::path::PathBuf;

use msk_fixtures::box_load::BoxLoad;
use msk_fixtures::lifting::{self, Geometry};
use msk_fixtures::motion::{Speed, Technique};
use msk_fixtures::trial::{self, Trial};
use msk_model::formats::{LengthUnit, MarkerTable};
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
    let n = t.nframes();
    MarkerTable {
        marker_names: t.marker_names.clone(),
        time: t.time.clone(),
        frame_numbers: (1..=n as i64).collect(),
        positions: if noisy {
            t.noisy_markers.clone()
        } else {
            t.markers.clone()
        },
        data_rate: trial::RATE,
        camera_rate: trial::RATE,
        units: LengthUnit::Meters,
        orig_data_rate: trial::RATE,
        orig_data_start_frame: 1,
        orig_num_frames: n as i64,
    }
}
