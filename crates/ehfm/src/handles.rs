//! Handle forces and centres of pressure from the box's required wrench
//! (thesis equation 4.10).
//!
//! Minimise `|f_r|^2 + |f_l|^2` subject to `f_r + f_l = F`, `r_r x f_r +
//! r_l x f_l = M` (box frame, about the centre of mass) with each centre
//! of pressure `r_i` within `+-delta` of its handle centre `h_i`. The
//! problem is bilinear (CoP times force), so it is not convex. We solve it
//! in two exact steps:
//!
//! 1. Write `f_r = F/2 + u`, `f_l = F/2 - u`, `c = (r_r + r_l)/2`,
//!    `d = r_r - r_l`. The moment equation becomes `d x u = M' = M - c x F`, which
//!    has a solution only if `d . M' = 0` (two forces cannot twist the box
//!    about the line joining their points), and then the least-norm `u` is
//!    `M' x d / |d|^2`, so the cost is `|F|^2/2 + 2 |M'|^2 / |d|^2`.
//! 2. We keep `d = h_r - h_l` (both CoPs shifted by the same `e`,
//!    `r_i = h_i + e`, `|e_k| <= delta_k`). Then `M' = M - (c0 + e) x F` is linear in
//!    `e`, the compatibility `d . M' = 0` is one linear equation and the
//!    cost is a convex quadratic: a three-variable convex QP with box
//!    bounds, solved exactly by enumerating its 27 active sets (each
//!    variable free, at its lower or at its upper bound) and keeping the
//!    feasible stationary point of least cost. A vanishing weight
//!    `1e-12 |F|^2 |e|^2` makes the minimiser unique (it prefers centred
//!    CoPs when the moment does not decide).
//!
//! The result satisfies both equations to rounding and the bounds exactly;
//! it is optimal for equation 4.10 restricted to a common CoP shift (the
//! lateral spread between the CoPs is kept at the handle spacing).

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

/// Grip bounds: the CoP may move `delta` (per box axis) from each handle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripBounds {
    /// Half-range per box axis (m); thesis: 5 cm each.
    pub delta: Vector3<f64>,
}

impl Default for GripBounds {
    fn default() -> Self {
        Self {
            delta: Vector3::new(0.05, 0.05, 0.05),
        }
    }
}

