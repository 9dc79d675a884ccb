//! Small geometric helpers shared by the wrap shapes, ported from OpenSim's
//! `WrapMath` and `SimmMacros.h`, with the same tolerances so that the shape
//! algorithms take the same branches as OpenSim. Generic over the
//! [`Real`] scalar (values and dual-number derivatives).

use super::scalar::{c, Real};
use nalgebra::{Rotation3, Unit, Vector3};

/// `LINE_EPSILON` of `WrapMath.cpp`.
const LINE_EPSILON: f64 = 0.00001;
/// `ROUNDOFF_ERROR` of `SimmMacros.h`, used by `EQUAL_WITHIN_ERROR`.
pub(crate) const ROUNDOFF_ERROR: f64 = 0.0000000000002;

type V3<T> = Vector3<T>;

/// `DSIGN`: +1 for `x >= 0`, -1 otherwise (so NaN gives -1, as in C++).
#[inline]
pub(crate) fn dsign<T: Real>(x: T) -> i32 {
    if x >= 0.0 {
        1
    } else {
        -1
    }
}

/// `EQUAL_WITHIN_ERROR(a, b)`.
#[inline]
pub(crate) fn equal_within_error<T: Real>(a: T, b: T) -> bool {
    (a - b).abs() <= ROUNDOFF_ERROR
}

/// `WrapMath::NormalizeOrZero`: the unit vector (zero below machine epsilon)
/// and the magnitude. OpenSim multiplies by the reciprocal; so do we.
#[inline]
pub(crate) fn normalize_or_zero<T: Real>(v: &V3<T>) -> (V3<T>, T) {
    let mag = v.norm();
    if mag >= f64::EPSILON {
        (v * (T::one() / mag), mag)
    } else {
        (V3::zeros(), mag)
    }
}

/// The result of [`intersect_lines`]. When the lines are parallel every
/// field is NaN, which is what the uninitialised values of OpenSim's debug
/// build hold; downstream comparisons then fail the way OpenSim's do.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LineIntersection<T: Real> {
    /// Point on the first line closest to the second.
    pub p1: V3<T>,
    /// Its parameter along the first line (0 at `p1`, 1 at `p2`).
    pub s: T,
    /// Point on the second line closest to the first.
    pub p2: V3<T>,
}

/// `WrapMath::IntersectLines`: closest points of the lines p1-p2 and p3-p4.
pub(crate) fn intersect_lines<T: Real>(
    p1: &V3<T>,
    p2: &V3<T>,
    p3: &V3<T>,
    p4: &V3<T>,
) -> LineIntersection<T> {
    let (vec1, mag1) = normalize_or_zero(&(p2 - p1));
    let (vec2, _) = normalize_or_zero(&(p4 - p3));
    let cross = vec1.cross(&vec2);
    let denom = cross.norm_squared();
    if equal_within_error(denom, T::zero()) {
        let nan = V3::repeat(c(f64::NAN));
        return LineIntersection {
            p1: nan,
            s: c(f64::NAN),
            p2: nan,
        };
    }
    let d = p3 - p1;
    let t = det3(&d, &vec1, &cross) / denom;
    let pint2 = p3 + vec2 * t;
    let s = det3(&d, &vec2, &cross) / denom;
    let pint1 = p1 + vec1 * s;
    LineIntersection {
        p1: pint1,
        s: s / mag1,
        p2: pint2,
    }
}

/// Determinant of the 3x3 matrix whose rows are `a`, `b`, `c`.
#[inline]
fn det3<T: Real>(a: &V3<T>, b: &V3<T>, c: &V3<T>) -> T {
    a.dot(&b.cross(c))
}

