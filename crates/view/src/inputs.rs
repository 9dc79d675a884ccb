//! Reading the files the stages write into this crate's own types
//! ([`crate::types`]). With [`crate::pose`], the only modules that use
//! msk-model: tables (`.sto`/`.mot`), markers (`.trc`, in metres) and the
//! model's outline, plus the atomic write every output goes through.

use std::path::Path;

use msk_formats::{read_storage, read_trc};
use msk_model::model::ForceKind;

use crate::types::{BodyOutline, Markers, ModelOutline, Series};
use crate::ViewError;

/// Read a `.sto`/`.mot` file.
pub fn read_series(path: &Path) -> Result<Series, ViewError> {
    let table = read_storage(path).map_err(|e| ViewError::Input(e.to_string()))?;
    Ok(Series {
        source: path.display().to_string(),
        labels: table.labels,
        time: table.time,
        data: table.data,
        in_degrees: table.in_degrees,
    })
}

/// Read a `.trc` file, positions in metres.
pub fn read_markers(path: &Path) -> Result<Markers, ViewError> {
    let table = read_trc(path)
        .map_err(|e| ViewError::Input(e.to_string()))?
        .to_meters();
    Ok(Markers {
        names: table.marker_names,
        time: table.time,
        positions: table.positions,
    })
}

/// Read a model and its outline (with the reader's warnings).
pub fn read_model(path: &Path) -> Result<(msk_model::Model, Vec<String>), ViewError> {
    let loaded = msk_model::osim::read(path).map_err(|e| ViewError::Input(e.to_string()))?;
    Ok((loaded.model, loaded.warnings))
}

/// The outline of a model: bodies with their joint attachment points,
/// coordinate, muscle and marker names.
pub fn outline(model: &msk_model::Model) -> ModelOutline {
    let v = |p: &nalgebra::Vector3<f64>| [p.x, p.y, p.z];
    let mut bodies: Vec<BodyOutline> = model
        .bodies
        .iter()
        .skip(1)
        .map(|b| BodyOutline {
            name: b.name.clone(),
            mass: b.mass,
            mass_center: v(&b.mass_center),
            joint_centres: Vec::new(),
        })
        .collect();
    // Own joint first, then the children's, in joint order.
    for j in &model.joints {
        if let Some(b) = j.child_frame.body.checked_sub(1) {
            bodies[b]
                .joint_centres
                .insert(0, v(&j.child_frame.translation));
        }
    }
    for j in &model.joints {
        if let Some(b) = j.parent_frame.body.checked_sub(1) {
            bodies[b].joint_centres.push(v(&j.parent_frame.translation));
        }
    }
    ModelOutline {
        name: model.name.clone(),
        mass: model.total_mass(),
        gravity: model.gravity.norm(),
        bodies,
        coordinates: model.coordinates.iter().map(|c| c.name.clone()).collect(),
        muscles: model
            .forces
            .iter()
            .filter(|f| matches!(f.kind, ForceKind::Muscle(_)))
            .map(|f| f.name.clone())
            .collect(),
        markers: model.markers.iter().map(|m| m.name.clone()).collect(),
    }
}
