//! External loads resolved against a model, evaluated in time as
//! `ExternalForce.cpp` does: one sample is a constant, two or three are
//! piecewise linear, more are an interpolating natural cubic GCV spline
//! (`GCVSpline(3, ...)`). The force and torque are expressed in
//! `force_expressed_in_body`, the point in `point_expressed_in_body`; the
//! torque is a pure couple; without a point the force acts at the body origin.

use std::path::{Path, PathBuf};

use crate::dynamics::AppliedForces;
use crate::kinematics::Data;
use msk_formats::{read_external_loads, read_storage, ExternalLoads, Table};
use msk_model::model::BodyIndex;
use msk_model::Model;
use msk_signal::gcvspl::{GcvSplineSet, Spline};
use nalgebra::{Point3, Vector3};

use msk_formats::FormatError;

/// Why a set of external loads could not be resolved against a model.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The ExternalLoads file or its data file could not be read.
    #[error(transparent)]
    Format(Box<FormatError>),
    /// A file does not hold what the loads need.
    #[error("{}: {message}", path.display())]
    Input {
        /// The file at fault.
        path: PathBuf,
        /// What was found and what was expected.
        message: String,
    },
}

/// Three components of a load in time.
#[derive(Debug, Clone)]
enum Signal {
    Constant([f64; 3]),
    Linear {
        time: Vec<f64>,
        values: Vec<[f64; 3]>,
    },
    Spline(Box<[Spline; 3]>),
}

impl Signal {
    fn new(time: &[f64], table: &Table, columns: [usize; 3]) -> Result<Self, String> {
        let col = |j: usize| -> Vec<f64> { table.column(j).collect() };
        Ok(match time.len() {
            1 => Self::Constant(columns.map(|j| table.row(0)[j])),
            2 | 3 => Self::Linear {
                time: time.to_vec(),
                values: (0..time.len())
                    .map(|i| columns.map(|j| table.row(i)[j]))
                    .collect(),
            },
            _ => {
                let data: Vec<Vec<f64>> = columns.iter().map(|&j| col(j)).collect();
                let set = GcvSplineSet::interpolate(3, time, data.iter().map(Vec::as_slice))
                    .map_err(|e| e.to_string())?;
                let s = set.splines();
                Self::Spline(Box::new([s[0].clone(), s[1].clone(), s[2].clone()]))
            }
        })
    }

    fn at(&self, t: f64) -> Vector3<f64> {
        match self {
            Self::Constant(v) => Vector3::from(*v),
            Self::Linear { time, values } => {
                // OpenSim's PiecewiseLinearFunction extrapolates the end segments.
                let n = time.len();
                let i = time[1..n - 1].iter().take_while(|&&x| x <= t).count();
                let (t0, t1) = (time[i], time[i + 1]);
                let u = (t - t0) / (t1 - t0);
                let (a, b) = (Vector3::from(values[i]), Vector3::from(values[i + 1]));
                a + (b - a) * u
            }
            Self::Spline(s) => Vector3::new(s[0].eval(t), s[1].eval(t), s[2].eval(t)),
        }
    }
}

/// One external force resolved to body indices.
#[derive(Debug, Clone)]
struct Resolved {
    /// The ExternalForce's name and its `applied_to_body` as written (the
    /// record labels use both).
    name: String,
    applied_to_body: String,
    body: BodyIndex,
    force_frame: BodyIndex,
    point_frame: BodyIndex,
    force: Option<Signal>,
    point: Option<Signal>,
    torque: Option<Signal>,
}

/// External loads ready to apply at any time.
#[derive(Debug, Clone, Default)]
pub struct LoadSet {
    forces: Vec<Resolved>,
    /// Notes (frames defaulted to ground, legacy settings ignored).
    pub warnings: Vec<String>,
    /// Time span of the load data.
    pub span: Option<[f64; 2]>,
}

/// A body by name or component path (`/bodyset/calcn_r`, `ground`).
fn body_by_name(model: &Model, name: &str) -> Option<BodyIndex> {
    let short = name
        .trim_end_matches('/')
        .rsplit('/')
        .next()
        .unwrap_or(name);
    model.body_index(short)
}

impl LoadSet {
    /// Read an ExternalLoads file and its data file and resolve them.
    pub fn read(model: &Model, path: &Path) -> Result<Self, LoadError> {
        let loads = read_external_loads(path).map_err(|e| LoadError::Format(Box::new(e)))?;
        let table = read_storage(&loads.datafile).map_err(|e| LoadError::Format(Box::new(e)))?;
        Self::resolve(model, &loads, &table, path)
    }

