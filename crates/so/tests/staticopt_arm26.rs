//! `opensim-core/staticopt_arm26`: the AnalyzeTool setup run through
//! `msk-so`'s library path, compared with OpenSim's standards by its own
//! metric (`Storage::compareColumnRMS`), for Thelen2003Muscle and for the
//! same model with every muscle renamed to Millard2012EquilibriumMuscle
//! (`Object::renameType` in testStaticOptimization.cpp).

use std::path::Path;

use msk_formats::compare::compare_column_rms;
use msk_formats::read_storage;
use msk_so::cli::{config, run, Args};
use msk_test_support::reference::reference_file;

fn args(setup: &Path, out: &Path, match_ipopt: bool) -> Args {
    Args {
        match_ipopt,
        ..Args::for_setup(setup, out)
    }
}

fn worst(result: &Path, standard: &Path) -> f64 {
    let r = read_storage(result).unwrap();
    let s = read_storage(standard).unwrap();
    let rms = compare_column_rms(&r, &s);
    assert_eq!(rms.len(), 6, "all six muscles compared: {rms:?}");
    println!("{}: {rms:?}", standard.display());
    rms.iter().map(|(_, v)| *v).fold(0.0, f64::max)
}

/// The curve defaults of OpenSim's Millard2012EquilibriumMuscle when the
/// Millard standards were made (commit e1936439c, 2012-08-01, "static
/// standards updated to reflect changes in active force length curve"):
/// `ActiveForceLengthCurve` transition 0.6259 (now 0.73), maximum 1.5959
/// (now 1.8123), minimum value 0.01 (now 0.1); `ForceVelocityCurve`
/// eccentric multiplier 1.8 (now 1.4), concentric curviness 0.5 (now 0.6).
/// A renamed Thelen muscle has no curve elements, so it takes whatever the
/// defaults are; written explicitly, the model means the same thing to
/// today's parser.
const MILLARD_2012_CURVES: &str = "<ActiveForceLengthCurve>\
<min_norm_active_fiber_length>0.4441</min_norm_active_fiber_length>\
<transition_norm_fiber_length>0.6259</transition_norm_fiber_length>\
<max_norm_active_fiber_length>1.5959</max_norm_active_fiber_length>\
<shallow_ascending_slope>0.8616</shallow_ascending_slope>\
<minimum_value>0.01</minimum_value></ActiveForceLengthCurve>\
<ForceVelocityCurve>\
<max_eccentric_velocity_force_multiplier>1.8</max_eccentric_velocity_force_multiplier>\
<concentric_curviness>0.5</concentric_curviness></ForceVelocityCurve>";

/// `text` with `curves` inserted as the first children of every
/// `<Thelen2003Muscle>` element.
fn with_curves(text: &str, curves: &str) -> String {
    let mut parts = text.split("<Thelen2003Muscle ");
    let mut out = parts.next().unwrap_or_default().to_string();
    for part in parts {
        let end = part.find('>').unwrap() + 1;
        out.push_str("<Thelen2003Muscle ");
        out.push_str(&part[..end]);
        out.push_str(curves);
        out.push_str(&part[end..]);
    }
    out
}

fn check(class: &str, act_tol: f64, force_tol: Option<f64>) {
    check_with(class, None, false, act_tol, force_tol);
}

/// Run the setup (optionally with `curves` in every muscle and in
/// `--match-ipopt` mode); returns the worst force RMS.
fn check_with(
    class: &str,
    curves: Option<&str>,
    match_ipopt: bool,
    act_tol: f64,
    force_tol: Option<f64>,
) -> f64 {
    let Some(dir) = reference_file(&format!("arm26_{class}"), "opensim-core/staticopt_arm26")
    else {
        return 0.0;
    };
    let tmp = tempfile::tempdir().unwrap();
    let setup = dir.join("arm26_Setup_StaticOptimization.xml");
    let a = args(&setup, tmp.path(), match_ipopt);
    let mut c = config(&a).unwrap();
    if class != "Thelen2003Muscle" {
        let mut text = std::fs::read_to_string(dir.join("arm26.osim")).unwrap();
        if let Some(curves) = curves {
            text = with_curves(&text, curves);
        }
        let model = tmp.path().join("arm26.osim");
        std::fs::write(&model, text.replace("Thelen2003Muscle", class)).unwrap();
        c.model = model;
    }
    let paths = run(&c, false, tmp.path()).unwrap();
    let std = |s: &str| dir.join(format!("std_{class}_arm26_StaticOptimization_{s}.sto"));
    let act = worst(&paths[0], &std("activation"));
    let force = worst(&paths[1], &std("force"));
    println!(
        "{class} (curves {}, match_ipopt {match_ipopt}): worst activation RMS {act:.5}, worst force RMS {force:.4} N",
        curves.is_some()
    );
    assert!(act < act_tol, "{class}: activation RMS {act}");
    let diag = read_storage(&paths[2]).unwrap();
    let k = diag.column_index("residual_relative").unwrap();
    let r = diag.column(k).fold(0.0, f64::max);
    println!("{class}: worst relative equality residual {r:e}");
    assert!(r < 1e-8, "equality residual {r}");
    if let Some(tol) = force_tol {
        assert!(force < tol, "{class}: force RMS {force}");
    }
    force
}

#[test]
fn thelen() {
    check("Thelen2003Muscle", 0.025, Some(4.0));
}

/// Millard activations within 0.04 and the equality rows.
#[test]
fn millard_activations() {
    check("Millard2012EquilibriumMuscle", 0.04, None);
}

/// Thelen at OpenSim's IPOPT stopping point (`--match-ipopt`): measured
/// 0.72 N, activations 0.0008 (exact optimum 1.07 N, 0.0014).
#[test]
fn thelen_match_ipopt() {
    check_with("Thelen2003Muscle", None, true, 0.025, Some(4.0));
}

/// Millard forces within 5 N as OpenSim's own test compares them: today's
/// curve defaults at IPOPT's stopping point (`--match-ipopt`), measured
/// 4.95 N (BICshort); the exact optimum is 5.03 N. The margin is thin
/// because the standard was made by the 2012 Millard curves
/// ([`millard_2012_curves`]: 1.38 N), not because of the solver: the
/// standard's F_opt = force / activation differs from today's by -6% to
/// +34% with the fibre length, which the 2012 active-force-length curve
/// (maximum 1.5959, now 1.8123) explains.
#[test]
fn millard_forces() {
    let matched = check_with("Millard2012EquilibriumMuscle", None, true, 0.04, Some(5.0));
    println!("Millard today's curves at IPOPT's stopping point: {matched:.4} N");
}

/// The Millard standards with the curve defaults of their time
/// (`MILLARD_2012_CURVES`), exact optimum: measured 1.38 N and 0.012
/// activation (today's defaults: 5.03 N and 0.025).
#[test]
fn millard_2012_curves() {
    check_with(
        "Millard2012EquilibriumMuscle",
        Some(MILLARD_2012_CURVES),
        false,
        0.04,
        Some(2.0),
    );
}
