//! Frame resolution: every socket that names a frame (a body, ground or a
//! PhysicalOffsetFrame anywhere in the model) becomes a body plus a fixed
//! transform.

use std::collections::HashMap;

use nalgebra::Vector3;

use crate::model::{BodyFrame, BodyIndex};
use crate::rotation::{rotation_xyz, xyz_angles};
use msk_formats::xml::{Element, Reading, XmlError};

/// An offset frame as read: its parent socket and its transform.
struct Offset {
    name: String,
    /// Path of the component that owns the parent socket (for relative paths).
    owner: String,
    parent: String,
    translation: Vector3<f64>,
    orientation: Vector3<f64>,
    element: usize,
}

#[derive(Clone, Copy)]
enum Target {
    Body(BodyIndex),
    Offset(usize),
    Ambiguous,
}

/// All frames of a model, by absolute path and by (unique) name.
pub struct FrameTable<'e> {
    by_path: HashMap<String, Target>,
    by_name: HashMap<String, Target>,
    offsets: Vec<Offset>,
    elements: Vec<&'e Element>,
    body_names: Vec<String>,
}

impl<'e> FrameTable<'e> {
    /// A table of the bodies (index 0 is ground).
    pub fn new(body_names: &[String]) -> Self {
        let mut table = Self {
            by_path: HashMap::new(),
            by_name: HashMap::new(),
            offsets: Vec::new(),
            elements: Vec::new(),
            body_names: body_names.to_vec(),
        };
        for (i, name) in body_names.iter().enumerate() {
            let path = if i == 0 {
                format!("/{name}")
            } else {
                format!("/bodyset/{name}")
            };
            table.by_path.insert(path, Target::Body(i));
            if i == 0 && name != "ground" {
                table.by_path.insert("/ground".into(), Target::Body(0));
            }
            // Bodies win over offset frames of the same name.
            table.by_name.insert(name.clone(), Target::Body(i));
        }
        table
    }

    /// Register the PhysicalOffsetFrames listed in `list` (a `<frames>` or
    /// `<components>` element) whose owner has path `owner`.
    pub fn add_offsets(
        &mut self,
        r: &Reading<'_>,
        list: &'e Element,
        owner: &str,
    ) -> Result<(), XmlError> {
        for frame in list.children_named("PhysicalOffsetFrame") {
            let name = frame.name().to_string();
            let parent = frame
                .child_text("socket_parent")
                .or_else(|| frame.child_text("socket_parent_frame"))
                .ok_or_else(|| r.error(frame, "missing <socket_parent>"))?
                .to_string();
            let translation = vec3_or_zero(r, frame, "translation")?;
            let orientation = vec3_or_zero(r, frame, "orientation")?;
            let index = self.offsets.len();
            let path = format!("{}/{}", owner.trim_end_matches('/'), name);
            self.by_path.insert(path.clone(), Target::Offset(index));
            self.by_name
                .entry(name.clone())
                .and_modify(|t| {
                    if matches!(t, Target::Offset(_)) {
                        *t = Target::Ambiguous;
                    }
                })
                .or_insert(Target::Offset(index));
            self.elements.push(frame);
            self.offsets.push(Offset {
                name,
                owner: path,
                parent,
                translation,
                orientation,
                element: index,
            });
        }
        Ok(())
    }

    /// The frame a socket names, seen from component `owner` (an absolute
    /// path such as `/jointset/knee_r`).
    pub fn resolve(
        &self,
        r: &Reading<'_>,
        socket: &Element,
        owner: &str,
    ) -> Result<BodyFrame, XmlError> {
        self.resolve_text(r, socket, socket.text.trim(), owner, 0)
    }

