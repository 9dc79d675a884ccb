//! Rigid-tendon fibre kinematics (MuscleFixedWidthPennationModel.cpp),
//! building models from `Force`s, and the static-optimization force
//! multiplier of each class (StaticOptimizationTarget.cpp l.91-93 calls
//! `calcInextensibleTendonActiveFiberForce(s, 1.0)`).

use msk_formats::xml::Element;
use msk_model::model::{Force, ForceKind, GeometryPath, Muscle};
use msk_muscle::{MuscleError, MuscleModel};

fn force(class: &str, alpha_opt: f64, parameters: &[(&str, f64)], extra: Vec<Element>) -> Force {
    Force {
        name: "m".into(),
        class: class.into(),
        applies_force: true,
        kind: ForceKind::Muscle(Muscle {
            max_isometric_force: 500.0,
            optimal_fiber_length: 0.12,
            tendon_slack_length: 0.25,
            pennation_angle_at_optimal: alpha_opt,
            max_contraction_velocity: 10.0,
            control: [0.01, 1.0],
            ignore_tendon_compliance: true,
            parameters: parameters
                .iter()
                .map(|(n, v)| (n.to_string(), *v))
                .collect(),
            path: GeometryPath {
                points: vec![],
                wraps: vec![],
                visual: vec![],
            },
        }),
        extra,
    }
}

const CLASSES: [&str; 3] = [
    "Thelen2003Muscle",
    "Millard2012EquilibriumMuscle",
    "DeGrooteFregly2016Muscle",
];

#[test]
fn rigid_tendon_geometry_identities() {
    for class in CLASSES {
        for alpha_opt in [0.0, 0.1, 0.35] {
            let m = MuscleModel::from_force(&force(class, alpha_opt, &[], vec![])).unwrap();
            let h = 0.12 * f64::sin(alpha_opt);
            for i in 0..=20 {
                let lmt = 0.25 + 0.06 + 0.12 * i as f64 / 20.0;
                let s = m.rigid_tendon_fiber(lmt, 0.3);
                // Constant width, L_mt = l_T + l_f cos(alpha), rigid tendon.
                assert!(
                    (s.fiber_length * s.pennation_angle.sin() - h).abs() < 1e-14,
                    "{class}"
                );
                assert!((s.tendon_length + s.fiber_length * s.cos_pennation - lmt).abs() < 1e-14);
                assert!((s.tendon_length - 0.25).abs() < 1e-14);
                assert!((s.cos_pennation - s.pennation_angle.cos()).abs() < 1e-14);
                assert!((s.normalized_fiber_length - s.fiber_length / 0.12).abs() < 1e-15);
                // v_f = L' cos(alpha): and it is the time derivative of l_f.
                assert!((s.fiber_velocity - 0.3 * s.cos_pennation).abs() < 1e-14);
                let dt = 1e-7;
                let fd = (m.rigid_tendon_fiber(lmt + 0.3 * dt, 0.3).fiber_length
                    - m.rigid_tendon_fiber(lmt - 0.3 * dt, 0.3).fiber_length)
                    / (2.0 * dt);
                assert!(
                    (fd - s.fiber_velocity).abs() < 1e-6,
                    "{class}: {fd} vs {}",
                    s.fiber_velocity
                );
                assert!((s.normalized_fiber_velocity - s.fiber_velocity / 1.2).abs() < 1e-15);
            }
        }
    }
}

