//! Foxglove's well-known message types, as JSON (`json` message encoding
//! with the `jsonschema` schemas Foxglove publishes, vendored in
//! `schemas/`: foxglove-sdk, MIT licence).
//!
//! Only the fields these exports use are built, but every field the
//! schemas mark required is written (empty lists where unused), so the
//! messages validate against the published schemas as they are.
//! Field order is fixed by the struct definitions, so the same values give
//! the same bytes.

use serde::Serialize;

/// Schema name and JSON Schema text of `foxglove.FrameTransforms`.
pub const FRAME_TRANSFORMS: (&str, &str) = (
    "foxglove.FrameTransforms",
    include_str!("../schemas/FrameTransforms.json"),
);
/// Schema name and JSON Schema text of `foxglove.SceneUpdate`.
pub const SCENE_UPDATE: (&str, &str) = (
    "foxglove.SceneUpdate",
    include_str!("../schemas/SceneUpdate.json"),
);

/// Seconds and nanoseconds (`time` and `duration` of the schemas).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: u32,
    /// Nanoseconds, `0..1e9`.
    pub nsec: u32,
}

impl Time {
    /// From nanoseconds.
    pub fn from_nanos(ns: u64) -> Self {
        Self {
            sec: (ns / 1_000_000_000) as u32,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
    /// Zero.
    pub const ZERO: Time = Time { sec: 0, nsec: 0 };
}

/// `foxglove.Vector3` / `foxglove.Point3`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from(v: [f64; 3]) -> Self {
        Self {
            x: v[0],
            y: v[1],
            z: v[2],
        }
    }
}

/// `foxglove.Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Quaternion {
    /// No rotation.
    pub const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };
}

impl From<[f64; 4]> for Quaternion {
    fn from(q: [f64; 4]) -> Self {
        Self {
            x: q[0],
            y: q[1],
            z: q[2],
            w: q[3],
        }
    }
}

/// `foxglove.Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    /// Position.
    pub position: Vector3,
    /// Orientation.
    pub orientation: Quaternion,
}

impl Pose {
    /// At `p`, not rotated.
    pub fn at(p: [f64; 3]) -> Self {
        Self {
            position: p.into(),
            orientation: Quaternion::IDENTITY,
        }
    }
}

/// `foxglove.Color` (components in [0, 1]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Opacity.
    pub a: f64,
}

impl Color {
    /// An opaque colour.
    pub const fn rgb(r: f64, g: f64, b: f64) -> Self {
        Self { r, g, b, a: 1.0 }
    }
}

/// `foxglove.FrameTransform`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameTransform<'a> {
    /// Time of the transform.
    pub timestamp: Time,
    /// Parent frame.
    pub parent_frame_id: &'a str,
    /// Child frame.
    pub child_frame_id: &'a str,
    /// Child origin in the parent.
    pub translation: Vector3,
    /// Child orientation in the parent.
    pub rotation: Quaternion,
}

/// `foxglove.FrameTransforms`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameTransforms<'a> {
    /// The transforms.
    pub transforms: Vec<FrameTransform<'a>>,
}

/// `foxglove.ArrowPrimitive` (points along +x of its pose).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Arrow {
    /// Tail position and direction.
    pub pose: Pose,
    /// Shaft length.
    pub shaft_length: f64,
    /// Shaft diameter.
    pub shaft_diameter: f64,
    /// Head length.
    pub head_length: f64,
    /// Head diameter.
    pub head_diameter: f64,
    /// Colour.
    pub color: Color,
}

/// `foxglove.SpherePrimitive`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sphere {
    /// Centre.
    pub pose: Pose,
    /// Diameters along x, y, z.
    pub size: Vector3,
    /// Colour.
    pub color: Color,
}

/// `foxglove.CubePrimitive`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cube {
    /// Centre and orientation.
    pub pose: Pose,
    /// Edge lengths along the cube's x, y, z.
    pub size: Vector3,
    /// Colour.
    pub color: Color,
}

/// `foxglove.LinePrimitive`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Line {
    /// 0 line strip, 1 loop, 2 list of segments.
    #[serde(rename = "type")]
    pub kind: u8,
    /// Origin of the points.
    pub pose: Pose,
    /// Thickness (m unless scale invariant).
    pub thickness: f64,
    /// Thickness in screen pixels.
    pub scale_invariant: bool,
    /// The points.
    pub points: Vec<Vector3>,
    /// Colour.
    pub color: Color,
    /// Per-point colours (unused).
    pub colors: [Color; 0],
    /// Indices (unused).
    pub indices: [u32; 0],
}

/// `foxglove.TriangleListPrimitive`: triangles through `points`, three
/// `indices` a triangle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TriangleList {
    /// Origin of the points.
    pub pose: Pose,
    /// The vertices.
    pub points: Vec<Vector3>,
    /// Colour.
    pub color: Color,
    /// Per-vertex colours (unused).
    pub colors: [Color; 0],
    /// Three indices into `points` per triangle.
    pub indices: Vec<u32>,
}

