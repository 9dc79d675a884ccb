//! `WrapCylinder::wrapLine`, `_make_spiral_path` and `_adjust_tangent_point`
//! (OpenSim/Simulation/Wrap/WrapCylinder.cpp). The cylinder's axis is the
//! local z axis, centred on the origin, of finite `length` only in that a
//! wrap whose two tangent points both lie beyond the ends is dropped.

use super::math::{
    closest_point_on_line, distance_squared_point_to_line, dsign, intersect_line_seg_plane,
    intersect_lines, normalize_or_zero, rotate_about,
};
use super::scalar::Real;
use super::{SegmentOptions, WrapOutcome, WrapResult};
use nalgebra::Vector3;
use std::f64::consts::PI;

type V3<T> = Vector3<T>;

/// `MAX_ITERATIONS` of the tangent-point adjustment.
const MAX_ITERATIONS: usize = 100;
/// `TANGENCY_THRESHOLD`: 0.1 degree.
const TANGENCY_THRESHOLD: f64 = 0.1 * PI / 180.0;
/// Surface sampling step of OpenSim (metres).
const SEGMENT_LENGTH: f64 = 0.002;

/// A cylinder with OpenSim's quadrant constraint (`_wrapAxis`, `_wrapSign`).
pub(crate) struct Cylinder {
    pub radius: f64,
    pub length: f64,
    pub wrap_axis: usize,
    pub wrap_sign: i32,
}

/// `p0` and `dn` of WrapCylinder.cpp: a point on the axis and its direction.
fn p0<T: Real>() -> V3<T> {
    V3::new(T::zero(), T::zero(), -T::one())
}
fn dn<T: Real>() -> V3<T> {
    V3::z()
}

/// The two tangent-point candidates from `p` (outside the cylinder) and the
/// closest axis point `pa`, with the distance |p - pa|.
fn tangent_candidates<T: Real>(radius: f64, p: &V3<T>) -> (V3<T>, V3<T>, V3<T>, T) {
    let (pa, _) = closest_point_on_line(p, &p0(), &dn());
    let (vv, p_dist) = normalize_or_zero(&(p - pa));
    let sin_theta = T::from(radius) / p_dist;
    let dist = sin_theta * radius;
    let pp = pa + vv * dist;
    let dist = (-(dist * dist) + radius * radius).sqrt();
    let uu = dn::<T>().cross(&vv);
    (pa, pp + uu * dist, pp - uu * dist, p_dist)
}

fn angle_between<T: Real>(a: &V3<T>, b: &V3<T>) -> T {
    (a.dot(b) / (a.norm() * b.norm())).acos()
}

