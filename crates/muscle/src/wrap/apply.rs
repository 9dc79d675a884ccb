//! The path-level wrapping loop: `GeometryPath::applyWrapObjects`,
//! `calcPathLengthChange` and `calcLengthAfterPathComputation`
//! (OpenSim/Simulation/Model/GeometryPath.cpp), on plain arrays of ground
//! positions and poses so that it needs no kinematics. Generic over the
//! [`Real`] scalar: with dual numbers seeded by the points' and poses'
//! velocities it gives the exact derivative of OpenSim's length function
//! (branches, passes and stale tangent points included).

use super::{wrap_segment, Quadrant, Real, SegmentOptions, WrapMethod, WrapOutcome, WrapResult};
use msk_model::model::WrapShape;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

type V3<T = f64> = Vector3<T>;

/// OpenSim stops iterating over several wrap objects once the path length
/// changes by less than this (metres).
const LENGTH_CONVERGENCE: f64 = 0.0005;
/// Passes over the wraps when a path has two or more.
const MAX_ITERATIONS: usize = 8;

/// The pose of a wrap object in its body: `xyz_body_rotation` (body-fixed
/// X-Y-Z, so R = Rx Ry Rz) and `translation`, as
/// `WrapObject::extendFinalizeFromProperties` builds `_pose`.
pub fn body_fixed_xyz_pose(xyz_body_rotation: &V3, translation: &V3) -> Isometry3<f64> {
    let r = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), xyz_body_rotation.x)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), xyz_body_rotation.y)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), xyz_body_rotation.z);
    Isometry3::from_parts(Translation3::from(*translation), r)
}

/// One `PathWrap` of a path with its wrap object, posed for this
/// evaluation.
#[derive(Debug, Clone, Copy)]
pub struct PathWrapSpec<'a, T: Real = f64> {
    /// Identity of the wrap object (e.g. its `WrapIndex`): wrap points of
    /// two `PathWrap`s on the same object count as one object, as OpenSim
    /// compares `WrapObject` pointers.
    pub object: usize,
    /// The shape.
    pub shape: &'a WrapShape,
    /// Its quadrant.
    pub quadrant: Quadrant,
    /// The PathWrap's method.
    pub method: WrapMethod,
    /// The object's `active` flag.
    pub active: bool,
    /// The PathWrap's 1-based `range` (values below 1 mean first/last).
    pub range: [i32; 2],
    /// Pose of the object's body (frame) in ground.
    pub body_to_ground: Isometry3<T>,
    /// Pose of the object in its body ([`body_fixed_xyz_pose`]).
    pub object_in_body: Isometry3<T>,
}

impl<T: Real> PathWrapSpec<'_, T> {
    fn ground_to_object(&self, p: &V3<T>) -> V3<T> {
        let pb = self.body_to_ground.inverse_transform_point(&(*p).into());
        self.object_in_body.inverse_transform_point(&pb).coords
    }

    /// Ground position of a point of a [`WrapResult`] of this wrap.
    pub fn result_point_to_ground(&self, result: &WrapResult<T>, p: &V3<T>) -> V3<T> {
        let pb = if result.in_object_frame {
            self.object_in_body.transform_point(&(*p).into())
        } else {
            (*p).into()
        };
        self.body_to_ground.transform_point(&pb).coords
    }
}

/// An element of the wrapped path (OpenSim's current path array).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathElement {
    /// An active path point: index into the path's points.
    Point(usize),
    /// First tangent point of a wrap: index into the path's wraps.
    WrapStart(usize),
    /// Second tangent point; the segment from `WrapStart` to it lies on
    /// the surface.
    WrapEnd(usize),
}

