//! `WrapTorus::wrapLine` and `findClosestPoint`
//! (OpenSim/Simulation/Wrap/WrapTorus.cpp): find the point of the torus's
//! central circle closest to the line, put a long cylinder of the inner
//! radius there, tangent to the circle, and wrap over that cylinder.

use super::cylinder::Cylinder;
use super::math::{dsign, normalize_or_zero};
use super::scalar::Real;
use super::{SegmentOptions, WrapOutcome, WrapResult};
use nalgebra::{Matrix3, Vector3};

type V3<T> = Vector3<T>;

/// `CYL_LENGTH` of WrapTorus.cpp.
const CYL_LENGTH: f64 = 10000.0;

/// `WrapTorus::wrapLine`; `out` must be reset. Like OpenSim it returns
/// `Wrapped` whenever a closest point exists, whatever the cylinder said;
/// the path loop then discards wraps without surface points.
pub(crate) fn wrap_line<T: Real>(
    inner_radius: f64,
    outer_radius: f64,
    (axis, sign): (usize, i32),
    p1: &V3<T>,
    p2: &V3<T>,
    single_wrap: bool,
    out: &mut WrapResult<T>,
) -> WrapOutcome {
    out.in_object_frame = true;
    let Some(closest) = find_closest_point(outer_radius, p1, p2, sign, axis) else {
        return WrapOutcome::NoWrap;
    };
    // OpenSim builds the cylinder without finalizing its properties, so its
    // quadrant is the default `_wrapAxis = 0, _wrapSign = 1`, i.e. "+x",
    // the value it also sets: the side facing the torus's centre.
    let cyl = Cylinder {
        radius: inner_radius,
        length: CYL_LENGTH,
        wrap_axis: 0,
        wrap_sign: 1,
    };
    let c = -closest;
    let (x_axis, _) = normalize_or_zero(&c);
    let y_axis = V3::new(T::zero(), T::zero(), -T::one());
    let z_axis = x_axis.cross(&y_axis);
    // Rows are the cylinder's axes in the torus frame: torus -> cylinder.
    let rot = Matrix3::from_rows(&[x_axis.transpose(), y_axis.transpose(), z_axis.transpose()]);
    let origin = rot * c;
    let to_cyl = |p: &V3<T>| rot * p + origin;
    let q1 = to_cyl(p1);
    let q2 = to_cyl(p2);
    // The inner cylinder has no model, so it never takes the
    // visualization-off shortcut, but it shares the path's `singleWrap`.
    let options = SegmentOptions {
        cylinder_single_wrap_fast: false,
        single_wrap,
    };
    let code = cyl.wrap_line(&q1, &q2, options, out);
    if out.in_object_frame && code != WrapOutcome::NoWrap {
        let back = |p: &V3<T>| rot.transpose() * (p - origin);
        out.r1 = back(&out.r1);
        out.r2 = back(&out.r2);
        for p in &mut out.surface_points {
            *p = back(p);
        }
    }
    WrapOutcome::Wrapped
}

/// The residual of `calcCircleResids`: derivative with respect to the
/// distance `u` along the line from `a` towards `b` of the squared distance
/// from the line point to the circle of radius `r` in z = 0.
fn circle_resid<T: Real>(a: &V3<T>, b: &V3<T>, r: f64, u: T) -> T {
    let n = (b - a) / (b - a).norm();
    let c2 = a.dot(&n) * 2.0;
    let c3 = a.x * n.x + a.y * n.y;
    let c4 = n.x * n.x + n.y * n.y;
    let c5 = a.x * a.x + a.y * a.y;
    c2 + u * 2.0 - (c4 * u * 2.0 + c3 * 2.0) * (2.0 * r) / (u * u * c4 + c3 * u * 2.0 + c5).sqrt()
}

/// Root of [`circle_resid`] near u = 0. OpenSim calls MINPACK's `lmdif`
/// (tolerances 1e-4, initial step bound 0.2); this is a Newton iteration
/// with a forward-difference slope and the same initial step bound,
/// converged to 1e-12, so it can differ from OpenSim by lmdif's tolerance.
fn solve_line_parameter<T: Real>(a: &V3<T>, b: &V3<T>, r: f64) -> T {
    let mut u = T::zero();
    let mut bound = 0.2;
    let mut f = circle_resid(a, b, r, u);
    for _ in 0..500 {
        let h = f64::EPSILON.sqrt() * u.re().abs().max(1e-3);
        let slope = (circle_resid(a, b, r, u + h) - f) / h;
        if !slope.is_finite() || slope == 0.0 {
            break;
        }
        let step = (-f / slope).clamp(T::from(-bound), T::from(bound));
        let f_new = circle_resid(a, b, r, u + step);
        if f_new.abs() < f.abs() || !f.is_finite() {
            u += step;
            f = f_new;
            bound *= 2.0;
            if step.re().abs() <= 1e-12 * (1.0 + u.re().abs()) {
                break;
            }
        } else {
            bound *= 0.5;
            if bound < 1e-15 {
                break;
            }
        }
    }
    u
}

/// `WrapTorus::findClosestPoint`: the point of the central circle nearest
/// the line p1-p2, searched from both ends, honouring the quadrant.
fn find_closest_point<T: Real>(
    radius: f64,
    p1: &V3<T>,
    p2: &V3<T>,
    sign: i32,
    axis: usize,
) -> Option<V3<T>> {
    let mag = (p2 - p1).norm();
    let u = solve_line_parameter(p1, p2, radius);
    let a1 = p1 + (p2 - p1) * u / mag;
    let u = solve_line_parameter(p2, p1, radius);
    let a2 = p2 + (p1 - p2) * u / mag;
    let dist = |x: &V3<T>| {
        (x.norm_squared() + radius * radius - (x.x * x.x + x.y * x.y).sqrt() * (2.0 * radius))
            .sqrt()
    };
    let (d1, d2) = (dist(&a1), dist(&a2));
    let first = if sign != 0 {
        let on1 = dsign(a1[axis]) == sign;
        let on2 = dsign(a2[axis]) == sign;
        match (on1, on2) {
            (true, true) => d1 < d2,
            (true, false) => true,
            (false, true) => false,
            (false, false) => return None,
        }
    } else {
        d1 < d2
    };
    let p = if first { a1 } else { a2 };
    let m = (p.x * p.x + p.y * p.y).sqrt();
    Some(V3::new(p.x * radius / m, p.y * radius / m, T::zero()))
}