    /// Resolve `loads` (read from `path`) with their data `table`.
    pub fn resolve(
        model: &Model,
        loads: &ExternalLoads,
        table: &Table,
        path: &Path,
    ) -> Result<Self, LoadError> {
        let input = |message: String| LoadError::Input {
            path: PathBuf::from(path),
            message,
        };
        let mut warnings = loads.warnings.clone();
        let mut forces = Vec::new();
        if table.nrows() == 0 {
            return Err(LoadError::Input {
                path: loads.datafile.clone(),
                message: "no rows; expected load data".into(),
            });
        }
        if let Some(i) = table.data.iter().position(|v| !v.is_finite()) {
            let (row, col) = (i / table.ncols(), i % table.ncols());
            return Err(LoadError::Input {
                path: loads.datafile.clone(),
                message: format!(
                    "column {:?} at time {} is not a finite number",
                    table.labels[col], table.time[row]
                ),
            });
        }
        for f in loads.forces.iter().filter(|f| f.applies_force) {
            let body = body_by_name(model, &f.applied_to_body).ok_or_else(|| {
                input(format!(
                    "ExternalForce {:?}: applied_to_body {:?} is not a body of model {:?}; expected one of {:?}",
                    f.name,
                    f.applied_to_body,
                    model.name,
                    model.bodies.iter().map(|b| b.name.as_str()).collect::<Vec<_>>()
                ))
            })?;
            let mut frame = |what: &str, name: &str| {
                body_by_name(model, name).unwrap_or_else(|| {
                    warnings.push(format!(
                        "ExternalForce {:?}: {what} {name:?} is not a body; ground is assumed, as OpenSim does",
                        f.name
                    ));
                    0
                })
            };
            let force_frame = frame("force_expressed_in_body", &f.force_expressed_in_body);
            let point_frame = frame("point_expressed_in_body", &f.point_expressed_in_body);
            let columns = f.column_indices(table).map_err(|e| LoadError::Input {
                path: loads.datafile.clone(),
                message: e.to_string(),
            })?;
            let signal = |c: Option<[usize; 3]>| -> Result<Option<Signal>, LoadError> {
                c.map(|c| Signal::new(&table.time, table, c))
                    .transpose()
                    .map_err(|e| LoadError::Input {
                        path: loads.datafile.clone(),
                        message: format!("ExternalForce {:?}: {e}", f.name),
                    })
            };
            forces.push(Resolved {
                name: f.name.clone(),
                applied_to_body: f.applied_to_body.clone(),
                body,
                force_frame,
                point_frame,
                force: signal(columns.force)?,
                point: signal(columns.point)?,
                torque: signal(columns.torque)?,
            });
        }
        let span = Some([table.time[0], table.time[table.nrows() - 1]]);
        Ok(Self {
            forces,
            warnings,
            span,
        })
    }

    /// Number of forces applied.
    pub fn len(&self) -> usize {
        self.forces.len()
    }

    /// Whether no force is applied.
    pub fn is_empty(&self) -> bool {
        self.forces.is_empty()
    }

    /// Call `f(body, point, force)` for every point force at time `t`, in
    /// ground (the point where [`LoadSet::apply`] applies it); torques are
    /// skipped. `kin` must be at positions. Used by stability analyses that
    /// need each load's point, not only its resultant.
    pub fn for_each_point_force(
        &self,
        t: f64,
        kin: &Data,
        mut f: impl FnMut(BodyIndex, &Vector3<f64>, &Vector3<f64>),
    ) {
        for r in &self.forces {
            if let Some(force) = &r.force {
                let force_g = kin.body_pose[r.force_frame].rotation * force.at(t);
                let point_g = match &r.point {
                    Some(p) => (kin.body_pose[r.point_frame] * Point3::from(p.at(t))).coords,
                    None => kin.body_pose[r.body].translation.vector,
                };
                f(r.body, &point_g, &force_g);
            }
        }
    }

    /// The column labels OpenSim's `ExternalForce::getRecordLabels` gives
    /// every force applied, in file order: `<applied_to_body>_<name>_` then
    /// `Fx Fy Fz` (with a force), `px py pz` (with a point), `Tx Ty Tz`
    /// (with a torque).
    pub fn record_labels(&self) -> Vec<String> {
        let mut out = Vec::new();
        for f in &self.forces {
            let root = format!("{}_{}_", f.applied_to_body, f.name);
            let mut add = |suffixes: [&str; 3]| {
                out.extend(suffixes.iter().map(|s| format!("{root}{s}")));
            };
            if f.force.is_some() {
                add(["Fx", "Fy", "Fz"]);
                if f.point.is_some() {
                    add(["px", "py", "pz"]);
                }
            }
            if f.torque.is_some() {
                add(["Tx", "Ty", "Tz"]);
            }
        }
        out
    }

    /// The values of [`LoadSet::record_labels`] at time `t` into `out`
    /// (as long as the labels), as `ExternalForce::getRecordValues` gives
    /// them: force and torque in ground, the point in the applied-to body's
    /// frame. `kin` must be at positions.
    pub fn record_values(&self, t: f64, kin: &Data, out: &mut [f64]) {
        let mut at = 0;
        let mut put = |v: Vector3<f64>| {
            out[at..at + 3].copy_from_slice(v.as_slice());
            at += 3;
        };
        for f in &self.forces {
            let r_force = kin.body_pose[f.force_frame].rotation;
            if let Some(force) = &f.force {
                put(r_force * force.at(t));
                if let Some(p) = &f.point {
                    let ground = kin.body_pose[f.point_frame] * Point3::from(p.at(t));
                    put((kin.body_pose[f.body].inverse() * ground).coords);
                }
            }
            if let Some(torque) = &f.torque {
                put(r_force * torque.at(t));
            }
        }
    }

    /// Add the loads at time `t` to `out`; `kin` must be at positions.
    pub fn apply(&self, t: f64, kin: &Data, out: &mut AppliedForces) {
        for f in &self.forces {
            let r_force = kin.body_pose[f.force_frame].rotation;
            if let Some(force) = &f.force {
                let force_g = r_force * force.at(t);
                let point_g = match &f.point {
                    Some(p) => (kin.body_pose[f.point_frame] * Point3::from(p.at(t))).coords,
                    None => kin.body_pose[f.body].translation.vector,
                };
                out.add_force_at(f.body, &point_g, &force_g);
            }
            if let Some(torque) = &f.torque {
                out.add_torque(f.body, &(r_force * torque.at(t)));
            }
        }
    }
}