/// Options of the path loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ApplyOptions {
    /// OpenSim's `ModelDisplayHints::isVisualizationEnabled()` (true unless
    /// a program disabled it, as Moco does). When false and the path has a
    /// single wrap, a cylinder samples only its two tangent points (the
    /// length is unchanged).
    pub visualization_enabled: bool,
    /// Compute a consistent tangent path instead of OpenSim's: refine the
    /// tangent points of a cylinder that is a path's only wrap
    /// (`_adjust_tangent_point`, which OpenSim 4.4 and later skip for
    /// `singleWrap` but do with several wraps), and measure the length
    /// with the current tangent points rather than OpenSim's stale ones
    /// (see [`WrapWorkspace::apply`]). Off by default, so that lengths match
    /// OpenSim. On, the length is stationary in the tangent points and
    /// unit-tension moment arms equal -dL/dq (the finite-difference tests
    /// use it); off, as in OpenSim, a steep path over a lone cylinder can
    /// differ from -dL/dq by centimetres (cyclist TR3_l: 2.5e-2 m) and a
    /// path over two wraps by millimetres (cyclist gasmed_r: 3.4e-3 m).
    pub consistent_tangents: bool,
}

impl Default for ApplyOptions {
    fn default() -> Self {
        Self {
            visualization_enabled: true,
            consistent_tangents: false,
        }
    }
}

/// Workspace and result of [`WrapWorkspace::apply`]; reuse it across
/// evaluations so that no allocation happens once it has grown.
#[derive(Debug, Clone)]
pub struct WrapWorkspace<T: Real = f64> {
    /// The wrapped path, origin to insertion.
    pub elements: Vec<PathElement>,
    /// Ground positions of `elements`.
    pub positions: Vec<V3<T>>,
    /// Per wrap: the wrap in use (in the object's frame); meaningful only
    /// where `wrapped` is true.
    pub results: Vec<WrapResult<T>>,
    /// Per wrap: whether its points are in the path.
    pub wrapped: Vec<bool>,
    /// Total path length.
    pub length: T,
    /// Per wrap: the ground positions of its two tangent points as OpenSim's
    /// `Point::getLocationInGround` cache holds them (see [`Self::apply`]).
    ground_cache: Vec<[Option<V3<T>>; 2]>,
    /// Whether [`Self::ground_for_length`] uses `ground_cache`.
    stale_ground: bool,
    candidate: WrapResult<T>,
    best: WrapResult<T>,
    /// Results parked by paths with fewer wraps (see [`Self::apply`]).
    spare: Vec<WrapResult<T>>,
    order: Vec<usize>,
    codes: Vec<WrapOutcome>,
}

impl<T: Real> Default for WrapWorkspace<T> {
    fn default() -> Self {
        Self {
            elements: Vec::new(),
            positions: Vec::new(),
            results: Vec::new(),
            wrapped: Vec::new(),
            length: T::zero(),
            ground_cache: Vec::new(),
            stale_ground: false,
            candidate: WrapResult::default(),
            best: WrapResult::default(),
            spare: Vec::new(),
            order: Vec::new(),
            codes: Vec::new(),
        }
    }
}

