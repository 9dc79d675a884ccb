//! Thelen2003Muscle curves (OpenSim/Actuators/Thelen2003Muscle.cpp calcfal
//! l.1419, calcfpe l.1440, calcfse l.1273, calcdlceN l.1509, calcfvInv
//! l.1664) with the defaults of its constructProperties (l.177-190).

use msk_muscle::{MuscleGeometry, ThelenParams};

fn default_muscle() -> ThelenParams {
    ThelenParams {
        geometry: MuscleGeometry {
            max_isometric_force: 1000.0,
            optimal_fiber_length: 0.1,
            tendon_slack_length: 0.2,
            pennation_angle_at_optimal: 0.0,
            max_contraction_velocity: 10.0,
        },
        fmax_tendon_strain: 0.04,
        fmax_muscle_strain: 0.6,
        kshape_active: 0.45,
        kshape_passive: 5.0,
        af: 0.25,
        flen: 1.4,
        fv_linear_extrap_threshold: 0.95,
        maximum_pennation_angle: 0.1_f64.acos(),
        minimum_activation: 0.01,
    }
}

#[test]
fn defining_points() {
    let t = default_muscle();
    assert_eq!(t.active_force_length(1.0), [1.0, 0.0]);
    // f_PE reaches 1 at FmaxMuscleStrain, is 0 below optimal length.
    assert!((t.passive_force_length(1.6)[0] - 1.0).abs() < 1e-14);
    assert_eq!(t.passive_force_length(0.9), [0.0, 0.0]);
    // f_SE reaches 1 at FmaxTendonStrain, 0.33 at the toe (C1 there).
    assert!((t.tendon_force_length(0.04)[0] - 1.0).abs() < 1e-14);
    let e3 = 3.0_f64.exp();
    let e_toe = 99.0 * 0.04 * e3 / (166.0 * e3 - 67.0);
    let (below, above) = (
        t.tendon_force_length(e_toe - 1e-12),
        t.tendon_force_length(e_toe + 1e-12),
    );
    assert!((below[0] - 0.33).abs() < 1e-10 && (above[0] - 0.33).abs() < 1e-10);
    assert!(
        (below[1] - above[1]).abs() < 1e-8 * above[1],
        "{below:?} {above:?}"
    );
    // Thelen 2003 reports e_toe = 0.609 e0 (rounded).
    assert!((e_toe / 0.04 - 0.609).abs() < 1e-3);
}

type Curve<'a> = dyn Fn(f64) -> [f64; 2] + 'a;

#[test]
fn derivatives_match_finite_differences() {
    let t = default_muscle();
    let h = 1e-7;
    let curves: [(&Curve, &str); 3] = [
        (&|x| t.active_force_length(x), "fal"),
        (&|x| t.passive_force_length(x), "fpe"),
        (&|x| t.tendon_force_length((x - 0.4) * 0.05), "fse"),
    ];
    for i in 0..200 {
        let x = 0.4 + 1.5 * (i as f64 + 0.5) / 200.0;
        for (f, name) in curves {
            let fd = (f(x + h)[0] - f(x - h)[0]) / (2.0 * h);
            let d = if name == "fse" {
                f(x)[1] * 0.05
            } else {
                f(x)[1]
            };
            assert!(
                (d - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                "{name} at {x}: {d} vs {fd}"
            );
        }
    }
}

#[test]
fn force_velocity_inverse_round_trips_and_is_isometric_at_zero() {
    let t = default_muscle();
    for &a in &[1.0, 0.5, 0.05] {
        for &fal in &[1.0, 0.6] {
            // f_V(0) = 1 at every activation and length.
            let fv0 = t.force_velocity_inverse(a, fal, 0.0).unwrap();
            assert!((fv0 - 1.0).abs() < 1e-6, "{fv0}");
            for i in 0..=30 {
                let v = -1.2 + 2.4 * i as f64 / 30.0;
                let fv = t.force_velocity_inverse(a, fal, v).unwrap();
                // Back through Thelen's eq. 6/7: same velocity (to calcfvInv's
                // 1e-6 tolerance, one extra Newton step makes it much tighter).
                let v_back = t.fiber_velocity_from_force(a, fal, a * fal * fv);
                assert!(
                    fv == 0.0 || (v_back - v).abs() < 1e-6,
                    "a {a} fal {fal} v {v}: {v_back}"
                );
                // Lengthening gives more force, up to Flen.
                if v > 0.0 {
                    assert!(fv > 1.0 && fv < 1.4 + 2.0 * v, "{fv}");
                }
            }
        }
    }
    // The curve does not depend on f_L (Thelen's eq. 7 scales with a f_L).
    let a = t.force_velocity_inverse(1.0, 1.0, -0.3).unwrap();
    let b = t.force_velocity_inverse(1.0, 0.37, -0.3).unwrap();
    assert!((a - b).abs() < 1e-9);
}

#[test]
fn velocity_relation_is_c1_at_the_extrapolation_threshold() {
    let t = default_muscle();
    let fm0 = 0.95 * 1.4;
    let h = 1e-9;
    let (l, r) = (
        t.fiber_velocity_from_force(1.0, 1.0, fm0 - h),
        t.fiber_velocity_from_force(1.0, 1.0, fm0 + h),
    );
    let dl = t.fiber_velocity_from_force_derivative(1.0, 1.0, fm0 - h);
    let dr = t.fiber_velocity_from_force_derivative(1.0, 1.0, fm0 + h);
    assert!((r - l).abs() < 1e-6);
    assert!((dl - dr).abs() < 1e-4 * dr.abs(), "{dl} {dr}");
    // Concentric side: v(Fm = 0) = -(0.25 + 0.75 a) (one maximum velocity at a = 1).
    assert!((t.fiber_velocity_from_force(1.0, 1.0, 0.0) + 1.0).abs() < 1e-15);
}

#[test]
fn invalid_parameters_rejected() {
    let mut t = default_muscle();
    t.flen = 1.0;
    assert!(t.validate().is_err());
    let mut t = default_muscle();
    t.fv_linear_extrap_threshold = 0.5;
    assert!(t.validate().is_err());
    assert!(default_muscle().validate().is_ok());
}
