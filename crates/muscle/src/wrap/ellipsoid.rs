//! `WrapEllipsoid::wrapLine` and its helpers `calcTangentPoint`,
//! `CalcDistanceOnEllipsoid`, `findClosestPoint` and `closestPointToEllipse`
//! (OpenSim/Simulation/Wrap/WrapEllipsoid.cpp).
//!
//! The wrap lies in a plane through both points and a point `c1` on the
//! surface (chosen by the `midpoint`, `axial` or `hybrid` method); the
//! tangent points are found by a damped Gauss-Newton iteration in that
//! plane and the length is the sum of up to 499 chords of the plane's
//! elliptical section. All work is done in coordinates scaled by
//! `3 / (a + b + c)`, as OpenSim does.

use super::math::{dsign, equal_within_error, normalize_or_zero};
use super::scalar::Real;
use super::{WrapMethod, WrapOutcome, WrapResult};
use nalgebra::{Matrix4, Vector3, Vector4};
use std::f64::consts::PI;

type V3<T> = Vector3<T>;

const ELLIPSOID_TINY: f64 = 0.00000001;
const MU_BLEND_MIN: f64 = 0.7073;
const MU_BLEND_MAX: f64 = 0.9;
const NUM_FAN_SAMPLES: usize = 300;
const SV_BOUNDARY_BLEND: f64 = 0.3;
/// `desiredSegLength` of `CalcDistanceOnEllipsoid` (metres).
const DESIRED_SEG_LENGTH: f64 = 0.001;
/// Cap on the number of chords (`s[500][3]`).
const MAX_SEGMENTS: usize = 499;