impl<T: Real> WrapWorkspace<T> {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }

    /// Apply `wraps` in order to the path whose points (all of them, in
    /// PathPointSet order, in ground) are `points`, of which `active` are
    /// present, exactly as `GeometryPath::applyWrapObjects`; then compute the
    /// length as `calcLengthAfterPathComputation`. Returns the length.
    ///
    /// OpenSim quirk kept: a tangent point's ground position, once asked
    /// for (`Point::getLocationInGround`, by `calcPathLengthChange` or
    /// `calcLengthAfterPathComputation`), is cached for the rest of the
    /// evaluation, because `PathWrapPoint::setLocation` does not invalidate
    /// that cache. With two or more wraps, later passes move the tangent
    /// points but the straight segments of the length (and the convergence
    /// test) still use the positions first asked for. The wraps themselves
    /// are computed from the current points (`wrapPathSegment` reads the
    /// local location), and so are `positions`.
    pub fn apply(
        &mut self,
        points: &[V3<T>],
        active: &[bool],
        wraps: &[PathWrapSpec<'_, T>],
        options: &ApplyOptions,
    ) -> T {
        let n = points.len().min(active.len());
        let nw = wraps.len();
        self.elements.clear();
        self.positions.clear();
        for (k, p) in points.iter().enumerate().take(n) {
            if active[k] {
                self.elements.push(PathElement::Point(k));
                self.positions.push(*p);
            }
        }
        // Paths with fewer wraps park the extra results (and their point
        // buffers) instead of dropping them, so that alternating paths do
        // not reallocate surface points every evaluation.
        while self.results.len() > nw {
            if let Some(r) = self.results.pop() {
                self.spare.push(r);
            }
        }
        while self.results.len() < nw {
            self.results.push(self.spare.pop().unwrap_or_default());
        }
        self.wrapped.clear();
        self.wrapped.resize(nw, false);
        self.stale_ground = !options.consistent_tangents;
        self.ground_cache.clear();
        self.ground_cache.resize(nw, [None, None]);
        if nw == 0 || n == 0 {
            self.length = self.calc_length(wraps);
            return self.length;
        }
        self.order.clear();
        self.order.extend(0..nw);
        self.codes.clear();
        self.codes.resize(nw, WrapOutcome::NoWrap);
        let seg_opts = SegmentOptions {
            cylinder_single_wrap_fast: !options.visualization_enabled && nw == 1,
            single_wrap: nw == 1 && !options.consistent_tangents,
        };
        let max_iterations = if nw < 2 { 1 } else { MAX_ITERATIONS };
        let mut last_length = f64::INFINITY;

        'passes: for kk in 0..max_iterations {
            for i in 0..nw {
                self.codes[i] = WrapOutcome::NoWrap;
                let w = self.order[i];
                let ws = &wraps[w];
                self.best.surface_points.clear();
                let mut best_end = 0;
                let mut min_change = f64::INFINITY;
                self.remove_wrap(w);
                self.wrapped[w] = false;
                if !ws.active {
                    continue;
                }
                // The range indexes all path points, active or not; find the
                // first and last active ones within it.
                let wrap_start = if ws.range[0] < 1 {
                    0
                } else {
                    (ws.range[0] - 1) as usize
                };
                let wrap_end = if ws.range[1] < 1 {
                    n - 1
                } else {
                    ((ws.range[1] - 1) as usize).min(n - 1)
                };
                let Some(jfwd) = (wrap_start..=wrap_end).find(|&j| active[j]) else {
                    break 'passes;
                };
                let Some(jrev) = (wrap_start..=wrap_end).rev().find(|&j| active[j]) else {
                    break 'passes;
                };
                let start = self
                    .elements
                    .iter()
                    .position(|e| *e == PathElement::Point(jfwd));
                let end = self
                    .elements
                    .iter()
                    .position(|e| *e == PathElement::Point(jrev));
                let (Some(start), Some(end)) = (start, end) else {
                    break 'passes;
                };
                for pt1 in start..end {
                    let pt2 = pt1 + 1;
                    let o1 = object_of(&self.elements[pt1], wraps);
                    let o2 = object_of(&self.elements[pt2], wraps);
                    if o1.is_some() && o2.is_some() && o1 == o2 {
                        continue;
                    }
                    let p1 = ws.ground_to_object(&self.positions[pt1]);
                    let p2 = ws.ground_to_object(&self.positions[pt2]);
                    let code = wrap_segment(
                        ws.shape,
                        ws.quadrant,
                        ws.method,
                        p1,
                        p2,
                        seg_opts,
                        &mut self.candidate,
                    );
                    self.codes[i] = code;
                    match code {
                        WrapOutcome::MandatoryWrap => {
                            std::mem::swap(&mut self.best, &mut self.candidate);
                            best_end = pt2;
                            break;
                        }
                        WrapOutcome::Wrapped => {
                            let change = self.length_change(ws, pt1, pt2).re();
                            // NaN changes (degenerate wraps) never win, as in C++.
                            if change < min_change {
                                std::mem::swap(&mut self.best, &mut self.candidate);
                                best_end = pt2;
                                min_change = change;
                            }
                        }
                        _ => {}
                    }
                }
                if !self.best.surface_points.is_empty() {
                    self.results[w].copy_from(&self.best);
                    self.wrapped[w] = true;
                    let r1 = ws.result_point_to_ground(&self.best, &self.best.r1);
                    let r2 = ws.result_point_to_ground(&self.best, &self.best.r2);
                    self.elements.insert(best_end, PathElement::WrapStart(w));
                    self.positions.insert(best_end, r1);
                    self.elements.insert(best_end + 1, PathElement::WrapEnd(w));
                    self.positions.insert(best_end + 1, r2);
                }
            }
            let length = self.calc_length(wraps).re();
            if (length - last_length).abs() < LENGTH_CONVERGENCE {
                break;
            }
            last_length = length;
            if kk == 0
                && nw > 1
                && self.codes[0] == WrapOutcome::NoWrap
                && self.codes[1] == WrapOutcome::InsideRadius
            {
                // OpenSim swaps the first two wraps and removes the points
                // of PathWrap 0 (by index, not by order).
                self.order[0] = 1;
                self.order[1] = 0;
                self.remove_wrap(0);
                self.wrapped[0] = false;
            }
        }
        self.length = self.calc_length(wraps);
        self.length
    }

    /// The whole path in ground with each wrap's surface points in place:
    /// path points, r1, the surface samples, r2 (exact repeats dropped).
    pub fn point_sequence(&self, wraps: &[PathWrapSpec<'_, T>], out: &mut Vec<V3<T>>) {
        out.clear();
        let push = |out: &mut Vec<V3<T>>, p: V3<T>| {
            if out.last() != Some(&p) {
                out.push(p);
            }
        };
        for (e, p) in self.elements.iter().zip(&self.positions) {
            if let PathElement::WrapEnd(w) = *e {
                let r = &self.results[w];
                for s in &r.surface_points {
                    push(out, wraps[w].result_point_to_ground(r, s));
                }
            }
            push(out, *p);
        }
    }

    /// Remove wrap `w`'s two points from the path, if present.
    fn remove_wrap(&mut self, w: usize) {
        if let Some(j) = self
            .elements
            .iter()
            .position(|e| *e == PathElement::WrapStart(w))
        {
            let k = (j + 2).min(self.elements.len());
            self.elements.drain(j..k);
            self.positions.drain(j..k);
        }
    }

    /// `calcPathLengthChange` for the candidate wrap of segment pt1-pt2.
    fn length_change(&mut self, ws: &PathWrapSpec<'_, T>, pt1: usize, pt2: usize) -> T {
        let a = self.ground_for_length(pt1);
        let b = self.ground_for_length(pt2);
        let c = &self.candidate;
        let r1 = ws.result_point_to_ground(c, &c.r1);
        let r2 = ws.result_point_to_ground(c, &c.r2);
        let wrap_length = (a - r1).norm() + c.length + (b - r2).norm();
        wrap_length - (a - b).norm()
    }

    /// `calcLengthAfterPathComputation`: straight segments, except that a
    /// segment between two wrap points of one object contributes the wrap
    /// length stored on its second point (zero on a first tangent point).
    fn calc_length(&mut self, wraps: &[PathWrapSpec<'_, T>]) -> T {
        let mut length = T::zero();
        let Some(mut g1) = (!self.elements.is_empty()).then(|| self.ground_for_length(0)) else {
            return T::zero();
        };
        for k in 1..self.elements.len() {
            // Every point's ground position is asked for, as in C++.
            let g2 = self.ground_for_length(k);
            let (e1, e2) = (&self.elements[k - 1], &self.elements[k]);
            let o1 = object_of(e1, wraps);
            let o2 = object_of(e2, wraps);
            if o1.is_some() && o1 == o2 {
                if let PathElement::WrapEnd(w) = *e2 {
                    length += self.results[w].length;
                }
            } else {
                length += (g1 - g2).norm();
            }
            g1 = g2;
        }
        length
    }

    /// `getLocationInGround` of path element `k`: a path point's position,
    /// or a tangent point's position when first asked for in this
    /// evaluation (OpenSim's stale cache, see [`Self::apply`]).
    fn ground_for_length(&mut self, k: usize) -> V3<T> {
        let (w, end) = match self.elements[k] {
            _ if !self.stale_ground => return self.positions[k],
            PathElement::Point(_) => return self.positions[k],
            PathElement::WrapStart(w) => (w, 0),
            PathElement::WrapEnd(w) => (w, 1),
        };
        *self.ground_cache[w][end].get_or_insert(self.positions[k])
    }
}

fn object_of<T: Real>(e: &PathElement, wraps: &[PathWrapSpec<'_, T>]) -> Option<usize> {
    match *e {
        PathElement::Point(_) => None,
        PathElement::WrapStart(w) | PathElement::WrapEnd(w) => Some(wraps[w].object),
    }
}
