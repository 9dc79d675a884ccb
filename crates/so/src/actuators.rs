//! The actuators static optimization distributes load over, as OpenSim's
//! StaticOptimizationTarget defines them, and loading a model together with
//! actuator-set files (`force_set_files`, `replace_force_set`).
//!
//! `msk_model::osim` reads whole models only, so an actuator-set file (an
//! `OpenSimDocument` holding a `ForceSet`) is merged here at the XML level:
//! its objects are appended to (or replace) the model's ForceSet and the
//! combined document is read by `msk_model::osim::parse`, so every force
//! class and version upgrade the model reader knows applies to them too.
//! References to coordinates and bodies are checked against the model first,
//! so an error names the actuator file and line.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use msk_model::model::{CoordIndex, ForceKind, Model};
use msk_model::muscle::MuscleModel;
use msk_model::osim::Loaded;
use msk_model::xml::{Document, Element};

use crate::error::SoError;

/// What an actuator is, as far as its generalized forces go.
#[derive(Debug, Clone)]
pub enum ActuatorKind {
    /// A muscle: force along its path; its moment arms come from the path.
    Muscle(Box<MuscleModel>),
    /// `CoordinateActuator`: a generalized force on one coordinate.
    Coordinate(CoordIndex),
    /// `PointActuator`, `TorqueActuator`, `PointToPointActuator`: a force or
    /// torque on bodies, mapped to generalized forces by Jacobians.
    Body,
}

/// One static-optimization variable's actuator.
#[derive(Debug, Clone)]
pub struct Actuator {
    /// Name (the column name in the output files).
    pub name: String,
    /// Index in `model.forces`.
    pub force: usize,
    /// Control bounds `[min_control, max_control]`.
    pub bounds: [f64; 2],
    /// Max isometric force of a muscle, optimal force otherwise.
    pub nominal_force: f64,
    /// Kind.
    pub kind: ActuatorKind,
}

impl Actuator {
    /// The force at unit activation, `F_opt`: `F0 * f_L * f_V * cos(alpha)`
    /// under a rigid tendon for a muscle with physiology, the nominal force
    /// otherwise.
    pub fn optimal_force(
        &self,
        musculotendon_length: f64,
        lengthening_speed: f64,
        physiology: bool,
    ) -> Result<f64, SoError> {
        match &self.kind {
            ActuatorKind::Muscle(m) if physiology => {
                let state = m.rigid_tendon_fiber(musculotendon_length, lengthening_speed);
                Ok(self.nominal_force * m.so_force_multiplier(&state)?)
            }
            _ => Ok(self.nominal_force),
        }
    }
}

/// The model's actuators in force-set order, skipping forces that do not
/// apply force (as OpenSim removes them, issue #2438).
pub fn actuators(model: &Model) -> Result<Vec<Actuator>, SoError> {
    let mut out = Vec::new();
    for (k, f) in model.forces.iter().enumerate() {
        if !f.applies_force {
            continue;
        }
        let (bounds, nominal, kind) = match &f.kind {
            ForceKind::Muscle(m) => (
                m.control,
                m.max_isometric_force,
                ActuatorKind::Muscle(Box::new(MuscleModel::from_force(f)?)),
            ),
            ForceKind::CoordinateActuator {
                coordinate,
                optimal_force,
                control,
            } => (
                *control,
                *optimal_force,
                ActuatorKind::Coordinate(*coordinate),
            ),
            ForceKind::PointActuator {
                optimal_force,
                control,
                ..
            }
            | ForceKind::TorqueActuator {
                optimal_force,
                control,
                ..
            }
            | ForceKind::PointToPointActuator {
                optimal_force,
                control,
                ..
            } => (*control, *optimal_force, ActuatorKind::Body),
            _ => continue,
        };
        out.push(Actuator {
            name: f.name.clone(),
            force: k,
            bounds,
            nominal_force: nominal,
            kind,
        });
    }
    Ok(out)
}

