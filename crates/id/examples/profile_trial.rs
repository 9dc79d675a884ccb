//! Times the stages of the subject01 trial (coordinate processing, load
//! splines, frames) to see where a whole-trial run spends its time.
use std::time::Instant;

use msk_formats::read_storage;
use msk_id::coordinates::{CoordinateOptions, CoordinateTrajectories};
use msk_mechanics::loads::LoadSet;

fn main() {
    let Some(dir) = msk_test_support::reference::reference_file(
        "profile_trial",
        "opensim-core/inversedynamics",
    ) else {
        return;
    };
    let model = msk_model::osim::read(&dir.join("subject01.osim"))
        .expect("model")
        .model;
    let q = dir.join("subject01_walk1_ik.mot");
    let table = read_storage(&q).expect("q");
    for lowpass in [None, Some(6.0)] {
        let t = Instant::now();
        let options = CoordinateOptions {
            lowpass,
            time_range: Some([0.5, 1.6]),
            allow_missing: false,
            target: msk_id::coordinates::TargetAcceleration::Direct,
            duplicate_times: msk_id::coordinates::DuplicateTimes::Keep,
            ..CoordinateOptions::default()
        };
        let traj = CoordinateTrajectories::new(&model, &table, &q, &options).expect("traj");
        println!(
            "coordinates, lowpass {lowpass:?}: {:?} (resampled {})",
            t.elapsed(),
            traj.resampled
        );
    }
    let t = Instant::now();
    let _ = LoadSet::read(&model, &dir.join("subject01_walk1_grf.xml")).expect("loads");
    println!("loads read and splined: {:?}", t.elapsed());
}