/// Forces and CoPs on the two handles, box frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandleForces {
    /// Force on the box at the right and left handle (N).
    pub force: [Vector3<f64>; 2],
    /// Centres of pressure (m, box frame, relative to the box centre).
    pub cop: [Vector3<f64>; 2],
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Solve equation 4.10 (method in the module docs). `None` when no common
/// CoP shift within the bounds balances the moment about the handle axis.
pub fn solve(
    force: &Vector3<f64>,
    moment: &Vector3<f64>,
    handle_r: &Vector3<f64>,
    handle_l: &Vector3<f64>,
    bounds: &GripBounds,
) -> Option<HandleForces> {
    let c0 = (handle_r + handle_l) / 2.0;
    let d = handle_r - handle_l;
    let m0 = moment - c0.cross(force);
    // M' = m0 + S e with S = [F]x (since -e x F = F x e).
    let s = skew(force);
    let reg = 1e-12 * force.norm_squared().max(1.0);
    let h = s.transpose() * s + Matrix3::identity() * reg;
    let g = s.transpose() * m0;
    let a = d.cross(force); // d . (F x e) = (d x F) . e
    let b = -d.dot(&m0);
    let scale = (a.norm() * bounds.delta.amax()).max(b.abs()).max(1e-300);
    let cost = |e: &Vector3<f64>| (m0 + s * e).norm_squared() + reg * e.norm_squared();
    let mut best: Option<(f64, Vector3<f64>)> = None;
    for pattern in 0..27usize {
        let mut state = [0u8; 3];
        let mut p = pattern;
        for st in &mut state {
            *st = (p % 3) as u8;
            p /= 3;
        }
        // Fixed variables at their bounds; solve the KKT system of the
        // free ones with one equality (rows of fixed variables pinned).
        let mut k = Matrix4::zeros();
        let mut rhs = Vector4::zeros();
        for i in 0..3 {
            match state[i] {
                0 => {
                    for j in 0..3 {
                        k[(i, j)] = h[(i, j)];
                    }
                    k[(i, 3)] = a[i];
                    k[(3, i)] = a[i];
                    rhs[i] = -g[i];
                }
                st => {
                    k[(i, i)] = 1.0;
                    rhs[i] = if st == 1 {
                        -bounds.delta[i]
                    } else {
                        bounds.delta[i]
                    };
                    k[(3, i)] = a[i];
                }
            }
        }
        rhs[3] = b;
        // Fixed values enter the free rows through h.
        let Some(sol) = k.lu().solve(&rhs) else {
            continue;
        };
        let e = Vector3::new(sol[0], sol[1], sol[2]);
        let feasible = (0..3).all(|i| e[i].abs() <= bounds.delta[i] * (1.0 + 1e-12))
            && (a.dot(&e) - b).abs() <= 1e-12 * scale;
        if !feasible || !e.iter().all(|v| v.is_finite()) {
            continue;
        }
        let c = cost(&e);
        if best.is_none_or(|(bc, _)| c < bc) {
            best = Some((c, e));
        }
    }
    let (_, mut e) = best?;
    for i in 0..3 {
        e[i] = e[i].clamp(-bounds.delta[i], bounds.delta[i]);
    }
    let m1 = moment - (c0 + e).cross(force);
    let u = m1.cross(&d) / d.norm_squared();
    Some(HandleForces {
        force: [force / 2.0 + u, force / 2.0 - u],
        cop: [handle_r + e, handle_l + e],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(f: Vector3<f64>, m: Vector3<f64>) -> HandleForces {
        let (hr, hl) = (
            Vector3::new(0.0, 0.08, 0.17),
            Vector3::new(0.0, 0.08, -0.17),
        );
        let s = solve(&f, &m, &hr, &hl, &GripBounds::default()).expect("feasible");
        let fsum = s.force[0] + s.force[1];
        let msum = s.cop[0].cross(&s.force[0]) + s.cop[1].cross(&s.force[1]);
        assert!((fsum - f).norm() < 1e-12 * f.norm());
        assert!((msum - m).norm() < 1e-10, "{msum} vs {m}");
        for (c, h) in s.cop.iter().zip([hr, hl]) {
            assert!(((c - h).amax()) <= 0.05 + 1e-15);
        }
        s
    }

    #[test]
    fn static_hold_splits_the_weight() {
        let s = check(Vector3::new(0.0, 98.0, 0.0), Vector3::zeros());
        assert!((s.force[0] - Vector3::new(0.0, 49.0, 0.0)).norm() < 1e-9);
    }

    #[test]
    fn accelerating_box_and_a_pitch_moment() {
        check(
            Vector3::new(25.0, 130.0, -4.0),
            Vector3::new(0.3, -0.2, 0.5),
        );
    }

    #[test]
    fn the_fixed_handle_line_cannot_twist_beyond_the_bounds() {
        let (hr, hl) = (Vector3::new(0.0, 0.0, 0.17), Vector3::new(0.0, 0.0, -0.17));
        let f = Vector3::new(0.0, 100.0, 0.0);
        // About z the CoP lever arm is at most 5 cm: 5 N m is reachable,
        // 6 N m is not.
        assert!(solve(
            &f,
            &Vector3::new(0.0, 0.0, 4.9),
            &hr,
            &hl,
            &GripBounds::default()
        )
        .is_some());
        assert!(solve(
            &f,
            &Vector3::new(0.0, 0.0, 6.0),
            &hr,
            &hl,
            &GripBounds::default()
        )
        .is_none());
    }
}
