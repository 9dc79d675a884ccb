//! What IK tracks: weighted marker tasks and coordinate tasks, resolved
//! against a model and a marker file as OpenSim's
//! `InverseKinematicsTool::populateReferences` and `MarkersReference` do.
//!
//! - If any `IKMarkerTask` applies, only those markers are tracked, with
//!   their weights; otherwise every marker of the file, weight 1.
//! - The markers in use are the file's markers (in file order) that the
//!   model also has; markers only in the file or only in the model are
//!   ignored. None in common is an error.
//! - A coordinate task targets the model default (`default_value`), its
//!   `value` (`manual_value`, radians or metres as OpenSim reads it) or the
//!   coordinate file (`from_file`: quintic interpolating GCV splines of the
//!   file's columns, degrees converted to radians). Tasks on locked
//!   coordinates and on coordinates `free_to_satisfy_constraints` get no
//!   goal (the locked value is held anyway).

use msk_formats::setup::{CoordinateValueType, IkTask, IkTaskKind};
use msk_formats::Table;
use msk_model::model::{CoordIndex, Model, MotionType};
use msk_signal::gcvspl::GcvSplineSet;

use crate::error::IkError;

/// A tracked marker.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerTask {
    /// Marker name.
    pub name: String,
    /// Index in `model.markers`.
    pub marker: usize,
    /// Column (marker index) in the marker file.
    pub column: usize,
    /// Weight.
    pub weight: f64,
}

/// Where a coordinate task's target comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// A constant (model default or manual value).
    Constant(f64),
    /// Spline `i` of [`Tasks::splines`].
    Spline(usize),
}

/// A coordinate goal `w (q - target)^2 / 2`.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateTask {
    /// Coordinate name.
    pub name: String,
    /// Coordinate index.
    pub coordinate: CoordIndex,
    /// Weight.
    pub weight: f64,
    /// Target.
    pub target: Target,
}

/// Every task of a run.
#[derive(Debug, Clone)]
pub struct Tasks {
    /// Markers in use, in marker-file order.
    pub markers: Vec<MarkerTask>,
    /// Coordinate goals.
    pub coordinates: Vec<CoordinateTask>,
    /// Splines of the coordinate file (radians), if one was needed.
    pub splines: Option<GcvSplineSet>,
    /// Things worth telling the user (ignored tasks, unmatched markers).
    pub warnings: Vec<String>,
}

