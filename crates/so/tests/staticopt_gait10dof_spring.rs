//! `opensim-core/staticopt_gait10dof_spring` (testModelWithPassiveForces):
//! gait10dof18musc with an ankle CoordinateLimitForce, weak reserves and
//! pelvis residuals from an actuator file, ground reactions, step_interval
//! 10; compared with OpenSim's standards by `Storage::compareColumnRMS`.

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

fn worst(result: &Path, standard: &Path, expected: usize) -> f64 {
    let r = read_storage(result).unwrap();
    let s = read_storage(standard).unwrap();
    let rms = compare_column_rms(&r, &s);
    assert_eq!(rms.len(), expected, "columns compared: {rms:?}");
    println!("{}: {rms:?}", standard.display());
    rms.iter().map(|(_, v)| *v).fold(0.0, f64::max)
}

/// Worst (activation, force) RMS against the standards.
fn gait10dof_spring(check_force: bool, match_ipopt: bool) -> (f64, f64) {
    let Some(dir) = reference_file(
        "gait10dof_spring",
        "opensim-core/staticopt_gait10dof_spring",
    ) else {
        return (0.0, 0.0);
    };
    let tmp = tempfile::tempdir().unwrap();
    let c = config(&args(
        &dir.join("staticoptimization_spring_Setup.xml"),
        tmp.path(),
        match_ipopt,
    ))
    .unwrap();
    let paths = run(&c, false, tmp.path()).unwrap();
    let std = |s: &str| {
        dir.join(format!(
            "std_walk_subject01_ankle_spring_StaticOptimization_{s}.sto"
        ))
    };
    let result = read_storage(&paths[0]).unwrap();
    let standard = read_storage(&std("activation")).unwrap();
    assert_eq!(result.nrows(), standard.nrows(), "step_interval 10 frames");
    for (a, b) in result.time.iter().zip(&standard.time) {
        assert!((a - b).abs() < 1e-6, "frame times {a} vs {b}");
    }
    let act = worst(&paths[0], &std("activation"), 28);
    // Every column of OpenSim's force file: the 28 actuators, the ankle
    // spring's force and potential energy, the two ground reactions' 9.
    let force = worst(&paths[1], &std("force"), 48);
    println!(
        "gait10dof spring (match_ipopt {match_ipopt}): worst activation RMS {act:.5}, worst force RMS {force:.4} N"
    );
    assert!(act < 0.025, "activation RMS {act}");
    let diag = read_storage(&paths[2]).unwrap();
    let k = diag.column_index("residual_relative").unwrap();
    let r = diag.column(k).fold(0.0, f64::max);
    println!("gait10dof spring: worst relative equality residual {r:e}");
    assert!(r < 1e-8, "equality residual {r}");
    if check_force {
        assert!(force < 3.0, "force RMS {force}");
    }
    (act, force)
}

/// The exact optimum: activations within 0.025 (measured 0.0024) and the
/// equality rows to 1e-8 at every frame.
#[test]
fn activations_and_equations_of_motion() {
    gait10dof_spring(false, false);
}

/// Forces within 3 N in `--match-ipopt` mode (the barrier point at
/// mu = 0.25 x the setup's optimizer_convergence_criterion 1e-4), which is
/// what OpenSim's file records: measured 2.74 N (tib_ant_l), activations
/// 0.0012. The exact optimum is 5.28 N away (kept as the CLI default, and
/// asserted here to be farther): OpenSim's IPOPT stops with lower-bound
/// activations at up to 0.0012 instead of 0.0001 (tib_ant_l at t = 0.5),
/// and x 3000-6000 N of F0 that is 3-7 N. The factor is a measured
/// compromise (`msk_so::barrier::IPOPT_MU_PER_TOLERANCE`): IPOPT's own
/// floor, mu = tol / 11, gives 4.1 N here because tib_ant_l is weakly
/// bound and IPOPT stops before it reaches that central path.
#[test]
fn forces_at_ipopt_stopping_point() {
    let (_, matched) = gait10dof_spring(true, true);
    let (_, exact) = gait10dof_spring(false, false);
    assert!(matched <= exact, "match {matched} N vs exact {exact} N");
}
