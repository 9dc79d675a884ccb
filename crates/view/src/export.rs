//! The MCAP file Foxglove opens with no configuration.
//!
//! Channels (JSON messages, `jsonschema` schemas; message time = trial time):
//!
//! | topic | schema | one message per |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | frame: every body's pose in `ground` |
//! | `/bodies` | `foxglove.SceneUpdate` | frame: one entity per body, lines between its joint centres, spheres at them and at its mass centre, locked to the body's frame |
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
//! shows). Bytes are deterministic: the writer's library string
//! is fixed, zstd runs single-threaded, JSON fields come in struct order.

use std::collections::BTreeMap;
use std::io::Cursor;

use mcap::records::MessageHeader;
use mcap::{WriteOptions, Writer};
use serde::Serialize;
use serde_json::{Map, Value};

use crate::foxglove::{
    arrow, Color, Cube, Entity, FrameTransform, FrameTransforms, KeyValue, Line, Pose, SceneUpdate,
    Sphere, Time, Vector3, FRAME_TRANSFORMS, LINE_LIST, LINE_STRIP, SCENE_UPDATE,
};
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
                   message: &dyn ErasedJson|
     -> Result<(), ViewError> {
        let data = message.to_json()?;
        sequence += 1;
        w.write_to_known_channel(
            &MessageHeader {
                channel_id,
                sequence,
                log_time,
                publish_time: log_time,
            },
            &data,
        )
        .map_err(err)
    };

    let ground = "ground";
    let mut g = FrameGeometry::default();
    let body_entities = |stamp: Time| -> Vec<Entity<'_>> {
        outline
            .bodies
            .iter()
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
    };
    let bodies = StampedTemplate::new(&SceneUpdate::of(body_entities(STAMP_SENTINEL)))?;
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let mut count = |topic: &str| *counts.entry(topic.to_string()).or_insert(0) += 1;
    for i in 0..poser.len() {
        poser.frame(i, &mut g);
        let ns = nanos(g.time)?;
        let stamp = Time::from_nanos(ns);
        let tf = FrameTransforms {
            transforms: outline
                .bodies
                .iter()
                .zip(&g.poses)
                .map(|(b, p)| FrameTransform {
                    timestamp: stamp,
                    parent_frame_id: ground,
                    child_frame_id: &b.name,
                    translation: p.translation.into(),
                    rotation: p.rotation.into(),
                })
                .collect(),
        };
        put(&mut w, ch.tf, ns, &tf)?;
        count("/tf");
        put(&mut w, ch.bodies, ns, &bodies.at(stamp))?;
        count("/bodies");
        if let Some(c) = ch.muscles {
            let act = extras.activations.as_ref();
            let at = act.and_then(|a| a.locate(g.time));
            let entities = outline
                .muscles
                .iter()
                .zip(&g.muscles)
                .map(|(name, points)| {
                    let a = match (act, at) {
                        (Some(s), Some(at)) => s.index(name).map(|j| s.value(at, j)),
                        _ => None,
                    };
                    let mut e = Entity::new(stamp, ground, name);
                    e.frame_locked = false;
                    if let Some(a) = a {
                        e.metadata.push(KeyValue {
                            key: "activation".into(),
                            value: format!("{a:.3}"),
                        });
                    }
                    e.lines.push(Line {
                        kind: LINE_STRIP,
                        pose: Pose::at([0.0; 3]),
                        thickness: 0.006,
                        scale_invariant: false,
                        points: points.iter().map(|&p| round_point(p).into()).collect(),
                        color: a.map_or(Color::rgb(0.75, 0.25, 0.25), activation_colour),
                        colors: [],
                        indices: [],
                    });
                    e
                })
                .collect();
            put(&mut w, c, ns, &SceneUpdate::of(entities))?;
            count("/muscles");
        }
        if let Some(c) = ch.model_markers {
            let mut e = Entity::new(stamp, ground, "model markers");
            e.frame_locked = false;
            e.spheres = g
                .markers
                .iter()
                .map(|&p| Sphere {
                    pose: Pose::at(round_point(p)),
                    size: [0.02; 3].into(),
                    color: Color::rgb(1.0, 0.55, 0.0),
                })
                .collect();
            put(&mut w, c, ns, &SceneUpdate::of(vec![e]))?;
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
            put(&mut w, c, ns, &SceneUpdate::of(entities))?;
            count("/loads");
        }
        if let Some(c) = ch.signals {
            let mut msg = Map::new();
            for (group, s) in &extras.signals {
                let mut fields = Map::new();
                if let Some(at) = s.locate(g.time) {
                    for (j, l) in s.labels.iter().enumerate() {
                        let v = s.value(at, j);
                        if let Some(n) = serde_json::Number::from_f64(v) {
                            fields.insert(field_name(l), Value::Number(n));
                        }
                    }
                }
                msg.insert(group.clone(), Value::Object(fields));
            }
            put(&mut w, c, ns, &Value::Object(msg))?;
            count("/signals");
        }
    }
    if let (Some(c), Some(m)) = (ch.markers, &extras.markers) {
        let n = m.names.len();
        for (i, &t) in m.time.iter().enumerate() {
            let ns = nanos(t)?;
            let mut e = Entity::new(Time::from_nanos(ns), ground, "experimental markers");
            e.frame_locked = false;
            e.spheres = m.positions[i * n..(i + 1) * n]
                .iter()
                .filter(|p| p.iter().all(|v| v.is_finite()))
                .map(|&p| Sphere {
                    pose: Pose::at(round_point(p)),
                    size: [0.015; 3].into(),
                    color: Color::rgb(0.1, 0.5, 1.0),
                })
                .collect();
            put(&mut w, c, ns, &SceneUpdate::of(vec![e]))?;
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
            put(&mut w, c, ns, &SceneUpdate::of(vec![e]))?;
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

/// A timestamp no trial reaches, marking where a template's stamps go.
const STAMP_SENTINEL: Time = Time {
    sec: u32::MAX,
    nsec: 999_999_999,
};

/// A message that differs from frame to frame only in its timestamps (the
/// bodies, fixed in their own frames): serialized once, with the stamps
/// spliced in per frame, which gives the same bytes as serializing it anew.
struct StampedTemplate {
    pieces: Vec<Vec<u8>>,
}

impl StampedTemplate {
    fn new(message: &dyn ErasedJson) -> Result<Self, ViewError> {
        let json = message.to_json()?;
        let marker = serde_json::to_vec(&STAMP_SENTINEL)
            .map_err(|e| ViewError::Compute(format!("encoding JSON: {e}")))?;
        let mut pieces = Vec::new();
        let mut rest = &json[..];
        while let Some(at) = rest.windows(marker.len()).position(|w| w == marker) {
            pieces.push(rest[..at].to_vec());
            rest = &rest[at + marker.len()..];
        }
        pieces.push(rest.to_vec());
        Ok(Self { pieces })
    }

    fn at(&self, stamp: Time) -> StampedMessage<'_> {
        StampedMessage {
            template: self,
            stamp,
        }
    }
}

/// A [`StampedTemplate`] at one time.
struct StampedMessage<'a> {
    template: &'a StampedTemplate,
    stamp: Time,
}

impl ErasedJson for StampedMessage<'_> {
    fn to_json(&self) -> Result<Vec<u8>, ViewError> {
        let stamp = serde_json::to_vec(&self.stamp)
            .map_err(|e| ViewError::Compute(format!("encoding JSON: {e}")))?;
        let pieces = &self.template.pieces;
        let mut out =
            Vec::with_capacity(pieces.iter().map(Vec::len).sum::<usize>() + 32 * pieces.len());
        for (k, piece) in pieces.iter().enumerate() {
            if k > 0 {
                out.extend_from_slice(&stamp);
            }
            out.extend_from_slice(piece);
        }
        Ok(out)
    }
}

/// Serialize any message to JSON bytes (object-safe).
trait ErasedJson {
    fn to_json(&self) -> Result<Vec<u8>, ViewError>;
}

impl<T: Serialize> ErasedJson for T {
    fn to_json(&self) -> Result<Vec<u8>, ViewError> {
        serde_json::to_vec(self).map_err(|e| ViewError::Compute(format!("encoding JSON: {e}")))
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
