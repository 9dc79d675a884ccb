//! Moment arms about chosen coordinates only, for callers that need a
//! path's moment arms about the few coordinates it crosses (static
//! optimization's columns) rather than all of them.
//!
//! Same unit-tension construction as [`moment_arms`](super::moment_arms),
//! with two savings: the two ends of a segment push the chain between them
//! only up to their lowest common ancestor (above it their contributions
//! cancel: `(w x (p1 - p2)) . dir = 0` as `dir` is along `p1 - p2`), and
//! only the coordinates a path can touch are cleared and projected. The
//! results equal the dense ones to rounding.

use std::collections::BTreeSet;

use super::moment_arm::{add_moving_terms, segment};
use super::prepare::{MusclePath, PathSet, PreparedKind};
use super::PathWorkspace;
use msk_mechanics::kinematics::Data;
use msk_model::coupling::Coupling;
use msk_model::model::{BodyIndex, CoordIndex, Model};

/// The tree depths and, per path of a [`PathSet`], the coordinates a unit
/// tension can reach; built once per model.
#[derive(Debug, Clone)]
pub struct SparseMomentArms {
    depth: Vec<usize>,
    /// Per path: coordinates cleared before and read by the projection
    /// (joint coordinates below the path's common ancestor, MovingPathPoint
    /// coordinates, and every member of their coupler groups).
    touched: Vec<Vec<CoordIndex>>,
}

impl SparseMomentArms {
    /// Prepare for the paths of `paths` on `model`; `data` supplies the
    /// joint-to-coordinate columns and `coupling` the coupler groups.
    pub fn new(model: &Model, data: &Data, paths: &PathSet, coupling: &Coupling) -> Self {
        let depth: Vec<usize> = (0..model.bodies.len())
            .map(|b| chain(model, b).len())
            .collect();
        let touched = paths
            .paths
            .iter()
            .map(|p| {
                let mut bodies: Vec<BodyIndex> = p.points.iter().map(|q| q.body).collect();
                bodies.extend(p.wraps.iter().map(|w| w.body));
                let mut joints = BTreeSet::new();
                for &a in &bodies {
                    for &b in &bodies {
                        segment_joints(model, &depth, a, b, &mut joints);
                    }
                }
                let mut coords = BTreeSet::new();
                for j in joints {
                    for c in data.joint_columns[j].clone() {
                        coords.insert(data.column_coordinate[c]);
                    }
                }
                for q in &p.points {
                    if let PreparedKind::Moving(axes) = &q.kind {
                        coords.extend(axes.iter().filter_map(|a| a.coordinate()));
                    }
                }
                let direct: Vec<CoordIndex> = coords.iter().copied().collect();
                for k in direct {
                    coords.extend(coupling.coupled(k).map(|(j, _)| j));
                }
                coords.into_iter().collect()
            })
            .collect();
        Self { depth, touched }
    }

    /// Coordinates about which path `index` can have a moment arm before
    /// projection (its joints' and moving points' coordinates, and their
    /// coupler groups).
    pub fn touched(&self, index: usize) -> &[CoordIndex] {
        &self.touched[index]
    }

    /// Moment arms of path `index` (= `path`) about `coords`, into `out`
    /// (same length). Preconditions as for
    /// [`moment_arms`](super::moment_arms): the last
    /// [`evaluate_path`](super::evaluate_path) on `ws` was this path at the
    /// state in `data`, and `coupling` is updated. A coordinate outside
    /// [`SparseMomentArms::touched`] gets 0.
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        &self,
        model: &Model,
        data: &Data,
        index: usize,
        path: &MusclePath,
        coupling: &Coupling,
        ws: &mut PathWorkspace,
        coords: &[CoordIndex],
        out: &mut [f64],
    ) {
        assert_eq!(coords.len(), out.len(), "one output per coordinate");
        let gen = &mut ws.generalized;
        let touched = &self.touched[index];
        for &c in touched {
            gen[c] = 0.0;
        }
        let points = &ws.current;
        let bodies = &ws.current_body;
        let elements = &ws.wrap.elements;
        for i in 1..points.len() {
            let Some((same_body, dir)) = segment(path, points, bodies, elements, i) else {
                continue;
            };
            if !same_body {
                let (mut a, mut b) = (bodies[i - 1], bodies[i]);
                let (pa, pb) = (&points[i - 1], &points[i]);
                while a != b {
                    let (x, p, f) = if self.depth[a] >= self.depth[b] {
                        (&mut a, pa, dir)
                    } else {
                        (&mut b, pb, -dir)
                    };
                    let Some(j) = model.bodies[*x].joint else {
                        // Separate trees (no common ancestor): both ends
                        // reach their roots; nothing left to cancel.
                        break;
                    };
                    let arm = p - data.joint_origin[j];
                    for c in data.joint_columns[j].clone() {
                        let v = data.column_linear[c] + data.column_angular[c].cross(&arm);
                        gen[data.column_coordinate[c]] += v.dot(&f);
                    }
                    *x = model.joints[j].parent_frame.body;
                }
            }
            add_moving_terms(data, path, elements[i - 1], bodies[i - 1], &dir, gen);
            add_moving_terms(data, path, elements[i], bodies[i], &-dir, gen);
        }
        for (o, &k) in out.iter_mut().zip(coords) {
            *o = if touched.binary_search(&k).is_ok() {
                coupling.project(k, gen)
            } else {
                0.0
            };
        }
    }
}

