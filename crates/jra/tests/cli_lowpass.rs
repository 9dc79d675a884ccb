//! `msk-jra --lowpass HZ`: a pendulum swinging at 0.5 Hz with a small
//! 25 Hz tremor added to its angle. The pin reaction of the smooth swing,
//! `F = m (a_com - g)`, is known in closed form; the tremor's acceleration
//! dominates the unfiltered reaction, and a 6 Hz low-pass removes it. The
//! filtered run reports exactly the frames of the input file.

use std::f64::consts::PI;
use std::path::Path;

use assert_cmd::Command;
use msk_formats::{read_storage, write_storage, Precision, Table, WriteOptions};
use msk_model_builder::{ModelBuilder, Offset};
use nalgebra::Vector3;

const G: f64 = 9.80665;
const M: f64 = 2.0;
const L: f64 = 0.5;
const RATE: f64 = 240.0;
const FRAMES: usize = 481;

fn swing(t: f64) -> [f64; 3] {
    let (a, w) = (30f64.to_radians(), 2.0 * PI * 0.5);
    [
        a * (w * t).sin(),
        a * w * (w * t).cos(),
        -a * w * w * (w * t).sin(),
    ]
}

fn tremor(t: f64) -> f64 {
    0.2f64.to_radians() * (2.0 * PI * 25.0 * t).sin()
}

fn write_inputs(dir: &Path) {
    let mut b = ModelBuilder::new("pendulum");
    b.set_gravity(Vector3::new(0.0, -G, 0.0));
    b.add_body(
        "bob",
        M,
        Vector3::new(0.0, -L, 0.0),
        [0.01, 0.01, 0.01, 0.0, 0.0, 0.0],
    );
    b.add_pin_joint(
        "pin",
        "ground",
        Offset::identity(),
        "bob",
        Offset::identity(),
        "swing",
    );
    let model = b.build().expect("model");
    msk_model::osim::write(&model, &dir.join("pendulum.osim")).expect("write model");
    let mut q = Table::new("swing", vec!["swing".into()]);
    for i in 0..FRAMES {
        let t = i as f64 / RATE;
        q.push_row(t, &[swing(t)[0] + tremor(t)]).unwrap();
    }
    let o = WriteOptions {
        precision: Precision::RoundTrip,
    };
    write_storage(&dir.join("swing.mot"), &q, &o).unwrap();
}

/// Largest deviation of the reaction force (in ground) from the smooth
/// swing's, over the frames between 0.25 s and 1.75 s, and the frame count.
fn run(dir: &Path, extra: &[&str]) -> (f64, usize) {
    let out = dir.join("r.sto");
    Command::cargo_bin("msk-jra")
        .unwrap()
        .args(["--model", "pendulum.osim", "--coordinates", "swing.mot"])
        .args(["--joints", "pin", "--on", "child", "--in", "ground"])
        .args(extra)
        .args(["--out", out.to_str().unwrap()])
        .current_dir(dir)
        .assert()
        .success();
    let r = read_storage(&out).unwrap();
    let col = |l: &str| r.column_index(l).unwrap_or_else(|| panic!("no column {l}"));
    let (fx, fy) = (
        col("pin_on_bob_in_ground_fx"),
        col("pin_on_bob_in_ground_fy"),
    );
    let mut worst: f64 = 0.0;
    for i in 0..r.nrows() {
        let t = r.time[i];
        if !(0.25..=1.75).contains(&t) {
            continue;
        }
        let [q, qd, qdd] = swing(t);
        let a = Vector3::new(
            L * (q.cos() * qdd - q.sin() * qd * qd),
            L * (q.sin() * qdd + q.cos() * qd * qd),
            0.0,
        );
        let f = M * (a - Vector3::new(0.0, -G, 0.0));
        let row = r.row(i);
        worst = worst.max((row[fx] - f.x).hypot(row[fy] - f.y));
    }
    (worst, r.nrows())
}

#[test]
fn lowpass_removes_the_tremor_from_the_reaction_and_keeps_the_frames() {
    let tmp = tempfile::tempdir().unwrap();
    write_inputs(tmp.path());
    let (raw, n_raw) = run(tmp.path(), &[]);
    let (filtered, n_filtered) = run(tmp.path(), &["--lowpass", "6"]);
    assert_eq!(n_raw, FRAMES);
    assert_eq!(n_filtered, FRAMES, "the padding must not add frames");
    // The tremor's acceleration is 0.0035 rad x (2 pi 25 Hz)^2 = 86 rad/s^2,
    // about 86 N at the pin; the smooth swing's tangential part is 5 N.
    assert!(raw > 40.0, "unfiltered deviation {raw} N");
    // Two passes of the 3rd-order filter leave (6/25)^6 = 2e-4 of it.
    assert!(filtered < 0.5, "filtered deviation {filtered} N");
}
