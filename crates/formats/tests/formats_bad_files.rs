//! The broken-file corpus (tests/data/bad): every file gives an error that
//! names the file, the line or element, and what was expected.

use std::path::{Path, PathBuf};

use msk_formats::external_loads::read_external_loads;
use msk_formats::setup::SetupFile;
use msk_formats::storage::read_storage;
use msk_formats::trc::read_trc;

fn bad(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/bad")
        .join(name)
}

/// `message` names `file:line` and contains every expected fragment.
fn check(message: &str, file: &str, line: usize, fragments: &[&str]) {
    let at = format!("{file}:{line}:");
    assert!(message.contains(&at), "{message:?} does not name {at}");
    for f in fragments {
        assert!(message.contains(f), "{message:?} does not contain {f:?}");
    }
}

#[test]
fn storage_errors() {
    let cases: &[(&str, usize, &[&str])] = &[
        (
            "missing_endheader.sto",
            9,
            &["expected a line \"endheader\""],
        ),
        (
            "ragged_rows.sto",
            9,
            &["row 2 has 2 values", "header has 3 columns"],
        ),
        (
            "nonmonotonic_time.mot",
            10,
            &["time 0.1", "previous row's 0.2", "non-decreasing"],
        ),
        (
            "non_numeric.sto",
            9,
            &["expected a number in column 3", "q2", "\"4,5\""],
        ),
        (
            "no_time_label_v3.sto",
            5,
            &["first column label to be \"time\"", "\"q1\""],
        ),
    ];
    for (file, line, fragments) in cases {
        let e = read_storage(&bad(file)).expect_err(file).to_string();
        check(&e, file, *line, fragments);
    }
}

#[test]
fn nan_coordinate_fails_where_it_is_read() {
    let e = read_storage(&bad("nan_coordinate.mot"))
        .expect_err("a NaN value is refused")
        .to_string();
    for f in [
        "nan_coordinate.mot:",
        "row 2",
        "\"knee_angle_r\"",
        "NaN is not a finite number",
    ] {
        assert!(e.contains(f), "{e:?} lacks {f:?}");
    }
}

#[test]
fn trc_errors() {
    let cases: &[(&str, usize, &[&str])] = &[
        ("truncated.trc", 9, &["expected 8 values", "found 6"]),
        (
            "truncated_header.trc",
            4,
            &["file ends before the Frame#/Time/marker names line"],
        ),
        (
            "bad_units.trc",
            3,
            &["Units: expected m, mm or cm", "\"inches\""],
        ),
        ("marker_count.trc", 4, &["NumMarkers=3", "found 4 labels"]),
    ];
    for (file, line, fragments) in cases {
        let e = read_trc(&bad(file)).expect_err(file).to_string();
        check(&e, file, *line, fragments);
    }
}

#[test]
fn external_loads_errors() {
    let cases: &[(&str, usize, &[&str])] = &[
        (
            "external_loads_no_body.xml",
            5,
            &["<ExternalForce>", "missing <applied_to_body>"],
        ),
        ("external_loads_unclosed.xml", 7, &["malformed XML"]),
        (
            "external_loads_no_datafile.xml",
            3,
            &["<ExternalLoads>", "empty <datafile>"],
        ),
    ];
    for (file, line, fragments) in cases {
        let e = read_external_loads(&bad(file)).expect_err(file).to_string();
        check(&e, file, *line, fragments);
    }
    // Column matching fails against the data: names the force, the
    // identifier, what matched and the expectation.
    let loads = read_external_loads(&bad("external_loads_two_columns.xml")).unwrap();
    let data = read_storage(&loads.datafile).unwrap();
    let e = loads.forces[0]
        .column_indices(&data)
        .unwrap_err()
        .to_string();
    for f in [
        "\"RightForce\"",
        "point_identifier \"ground_force_p\" matches 2 columns",
        "ground_force_px",
        "ground_force_py",
        "expected exactly 3",
    ] {
        assert!(e.contains(f), "{e:?} lacks {f:?}");
    }
}

#[test]
fn setup_errors() {
    let file = "setup_bad_time_range.xml";
    let s = SetupFile::read(&bad(file)).unwrap();
    let e = s.inverse_kinematics().unwrap_err().to_string();
    check(&e, file, 5, &["<time_range>", "expected two times"]);
}
