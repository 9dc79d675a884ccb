//! Bring any `.osim` tree (Version 10500 to 40600) to the OpenSim 4 layout.
//!
//! A port of what OpenSim's `updateFromXMLNode` methods do on read
//! (`XMLDocument.cpp`, `Model.cpp`, `Body.cpp`, `Joint.cpp`,
//! `CustomJoint.cpp`, `Coordinate.cpp`, `Muscle.cpp`, `GeometryPath.cpp`,
//! `PathPoint.cpp`, `TwoFrameLinker.h`, and the type renames of
//! `RegisterTypes_*.cpp`). The rewrites are keyed on what the tree holds,
//! so that files whose `Version` does not match their content still load,
//! except where OpenSim keys a rewrite on the version alone (muscle control
//! bounds before 30513). The document's `<defaults>` block is upgraded the
//! same way and applied to every component of its classes
//! ([`super::defaults`]). The model builder only ever sees the 4.x layout.

use std::path::Path;

use super::defaults::DocumentDefaults;
use super::forces::is_muscle;
use msk_formats::xml::{element_error, Element, XmlError};

/// The upgraded `<Model>` element and the version it was written in.
#[derive(Debug, Clone)]
pub struct Upgraded {
    /// `Version` of the `OpenSimDocument` (0 when the root is a bare `<Model>`).
    pub version: u32,
    /// The `<Model>` element, rewritten to the 4.x layout, with its
    /// `<defaults>` applied and removed.
    pub model: Element,
    /// The model's `<defaults>` objects, upgraded: OpenSim keeps them
    /// registered, so they also apply to actuator files read afterwards.
    pub defaults: DocumentDefaults,
}

/// The version OpenSim assumes for a document without `OpenSimDocument`
/// root (`XMLDocument::getRootDataElement`).
const VERSION_OF_BARE_ROOT: u32 = 10500;

/// Muscles written before this version may carry `min_control` 0 and
/// `max_control` 1 by mistake; OpenSim drops both (`Muscle::updateFromXMLNode`).
const MUSCLE_CONTROLS_TRUSTED_FROM: u32 = 30513;

/// The version a document's rewrites are keyed on.
pub fn effective_version(version: u32) -> u32 {
    if version == 0 {
        VERSION_OF_BARE_ROOT
    } else {
        version
    }
}

/// Class renames applied everywhere (OpenSim's `Object::renameType` table).
const RENAMES: &[(&str, &str)] = &[
    ("NaturalCubicSpline", "SimmSpline"),
    ("natCubicSpline", "SimmSpline"),
    ("MusclePoint", "PathPoint"),
    ("MuscleViaPoint", "ConditionalPathPoint"),
    ("MovingMusclePoint", "MovingPathPoint"),
    ("MusclePointSet", "PathPointSet"),
    ("MuscleWrap", "PathWrap"),
    ("MuscleWrapSet", "PathWrapSet"),
    ("ActuatorSet", "ForceSet"),
];

/// Renames of force classes (only inside a ForceSet, where `Force` is a class).
const FORCE_RENAMES: &[(&str, &str)] = &[
    ("GeneralizedForce", "CoordinateActuator"),
    ("Force", "PointActuator"),
    ("Torque", "TorqueActuator"),
    ("Schutte1993Muscle", "Schutte1993Muscle_Deprecated"),
    ("Delp1990Muscle", "Delp1990Muscle_Deprecated"),
];

/// Old visual-only elements of bodies and paths that 4.x has no place for.
const OLD_VISUALS: &[&str] = &["VisibleObject", "DisplayGeometry", "GeometrySet"];

