//! Quintic Bézier curve sets as OpenSim's `SmoothSegmentedFunction`
//! (`OpenSim/Common/SmoothSegmentedFunction.cpp`,
//! `SegmentedQuinticBezierToolkit.cpp`).
//!
//! Each segment is a pair of quintic Bézier polynomials x(u), y(u), u in
//! [0, 1]. y(x) is found by solving x(u) = x for u with Newton's method
//! (tolerance 100 eps, at most 20 iterations, u clamped to [0, 1]), as
//! OpenSim does; outside [x0, x1] the curve is extended linearly with the end
//! slopes (second derivative 0 there).

/// Six control points of one quintic Bézier polynomial.
pub type Ctrl = [f64; 6];

/// Newton tolerance on x(u) - x (OpenSim `UTOL`).
const U_TOL: f64 = f64::EPSILON * 1e2;
/// Newton iteration limit (OpenSim `MAXITER`).
const MAX_ITER: usize = 20;
/// Samples of x(u) per segment for the initial guess (OpenSim
/// `NUM_SAMPLE_PTS`; OpenSim fits a cubic spline through them, we
/// interpolate linearly: only the starting point of Newton differs).
const SAMPLES: usize = 100;

/// Control points of a "C"-shaped corner from (x0, y0) with slope dydx0 to
/// (x1, y1) with slope dydx1, `curviness` in [0, 1] already scaled
/// (`SegmentedQuinticBezierToolkit::calcQuinticBezierCornerControlPoints`).
/// Returns `None` when the two tangent lines do not form such a corner.
pub fn corner_control_points(
    x0: f64,
    y0: f64,
    dydx0: f64,
    x1: f64,
    y1: f64,
    dydx1: f64,
    curviness: f64,
) -> Option<(Ctrl, Ctrl)> {
    if !(0.0..=1.0).contains(&curviness) {
        return None;
    }
    let root_eps = f64::EPSILON.sqrt();
    let xc = if (dydx0 - dydx1).abs() > root_eps {
        (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1)
    } else {
        (x1 + x0) / 2.0
    };
    let yc = (xc - x1) * dydx1 + y1;
    let a = (xc - x0).powi(2) + (yc - y0).powi(2);
    let b = (xc - x1).powi(2) + (yc - y1).powi(2);
    let c = (x1 - x0).powi(2) + (y1 - y0).powi(2);
    if !(c > a && c > b) {
        return None;
    }
    let x0m = x0 + curviness * (xc - x0);
    let y0m = y0 + curviness * (yc - y0);
    let x1m = x1 + curviness * (xc - x1);
    let y1m = y1 + curviness * (yc - y1);
    Some(([x0, x0m, x0m, x1m, x1m, x1], [y0, y0m, y0m, y1m, y1m, y1]))
}

/// Bernstein basis of degree n (n <= 5) at u.
fn bernstein<const N: usize>(u: f64) -> [f64; N] {
    let n = N - 1;
    let mut out = [0.0; N];
    let v = 1.0 - u;
    for (i, o) in out.iter_mut().enumerate() {
        let binom = BINOM[n][i];
        *o = binom * u.powi(i as i32) * v.powi((n - i) as i32);
    }
    out
}

const BINOM: [[f64; 6]; 6] = [
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 2.0, 1.0, 0.0, 0.0, 0.0],
    [1.0, 3.0, 3.0, 1.0, 0.0, 0.0],
    [1.0, 4.0, 6.0, 4.0, 1.0, 0.0],
    [1.0, 5.0, 10.0, 10.0, 5.0, 1.0],
];

/// Value and first three u-derivatives of a quintic Bézier polynomial.
pub fn bezier_du(u: f64, p: &Ctrl) -> [f64; 4] {
    let d1: [f64; 5] = std::array::from_fn(|i| p[i + 1] - p[i]);
    let d2: [f64; 4] = std::array::from_fn(|i| d1[i + 1] - d1[i]);
    let d3: [f64; 3] = std::array::from_fn(|i| d2[i + 1] - d2[i]);
    let dot = |c: &[f64], b: &[f64]| c.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
    [
        dot(p, &bernstein::<6>(u)),
        5.0 * dot(&d1, &bernstein::<5>(u)),
        20.0 * dot(&d2, &bernstein::<4>(u)),
        60.0 * dot(&d3, &bernstein::<3>(u)),
    ]
}

/// y, dy/dx, d2y/dx2 and d3y/dx3 of one segment at parameter u.
pub fn bezier_dydx(u: f64, xp: &Ctrl, yp: &Ctrl) -> [f64; 4] {
    let [_, x1, x2, x3] = bezier_du(u, xp);
    let [y0, y1, y2, y3] = bezier_du(u, yp);
    let d1 = y1 / x1;
    let d2 = (y2 * x1 - y1 * x2) / (x1 * x1 * x1);
    // d/du of d2 divided by dx/du.
    let num = y2 * x1 - y1 * x2;
    let dnum = y3 * x1 - y1 * x3;
    let d3 = (dnum * x1 - 3.0 * num * x2) / x1.powi(5);
    [y0, d1, d2, d3]
}

/// One Bézier segment with its sampled inverse x -> u for Newton's start.
#[derive(Debug, Clone, PartialEq)]
struct Segment {
    x: Ctrl,
    y: Ctrl,
    samples: [f64; SAMPLES],
}

impl Segment {
    fn new(x: Ctrl, y: Ctrl) -> Self {
        let samples = std::array::from_fn(|i| bezier_du(i as f64 / (SAMPLES - 1) as f64, &x)[0]);
        Self { x, y, samples }
    }