#[test]
fn short_fibres_are_clamped_like_opensim() {
    // Thelen: the pennation model's minimum h / sin(alpha_max).
    let t = MuscleModel::from_force(&force("Thelen2003Muscle", 0.3, &[], vec![])).unwrap();
    let min = 0.12 * 0.3_f64.sin() / 0.1_f64.acos().sin();
    let s = t.rigid_tendon_fiber(0.25, 1.0);
    assert!((s.fiber_length - min).abs() < 1e-15);
    assert!((s.pennation_angle - 0.1_f64.acos()).abs() < 1e-15);
    assert_eq!(t.so_force_multiplier(&s).unwrap(), 0.0);
    // Millard: also the active curve's minimum (0.4441 l_opt), and a slack
    // tendon stops the fibre.
    let m =
        MuscleModel::from_force(&force("Millard2012EquilibriumMuscle", 0.0, &[], vec![])).unwrap();
    let s = m.rigid_tendon_fiber(0.25 + 0.03, 1.0);
    assert!((s.fiber_length - 0.4441 * 0.12).abs() < 1e-15);
    assert_eq!(s.fiber_velocity, 0.0);
    assert!(s.tendon_length < 0.25);
    assert_eq!(m.so_force_multiplier(&s).unwrap(), 0.0);
}

#[test]
fn defining_values_through_the_model() {
    for class in CLASSES {
        let m = MuscleModel::from_force(&force(class, 0.0, &[], vec![])).unwrap();
        assert_eq!(m.class_name(), class);
        assert!(
            (m.active_force_length(1.0)[0] - 1.0).abs() < 1e-12,
            "{class}"
        );
        assert!(
            (m.force_velocity(0.0).unwrap()[0] - 1.0).abs() < 1e-6,
            "{class}"
        );
        // At l_f = l_opt, isometric, no pennation: F_opt = F0.
        let s = m.rigid_tendon_fiber(0.12 + 0.25, 0.0);
        assert!((s.normalized_fiber_length - 1.0).abs() < 1e-14);
        assert!(
            (m.so_force_multiplier(&s).unwrap() - 1.0).abs() < 1e-6,
            "{class}"
        );
        // Force-velocity inverses invert where the class has one.
        if let Some(v) = m.force_velocity_inverse(m.force_velocity(-0.4).unwrap()[0]) {
            assert!((v + 0.4).abs() < 1e-6, "{class}: {v}");
        }
        // Force-velocity slope against finite differences.
        let h = 1e-6;
        let fd = (m.force_velocity(-0.3 + h).unwrap()[0] - m.force_velocity(-0.3 - h).unwrap()[0])
            / (2.0 * h);
        assert!(
            (m.force_velocity(-0.3).unwrap()[1] - fd).abs() < 1e-4 * fd.abs(),
            "{class}"
        );
    }
}

#[test]
fn so_multiplier_per_class() {
    let alpha = 0.3;
    let (lmt, speed) = (0.25 + 0.11, -0.4);
    // Thelen: f_L f_V cos(alpha), alpha from the real fibre length.
    let t = MuscleModel::from_force(&force(
        "Thelen2003Muscle",
        alpha,
        &[("KshapeActive", 0.5)],
        vec![],
    ))
    .unwrap();
    let s = t.rigid_tendon_fiber(lmt, speed);
    let MuscleModel::Thelen(p) = &t else {
        unreachable!()
    };
    assert_eq!(p.kshape_active, 0.5);
    let fal = p.active_force_length(s.normalized_fiber_length)[0];
    let fv = p
        .force_velocity_inverse(1.0, fal, s.normalized_fiber_velocity)
        .unwrap();
    let got = t.so_force_multiplier(&s).unwrap();
    assert!((got - fal * fv * s.cos_pennation).abs() < 1e-15);
    assert!(fv < 1.0 && got < fal);

    // Millard: cos of the angle of a fibre l~ metres long (the quirk), so
    // cos is nearly 1 although alpha is 0.3+.
    let m = MuscleModel::from_force(&force("Millard2012EquilibriumMuscle", alpha, &[], vec![]))
        .unwrap();
    let s = m.rigid_tendon_fiber(lmt, speed);
    let fal = m.active_force_length(s.normalized_fiber_length)[0];
    let fv = m.force_velocity(s.normalized_fiber_velocity).unwrap()[0];
    let quirk = (0.12 * alpha.sin() / s.normalized_fiber_length)
        .asin()
        .cos();
    let got = m.so_force_multiplier(&s).unwrap();
    assert!((got - fal * fv * quirk).abs() < 1e-15);
    assert!(quirk > 0.99 && s.cos_pennation < 0.96);

    // DeGroote: f_L f_V, no cos(alpha).
    let d =
        MuscleModel::from_force(&force("DeGrooteFregly2016Muscle", alpha, &[], vec![])).unwrap();
    let s = d.rigid_tendon_fiber(lmt, speed);
    let fal = d.active_force_length(s.normalized_fiber_length)[0];
    let fv = d.force_velocity(s.normalized_fiber_velocity).unwrap()[0];
    assert!((d.so_force_multiplier(&s).unwrap() - fal * fv).abs() < 1e-15);
}