/// Upgrade a parsed document root.
pub fn upgrade(
    root: Element,
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<Upgraded, XmlError> {
    let (version, mut model) = if root.tag == "Model" {
        (0, root)
    } else {
        let version = match root.attr("Version") {
            Some(v) => v.trim().parse::<u32>().map_err(|_| {
                element_error(
                    path,
                    &root,
                    format!("Version must be an integer, found {v:?}"),
                )
            })?,
            None => 0,
        };
        let line = root.line;
        let tag = root.tag.clone();
        let model = root.children.into_iter().find(|c| c.tag == "Model");
        match model {
            Some(m) => (version, m),
            None => {
                return Err(XmlError::Element {
                    path: path.to_path_buf(),
                    line,
                    tag,
                    message: "expected a <Model> element".into(),
                })
            }
        }
    };
    let defaults = DocumentDefaults::take(&mut model, |o| upgrade_default_object(o, version));
    rename_types(&mut model, false);
    upgrade_bodies_and_joints(&mut model, version, path, warnings)?;
    if let Some(markers) = set_objects_mut(&mut model, "MarkerSet") {
        for marker in &mut markers.children {
            body_to_socket(marker, "body", "socket_parent_frame");
        }
    }
    if let Some(forces) = set_objects_mut(&mut model, "ForceSet") {
        for force in &mut forces.children {
            upgrade_force(force, version);
        }
    }
    if let Some(constraints) = set_objects_mut(&mut model, "ConstraintSet") {
        for c in &mut constraints.children {
            disabled_to(c, "isEnforced");
            match c.tag.as_str() {
                "WeldConstraint" => two_frames_from_bodies(c),
                "PointConstraint" => {
                    body_to_socket(c, "body_1", "socket_body_1");
                    body_to_socket(c, "body_2", "socket_body_2");
                }
                _ => {}
            }
        }
    }
    name_unnamed_components(&mut model);
    defaults.apply_to_tree(&mut model);
    Ok(Upgraded {
        version,
        model,
        defaults,
    })
}

/// Components without a name are named after their class, in lower case
/// (`Component::finalizeFromProperties`, for nameless pre-4.0 components).
fn name_unnamed_components(model: &mut Element) {
    for set in [
        "BodySet",
        "JointSet",
        "ForceSet",
        "MarkerSet",
        "ConstraintSet",
    ] {
        if let Some(objects) = set_objects_mut(model, set) {
            for c in &mut objects.children {
                if c.name().is_empty() {
                    c.attributes.retain(|(k, _)| k != "name");
                    c.attributes
                        .push(("name".into(), c.tag.to_ascii_lowercase()));
                }
            }
        }
    }
}

/// Upgrade one object of a ForceSet read from another document (an
/// actuator file) of version `version`, as the model's own are.
pub fn upgrade_force_object(force: &mut Element, version: u32) {
    if let Some((_, new)) = FORCE_RENAMES.iter().find(|(old, _)| *old == force.tag) {
        force.tag = (*new).to_string();
    }
    rename_types(force, false);
    upgrade_force(force, version);
}

/// Upgrade an object of a `<defaults>` block. An object under an old class
/// name is emptied: OpenSim looks the block up under the new name only.
pub fn upgrade_default_object(object: &mut Element, version: u32) {
    let renamed = RENAMES
        .iter()
        .chain(FORCE_RENAMES)
        .any(|(old, _)| *old == object.tag);
    if renamed {
        object.children.clear();
        return;
    }
    for child in &mut object.children {
        rename_types(child, false);
    }
    let tag = object.tag.as_str();
    if tag.ends_with("Constraint") {
        disabled_to(object, "isEnforced");
    } else if is_muscle(tag)
        || ["Actuator", "Force", "Spring", "Ligament"]
            .iter()
            .any(|s| tag.ends_with(s))
    {
        upgrade_force(object, version);
    } else if tag == "Body" {
        inertia_to_vec6(object, version);
    } else if tag == "Marker" {
        body_to_socket(object, "body", "socket_parent_frame");
    }
}

fn rename_types(e: &mut Element, in_force_set: bool) {
    if let Some((_, new)) = RENAMES.iter().find(|(old, _)| *old == e.tag) {
        e.tag = (*new).to_string();
    }
    let is_force_objects = in_force_set && e.tag == "objects";
    let in_forces = e.tag == "ForceSet";
    for child in &mut e.children {
        if is_force_objects {
            if let Some((_, new)) = FORCE_RENAMES.iter().find(|(old, _)| *old == child.tag) {
                child.tag = (*new).to_string();
            }
        }
        rename_types(child, in_forces);
    }
}

/// `<XxxSet><objects>` of the model, for editing.
fn set_objects_mut<'e>(model: &'e mut Element, set: &str) -> Option<&'e mut Element> {
    model
        .children
        .iter_mut()
        .find(|c| c.tag == set)?
        .children
        .iter_mut()
        .find(|c| c.tag == "objects")
}