impl Cylinder {
    /// `WrapCylinder::wrapLine` (see [`SegmentOptions`] for OpenSim's
    /// single-wrap variants). `out` must be reset.
    pub fn wrap_line<T: Real>(
        &self,
        p1: &V3<T>,
        p2: &V3<T>,
        options: SegmentOptions,
        out: &mut WrapResult<T>,
    ) -> WrapOutcome {
        let radius = self.radius;
        let r_squared = radius * radius;
        let axis = self.wrap_axis;
        let sign = self.wrap_sign;
        let constrained = sign != 0;
        let mut return_code = WrapOutcome::Wrapped;
        let mut far_side_wrap = false;
        let mut long_wrap = false;
        out.in_object_frame = false;
        out.length = T::zero();

        if distance_squared_point_to_line(p1, &p0(), &dn()) < r_squared
            || distance_squared_point_to_line(p2, &p0(), &dn()) < r_squared
        {
            return WrapOutcome::InsideRadius;
        }

        // Closest approach of the segment to the cylinder's axis segment.
        let cyl_start = V3::new(T::zero(), T::zero(), T::from(-0.5 * self.length));
        let cyl_end = V3::new(T::zero(), T::zero(), T::from(0.5 * self.length));
        let li = intersect_lines(p1, p2, &cyl_start, &cyl_end);
        let (near12, t12, near00) = (li.p1, li.s, li.p2);
        let intersects = (near12 - near00).norm_squared() < r_squared && t12 > 0.0 && t12 < 1.0;

        if !constrained {
            if intersects {
                return_code = WrapOutcome::MandatoryWrap;
            } else {
                return WrapOutcome::NoWrap;
            }
        }

        let (p11, r1a, r1b, p11_dist) = tangent_candidates(radius, p1);
        let (p22, r2a, r2b, p22_dist) = tangent_candidates(radius, p2);

        if constrained {
            let on = |v: &V3<T>| dsign(v[axis]) == sign;
            if on(p1) || on(p2) {
                if intersects {
                    return_code = WrapOutcome::MandatoryWrap;
                } else if dsign(p1[axis]) != dsign(p2[axis]) && dsign(near12[axis]) != sign {
                    return_code = WrapOutcome::Wrapped;
                } else {
                    return WrapOutcome::NoWrap;
                }
            }
            let alpha = angle_between(&(r1a - p11), &(r2b - p22));
            let beta = angle_between(&(r1b - p11), &(r2a - p22));
            // Which candidates lie on the active side; r2 decides when r1a
            // and r1b agree (WrapCylinder.cpp, the four-way branch).
            let a_b = |out: &mut WrapResult<T>, far_if_alpha_gt: bool| {
                out.r1 = r1a;
                out.r2 = r2b;
                if alpha > beta {
                    far_if_alpha_gt
                } else {
                    !far_if_alpha_gt
                }
            };
            let b_a = |out: &mut WrapResult<T>, far_if_alpha_gt: bool| {
                out.r1 = r1b;
                out.r2 = r2a;
                if alpha > beta {
                    far_if_alpha_gt
                } else {
                    !far_if_alpha_gt
                }
            };
            if on(&r1a) && on(&r1b) {
                far_side_wrap = if on(&r2a) {
                    b_a(out, false)
                } else {
                    a_b(out, true)
                };
            } else if on(&r1a) && !on(&r1b) {
                far_side_wrap = a_b(out, true);
            } else if (!on(&r1a) && on(&r1b)) || on(&r2a) {
                // OpenSim's third branch, and the fourth with r2a active.
                far_side_wrap = b_a(out, false);
            } else if on(&r2b) {
                far_side_wrap = a_b(out, true);
            } else {
                // None of the four candidates is on the active side.
                if alpha > beta {
                    out.r1 = r1a;
                    out.r2 = r2b;
                } else {
                    out.r1 = r1b;
                    out.r2 = r2a;
                }
                far_side_wrap = true;
            }
            let sum_musc = (out.r1 - p1) + (out.r2 - p2);
            let sum_r = (out.r1 - p11) + (out.r2 - p22);
            if sum_r.dot(&sum_musc) < 0.0 {
                long_wrap = true;
            }
        } else {
            let (r1am, _) = normalize_or_zero(&(r1a - p11));
            let (r1bm, _) = normalize_or_zero(&(r1b - p11));
            let (r2am, _) = normalize_or_zero(&(r2a - p22));
            let (r2bm, _) = normalize_or_zero(&(r2b - p22));
            let dot1 = r1am.dot(&r2am);
            let dot2 = r1am.dot(&r2bm);
            let dot3 = r1bm.dot(&r2am);
            let dot4 = r1bm.dot(&r2bm);
            let (a, b) = if dot1 > dot2 && dot1 > dot3 && dot1 > dot4 {
                (r1a, r2a)
            } else if dot2 > dot3 && dot2 > dot4 {
                (r1a, r2b)
            } else if dot3 > dot4 {
                (r1b, r2a)
            } else {
                (r1b, r2b)
            };
            out.r1 = a;
            out.r2 = b;
        }

        // Apex of the wrap: bisect the radial directions of r1 and r2 and
        // find the axis point in proportion to the points' distances.
        let t = p11_dist / (p11_dist + p22_dist);
        let mpt = p1 + (p2 - p1) * t;
        let (axispt, _) = closest_point_on_line(&mpt, &p0(), &dn());
        let (l1, _) = normalize_or_zero(&(p1 - axispt));
        let (l2, _) = normalize_or_zero(&(p2 - axispt));
        let c = l1.cross(&l2);
        let (plane_normal, _) = normalize_or_zero(&(c / c.norm()));
        let (vert1, _) = normalize_or_zero(&dn().cross(&plane_normal));
        let (vert2, _) = normalize_or_zero(&plane_normal.cross(&dn()));
        let apex1 = axispt + vert1 * T::from(radius);
        let apex2 = axispt + vert2 * T::from(radius);
        let dist1 = (mpt - apex1).norm_squared();
        let dist2 = (mpt - apex2).norm_squared();
        let apex = if (dist1 < dist2) != far_side_wrap {
            apex1
        } else {
            apex2
        };

        // Slide r1/r2 along their lines of tangency to the plane through
        // p1, p2 and the apex.
        let (uu, _) = normalize_or_zero(&(p1 - apex));
        let (vv, _) = normalize_or_zero(&(p2 - apex));
        let c = uu.cross(&vv);
        let plane_normal = c / c.norm();
        let d = -p1.dot(&plane_normal);
        let ten_dn = dn::<T>() * T::from(10.0);
        let r1p =
            intersect_line_seg_plane(&(out.r1 - ten_dn), &(out.r1 + ten_dn), &plane_normal, d);
        let r2p =
            intersect_line_seg_plane(&(out.r2 - ten_dn), &(out.r2 + ten_dn), &plane_normal, d);
        // OpenSim passes the point p22 as the line's direction (not
        // p22 - p11); both lie on the z axis, so this is the axis unless
        // p22 is the origin, where the "closest point" degenerates to p11.
        if let Some(r1p) = r1p {
            let (q, _) = closest_point_on_line(&r1p, &p11, &p22);
            if (q - p22).norm_squared() < (p11 - p22).norm_squared() {
                out.r1 = r1p;
            }
        }
        if let Some(r2p) = r2p {
            let (q, _) = closest_point_on_line(&r2p, &p11, &p22);
            if (q - p11).norm_squared() < (p22 - p11).norm_squared() {
                out.r2 = r2p;
            }
        }

        let half = self.length / 2.0;
        let (z1, z2) = (out.r1.z.re(), out.r2.z.re());
        if (z1 < -half || z1 > half) && (z2 < -half || z2 > half) {
            return WrapOutcome::NoWrap;
        }

        self.make_spiral_path(p1, p2, long_wrap, options, out);
        out.in_object_frame = true;
        return_code
    }

