//! The coordinate processing against definitions on analytic signals.
//!
//! One pass of the bilinear 3rd-order Butterworth has
//! `|H|^2 = 1 / (1 + (tan(pi f T) / tan(pi fc T))^6)`, so at the cutoff a
//! single pass gives 1/sqrt(2) and the forward-backward pair OpenSim runs
//! gives 1/2 (-6 dB), with no phase shift. The quintic interpolating
//! spline's derivatives are checked against those of a sum of sines.

use msk_formats::Table;
use msk_id::coordinates::{CoordinateOptions, CoordinateTrajectories};
use msk_model_builder::{ModelBuilder, Offset};
use msk_signal::filter::Butterworth3;
use nalgebra::Vector3;
use std::f64::consts::PI;

fn squared_gain(f: f64, fc: f64, dt: f64) -> f64 {
    let r = (PI * f * dt).tan() / (PI * fc * dt).tan();
    1.0 / (1.0 + r.powi(6))
}

#[test]
fn butterworth_gain_matches_its_definition() {
    let (dt, fc) = (1.0 / 120.0, 6.0);
    let filter = Butterworth3::new(dt, fc);
    assert!((filter.gain(fc, dt) - 0.5f64.sqrt()).abs() < 1e-12);
    for f in [0.5, 3.0, 6.0, 9.0, 20.0, 50.0] {
        let g = filter.gain(f, dt);
        assert!(
            (g * g - squared_gain(f, fc, dt)).abs() < 1e-12,
            "{f} Hz: {g}"
        );
    }
}

/// Amplitude and phase (by projection on sin and cos) of the filtered
/// sinusoid over whole periods in the middle of a long record.
fn filtered_amplitude(f: f64, fc: f64, dt: f64) -> (f64, f64) {
    let n = 24_000;
    let x: Vec<f64> = (0..n)
        .map(|i| (2.0 * PI * f * i as f64 * dt).sin())
        .collect();
    let y = Butterworth3::new(dt, fc).filtfilt(&x);
    let period = (1.0 / (f * dt)).round() as usize;
    let start = n / 2 - (n / 4 / period) * period;
    let len = 2 * (n / 4 / period) * period;
    let (mut s, mut c) = (0.0, 0.0);
    for (i, v) in y.iter().enumerate().skip(start).take(len) {
        let w = 2.0 * PI * f * i as f64 * dt;
        s += v * w.sin();
        c += v * w.cos();
    }
    (2.0 * s / len as f64, 2.0 * c / len as f64)
}

#[test]
fn forward_backward_filter_halves_the_cutoff_and_keeps_phase() {
    let (dt, fc) = (1.0 / 600.0, 6.0);
    for f in [1.0, 6.0, 12.0, 30.0] {
        let (in_phase, quadrature) = filtered_amplitude(f, fc, dt);
        let want = squared_gain(f, fc, dt);
        eprintln!("filtfilt at {f} Hz: gain {in_phase:.6} (definition {want:.6}), quadrature {quadrature:.1e}");
        assert!(
            (in_phase - want).abs() < 1e-3,
            "{f} Hz: {in_phase} vs {want}"
        );
        assert!(quadrature.abs() < 1e-3, "{f} Hz: phase shift {quadrature}");
    }
    let (at_cutoff, _) = filtered_amplitude(fc, fc, dt);
    assert!((at_cutoff - 0.5).abs() < 1e-3, "at the cutoff: {at_cutoff}");
}

fn slider() -> msk_model::Model {
    let mut b = ModelBuilder::new("slider");
    b.add_body(
        "block",
        1.0,
        Vector3::zeros(),
        [0.1, 0.1, 0.1, 0.0, 0.0, 0.0],
    );
    b.add_slider_joint(
        "rail",
        "ground",
        Offset::identity(),
        "block",
        Offset::identity(),
        "x",
    );
    b.build().expect("slider builds")
}

/// A sum of sines and its two derivatives.
fn signal(t: f64) -> [f64; 3] {
    let parts = [(0.3, 1.1, 0.2), (0.1, 2.7, 1.0), (0.05, 4.3, -0.5)];
    let mut out = [0.0; 3];
    for (a, f, p) in parts {
        let w = 2.0 * PI * f;
        out[0] += a * (w * t + p).sin();
        out[1] += a * w * (w * t + p).cos();
        out[2] -= a * w * w * (w * t + p).sin();
    }
    out
}

#[test]
fn quintic_spline_derivatives_match_a_sum_of_sines() {
    let model = slider();
    let dt = 0.01;
    let mut table = Table::new("q", vec!["x".into()]);
    for i in 0..=200 {
        let t = i as f64 * dt;
        table.push_row(t, &[signal(t)[0]]).expect("row");
    }
    let options = CoordinateOptions {
        lowpass: None,
        time_range: None,
        allow_missing: false,
        target: msk_id::coordinates::TargetAcceleration::Direct,
        duplicate_times: msk_id::coordinates::DuplicateTimes::Keep,
        ..CoordinateOptions::default()
    };
    let traj =
        CoordinateTrajectories::new(&model, &table, std::path::Path::new("mem.sto"), &options)
            .expect("trajectories");
    assert_eq!(traj.times.len(), 201);
    let (mut q, mut qd, mut qdd) = ([0.0], [0.0], [0.0]);
    let mut worst = [0.0f64; 3];
    // Away from the natural-spline ends (the end conditions bend the
    // derivatives there), at mid-interval points.
    for i in 20..180 {
        let t = (i as f64 + 0.5) * dt;
        traj.eval(t, &mut q, &mut qd, &mut qdd);
        let want = signal(t);
        for (w, (got, want)) in worst.iter_mut().zip([q[0], qd[0], qdd[0]].iter().zip(want)) {
            *w = w.max((got - want).abs());
        }
    }
    eprintln!(
        "spline errors: q {:.1e} m, qdot {:.1e} m/s, qddot {:.1e} m/s^2",
        worst[0], worst[1], worst[2]
    );
    assert!(worst[0] < 1e-7, "{worst:?}");
    assert!(worst[1] < 1e-5, "{worst:?}");
    assert!(worst[2] < 1e-3, "{worst:?}");
}
