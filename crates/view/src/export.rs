//! The MCAP file Foxglove opens with no configuration.
//!
//! Channels (JSON messages, `jsonschema` schemas; message time = trial time):
//!
//! | topic | schema | one message per |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | frame: every body's pose in `ground` |
//! | `/bodies` | `foxglove.SceneUpdate` | frame: one entity per body without a drawn mesh, lines between its joint centres, spheres at them and at its mass centre, locked to the body's frame |
//! | `/meshes` | `foxglove.SceneUpdate` | once, at the first frame (only when a body has a mesh file found next to the model): one entity per such body, a triangle list per file, locked to the body's frame (kept until replaced; Foxglove's seek re-reads a topic's last message) |
//! | `/muscles` | `foxglove.SceneUpdate` | frame: one line strip per muscle through its current path, blue (activation 0) to red (1) |
//! | `/markers/model` | `foxglove.SceneUpdate` | frame: model markers as spheres |
//! | `/markers/experimental` | `foxglove.SceneUpdate` | `.trc` frame: measured markers as spheres |
//! | `/box` | `foxglove.SceneUpdate` | `.trc` frame: the lifted box as a cube fitted to its eight corner markers (none where a corner is missing) |
//! | `/loads` | `foxglove.SceneUpdate` | frame: external loads in ground and joint reactions in their frames, as arrows of 0.5 mm per N |
//! | `/signals` | `msk.TrialSignals` | frame: named fields per group (`coordinates`, `moments`, `activations`, `forces`, `residuals`, `joint_loads`) for the plot panel |
//!
//! Tables sampled at the frame times (linear between rows, omitted outside
//! a table's span). Scene points are rounded to [`SCENE_RESOLUTION`]; zstd
//! runs at level 1 (the export is meant to cost less than the SO it
//! shows). The per-frame messages are [`crate::json::Template`]s filled
//! with the frame's numbers (the bytes serde would write, without
//! re-serializing the constant parts). Bytes are deterministic: the
//! writer's library string is fixed, zstd runs single-threaded, JSON
//! fields come in struct order.

use std::collections::BTreeMap;
use std::io::{Cursor, Write};

use mcap::records::MessageHeader;
use mcap::{WriteOptions, Writer};
use serde_json::{Map, Value};

use crate::foxglove::{
    arrow, Color, Cube, Entity, FrameTransform, KeyValue, Line, Pose, SceneUpdate, Sphere, Time,
    TriangleList, Vector3, FRAME_TRANSFORMS, LINE_LIST, LINE_STRIP, SCENE_UPDATE,
};
use crate::json::{self, Sentinels, Template, HOLES, STAMP_HOLE};
use crate::pose::Poser;
use crate::types::{CarriedBox, FrameGeometry, Load, Markers, ModelOutline, Series};
use crate::ViewError;

/// Arrow length per newton (m/N).
pub const ARROW_SCALE: f64 = 0.0005;

/// Scene geometry (muscle points, markers) is written rounded to this
/// (m): 1 µm, finer than Foxglove's float32 rendering resolves at a metre,
/// and about half the JSON of full doubles. Body poses (`/tf`) are exact.
pub const SCENE_RESOLUTION: f64 = 1e-6;

fn round_point(p: [f64; 3]) -> [f64; 3] {
    p.map(|v| (v / SCENE_RESOLUTION).round() * SCENE_RESOLUTION)
}

/// What goes into one export besides the posed frames.
#[derive(Debug, Default)]
pub struct Extras {
    /// Measured markers.
    pub markers: Option<Markers>,
    /// SO activations (muscle colours; also a signal group).
    pub activations: Option<Series>,
    /// Signal groups by name, in topic order.
    pub signals: Vec<(String, Series)>,
    /// JRA loads (`<joint>_on_<body>_in_<frame>_fx..pz` become arrows).
    pub joint_loads: Option<Series>,
    /// The lifted box (see [`crate::carried_box`]).
    pub carried_box: Option<CarriedBox>,
}

