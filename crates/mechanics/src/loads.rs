//! External loads resolved against a model, evaluated in time as
//! `ExternalForce.cpp` does: one sample is a constant, two or three are
//! piecewise linear, more are an interpolating natural cubic GCV spline
//! (`GCVSpline(3, ...)`). The force and torque are expressed in
//! `force_expressed_in_body`, the point in `point_expressed_in_body`; the
//! torque is a pure couple; without a point the force acts at the body origin.
//!
//! [`LoadSet::read_for_window`] splines only the rows an analysis window
//! needs (plus [`WINDOW_MARGIN_ROWS`] on each side): a gait trial's plate
//! file often spans many times the analysed seconds at a higher rate, and
//! fitting every column's spline over all of it was most of a run's
//! start-up. The interpolating spline is local to rounding: changing one
//! sample changes the cubic at `k` knots away by about `0.268^k` of the
//! change (`2 - sqrt 3`, the decay of the natural cubic's cardinal
//! functions), `1e-36` at 64 knots; GCVSPL's search for the smoothing
//! parameter, which ends on rounding noise for interpolation, then picks
//! its `p` on the kept rows, so values agree with the whole-file spline to
//! the last bits, not bit for bit.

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

/// Load data must have rows, all finite.
fn check_finite(table: &Table, datafile: &Path) -> Result<(), LoadError> {
    if table.nrows() == 0 {
        return Err(LoadError::Input {
            path: datafile.to_path_buf(),
            message: "no rows; expected load data".into(),
        });
    }
    if let Some(i) = table.data.iter().position(|v| !v.is_finite()) {
        let (row, col) = (i / table.ncols(), i % table.ncols());
        return Err(LoadError::Input {
            path: datafile.to_path_buf(),
            message: format!(
                "column {:?} at time {} is not a finite number",
                table.labels[col], table.time[row]
            ),
        });
    }
    Ok(())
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

/// Rows of load data [`LoadSet::read_for_window`] keeps on each side of
/// the analysis window (see the module notes).
pub const WINDOW_MARGIN_ROWS: usize = 64;

/// The rows of `table` from [`WINDOW_MARGIN_ROWS`] before the first row at
/// or after `t0` to as many after the last row at or before `t1`; `None`
/// when that is every row, or when the window holds no row (the loads are
/// then evaluated outside their data, on the whole file's end pieces).
fn window_rows(table: &Table, [t0, t1]: [f64; 2]) -> Option<Table> {
    let n = table.nrows();
    let inside_first = table.time.partition_point(|&t| t < t0);
    let inside_end = table.time.partition_point(|&t| t <= t1);
    if inside_end <= inside_first {
        return None;
    }
    let first = inside_first.saturating_sub(WINDOW_MARGIN_ROWS);
    let end = (inside_end + WINDOW_MARGIN_ROWS).min(n);
    if first == 0 && end == n {
        return None;
    }
    let c = table.ncols();
    let mut kept = Table::new(table.name.clone(), table.labels.clone());
    kept.in_degrees = table.in_degrees;
    kept.time = table.time[first..end].to_vec();
    kept.data = table.data[first * c..end * c].to_vec();
    Some(kept)
}

impl LoadSet {
    /// Read an ExternalLoads file and its data file and resolve them.
    pub fn read(model: &Model, path: &Path) -> Result<Self, LoadError> {
        let loads = read_external_loads(path).map_err(|e| LoadError::Format(Box::new(e)))?;
        let table = read_storage(&loads.datafile).map_err(|e| LoadError::Format(Box::new(e)))?;
        Self::resolve(model, &loads, &table, path)
    }

    /// [`LoadSet::read`] for an analysis of the times `window` only: the
    /// data file is checked whole, its splines are fitted on the rows the
    /// window needs (module notes). `span` stays the whole file's.
    pub fn read_for_window(
        model: &Model,
        path: &Path,
        window: [f64; 2],
    ) -> Result<Self, LoadError> {
        let loads = read_external_loads(path).map_err(|e| LoadError::Format(Box::new(e)))?;
        let table = read_storage(&loads.datafile).map_err(|e| LoadError::Format(Box::new(e)))?;
        let Some(kept) = window_rows(&table, window) else {
            return Self::resolve(model, &loads, &table, path);
        };
        check_finite(&table, &loads.datafile)?;
        let mut set = Self::resolve(model, &loads, &kept, path)?;
        set.span = Some([table.time[0], table.time[table.nrows() - 1]]);
        Ok(set)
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
        check_finite(table, &loads.datafile)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A plate-like signal: 600 Hz over 10 s, two columns.
    fn table() -> Table {
        let mut t = Table::new("grf", vec!["a".into(), "b".into()]);
        for i in 0..6000 {
            let x = i as f64 / 600.0;
            let row = [
                700.0 + 300.0 * (3.1 * x).sin() + 20.0 * (17.0 * x).cos(),
                (0.7 * x).cos() * 0.1,
            ];
            t.push_row(x, &row).unwrap();
        }
        t
    }

    #[test]
    fn window_keeps_the_margin_rows() {
        let t = table();
        let kept = window_rows(&t, [2.0, 3.0]).expect("a part of the rows");
        // Rows 1200..=1800 inside, 64 more on each side.
        assert_eq!(kept.nrows(), 601 + 2 * WINDOW_MARGIN_ROWS);
        assert_eq!(kept.time[0], t.time[1200 - WINDOW_MARGIN_ROWS]);
        assert_eq!(kept.row(0), t.row(1200 - WINDOW_MARGIN_ROWS));
        // Every row, or none inside: the whole table is used.
        assert!(window_rows(&t, [-1.0, 20.0]).is_none());
        assert!(window_rows(&t, [20.0, 30.0]).is_none());
        let head = window_rows(&t, [0.0, 0.5]).unwrap();
        assert_eq!(
            (head.time[0], head.nrows()),
            (0.0, 301 + WINDOW_MARGIN_ROWS)
        );
    }

    #[test]
    fn windowed_splines_agree_with_the_whole_file() {
        let t = table();
        let kept = window_rows(&t, [2.0, 3.0]).unwrap();
        let cols = |t: &Table| -> Vec<Vec<f64>> { (0..2).map(|j| t.column(j).collect()).collect() };
        let (a, b) = (cols(&t), cols(&kept));
        let whole = GcvSplineSet::interpolate(3, &t.time, a.iter().map(Vec::as_slice)).unwrap();
        let part = GcvSplineSet::interpolate(3, &kept.time, b.iter().map(Vec::as_slice)).unwrap();
        for k in 0..=1000 {
            // Between the samples too.
            let x = 2.0 + k as f64 / 1000.0;
            for (s, p) in whole.splines().iter().zip(part.splines()) {
                let (u, v) = (s.eval(x), p.eval(x));
                assert!(
                    (u - v).abs() <= 1e-9 * u.abs().max(1.0),
                    "{u} vs {v} at {x}"
                );
            }
        }
    }
}