fn child_mut<'e>(e: &'e mut Element, tag: &str) -> Option<&'e mut Element> {
    e.children.iter_mut().find(|c| c.tag == tag)
}

fn take_child(e: &mut Element, tag: &str) -> Option<Element> {
    let i = e.children.iter().position(|c| c.tag == tag)?;
    Some(e.children.remove(i))
}

fn text_el(tag: &str, text: impl Into<String>, line: usize) -> Element {
    let mut e = Element::new(tag).with_text(text);
    e.line = line;
    e
}

/// Path of a body named in an old file.
fn body_path(name: &str) -> String {
    if name == "ground" {
        "/ground".into()
    } else {
        format!("/bodyset/{name}")
    }
}

/// Old `<body>name</body>` becomes `<socket_parent_frame>/bodyset/name</...>`.
fn body_to_socket(e: &mut Element, old: &str, new: &str) {
    if e.child(new).is_some() {
        return;
    }
    if let Some(b) = child_mut(e, old) {
        let name = b.text.trim().to_string();
        b.tag = new.to_string();
        b.text = body_path(&name);
    }
}

fn rename_child(e: &mut Element, old: &str, new: &str) {
    if e.child(new).is_some() {
        return;
    }
    if let Some(c) = child_mut(e, old) {
        c.tag = new.to_string();
    }
}

/// `isDisabled` (before 30509) becomes `appliesForce` or `isEnforced`, negated.
fn disabled_to(e: &mut Element, new: &str) {
    if e.child(new).is_some() {
        take_child(e, "isDisabled");
        return;
    }
    if let Some(c) = child_mut(e, "isDisabled") {
        let disabled = matches!(c.text.trim().to_ascii_lowercase().as_str(), "true" | "1");
        c.tag = new.to_string();
        c.text = (!disabled).to_string();
    }
}

/// A PhysicalOffsetFrame element made from an old joint's or linker's
/// location and orientation. OpenSim writes them through a default
/// `ostream` (`XMLDocument::addPhysicalOffsetFrame30505_30517`), so the
/// frame holds them to six significant digits.
fn offset_frame(
    name: &str,
    parent: &str,
    translation: &str,
    orientation: &str,
    line: usize,
) -> Element {
    let mut f = Element::new("PhysicalOffsetFrame").with_attr("name", name);
    f.line = line;
    f.children.push(text_el("socket_parent", parent, line));
    f.children
        .push(text_el("translation", six_digit_text(translation), line));
    f.children
        .push(text_el("orientation", six_digit_text(orientation), line));
    f
}

/// Numbers of `text` to six significant digits (unchanged if not numbers).
fn six_digit_text(text: &str) -> String {
    match msk_formats::xml::parse_f64_list(text) {
        Some(values) => values
            .iter()
            .map(|&v| six_significant_digits(v).to_string())
            .collect::<Vec<_>>()
            .join(" "),
        None => text.to_string(),
    }
}

fn take_text(e: &mut Element, tag: &str) -> Option<String> {
    take_child(e, tag).map(|c| c.text)
}

/// Old TwoFrameLinker layout (`body_1`, `location_body_1`, ...) to sockets and frames.
fn two_frames_from_bodies(e: &mut Element) {
    if e.child("body_1").is_none() || e.child("socket_frame1").is_some() {
        return;
    }
    let line = e.line;
    let mut frames = Element::new("frames");
    frames.line = line;
    for (i, body_tag) in ["body_1", "body_2"].iter().enumerate() {
        let n = i + 1;
        let body = take_text(e, body_tag)
            .unwrap_or_default()
            .trim()
            .to_string();
        let location =
            take_text(e, &format!("location_body_{n}")).unwrap_or_else(|| "0 0 0".into());
        let orientation =
            take_text(e, &format!("orientation_body_{n}")).unwrap_or_else(|| "0 0 0".into());
        let name = format!(
            "{body}_offset{}",
            if i == 1 && body_is_first(&frames, &body) {
                "_2"
            } else {
                ""
            }
        );
        frames.children.push(offset_frame(
            &name,
            &body_path(&body),
            &location,
            &orientation,
            line,
        ));
        e.children
            .push(text_el(&format!("socket_frame{n}"), name, line));
    }
    e.children.push(frames);
}

