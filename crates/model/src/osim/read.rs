//! The upgraded (4.x layout) tree to a typed [`Model`].

use std::collections::HashMap;
use std::path::Path;

use nalgebra::Vector3;

use super::forces::{read_force, ForceContext};
use super::frames::{vec3_or_zero, FrameTable};
use super::functions::function_property;
use super::joints::{build_axes, joint_kind, read_coordinate};
use super::paths::read_wrap_object;
use super::upgrade::Upgraded;
use crate::model::{Body, Constraint, IgnoredComponent, Joint, Marker, Model};
use msk_formats::xml::{Element, Reading, XmlError};

/// Model-level sets whose objects do not affect kinematics or dynamics here.
const IGNORED_SETS: &[(&str, &str)] = &[
    (
        "ControllerSet",
        "controllers do not affect kinematics or inverse dynamics",
    ),
    (
        "ContactGeometrySet",
        "contact geometry is display/contact only",
    ),
    ("ProbeSet", "probes only report values"),
    ("ComponentSet", "generic components are not modelled"),
];

/// Children of a body that are its typed properties (the rest is display XML).
const BODY_PROPERTIES: &[&str] = &["mass", "mass_center", "inertia", "WrapObjectSet"];

/// Name lookups used while building, so that references cost O(1).
pub struct Names {
    /// Body name to index.
    pub bodies: HashMap<String, usize>,
    /// Coordinate name to index.
    pub coordinates: HashMap<String, usize>,
    /// Wrap object name to index.
    pub wraps: HashMap<String, usize>,
}

impl Names {
    /// A coordinate named by a socket path or a bare name.
    pub fn coordinate(&self, text: &str) -> Option<usize> {
        let t = text.trim();
        let short = t.rsplit('/').next().unwrap_or(t);
        self.coordinates.get(short).copied()
    }
}

fn set_objects<'e>(model: &'e Element, set: &str) -> impl Iterator<Item = &'e Element> + 'e {
    model
        .child(set)
        .and_then(|s| s.child("objects"))
        .into_iter()
        .flat_map(|o| o.children.iter())
}

