//! The force file holds what OpenSim 4.6's StaticOptimization writes: the
//! ForceReporter table "ModelForces" with every force that applies force
//! in ForceSet order (actuators' forces, a CoordinateLimitForce's force and
//! potential energy, a PointToPointSpring's and a BushingForce's forces on
//! their bodies), then each ExternalForce's force, point and torque; and
//! every output's header records the run's settings (`msk_*` keys).
//!
//! The model (`tests/data/records.osim`) is the one OpenSim 4.6's
//! AnalyzeTool ran to fix the expected labels: its force file has exactly
//! these columns, and its values agree with msk-so's to the 12 printed
//! digits. Here the values are checked against closed forms of each force
//! at the states msk-so solved.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use msk_formats::{read_storage, Table};
use msk_so::cli::{config, run, Args};
use msk_so::{frames, StateOptions};
use nalgebra::{Rotation3, Vector3};

const MODEL: &str = include_str!("data/records.osim");

const LOADS: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <ExternalLoads name="hand_loads">
    <objects>
      <ExternalForce name="hand">
        <applied_to_body>arm</applied_to_body>
        <force_expressed_in_body>block</force_expressed_in_body>
        <point_expressed_in_body>block</point_expressed_in_body>
        <force_identifier>hand_v</force_identifier>
        <point_identifier>hand_p</point_identifier>
        <torque_identifier>hand_t</torque_identifier>
        <data_source_name>hand</data_source_name>
      </ExternalForce>
    </objects>
    <datafile>hand.mot</datafile>
  </ExternalLoads>
</OpenSimDocument>
"#;

/// The hand load's force, point (both in the block's frame) and torque at `t`.
fn hand(t: f64) -> [Vector3<f64>; 3] {
    [
        Vector3::new(5.0 + t, -3.0, 1.0),
        Vector3::new(0.3, 0.2 + 0.1 * t, 0.05),
        Vector3::new(0.1, 0.2, 0.3 * t),
    ]
}

