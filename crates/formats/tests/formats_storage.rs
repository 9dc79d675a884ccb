//! `.sto` / `.mot` reading on every reference file, round trips, degrees.

use std::path::{Path, PathBuf};

use msk_formats::storage::{
    parse_storage, read_storage, read_storage_with_warnings, write_storage, Precision, Table,
    WriteOptions,
};
use msk_test_support::reference::{reference_dir, reference_file};

fn walk(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().flatten().collect();
    entries.sort_by_key(|e| e.path());
    for e in entries {
        let p = e.path();
        if p.is_dir() {
            walk(&p, exts, out);
        } else if p
            .extension()
            .and_then(|x| x.to_str())
            .is_some_and(|x| exts.contains(&x))
        {
            out.push(p);
        }
    }
}

fn storage_files(test: &str) -> Option<Vec<PathBuf>> {
    let dir = reference_dir(test)?;
    let mut files = Vec::new();
    walk(&dir, &["sto", "mot"], &mut files);
    Some(files)
}

#[test]
fn every_reference_storage_file_reads() {
    let Some(files) = storage_files("every_reference_storage_file_reads") else {
        return;
    };
    assert!(files.len() >= 30, "only {} files found", files.len());
    for f in &files {
        let t = read_storage(f).unwrap_or_else(|e| panic!("{e}"));
        assert!(t.nrows() > 0 && t.ncols() > 0, "{}: empty", f.display());
        assert_eq!(t.data.len(), t.nrows() * t.ncols(), "{}", f.display());
        assert!(
            t.time.windows(2).all(|w| w[0] <= w[1]),
            "{}: time not sorted",
            f.display()
        );
        assert!(
            t.labels.iter().all(|l| !l.is_empty() && l != "time"),
            "{}: bad labels {:?}",
            f.display(),
            t.labels
        );
    }
}

fn read_ref(test: &str, rel: &str) -> Option<Table> {
    let path = reference_file(test, rel)?;
    Some(read_storage(&path).unwrap_or_else(|e| panic!("{e}")))
}

#[test]
fn known_files_have_expected_shapes() {
    let t = "known_files_have_expected_shapes";
    let Some(grf) = read_ref(t, "opensim-core/inversedynamics/subject01_walk1_grf.mot") else {
        return;
    };
    // Pure SIMM header, space-padded labels, tab-padded header lines.
    assert_eq!((grf.nrows(), grf.ncols() + 1), (9009, 19));
    assert_eq!(grf.name, "subject01_walk1_grf.mot");
    assert_eq!(grf.labels[0], "ground_force_vx");
    assert_eq!(grf.time[0], 0.0);
    assert_eq!(grf.row(0)[1], 745.4661142);
    assert!(
        (grf.time[9008] - 15.0133).abs() < 1e-9,
        "{}",
        grf.time[9008]
    );

    let ik = read_ref(
        t,
        "opensim-core/inversekinematics/std_subject01_walk1_ik.mot",
    )
    .unwrap();
    assert_eq!((ik.nrows(), ik.ncols()), (73, 23));
    assert_eq!(ik.name, "first trial");
    assert_eq!(ik.column_index("pelvis_tilt"), Some(0));
    assert_eq!(ik.row(0)[0], 5.21211788);
    assert!(ik
        .metadata
        .iter()
        .any(|(k, v)| k == "range" && v == "0.400000 1.600000"));

    for rel in [
        "opensim-core/pathlengths_gait1018/std_testGeometryPathWrapping_walk_gait1018_muscle_lengths.sto",
        "opensim-core/pathlengths_rajagopal_armless/std_testGeometryPathWrapping_subject_walk_armless_muscle_lengths.sto",
    ] {
        let v3 = read_ref(t, rel).unwrap();
        let lines = std::fs::read_to_string(reference_file(t, rel).unwrap()).unwrap();
        let data_rows = lines.lines().skip(5).filter(|l| !l.trim().is_empty()).count();
        assert_eq!(v3.nrows(), data_rows, "{rel}");
        assert!(v3.labels[0].starts_with("/forceset/") && v3.labels[0].ends_with("|length"));
        assert!(v3.metadata.iter().any(|(k, v)| k == "DataType" && v == "double"));
        assert_eq!(v3.name, "");
    }
    let v3 = read_ref(t, "opensim-core/pathlengths_gait1018/std_testGeometryPathWrapping_walk_gait1018_muscle_lengths.sto").unwrap();
    assert_eq!(v3.labels[0], "/forceset/hamstrings_r|length");
    assert_eq!(v3.row(0)[0], 0.4510537601596267);

    // Header says nRows=302 but holds 301 rows: OpenSim reads on (appending
    // a zero row at end of file); we keep the 301 real rows and warn.
    let jr_path = reference_file(
        t,
        "opensim-core/jointreaction/std_SinglePin_JointReaction_ReactionLoads.sto",
    )
    .unwrap();
    let (jr, warnings) = read_storage_with_warnings(&jr_path).unwrap();
    assert_eq!((jr.nrows(), jr.ncols() + 1), (301, 28));
    assert!(
        warnings.len() == 1 && warnings[0].contains("nRows=302"),
        "{warnings:?}"
    );
    assert_eq!(jr.name, "Joint Reaction Loads");
    assert!(jr.description.iter().any(|d| d.starts_with("\"Units are")));

    let states = read_ref(
        t,
        "opensim-core/pathlengths_gait1018/walk_gait1018_state_reference.mot",
    )
    .unwrap();
    assert_eq!(states.column_index("hip_flexion_r"), Some(3));
    assert_eq!(
        states.column_index("/jointset/hip_r/hip_flexion_r/value"),
        Some(3)
    );

    let sub = read_ref(t, "opensim-core/external_loads/forces-in-subdir.mot").unwrap();
    assert_eq!((sub.nrows(), sub.ncols()), (2, 6));
}