/// Build the model from the upgraded tree.
pub fn build(up: &Upgraded, path: &Path, warnings: &mut Vec<String>) -> Result<Model, XmlError> {
    let r = Reading { path };
    let m = &up.model;
    let ground_el = m.child("Ground");
    let ground_name = ground_el.map_or("ground", |g| match g.name() {
        "" => "ground",
        n => n,
    });

    // Bodies.
    let mut bodies = vec![Body {
        name: ground_name.to_string(),
        mass: 0.0,
        mass_center: Vector3::zeros(),
        inertia: [0.0; 6],
        joint: None,
        visual: ground_el.map_or_else(Vec::new, visual_children),
    }];
    let mut names = Names {
        bodies: HashMap::new(),
        coordinates: HashMap::new(),
        wraps: HashMap::new(),
    };
    names.bodies.insert(ground_name.to_string(), 0);
    let body_elements: Vec<&Element> = set_objects(m, "BodySet").collect();
    for b in &body_elements {
        if b.tag != "Body" {
            return Err(r.error(
                b,
                format!("expected <Body> in <BodySet>, found <{}>", b.tag),
            ));
        }
        let name = b.name().to_string();
        if names.bodies.insert(name.clone(), bodies.len()).is_some() {
            return Err(r.error(b, format!("duplicate body name '{name}'")));
        }
        let inertia = match b.child("inertia") {
            Some(e) => {
                let v = r.f64_vec(e)?;
                match v.len() {
                    6 => [v[0], v[1], v[2], v[3], v[4], v[5]],
                    3 => [v[0], v[1], v[2], 0.0, 0.0, 0.0],
                    n => {
                        return Err(r.error(e, format!("expected 6 numbers (or 3), found {n}")));
                    }
                }
            }
            None => [0.0; 6],
        };
        // OpenSim's default mass is NaN, which Body::getMassProperties rejects.
        let mass_el = r.required(b, "mass")?;
        let mass = r.f64(mass_el)?;
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(r.error(
                mass_el,
                format!("body {name}: mass must be a finite number >= 0, found {mass}"),
            ));
        }
        let inertia = effective_inertia(&name, mass, inertia, warnings);
        if let Some(problem) = invalid_inertia(&inertia) {
            return Err(r.error(
                b.child("inertia").unwrap_or(b),
                format!("body {name}: inertia {inertia:?} (xx yy zz xy xz yz) {problem}"),
            ));
        }
        if let Some(problem) = unphysical_inertia(&inertia) {
            warnings.push(format!(
                "body {name}: inertia {inertia:?} (xx yy zz xy xz yz) {problem}; used as given, as OpenSim 4.6 does"
            ));
        }
        bodies.push(Body {
            name,
            mass,
            mass_center: vec3_or_zero(&r, b, "mass_center")?,
            inertia,
            joint: None,
            visual: visual_children(b),
        });
    }
    let body_names: Vec<String> = bodies.iter().map(|b| b.name.clone()).collect();

    // Frames: bodies, then every PhysicalOffsetFrame list.
    let mut frames = FrameTable::new(&body_names);
    let joint_elements: Vec<&Element> = set_objects(m, "JointSet").collect();
    for j in &joint_elements {
        if let Some(list) = j.child("frames") {
            frames.add_offsets(&r, list, &format!("/jointset/{}", j.name()))?;
        }
    }
    for b in &body_elements {
        if let Some(list) = b.child("components") {
            frames.add_offsets(&r, list, &format!("/bodyset/{}", b.name()))?;
        }
    }
    if let Some(list) = m.child("components") {
        frames.add_offsets(&r, list, "")?;
    }
    for (set, prefix) in [
        ("ConstraintSet", "/constraintset"),
        ("ForceSet", "/forceset"),
    ] {
        for c in set_objects(m, set) {
            if let Some(list) = c.child("frames") {
                frames.add_offsets(&r, list, &format!("{prefix}/{}", c.name()))?;
            }
        }
    }

    // Joints and coordinates.
    let mut joints = Vec::with_capacity(joint_elements.len());
    let mut coordinates = Vec::new();
    for j in &joint_elements {
        let kind = joint_kind(&j.tag)
            .ok_or_else(|| r.error(j, format!("unknown joint type <{}>", j.tag)))?;
        let name = j.name().to_string();
        let owner = format!("/jointset/{name}");
        let parent_frame = frames.resolve(&r, r.required(j, "socket_parent_frame")?, &owner)?;
        let child_frame = frames.resolve(&r, r.required(j, "socket_child_frame")?, &owner)?;
        if parent_frame.body == child_frame.body {
            return Err(r.error(
                j,
                format!("joint {name}: parent and child frames are on the same body"),
            ));
        }
        let mut listed = Vec::new();
        if let Some(list) = j.child("coordinates") {
            for c in list.children_named("Coordinate") {
                listed.push(read_coordinate(&r, c, &name)?);
            }
        }
        let built = build_axes(&r, j, kind, listed, warnings)?;
        let joint_index = joints.len();
        let first = coordinates.len();
        let mut axes = built.axes;
        for axis in &mut axes {
            for c in &mut axis.coordinates {
                *c += first;
            }
        }
        let mut owned = Vec::with_capacity(built.coordinates.len());
        for mut c in built.coordinates {
            c.joint = joint_index;
            if names
                .coordinates
                .insert(c.name.clone(), coordinates.len())
                .is_some()
            {
                return Err(r.error(j, format!("duplicate coordinate name '{}'", c.name)));
            }
            owned.push(coordinates.len());
            coordinates.push(c);
        }
        let child = &mut bodies[child_frame.body];
        if child.joint.is_none() {
            child.joint = Some(joint_index);
        } else {
            warnings.push(format!(
                "joint {name}: body {} is already the child of another joint (closes a loop)",
                child.name
            ));
        }
        joints.push(Joint {
            name,
            kind,
            parent_frame,
            child_frame,
            coordinates: owned,
            axes,
        });
    }

    // Wrap objects, from ground and every body.
    let mut wrap_objects = Vec::new();
    let owners = std::iter::once((0usize, ground_el)).chain(
        body_elements
            .iter()
            .enumerate()
            .map(|(i, b)| (i + 1, Some(*b))),
    );
    for (body, element) in owners {
        let Some(element) = element else { continue };
        let list = element
            .child("WrapObjectSet")
            .and_then(|s| s.child("objects"))
            .into_iter()
            .flat_map(|o| o.children.iter());
        for w in list {
            match read_wrap_object(&r, w, body)? {
                Some(obj) => {
                    names
                        .wraps
                        .entry(obj.name.clone())
                        .or_insert(wrap_objects.len());
                    wrap_objects.push(obj);
                }
                None => warnings.push(format!(
                    "{}:{}: wrap object <{}> {} is not supported; ignored",
                    path.display(),
                    w.line,
                    w.tag,
                    w.name()
                )),
            }
        }
    }

    // Markers.
    let mut markers = Vec::new();
    for mk in set_objects(m, "MarkerSet") {
        let name = mk.name().to_string();
        let socket = r.required(mk, "socket_parent_frame")?;
        let frame = frames
            .resolve(&r, socket, &format!("/markerset/{name}"))
            .map_err(|e| rename_error(e, &format!("marker {name}")))?;
        let location = vec3_or_zero(&r, mk, "location")?;
        markers.push(Marker {
            name,
            body: frame.body,
            location: point_in_body(&frame, &location),
            fixed: r.child_bool_or(mk, "fixed", false)?,
        });
    }

    let mut ignored = Vec::new();
    let ctx = ForceContext {
        r: &r,
        names: &names,
        frames: &frames,
    };

    // Constraints.
    let mut constraints = Vec::new();
    for c in set_objects(m, "ConstraintSet") {
        match read_constraint(&ctx, c)? {
            Some(k) => constraints.push(k),
            None => {
                warnings.push(format!(
                    "{}:{}: constraint <{}> {} is not modelled; ignored",
                    path.display(),
                    c.line,
                    c.tag,
                    c.name()
                ));
                ignored.push(IgnoredComponent {
                    class: c.tag.clone(),
                    name: c.name().to_string(),
                    reason: "constraint class not modelled (affects kinematics in OpenSim)".into(),
                });
            }
        }
    }

    // Forces.
    let mut forces = Vec::new();
    for f in set_objects(m, "ForceSet") {
        let force = read_force(&ctx, f, warnings)?;
        if force.kind == crate::model::ForceKind::Other {
            warnings.push(format!(
                "{}:{}: force <{}> {} is not modelled; kept as XML",
                path.display(),
                f.line,
                f.tag,
                f.name()
            ));
            ignored.push(IgnoredComponent {
                class: f.tag.clone(),
                name: f.name().to_string(),
                reason: "force class not modelled; kept as XML for writing".into(),
            });
        }
        forces.push(force);
    }

    // Model-level XML that is kept but not modelled.
    let mut extra = Vec::new();
    for child in &m.children {
        let reason = IGNORED_SETS
            .iter()
            .find(|(t, _)| *t == child.tag)
            .map(|(_, r)| *r);
        let objects: Vec<&Element> = match child.tag.as_str() {
            "components" => child
                .children
                .iter()
                .filter(|c| c.tag != "PhysicalOffsetFrame")
                .collect(),
            "ModelVisualPreferences" => vec![child],
            _ if reason.is_some() => child
                .child("objects")
                .map(|o| o.children.iter().collect())
                .unwrap_or_default(),
            _ => continue,
        };
        let frames_only = child.tag == "components" && !child.children.is_empty();
        if objects.is_empty() && !frames_only {
            continue;
        }
        for o in objects {
            let why = reason.unwrap_or(if o.tag == "ModelVisualPreferences" {
                "visual preferences only"
            } else {
                "generic components are not modelled"
            });
            warnings.push(format!(
                "{}:{}: <{}> {} ignored: {why}",
                path.display(),
                o.line,
                o.tag,
                o.name()
            ));
            ignored.push(IgnoredComponent {
                class: o.tag.clone(),
                name: o.name().to_string(),
                reason: why.into(),
            });
        }
        extra.push(child.clone());
    }

    let gravity = match m.child("gravity") {
        Some(g) => Vector3::from(r.f64_n::<3>(g)?),
        None => Vector3::new(0.0, -9.80665, 0.0),
    };
    let text = |tag: &str, default: &str| {
        m.child_text(tag)
            .map_or_else(|| default.to_string(), |t| t.trim().to_string())
    };
    let mut model = Model {
        name: m.name().to_string(),
        source_version: up.version,
        gravity,
        credits: text("credits", ""),
        publications: text("publications", ""),
        length_units: text("length_units", "meters"),
        force_units: text("force_units", "N"),
        bodies,
        joints,
        coordinates,
        markers,
        constraints,
        forces,
        wrap_objects,
        tree_order: Vec::new(),
        ignored,
        extra,
    };
    model.tree_order = super::tree::multibody_tree_order(&model, warnings);
    if let Some(b) = disconnected_body(&model) {
        let at = body_elements.get(b - 1).copied().unwrap_or(m);
        return Err(r.error(
            at,
            format!(
                "body {} is not connected to ground by joints (its joints form a cycle among \
                 themselves, or it has none); OpenSim would add a FreeJoint, msk does not: \
                 add a joint from ground",
                model.bodies[b].name
            ),
        ));
    }
    Ok(model)
}