fn body_is_first(frames: &Element, body: &str) -> bool {
    frames
        .children
        .first()
        .is_some_and(|f| f.name() == format!("{body}_offset"))
}

fn upgrade_force(force: &mut Element, version: u32) {
    disabled_to(force, "appliesForce");
    if is_muscle(&force.tag) && effective_version(version) < MUSCLE_CONTROLS_TRUSTED_FROM {
        drop_if_equal(force, "min_control", 0.0);
        drop_if_equal(force, "max_control", 1.0);
    }
    if force.tag == "BushingForce" {
        two_frames_from_bodies(force);
    }
    // Muscles before 20302 held their points directly (Muscle.cpp).
    if force.child("GeometryPath").is_none()
        && (force.child("PathPointSet").is_some() || force.child("PathWrapSet").is_some())
    {
        let mut path = Element::new("GeometryPath");
        path.line = force.line;
        if let Some(points) = take_child(force, "PathPointSet") {
            path.children.push(points);
        }
        if let Some(wraps) = take_child(force, "PathWrapSet") {
            path.children.push(wraps);
        }
        force.children.push(path);
    }
    rename_child(force, "pennation_angle", "pennation_angle_at_optimal");
    for e in force.children.iter_mut() {
        if e.tag == "GeometryPath" {
            upgrade_path(e);
        }
    }
}

/// Remove `<tag>` when it holds `value` (`SimTK::isNumericallyEqual`).
fn drop_if_equal(e: &mut Element, tag: &str, value: f64) {
    let equal = e
        .child_text(tag)
        .and_then(msk_formats::xml::parse_f64)
        .is_some_and(|v| (v - value).abs() <= 1e-14 * v.abs().max(value.abs()).max(1.0));
    if equal {
        take_child(e, tag);
    }
}

fn upgrade_path(path: &mut Element) {
    path.children
        .retain(|c| !OLD_VISUALS.contains(&c.tag.as_str()));
    if let Some(points) = child_mut(path, "PathPointSet").and_then(|s| child_mut(s, "objects")) {
        for p in &mut points.children {
            body_to_socket(p, "body", "socket_parent_frame");
            rename_child(p, "coordinate", "socket_coordinate");
            for axis in ["x", "y", "z"] {
                rename_child(
                    p,
                    &format!("{axis}_coordinate"),
                    &format!("socket_{axis}_coordinate"),
                );
            }
            p.children
                .retain(|c| !OLD_VISUALS.contains(&c.tag.as_str()));
        }
    }
}

