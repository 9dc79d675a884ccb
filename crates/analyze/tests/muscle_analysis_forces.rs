//! MuscleAnalysis forces of rigid-tendon muscles against values computed
//! by hand from the classes' published curves (issue 18, defect 7).
//!
//! The model (`tests/data/sliders_and_pendulum.osim`) pulls a block on a
//! slider with each muscle, so that the path length is the slider
//! coordinate, its rate the coordinate's rate, and the moment arm about
//! the slider -1 (the path lengthens as the coordinate grows). With no
//! pennation the fibre is the path minus the tendon slack length.
//!
//! - Thelen2003Muscle, held still (x_a = 0.31 m): f_V = 1, so the tendon
//!   force is F0 (a f_L + f_PE) with Thelen's Gaussian f_L and exponential
//!   f_PE (Thelen 2003, eqs. 1-2; `Thelen2003Muscle::calcfal/calcfpe`), at
//!   the model's `default_activation` 0.2, or at a states file's activation.
//! - DeGrooteFregly2016Muscle, lengthening at 0.05 m/s (x_b = 0.30 + 0.05 t):
//!   F0 (a f_L f_V + f_PE) at the class's default activation 0.5, with De
//!   Groote et al. (2016)'s curves (constants from
//!   `OpenSim/Actuators/DeGrooteFregly2016Muscle.h`).
//!
//! The same model with the Thelen muscle made a rigid-tendon Millard2012EquilibriumMuscle, and the
//! DeGroote one as it is, run through OpenSim 4.6's AnalyzeTool gives every
//! MuscleAnalysis file equal to msk's at 8 decimals (OpenSim 4.6 rejects a
//! rigid-tendon Thelen2003Muscle).

mod analyses_support;

use std::ffi::OsStr;

use analyses_support::{column, model_path, read, run_ok, times_64hz, write_motion};
use msk_formats::storage::{write_storage, Precision, Table, WriteOptions};

fn motion(t: f64) -> [f64; 3] {
    [0.31, 0.30 + 0.05 * t, 0.0]
}

/// Thelen's isometric tendon force at activation `a`, 0.31 m path.
fn thelen_isometric(a: f64) -> f64 {
    let ln: f64 = (0.31 - 0.2) / 0.1;
    let fal = (-(ln - 1.0).powi(2) / 0.45).exp();
    let fpe = ((5.0 * (ln - 1.0) / 0.6).exp() - 1.0) / (5.0_f64.exp() - 1.0);
    1000.0 * (a * fal + fpe)
}

/// De Groote's active f_L, passive f_PE and f_V.
fn degroote_curves(ln: f64, vn: f64) -> (f64, f64, f64) {
    let b = [
        [
            0.8150671134243542,
            1.055033428970575,
            0.162384573599574,
            0.063303448465465,
        ],
        [
            0.433004984392647,
            0.716775413397760,
            -0.029947116970696,
            0.200356847296188,
        ],
        [0.1, 1.0, 0.353553390593274, 0.0],
    ];
    let fal: f64 = b
        .iter()
        .map(|[b1, b2, b3, b4]| b1 * (-0.5 * (ln - b2).powi(2) / (b3 + b4 * ln).powi(2)).exp())
        .sum();
    let (kpe, e0) = (4.0_f64, 0.6);
    let offset = (kpe * (0.2 - 1.0) / e0).exp();
    let fpe = ((kpe * (ln - 1.0) / e0).exp() - offset) / (kpe.exp() - offset);
    let (d1, d2, d3, d4) = (-0.3211346127989808, -8.149, -0.374, 0.8825327733249912);
    let x = d2 * vn + d3;
    let fv = d1 * (x + (x * x + 1.0).sqrt()).ln() + d4;
    (fal, fpe, fv)
}

fn run(dir: &std::path::Path, extra: &[&OsStr]) -> std::path::PathBuf {
    let out = dir.join("out");
    let mut args: Vec<&OsStr> = vec![OsStr::new("muscle-analysis"), OsStr::new("--model")];
    let model = model_path();
    args.push(model.as_os_str());
    args.extend_from_slice(extra);
    args.extend([
        OsStr::new("--out-dir"),
        out.as_os_str(),
        OsStr::new("--coordinates-for-moment-arms"),
        OsStr::new("x_a,x_b"),
    ]);
    run_ok(&args);
    out
}

