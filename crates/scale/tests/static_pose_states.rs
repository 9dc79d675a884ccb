//! The static pose file is the MarkerPlacer's states storage: OpenSim's
//! header, component paths, radians, speeds and muscle states.

use nalgebra::Vector3;

use msk_formats::storage::{read_storage, write_storage_to, Precision, WriteOptions};
use msk_model_builder::{ModelBuilder, Offset};
use msk_scale::states::static_pose_states;
use msk_scale::tool::{run_setup_file, ToolOptions};
use msk_test_support::reference::reference_file;

/// Header and columns on a small model without muscles: value and speed
/// of each coordinate by joint, in radians.
#[test]
fn header_and_columns_of_a_small_model() {
    let mut b = ModelBuilder::new("pendulum");
    b.add_body(
        "arm",
        1.0,
        Vector3::new(0.5, 0.0, 0.0),
        [0.01, 0.01, 0.01, 0.0, 0.0, 0.0],
    );
    b.add_body(
        "hand",
        1.0,
        Vector3::new(0.2, 0.0, 0.0),
        [0.01, 0.01, 0.01, 0.0, 0.0, 0.0],
    );
    b.add_pin_joint(
        "shoulder",
        "ground",
        Offset::identity(),
        "arm",
        Offset::identity(),
        "elev",
    );
    b.add_slider_joint(
        "reach",
        "arm",
        Offset::at(Vector3::x()),
        "hand",
        Offset::identity(),
        "ext",
    );
    let model = b.build().unwrap();
    let q = [0.75, 0.125];
    let (table, warnings) = static_pose_states(&model, &q, 0.5);
    assert!(warnings.is_empty(), "{warnings:?}");
    let mut buf = Vec::new();
    write_storage_to(
        &mut buf,
        &table,
        &WriteOptions {
            precision: Precision::RoundTrip,
        },
    )
    .unwrap();
    let text = String::from_utf8(buf).unwrap();
    assert_eq!(
        text,
        "static pose\nversion=1\nnRows=1\nnColumns=5\ninDegrees=no\nendheader\n\
         time\t/jointset/shoulder/elev/value\t/jointset/shoulder/elev/speed\t\
         /jointset/reach/ext/value\t/jointset/reach/ext/speed\n\
         0.5\t0.75\t0\t0.125\t0\n"
    );
}

/// The cyclist setup's static pose file has OpenSim 4.6's column set
/// (counted from its `s01static.mot` for this setup: 1349 columns, the
/// 171 coordinates' value and speed, 520 activations, 486 fibre lengths
/// since 34 Millard muscles ignore tendon compliance), reads back, and
/// holds the placed pose.
#[test]
fn cyclist_static_pose_file_has_opensims_columns() {
    let name = "cyclist_static_pose_file_has_opensims_columns";
    let Some(setup) = reference_file(name, "spine-models/fatls_cyclist/s01_setupScale.xml") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let options = ToolOptions {
        out_dir: Some(tmp.path().to_path_buf()),
        ..Default::default()
    };
    let run = run_setup_file(&setup, &options).unwrap();
    run.write().unwrap();
    let path = tmp.path().join("s01static.mot");
    let text = std::fs::read_to_string(&path).unwrap();
    let header: Vec<&str> = text.lines().take(6).collect();
    assert_eq!(
        header,
        [
            "static pose",
            "version=1",
            "nRows=1",
            "nColumns=1349",
            "inDegrees=no",
            "endheader"
        ]
    );
    let table = read_storage(&path).unwrap();
    assert_eq!(table.labels.len(), 1348);
    let count = |suffix: &str| table.labels.iter().filter(|l| l.ends_with(suffix)).count();
    assert_eq!(count("/value") + count("/speed"), 342);
    assert_eq!(count("/activation"), 520);
    assert_eq!(count("/fiber_length"), 486);
    assert_eq!(table.labels[0], "/jointset/ground_pelvis/pelvis_tilt/value");
    assert_eq!(table.labels[1], "/jointset/ground_pelvis/pelvis_tilt/speed");
    // addbrev_r ignores tendon compliance: no fibre length.
    let i = table
        .labels
        .iter()
        .position(|l| l == "/forceset/addbrev_r/activation")
        .unwrap();
    assert_eq!(table.labels[i + 1], "/forceset/addlong_r/activation");
    assert_eq!(table.labels[i + 2], "/forceset/addlong_r/fiber_length");
    let placement = run.placement.as_ref().unwrap();
    assert_eq!(table.time, vec![placement.time]);
    let model = &run.model;
    for (k, c) in model.coordinates.iter().enumerate() {
        let joint = &model.joints[c.joint].name;
        let col = table
            .column_index(&format!("/jointset/{joint}/{}/value", c.name))
            .unwrap();
        assert_eq!(table.row(0)[col], placement.q[k], "{}", c.name);
    }
}
