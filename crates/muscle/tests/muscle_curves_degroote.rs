//! DeGrooteFregly2016Muscle curves against OpenSim's own test values
//! (opensim-core @ 0435b081, OpenSim/Actuators/Test/testDeGrooteFregly2016Muscle.cpp)
//! and against their defining properties.

use msk_muscle::degroote::{DeGrooteParams, MIN_NORM_FIBER_LENGTH};
use msk_muscle::MuscleGeometry;

fn default_muscle() -> DeGrooteParams {
    // OpenSim's Muscle constructor defaults, DeGroote's property defaults
    // (DeGrooteFregly2016Muscle.cpp l.72-82).
    DeGrooteParams {
        geometry: MuscleGeometry {
            max_isometric_force: 1000.0,
            optimal_fiber_length: 0.1,
            tendon_slack_length: 0.2,
            pennation_angle_at_optimal: 0.0,
            max_contraction_velocity: 10.0,
        },
        active_force_width_scale: 1.0,
        passive_fiber_strain_at_one_norm_force: 0.6,
        tendon_strain_at_one_norm_force: 0.049,
        ignore_passive_fiber_force: false,
        fiber_damping: 0.0,
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * (1.0 + b.abs().max(a.abs()))
}

#[test]
fn opensim_test_values() {
    let m = default_muscle();
    // l.206: calcTendonForceMultiplier(1) == 0 (exactly).
    assert_eq!(m.tendon_force_length(0.0)[0], 0.0);
    // l.208-210: f_T(1 + e_T) == 1 within 1e-10.
    assert!(close(m.tendon_force_length(0.049)[0], 1.0, 1e-10));
    // l.212-213: f_PE(1) == 0.0182288 within 1e-4 relative.
    let fpe1 = m.passive_force_length(1.0)[0];
    assert!((fpe1 - 0.0182288).abs() <= 1e-4 * 0.0182288, "{fpe1}");
    // l.214-215: f_PE(0.2) == 0.
    assert!(m.passive_force_length(0.2)[0].abs() < 1e-12);
    // l.216-219: f_PE(1 + e0) == 1.
    assert!(close(m.passive_force_length(1.6)[0], 1.0, 1e-12));
    // l.221: f_L(1) == 1.
    assert!(close(m.active_force_length(1.0)[0], 1.0, 1e-12));
    // l.222-226: f_V(-1) == 0 (margin 1e-10), f_V(0) == 1, f_V(1) == 1.794 (1e-3).
    assert!(DeGrooteParams::force_velocity(-1.0)[0].abs() < 1e-10);
    assert!(close(DeGrooteParams::force_velocity(0.0)[0], 1.0, 1e-12));
    assert!((DeGrooteParams::force_velocity(1.0)[0] - 1.794).abs() < 1e-3 * 1.794);
}

#[test]
fn derivatives_match_finite_differences() {
    let mut m = default_muscle();
    let h = 1e-6;
    for scale in [1.0, 1.3] {
        m.active_force_width_scale = scale;
        let curves: [&dyn Fn(f64) -> [f64; 2]; 4] = [
            &|x| m.active_force_length(x),
            &|x| m.passive_force_length(x),
            &|x| m.tendon_force_length(x - 1.0),
            &|x| DeGrooteParams::force_velocity(x - 1.0),
        ];
        for i in 0..=40 {
            let x = 0.3 + 1.4 * i as f64 / 40.0;
            for f in curves {
                let fd = (f(x + h)[0] - f(x - h)[0]) / (2.0 * h);
                assert!(
                    (f(x)[1] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                    "x {x}: {} vs {fd}",
                    f(x)[1]
                );
            }
        }
    }
}

#[test]
fn force_velocity_inverse_inverts() {
    for i in 0..=20 {
        let v = -1.0 + 0.1 * i as f64;
        let fv = DeGrooteParams::force_velocity(v)[0];
        assert!((DeGrooteParams::force_velocity_inverse(fv) - v).abs() < 1e-12);
    }
}

#[test]
fn shapes() {
    let m = default_muscle();
    // f_L(1) = 1 but its peak is slightly right of 1 (slope 0.160 there, as
    // the published constants give); the width scale keeps f_L(1) = 1.
    assert!((m.active_force_length(1.0)[1] - 0.1602).abs() < 1e-3);
    let mut wide = default_muscle();
    wide.active_force_width_scale = 1.5;
    assert!(close(wide.active_force_length(1.0)[0], 1.0, 1e-12));
    assert!(wide.active_force_length(0.6)[0] > m.active_force_length(0.6)[0]);
    // Passive and force-velocity curves increase.
    let mut last = [f64::NEG_INFINITY; 2];
    for i in 0..=100 {
        let x = MIN_NORM_FIBER_LENGTH + 1.6 * i as f64 / 100.0;
        let p = m.passive_force_length(x)[0];
        let v = DeGrooteParams::force_velocity(-1.0 + 2.0 * i as f64 / 100.0)[0];
        assert!(p > last[0] && v > last[1]);
        last = [p, v];
    }
    let mut off = default_muscle();
    off.ignore_passive_fiber_force = true;
    assert_eq!(off.passive_force_length(1.5), [0.0, 0.0]);
}