/// What an export wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Summary {
    /// Messages per topic.
    pub messages: BTreeMap<String, u64>,
    /// File size (bytes).
    pub bytes: u64,
}

/// Nanoseconds of a trial time. The low-pass filter's resampled grid can
/// start a fraction of a millisecond before zero; such times are taken as 0.
fn nanos(t: f64) -> Result<u64, ViewError> {
    let t = if (-1e-3..0.0).contains(&t) { 0.0 } else { t };
    if !(t.is_finite() && t >= 0.0) {
        return Err(ViewError::Input(format!(
            "time {t} cannot be an MCAP message time; expected a finite time >= 0 s"
        )));
    }
    Ok((t * 1e9).round() as u64)
}

fn activation_colour(a: f64) -> Color {
    let a = if a.is_finite() {
        a.clamp(0.0, 1.0)
    } else {
        0.0
    };
    Color::rgb(
        0.2 + 0.7 * a,
        0.3 * (1.0 - a) + 0.1 * a,
        0.9 * (1.0 - a) + 0.1 * a,
    )
}

/// A field name the plot panel's message paths accept.
pub fn field_name(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The JSON Schema of `/signals` for these groups.
fn signals_schema(groups: &[(String, Series)]) -> String {
    let mut props = Map::new();
    for (name, s) in groups {
        let mut fields = Map::new();
        for l in &s.labels {
            fields.insert(field_name(l), serde_json::json!({"type": "number"}));
        }
        props.insert(
            name.clone(),
            serde_json::json!({"type": "object", "properties": Value::Object(fields)}),
        );
    }
    serde_json::json!({
        "title": "msk.TrialSignals",
        "description": "Named per-frame values of the trial's stage outputs (units as in the files).",
        "type": "object",
        "properties": Value::Object(props),
    })
    .to_string()
}

/// Joint reactions as (name, frame, [fx, fy, fz, px, py, pz] columns).
fn reaction_columns(jra: &Series) -> Vec<(String, String, [usize; 6])> {
    let mut out = Vec::new();
    for l in &jra.labels {
        let Some(root) = l.strip_suffix("_fx") else {
            continue;
        };
        let col = |s: &str| jra.index(&format!("{root}_{s}"));
        let (Some(fx), Some(fy), Some(fz), Some(px), Some(py), Some(pz)) = (
            col("fx"),
            col("fy"),
            col("fz"),
            col("px"),
            col("py"),
            col("pz"),
        ) else {
            continue;
        };
        let (Some((joint, _)), Some((_, frame))) =
            (root.split_once("_on_"), root.rsplit_once("_in_"))
        else {
            continue;
        };
        out.push((
            joint.to_string(),
            frame.to_string(),
            [fx, fy, fz, px, py, pz],
        ));
    }
    out
}

struct Channels {
    tf: u16,
    bodies: u16,
    meshes: Option<u16>,
    muscles: Option<u16>,
    model_markers: Option<u16>,
    markers: Option<u16>,
    carried_box: Option<u16>,
    loads: Option<u16>,
    signals: Option<u16>,
}

/// Write the MCAP of `poser`'s frames with `extras` into bytes.
pub fn export(
    outline: &ModelOutline,
    poser: &mut Poser<'_>,
    extras: &Extras,
) -> Result<(Vec<u8>, Summary), ViewError> {
    let err = |e: mcap::McapError| ViewError::Compute(format!("writing MCAP: {e}"));
    let options = WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .compression_level(1)
        .library("msk-view")
        .profile("");
    let mut w = Writer::with_options(Cursor::new(Vec::new()), options).map_err(err)?;
    let json = |w: &mut Writer<Cursor<Vec<u8>>>, (name, text): (&str, &str)| {
        w.add_schema(name, "jsonschema", text.as_bytes())
    };
    let tf_schema = json(&mut w, FRAME_TRANSFORMS).map_err(err)?;
    let scene_schema = json(&mut w, SCENE_UPDATE).map_err(err)?;
    let none = BTreeMap::new();
    let channel = |w: &mut Writer<Cursor<Vec<u8>>>, schema: u16, topic: &str| {
        w.add_channel(schema, topic, "json", &none)
    };
    let reactions = extras
        .joint_loads
        .as_ref()
        .map(reaction_columns)
        .unwrap_or_default();
    let has_loads = !reactions.is_empty() || poser.has_loads();
    let ch = Channels {
        tf: channel(&mut w, tf_schema, "/tf").map_err(err)?,
        bodies: channel(&mut w, scene_schema, "/bodies").map_err(err)?,
        meshes: outline
            .bodies
            .iter()
            .any(|b| !b.meshes.is_empty())
            .then(|| channel(&mut w, scene_schema, "/meshes"))
            .transpose()
            .map_err(err)?,
        muscles: (!outline.muscles.is_empty())
            .then(|| channel(&mut w, scene_schema, "/muscles"))
            .transpose()
            .map_err(err)?,
        model_markers: (!outline.markers.is_empty())
            .then(|| channel(&mut w, scene_schema, "/markers/model"))
            .transpose()
            .map_err(err)?,
        markers: extras
            .markers
            .as_ref()
            .map(|_| channel(&mut w, scene_schema, "/markers/experimental"))
            .transpose()
            .map_err(err)?,
        carried_box: extras
            .carried_box
            .as_ref()
            .map(|_| channel(&mut w, scene_schema, "/box"))
            .transpose()
            .map_err(err)?,
        loads: has_loads
            .then(|| channel(&mut w, scene_schema, "/loads"))
            .transpose()
            .map_err(err)?,
        signals: None,
    };
    let ch = if extras.signals.is_empty() {
        ch
    } else {
        let schema = w
            .add_schema(
                "msk.TrialSignals",
                "jsonschema",
                signals_schema(&extras.signals).as_bytes(),
            )
            .map_err(err)?;
        Channels {
            signals: Some(channel(&mut w, schema, "/signals").map_err(err)?),
            ..ch
        }
    };
    let mut sequence = 0u32;
    let mut put = |w: &mut Writer<Cursor<Vec<u8>>>,
                   channel_id: u16,
                   log_time: u64,
                   data: &[u8]|
     -> Result<(), ViewError> {
        sequence += 1;
        w.write_to_known_channel(
            &MessageHeader {
                channel_id,
                sequence,
                log_time,
                publish_time: log_time,
            },
            data,
        )
        .map_err(err)
    };

    let ground = "ground";
    let s = Sentinels::new();
    let n = |k: usize| s.numbers[k].as_slice();
    let h = |k: usize| HOLES[k];
    // /tf: one template per body, holes: stamp, translation, rotation.
    let tf_holes: Vec<&[u8]> = std::iter::once(s.stamp.as_slice())
        .chain((0..7).map(n))
        .collect();
    let tf_parts = outline
        .bodies
        .iter()
        .map(|b| {
            Template::of(
                &FrameTransform {
                    timestamp: STAMP_HOLE,
                    parent_frame_id: ground,
                    child_frame_id: &b.name,
                    translation: [h(0), h(1), h(2)].into(),
                    rotation: [h(3), h(4), h(5), h(6)].into(),
                },
                &tf_holes,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let bodies = Template::of(
        &SceneUpdate::of(body_entities(outline, STAMP_HOLE)),
        &[s.stamp.as_slice()],
    )?;
    // /muscles: one entity template per muscle, holes: stamp, metadata,
    // points, colour.
    let meta_hole = json::to_vec(&KeyValue {
        key: "\u{1}".into(),
        value: "\u{1}".into(),
    })?;
    let point_hole = json::to_vec(&Vector3::from([h(0), h(1), h(2)]))?;
    let muscle_parts = outline
        .muscles
        .iter()
        .map(|name| {
            let mut e = Entity::new(STAMP_HOLE, ground, name);
            e.frame_locked = false;
            e.metadata.push(KeyValue {
                key: "\u{1}".into(),
                value: "\u{1}".into(),
            });
            e.lines.push(Line {
                kind: LINE_STRIP,
                pose: Pose::at([0.0; 3]),
                thickness: 0.006,
                scale_invariant: false,
                points: vec![[h(0), h(1), h(2)].into()],
                color: Color {
                    r: h(3),
                    g: h(4),
                    b: h(5),
                    a: 1.0,
                },
                colors: [],
                indices: [],
            });
            Template::of(&e, &[&s.stamp, &meta_hole, &point_hole, n(3), n(4), n(5)])
        })
        .collect::<Result<Vec<_>, _>>()?;
    // Markers: an entity template (holes: stamp, spheres) and a sphere
    // template (holes: position).
    let spheres = |id: &'static str, size: f64, color: Color| -> Result<_, ViewError> {
        let sphere = Sphere {
            pose: Pose::at([h(0), h(1), h(2)]),
            size: [size; 3].into(),
            color,
        };
        let sphere_json = json::to_vec(&sphere)?;
        let mut e = Entity::new(STAMP_HOLE, ground, id);
        e.frame_locked = false;
        e.spheres.push(sphere);
        Ok((
            Template::of(&SceneUpdate::of(vec![e]), &[&s.stamp, &sphere_json])?,
            Template::new(&sphere_json, &[n(0), n(1), n(2)]),
        ))
    };
    let model_markers = spheres("model markers", 0.02, Color::rgb(1.0, 0.55, 0.0))?;
    let measured_markers = spheres("experimental markers", 0.015, Color::rgb(0.1, 0.5, 1.0))?;
    let signal_fields = extras
        .signals
        .iter()
        .map(|(group, s)| SignalGroup::new(group, s))
        .collect::<Result<Vec<_>, _>>()?;
    let mut signal_order: Vec<usize> = (0..signal_fields.len()).collect();
    // serde_json's maps are sorted by key (the last group of a name wins).
    signal_order.sort_by(|&a, &b| signal_fields[a].name.cmp(&signal_fields[b].name));
    signal_order.dedup_by(|a, b| {
        let same = signal_fields[*a].name == signal_fields[*b].name;
        if same {
            *b = (*a).max(*b);
        }
        same
    });
    let meshes = meshes_message(outline)?;
    // Each muscle's activation column, found once.
    let activation_columns: Vec<Option<usize>> = outline
        .muscles
        .iter()
        .map(|m| extras.activations.as_ref().and_then(|s| s.index(m)))
        .collect();

    let mut buf: Vec<u8> = Vec::new();
    let mut g = FrameGeometry::default();
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let mut count = |topic: &str| *counts.entry(topic.to_string()).or_insert(0) += 1;
    for i in 0..poser.len() {
        poser.frame(i, &mut g);
        let ns = nanos(g.time)?;
        let stamp = Time::from_nanos(ns);
        if let (0, Some(c), Some(m)) = (i, ch.meshes, &meshes) {
            buf.clear();
            m.write(&mut buf, |_, out| json::time(out, stamp));
            put(&mut w, c, ns, &buf)?;
            count("/meshes");
        }
        buf.clear();
        buf.extend_from_slice(b"{\"transforms\":[");
        for (k, (t, p)) in tf_parts.iter().zip(&g.poses).enumerate() {
            if k > 0 {
                buf.push(b',');
            }
            let v = [
                p.translation[0],
                p.translation[1],
                p.translation[2],
                p.rotation[0],
                p.rotation[1],
                p.rotation[2],
                p.rotation[3],
            ];
            t.write(&mut buf, |k, out| match k {
                0 => json::time(out, stamp),
                k => json::number(out, v[k - 1]),
            });
        }
        buf.extend_from_slice(b"]}");
        put(&mut w, ch.tf, ns, &buf)?;
        count("/tf");
        buf.clear();
        bodies.write(&mut buf, |_, out| json::time(out, stamp));
        put(&mut w, ch.bodies, ns, &buf)?;
        count("/bodies");
        if let Some(c) = ch.muscles {
            let act = extras.activations.as_ref();
            let at = act.and_then(|a| a.locate(g.time));
            buf.clear();
            buf.extend_from_slice(b"{\"deletions\":[],\"entities\":[");
            for (k, ((column, points), t)) in activation_columns
                .iter()
                .zip(&g.muscles)
                .zip(&muscle_parts)
                .enumerate()
            {
                let a = match (act, at, column) {
                    (Some(s), Some(at), &Some(j)) => Some(s.value(at, j)),
                    _ => None,
                };
                let colour = a.map_or(Color::rgb(0.75, 0.25, 0.25), activation_colour);
                if k > 0 {
                    buf.push(b',');
                }
                t.write(&mut buf, |hole, out| match hole {
                    0 => json::time(out, stamp),
                    1 => {
                        if let Some(a) = a {
                            out.extend_from_slice(b"{\"key\":\"activation\",\"value\":\"");
                            // Writing into a Vec cannot fail.
                            let _ = write!(out, "{a:.3}");
                            out.extend_from_slice(b"\"}");
                        }
                    }
                    2 => {
                        for (j, &p) in points.iter().enumerate() {
                            if j > 0 {
                                out.push(b',');
                            }
                            json::vector3(out, round_point(p));
                        }
                    }
                    3 => json::number(out, colour.r),
                    4 => json::number(out, colour.g),
                    _ => json::number(out, colour.b),
                });
            }
            buf.extend_from_slice(b"]}");
            put(&mut w, c, ns, &buf)?;
            count("/muscles");
        }
        if let Some(c) = ch.model_markers {
            buf.clear();
            write_spheres(&mut buf, &model_markers, stamp, g.markers.iter());
            put(&mut w, c, ns, &buf)?;
            count("/markers/model");
        }
        if let Some(c) = ch.loads {
            let mut loads: Vec<Load> = g.loads.clone();
            if let Some(jra) = &extras.joint_loads {
                if let Some(at) = jra.locate(g.time) {
                    for (joint, frame, cols) in &reactions {
                        let v = cols.map(|j| jra.value(at, j));
                        loads.push(Load {
                            name: joint.clone(),
                            frame: frame.clone(),
                            point: [v[3], v[4], v[5]],
                            force: [v[0], v[1], v[2]],
                        });
                    }
                }
            }
            let entities = loads
                .iter()
                .map(|l| {
                    let mut e = Entity::new(stamp, &l.frame, &l.name);
                    e.frame_locked = l.frame != ground;
                    let colour = if l.frame == ground {
                        Color::rgb(0.1, 0.7, 0.2)
                    } else {
                        Color::rgb(0.8, 0.1, 0.6)
                    };
                    e.arrows
                        .extend(arrow(l.point, l.force, ARROW_SCALE, colour));
                    let n = l.force.iter().map(|v| v * v).sum::<f64>().sqrt();
                    e.metadata.push(KeyValue {
                        key: "force (N)".into(),
                        value: format!("{n:.1}"),
                    });
                    e
                })
                .collect();
            put(&mut w, c, ns, &json::to_vec(&SceneUpdate::of(entities))?)?;
            count("/loads");
        }
        if let Some(c) = ch.signals {
            buf.clear();
            buf.push(b'{');
            for (k, &gi) in signal_order.iter().enumerate() {
                if k > 0 {
                    buf.push(b',');
                }
                signal_fields[gi].write(&mut buf, &extras.signals[gi].1, g.time);
            }
            buf.push(b'}');
            put(&mut w, c, ns, &buf)?;
            count("/signals");
        }
    }
    if let (Some(c), Some(m)) = (ch.markers, &extras.markers) {
        let n = m.names.len();
        for (i, &t) in m.time.iter().enumerate() {
            let ns = nanos(t)?;
            buf.clear();
            write_spheres(
                &mut buf,
                &measured_markers,
                Time::from_nanos(ns),
                m.positions[i * n..(i + 1) * n]
                    .iter()
                    .filter(|p| p.iter().all(|v| v.is_finite())),
            );
            put(&mut w, c, ns, &buf)?;
            count("/markers/experimental");
        }
    }
    if let (Some(c), Some(b)) = (ch.carried_box, &extras.carried_box) {
        for (&t, pose) in b.time.iter().zip(&b.poses) {
            let ns = nanos(t)?;
            let mut e = Entity::new(Time::from_nanos(ns), ground, "box");
            e.frame_locked = false;
            e.cubes.extend(pose.map(|p| Cube {
                pose: Pose {
                    position: p.translation.into(),
                    orientation: p.rotation.into(),
                },
                size: b.size.into(),
                color: Color::rgb(0.65, 0.45, 0.25),
            }));
            put(&mut w, c, ns, &json::to_vec(&SceneUpdate::of(vec![e]))?)?;
            count("/box");
        }
    }
    w.finish().map_err(err)?;
    let bytes = w.into_inner().into_inner();
    let summary = Summary {
        messages: counts,
        bytes: bytes.len() as u64,
    };
    Ok((bytes, summary))
}

/// One entity per body drawn by simple shapes (those without meshes):
/// lines between its joint centres, spheres at them and at its mass centre.
fn body_entities(outline: &ModelOutline, stamp: Time) -> Vec<Entity<'_>> {
    outline
        .bodies
        .iter()
        .filter(|b| b.meshes.is_empty())
        .map(|b| {
            let mut e = Entity::new(stamp, &b.name, &b.name);
            e.metadata.push(KeyValue {
                key: "mass (kg)".into(),
                value: format!("{}", b.mass),
            });
            let bone = Color::rgb(0.85, 0.82, 0.74);
            let own = b.joint_centres.first().copied().unwrap_or([0.0; 3]);
            let mut points: Vec<Vector3> = Vec::new();
            for &c in b.joint_centres.iter().skip(1) {
                points.extend([Vector3::from(own), Vector3::from(c)]);
            }
            if b.joint_centres.len() <= 1 {
                let tip = [0, 1, 2].map(|k| own[k] + 2.0 * (b.mass_center[k] - own[k]));
                points.extend([Vector3::from(own), Vector3::from(tip)]);
            }
            e.lines.push(Line {
                kind: LINE_LIST,
                pose: Pose::at([0.0; 3]),
                thickness: 0.02,
                scale_invariant: false,
                points,
                color: bone,
                colors: [],
                indices: [],
            });
            for &c in &b.joint_centres {
                e.spheres.push(Sphere {
                    pose: Pose::at(c),
                    size: [0.03; 3].into(),
                    color: Color::rgb(0.35, 0.35, 0.4),
                });
            }
            let d = 0.05 * b.mass.max(0.0).cbrt().clamp(0.3, 3.0);
            e.spheres.push(Sphere {
                pose: Pose::at(b.mass_center),
                size: [d; 3].into(),
                color: Color { a: 0.6, ..bone },
            });
            e
        })
        .collect()
}

/// The `/meshes` message (hole: the stamp): one entity per body with
/// meshes, locked to the body's frame, one triangle list per mesh file;
/// `None` when no body has one.
fn meshes_message(outline: &ModelOutline) -> Result<Option<Template>, ViewError> {
    let entities: Vec<Entity<'_>> = outline
        .bodies
        .iter()
        .filter(|b| !b.meshes.is_empty())
        .map(|b| {
            let mut e = Entity::new(STAMP_HOLE, &b.name, &b.name);
            for m in &b.meshes {
                e.metadata.push(KeyValue {
                    key: m.name.clone(),
                    value: m.file.clone(),
                });
                let [r, g, b, a] = m.color;
                e.triangles.push(TriangleList {
                    pose: Pose::at([0.0; 3]),
                    points: m.mesh.points.iter().map(|&p| p.into()).collect(),
                    color: Color { r, g, b, a },
                    colors: [],
                    indices: m.mesh.indices.clone(),
                });
            }
            e
        })
        .collect();
    if entities.is_empty() {
        return Ok(None);
    }
    let mut stamp = Vec::new();
    json::time(&mut stamp, STAMP_HOLE);
    Ok(Some(Template::of(&SceneUpdate::of(entities), &[&stamp])?))
}

/// A one-entity SceneUpdate of spheres at `points` (rounded to
/// [`SCENE_RESOLUTION`]) from its entity and sphere templates.
fn write_spheres<'p>(
    out: &mut Vec<u8>,
    (entity, sphere): &(Template, Template),
    stamp: Time,
    points: impl Iterator<Item = &'p [f64; 3]>,
) {
    let mut points = Some(points);
    entity.write(out, |hole, out| {
        if hole == 0 {
            json::time(out, stamp);
            return;
        }
        for (j, &p) in points.take().into_iter().flatten().enumerate() {
            if j > 0 {
                out.push(b',');
            }
            let p = round_point(p);
            sphere.write(out, |k, out| json::number(out, p[k]));
        }
    });
}

/// One `/signals` group: its field names (JSON-escaped, sorted as
/// serde_json's map sorts them) and, per field, the columns that map to it
/// (labels that differ only in characters a field name cannot hold share
/// one field; the last finite column wins, as inserting into a map does).
struct SignalGroup {
    name: String,
    key: Vec<u8>,
    fields: Vec<(Vec<u8>, Vec<usize>)>,
}

impl SignalGroup {
    fn new(name: &str, s: &Series) -> Result<Self, ViewError> {
        let mut by_name: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for (j, l) in s.labels.iter().enumerate() {
            by_name.entry(field_name(l)).or_default().push(j);
        }
        let fields = by_name
            .into_iter()
            .map(|(k, cols)| Ok((json::to_vec(&k)?, cols)))
            .collect::<Result<Vec<_>, ViewError>>()?;
        Ok(Self {
            name: name.to_string(),
            key: json::to_vec(name)?,
            fields,
        })
    }

    /// `"group":{"field":value,...}` at time `t` (`{}` outside the table).
    fn write(&self, out: &mut Vec<u8>, s: &Series, t: f64) {
        out.extend_from_slice(&self.key);
        out.extend_from_slice(b":{");
        if let Some(at) = s.locate(t) {
            let mut first = true;
            for (key, cols) in &self.fields {
                let Some(v) = cols
                    .iter()
                    .rev()
                    .map(|&j| s.value(at, j))
                    .find(|v| v.is_finite())
                else {
                    continue;
                };
                if !first {
                    out.push(b',');
                }
                first = false;
                out.extend_from_slice(key);
                out.push(b':');
                json::number(out, v);
            }
        }
        out.push(b'}');
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reaction_columns_parse_jra_labels() {
        let labels = ["fx", "fy", "fz", "mx", "my", "mz", "px", "py", "pz"]
            .iter()
            .map(|s| format!("L5_S1_on_lumbar5_in_lumbar5_{s}"))
            .chain(["L5_S1_compression".to_string()])
            .collect();
        let s = Series {
            labels,
            ..Series::default()
        };
        let r = reaction_columns(&s);
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].0, "L5_S1");
        assert_eq!(r[0].1, "lumbar5");
        assert_eq!(r[0].2, [0, 1, 2, 6, 7, 8]);
    }

    #[test]
    fn negative_time_is_refused() {
        assert!(nanos(-0.1).is_err());
        assert_eq!(nanos(-0.000116).unwrap(), 0);
        assert_eq!(nanos(1.5).unwrap(), 1_500_000_000);
    }

    #[test]
    fn field_names_are_plot_paths() {
        assert_eq!(field_name("L5_S1.fx (N)"), "L5_S1_fx__N_");
    }
}
