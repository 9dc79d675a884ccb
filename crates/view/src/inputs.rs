//! Reading the files the stages write into this crate's own types
//! ([`crate::types`]). With [`crate::pose`], the only modules that use
//! msk-model: tables (`.sto`/`.mot`), markers (`.trc`, in metres) and the
//! model's outline with the bodies' mesh files ([`attach_meshes`]).

use std::path::{Path, PathBuf};

use msk_formats::xml::Element;
use msk_formats::{read_storage, read_trc};
use msk_model::model::ForceKind;
use nalgebra::{Matrix3, Vector3};

use crate::mesh::read_mesh;
use crate::types::{BodyMesh, BodyOutline, Markers, ModelOutline, Series};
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
            meshes: Vec::new(),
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

/// Where OpenSim looks for a relative `mesh_file` (ModelVisualizer's
/// search): the model's folder, then its `Geometry/` subfolder.
fn find_mesh(file: &str, model_dir: &Path) -> Option<PathBuf> {
    let p = Path::new(file);
    if p.is_absolute() {
        return p.is_file().then(|| p.to_path_buf());
    }
    [model_dir.join(p), model_dir.join("Geometry").join(p)]
        .into_iter()
        .find(|c| c.is_file())
}

/// A `<Mesh>` and the transform of the frame it is attached to, in its body.
struct MeshElement<'a> {
    mesh: &'a Element,
    rotation: Matrix3<f64>,
    translation: Vector3<f64>,
}

fn numbers<const N: usize>(e: &Element, tag: &str, default: [f64; N]) -> [f64; N] {
    e.child_text(tag)
        .and_then(msk_formats::xml::parse_f64_list)
        .and_then(|v| <[f64; N]>::try_from(v).ok())
        .unwrap_or(default)
}

/// The `<Mesh>` components of a body: in its `<attached_geometry>` (the
/// body frame) and in the `<attached_geometry>` of the
/// PhysicalOffsetFrames among its `<components>` whose parent is the body.
fn body_mesh_elements<'a>(
    visual: &'a [Element],
    warnings: &mut Vec<String>,
    body: &str,
) -> Vec<MeshElement<'a>> {
    let mut out = Vec::new();
    let meshes = |e: &'a Element| {
        e.children_named("attached_geometry")
            .flat_map(|g| g.children_named("Mesh"))
    };
    for e in visual {
        if e.tag == "attached_geometry" {
            out.extend(e.children_named("Mesh").map(|mesh| MeshElement {
                mesh,
                rotation: Matrix3::identity(),
                translation: Vector3::zeros(),
            }));
        }
        if e.tag == "components" {
            for f in e.children_named("PhysicalOffsetFrame") {
                let parent = f.child_text("socket_parent").unwrap_or("..").trim();
                let found: Vec<&Element> = meshes(f).collect();
                if found.is_empty() {
                    continue;
                }
                if parent != ".." {
                    warnings.push(format!(
                        "{body}: the meshes of frame {} (parent {parent}) are not drawn: only frames fixed on the body itself are",
                        f.name()
                    ));
                    continue;
                }
                let rotation = msk_model::rotation::rotation_xyz(&Vector3::from(numbers(
                    f,
                    "orientation",
                    [0.0; 3],
                )));
                let translation = Vector3::from(numbers(f, "translation", [0.0; 3]));
                out.extend(found.into_iter().map(|mesh| MeshElement {
                    mesh,
                    rotation,
                    translation,
                }));
            }
        }
    }
    out
}

/// Read the mesh files of every body of `outline` found next to the model
/// at `model_path` (see [`find_mesh`]), into the bodies' frames. A mesh
/// that is missing or cannot be read is not drawn and gives a warning
/// naming its file (OpenSim warns "Couldn't find file" and draws nothing);
/// a body none of whose meshes is drawn keeps its simple shapes. Hidden
/// meshes (`<visible>false`) and empty `<mesh_file>`s are skipped.
pub fn attach_meshes(
    outline: &mut ModelOutline,
    model: &msk_model::Model,
    model_path: &Path,
) -> Vec<String> {
    let dir = model_path
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    let mut warnings = Vec::new();
    for (out, body) in outline.bodies.iter_mut().zip(model.bodies.iter().skip(1)) {
        for m in body_mesh_elements(&body.visual, &mut warnings, &body.name) {
            let e = m.mesh;
            let Some(file) = e
                .child_text("mesh_file")
                .map(str::trim)
                .filter(|f| !f.is_empty())
            else {
                continue;
            };
            let appearance = e.child("Appearance");
            let visible = appearance
                .and_then(|a| a.child_text("visible"))
                .is_none_or(|v| v.trim() != "false");
            if !visible {
                continue;
            }
            let Some(path) = find_mesh(file, &dir) else {
                warnings.push(format!(
                    "{}: mesh file {file} not found in {} or its Geometry folder; not drawn",
                    body.name,
                    dir.display()
                ));
                continue;
            };
            let mut mesh = match read_mesh(&path) {
                Ok(mesh) => mesh,
                Err(err) => {
                    warnings.push(format!("{}: {err}; not drawn", body.name));
                    continue;
                }
            };
            let scale = numbers(e, "scale_factors", [1.0; 3]);
            for p in &mut mesh.points {
                let v = m.rotation
                    * Vector3::new(p[0] * scale[0], p[1] * scale[1], p[2] * scale[2])
                    + m.translation;
                *p = [v.x, v.y, v.z];
            }
            let [r, g, b] = appearance.map_or([1.0; 3], |a| numbers(a, "color", [1.0; 3]));
            let opacity = appearance.map_or(1.0, |a| numbers(a, "opacity", [1.0])[0]);
            out.meshes.push(BodyMesh {
                name: e.name().to_string(),
                file: path.display().to_string(),
                color: [r, g, b, opacity],
                mesh,
            });
        }
    }
    warnings
}
