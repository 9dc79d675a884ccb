//! Marker sets: reading a `<MarkerSet>` file into model markers
//! (`GenericModelMaker`'s `marker_set_file`, any version), merging it as
//! `Model::updateMarkerSet` does, and writing the placed markers
//! (`output_marker_file`).

use std::path::Path;

use nalgebra::Vector3;

use msk_formats::xml::{Document, Element, Reading};
use msk_formats::FormatError;
use msk_model::model::{Marker, Model};

use crate::error::ScaleError;

/// Read the markers of a `<MarkerSet>` file, resolving their bodies in
/// `model`. Accepts the 4.x `socket_parent_frame` (`/bodyset/name`,
/// `/ground`) and the old `<body>name</body>`.
pub fn read_marker_set(path: &Path, model: &Model) -> Result<Vec<Marker>, ScaleError> {
    let doc = Document::read(path).map_err(FormatError::from)?;
    let r = Reading { path };
    let set = doc
        .root
        .find("MarkerSet")
        .ok_or_else(|| ScaleError::input(path.display().to_string(), "expected a <MarkerSet>"))?;
    let mut out = Vec::new();
    let Some(objects) = set.child("objects") else {
        return Ok(out);
    };
    for mk in objects.children_named("Marker") {
        let name = mk.name().to_string();
        let frame = mk
            .child_text("socket_parent_frame")
            .or_else(|| mk.child_text("body"))
            .map(str::trim)
            .ok_or_else(|| {
                xml_error(
                    &r,
                    mk,
                    format!("marker {name:?}: expected <socket_parent_frame> or <body>"),
                )
            })?;
        let body_name = frame.rsplit('/').next().unwrap_or(frame);
        let body = model.body_index(body_name).ok_or_else(|| {
            xml_error(
                &r,
                mk,
                format!(
                    "marker {name:?}: frame {frame:?} is not a body of model {:?}",
                    model.name
                ),
            )
        })?;
        let location = match mk.child("location") {
            Some(l) => Vector3::from(r.f64_n::<3>(l).map_err(FormatError::from)?),
            None => Vector3::zeros(),
        };
        out.push(Marker {
            name,
            body,
            location,
            fixed: r
                .child_bool_or(mk, "fixed", false)
                .map_err(FormatError::from)?,
        });
    }
    Ok(out)
}

fn xml_error(r: &Reading<'_>, e: &Element, message: String) -> ScaleError {
    ScaleError::Format(FormatError::from(r.error(e, message)))
}

/// `Model::updateMarkerSet`: each new marker replaces the model's marker
/// of the same name (removed, the new one appended) or is appended.
pub fn update_marker_set(model: &mut Model, markers: Vec<Marker>) {
    for m in markers {
        model.markers.retain(|old| old.name != m.name);
        model.markers.push(m);
    }
}

/// `Model::deleteUnusedMarkers`: drop the markers not named in `names`;
/// returns how many were dropped.
pub fn delete_unused_markers(model: &mut Model, names: &[String]) -> usize {
    let before = model.markers.len();
    model.markers.retain(|m| names.contains(&m.name));
    before - model.markers.len()
}

/// The `<MarkerSet>` document of the model's markers (`Model::writeMarkerFile`).
pub fn marker_set_xml(model: &Model) -> String {
    let mut objects = Element::new("objects");
    for m in &model.markers {
        let frame = if m.body == 0 {
            "/ground".to_string()
        } else {
            format!("/bodyset/{}", model.bodies[m.body].name)
        };
        objects.children.push(
            Element::new("Marker")
                .with_attr("name", m.name.clone())
                .with_child(Element::new("socket_parent_frame").with_text(frame))
                .with_child(Element::new("location").with_text(format!(
                    "{} {} {}",
                    m.location.x, m.location.y, m.location.z
                )))
                .with_child(Element::new("fixed").with_text(if m.fixed {
                    "true"
                } else {
                    "false"
                })),
        );
    }
    Element::new("OpenSimDocument")
        .with_attr("Version", "40000")
        .with_child(
            Element::new("MarkerSet")
                .with_attr("name", "markerset")
                .with_child(objects)
                .with_child(Element::new("groups")),
        )
        .to_document_string()
}