#[test]
fn millard_curves_read_from_extra_elements() {
    let curve = Element::new("ActiveForceLengthCurve")
        .with_attr("name", "ActiveForceLengthCurve")
        .with_child(Element::new("minimum_value").with_text("0.05"))
        .with_child(Element::new("max_norm_active_fiber_length").with_text("1.9"));
    let tendon = Element::new("TendonForceLengthCurve")
        .with_child(Element::new("strain_at_one_norm_force").with_text("0.06"))
        .with_child(Element::new("stiffness_at_one_norm_force").with_text("30"))
        .with_child(Element::new("norm_force_at_toe_end").with_text("0.5"))
        .with_child(Element::new("curviness").with_text("0.4"));
    let m = MuscleModel::from_force(&force(
        "Millard2012EquilibriumMuscle",
        0.0,
        &[],
        vec![curve, tendon],
    ))
    .unwrap();
    let MuscleModel::Millard(c) = &m else {
        unreachable!()
    };
    assert_eq!(c.active_force_length.minimum_value, 0.05);
    assert_eq!(c.active_force_length.max_norm_active_fiber_length, 1.9);
    assert_eq!(c.active_force_length.transition_norm_fiber_length, 0.73);
    assert_eq!(m.active_force_length(0.2)[0], 0.05);
    assert_eq!(c.tendon_force_length.stiffness_at_one_norm_force, 30.0);
    assert!((m.tendon_force_length(0.06)[0] - 1.0).abs() < 1e-12);

    // Partly set optional properties are an error, as in OpenSim.
    let partial = Element::new("FiberForceLengthCurve")
        .with_child(Element::new("curviness").with_text("0.5"));
    let err = MuscleModel::from_force(&force(
        "Millard2012EquilibriumMuscle",
        0.0,
        &[],
        vec![partial],
    ))
    .unwrap_err();
    assert!(err.to_string().contains("all set or all empty"), "{err}");
    let bad = Element::new("ForceVelocityCurve")
        .with_child(Element::new("isometric_slope").with_text("five"));
    let err = MuscleModel::from_force(&force("Millard2012EquilibriumMuscle", 0.0, &[], vec![bad]))
        .unwrap_err();
    assert!(err.to_string().contains("isometric_slope"), "{err}");
}

#[test]
fn unsupported_and_non_muscles() {
    let err = MuscleModel::from_force(&force("Schutte1993Muscle_Deprecated", 0.0, &[], vec![]))
        .unwrap_err();
    assert!(
        matches!(err, MuscleError::InMuscle { .. })
            || matches!(err, MuscleError::UnsupportedClass { .. })
    );
    assert!(err.to_string().contains("Schutte1993Muscle_Deprecated"));
    let mut f = force("Thelen2003Muscle", 0.0, &[], vec![]);
    f.kind = ForceKind::Other;
    assert!(matches!(
        MuscleModel::from_force(&f),
        Err(MuscleError::NotAMuscle { .. })
    ));
    let err = MuscleModel::from_force(&force("Thelen2003Muscle", 0.0, &[("Flen", 0.9)], vec![]))
        .unwrap_err();
    assert!(err.to_string().contains("Flen"), "{err}");
}
