//! Reading a model together with actuator-set files (AnalyzeTool's
//! `force_set_files` and `replace_force_set`), as static optimization and
//! joint reaction analysis do.
//!
//! An actuator-set file is an `OpenSimDocument` holding a `ForceSet`. Its
//! objects are upgraded at the file's version, given the file's
//! `<defaults>` and, under them, the model's (OpenSim's registry of default
//! objects is process-wide, and the model registers its own first; see
//! [`super::defaults`]), then merged into the model's upgraded ForceSet, so
//! every force class the reader knows applies to them too: appended in file
//! order, skipping names already present (OpenSim's `ForceSet::append` with
//! duplicate names disallowed), or replacing the model's forces. Coordinates
//! and bodies the actuators name are checked against the model first, so an
//! error names the actuator file and line.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use super::defaults::DocumentDefaults;
use super::upgrade::{upgrade, upgrade_default_object, upgrade_force_object};
use super::{read, Loaded, OsimError};
use msk_formats::xml::{element_error, Document, Element, XmlError};

const EXPECTED_FORCE_SET: &str = "expected an OpenSimDocument holding a ForceSet with <objects>";

/// Read `model_path` and merge the ForceSets of `force_set_files` into it.
pub fn read_with_force_sets(
    model_path: &Path,
    force_set_files: &[PathBuf],
    replace: bool,
) -> Result<Loaded, OsimError> {
    if force_set_files.is_empty() && !replace {
        return read(model_path);
    }
    let doc = Document::read(model_path)?;
    let names = model_names(&doc.root);
    let mut warnings = Vec::new();
    let mut up = upgrade(doc.root, model_path, &mut warnings)?;
    let mut present: HashSet<String> = if replace {
        HashSet::new()
    } else {
        model_force_names(&up.model)
    };
    let mut registry = up.defaults.clone();
    let mut added = Vec::new();
    for file in force_set_files {
        let mut set = Document::read(file)?;
        let version = document_version(&set, &set.root)?;
        let Some(set_root) = force_set_mut(&mut set.root) else {
            return Err(set.error(&set.root, EXPECTED_FORCE_SET).into());
        };
        let own = DocumentDefaults::take(set_root, |o| upgrade_default_object(o, version));
        registry = registry.overridden_by(&own);
        let objects = set_root
            .children
            .iter()
            .find(|c| c.tag == "objects")
            .ok_or_else(|| element_error(file, set_root, EXPECTED_FORCE_SET))?;
        for object in &objects.children {
            check_references(file, object, &names)?;
            let name = object.attr("name").unwrap_or("").to_string();
            if present.insert(name) {
                let mut object = object.clone();
                upgrade_force_object(&mut object, version);
                registry.apply_to_tree(&mut object);
                added.push(object);
            }
        }
    }
    let objects = child_or_insert(child_or_insert(&mut up.model, "ForceSet"), "objects");
    if replace {
        objects.children.clear();
    }
    objects.children.extend(added);
    let model = super::read::build(&up, model_path, &mut warnings)?;
    Ok(Loaded { model, warnings })
}

/// The `Version` of an actuator file (10500 without an `OpenSimDocument` root).
fn document_version(doc: &Document, root: &Element) -> Result<u32, XmlError> {
    if root.tag != "OpenSimDocument" {
        return Ok(0);
    }
    match root.attr("Version") {
        Some(v) => v
            .trim()
            .parse()
            .map_err(|_| doc.error(root, format!("Version must be an integer, found {v:?}"))),
        None => Ok(0),
    }
}

fn force_set_mut(root: &mut Element) -> Option<&mut Element> {
    if root.tag == "ForceSet" {
        return Some(root);
    }
    root.children.iter_mut().find(|c| c.tag == "ForceSet")
}

fn model_force_names(model: &Element) -> HashSet<String> {
    model
        .child("ForceSet")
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
    let position = match parent.children.iter().position(|c| c.tag == tag) {
        Some(p) => p,
        None => {
            parent.children.push(Element::new(tag));
            parent.children.len() - 1
        }
    };
    &mut parent.children[position]
}

