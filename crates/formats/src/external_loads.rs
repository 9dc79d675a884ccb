//! ExternalLoads XML (`ExternalLoads` of `ExternalForce`s and a data file).
//!
//! Follows `ExternalLoads.cpp` / `ExternalForce.cpp`: pre-4.0 `isDisabled`
//! is read as `appliesForce = !isDisabled`; an identifier that is empty,
//! blank or `Unassigned` means "none"; the legacy
//! `external_loads_model_kinematics_file` and
//! `lowpass_cutoff_frequency_for_load_kinematics` are read and warned about
//! (OpenSim ignores them). Pre-2.3 files made of `PrescribedForce`s are not
//! converted and are rejected.

use std::path::{Path, PathBuf};

use super::atomic::write_atomic_str;
use super::table::Table;
use super::FormatError;
use crate::xml::{Document, Element, Reading};

/// One `ExternalForce`.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalForce {
    /// Name of the force.
    pub name: String,
    /// `appliesForce`: whether the force is enabled (pre-4.0: `!isDisabled`).
    pub applies_force: bool,
    /// Body the load is applied to.
    pub applied_to_body: String,
    /// Frame the force and torque vectors are expressed in.
    pub force_expressed_in_body: String,
    /// Frame the point is expressed in.
    pub point_expressed_in_body: String,
    /// Column prefix of the 3 force components ("" = none).
    pub force_identifier: String,
    /// Column prefix of the 3 point coordinates ("" = none).
    pub point_identifier: String,
    /// Column prefix of the 3 torque components ("" = none).
    pub torque_identifier: String,
    /// Name of the data source ("" = the ExternalLoads data file).
    pub data_source_name: String,
}

/// Column indices (into [`Table::labels`]) of one force's data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ForceColumns {
    /// Force components x, y, z (in label order), if the force has a force.
    pub force: Option<[usize; 3]>,
    /// Point coordinates, if a point is specified.
    pub point: Option<[usize; 3]>,
    /// Torque components, if a torque is applied.
    pub torque: Option<[usize; 3]>,
}

impl ExternalForce {
    /// A force with OpenSim's defaults (enabled, expressed in ground, no identifiers).
    pub fn new(name: impl Into<String>, applied_to_body: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            applies_force: true,
            applied_to_body: applied_to_body.into(),
            force_expressed_in_body: "ground".into(),
            point_expressed_in_body: "ground".into(),
            force_identifier: String::new(),
            point_identifier: String::new(),
            torque_identifier: String::new(),
            data_source_name: String::new(),
        }
    }

    /// Whether a force vector is applied (OpenSim's `appliesForce()`).
    pub fn has_force(&self) -> bool {
        !self.force_identifier.is_empty()
    }

    /// Whether a point of application is given (`specifiesPoint()`).
    pub fn has_point(&self) -> bool {
        !self.point_identifier.is_empty()
    }

    /// Whether a torque is applied (`appliesTorque()`).
    pub fn has_torque(&self) -> bool {
        !self.torque_identifier.is_empty()
    }

    /// Locate this force's columns in `table` as OpenSim does: every label
    /// that starts with the identifier matches (plain string prefix), and
    /// exactly 3 must match. The checks of `ExternalForce::extendConnectToModel`
    /// apply: a force or a torque is required, and a point needs a force.
    pub fn column_indices(&self, table: &Table) -> Result<ForceColumns, FormatError> {
        let fail = |message: String| FormatError::Table {
            table: table.name.clone(),
            message: format!("ExternalForce {:?}: {message}", self.name),
        };
        if !self.has_force() && !self.has_torque() {
            return Err(fail("applies neither a force nor a torque (force_identifier and torque_identifier are empty)".into()));
        }
        if !self.has_force() && self.has_point() {
            return Err(fail("a point is specified for no applied force".into()));
        }
        let find = |what: &str, id: &str| -> Result<Option<[usize; 3]>, FormatError> {
            if id.is_empty() {
                return Ok(None);
            }
            let found: Vec<usize> = table
                .labels
                .iter()
                .enumerate()
                .filter(|(_, l)| l.starts_with(id))
                .map(|(j, _)| j)
                .collect();
            match found[..] {
                [a, b, c] => Ok(Some([a, b, c])),
                _ => {
                    let names: Vec<&str> =
                        found.iter().map(|&j| table.labels[j].as_str()).collect();
                    Err(fail(format!(
                        "{what} {id:?} matches {} columns {names:?}; expected exactly 3 columns starting with {id:?}",
                        found.len()
                    )))
                }
            }
        };
        Ok(ForceColumns {
            force: find("force_identifier", &self.force_identifier)?,
            point: find("point_identifier", &self.point_identifier)?,
            torque: find("torque_identifier", &self.torque_identifier)?,
        })
    }
}