#[test]
fn rigid_tendon_forces_match_the_curves_by_hand() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mot = write_motion(dir.path(), "motion.mot", &times_64hz(65), motion);
    let out = run(dir.path(), &[OsStr::new("--coordinates"), mot.as_os_str()]);
    let file = |q: &str| read(&out.join(format!("sliders_MuscleAnalysis_{q}.sto")));
    let (tendon, active, passive) = (
        file("TendonForce"),
        file("ActiveFiberForce"),
        file("PassiveFiberForce"),
    );
    let (velocity, power) = (file("FiberVelocity"), file("MuscleActuatorPower"));
    let (arm_a, moment_a) = (file("MomentArm_x_a"), file("Moment_x_a"));
    let (arm_b, moment_b) = (file("MomentArm_x_b"), file("Moment_x_b"));
    assert_eq!(tendon.nrows(), 65);

    // 8 decimals are written; the forces are hundreds of newtons.
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-7 * b.abs().max(1.0),
            "{what}: {a} vs {b}"
        );
    };
    let thelen = thelen_isometric(0.2);
    for (f, &t) in tendon.time.iter().enumerate() {
        close(column(&tendon, "thelen")[f], thelen, "Thelen tendon force");
        close(column(&velocity, "thelen")[f], 0.0, "Thelen fibre velocity");
        close(
            column(&arm_a, "thelen")[f],
            -1.0,
            "Thelen moment arm about x_a",
        );
        close(column(&moment_a, "thelen")[f], -thelen, "Thelen moment");
        close(
            column(&arm_b, "thelen")[f],
            0.0,
            "Thelen moment arm about x_b",
        );

        let length = 0.30 + 0.05 * t;
        let (ln, vn) = ((length - 0.18) / 0.12, 0.05 / (10.0 * 0.12));
        let (fal, fpe, fv) = degroote_curves(ln, vn);
        let (a, f0) = (0.5, 500.0);
        close(
            column(&active, "degroote")[f],
            f0 * a * fal * fv,
            "DeGroote active force",
        );
        close(
            column(&passive, "degroote")[f],
            f0 * fpe,
            "DeGroote passive force",
        );
        let total = f0 * (a * fal * fv + fpe);
        close(
            column(&tendon, "degroote")[f],
            total,
            "DeGroote tendon force",
        );
        close(
            column(&velocity, "degroote")[f],
            0.05,
            "DeGroote fibre velocity",
        );
        close(
            column(&power, "degroote")[f],
            -0.05 * total,
            "DeGroote actuator power",
        );
        close(column(&arm_b, "degroote")[f], -1.0, "DeGroote moment arm");
        close(column(&moment_b, "degroote")[f], -total, "DeGroote moment");
    }
}

#[test]
fn a_states_file_gives_the_activation() {
    let dir = tempfile::tempdir().expect("temp dir");
    let labels = [
        "x_a",
        "x_b",
        "theta",
        "thelen.activation",
        "/forceset/degroote/activation",
    ];
    let mut table = Table::new("states", labels.iter().map(|s| s.to_string()).collect());
    for t in times_64hz(65) {
        let [xa, xb, th] = motion(t);
        table.push_row(t, &[xa, xb, th, 0.6, 0.25]).expect("row");
    }
    let states = dir.path().join("states.sto");
    write_storage(
        &states,
        &table,
        &WriteOptions {
            precision: Precision::RoundTrip,
        },
    )
    .expect("states");
    let out = run(dir.path(), &[OsStr::new("--states"), states.as_os_str()]);
    let tendon = read(&out.join("sliders_MuscleAnalysis_TendonForce.sto"));
    let active = read(&out.join("sliders_MuscleAnalysis_ActiveFiberForce.sto"));
    for (f, &t) in tendon.time.iter().enumerate() {
        let want = thelen_isometric(0.6);
        let got = column(&tendon, "thelen")[f];
        assert!((got - want).abs() < 1e-6, "t={t}: {got} vs {want}");
        let (ln, vn) = ((0.30 + 0.05 * t - 0.18) / 0.12, 0.05 / 1.2);
        let (fal, _, fv) = degroote_curves(ln, vn);
        let got = column(&active, "degroote")[f];
        assert!((got - 500.0 * 0.25 * fal * fv).abs() < 1e-6, "t={t}: {got}");
    }
}
