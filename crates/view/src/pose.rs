//! One frame's geometry from the model and the coordinates: body poses in
//! ground, muscle paths (active points and wrap tangent points, as
//! OpenSim's `getCurrentPath`), model markers and external loads, all
//! computed by msk-model's kinematics, path and load code (the same
//! functions `msk-model body-kinematics`, the muscle analyses and inverse
//! dynamics use), and handed out as [`crate::types::FrameGeometry`].

use std::path::Path;

use msk_mechanics::kinematics::{self, Data};
use msk_mechanics::loads::LoadSet;
use msk_mechanics::motion::{MotionOptions, StatesMotion};
use msk_model::Model;
use msk_muscle::path::{evaluate_path, PathSet, PathWorkspace};
use nalgebra::{Point3, UnitQuaternion};

use crate::report::MarkerError;
use crate::types::{FrameGeometry, Load, Markers, Pose};
use crate::ViewError;

/// Poses frames of a motion.
pub struct Poser<'m> {
    model: &'m Model,
    motion: StatesMotion,
    paths: PathSet,
    loads: Option<(LoadSet, Vec<String>)>,
    data: Data,
    ws: PathWorkspace,
}

impl<'m> Poser<'m> {
    /// The coordinates of `coordinates` (low-passed at `lowpass` Hz when
    /// given, as the dynamics stages do) and optional external loads.
    pub fn new(
        model: &'m Model,
        coordinates: &Path,
        lowpass: Option<f64>,
        external_loads: Option<&Path>,
    ) -> Result<Self, ViewError> {
        let motion =
            StatesMotion::read_positions(model, coordinates, &MotionOptions::default(), lowpass)
                .map_err(|e| ViewError::Input(e.to_string()))?;
        let paths = PathSet::new(model).map_err(|e| ViewError::Input(e.to_string()))?;
        let loads = match external_loads {
            Some(p) => {
                let set = LoadSet::read(model, p).map_err(|e| ViewError::Input(e.to_string()))?;
                // One name per point force, in the order for_each_point_force visits them.
                let names = set
                    .record_labels()
                    .iter()
                    .filter_map(|l| l.strip_suffix("_Fx").map(str::to_string))
                    .collect();
                Some((set, names))
            }
            None => None,
        };
        Ok(Self {
            model,
            motion,
            paths,
            loads,
            data: Data::new(model),
            ws: PathWorkspace::new(model),
        })
    }

    /// Frame times.
    pub fn times(&self) -> &[f64] {
        &self.motion.motion.time
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.motion.motion.len()
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether external loads were given (and apply any force).
    pub fn has_loads(&self) -> bool {
        self.loads.as_ref().is_some_and(|(l, _)| !l.is_empty())
    }

    /// Warnings of the external loads (frames assumed, settings ignored).
    pub fn load_warnings(&self) -> Vec<String> {
        self.loads
            .as_ref()
            .map_or_else(Vec::new, |(l, _)| l.warnings.clone())
    }

    /// The geometry of frame `i` into `out` (its vectors reused).
    pub fn frame(&mut self, i: usize, out: &mut FrameGeometry) {
        let m = &self.motion.motion;
        let model = self.model;
        kinematics::update_positions(model, &mut self.data, m.q(i));
        out.time = m.time[i];
        out.poses.clear();
        for pose in self.data.body_pose.iter().skip(1) {
            let q = UnitQuaternion::from_rotation_matrix(&pose.rotation);
            let t = pose.translation.vector;
            out.poses.push(Pose {
                translation: [t.x, t.y, t.z],
                rotation: [q.i, q.j, q.k, q.w],
            });
        }
        out.muscles.resize_with(self.paths.paths.len(), Vec::new);
        for (path, points) in self.paths.paths.iter().zip(out.muscles.iter_mut()) {
            let state = evaluate_path(model, &self.data, path, &mut self.ws);
            points.clear();
            points.extend(state.points.iter().map(|p| [p.x, p.y, p.z]));
        }
        out.markers.clear();
        for mk in &model.markers {
            let p = self.data.body_pose[mk.body] * Point3::from(mk.location);
            out.markers.push([p.x, p.y, p.z]);
        }
        out.loads.clear();
        if let Some((set, names)) = &self.loads {
            let mut k = 0;
            set.for_each_point_force(out.time, &self.data, |_, p, f| {
                out.loads.push(Load {
                    name: names.get(k).cloned().unwrap_or_else(|| format!("load{k}")),
                    frame: "ground".to_string(),
                    point: [p.x, p.y, p.z],
                    force: [f.x, f.y, f.z],
                });
                k += 1;
            });
        }
    }
}

/// Names of the model's translational coordinates.
pub fn translational(model: &Model) -> Vec<String> {
    model
        .coordinates
        .iter()
        .filter(|c| c.motion_type == msk_model::model::MotionType::Translational)
        .map(|c| c.name.clone())
        .collect()
}

/// Per-marker distance between the model's markers, posed by the
/// coordinates (unfiltered, as IK solved them), and the measured ones at
/// the nearest measured frame; worst RMS first.
pub fn marker_errors(
    model: &Model,
    coordinates: &Path,
    measured: &Markers,
) -> Result<Vec<MarkerError>, ViewError> {
    let motion = StatesMotion::read_positions(model, coordinates, &MotionOptions::default(), None)
        .map_err(|e| ViewError::Input(e.to_string()))?
        .motion;
    let n = measured.names.len();
    let pairs: Vec<(usize, usize)> = model
        .markers
        .iter()
        .enumerate()
        .filter_map(|(k, m)| {
            measured
                .names
                .iter()
                .position(|x| *x == m.name)
                .map(|j| (k, j))
        })
        .collect();
    let mut sums = vec![(0.0f64, 0.0f64, 0usize); pairs.len()];
    let mut data = Data::new(model);
    for i in 0..motion.len() {
        let t = motion.time[i];
        let row = measured.time.partition_point(|&x| x < t);
        let row = match (row.checked_sub(1), measured.time.get(row)) {
            (Some(a), Some(&b)) if (t - measured.time[a]).abs() < (b - t).abs() => a,
            (Some(a), None) => a,
            _ => row,
        };
        if row >= measured.time.len() {
            continue;
        }
        kinematics::update_positions(model, &mut data, motion.q(i));
        for (s, &(k, j)) in sums.iter_mut().zip(&pairs) {
            let mk = &model.markers[k];
            let p = data.body_pose[mk.body] * Point3::from(mk.location);
            let e = measured.positions[row * n + j];
            if e.iter().all(|v| v.is_finite()) {
                let d = ((p.x - e[0]).powi(2) + (p.y - e[1]).powi(2) + (p.z - e[2]).powi(2)).sqrt();
                s.0 += d * d;
                s.1 = s.1.max(d);
                s.2 += 1;
            }
        }
    }
    let mut out: Vec<MarkerError> = sums
        .iter()
        .zip(&pairs)
        .filter(|(s, _)| s.2 > 0)
        .map(|(s, &(k, _))| MarkerError {
            name: model.markers[k].name.clone(),
            rms: (s.0 / s.2 as f64).sqrt(),
            max: s.1,
        })
        .collect();
    out.sort_by(|a, b| b.rms.total_cmp(&a.rms));
    Ok(out)
}
