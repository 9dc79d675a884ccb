//! Physical values are checked where the `.osim` reader reads them: a
//! model whose numbers cannot be physical fails with the file, the line of
//! the element and the value, instead of giving wrong numbers later. The
//! models are the lifting fixture with one value changed, at test time.

use std::path::{Path, PathBuf};

use msk_model::osim;

fn fixture() -> (PathBuf, String) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/models/lifting_75kg.osim");
    let text = std::fs::read_to_string(&path).unwrap();
    (path, text)
}

/// The fixture with the first `from` replaced by `to`; the line of the
/// replacement (1-based).
fn changed(from: &str, to: &str) -> (String, usize) {
    let (_, text) = fixture();
    let at = text
        .find(from)
        .unwrap_or_else(|| panic!("{from:?} not in the fixture"));
    let line = text[..at].matches('\n').count() + 1;
    (text.replacen(from, to, 1), line)
}

fn refused(from: &str, to: &str, expected: &str) {
    let (text, line) = changed(from, to);
    let path = Path::new("changed.osim");
    let err = match osim::parse(&text, path) {
        Ok(_) => panic!("{to} was accepted"),
        Err(e) => e.to_string(),
    };
    assert!(
        err.contains(&format!("changed.osim:{line}:")),
        "no file and line {line} in {err}"
    );
    assert!(err.contains(expected), "{expected:?} not in {err}");
}

fn accepted(from: &str, to: &str) {
    let (text, _) = changed(from, to);
    if let Err(e) = osim::parse(&text, Path::new("changed.osim")) {
        panic!("{to} refused: {e}");
    }
}

#[test]
fn the_fixture_itself_is_accepted() {
    let (path, text) = fixture();
    osim::parse(&text, &path).unwrap();
}

#[test]
fn a_negative_mass_is_refused() {
    refused(
        "<mass>8.3775</mass>",
        "<mass>-8.3775</mass>",
        "mass must be a finite number >= 0, found -8.3775",
    );
}

#[test]
fn a_non_finite_mass_is_refused() {
    refused(
        "<mass>8.3775</mass>",
        "<mass>NaN</mass>",
        "mass must be a finite number >= 0, found NaN",
    );
    refused(
        "<mass>8.3775</mass>",
        "<mass>inf</mass>",
        "mass must be a finite number >= 0",
    );
}

#[test]
fn a_negative_moment_of_inertia_is_refused() {
    refused(
        "<inertia>0.06796140156666773 0.06191391943003541",
        "<inertia>-0.06796140156666773 0.06191391943003541",
        "has a negative moment of inertia",
    );
}

/// Simbody checks the triangle inequality and the products only in debug
/// builds, so OpenSim 4.6 loads such inertias (the FATLS cyclist model's
/// toes): accepted with a warning naming the body.
fn warned(from: &str, to: &str, expected: &str) {
    let (text, _) = changed(from, to);
    let loaded = match osim::parse(&text, Path::new("changed.osim")) {
        Ok(l) => l,
        Err(e) => panic!("{to} refused: {e}"),
    };
    assert!(
        loaded.warnings.iter().any(|w| w.contains(expected)),
        "{expected:?} not in {:?}",
        loaded.warnings
    );
}

#[test]
fn an_inertia_violating_the_triangle_inequality_is_accepted_with_a_warning() {
    warned(
        "<inertia>0.06796140156666773 0.06191391943003541 0.0545525797529034 0 0 0</inertia>",
        "<inertia>1 0.1 0.1 0 0 0</inertia>",
        "violates the triangle inequality",
    );
}

#[test]
fn a_product_of_inertia_too_large_is_accepted_with_a_warning() {
    warned(
        "<inertia>0.06796140156666773 0.06191391943003541 0.0545525797529034 0 0 0</inertia>",
        "<inertia>0.1 0.1 0.1 0.06 0 0</inertia>",
        "product of inertia larger than half",
    );
}

#[test]
fn a_negative_max_isometric_force_is_refused() {
    refused(
        "<max_isometric_force>662</max_isometric_force>",
        "<max_isometric_force>-662</max_isometric_force>",
        "<Thelen2003Muscle> rect_abd_r: max_isometric_force must be a finite number >= 0, found -662",
    );
}

#[test]
fn a_zero_max_isometric_force_is_accepted_as_opensim_does() {
    accepted(
        "<max_isometric_force>662</max_isometric_force>",
        "<max_isometric_force>0</max_isometric_force>",
    );
}

#[test]
fn a_zero_or_negative_optimal_fiber_length_is_refused() {
    for v in ["0", "-0.34"] {
        refused(
            "<optimal_fiber_length>0.34100252551894333</optimal_fiber_length>",
            &format!("<optimal_fiber_length>{v}</optimal_fiber_length>"),
            "optimal_fiber_length must be a finite number > 0",
        );
    }
}

#[test]
fn a_negative_tendon_slack_length_is_refused() {
    refused(
        "<tendon_slack_length>0.037889169502104816</tendon_slack_length>",
        "<tendon_slack_length>-0.03</tendon_slack_length>",
        "tendon_slack_length must be a finite number >= 0, found -0.03",
    );
}

#[test]
fn a_zero_or_negative_optimal_force_is_refused() {
    for v in ["0", "-1000"] {
        refused(
            "<optimal_force>1000</optimal_force>",
            &format!("<optimal_force>{v}</optimal_force>"),
            "<CoordinateActuator> reserve_hip_flexion_r: optimal_force must be a finite number > 0",
        );
    }
}

#[test]
fn min_control_above_max_control_is_refused() {
    refused(
        "<min_control>-1</min_control>\n\t\t\t\t\t<max_control>1</max_control>",
        "<min_control>2</min_control>\n\t\t\t\t\t<max_control>1</max_control>",
        "reserve_hip_flexion_r: min_control 2 must not exceed max_control 1",
    );
    refused(
        "<min_control>0.01</min_control>\n\t\t\t\t\t<max_control>1</max_control>",
        "<min_control>0.9</min_control>\n\t\t\t\t\t<max_control>0.5</max_control>",
        "rect_abd_r: min_control 0.9 must not exceed max_control 0.5",
    );
}

#[test]
fn joints_forming_a_cycle_away_from_ground_are_refused() {
    // The pelvis's joint to ground now starts at the sacrum, welded to the
    // pelvis: the pelvis, sacrum and everything above form a closed group.
    let (_, text) = fixture();
    let at = text.find("<CustomJoint name=\"ground_pelvis\">").unwrap();
    let rest = &text[at..];
    let parent = rest
        .find("<PhysicalOffsetFrame name=\"ground_pelvis_parent_offset\">")
        .unwrap();
    let socket = rest[parent..].find("<socket_parent>").unwrap();
    let end = rest[parent + socket..].find("</socket_parent>").unwrap();
    let start = at + parent + socket;
    let text = format!(
        "{}<socket_parent>/bodyset/sacrum{}",
        &text[..start],
        &text[start + end..]
    );
    let err = match osim::parse(&text, Path::new("changed.osim")) {
        Ok(_) => panic!("a model without a joint to ground was accepted"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("changed.osim:"), "{err}");
    assert!(
        err.contains("is not connected to ground by joints"),
        "{err}"
    );
}