/// The first body no chain of joints (in either direction) links to ground.
fn disconnected_body(model: &Model) -> Option<usize> {
    let mut reached = vec![false; model.bodies.len()];
    reached[0] = true;
    let mut changed = true;
    while changed {
        changed = false;
        for j in &model.joints {
            let (p, c) = (j.parent_frame.body, j.child_frame.body);
            if reached[p] != reached[c] {
                reached[p] = true;
                reached[c] = true;
                changed = true;
            }
        }
    }
    reached.iter().position(|r| !r)
}

/// `Body::getInertia`: a massless body's inertia is zero whatever the file
/// says (OpenSim warns and resets it).
fn effective_inertia(
    name: &str,
    mass: f64,
    inertia: [f64; 6],
    warnings: &mut Vec<String>,
) -> [f64; 6] {
    use crate::model::SIGNIFICANT_REAL;
    let norm = inertia.iter().map(|v| v * v).sum::<f64>().sqrt();
    if mass.abs() <= SIGNIFICANT_REAL && norm > SIGNIFICANT_REAL {
        warnings.push(format!(
            "body {name} is massless but has a nonzero inertia; the inertia is zero, as OpenSim resets it"
        ));
        return [0.0; 6];
    }
    inertia
}

/// Why `[xx, yy, zz, xy, xz, yz]` cannot be used: not finite, or a
/// negative moment.
fn invalid_inertia(i: &[f64; 6]) -> Option<&'static str> {
    if i.iter().any(|v| !v.is_finite()) {
        return Some("is not finite");
    }
    let [xx, yy, zz, ..] = *i;
    if xx < 0.0 || yy < 0.0 || zz < 0.0 {
        return Some("has a negative moment of inertia");
    }
    None
}