#[test]
fn degrees_follow_opensim_rules() {
    let t = "degrees_follow_opensim_rules";
    let cases = [
        // version 0 .mot: SIMM assumption, degrees.
        (
            "opensim-core/inversedynamics/arm26_InverseKinematics.mot",
            true,
        ),
        ("opensim-core/inversedynamics/subject01_walk1_grf.mot", true),
        // version 0 with "Angles are in degrees."
        ("opensim-core/inversedynamics/subject01_walk1_ik.mot", true),
        // version 0 .sto: radians.
        ("opensim-core/jointreaction/SinglePin_states.sto", false),
        (
            "opensim-core/inversedynamics/std_arm26_InverseDynamics.sto",
            false,
        ),
        // explicit inDegrees.
        (
            "opensim-core/pathlengths_gait1018/walk_gait1018_state_reference.mot",
            true,
        ),
        (
            "opensim-core/jointreaction/std_SinglePin_JointReaction_ReactionLoads.sto",
            false,
        ),
        (
            "opensim-core/pathlengths_rajagopal_armless/subject_walk_armless_grfs.mot",
            false,
        ),
        (
            "opensim-core/jointreaction/DoublePendulum3D_states_degrees.mot",
            true,
        ),
    ];
    for (rel, deg) in cases {
        let Some(table) = read_ref(t, rel) else {
            return;
        };
        assert_eq!(table.in_degrees, deg, "{rel}");
    }
}

fn assert_close_to_printed(a: &Table, b: &Table, decimals: i32, what: &str) {
    assert_eq!(a.labels, b.labels, "{what}");
    assert_eq!(a.nrows(), b.nrows(), "{what}");
    assert_eq!(a.in_degrees, b.in_degrees, "{what}");
    // Storage::print names an unnamed table UNKNOWN, as OpenSim does.
    let name = if a.name.is_empty() {
        "UNKNOWN"
    } else {
        &a.name
    };
    assert_eq!(name, b.name, "{what}");
    // Half a unit of the last printed digit, plus the parse error of the value.
    let half = 0.5 * 10f64.powi(-decimals);
    let xs = a.time.iter().chain(&a.data);
    let ys = b.time.iter().chain(&b.data);
    for (i, (x, y)) in xs.zip(ys).enumerate() {
        let tol = half + 2.0 * f64::EPSILON * x.abs();
        assert!(
            (x - y).abs() <= tol || (x.is_nan() && y.is_nan()),
            "{what}: value {i}: {x} vs {y}"
        );
    }
}

#[test]
fn every_reference_file_round_trips() {
    let Some(files) = storage_files("every_reference_file_round_trips") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for f in &files {
        let t = read_storage(f).unwrap();
        let out = dir.path().join(f.file_name().unwrap());
        for (precision, decimals) in [
            (Precision::RoundTrip, None),
            (Precision::Fixed(8), Some(8)),
            (Precision::Fixed(20), Some(20)),
        ] {
            write_storage(&out, &t, &WriteOptions { precision }).unwrap();
            let back = read_storage(&out).unwrap_or_else(|e| panic!("{e}"));
            let what = format!("{} {precision:?}", f.display());
            match decimals {
                None => {
                    assert_eq!(back.time, t.time, "{what}");
                    assert_eq!(back.data, t.data, "{what}");
                    assert_eq!(back.labels, t.labels, "{what}");
                    assert_eq!(back.description, t.description, "{what}");
                    assert_eq!(back.metadata, t.metadata, "{what}");
                    assert_eq!(back.in_degrees, t.in_degrees, "{what}");
                }
                Some(d) => assert_close_to_printed(&t, &back, d, &what),
            }
        }
    }
}

#[test]
fn written_header_is_opensim4_style() {
    let mut t = Table::new("Coordinates", vec!["q".into(), "r".into()]);
    t.in_degrees = true;
    t.description
        .push("Units are S.I. units (second, meters, Newtons, ...)".into());
    t.push_row(0.0, &[-0.36571172, 10.0]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.mot");
    write_storage(&out, &t, &WriteOptions::default()).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    let expected = "Coordinates\nversion=1\nnRows=1\nnColumns=3\ninDegrees=yes\n\
        Units are S.I. units (second, meters, Newtons, ...)\nendheader\ntime\tq\tr\n\
        \x20     0.00000000\t     -0.36571172\t     10.00000000\n";
    assert_eq!(text, expected);
    let back = parse_storage(&text, Path::new("c.mot")).unwrap();
    assert_eq!(back, t);
}

#[test]
fn failed_write_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("missing_subdir").join("x.sto");
    let t = Table::new("x", vec!["a".into()]);
    let err = write_storage(&out, &t, &WriteOptions::default()).unwrap_err();
    assert!(err.to_string().contains("x.sto"), "{err}");
    assert!(!out.exists());
}

#[test]
fn interpolation_on_reference_rows() {
    let Some(ik) = read_ref(
        "interpolation_on_reference_rows",
        "opensim-core/inversekinematics/std_subject01_walk1_ik.mot",
    ) else {
        return;
    };
    let mut out = vec![0.0; ik.ncols()];
    let t = 0.5 * (ik.time[3] + ik.time[4]);
    ik.interpolate_row(t, &mut out);
    for (j, value) in out.iter().enumerate() {
        let mid = 0.5 * (ik.row(3)[j] + ik.row(4)[j]);
        assert!((value - mid).abs() < 1e-12, "column {j}");
        assert!((ik.value_at(t, j) - mid).abs() < 1e-12);
    }
}
