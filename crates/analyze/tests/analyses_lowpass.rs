//! `--lowpass` on the kinematics analyses (issue 18, defect 7): a pendulum
//! swinging as theta = 0.6 sin(pi t), sampled at 120 Hz with +-0.05 deg (about 1 mm at the tip) of
//! measurement noise. The tip's acceleration from the unfiltered
//! coordinates is dominated by the noise (the spline's second derivative
//! amplifies it by the sampling rate squared); low-passed at 6 Hz as
//! AnalyzeTool does, it is within a few percent of the analytic one.

mod analyses_support;

use std::ffi::OsStr;

use analyses_support::{column, model_path, read, run_ok, write_motion};

const A: f64 = 0.6;
const W: f64 = std::f64::consts::PI;

/// The tip (0, -1, 0) of a rod on a pin at (0, 2, 0): its acceleration in
/// ground for theta = A sin(W t).
fn tip_acceleration(t: f64) -> [f64; 2] {
    let th = A * (W * t).sin();
    let d1 = A * W * (W * t).cos();
    let d2 = -A * W * W * (W * t).sin();
    [
        th.cos() * d2 - th.sin() * d1 * d1,
        th.sin() * d2 + th.cos() * d1 * d1,
    ]
}

/// Uniform noise in [-1, 1] from a fixed linear congruential sequence.
fn noise(i: usize) -> f64 {
    let mut x = (i as u64)
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    x ^= x >> 33;
    x = x.wrapping_mul(0xff51afd7ed558ccd);
    x ^= x >> 33;
    (x as f64 / u64::MAX as f64) * 2.0 - 1.0
}

/// RMS of the tip acceleration error over 0.5 to 3.5 s, and the
/// largest frame-to-frame change of the computed acceleration.
fn errors(dir: &std::path::Path, lowpass: Option<&str>) -> (f64, f64) {
    let out = dir.join(format!("out_{}", lowpass.unwrap_or("none")));
    let mot = dir.join("noisy.mot");
    let mut args: Vec<&OsStr> = vec![OsStr::new("point-kinematics"), OsStr::new("--model")];
    let model = model_path();
    args.extend([
        model.as_os_str(),
        OsStr::new("--coordinates"),
        mot.as_os_str(),
    ]);
    args.extend(["--body", "rod", "--point", "0 -1 0", "--point-name", "tip"].map(OsStr::new));
    args.extend([OsStr::new("--out-dir"), out.as_os_str()]);
    if let Some(hz) = lowpass {
        args.extend([OsStr::new("--lowpass"), OsStr::new(hz)]);
    }
    run_ok(&args);
    let acc = read(&out.join("msk_PointKinematics_tip_acc.sto"));
    let (x, y) = (column(&acc, "tip_X"), column(&acc, "tip_Y"));
    let (mut sum, mut n, mut jump) = (0.0, 0, 0.0f64);
    for (f, &t) in acc.time.iter().enumerate() {
        if f > 0 {
            jump = jump
                .max((x[f] - x[f - 1]).abs())
                .max((y[f] - y[f - 1]).abs());
        }
        if (0.5..=3.5).contains(&t) {
            let [ax, ay] = tip_acceleration(t);
            sum += (x[f] - ax).powi(2) + (y[f] - ay).powi(2);
            n += 1;
        }
    }
    ((sum / f64::from(n)).sqrt(), jump)
}

#[test]
fn lowpass_brings_accelerations_to_the_truth() {
    let dir = tempfile::tempdir().expect("temp dir");
    let times: Vec<f64> = (0..=480).map(|i| f64::from(i) / 120.0).collect();
    let index = |t: f64| (t * 120.0).round() as usize;
    let noise_rad = 0.05_f64.to_radians();
    write_motion(dir.path(), "noisy.mot", &times, |t| {
        [0.31, 0.30, A * (W * t).sin() + noise_rad * noise(index(t))]
    });
    let peak = A * W * W;
    let (raw, raw_jump) = errors(dir.path(), None);
    let (filtered, filtered_jump) = errors(dir.path(), Some("6"));
    eprintln!(
        "tip acceleration RMS error: unfiltered {raw:.3} m/s^2 (largest frame-to-frame jump {raw_jump:.2}), \
         6 Hz {filtered:.4} (jump {filtered_jump:.4}); peak {peak:.2}"
    );
    assert!(filtered < 0.03 * peak, "filtered RMS error {filtered}");
    assert!(
        raw > 10.0 * filtered,
        "unfiltered {raw} vs filtered {filtered}"
    );
    // Smooth: at 120 Hz a 0.5 Hz swing changes its acceleration by about
    // peak * 2 pi * 0.5 / 120 = 0.15 m/s^2 a frame.
    assert!(filtered_jump < 0.3, "filtered jump {filtered_jump}");
}