/// Bodies: Vec6 inertia, old ground to `<Ground>`, nested joints to a JointSet.
fn upgrade_bodies_and_joints(
    model: &mut Element,
    version: u32,
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<(), XmlError> {
    let has_joint_set = model.child("JointSet").is_some();
    let mut joints = Vec::new();
    let mut ground = None;
    if let Some(bodies) = set_objects_mut(model, "BodySet") {
        let mut kept = Vec::with_capacity(bodies.children.len());
        for mut body in std::mem::take(&mut bodies.children) {
            inertia_to_vec6(&mut body, version);
            let nested = take_child(&mut body, "Joint");
            body.children
                .retain(|c| !OLD_VISUALS.contains(&c.tag.as_str()));
            if body.tag == "Body" && body.name() == "ground" && !has_joint_set {
                ground = Some(body);
                continue;
            }
            if let Some(joint) = nested.and_then(|j| j.children.into_iter().next()) {
                joints.push(nested_joint(joint, body.name(), path, warnings)?);
            }
            kept.push(body);
        }
        bodies.children = kept;
    }
    if let Some(mut g) = ground {
        g.tag = "Ground".into();
        let position = model
            .children
            .iter()
            .position(|c| c.tag == "BodySet")
            .unwrap_or(0);
        g.children
            .retain(|c| c.tag == "WrapObjectSet" || c.tag == "attached_geometry");
        model.children.insert(position, g);
    }
    if !has_joint_set && !joints.is_empty() {
        let mut objects = Element::new("objects");
        objects.children = joints;
        let set = Element::new("JointSet")
            .with_attr("name", "jointset")
            .with_child(objects);
        model.children.push(set);
    }
    if let Some(joints) = set_objects_mut(model, "JointSet") {
        for j in &mut joints.children {
            if let Some(st) = child_mut(j, "SpatialTransform") {
                st.children.retain(|c| c.tag == "TransformAxis");
            }
        }
    }
    Ok(())
}

/// Bodies before 30500 hold `inertia_xx` ... `inertia_yz`. OpenSim
/// (`Body::updateFromXMLNode`) starts from `1 1 1 0 0 0`, takes the
/// components present, and writes them through a default `ostream`, i.e. to
/// six significant digits; a body that also has `<inertia>` keeps that one.
fn inertia_to_vec6(body: &mut Element, version: u32) {
    let old_layout = body.child("inertia_xx").is_some()
        || (effective_version(version) < OLD_INERTIA_UNTIL && body.tag == "Body");
    if !old_layout {
        return;
    }
    let line = body.child("inertia_xx").map_or(body.line, |c| c.line);
    let mut inertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0];
    for (value, s) in inertia.iter_mut().zip(["xx", "yy", "zz", "xy", "xz", "yz"]) {
        if let Some(v) =
            take_text(body, &format!("inertia_{s}")).and_then(|t| msk_formats::xml::parse_f64(&t))
        {
            *value = v;
        }
    }
    if body.child("inertia").is_some() {
        return;
    }
    let parts: Vec<String> = inertia
        .iter()
        .map(|&v| six_significant_digits(v).to_string())
        .collect();
    body.children
        .push(text_el("inertia", parts.join(" "), line));
}

/// The version from which bodies hold a six-vector `<inertia>`.
const OLD_INERTIA_UNTIL: u32 = 30500;

/// `v` rounded as C++'s default `ostream << double` prints it (`%g`, six
/// significant digits).
fn six_significant_digits(v: f64) -> f64 {
    if !v.is_finite() || v == 0.0 {
        return v;
    }
    format!("{v:.5e}").parse().unwrap_or(v)
}