/// An `ExternalLoads` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalLoads {
    /// `name` attribute ("" when absent).
    pub name: String,
    /// The data file, resolved relative to the XML file's folder.
    pub datafile: PathBuf,
    /// The forces, in file order.
    pub forces: Vec<ExternalForce>,
    /// Legacy `external_loads_model_kinematics_file` (ignored by OpenSim 4).
    pub legacy_kinematics_file: Option<String>,
    /// Legacy `lowpass_cutoff_frequency_for_load_kinematics` (ignored by OpenSim 4).
    pub legacy_kinematics_cutoff: Option<f64>,
    /// What OpenSim would warn about while reading.
    pub warnings: Vec<String>,
}

/// Read an ExternalLoads XML file.
pub fn read_external_loads(path: &Path) -> Result<ExternalLoads, FormatError> {
    let text = std::fs::read_to_string(path).map_err(|source| FormatError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_external_loads(&text, path)
}

/// `"Unassigned"` and blank texts mean "none".
fn assigned(text: &str) -> String {
    let t = text.trim();
    if t == "Unassigned" {
        String::new()
    } else {
        t.to_string()
    }
}

/// Parse ExternalLoads XML text; relative data files resolve against `path`'s folder.
pub fn parse_external_loads(text: &str, path: &Path) -> Result<ExternalLoads, FormatError> {
    let doc = Document::parse(text, path)?;
    let r = Reading { path };
    let root = &doc.root;
    let el = if root.tag == "ExternalLoads" {
        root
    } else {
        root.child("ExternalLoads")
            .ok_or_else(|| r.error(root, "expected an <ExternalLoads> element"))?
    };
    let mut warnings = Vec::new();
    let mut forces = Vec::new();
    if let Some(objects) = el.child("objects") {
        for f in &objects.children {
            match f.tag.as_str() {
                "ExternalForce" => forces.push(read_force(&r, f)?),
                "PrescribedForce" => {
                    return Err(r
                        .error(f, "pre-2.3 PrescribedForce external loads are not supported; expected <ExternalForce>")
                        .into())
                }
                other => warnings.push(format!(
                    "{}:{}: <{other}> in ExternalLoads ignored (expected ExternalForce)",
                    path.display(),
                    f.line
                )),
            }
        }
    }
    let datafile_text = el.child_text("datafile").map(assigned).unwrap_or_default();
    if datafile_text.is_empty() {
        return Err(r
            .error(
                el,
                "missing or empty <datafile>; expected the name of the force data file",
            )
            .into());
    }
    let legacy_kinematics_file = el
        .child_text("external_loads_model_kinematics_file")
        .map(assigned)
        .filter(|s| !s.is_empty());
    if let Some(k) = &legacy_kinematics_file {
        warnings.push(format!(
            "{}: external_loads_model_kinematics_file ({k}) is not supported anymore (OpenSim 4 ignores it); results may change",
            path.display()
        ));
    }
    let legacy_kinematics_cutoff = match el.child("lowpass_cutoff_frequency_for_load_kinematics") {
        Some(c) if !c.text.is_empty() => Some(r.f64(c)?),
        _ => None,
    };
    if let Some(c) = legacy_kinematics_cutoff {
        warnings.push(format!(
            "{}: lowpass_cutoff_frequency_for_load_kinematics ({c}) is ignored, as in OpenSim 4",
            path.display()
        ));
    }
    Ok(ExternalLoads {
        name: el.name().to_string(),
        datafile: resolve(path, &datafile_text),
        forces,
        legacy_kinematics_file,
        legacy_kinematics_cutoff,
        warnings,
    })
}

/// `name` relative to the folder of `file` (absolute names unchanged; `\` accepted).
pub fn resolve(file: &Path, name: &str) -> PathBuf {
    let name = if std::path::MAIN_SEPARATOR == '/' {
        name.replace('\\', "/")
    } else {
        name.to_string()
    };
    let p = Path::new(&name);
    if p.is_absolute() {
        return p.to_path_buf();
    }
    match file.parent() {
        Some(dir) => dir.join(p),
        None => p.to_path_buf(),
    }
}

fn read_force(r: &Reading<'_>, f: &Element) -> Result<ExternalForce, FormatError> {
    let text = |tag: &str, default: &str| {
        f.child(tag)
            .map_or(default.to_string(), |c| assigned(&c.text))
    };
    let applies_force = match (f.child("appliesForce"), f.child("isDisabled")) {
        (Some(a), _) if !a.text.is_empty() => r.bool(a)?,
        (_, Some(d)) if !d.text.is_empty() => !r.bool(d)?,
        _ => true,
    };
    let applied_to_body = text("applied_to_body", "");
    if applied_to_body.is_empty() {
        return Err(r
            .error(f, "missing <applied_to_body>; expected the name of a body")
            .into());
    }
    Ok(ExternalForce {
        name: f.name().to_string(),
        applies_force,
        applied_to_body,
        force_expressed_in_body: text("force_expressed_in_body", "ground"),
        point_expressed_in_body: text("point_expressed_in_body", "ground"),
        force_identifier: text("force_identifier", ""),
        point_identifier: text("point_identifier", ""),
        torque_identifier: text("torque_identifier", ""),
        data_source_name: text("data_source_name", ""),
    })
}

/// The XML element tree for `loads`, with `datafile` relative to `dir` when possible.
pub fn external_loads_element(loads: &ExternalLoads, dir: Option<&Path>) -> Element {
    let mut objects = Element::new("objects");
    for f in &loads.forces {
        let mut e = Element::new("ExternalForce").with_attr("name", &f.name);
        e.push_text_child(
            "appliesForce",
            if f.applies_force { "true" } else { "false" },
        );
        e.push_text_child("applied_to_body", &f.applied_to_body);
        e.push_text_child("force_expressed_in_body", &f.force_expressed_in_body);
        e.push_text_child("point_expressed_in_body", &f.point_expressed_in_body);
        e.push_text_child("force_identifier", &f.force_identifier);
        e.push_text_child("point_identifier", &f.point_identifier);
        e.push_text_child("torque_identifier", &f.torque_identifier);
        e.push_text_child("data_source_name", &f.data_source_name);
        objects.children.push(e);
    }
    let datafile = dir
        .and_then(|d| loads.datafile.strip_prefix(d).ok())
        .unwrap_or(&loads.datafile);
    let mut el = Element::new("ExternalLoads")
        .with_child(objects)
        .with_child(Element::new("groups"));
    if !loads.name.is_empty() {
        el.attributes.push(("name".into(), loads.name.clone()));
    }
    el.push_text_child("datafile", datafile.to_string_lossy());
    Element::new("OpenSimDocument")
        .with_attr("Version", "40000")
        .with_child(el)
}

/// Write `loads` as an OpenSim 4 ExternalLoads file, atomically. The data
/// file is written relative to `path`'s folder when it lies inside it.
pub fn write_external_loads(path: &Path, loads: &ExternalLoads) -> Result<(), FormatError> {
    let element = external_loads_element(loads, path.parent());
    write_atomic_str(path, &element.to_document_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grf_table() -> Table {
        let labels = [
            "ground_force_vx",
            "ground_force_vy",
            "ground_force_vz",
            "ground_force_px",
            "ground_force_py",
            "ground_force_pz",
            "ground_torque_x",
            "ground_torque_y",
            "ground_torque_z",
            "l_ground_force_vx",
        ];
        Table::new("grf", labels.iter().map(|s| s.to_string()).collect())
    }

    #[test]
    fn prefix_matching_is_plain_and_needs_exactly_three() {
        let t = grf_table();
        let mut f = ExternalForce::new("R", "calcn_r");
        f.force_identifier = "ground_force_v".into();
        f.point_identifier = "ground_force_p".into();
        f.torque_identifier = "ground_torque".into();
        let c = f.column_indices(&t).unwrap();
        assert_eq!(c.force, Some([0, 1, 2]));
        assert_eq!(c.point, Some([3, 4, 5]));
        assert_eq!(c.torque, Some([6, 7, 8]));
        // "ground_force" matches 6 columns: force and point.
        f.force_identifier = "ground_force".into();
        let e = f.column_indices(&t).unwrap_err().to_string();
        assert!(
            e.contains("\"ground_force\" matches 6 columns") && e.contains("exactly 3"),
            "{e}"
        );
        f.force_identifier = "l_ground_force_v".into();
        let e = f.column_indices(&t).unwrap_err().to_string();
        assert!(
            e.contains("matches 1 columns [\"l_ground_force_vx\"]"),
            "{e}"
        );
    }

    #[test]
    fn point_without_force_is_an_error() {
        let t = grf_table();
        let mut f = ExternalForce::new("R", "calcn_r");
        f.point_identifier = "ground_force_p".into();
        f.torque_identifier = "ground_torque".into();
        assert!(f.column_indices(&t).is_err());
        f.point_identifier.clear();
        let c = f.column_indices(&t).unwrap();
        assert_eq!((c.force, c.torque), (None, Some([6, 7, 8])));
    }

    #[test]
    fn is_disabled_and_unassigned() {
        let xml = r#"<OpenSimDocument Version="30000"><ExternalLoads name="L"><objects>
            <ExternalForce name="a"><isDisabled>true</isDisabled><applied_to_body>b</applied_to_body>
            <force_identifier>f_</force_identifier><torque_identifier>Unassigned</torque_identifier></ExternalForce>
            </objects><datafile>sub\data.mot</datafile>
            <external_loads_model_kinematics_file>k.mot</external_loads_model_kinematics_file>
            <lowpass_cutoff_frequency_for_load_kinematics>6</lowpass_cutoff_frequency_for_load_kinematics>
            </ExternalLoads></OpenSimDocument>"#;
        let l = parse_external_loads(xml, Path::new("dir/x.xml")).unwrap();
        assert!(!l.forces[0].applies_force);
        assert_eq!(l.forces[0].torque_identifier, "");
        assert_eq!(l.forces[0].force_expressed_in_body, "ground");
        assert_eq!(l.datafile, Path::new("dir/sub/data.mot"));
        assert_eq!(l.legacy_kinematics_cutoff, Some(6.0));
        assert_eq!(l.warnings.len(), 2);
    }
}