/// Read a model and merge actuator-set files into its ForceSet: appended
/// in file order (skipping names already present, as OpenSim's
/// `ForceSet::append` does), or replacing the model's forces when `replace`
/// is true (AnalyzeTool's `replace_force_set`).
pub fn load_model(
    model_path: &Path,
    actuator_files: &[PathBuf],
    replace: bool,
) -> Result<Loaded, SoError> {
    if actuator_files.is_empty() {
        return Ok(msk_model::osim::read(model_path)?);
    }
    let mut doc = Document::read(model_path)?;
    let names = model_names(&doc.root);
    let mut present: HashSet<String> = if replace {
        HashSet::new()
    } else {
        model_force_names(&doc.root)
    };
    let mut added = Vec::new();
    for file in actuator_files {
        let set = Document::read(file)?;
        let objects = force_set_objects(&set.root).ok_or_else(|| SoError::Input {
            path: file.clone(),
            message: format!(
                "line {}: <{}>: expected an OpenSimDocument holding a ForceSet with <objects>",
                set.root.line, set.root.tag
            ),
        })?;
        for obj in &objects.children {
            check_references(file, obj, &names)?;
            // ForceSet::append(set, allowDuplicateNames = false): a force
            // whose name is already in the set is not appended.
            let name = obj.attr("name").unwrap_or("").to_string();
            if present.insert(name) {
                added.push(obj.clone());
            }
        }
    }
    let model_el = doc
        .root
        .children
        .iter_mut()
        .find(|c| c.tag == "Model")
        .ok_or_else(|| SoError::Input {
            path: model_path.to_path_buf(),
            message: "no <Model> element under the document root".into(),
        })?;
    let fs = child_or_insert(model_el, "ForceSet");
    let objs = child_or_insert(fs, "objects");
    if replace {
        objs.children.clear();
    }
    objs.children.extend(added);
    let text = doc.root.to_document_string();
    Ok(msk_model::osim::parse(&text, model_path)?)
}

fn model_force_names(root: &Element) -> HashSet<String> {
    root.child("Model")
        .and_then(|m| m.child("ForceSet"))
        .and_then(|f| f.child("objects"))
        .map(|o| {
            o.children
                .iter()
                .filter_map(|c| c.attr("name").map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

fn child_or_insert<'e>(parent: &'e mut Element, tag: &str) -> &'e mut Element {
    let pos = match parent.children.iter().position(|c| c.tag == tag) {
        Some(p) => p,
        None => {
            parent.children.push(Element::new(tag));
            parent.children.len() - 1
        }
    };
    &mut parent.children[pos]
}

fn force_set_objects(root: &Element) -> Option<&Element> {
    let set = if root.tag == "ForceSet" {
        root
    } else {
        root.child("ForceSet")?
    };
    set.child("objects")
}

/// Coordinate and body names declared anywhere in the model document.
struct Names {
    coordinates: HashSet<String>,
    bodies: HashSet<String>,
}

fn model_names(root: &Element) -> Names {
    fn walk(e: &Element, n: &mut Names) {
        if let Some(name) = e.attr("name") {
            match e.tag.as_str() {
                "Coordinate" => {
                    n.coordinates.insert(name.to_string());
                }
                "Body" | "Ground" => {
                    n.bodies.insert(name.to_string());
                }
                _ => {}
            }
        }
        for c in &e.children {
            walk(c, n);
        }
    }
    let mut n = Names {
        coordinates: HashSet::new(),
        bodies: HashSet::new(),
    };
    n.bodies.insert("ground".to_string());
    walk(root, &mut n);
    n
}

/// An actuator that names a coordinate or body the model lacks is an
/// error in the actuator file, reported with its line.
fn check_references(file: &Path, obj: &Element, names: &Names) -> Result<(), SoError> {
    let short = |t: &str| t.trim().rsplit('/').next().unwrap_or("").to_string();
    for c in &obj.children {
        let (set, what) = match c.tag.as_str() {
            "coordinate" => (&names.coordinates, "coordinate"),
            "body" | "bodyA" | "bodyB" | "body_A" | "body_B" | "socket_body" => {
                (&names.bodies, "body")
            }
            _ => continue,
        };
        let name = short(&c.text);
        if !name.is_empty() && !set.contains(&name) {
            return Err(SoError::Input {
                path: file.to_path_buf(),
                message: format!(
                    "line {}: <{}> of {} {:?}: the model has no {what} named {name:?}",
                    c.line,
                    c.tag,
                    obj.tag,
                    obj.attr("name").unwrap_or("")
                ),
            });
        }
    }
    Ok(())
}