fn write_table(path: &Path, name: &str, labels: &[&str], in_degrees: bool, rows: &[Vec<f64>]) {
    let mut text = format!(
        "{name}\nversion=1\nnRows={}\nnColumns={}\ninDegrees={}\nendheader\ntime\t{}\n",
        rows.len(),
        labels.len() + 1,
        if in_degrees { "yes" } else { "no" },
        labels.join("\t")
    );
    for r in rows {
        let cells: Vec<String> = r.iter().map(|v| format!("{v:.12}")).collect();
        text.push_str(&cells.join("\t"));
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}

/// The trial's files in `dir`: the model, 1 s of motion at 100 Hz (x = 0.1
/// sin 2 pi t m; theta = 30 + 25 sin 2 pi t deg, through the limit's zero,
/// transition and linear regions) and the hand load.
pub fn write_trial(dir: &Path) -> [PathBuf; 3] {
    let model = dir.join("records.osim");
    std::fs::write(&model, MODEL).unwrap();
    let motion: Vec<Vec<f64>> = (0..=100)
        .map(|i| {
            let t = i as f64 / 100.0;
            let s = (2.0 * PI * t).sin();
            vec![t, 0.1 * s, 30.0 + 25.0 * s]
        })
        .collect();
    let coordinates = dir.join("motion.mot");
    write_table(&coordinates, "motion", &["x", "theta"], true, &motion);
    let load_rows: Vec<Vec<f64>> = (0..=100)
        .map(|i| {
            let t = i as f64 / 100.0;
            let mut r = vec![t];
            for v in hand(t) {
                r.extend(v.iter());
            }
            r
        })
        .collect();
    let labels = [
        "hand_vx", "hand_vy", "hand_vz", "hand_px", "hand_py", "hand_pz", "hand_tx", "hand_ty",
        "hand_tz",
    ];
    write_table(&dir.join("hand.mot"), "hand", &labels, false, &load_rows);
    let loads = dir.join("hand.xml");
    std::fs::write(&loads, LOADS).unwrap();
    [model, coordinates, loads]
}

/// msk-so on the trial from 0.1 to 0.9 s: the three files written.
fn solve(dir: &Path) -> [PathBuf; 3] {
    let [model, coordinates, loads] = write_trial(dir);
    let out = dir.join("out");
    let args = Args {
        setup: None,
        model: Some(model),
        coordinates: Some(coordinates),
        external_loads: Some(loads),
        time: Some(vec![0.1, 0.9]),
        prefix: Some("records".into()),
        ..Args::for_setup(Path::new(""), &out)
    };
    let c = config(&args).unwrap();
    let paths = run(&c, false, &out).unwrap();
    [paths[0].clone(), paths[1].clone(), paths[2].clone()]
}

/// The columns of OpenSim 4.6's force file for this model and loads.
const OPENSIM_LABELS: [&str; 37] = [
    "push_x",
    "theta_limit",
    "PotentialEnergy",
    "tip_pull",
    "tip_spring.ground.force.X",
    "tip_spring.ground.force.Y",
    "tip_spring.ground.force.Z",
    "tip_spring.ground.point.X",
    "tip_spring.ground.point.Y",
    "tip_spring.ground.point.Z",
    "tip_spring.arm.force.X",
    "tip_spring.arm.force.Y",
    "tip_spring.arm.force.Z",
    "tip_spring.arm.point.X",
    "tip_spring.arm.point.Y",
    "tip_spring.arm.point.Z",
    "pin_bushing.block_bushing.force.X",
    "pin_bushing.block_bushing.force.Y",
    "pin_bushing.block_bushing.force.Z",
    "pin_bushing.block_bushing.torque.X",
    "pin_bushing.block_bushing.torque.Y",
    "pin_bushing.block_bushing.torque.Z",
    "pin_bushing.arm_bushing.force.X",
    "pin_bushing.arm_bushing.force.Y",
    "pin_bushing.arm_bushing.force.Z",
    "pin_bushing.arm_bushing.torque.X",
    "pin_bushing.arm_bushing.torque.Y",
    "pin_bushing.arm_bushing.torque.Z",
    "arm_hand_Fx",
    "arm_hand_Fy",
    "arm_hand_Fz",
    "arm_hand_px",
    "arm_hand_py",
    "arm_hand_pz",
    "arm_hand_Tx",
    "arm_hand_Ty",
    "arm_hand_Tz",
];

#[test]
fn force_file_has_opensims_columns_and_header() {
    let dir = tempfile::tempdir().unwrap();
    let [act, force, _] = solve(dir.path());
    let f = read_storage(&force).unwrap();
    assert_eq!(f.name, "ModelForces");
    assert_eq!(
        f.labels, OPENSIM_LABELS,
        "OpenSim 4.6's columns, in its order"
    );
    let a = read_storage(&act).unwrap();
    assert_eq!(a.name, "Static Optimization");
    assert_eq!(a.labels, ["push_x", "tip_pull"]);
    let text = std::fs::read_to_string(&force).unwrap();
    assert!(
        text.contains(
            "\nThis file contains the forces exerted on a model during a simulation.\n\n\
             A force is a generalized force, meaning that it can be either a force (N) or a torque (Nm).\n"
        ),
        "ForceReporter's description"
    );
}

/// The settings every output records in its header.
#[test]
fn every_output_records_the_run_settings() {
    let dir = tempfile::tempdir().unwrap();
    let files = solve(dir.path());
    let abs = |name: &str| {
        std::path::absolute(dir.path().join(name))
            .unwrap()
            .display()
            .to_string()
    };
    for path in &files {
        let t = read_storage(path).unwrap();
        let get = |k: &str| {
            t.metadata
                .iter()
                .find(|(key, _)| key == k)
                .map(|(_, v)| v.clone())
                .unwrap_or_else(|| panic!("{}: no {k}", path.display()))
        };
        assert_eq!(get("msk_coordinates_file"), abs("motion.mot"));
        assert_eq!(get("msk_lowpass_hz"), "-1");
        assert_eq!(get("msk_time_range"), "0.1 0.9");
        assert_eq!(get("msk_external_loads_file"), abs("hand.xml"));
        assert_eq!(get("msk_model_file"), abs("records.osim"));
    }
}

/// Simbody's `stepUp`.
fn step_up(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * u * (10.0 + u * (6.0 * u - 15.0))
}

fn column<'a>(t: &'a Table, row: usize, label: &str) -> &'a [f64] {
    let j = t
        .column_index(label)
        .unwrap_or_else(|| panic!("no {label}"));
    &t.row(row)[j..]
}

fn close(got: &[f64], want: &Vector3<f64>, what: &str, t: f64) {
    for (g, w) in got.iter().zip(want.iter()) {
        assert!(
            (g - w).abs() < 1e-7 * (1.0 + w.abs()),
            "{what} at t = {t}: {:?} vs {want:?}",
            &got[..3]
        );
    }
}

