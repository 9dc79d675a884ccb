//! Acceptance 6: the motion cycle found from the hand markers matches the
//! noise-free threshold crossings of every fixture trial within one frame
//! without noise and two frames with the fixtures' 1 mm noise.

mod support;

use std::path::Path;

use msk_ehfm::cycle::{detect, hand_signal_from_markers, CycleOptions};
use msk_ehfm::onset::{refine, OnsetWindow};
use msk_formats::read_trc;
use nalgebra::Vector3;

const FRAME: f64 = 1.0 / 120.0;

fn truth(name: &str) -> (f64, f64, f64, f64) {
    let e = support::events(name);
    let c = &e["hand_threshold_crossings_s"];
    (
        c["lift"][0].as_f64().unwrap(),
        c["lift"][1].as_f64().unwrap(),
        c["lowering"][0].as_f64().unwrap(),
        c["lowering"][1].as_f64().unwrap(),
    )
}

#[test]
fn noise_free_cycle_within_one_frame() {
    let opts = CycleOptions::default();
    let mut worst = 0.0f64;
    for name in support::TRIALS {
        let (_, trial) = support::generate(name);
        let table = support::marker_table(&trial, false);
        let s = hand_signal_from_markers(&table, &Vector3::y(), &opts, Path::new(name)).unwrap();
        let c = detect(&s, &opts, Path::new(name)).unwrap();
        let (on, lift_end, lower_start, off) = truth(name);
        let lift = c.lift.unwrap();
        let lowering = c.lowering.unwrap();
        let errs = [
            c.load_on - on,
            lift[1] - lift_end,
            lowering[0] - lower_start,
            c.load_off - off,
        ];
        eprintln!(
            "{name}: on {:.4} off {:.4}, errors (frames) {:?}",
            c.load_on,
            c.load_off,
            errs.map(|e| e / FRAME)
        );
        for e in errs {
            worst = worst.max(e.abs() / FRAME);
        }
    }
    eprintln!("noise-free: worst error {worst:.3} frames");
    assert!(worst < 1.0, "{worst} frames");
}

// The smoothed crossings alone are 2.8 frames off on the fast trials (the
// spline spreads the sharp onset); the hinge refinement removes that bias.
#[test]
fn noisy_fixture_cycle_within_two_frames() {
    let mut worst = 0.0f64;
    for noise_sd in [None, Some(0.001)] {
        let opts = CycleOptions {
            noise_sd,
            ..CycleOptions::default()
        };
        for name in support::TRIALS {
            let path = support::fixtures().join(format!("trials/{name}_markers.trc"));
            let table = read_trc(&path).unwrap();
            let s = hand_signal_from_markers(&table, &Vector3::y(), &opts, &path).unwrap();
            let c = detect(&s, &opts, &path).unwrap();
            let c = refine(&table, &c, &opts, OnsetWindow::default(), &path).unwrap();
            let (on, _, _, off) = truth(name);
            let errs = [c.load_on - on, c.load_off - off];
            eprintln!(
                "{name} (noise sd {noise_sd:?}): errors (frames) {:?}",
                errs.map(|e| e / FRAME)
            );
            for e in errs {
                worst = worst.max(e.abs() / FRAME);
            }
        }
    }
    eprintln!("with noise: worst error {worst:.3} frames");
    assert!(worst < 2.0, "{worst} frames");
}