/// Why a finite, non-negative inertia is not physical, as Simbody's
/// `Inertia::isValidInertiaMatrix` decides: each moment at most the sum of
/// the other two, each product at most half the moment about the third
/// axis, within a relative slop. Simbody checks this only in debug builds
/// (`SimTK_ERRCHK`), so OpenSim 4.6 loads such models (the FATLS cyclist
/// model's toes, 0.0001 0.0002 0.001): a warning, not an error.
fn unphysical_inertia(i: &[f64; 6]) -> Option<&'static str> {
    let [xx, yy, zz, xy, xz, yz] = *i;
    let slop = (xx + yy + zz).max(1.0) * crate::model::SIGNIFICANT_REAL;
    if xx + yy + slop < zz || xx + zz + slop < yy || yy + zz + slop < xx {
        return Some(
            "violates the triangle inequality (each moment at most the sum of the other two)",
        );
    }
    if xx + slop < (2.0 * yz).abs() || yy + slop < (2.0 * xz).abs() || zz + slop < (2.0 * xy).abs()
    {
        return Some("has a product of inertia larger than half the moment about the third axis");
    }
    None
}

/// A point given in `frame`, expressed in the frame's body.
pub fn point_in_body(frame: &crate::model::BodyFrame, p: &Vector3<f64>) -> Vector3<f64> {
    if frame.translation == Vector3::zeros() && frame.orientation == Vector3::zeros() {
        return *p;
    }
    frame.translation + crate::rotation::rotation_xyz(&frame.orientation) * p
}