    /// The body a socket (or old `<body>` element) names, and the frame transform.
    fn resolve_text(
        &self,
        r: &Reading<'_>,
        at: &Element,
        text: &str,
        owner: &str,
        depth: usize,
    ) -> Result<BodyFrame, XmlError> {
        if depth > 32 {
            return Err(r.error(at, format!("frame '{text}' is its own ancestor")));
        }
        let target = self
            .lookup(text, owner)
            .ok_or_else(|| r.error(at, format!("frame '{text}' does not exist in the model")))?;
        match target {
            Target::Body(b) => Ok(BodyFrame {
                name: self.body_names[b].clone(),
                body: b,
                translation: Vector3::zeros(),
                orientation: Vector3::zeros(),
            }),
            Target::Ambiguous => Err(r.error(
                at,
                format!("frame name '{text}' is ambiguous; give its full path"),
            )),
            Target::Offset(i) => {
                let o = &self.offsets[i];
                let element = self.elements[o.element];
                let owner_of_socket = parent_path(&o.owner);
                let parent =
                    self.resolve_text(r, element, &o.parent, owner_of_socket, depth + 1)?;
                Ok(compose(&parent, &o.name, &o.translation, &o.orientation))
            }
        }
    }

    fn lookup(&self, text: &str, owner: &str) -> Option<Target> {
        let text = text.trim();
        if text.is_empty() {
            return None;
        }
        let absolute = if text.starts_with('/') {
            normalize(text)
        } else {
            normalize(&format!("{owner}/{text}"))
        };
        if let Some(t) = absolute.as_ref().and_then(|p| self.by_path.get(p)) {
            return Some(*t);
        }
        if !text.starts_with('/') {
            // Relative names are also tried from each enclosing component.
            let mut base = owner;
            while !base.is_empty() {
                base = parent_path(base);
                if let Some(t) = normalize(&format!("{base}/{text}"))
                    .as_ref()
                    .and_then(|p| self.by_path.get(p))
                {
                    return Some(*t);
                }
            }
        }
        let last = text.rsplit('/').next().unwrap_or(text);
        self.by_name.get(last).copied()
    }
}

/// A frame given relative to another: `X_B = X_parent * X(translation, orientation)`.
pub fn compose(
    parent: &BodyFrame,
    name: &str,
    translation: &Vector3<f64>,
    orientation: &Vector3<f64>,
) -> BodyFrame {
    let identity = parent.translation == Vector3::zeros() && parent.orientation == Vector3::zeros();
    if identity {
        return BodyFrame {
            name: name.to_string(),
            body: parent.body,
            translation: *translation,
            orientation: *orientation,
        };
    }
    let rp = rotation_xyz(&parent.orientation);
    BodyFrame {
        name: name.to_string(),
        body: parent.body,
        translation: parent.translation + rp * translation,
        orientation: xyz_angles(&(rp * rotation_xyz(orientation))),
    }
}

fn parent_path(path: &str) -> &str {
    match path.rfind('/') {
        Some(i) => &path[..i],
        None => "",
    }
}

/// Resolve `.` and `..` in an absolute path.
fn normalize(path: &str) -> Option<String> {
    let mut parts: Vec<&str> = Vec::new();
    for part in path.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop()?;
            }
            p => parts.push(p),
        }
    }
    Some(format!("/{}", parts.join("/")))
}

/// An optional Vec3 child, zero when absent.
pub fn vec3_or_zero(
    r: &Reading<'_>,
    parent: &Element,
    tag: &str,
) -> Result<Vector3<f64>, XmlError> {
    match parent.child(tag) {
        Some(e) => Ok(Vector3::from(r.f64_n::<3>(e)?)),
        None => Ok(Vector3::zeros()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_round_trip() {
        let a = Vector3::new(0.3, -0.7, 1.1);
        let back = xyz_angles(&rotation_xyz(&a));
        assert!((a - back).norm() < 1e-14);
        // Rx * Ry * Rz: a vector on z is first rotated about z (no effect).
        let r = rotation_xyz(&Vector3::new(0.0, 0.0, 0.5));
        assert!((r * Vector3::z() - Vector3::z()).norm() < 1e-15);
    }

    #[test]
    fn paths_normalize() {
        assert_eq!(
            normalize("/jointset/knee/../hip/f").as_deref(),
            Some("/jointset/hip/f")
        );
        assert_eq!(normalize("/../x"), None);
    }
}
