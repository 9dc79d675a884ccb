//! Broken models fail with an error that names the file, the line and
//! element, and what was expected.

use std::path::PathBuf;

use msk_model::osim;

fn bad(name: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../formats/tests/data/bad")
        .join(name);
    let err = match osim::read(&path) {
        Ok(_) => panic!("{name} loaded but is broken"),
        Err(e) => e.to_string(),
    };
    eprintln!("{err}");
    assert!(
        err.contains(&format!("bad/{name}:")),
        "{name}: no file in {err}"
    );
    err
}

#[test]
fn truncated_xml() {
    let err = bad("truncated.osim");
    assert!(err.contains("truncated.osim:8: malformed XML"), "{err}");
    assert!(
        err.contains("document ends inside <Body> opened on line 6"),
        "{err}"
    );
}

#[test]
fn wrong_count_of_numbers() {
    let err = bad("vec3_count.osim");
    assert!(
        err.contains("vec3_count.osim:9: <mass_center>: expected 3 numbers, found 2"),
        "{err}"
    );
}

#[test]
fn unknown_joint_type() {
    let err = bad("unknown_joint.osim");
    assert!(
        err.contains(":16: <FooJoint>: unknown joint type <FooJoint>"),
        "{err}"
    );
}

#[test]
fn unknown_function() {
    let err = bad("unknown_function.osim");
    assert!(
        err.contains(":26: <BarFunction>: unknown function <BarFunction> in <TransformAxis name=rotation1> of joint knee_r"),
        "{err}"
    );
}

#[test]
fn path_point_on_a_missing_body() {
    let err = bad("missing_body_point.osim");
    assert!(
        err.contains("<socket_parent_frame>: frame '/bodyset/shank' does not exist"),
        "{err}"
    );
    assert!(err.contains("<PathPoint> p2 of muscle vasti_r"), "{err}");
}

#[test]
fn conditional_point_on_a_missing_coordinate() {
    let err = bad("missing_coordinate_point.osim");
    assert!(
        err.contains("<socket_coordinate>: coordinate '/jointset/hip/knee_x' named by <ConditionalPathPoint> of muscle vasti_r does not exist"),
        "{err}"
    );
}

#[test]
fn coupler_on_a_missing_coordinate() {
    let err = bad("missing_coordinate_coupler.osim");
    assert!(
        err.contains("<dependent_coordinate_name>: coordinate 'knee_beta' named by <CoordinateCouplerConstraint> couple does not exist"),
        "{err}"
    );
}

#[test]
fn parse_names_the_given_path() {
    let err = osim::parse(
        "<OpenSimDocument Version=\"40000\"><Other/></OpenSimDocument>",
        "x.osim".as_ref(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.starts_with("x.osim:1: <OpenSimDocument>: expected a <Model>"),
        "{err}"
    );
}