/// Prefix the message of an element error with its owner.
pub fn rename_error(e: XmlError, owner: &str) -> XmlError {
    match e {
        XmlError::Element {
            path,
            line,
            tag,
            message,
        } => XmlError::Element {
            path,
            line,
            tag,
            message: format!("{message} (named by {owner})"),
        },
        other => other,
    }
}

fn visual_children(e: &Element) -> Vec<Element> {
    e.children
        .iter()
        .filter(|c| !BODY_PROPERTIES.contains(&c.tag.as_str()))
        .cloned()
        .collect()
}

fn enforced(r: &Reading<'_>, c: &Element) -> Result<bool, XmlError> {
    r.child_bool_or(c, "isEnforced", true)
}

fn read_constraint(
    ctx: &ForceContext<'_, '_>,
    c: &Element,
) -> Result<Option<Constraint>, XmlError> {
    let r = ctx.r;
    let name = c.name().to_string();
    Ok(Some(match c.tag.as_str() {
        "CoordinateCouplerConstraint" => {
            let coord = |text: &str, at: &Element| {
                ctx.names.coordinate(text).ok_or_else(|| {
                    r.error(
                        at,
                        format!(
                            "coordinate '{}' named by <CoordinateCouplerConstraint> {name} does not exist",
                            text.trim()
                        ),
                    )
                })
            };
            let indep_el = r.required(c, "independent_coordinate_names")?;
            let independent = indep_el
                .text
                .split_whitespace()
                .map(|t| coord(t, indep_el))
                .collect::<Result<Vec<_>, _>>()?;
            let dep_el = r.required(c, "dependent_coordinate_name")?;
            let dependent = coord(&dep_el.text, dep_el)?;
            let context = || format!("<CoordinateCouplerConstraint> {name}");
            let function = function_property(r, c, "coupled_coordinates_function", &context)?
                .ok_or_else(|| r.error(c, "missing <coupled_coordinates_function>"))?;
            Constraint::CoordinateCoupler {
                enforced: enforced(r, c)?,
                independent,
                dependent,
                function,
                scale_factor: r.child_f64_or(c, "scale_factor", 1.0)?,
                name,
            }
        }
        "WeldConstraint" => {
            let owner = format!("/constraintset/{name}");
            let (frame1, frame2) = ctx.two_frames(c, &owner)?;
            Constraint::Weld {
                enforced: enforced(r, c)?,
                frame1,
                frame2,
                name,
            }
        }
        "PointConstraint" => {
            let owner = format!("/constraintset/{name}");
            let f1 = ctx
                .frames
                .resolve(r, r.required(c, "socket_body_1")?, &owner)?;
            let f2 = ctx
                .frames
                .resolve(r, r.required(c, "socket_body_2")?, &owner)?;
            let p1 = vec3_or_zero(r, c, "location_body_1")?;
            let p2 = vec3_or_zero(r, c, "location_body_2")?;
            Constraint::Point {
                enforced: enforced(r, c)?,
                body1: f1.body,
                location1: point_in_body(&f1, &p1),
                body2: f2.body,
                location2: point_in_body(&f2, &p2),
                name,
            }
        }
        _ => return Ok(None),
    }))
}