/// Each force's record values against its closed form at the states
/// msk-so solved (the block moves along ground x, the arm's origin is 0.1
/// above it and rotates by theta about z).
#[test]
fn record_values_match_each_forces_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let [act, force, _] = solve(dir.path());
    let f = read_storage(&force).unwrap();
    let a = read_storage(&act).unwrap();
    let model = msk_model::osim::read(&dir.path().join("records.osim")).unwrap();
    let motion_path = dir.path().join("motion.mot");
    let motion = read_storage(&motion_path).unwrap();
    let options = StateOptions {
        time_range: Some([0.1, 0.9]),
        ..StateOptions::default()
    };
    let states = frames(&model.model, &motion, &motion_path, &options).unwrap();
    assert_eq!(states.len(), f.nrows());
    let w = PI / 180.0;
    let mut regions = [0usize; 3];
    for i in 0..f.nrows() {
        let t = f.time[i];
        assert!((t - states.time[i]).abs() < 1e-9);
        let (q, qd, _) = states.state(i);
        let (x, theta, theta_dot) = (q[0], q[1], qd[1]);
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), theta);
        let block = Vector3::new(x, 0.0, 0.0);
        let arm = Vector3::new(x, 0.1, 0.0);

        // Actuators: a F_opt (activations printed to 8 decimals).
        assert!((column(&f, i, "push_x")[0] - 100.0 * a.row(i)[0]).abs() < 1e-6);
        assert!((column(&f, i, "tip_pull")[0] - 50.0 * a.row(i)[1]).abs() < 1e-6);

        // CoordinateLimitForce: 0.5 N m/deg above 30 deg, 10 deg transition,
        // damping 0.01 N m s/deg (CoordinateLimitForce::calcLimitForce,
        // computePotentialEnergy).
        let (k, up, trans) = (0.5 / w, 30.0 * w, 10.0 * w);
        let s = step_up((theta - up) / trans);
        let limit = -k * s * (theta - up) - (0.01 / w) * s * theta_dot;
        let delta = theta - up;
        let energy = if delta <= 0.0 {
            regions[0] += 1;
            0.0
        } else if delta < trans {
            regions[1] += 1;
            let u = delta / trans;
            k * u * u * u * (2.0 - 2.5 * u + 6.0 / 7.0 * u * u) * delta * delta
        } else {
            regions[2] += 1;
            k * (-2.0 / 14.0 * trans * trans + 0.5 * delta * delta)
        };
        let got = column(&f, i, "theta_limit");
        assert!((got[0] - limit).abs() < 1e-7, "limit force at {t}");
        assert!((got[1] - energy).abs() < 1e-8, "potential energy at {t}");

        // PointToPointSpring, 40 N/m, rest length 0.3, ground to the arm.
        let p1 = Vector3::new(0.2, -0.5, 0.1);
        let p2 = arm + r * Vector3::new(0.4, 0.0, 0.0);
        let d = p2 - p1;
        let on_ground = d * (40.0 * (d.norm() - 0.3) / d.norm());
        let got = column(&f, i, "tip_spring.ground.force.X");
        close(&got[0..3], &on_ground, "spring force on ground", t);
        close(&got[3..6], &p1, "spring point on ground", t);
        close(&got[6..9], &(-on_ground), "spring force on arm", t);
        close(&got[9..12], &p2, "spring point on arm", t);

        // BushingForce between the block's frame at the pin and the arm's
        // frame 0.02 along it, turned 0.1 rad: translational springs
        // (50, 60, 70) N/m with 1 N s/m damping, 0.3 N m/rad about z with
        // 0.01 N m s/rad.
        let offset = r * Vector3::new(0.02, 0.0, 0.0);
        let offset_rate = Vector3::z().cross(&offset) * theta_dot;
        let f_arm = -(Vector3::new(50.0, 60.0, 70.0).component_mul(&offset) + offset_rate);
        let m_at_m = Vector3::new(0.0, 0.0, -(0.3 * (theta + 0.1) + 0.01 * theta_dot));
        let origin_m = arm + offset;
        let m_arm = m_at_m + (origin_m - arm).cross(&f_arm);
        let m_block = -m_at_m + (origin_m - block).cross(&(-f_arm));
        let got = column(&f, i, "pin_bushing.block_bushing.force.X");
        close(&got[0..3], &(-f_arm), "bushing force on block", t);
        close(&got[3..6], &m_block, "bushing torque on block", t);
        close(&got[6..9], &f_arm, "bushing force on arm", t);
        close(&got[9..12], &m_arm, "bushing torque on arm", t);

        // ExternalForce: force and torque in ground (the block does not
        // turn), the point in the arm's frame.
        let [load, point, torque] = hand(t);
        let point_in_arm = r.inverse() * (block + point - arm);
        let got = column(&f, i, "arm_hand_Fx");
        close(&got[0..3], &load, "hand force", t);
        close(&got[3..6], &point_in_arm, "hand point in the arm", t);
        close(&got[6..9], &torque, "hand torque", t);
    }
    assert!(
        regions.iter().all(|&n| n > 0),
        "frames in the limit's zero, transition and linear regions: {regions:?}"
    );
}
