//! Acceptance 1: OpenSim's own IK regression case (opensim-core
//! inversekinematics, gait2354 subject01) run from its setup file must
//! reproduce `std_subject01_walk1_ik.mot` within 0.2 degrees RMS per
//! rotational coordinate (0.2 mm... 0.2 in metres for the pelvis
//! translations is OpenSim's tolerance; we hold them to 1 mm), and its
//! total squared marker error must not exceed that of OpenSim's solution.

use msk_formats::storage::read_storage;
use msk_formats::trc::read_trc;
use msk_ik::cli::{run_cli, Cli};
use msk_mechanics::kinematics::{self, Data};
use msk_model::model::MotionType;
use msk_test_support::reference::reference_file;
use nalgebra::Vector3;

#[test]
fn subject01_setup_reproduces_opensim_ik() {
    let test = "subject01_setup_reproduces_opensim_ik";
    let dir = "opensim-core/inversekinematics";
    let (Some(setup), Some(std_path), Some(trc_path), Some(model_path)) = (
        reference_file(
            test,
            &format!("{dir}/subject01_Setup_InverseKinematics.xml"),
        ),
        reference_file(test, &format!("{dir}/std_subject01_walk1_ik.mot")),
        reference_file(test, &format!("{dir}/subject01_synthetic_marker_data.trc")),
        reference_file(test, &format!("{dir}/subject01_simbody.osim")),
    ) else {
        return;
    };
    let tmp = tempfile::tempdir().expect("temp dir");
    let out = tmp.path().join("subject01_walk1_ik.mot");
    let errors = tmp.path().join("errors.sto");
    let cli = Cli {
        setup: Some(setup),
        model: None,
        markers: None,
        tasks: None,
        coordinates_reference: None,
        time: None,
        accuracy: None,
        out: Some(out.clone()),
        marker_errors: Some(errors.clone()),
        marker_locations: None,
        results_dir: Some(tmp.path().to_path_buf()),
    };
    let summary = run_cli(&cli).expect("IK runs");
    assert!(
        summary
            .warnings
            .iter()
            .any(|w| w.contains("InverseKinemtaticsTool")),
        "the misspelt root is reported: {:?}",
        summary.warnings
    );
    // report_marker_locations is true in the setup: it went to the temp dir.
    assert!(tmp
        .path()
        .join("subject01_ik_model_marker_locations.sto")
        .exists());
    let ours = read_storage(&out).expect("our motion reads");
    let std = read_storage(&std_path).expect("standard reads");
    assert_eq!(ours.nrows(), std.nrows(), "frame count");
    assert!(ours.in_degrees);
    let model = msk_model::osim::read(&model_path).expect("model").model;
    assert_eq!(
        ours.labels,
        model
            .coordinates
            .iter()
            .map(|c| c.name.clone())
            .collect::<Vec<_>>()
    );

    let mut worst_rot = 0.0f64;
    let mut compared = 0;
    for (j, label) in ours.labels.iter().enumerate() {
        let Some(s) = std.column_index(label) else {
            continue;
        };
        let k = model.coordinate_index(label).expect("coordinate");
        let n = ours.nrows();
        let sum: f64 = (0..n)
            .map(|i| (ours.row(i)[j] - std.row(i)[s]).powi(2))
            .sum();
        // Storage::compareColumnRMS divides by N - 1.
        let rms = (sum / (n - 1) as f64).sqrt();
        let rotational = model.coordinates[k].motion_type == MotionType::Rotational;
        eprintln!(
            "{label:>20}: RMS difference {rms:.5} {}",
            if rotational { "deg" } else { "m" }
        );
        if rotational {
            worst_rot = worst_rot.max(rms);
            assert!(rms < 0.2, "{label}: {rms} deg RMS");
        } else {
            assert!(rms < 1e-3, "{label}: {rms} m RMS");
        }
        compared += 1;
    }
    assert!(compared >= 20, "only {compared} columns compared");
    eprintln!("worst rotational RMS difference: {worst_rot:.5} deg");

    // Total squared marker error at OpenSim's solution, frame by frame.
    let markers = read_trc(&trc_path).expect("markers").to_meters();
    let names = &summary.run.marker_names;
    let pairs: Vec<(usize, usize)> = names
        .iter()
        .map(|n| {
            (
                model.marker_index(n).expect("model marker"),
                markers.marker_index(n).expect("data marker"),
            )
        })
        .collect();
    let ours_err = read_storage(&errors).expect("errors read");
    assert_eq!(ours_err.labels[0], "total_squared_error");
    let mut data = Data::new(&model);
    let mut q = vec![0.0; model.coordinates.len()];
    let (mut larger, mut worst_ratio) = (0, 0.0f64);
    let (mut sum_ours, mut sum_theirs) = (0.0, 0.0);
    for i in 0..std.nrows() {
        for (k, c) in model.coordinates.iter().enumerate() {
            q[k] = match std.column_index(&c.name) {
                Some(s) if c.motion_type == MotionType::Rotational => std.row(i)[s].to_radians(),
                Some(s) => std.row(i)[s],
                None => c.default_value,
            };
        }
        kinematics::update_positions(&model, &mut data, &q);
        let row = markers.nearest_row(summary.run.times[i]).expect("row");
        let frame = markers.frame(row);
        let theirs: f64 = pairs
            .iter()
            .map(|&(m, d)| {
                let mk = &model.markers[m];
                let p = kinematics::station_position(&model, &data, mk.body, &mk.location);
                (p - Vector3::from(frame[d])).norm_squared()
            })
            .sum();
        let ours_total = summary.run.errors[i][0];
        // The written value has 8 decimals; use the in-memory one.
        assert!((ours_err.row(i)[0] - ours_total).abs() < 1e-8);
        if ours_total > theirs * (1.0 + 1e-9) {
            larger += 1;
        }
        worst_ratio = worst_ratio.max(ours_total / theirs);
        sum_ours += ours_total;
        sum_theirs += theirs;
        if i % 12 == 0 {
            eprintln!(
                "frame {i:>2}: total squared marker error ours {ours_total:.4e} m^2, OpenSim's {theirs:.4e} m^2"
            );
        }
    }
    eprintln!(
        "mean total squared error: ours {:.4e}, OpenSim {:.4e}; worst ratio ours/OpenSim {worst_ratio:.6}; frames where ours is larger: {larger}",
        sum_ours / std.nrows() as f64,
        sum_theirs / std.nrows() as f64
    );
    assert_eq!(
        larger, 0,
        "our marker error exceeds OpenSim's at {larger} frames"
    );
}