/// Coordinate and body names declared anywhere in the model document.
struct Names {
    coordinates: HashSet<String>,
    bodies: HashSet<String>,
}

fn model_names(root: &Element) -> Names {
    fn walk(e: &Element, names: &mut Names) {
        if let Some(name) = e.attr("name") {
            match e.tag.as_str() {
                "Coordinate" => {
                    names.coordinates.insert(name.to_string());
                }
                "Body" | "Ground" => {
                    names.bodies.insert(name.to_string());
                }
                _ => {}
            }
        }
        for c in &e.children {
            walk(c, names);
        }
    }
    let mut names = Names {
        coordinates: HashSet::new(),
        bodies: HashSet::from(["ground".to_string()]),
    };
    walk(root, &mut names);
    names
}

fn check_references(file: &Path, object: &Element, names: &Names) -> Result<(), XmlError> {
    for c in &object.children {
        let (set, what) = match c.tag.as_str() {
            "coordinate" => (&names.coordinates, "coordinate"),
            "body" | "bodyA" | "bodyB" | "body_A" | "body_B" | "socket_body" => {
                (&names.bodies, "body")
            }
            _ => continue,
        };
        let name = c.text.trim().rsplit('/').next().unwrap_or("");
        if !name.is_empty() && !set.contains(name) {
            return Err(element_error(
                file,
                c,
                format!(
                    "{} {:?} names {what} {name:?}, which the model does not have",
                    object.tag,
                    object.attr("name").unwrap_or("")
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const MODEL: &str = r#"<OpenSimDocument Version="40000"><Model name="m">
<BodySet><objects><Body name="b"><mass>1</mass></Body></objects></BodySet>
<JointSet><objects><PinJoint name="j">
<socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>
<coordinates><Coordinate name="q"/></coordinates></PinJoint></objects></JointSet>
<ForceSet><objects><CoordinateActuator name="existing"><coordinate>q</coordinate></CoordinateActuator></objects></ForceSet>
</Model></OpenSimDocument>"#;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, text).expect("temp file");
        path
    }

    fn actuator_file(coordinate: &str, name: &str) -> String {
        format!(
            r#"<OpenSimDocument Version="40000"><ForceSet name="reserves"><objects>
<CoordinateActuator name="{name}"><coordinate>{coordinate}</coordinate><optimal_force>10</optimal_force></CoordinateActuator>
</objects></ForceSet></OpenSimDocument>"#
        )
    }

    #[test]
    fn appends_skips_duplicates_and_replaces() {
        let dir = tempfile::tempdir().expect("temp dir");
        let model = write(dir.path(), "m.osim", MODEL);
        let extra = write(dir.path(), "a.xml", &actuator_file("q", "reserve"));
        let dup = write(dir.path(), "d.xml", &actuator_file("q", "existing"));
        let names =
            |l: &Loaded| -> Vec<String> { l.model.forces.iter().map(|f| f.name.clone()).collect() };
        let both = read_with_force_sets(&model, &[extra.clone(), dup], false).expect("merged");
        assert_eq!(names(&both), ["existing", "reserve"]);
        let replaced = read_with_force_sets(&model, &[extra], true).expect("replaced");
        assert_eq!(names(&replaced), ["reserve"]);
    }

    #[test]
    fn a_missing_coordinate_names_the_actuator_file_and_line() {
        let dir = tempfile::tempdir().expect("temp dir");
        let model = write(dir.path(), "m.osim", MODEL);
        let bad = write(dir.path(), "bad.xml", &actuator_file("nope", "r"));
        let message = read_with_force_sets(&model, &[bad], false)
            .expect_err("missing coordinate")
            .to_string();
        assert!(message.contains("bad.xml:2"), "{message}");
        assert!(message.contains("\"nope\""), "{message}");
    }
}