/// A joint nested in its child body (before 30505) in the 4.x layout.
fn nested_joint(
    mut j: Element,
    child: &str,
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<Element, XmlError> {
    let line = j.line;
    let parent = take_text(&mut j, "parent_body")
        .map(|t| t.trim().to_string())
        .ok_or_else(|| element_error(path, &j, "missing <parent_body>"))?;
    let zero = || "0 0 0".to_string();
    let loc_p = take_text(&mut j, "location_in_parent").unwrap_or_else(zero);
    let ori_p = take_text(&mut j, "orientation_in_parent").unwrap_or_else(zero);
    let loc_c = take_text(&mut j, "location_in_child")
        .or_else(|| take_text(&mut j, "location"))
        .unwrap_or_else(zero);
    let ori_c = take_text(&mut j, "orientation_in_child")
        .or_else(|| take_text(&mut j, "orientation"))
        .unwrap_or_else(zero);
    let reverse = take_text(&mut j, "reverse")
        .is_some_and(|t| matches!(t.trim().to_ascii_lowercase().as_str(), "true" | "1"));
    let parent_frame = format!("{parent}_offset");
    let child_frame = format!("{child}_offset");
    let (socket_parent, socket_child) = if reverse {
        warnings.push(format!(
            "joint {}: reverse=true, parent and child frames swapped as OpenSim 4 does",
            j.name()
        ));
        (child_frame.clone(), parent_frame.clone())
    } else {
        (parent_frame.clone(), child_frame.clone())
    };
    let mut coordinates = Element::new("coordinates");
    coordinates.line = line;
    if let Some(mut set) = take_child(&mut j, "CoordinateSet") {
        if let Some(objects) = take_child(&mut set, "objects") {
            coordinates.children = objects.children;
        }
    }
    if j.child("coordinates").is_some() {
        take_child(&mut j, "coordinates");
    }
    if let Some(axes) = take_child(&mut j, "TransformAxisSet") {
        j.children.push(transform_axis_set(axes, line));
    }
    let mut frames = Element::new("frames");
    frames.line = line;
    frames.children.push(offset_frame(
        &parent_frame,
        &body_path(&parent),
        &loc_p,
        &ori_p,
        line,
    ));
    frames.children.push(offset_frame(
        &child_frame,
        &body_path(child),
        &loc_c,
        &ori_c,
        line,
    ));
    let mut head = vec![
        text_el("socket_parent_frame", socket_parent, line),
        text_el("socket_child_frame", socket_child, line),
        coordinates,
        frames,
    ];
    head.append(&mut j.children);
    j.children = head;
    Ok(j)
}

/// Pre-10901 `TransformAxisSet` (axes flagged `is_rotation`) to a
/// SpatialTransform (`CustomJoint::updateFromXMLNode`).
fn transform_axis_set(set: Element, line: usize) -> Element {
    let mut rotations = Vec::new();
    let mut translations = Vec::new();
    let axes = set
        .children
        .into_iter()
        .find(|c| c.tag == "objects")
        .map(|o| o.children)
        .unwrap_or_default();
    for mut axis in axes.into_iter().filter(|a| a.tag == "TransformAxis") {
        let is_rotation = take_text(&mut axis, "is_rotation")
            .is_some_and(|t| t.trim().eq_ignore_ascii_case("true"));
        rename_child(&mut axis, "coordinate", "coordinates");
        if is_rotation {
            rotations.push(axis);
        } else {
            translations.push(axis);
        }
    }
    let mut st = Element::new("SpatialTransform");
    st.line = line;
    for (group, names) in [
        (rotations, ["rotation1", "rotation2", "rotation3"]),
        (
            translations,
            ["translation1", "translation2", "translation3"],
        ),
    ] {
        let mut vectors: Vec<[f64; 3]> = group
            .iter()
            .map(|a| {
                a.child_text("axis")
                    .and_then(msk_formats::xml::parse_f64_list)
                    .and_then(|v| v.try_into().ok())
                    .unwrap_or([0.0; 3])
            })
            .collect();
        independent_axes(&mut vectors);
        let mut group = group.into_iter();
        for (i, name) in names.iter().enumerate() {
            let mut axis = group.next().unwrap_or_else(|| {
                Element::new("TransformAxis").with_child(Element::new("function").with_child(
                    Element::new("Constant").with_child(Element::new("value").with_text("0")),
                ))
            });
            axis.attributes.retain(|(k, _)| k != "name");
            axis.attributes.push(("name".into(), (*name).into()));
            axis.children.retain(|c| c.tag != "axis");
            let v = vectors.get(i).copied().unwrap_or([0.0; 3]);
            axis.children
                .push(text_el("axis", format!("{} {} {}", v[0], v[1], v[2]), line));
            st.children.push(axis);
        }
    }
    st
}

/// `SpatialTransform::constructIndependentAxes`: complete 1 or 2 given axes to 3.
fn independent_axes(v: &mut Vec<[f64; 3]>) {
    use nalgebra::Vector3;
    let defaults = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let given = v.len();
    while v.len() < 3 {
        v.push(defaults[v.len()]);
    }
    let a = |x: [f64; 3]| Vector3::new(x[0], x[1], x[2]);
    match given {
        2 => {
            let c = a(v[0]).cross(&a(v[1])).normalize();
            v[2] = [c.x, c.y, c.z];
        }
        1 => {
            if (a(v[0]).dot(&a(v[1])).abs() - 1.0).abs() < 1e-4 {
                v[1] = v[2];
            }
            let c = a(v[1]).cross(&a(v[0])).normalize();
            v[2] = [c.x, c.y, c.z];
        }
        _ => {}
    }
}
