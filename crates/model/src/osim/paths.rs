//! Geometry paths (points, conditional and moving points, wrap references)
//! and wrap objects.

use nalgebra::Vector3;

use super::forces::ForceContext;
use super::frames::vec3_or_zero;
use super::functions::function_property;
use super::read::point_in_body;
use crate::model::{
    BodyIndex, GeometryPath, PathPoint, PathPointKind, PathWrap, WrapObject, WrapShape,
};
use msk_formats::xml::{Element, Reading, XmlError};

/// Path children kept as display XML.
const PATH_PROPERTIES: &[&str] = &["PathPointSet", "PathWrapSet"];

/// Read a `<GeometryPath>` of force `owner` (class and name, for messages).
pub fn read_path(
    ctx: &ForceContext<'_, '_>,
    e: &Element,
    owner: &str,
) -> Result<GeometryPath, XmlError> {
    let r = ctx.r;
    let mut points = Vec::new();
    let list = e
        .child("PathPointSet")
        .and_then(|s| s.child("objects"))
        .into_iter()
        .flat_map(|o| o.children.iter());
    for p in list {
        points.push(read_point(ctx, p, owner)?);
    }
    let mut wraps = Vec::new();
    let list = e
        .child("PathWrapSet")
        .and_then(|s| s.child("objects"))
        .into_iter()
        .flat_map(|o| o.children.iter());
    for w in list {
        let name_el = r.required(w, "wrap_object")?;
        let name = name_el.text.trim();
        let wrap_object = *ctx.names.wraps.get(name).ok_or_else(|| {
            r.error(
                name_el,
                format!("wrap object '{name}' named by <PathWrap> of {owner} does not exist"),
            )
        })?;
        let range = match w.child("range") {
            Some(c) => {
                let v = r.f64_n::<2>(c)?;
                [v[0] as i32, v[1] as i32]
            }
            None => [-1, -1],
        };
        wraps.push(PathWrap {
            wrap_object,
            method: w
                .child_text("method")
                .map_or("hybrid", str::trim)
                .to_string(),
            range,
        });
    }
    Ok(GeometryPath {
        points,
        wraps,
        visual: e
            .children
            .iter()
            .filter(|c| !PATH_PROPERTIES.contains(&c.tag.as_str()))
            .cloned()
            .collect(),
    })
}

fn read_point(ctx: &ForceContext<'_, '_>, p: &Element, owner: &str) -> Result<PathPoint, XmlError> {
    let r = ctx.r;
    let name = p.name().to_string();
    let socket = p.child("socket_parent_frame").ok_or_else(|| {
        r.error(
            p,
            format!("missing <socket_parent_frame> (or <body>) in point {name} of {owner}"),
        )
    })?;
    let frame = ctx
        .frames
        .resolve(r, socket, "/forceset")
        .map_err(|e| super::read::rename_error(e, &format!("<{}> {name} of {owner}", p.tag)))?;
    let location = vec3_or_zero(r, p, "location")?;
    let coordinate = |tag: &str| -> Result<Option<usize>, XmlError> {
        let Some(c) = p.child(tag) else {
            return Ok(None);
        };
        if c.text.trim().is_empty() {
            return Ok(None);
        }
        ctx.names.coordinate(&c.text).map(Some).ok_or_else(|| {
            r.error(
                c,
                format!(
                    "coordinate '{}' named by <{}> of {owner} does not exist",
                    c.text.trim(),
                    p.tag
                ),
            )
        })
    };
    let kind = match p.tag.as_str() {
        "PathPoint" => PathPointKind::Fixed,
        "ConditionalPathPoint" => {
            let coordinate = coordinate("socket_coordinate")?.ok_or_else(|| {
                r.error(
                    p,
                    format!("missing <socket_coordinate> in {name} of {owner}"),
                )
            })?;
            let range = match p.child("range") {
                Some(c) => r.f64_n::<2>(c)?,
                None => [0.0, 0.0],
            };
            PathPointKind::Conditional { coordinate, range }
        }
        "MovingPathPoint" => {
            let mut axes: [Option<(usize, crate::Function)>; 3] = [None, None, None];
            let mut constant: [Option<crate::Function>; 3] = [None, None, None];
            for (i, axis) in ["x", "y", "z"].iter().enumerate() {
                let prop = format!("{axis}_location");
                let context = || format!("<{prop}> of <MovingPathPoint> {name} of {owner}");
                let f = function_property(r, p, &prop, &context)?;
                let q = coordinate(&format!("socket_{axis}_coordinate"))?;
                match (f, q) {
                    (Some(f), Some(q)) => axes[i] = Some((q, f)),
                    (Some(f), None) => constant[i] = Some(f),
                    (None, _) => {}
                }
            }
            if !(frame.translation == Vector3::zeros() && frame.orientation == Vector3::zeros()) {
                return Err(r.error(
                    p,
                    format!(
                        "MovingPathPoint {name} of {owner} on an offset frame is not supported"
                    ),
                ));
            }
            let [x, y, z] = axes;
            PathPointKind::Moving { x, y, z, constant }
        }
        other => {
            return Err(r.error(p, format!("unknown path point type <{other}> in {owner}")));
        }
    };
    Ok(PathPoint {
        name,
        body: frame.body,
        location: point_in_body(&frame, &location),
        kind,
    })
}

/// Children of a wrap object that are typed.
const WRAP_PROPERTIES: &[&str] = &[
    "xyz_body_rotation",
    "translation",
    "quadrant",
    "active",
    "radius",
    "length",
    "dimensions",
    "inner_radius",
    "outer_radius",
];

/// Read a wrap object fixed on `body`; `None` for unsupported shapes.
pub fn read_wrap_object(
    r: &Reading<'_>,
    w: &Element,
    body: BodyIndex,
) -> Result<Option<WrapObject>, XmlError> {
    let shape = match w.tag.as_str() {
        // Defaults of WrapCylinder.cpp, WrapSphere.cpp, WrapEllipsoid.cpp, WrapTorus.cpp.
        "WrapCylinder" => WrapShape::Cylinder {
            radius: r.child_f64_or(w, "radius", 1.0)?,
            length: r.child_f64_or(w, "length", 1.0)?,
        },
        "WrapSphere" => WrapShape::Sphere {
            radius: r.child_f64_or(w, "radius", 0.05)?,
        },
        "WrapEllipsoid" => WrapShape::Ellipsoid {
            dimensions: match w.child("dimensions") {
                Some(d) => Vector3::from(r.f64_n::<3>(d)?),
                None => Vector3::repeat(0.05),
            },
        },
        "WrapTorus" => WrapShape::Torus {
            inner_radius: r.child_f64_or(w, "inner_radius", 0.01)?,
            outer_radius: r.child_f64_or(w, "outer_radius", 0.05)?,
        },
        _ => return Ok(None),
    };
    Ok(Some(WrapObject {
        name: w.name().to_string(),
        body,
        shape,
        xyz_body_rotation: vec3_or_zero(r, w, "xyz_body_rotation")?,
        translation: vec3_or_zero(r, w, "translation")?,
        quadrant: w
            .child_text("quadrant")
            .map_or("all", str::trim)
            .to_string(),
        active: r.child_bool_or(w, "active", true)?,
        visual: w
            .children
            .iter()
            .filter(|c| !WRAP_PROPERTIES.contains(&c.tag.as_str()))
            .cloned()
            .collect(),
    }))
}