impl Tasks {
    /// Resolve `tasks` (an IKTaskSet; empty: every marker, weight 1)
    /// against the model and the marker file's names. `coordinates` is the
    /// coordinate file, needed by `from_file` tasks; `markers_source` and
    /// `tasks_source` name the files in messages.
    pub fn resolve(
        model: &Model,
        marker_names: &[String],
        tasks: &[IkTask],
        coordinates: Option<&Table>,
        markers_source: &str,
        tasks_source: &str,
    ) -> Result<Self, IkError> {
        let mut warnings = Vec::new();
        let weighted: Vec<&IkTask> = tasks
            .iter()
            .filter(|t| t.apply && t.kind == IkTaskKind::Marker)
            .collect();
        let mut markers = Vec::new();
        for (column, name) in marker_names.iter().enumerate() {
            let weight = if weighted.is_empty() {
                1.0
            } else {
                match weighted.iter().find(|t| &t.name == name) {
                    Some(t) => t.weight,
                    None => continue,
                }
            };
            if !(weight.is_finite() && weight >= 0.0) {
                return Err(IkError::input(
                    tasks_source,
                    format!("marker task {name:?}: expected a finite weight >= 0, found {weight}"),
                ));
            }
            match model.marker_index(name) {
                Some(marker) => markers.push(MarkerTask {
                    name: name.clone(),
                    marker,
                    column,
                    weight,
                }),
                None => warnings.push(format!(
                    "{markers_source}: marker {name:?} is not in model {:?}; ignored",
                    model.name
                )),
            }
        }
        for t in &weighted {
            if !marker_names.contains(&t.name) {
                warnings.push(format!(
                    "{tasks_source}: marker task {:?} has no data in {markers_source}; ignored",
                    t.name
                ));
            }
        }
        if markers.is_empty() {
            return Err(IkError::input(
                markers_source,
                format!(
                    "no tracked marker of this file is in model {:?} (file markers: {}; expected at least one of the model's {} markers)",
                    model.name,
                    preview(marker_names),
                    model.markers.len()
                ),
            ));
        }

        let mut goals = Vec::new();
        let mut spline_columns: Vec<(usize, CoordIndex)> = Vec::new();
        for t in tasks
            .iter()
            .filter(|t| t.apply && t.kind == IkTaskKind::Coordinate)
        {
            let Some(k) = model.coordinate_index(&t.name) else {
                return Err(IkError::input(
                    tasks_source,
                    format!(
                        "coordinate task {:?}: model {:?} has no such coordinate",
                        t.name, model.name
                    ),
                ));
            };
            let coord = &model.coordinates[k];
            if coord.locked || coord.free_to_satisfy_constraints {
                warnings.push(format!(
                    "{tasks_source}: coordinate task {:?} ignored (coordinate is {})",
                    t.name,
                    if coord.locked {
                        "locked"
                    } else {
                        "free to satisfy constraints"
                    }
                ));
                continue;
            }
            let target = match t.value_type {
                CoordinateValueType::DefaultValue => Target::Constant(coord.default_value),
                CoordinateValueType::ManualValue => Target::Constant(t.value),
                CoordinateValueType::FromFile => {
                    let Some(table) = coordinates else {
                        return Err(IkError::input(
                            tasks_source,
                            format!(
                                "coordinate task {:?} takes its value from_file, but no coordinate file was given",
                                t.name
                            ),
                        ));
                    };
                    let Some(col) = table.column_index(&coord.name) else {
                        return Err(IkError::input(
                            tasks_source,
                            format!(
                                "coordinate task {:?}: the coordinate file {:?} has no column {:?}",
                                t.name, table.name, coord.name
                            ),
                        ));
                    };
                    spline_columns.push((col, k));
                    Target::Spline(spline_columns.len() - 1)
                }
            };
            goals.push(CoordinateTask {
                name: coord.name.clone(),
                coordinate: k,
                weight: t.weight,
                target,
            });
        }
        let splines = match (coordinates, spline_columns.is_empty()) {
            (Some(table), false) => {
                let columns: Vec<Vec<f64>> = spline_columns
                    .iter()
                    .map(|&(col, k)| {
                        let degrees = table.in_degrees
                            && model.coordinates[k].motion_type == MotionType::Rotational;
                        table
                            .column(col)
                            .map(|v| if degrees { v.to_radians() } else { v })
                            .collect()
                    })
                    .collect();
                Some(
                    GcvSplineSet::interpolate(5, &table.time, columns.iter().map(Vec::as_slice))
                        .map_err(|e| {
                            IkError::input(
                                format!("coordinate file {:?}", table.name),
                                format!("cannot fit splines: {e}"),
                            )
                        })?,
                )
            }
            _ => None,
        };
        // Each marker fixes at most 3 numbers of a pose, each coordinate
        // task one: fewer than the free coordinates leave some undetermined
        // (the solver then keeps their previous values or defaults).
        let free = model.coordinates.iter().filter(|c| !c.locked).count();
        let determined = 3 * markers.len() + goals.len();
        if determined < free {
            warnings.push(format!(
                "{markers_source}: {} marker task(s) and {} coordinate task(s) fix at most {determined} \
                 of the model's {free} unlocked coordinates; the others are not determined by the data",
                markers.len(),
                goals.len()
            ));
        }
        Ok(Self {
            markers,
            coordinates: goals,
            splines,
            warnings,
        })
    }
}

fn preview(names: &[String]) -> String {
    let mut s: Vec<&str> = names.iter().take(6).map(String::as_str).collect();
    if names.len() > 6 {
        s.push("...");
    }
    if s.is_empty() {
        "none".into()
    } else {
        s.join(", ")
    }
}