    fn initial_u(&self, x: f64) -> f64 {
        let s = &self.samples;
        let k = s.partition_point(|&v| v <= x).clamp(1, SAMPLES - 1);
        let (xa, xb) = (s[k - 1], s[k]);
        let t = if xb > xa { (x - xa) / (xb - xa) } else { 0.0 };
        ((k - 1) as f64 + t.clamp(0.0, 1.0)) / (SAMPLES - 1) as f64
    }

    /// u with x(u) = x (`SegmentedQuinticBezierToolkit::calcU`).
    fn solve_u(&self, x: f64) -> f64 {
        let mut u = self.initial_u(x).clamp(0.0, 1.0);
        let mut f = bezier_du(u, &self.x)[0] - x;
        let mut iter = 0;
        while f.abs() > U_TOL && iter < MAX_ITER {
            let df = bezier_du(u, &self.x)[1];
            if df.abs() == 0.0 {
                break;
            }
            u = (u - f / df).clamp(0.0, 1.0);
            f = bezier_du(u, &self.x)[0] - x;
            iter += 1;
        }
        if f.abs() > U_TOL {
            // OpenSim throws here; we fall back to bisection, which always
            // converges on a monotone x(u).
            let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
            for _ in 0..200 {
                u = 0.5 * (lo + hi);
                f = bezier_du(u, &self.x)[0] - x;
                if f.abs() <= U_TOL {
                    break;
                }
                if f < 0.0 {
                    lo = u;
                } else {
                    hi = u;
                }
            }
        }
        u
    }
}

/// A smooth curve made of quintic Bézier segments, linearly extrapolated.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothSegmentedFunction {
    segments: Vec<Segment>,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    dydx0: f64,
    dydx1: f64,
}

impl SmoothSegmentedFunction {
    /// A curve from its segments' control points and its end conditions.
    pub fn new(
        ctrl: &[(Ctrl, Ctrl)],
        [x0, x1]: [f64; 2],
        [y0, y1]: [f64; 2],
        [dydx0, dydx1]: [f64; 2],
    ) -> Self {
        Self {
            segments: ctrl.iter().map(|(x, y)| Segment::new(*x, *y)).collect(),
            x0,
            x1,
            y0,
            y1,
            dydx0,
            dydx1,
        }
    }

    /// The same curve with x and y swapped (an inverse curve, as
    /// `createFiberForceVelocityInverseCurve` builds it).
    pub fn swapped(ctrl: &[(Ctrl, Ctrl)], x: [f64; 2], y: [f64; 2], dydx: [f64; 2]) -> Self {
        let swapped: Vec<(Ctrl, Ctrl)> = ctrl.iter().map(|(a, b)| (*b, *a)).collect();
        Self::new(&swapped, y, x, [1.0 / dydx[0], 1.0 / dydx[1]])
    }

    /// Domain [x0, x1] of the Bézier part.
    pub fn domain(&self) -> [f64; 2] {
        [self.x0, self.x1]
    }

    /// The control points of every segment (x, y).
    pub fn control_points(&self) -> impl Iterator<Item = (&Ctrl, &Ctrl)> {
        self.segments.iter().map(|s| (&s.x, &s.y))
    }

    /// y, dy/dx, d2y/dx2 at x.
    pub fn eval(&self, x: f64) -> [f64; 3] {
        let [y, d1, d2, _] = self.eval3(x);
        [y, d1, d2]
    }

    /// y and its first three derivatives at x.
    pub fn eval3(&self, x: f64) -> [f64; 4] {
        if x < self.x0 {
            return [self.y0 + self.dydx0 * (x - self.x0), self.dydx0, 0.0, 0.0];
        }
        if x > self.x1 {
            return [self.y1 + self.dydx1 * (x - self.x1), self.dydx1, 0.0, 0.0];
        }
        let n = self.segments.len();
        let idx = self
            .segments
            .iter()
            .position(|s| x >= s.x[0] && x < s.x[5])
            .unwrap_or(n - 1);
        let seg = &self.segments[idx];
        let u = seg.solve_u(x);
        bezier_dydx(u, &seg.x, &seg.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bezier_du_matches_finite_differences() {
        let p = [0.0, 0.3, 0.5, 0.9, 1.4, 2.0];
        let h = 1e-6;
        for &u in &[0.1, 0.5, 0.8] {
            let [_, d1, d2, d3] = bezier_du(u, &p);
            let fd = |k: usize| (bezier_du(u + h, &p)[k] - bezier_du(u - h, &p)[k]) / (2.0 * h);
            assert!((d1 - fd(0)).abs() < 1e-8);
            assert!((d2 - fd(1)).abs() < 1e-7);
            assert!((d3 - fd(2)).abs() < 1e-6);
        }
    }

    #[test]
    fn solve_u_inverts_x() {
        let (x, y) = corner_control_points(0.0, 0.0, 0.0, 1.0, 1.0, 3.0, 0.5).unwrap();
        let seg = Segment::new(x, y);
        for &xv in &[0.0, 0.01, 0.37, 0.99, 1.0] {
            let u = seg.solve_u(xv);
            assert!((bezier_du(u, &x)[0] - xv).abs() <= U_TOL);
        }
    }

    #[test]
    fn corner_rejects_inconsistent_slopes() {
        assert!(corner_control_points(0.0, 0.0, 0.0, 1.0, 1.0, 0.1, 0.5).is_none());
    }
}
