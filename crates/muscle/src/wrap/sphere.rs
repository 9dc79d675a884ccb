//! `WrapSphere::wrapLine` (OpenSim/Simulation/Wrap/WrapSphere.cpp): a
//! great-circle wrap in the plane through the two points and the centre.

use super::math::{closest_point_on_line, dsign, normalize_or_zero, rotate_about};
use super::scalar::Real;
use super::{WrapOutcome, WrapResult};
use nalgebra::Vector3;
use std::f64::consts::PI;

type V3<T> = Vector3<T>;

/// Surface sampling step of OpenSim (metres).
const SEGMENT_LENGTH: f64 = 0.002;

/// The two tangent-point candidates from `p` in the plane with normal `n`.
fn tangent_candidates<T: Real>(radius: f64, p: &V3<T>, n: &V3<T>) -> (V3<T>, V3<T>) {
    let (y, _) = normalize_or_zero(&(-p));
    let z = n.cross(&y);
    let pm = p.norm();
    let a = (T::from(radius) / pm).asin();
    // Column 1 of ra * ~Rx(+a) and ra * ~Rx(-a), ra = [n y z].
    let k = pm * a.cos();
    let ca = a.cos();
    let sa = a.sin();
    (p + (y * ca - z * sa) * k, p + (y * ca + z * sa) * k)
}

/// `WrapSphere::wrapLine`; `out` must be reset.
pub(crate) fn wrap_line<T: Real>(
    radius: f64,
    axis: usize,
    sign: i32,
    p1: &V3<T>,
    p2: &V3<T>,
    out: &mut WrapResult<T>,
) -> WrapOutcome {
    let mut return_code = WrapOutcome::Wrapped;
    let mut far_side_wrap = false;
    out.in_object_frame = true;

    if p1.norm() < radius || p2.norm() < radius {
        return WrapOutcome::InsideRadius;
    }
    let ri = p1 - p2;
    let mp = -p2;
    let a = ri.dot(&ri);
    let b = mp.dot(&ri) * -2.0;
    let c = mp.dot(&mp) - radius * radius;
    let disc = b * b - a * c * 4.0;
    let no_wrap = |out: &mut WrapResult<T>| {
        out.in_object_frame = false;
        out.length = T::zero();
        WrapOutcome::NoWrap
    };
    if disc < 0.0 {
        return no_wrap(out);
    }
    let l1 = (-b + disc.sqrt()) / (a * 2.0);
    let l2 = (-b - disc.sqrt()) / (a * 2.0);
    if !(l1 > 0.0 && l1 < 1.0 && l2 > 0.0 && l2 < 1.0) || l1 < l2 {
        return no_wrap(out);
    }

    let (p1p2, _) = normalize_or_zero(&ri);
    let (np2, _) = normalize_or_zero(p2);
    let hp2 = p1p2.cross(&np2);
    // A line through (nearly) the centre: OpenSim jumps to the path
    // computation with the previous wrap's tangent points, which are always
    // NaN (see the module notes), so the wrap has NaN length and loses.
    if hp2.norm() >= 0.00001 {
        let (n, _) = normalize_or_zero(&hp2);
        let (r1a, r1b) = tangent_candidates(radius, p1, &n);
        let (r2a, r2b) = tangent_candidates(radius, p2, &n);
        let (r1am, _) = normalize_or_zero(&r1a);
        let (r1bm, _) = normalize_or_zero(&r1b);
        let (r2am, _) = normalize_or_zero(&r2a);
        let (r2bm, _) = normalize_or_zero(&r2b);
        let j1 = r1am.dot(&r2am);
        let j2 = r1am.dot(&r2bm);
        let j3 = r1bm.dot(&r2am);
        let j4 = r1bm.dot(&r2bm);
        let (mut r1, mut r2) = if j1 > j2 && j1 > j3 && j1 > j4 {
            (r1a, r2a)
        } else if j2 > j3 && j2 > j4 {
            (r1a, r2b)
        } else if j3 > j4 {
            (r1b, r2a)
        } else {
            (r1b, r2b)
        };

        if sign != 0 {
            if dsign(p1[axis]) == sign || dsign(p2[axis]) == sign {
                let (mm, tt) = closest_point_on_line(&V3::zeros(), p1, &p1p2);
                // p1p2 points from p2 to p1, and is a unit vector, so `tt`
                // is a distance in metres that OpenSim compares with 1.0.
                let tt = -tt;
                if mm.norm_squared() < radius * radius && tt > 0.0 && tt < 1.0 {
                    return_code = WrapOutcome::MandatoryWrap;
                } else if dsign(p1[axis]) != dsign(p2[axis]) && dsign(mm[axis]) != sign {
                    return_code = WrapOutcome::Wrapped;
                } else {
                    return WrapOutcome::NoWrap;
                }
            }
            if dsign(p1[axis]) != sign || dsign(p2[axis]) != sign {
                let mut wrapaxis = V3::zeros();
                wrapaxis[axis] = T::from(f64::from(sign));
                let (sum_musc, _) = normalize_or_zero(&(-p1 - p2));
                // r11/r22: the candidates not chosen, used by the flip.
                let r11;
                let r22;
                if r1am.dot(&sum_musc) > r1bm.dot(&sum_musc) {
                    r1 = r1a;
                    r11 = r1b;
                } else {
                    r1 = r1b;
                    r11 = r1a;
                }
                if r2am.dot(&sum_musc) > r2bm.dot(&sum_musc) {
                    r2 = r2a;
                    r22 = r2b;
                } else {
                    r2 = r2b;
                    r22 = r2a;
                }
                let (sum_musc, _) = normalize_or_zero(&((r1 - p1) + (r2 - p2)));
                if sum_musc.dot(&wrapaxis) < 0.0 {
                    r1 = r11;
                    r2 = r22;
                }
                let sum_musc = (r1 - p1) + (r2 - p2);
                let sum_r = r1 + r2;
                if sum_r.dot(&sum_musc) < 0.0 {
                    far_side_wrap = true;
                }
            }
        }
        out.r1 = r1;
        out.r2 = r2;
    }

    let (r1n, _) = normalize_or_zero(&out.r1);
    let (r2n, _) = normalize_or_zero(&out.r2);
    let mut angle = r1n.dot(&r2n).acos();
    if far_side_wrap {
        // OpenSim's sign: a far-side wrap has a negative length.
        angle -= 2.0 * PI;
    }
    out.length = angle * radius;
    let (axis3, _) = normalize_or_zero(&r1n.cross(&r2n));

    // OpenSim's point count; the interior points are placed on the great
    // circle itself (OpenSim's display points use the angle in degrees and
    // the inverse rotation, a display-only bug not reproduced).
    let n = ((out.length.re() / SEGMENT_LENGTH) as i64).max(1);
    out.surface_points.push(out.r1);
    let r1m = out.r1;
    for i in 0..(n - 2).max(0) {
        let wangle = angle * (i + 1) as f64 / (n - 1) as f64;
        out.surface_points.push(rotate_about(&axis3, wangle, &r1m));
    }
    out.surface_points.push(out.r2);
    return_code
}