/// `WrapEllipsoid::wrapLine`; `out` must be reset.
pub(crate) fn wrap_line<T: Real>(
    dims: &V3<f64>,
    axis: usize,
    sign: i32,
    method: WrapMethod,
    p1_in: &V3<T>,
    p2_in: &V3<T>,
    out: &mut WrapResult<T>,
) -> WrapOutcome {
    let mut fan_weight = T::from(f64::NEG_INFINITY);
    let mut far_side_wrap = false;
    out.in_object_frame = true;
    let factor = 3.0 / dims.sum();
    let tf = T::from(factor);
    let p1 = p1_in * tf;
    let p2 = p2_in * tf;
    let m = V3::<T>::zeros();
    let a_f = dims * factor;
    let a: V3<T> = a_f.map(T::from);

    let mut p1e = -T::one();
    let mut p2e = -T::one();
    for i in 0..3 {
        p1e += ((p1[i] - m[i]) / a[i]).powi(2);
        p2e += ((p2[i] - m[i]) / a[i]).powi(2);
    }
    // The early exits leave NaN tangent points (see the module notes).
    let early = |out: &mut WrapResult<T>, code| {
        out.in_object_frame = false;
        out.length = T::zero();
        out.r1 /= tf;
        out.r2 /= tf;
        code
    };
    if p1e < -0.0001 || p2e < -0.0001 {
        return early(out, WrapOutcome::InsideRadius);
    }
    let p1p2 = p1 - p2;
    let (p1m, _) = normalize_or_zero(&(p1 - m));
    let (p2m, _) = normalize_or_zero(&(p2 - m));
    let ppm = p1m.dot(&p2m) - 1.0;
    if ppm.abs() < 0.0001 {
        return early(out, WrapOutcome::NoWrap);
    }
    let f1 = p1p2.component_div(&a);
    let f2 = (p2 - m).component_div(&a);
    let aa = f1.dot(&f1);
    let bb = f1.dot(&f2) * 2.0;
    let cc = f2.dot(&f2) - 1.0;
    let disc = bb * bb - aa * cc * 4.0;
    if disc < 0.0 {
        return early(out, WrapOutcome::NoWrap);
    }
    let l1 = (-bb + disc.sqrt()) / (aa * 2.0);
    let l2 = (-bb - disc.sqrt()) / (aa * 2.0);
    if !(l1 > 0.0 && l1 < 1.0 && l2 > 0.0 && l2 < 1.0) {
        return early(out, WrapOutcome::NoWrap);
    }
    out.r1 = p2 + p1p2 * l1;
    out.r2 = p2 + p1p2 * l2;

    // ==== wrapping plane ====
    let r1r2 = out.r2 - out.r1;
    let (mut mu, _) = normalize_or_zero(&p1p2);
    let mut t = V3::<T>::zeros();
    let mut t_sv = [V3::zeros(); 3];
    let mut t_c1 = [V3::repeat(T::from(f64::NAN)); 3];
    for i in 0..3 {
        mu[i] = mu[i].abs();
        t[i] = (m[i] - out.r1[i]) / r1r2[i];
        t_sv[i] = out.r1 + r1r2 * t[i];
        if let Some(c) = find_closest_point(dims, &a, &t_sv[i], Some(i)) {
            t_c1[i] = c;
        }
    }
    let mut best_mu = 0;
    for i in 1..3 {
        if mu[i] > mu[best_mu] {
            best_mu = i;
        }
    }

    if method == WrapMethod::Hybrid || method == WrapMethod::Axial {
        if method == WrapMethod::Hybrid && mu[best_mu] > MU_BLEND_MIN {
            // Fade out the axial ("Frans") solution when its seed point
            // leaves the chord r1-r2.
            let tb = t[best_mu];
            // Written as OpenSim's comparisons so that a NaN `tb` gives 1.
            #[allow(clippy::manual_range_contains)]
            let s = if tb < 0.0 || tb > 1.0 {
                T::zero()
            } else if tb < SV_BOUNDARY_BLEND {
                tb / SV_BOUNDARY_BLEND
            } else if tb > 1.0 - SV_BOUNDARY_BLEND {
                (-tb + 1.0) / SV_BOUNDARY_BLEND
            } else {
                T::one()
            };
            if s < 1.0 {
                mu[best_mu] = s * (mu[best_mu] - MU_BLEND_MIN) + MU_BLEND_MIN;
            }
        }
        if method == WrapMethod::Axial || mu[best_mu] > MU_BLEND_MIN {
            out.c1 = t_c1[best_mu];
            out.sv = t_sv[best_mu];
        }
        if method == WrapMethod::Hybrid && mu[best_mu] < MU_BLEND_MAX {
            // Fan technique: average the directions from chord points to
            // their closest surface points.
            let mut v_sum = V3::zeros();
            t_sv[2] = out.r1 + r1r2 * T::from(0.5);
            for i in 1..NUM_FAN_SAMPLES - 1 {
                let tt = i as f64 / NUM_FAN_SAMPLES as f64;
                t_sv[0] = out.r1 + r1r2 * T::from(tt);
                if let Some(c) = find_closest_point(dims, &a, &t_sv[0], None) {
                    t_c1[0] = c;
                }
                let (v, _) = normalize_or_zero(&(t_c1[0] - t_sv[0]));
                v_sum += v;
            }
            let (v_sum, _) = normalize_or_zero(&v_sum);
            t_c1[0] = t_sv[2] + v_sum;
            if mu[best_mu] <= MU_BLEND_MIN {
                if let Some(c) = find_closest_point(dims, &a, &t_c1[0], None) {
                    out.c1 = c;
                }
                out.sv = t_sv[2];
                fan_weight = T::one();
            } else {
                let tt = (mu[best_mu] - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
                let one_minus_t = -tt + 1.0;
                if let Some(c) = find_closest_point(dims, &a, &t_c1[0], None) {
                    t_c1[1] = c;
                }
                t_c1[2] = out.c1 * tt + t_c1[1] * one_minus_t;
                out.sv = out.sv * tt + t_sv[2] * one_minus_t;
                if let Some(c) = find_closest_point(dims, &a, &t_c1[2], None) {
                    out.c1 = c;
                }
                fan_weight = one_minus_t;
            }
        }
    } else {
        out.sv = out.r1 + (out.r2 - out.r1) * T::from(0.5);
        if let Some(c) = find_closest_point(dims, &a, &out.sv, None) {
            out.c1 = c;
        }
    }

    // Start the tangent points at c1 so that they stay on its side.
    let use_c1 = method != WrapMethod::Axial || (t[best_mu] > 0.0 && t[best_mu] < 1.0);
    if use_c1 {
        out.r1 = out.c1;
        out.r2 = out.c1;
    }

    if sign != 0 {
        let dist = out.c1[axis] - m[axis];
        if dsign(dist) != sign {
            let orig_c1 = out.c1;
            out.c1[axis] = -out.c1[axis];
            out.r1 = out.c1;
            out.r2 = out.c1;
            // OpenSim's test `EQUAL_WITHIN_ERROR(fanWeight, -Infinity)` is
            // never true (-inf - -inf is NaN), so an unset weight stays
            // -inf and no bisection happens; kept as is.
            if equal_within_error(fan_weight, T::from(f64::NEG_INFINITY)) {
                fan_weight = -(mu[best_mu] - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN) + 1.0;
            }
            if fan_weight > 1.0 {
                fan_weight = T::one();
            }
            if fan_weight > 0.0 {
                let bisection = (orig_c1[axis] + out.c1[axis]) / 2.0;
                let shift = (bisection - out.c1[axis]) * fan_weight;
                out.c1[axis] += shift;
                let tc1 = out.c1;
                if let Some(c) = find_closest_point(dims, &a, &tc1, None) {
                    out.c1 = c;
                }
            }
        }
    }

    let p1c1 = p1 - out.c1;
    let (vs, _) = normalize_or_zero(&p1p2.cross(&p1c1));
    let vs4 = -vs.dot(&out.c1);
    calc_tangent_point(p1e, &mut out.r1, &p1, &m, &a, &vs, vs4);
    calc_tangent_point(p2e, &mut out.r2, &p2, &m, &a, &vs, vs4);

    loop {
        calc_distance_on_ellipsoid(&m, &a, &vs, vs4, far_side_wrap, factor, out);
        let n = out.surface_points.len();
        if sign != 0 && n > 2 && !far_side_wrap {
            let w1 = out.surface_points[1];
            let w2 = out.surface_points[n - 2];
            let (r1p1, _) = normalize_or_zero(&(p1 - out.r1));
            let (r1w1, _) = normalize_or_zero(&(w1 - out.r1));
            let (r2p2, _) = normalize_or_zero(&(p2 - out.r2));
            let (r2w2, _) = normalize_or_zero(&(w2 - out.r2));
            if r1p1.dot(&r1w1) > 0.0 || r2p2.dot(&r2w2) > 0.0 {
                // Wrong-way wrap: redo it the long way round.
                far_side_wrap = true;
                continue;
            }
        }
        break;
    }

    out.length /= factor;
    let inv = T::from(1.0 / factor);
    for p in &mut out.surface_points {
        *p *= inv;
    }
    out.r1 /= tf;
    out.r2 /= tf;
    WrapOutcome::MandatoryWrap
}

/// The residuals of `calcTangentPoint`: in the plane, on the surface, and
/// the tangent plane at r1 containing p1 (with offset `d1`).
fn tangent_residuals<T: Real>(
    r1: &V3<T>,
    d1: T,
    p1: &V3<T>,
    m: &V3<T>,
    a: &V3<T>,
    vs: &V3<T>,
    vs4: T,
) -> Vector4<T> {
    let mut nr1 = V3::zeros();
    let mut e1 = -T::one();
    for i in 0..3 {
        nr1[i] = (r1[i] - m[i]) * 2.0 / (a[i] * a[i]);
        e1 += ((r1[i] - m[i]) / a[i]).powi(2);
    }
    Vector4::new(vs.dot(r1) + vs4, e1, nr1.dot(r1) + d1, nr1.dot(p1) + d1)
}

/// `calcTangentPoint`: move `r1` (in scaled coordinates) to the tangent
/// point from `p1` within the plane (vs, vs4), by OpenSim's damped
/// Gauss-Newton iteration with its step-doubling line search.
fn calc_tangent_point<T: Real>(
    p1e: T,
    r1: &mut V3<T>,
    p1: &V3<T>,
    m: &V3<T>,
    a: &V3<T>,
    vs: &V3<T>,
    vs4: T,
) {
    if p1e.abs() < 0.0001 {
        *r1 = *p1;
        return;
    }
    const MAXIT: usize = 50;
    const MAXIT2: usize = 1000;
    let mut alpha = 0.01;
    let nr1: V3<T> = V3::from_fn(|i, _| (r1[i] - m[i]) * 2.0 / (a[i] * a[i]));
    let mut d1 = -nr1.dot(r1);
    let mut ee = tangent_residuals(r1, d1, p1, m, a, vs, vs4);
    let mut ssqo = ee.norm_squared();
    let mut ssq = ssqo;
    let mut nit = 0;
    while ssq > ELLIPSOID_TINY && nit < MAXIT {
        nit += 1;
        let mut dedth = Matrix4::<T>::zeros();
        for i in 0..3 {
            let a2 = a[i] * a[i];
            dedth[(i, 0)] = vs[i];
            dedth[(i, 1)] = (r1[i] - m[i]) * 2.0 / a2;
            dedth[(i, 2)] = (r1[i] * 2.0 - m[i]) * 2.0 / a2;
            dedth[(i, 3)] = p1[i] * 2.0 / a2;
        }
        dedth[(3, 2)] = T::one();
        dedth[(3, 3)] = T::one();
        let (p1r1, _) = normalize_or_zero(&(p1 - *r1));
        let (p1m, _) = normalize_or_zero(&(p1 - m));
        let pcos = p1r1.dot(&p1m);
        let dd = if pcos > 0.1 {
            -pcos.powi(100) + 1.0
        } else {
            T::one()
        };
        let v = -(dedth * ee);
        let mut dedth2 = dedth * dedth.transpose();
        let diag = dedth2.diagonal();
        let mut vt = Vector4::zeros();
        let mut nit2 = 0;
        while ssq >= ssqo && nit2 < MAXIT2 {
            for i in 0..4 {
                dedth2[(i, i)] = diag[i] * (1.0 + alpha);
            }
            let inv = dedth2
                .try_inverse()
                .unwrap_or_else(|| Matrix4::repeat(T::from(f64::NAN)));
            vt = (inv * v) * (dd / 16.0);
            for i in 0..3 {
                r1[i] += vt[i];
            }
            d1 += vt[3];
            ee = tangent_residuals(r1, d1, p1, m, a, vs, vs4);
            ssqo = ssq;
            ssq = ee.norm_squared();
            alpha *= 4.0;
            nit2 += 1;
        }
        alpha /= 8.0;
        let mut fakt = 0.5;
        nit2 = 0;
        while ssq <= ssqo && nit2 < MAXIT2 {
            fakt *= 2.0;
            for i in 0..3 {
                r1[i] += vt[i] * fakt;
            }
            d1 += vt[3] * fakt;
            ee = tangent_residuals(r1, d1, p1, m, a, vs, vs4);
            ssqo = ssq;
            ssq = ee.norm_squared();
            nit2 += 1;
        }
        for i in 0..3 {
            r1[i] -= vt[i] * fakt;
        }
        d1 -= vt[3] * fakt;
        ee = tangent_residuals(r1, d1, p1, m, a, vs, vs4);
        ssq = ee.norm_squared();
        ssqo = ssq;
    }
}

/// `CalcDistanceOnEllipsoid`: sample the plane section between `out.r1`
/// and `out.r2` (scaled) and sum the chords; fills the surface points.
fn calc_distance_on_ellipsoid<T: Real>(
    m: &V3<T>,
    a: &V3<T>,
    vs: &V3<T>,
    vs4: T,
    far_side_wrap: bool,
    factor: f64,
    out: &mut WrapResult<T>,
) {
    let r1 = out.r1;
    let r2 = out.r2;
    out.surface_points.clear();
    let len = (r1 - r2).norm() / factor;
    if len < DESIRED_SEG_LENGTH {
        out.surface_points.push(r1);
        out.surface_points.push(r2);
        out.length = len * factor;
        return;
    }
    let n = ((len.re() / DESIRED_SEG_LENGTH) as usize).min(MAX_SEGMENTS);
    if n == 0 {
        // Only for a NaN `len` (failed tangent points): OpenSim's
        // `(int)(len / 0.001) <= 0` branch, NaN length and no points, which
        // the path loop treats as no wrap.
        out.length = len;
        return;
    }
    let mut imax = 0;
    for i in 1..3 {
        if vs[i].abs() > vs[imax].abs() {
            imax = i;
        }
    }
    let mut u = V3::zeros();
    u[imax] = T::one();
    let mu = (-vs.dot(m) - vs4) / vs.dot(&u);
    let a0 = m + u * mu;
    let (ar1, _) = normalize_or_zero(&(r1 - a0));
    let (ar2, _) = normalize_or_zero(&(r2 - a0));
    let phi0 = ar1.dot(&ar2).acos();
    let dphi = if far_side_wrap {
        (phi0 - 2.0 * PI) / n as f64
    } else {
        phi0 / n as f64
    };
    let (vsz, _) = normalize_or_zero(&ar1.cross(&ar2));
    let vsy = vsz.cross(&ar1);
    let f2 = (a0 - m).component_div(a);
    out.surface_points.push(r1);
    for i in 0..n - 1 {
        let phi = dphi * (i + 1) as f64;
        let r = ar1 * phi.cos() + vsy * phi.sin();
        let f1 = r.component_div(a);
        let aa = f1.dot(&f1);
        let bb = f1.dot(&f2) * 2.0;
        let cc = f2.dot(&f2) - 1.0;
        let mu3 = (-bb + (bb * bb - aa * cc * 4.0).sqrt()) / (aa * 2.0);
        out.surface_points.push(a0 + r * mu3);
    }
    out.surface_points.push(r2);
    out.length = out
        .surface_points
        .windows(2)
        .fold(T::zero(), |s, w| s + (w[1] - w[0]).norm());
}

/// `findClosestPoint` (Eberly, Graphics Gems IV): closest point of the
/// ellipsoid with semi-axes `a` to `p`. Points on (within 2e-13 of) a
/// coordinate plane use the 2-D section with the smallest radii sum of
/// `dims` (the unscaled dimensions, as OpenSim). `None` when the general
/// Newton iteration does not converge in 64 steps: OpenSim then leaves its
/// output untouched, and so do the callers.
pub(crate) fn find_closest_point<T: Real>(
    dims: &V3<f64>,
    a: &V3<T>,
    p: &V3<T>,
    special: Option<usize>,
) -> Option<V3<T>> {
    let (u, v, w) = (p.x, p.y, p.z);
    let mut special = special;
    if special.is_none() {
        let mut min_sum = f64::INFINITY;
        for i in 0..3 {
            if equal_within_error(T::zero(), p[i]) {
                let s: f64 = (0..3).filter(|&j| j != i).map(|j| dims[j]).sum();
                if min_sum > s {
                    special = Some(i);
                    min_sum = s;
                }
            }
        }
    }
    match special {
        Some(0) => {
            let (y, z) = closest_point_to_ellipse(a.y, a.z, v, w);
            return Some(V3::new(u, y, z));
        }
        Some(1) => {
            let (z, x) = closest_point_to_ellipse(a.z, a.x, w, u);
            return Some(V3::new(x, v, z));
        }
        Some(2) => {
            let (x, y) = closest_point_to_ellipse(a.x, a.y, u, v);
            return Some(V3::new(x, y, w));
        }
        _ => {}
    }
    let (a, b, c) = (a.x, a.y, a.z);
    let (a2, b2, c2) = (a * a, b * b, c * c);
    let (a2u2, b2v2, c2w2) = (a2 * u * u, b2 * v * v, c2 * w * w);
    let mut t = if (u / a).powi(2) + (v / b).powi(2) + (w / c).powi(2) < 1.0 {
        T::zero()
    } else {
        a.max(b).max(c) * (u * u + v * v + w * w).sqrt()
    };
    for _ in 0..64 {
        let p = t + a2;
        let q = t + b2;
        let r = t + c2;
        let (p2, q2, r2) = (p * p, q * q, r * r);
        let f = p2 * q2 * r2 - a2u2 * q2 * r2 - b2v2 * p2 * r2 - c2w2 * p2 * q2;
        if f.abs() < 1e-09 {
            return Some(V3::new(a2 * u / p, b2 * v / q, c2 * w / r));
        }
        let (pq, pr, qr) = (p * q, p * r, q * r);
        let pqr = p * q * r;
        let fp = (pqr * (qr + pr + pq)
            - a2u2 * qr * (q + r)
            - b2v2 * pr * (p + r)
            - c2w2 * pq * (p + q))
            * 2.0;
        t -= f / fp;
    }
    None
}

/// `closestPointToEllipse` (Eberly): closest point of the ellipse
/// (x/a)^2 + (y/b)^2 = 1 to (u, v), with OpenSim's special cases near the
/// axes.
fn closest_point_to_ellipse<T: Real>(a: T, b: T, u: T, v: T) -> (T, T) {
    let (a2, b2) = (a * a, b * b);
    let (a2u2, b2v2) = (a2 * u * u, b2 * v * v);
    let near_x = equal_within_error(T::zero(), u);
    let near_y = equal_within_error(T::zero(), v);
    if near_x && near_y {
        return if a < b {
            (if u < 0.0 { -a } else { a }, v)
        } else {
            (u, if v < 0.0 { -b } else { b })
        };
    }
    if near_x {
        if a >= b || v.abs() >= b - a2 / b {
            return (u, if v >= 0.0 { b } else { -b });
        }
        let y = b2 * v / (b2 - a2);
        let ydb = y / b;
        return (a * (-(ydb * ydb) + 1.0).abs().sqrt(), y);
    }
    if near_y {
        if b >= a || u.abs() >= a - b2 / a {
            return (if u >= 0.0 { a } else { -a }, v);
        }
        let x = a2 * u / (a2 - b2);
        let xda = x / a;
        return (x, b * (-(xda * xda) + 1.0).abs().sqrt());
    }
    let mut t = if (u / a).powi(2) + (v / b).powi(2) < 1.0 {
        T::zero()
    } else {
        a.max(b) * (u * u + v * v).sqrt()
    };
    let mut p = t + a2;
    let mut q = t + b2;
    for _ in 0..64 {
        p = t + a2;
        q = t + b2;
        let f = p * p * q * q - a2u2 * q * q - b2v2 * p * p;
        if f.abs() < 1e-09 {
            break;
        }
        let fp = (p * q * (p + q) - a2u2 * q - b2v2 * p) * 2.0;
        t -= f / fp;
    }
    (a2 * u / p, b2 * v / q)
}

#[cfg(test)]
mod tests {
    use super::*;

    type V3 = Vector3<f64>;

    #[test]
    fn closest_point_lies_on_surface_along_normal() {
        // Coordinates of order 1, as the wrap's scaling makes them (the
        // absolute tolerance on the sextic |f| < 1e-9 assumes that scale).
        let dims = V3::new(1.5, 1.0, 0.5);
        let p = V3::new(2.0, 1.5, 1.0);
        let c = find_closest_point(&dims, &dims, &p, None).unwrap();
        let on = (c.x / 1.5).powi(2) + (c.y / 1.0).powi(2) + (c.z / 0.5).powi(2);
        assert!((on - 1.0).abs() < 1e-9, "{on}");
        // p - c is parallel to the surface normal at c.
        let n = V3::new(c.x / 2.25, c.y, c.z / 0.25);
        assert!((p - c).normalize().cross(&n.normalize()).norm() < 1e-7);
    }

    #[test]
    fn closest_point_on_ellipse_axis_cases() {
        // On the x axis of a wide ellipse: the vertex.
        let (x, y) = closest_point_to_ellipse(2.0, 1.0, 3.0, 0.0);
        assert_eq!((x, y), (2.0, 0.0));
        // A point just off an axis uses Newton and lands on the ellipse.
        let (x, y) = closest_point_to_ellipse(2.0, 1.0, 1.0, 2.0);
        assert!(((x / 2.0).powi(2) + y * y - 1.0).abs() < 1e-9);
    }
}