/// `WrapMath::IntersectLineSegPlane`: intersection of the segment pt1-pt2
/// with the plane `n . x + d = 0`, if it lies on the segment (with slack).
pub(crate) fn intersect_line_seg_plane<T: Real>(
    pt1: &V3<T>,
    pt2: &V3<T>,
    n: &V3<T>,
    d: T,
) -> Option<V3<T>> {
    let vec = pt2 - pt1;
    let dotprod = vec.dot(n);
    if dotprod.abs() < LINE_EPSILON {
        return None;
    }
    let t = (-d - n.dot(pt1)) / dotprod;
    if !(-LINE_EPSILON..=1.0 + LINE_EPSILON).contains(&t.re()) {
        return None;
    }
    Some(pt1 + vec * t)
}

/// `WrapMath::GetClosestPointOnLineToPoint`: the point of the line through
/// `line_pt` along `line` (any length) closest to `pt`, and its parameter in
/// units of `line`.
#[inline]
pub(crate) fn closest_point_on_line<T: Real>(
    pt: &V3<T>,
    line_pt: &V3<T>,
    line: &V3<T>,
) -> (V3<T>, T) {
    let (v1, mag) = normalize_or_zero(&(pt - line_pt));
    let (v2, mag2) = normalize_or_zero(line);
    let t = v1.dot(&v2) * mag;
    (line_pt + v2 * t, t / mag2)
}

/// `WrapMath::CalcDistanceSquaredPointToLine`.
#[inline]
pub(crate) fn distance_squared_point_to_line<T: Real>(
    point: &V3<T>,
    line_pt: &V3<T>,
    line: &V3<T>,
) -> T {
    let to = line_pt - point;
    let n = line / line.norm();
    (to - n * to.dot(&n)).norm_squared()
}

/// Rotation by `angle` about the unit axis `axis` (SimTK's
/// `Rotation(angle, axis)`).
#[inline]
pub(crate) fn rotate_about<T: Real>(axis: &V3<T>, angle: T, v: &V3<T>) -> V3<T> {
    Rotation3::from_axis_angle(&Unit::new_unchecked(*axis), angle) * v
}

#[cfg(test)]
mod tests {
    use super::*;

    type V3 = Vector3<f64>;

    #[test]
    fn skew_lines_closest_points() {
        let r = intersect_lines(
            &V3::new(0.0, 0.0, 0.0),
            &V3::new(2.0, 0.0, 0.0),
            &V3::new(1.0, -1.0, 1.0),
            &V3::new(1.0, 3.0, 1.0),
        );
        assert!((r.p1 - V3::new(1.0, 0.0, 0.0)).norm() < 1e-15);
        assert!((r.p2 - V3::new(1.0, 0.0, 1.0)).norm() < 1e-15);
        assert!((r.s - 0.5).abs() < 1e-15);
    }

    #[test]
    fn parallel_lines_give_nan() {
        let r = intersect_lines(&V3::zeros(), &V3::x(), &V3::y(), &(V3::y() + V3::x()));
        assert!(r.s.is_nan());
        assert_eq!(dsign(r.p1.x), -1);
    }

    #[test]
    fn plane_and_line_helpers() {
        let p = intersect_line_seg_plane(
            &V3::new(0.0, 0.0, -1.0),
            &V3::new(0.0, 0.0, 1.0),
            &V3::z(),
            -0.5,
        );
        assert!((p.unwrap() - V3::new(0.0, 0.0, 0.5)).norm() < 1e-15);
        assert!(intersect_line_seg_plane(&V3::zeros(), &V3::z(), &V3::z(), -2.0).is_none());
        let (c, t) = closest_point_on_line(
            &V3::new(1.0, 1.0, 3.0),
            &V3::zeros(),
            &V3::new(0.0, 0.0, 2.0),
        );
        assert!((c - V3::new(0.0, 0.0, 3.0)).norm() < 1e-15 && (t - 1.5).abs() < 1e-15);
        let d2 = distance_squared_point_to_line(&V3::new(3.0, 4.0, 7.0), &V3::zeros(), &V3::z());
        assert!((d2 - 25.0).abs() < 1e-12);
    }
}