/// A line strip through `points` in its entity's frame.
pub const LINE_STRIP: u8 = 0;
/// Segments between consecutive pairs of `points`.
pub const LINE_LIST: u8 = 2;

/// `foxglove.KeyValuePair`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyValue {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// `foxglove.SceneEntity` with arrows, cubes, spheres, lines and triangles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Entity<'a> {
    /// Time of the entity.
    pub timestamp: Time,
    /// Frame its primitives are in.
    pub frame_id: &'a str,
    /// Identifier (replaces the previous entity of that id).
    pub id: &'a str,
    /// Zero: until replaced.
    pub lifetime: Time,
    /// Moves with its frame after `timestamp`.
    pub frame_locked: bool,
    /// Key-value pairs shown on selection.
    pub metadata: Vec<KeyValue>,
    /// Arrows.
    pub arrows: Vec<Arrow>,
    /// Cubes.
    pub cubes: Vec<Cube>,
    /// Spheres.
    pub spheres: Vec<Sphere>,
    /// Cylinders (unused).
    pub cylinders: [u8; 0],
    /// Lines.
    pub lines: Vec<Line>,
    /// Triangle lists.
    pub triangles: Vec<TriangleList>,
    /// Texts (unused).
    pub texts: [u8; 0],
    /// Models (unused).
    pub models: [u8; 0],
}

impl<'a> Entity<'a> {
    /// An empty entity.
    pub fn new(timestamp: Time, frame_id: &'a str, id: &'a str) -> Self {
        Self {
            timestamp,
            frame_id,
            id,
            lifetime: Time::ZERO,
            frame_locked: true,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: [],
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: [],
            models: [],
        }
    }
}

/// `foxglove.SceneUpdate` (no deletions: entities are replaced by id).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneUpdate<'a> {
    /// Deletions (unused).
    pub deletions: [u8; 0],
    /// Entities.
    pub entities: Vec<Entity<'a>>,
}

impl<'a> SceneUpdate<'a> {
    /// An update that adds or replaces these entities and deletes nothing.
    pub fn of(entities: Vec<Entity<'a>>) -> Self {
        Self {
            deletions: [],
            entities,
        }
    }
}

/// The arrow from `tail` along `vector` scaled by `scale` (m per unit),
/// `None` for a zero or non-finite vector.
pub fn arrow(tail: [f64; 3], vector: [f64; 3], scale: f64, color: Color) -> Option<Arrow> {
    let n = (vector[0].powi(2) + vector[1].powi(2) + vector[2].powi(2)).sqrt();
    if !(n.is_finite() && n > 0.0 && tail.iter().all(|v| v.is_finite())) {
        return None;
    }
    let d = [vector[0] / n, vector[1] / n, vector[2] / n];
    let length = n * scale;
    let head = (0.2 * length).min(0.06);
    Some(Arrow {
        pose: Pose {
            position: tail.into(),
            orientation: x_to(d),
        },
        shaft_length: (length - head).max(0.0),
        shaft_diameter: 0.012,
        head_length: head,
        head_diameter: 0.03,
        color,
    })
}

/// The rotation taking +x to the unit vector `d`.
pub fn x_to(d: [f64; 3]) -> Quaternion {
    // q = (x cross d, 1 + x.d), normalized; opposite vectors turn about z.
    let (x, y, z, w) = (0.0, -d[2], d[1], 1.0 + d[0]);
    let n = (x * x + y * y + z * z + w * w).sqrt();
    if n < 1e-9 {
        return Quaternion {
            x: 0.0,
            y: 0.0,
            z: 1.0,
            w: 0.0,
        };
    }
    Quaternion {
        x: x / n,
        y: y / n,
        z: z / n,
        w: w / n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rotate(q: Quaternion, v: [f64; 3]) -> [f64; 3] {
        // v' = v + 2 w (u x v) + 2 u x (u x v)
        let u = [q.x, q.y, q.z];
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let t = cross(u, v);
        let t2 = cross(u, t);
        [0, 1, 2].map(|i| v[i] + 2.0 * q.w * t[i] + 2.0 * t2[i])
    }

    #[test]
    fn x_to_turns_x_onto_the_direction() {
        for d in [
            [0.0, 1.0, 0.0],
            [0.6, 0.0, -0.8],
            [-1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
        ] {
            let r = rotate(x_to(d), [1.0, 0.0, 0.0]);
            for i in 0..3 {
                assert!((r[i] - d[i]).abs() < 1e-12, "{d:?} -> {r:?}");
            }
        }
    }

    #[test]
    fn entity_has_every_required_field() {
        let e = Entity::new(Time::ZERO, "ground", "x");
        let v = serde_json::to_value(&e).unwrap();
        for k in [
            "timestamp",
            "frame_id",
            "id",
            "lifetime",
            "frame_locked",
            "metadata",
            "arrows",
            "cubes",
            "spheres",
            "cylinders",
            "lines",
            "triangles",
            "texts",
            "models",
        ] {
            assert!(v.get(k).is_some(), "{k}");
        }
    }
}