    /// `_make_spiral_path`: the helix from r1 to r2, adjusting r1/r2 (on
    /// paths with several wraps) until the straight segments are tangent to
    /// it within 0.1 degree.
    fn make_spiral_path<T: Real>(
        &self,
        p1: &V3<T>,
        p2: &V3<T>,
        far_side_wrap: bool,
        options: SegmentOptions,
        out: &mut WrapResult<T>,
    ) {
        let sense = if far_side_wrap { -1.0 } else { 1.0 };
        let mut iterations = 0;
        'restart: loop {
            out.surface_points.clear();
            let (r1a, _) = closest_point_on_line(&out.r1, &p0(), &dn());
            let (r2a, _) = closest_point_on_line(&out.r2, &p0(), &dn());
            let axial_dist = (r2a - r1a).dot(&dn());
            let uu = out.r1 - r1a;
            let vv = out.r2 - r2a;
            let mut theta = uu.cross(&vv).dot(&dn()).atan2(uu.dot(&vv));
            if far_side_wrap {
                theta = -theta + 2.0 * PI;
            }
            let x = theta * self.radius;
            out.length = (x * x + axial_dist * axial_dist).sqrt();
            // OpenSim's `CalcSpiralWrapPoint` reads r1 by reference: after
            // r1 is adjusted below, the point for r2 rotates the new r1.
            let spiral = |r1: &V3<T>, t: f64| {
                rotate_about(&dn(), theta * (sense * t), r1) + dn::<T>() * (axial_dist * t)
            };

            if options.cylinder_single_wrap_fast {
                out.surface_points.push(spiral(&out.r1, 0.0));
                out.surface_points.push(spiral(&out.r1, 1.0));
                return;
            }
            let n = ((out.length.re() / SEGMENT_LENGTH) as i64).max(1);
            for i in 0..n {
                let t = i as f64 / n as f64;
                let wrap_pt = spiral(&out.r1, t);
                if i == 1 && iterations < MAX_ITERATIONS && !options.single_wrap {
                    let adj1 = adjust_tangent_point(p1, &mut out.r1, &wrap_pt);
                    let w2 = spiral(&out.r1, 1.0 - t);
                    let adj2 = adjust_tangent_point(p2, &mut out.r2, &w2);
                    if adj1 || adj2 {
                        iterations += 1;
                        continue 'restart;
                    }
                }
                out.surface_points.push(wrap_pt);
            }
            return;
        }
    }
}

/// `_adjust_tangent_point`: if the line pt1-r1 and the first helix chord
/// r1-w1 make angles with the axis that differ by more than the threshold,
/// move r1 1.5 times towards the intersection of pt1-w1 with r1's generator.
fn adjust_tangent_point<T: Real>(pt1: &V3<T>, r1: &mut V3<T>, w1: &V3<T>) -> bool {
    let (pr_vec, _) = normalize_or_zero(&(*r1 - pt1));
    let (rw_vec, _) = normalize_or_zero(&(w1 - *r1));
    let alpha = pr_vec.dot(&dn()).acos();
    let omega = rw_vec.dot(&dn()).acos();
    if (alpha - omega).abs() > TANGENCY_THRESHOLD {
        let (p1a, _) = closest_point_on_line(pt1, r1, &dn());
        let (w1a, _) = closest_point_on_line(w1, r1, &dn());
        let li = intersect_lines(pt1, w1, &p1a, &w1a);
        *r1 += (li.p2 - *r1) * T::from(1.5);
        true
    } else {
        false
    }
}