fn chain(model: &Model, mut body: BodyIndex) -> Vec<usize> {
    let mut out = Vec::new();
    while let Some(j) = model.bodies[body].joint {
        out.push(j);
        body = model.joints[j].parent_frame.body;
    }
    out
}

/// Joints between bodies `a` and `b` up to their common ancestor.
fn segment_joints(
    model: &Model,
    depth: &[usize],
    mut a: BodyIndex,
    mut b: BodyIndex,
    into: &mut BTreeSet<usize>,
) {
    while a != b {
        let x = if depth[a] >= depth[b] { &mut a } else { &mut b };
        let Some(j) = model.bodies[*x].joint else {
            return;
        };
        into.insert(j);
        *x = model.joints[j].parent_frame.body;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::{evaluate_path, moment_arms};
    use msk_mechanics::kinematics;
    use msk_test_support::reference::reference_file;

    /// Every muscle of the 520-muscle cyclist (wrapping, conditional
    /// points, 17 spine levels) at a pose away from default: the sparse
    /// moment arms about each touched coordinate equal the dense ones, and
    /// the dense ones vanish about every other coordinate.
    #[test]
    fn cyclist_sparse_moment_arms_equal_dense() {
        let Some(dir) = reference_file(
            "cyclist_sparse_moment_arms_equal_dense",
            "spine-models/fatls_cyclist",
        ) else {
            return;
        };
        let model = msk_model::osim::read(&dir.join("cyclistFullBodyMuscle.osim"))
            .expect("cyclist model")
            .model;
        let n = model.coordinates.len();
        let q: Vec<f64> = model
            .coordinates
            .iter()
            .enumerate()
            .map(|(k, c)| {
                if c.locked {
                    c.default_value
                } else {
                    c.default_value + 0.05 * (k as f64 * 0.7).sin()
                }
            })
            .collect();
        let mut data = Data::new(&model);
        kinematics::update(&model, &mut data, &q, &vec![0.0; n], &vec![0.0; n]);
        let mut coupling = Coupling::new(&model).expect("coupling");
        coupling.update(&q);
        let paths = PathSet::new(&model).expect("paths");
        let sparse = SparseMomentArms::new(&model, &data, &paths, &coupling);
        let mut ws = PathWorkspace::new(&model);
        let mut dense = vec![0.0; n];
        let all: Vec<CoordIndex> = (0..n).collect();
        let mut out = vec![0.0; n];
        let (mut worst, mut largest, mut compared) = (0.0f64, 0.0f64, 0);
        for (i, p) in paths.paths.iter().enumerate() {
            evaluate_path(&model, &data, p, &mut ws);
            moment_arms(&model, &data, p, &coupling, &mut ws, &mut dense);
            sparse.compute(&model, &data, i, p, &coupling, &mut ws, &all, &mut out);
            for k in 0..n {
                if !dense[k].is_finite() {
                    continue;
                }
                worst = worst.max((dense[k] - out[k]).abs());
                largest = largest.max(dense[k].abs());
                compared += 1;
            }
        }
        assert!(compared > 10_000, "{compared} moment arms compared");
        assert!(largest > 0.01, "largest moment arm {largest} m");
        assert!(worst < 1e-12, "sparse and dense differ by {worst} m");
    }
}
