//! Acceptance 3: mass-only scaling (`--mass KG`) of gait2354 and of the
//! cyclist model to 50 and 100 kg: segment mass ratios preserved to
//! 1e-12, total mass exact, inertias with the masses, geometry untouched.

use assert_cmd::Command;
use msk_test_support::reference::reference_file;

fn check(name: &str, rel: &str) {
    let Some(path) = reference_file(name, rel) else {
        return;
    };
    let generic = msk_model::osim::read(&path).unwrap().model;
    let m0 = generic.total_mass();
    let tmp = tempfile::tempdir().unwrap();
    for target in [50.0, 100.0] {
        let out = tmp.path().join(format!("m{target}.osim"));
        Command::cargo_bin("msk-scale")
            .unwrap()
            .args([
                "--model",
                path.to_str().unwrap(),
                "--mass",
                &target.to_string(),
                "--out",
            ])
            .arg(&out)
            .assert()
            .success();
        let scaled = msk_model::osim::read(&out).unwrap().model;
        let total = scaled.total_mass();
        let k = target / m0;
        let mut spread = 0.0f64;
        let mut inertia = 0.0f64;
        for (a, b) in scaled.bodies.iter().zip(&generic.bodies).skip(1) {
            if b.mass > 0.0 {
                spread = spread.max((a.mass / b.mass / k - 1.0).abs());
            }
            for (x, y) in a.inertia.iter().zip(&b.inertia) {
                inertia = inertia.max((x - k * y).abs());
            }
            assert_eq!(a.mass_center, b.mass_center);
        }
        assert_eq!(scaled.markers, generic.markers);
        eprintln!(
            "{rel} -> {target} kg: total {total} (error {:.1e}), mass-ratio spread {spread:.2e}, inertia error {inertia:.1e}",
            total - target
        );
        assert_eq!(total, target, "total mass");
        assert!(spread <= 1e-12);
        assert!(inertia <= 1e-12);
    }
}

#[test]
fn gait2354_mass_only_scaling() {
    check(
        "gait2354_mass_only_scaling",
        "opensim-core/scale_gait2354/gait2354_simbody.osim",
    );
}

#[test]
fn cyclist_mass_only_scaling() {
    check(
        "cyclist_mass_only_scaling",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
    );
}
