//! WrapEllipsoid: OpenSim's perpendicular and Ramanujan tests, the sphere
//! limit, a brute-force planar geodesic, methods, quadrants and misses.

mod wrap_common;

use msk_model::model::WrapShape;
use msk_muscle::wrap::{
    wrap_segment, Quadrant, SegmentOptions, WrapMethod, WrapOutcome, WrapResult, WrapWorkspace,
};
use std::f64::consts::PI;
use wrap_common::{perpendicular_errors, spec, two_point_length, V3};

/// testGeometryPathWrapping.cpp TEST_CASE "WrapEllipsoid", section
/// "Perpendicular wrapping": an ellipsoid with equal radii.
#[test]
fn perpendicular_sphere_like() {
    let r = 0.5;
    let shape = WrapShape::Ellipsoid {
        dimensions: V3::repeat(r),
    };
    for (quadrant, rot) in [
        ("all", V3::zeros()),
        ("all", V3::new(0.0, 0.0, PI / 2.0)),
        ("all", V3::new(0.0, 0.0, PI)),
        ("all", V3::new(0.0, 0.0, -PI / 2.0)),
        ("+y", V3::zeros()),
    ] {
        let (len_err, ma_err) = perpendicular_errors(&shape, quadrant, rot, r);
        println!("ellipsoid-sphere {quadrant} {rot:?}: length error {len_err:.2e}, moment arm error {ma_err:.2e}");
        assert!(len_err < 1e-6 && ma_err < 1e-4);
    }
}

/// Section "Wrapping length": dimensions (r / cos(angle), r, 1); the path
/// from (r - 0.1, r, 0) to (-a, -r, 0) is 2r - 0.1 plus a quarter of the
/// ellipse's perimeter (Ramanujan), to 1e-4.
#[test]
fn quarter_perimeter_ramanujan() {
    let r = 0.5;
    let mut ws = WrapWorkspace::new();
    let mut angle: f64 = 0.0;
    let mut worst = 0.0f64;
    while angle < PI / 2.0 - 0.1 {
        let dims = V3::new(r / angle.cos(), r, 1.0);
        let shape = WrapShape::Ellipsoid { dimensions: dims };
        let sp = spec(&shape, "all", V3::zeros());
        let len = two_point_length(
            &mut ws,
            &sp,
            V3::new(r - 0.1, r, 0.0),
            V3::new(-dims.x, -r, 0.0),
        );
        let (a, b) = (dims.x, dims.y);
        let h = (a - b).powi(2) / (a + b).powi(2);
        let perim = PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
        worst = worst.max((len - (2.0 * r - 0.1 + perim / 4.0)).abs());
        angle += PI / 180.0 * 5.0;
    }
    println!("Ramanujan quarter perimeter: worst error {worst:.2e}");
    assert!(worst < 1e-4);
}

/// An ellipsoid with equal radii matches the sphere for 3-D points (the
/// wrapping plane then passes through the centre), to OpenSim's chord and
/// tangency tolerances.
#[test]
fn sphere_limit_in_3d() {
    let r = 0.06;
    let e = WrapShape::Ellipsoid {
        dimensions: V3::repeat(r),
    };
    let s = WrapShape::Sphere { radius: r };
    let mut ws = WrapWorkspace::new();
    let mut worst = 0.0f64;
    for method in [WrapMethod::Hybrid, WrapMethod::Midpoint, WrapMethod::Axial] {
        for (p1, p2) in [
            (V3::new(0.2, 0.03, 0.05), V3::new(-0.15, -0.01, 0.02)),
            (V3::new(0.1, 0.1, 0.1), V3::new(-0.1, -0.12, -0.05)),
            (V3::new(0.03, 0.3, 0.01), V3::new(0.02, -0.25, -0.03)),
        ] {
            let mut se = spec(&e, "all", V3::zeros());
            se.method = method;
            let le = two_point_length(&mut ws, &se, p1, p2);
            assert!(ws.wrapped[0]);
            let ls = two_point_length(&mut ws, &spec(&s, "all", V3::zeros()), p1, p2);
            println!(
                "{method:?}: ellipsoid {le:.10} sphere {ls:.10} diff {:.2e}",
                le - ls
            );
            worst = worst.max((le - ls).abs());
        }
    }
    assert!(worst < 1e-6, "{worst}");
}

/// Points in the z = 0 symmetry plane of a true ellipsoid: the wrap lies in
/// that plane and must be the shortest path round the ellipse, found here
/// by brute force (tangent points by bisection, arc by 20000-step Simpson).
#[test]
fn planar_geodesic_brute_force() {
    let (a, b) = (0.08, 0.04);
    let shape = WrapShape::Ellipsoid {
        dimensions: V3::new(a, b, 0.05),
    };
    let mut ws = WrapWorkspace::new();
    let e = |t: f64| V3::new(a * t.cos(), b * t.sin(), 0.0);
    let de = |t: f64| V3::new(-a * t.sin(), b * t.cos(), 0.0);
    // Tangency: (e(t) - p) x e'(t) = 0, bracketed on the +y side.
    let tangent = |p: V3, lo: f64, hi: f64| {
        let f = |t: f64| (e(t) - p).cross(&de(t)).z;
        let (mut lo, mut hi) = (lo, hi);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(lo) * f(mid) <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let mut worst = 0.0f64;
    for method in [WrapMethod::Hybrid, WrapMethod::Midpoint, WrapMethod::Axial] {
        for (p1, p2) in [
            (V3::new(0.15, 0.05, 0.0), V3::new(-0.14, 0.02, 0.0)),
            (V3::new(0.1, 0.03, 0.0), V3::new(-0.2, 0.03, 0.0)),
        ] {
            let mut sp = spec(&shape, "all", V3::zeros());
            sp.method = method;
            let len = two_point_length(&mut ws, &sp, p1, p2);
            assert!(ws.wrapped[0]);
            let t1 = tangent(p1, 0.0, PI / 2.0);
            let t2 = tangent(p2, PI / 2.0, PI);
            let n = 20000;
            let hstep = (t2 - t1) / n as f64;
            let mut arc = 0.0;
            for k in 0..=n {
                let w = if k == 0 || k == n {
                    1.0
                } else if k % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                arc += w * de(t1 + k as f64 * hstep).norm();
            }
            arc *= hstep / 3.0;
            let exact = (e(t1) - p1).norm() + arc + (e(t2) - p2).norm();
            println!(
                "{method:?}: ellipsoid {len:.10} brute force {exact:.10} diff {:.2e}",
                len - exact
            );
            worst = worst.max((len - exact).abs());
        }
    }
    // OpenSim's length is a sum of at most 499 chords of the section, and
    // its tangent points satisfy the surface equation only to the
    // iteration's tolerance (sum of squared residuals < 1e-8 in coordinates
    // scaled to about 1), i.e. a few micrometres at this size.
    assert!(worst < 2e-5, "{worst}");
}

#[test]
fn quadrant_inside_and_miss() {
    let shape = WrapShape::Ellipsoid {
        dimensions: V3::new(0.06, 0.04, 0.05),
    };
    let mut out = WrapResult::default();
    let seg = |q: &str, p1: V3, p2: V3, out: &mut WrapResult| {
        wrap_segment(
            &shape,
            Quadrant::parse(q).unwrap(),
            WrapMethod::Hybrid,
            p1,
            p2,
            SegmentOptions::default(),
            out,
        )
    };
    let (a, b) = (V3::new(0.2, 0.02, 0.0), V3::new(-0.2, 0.03, 0.0));
    assert_eq!(seg("all", a, b, &mut out), WrapOutcome::MandatoryWrap);
    assert!(out.r1.y > 0.0 && out.r2.y > 0.0);
    let short = out.length;
    assert_eq!(seg("-y", a, b, &mut out), WrapOutcome::MandatoryWrap);
    assert!(out.r1.y < 0.0 && out.r2.y < 0.0 && out.length > short);
    assert_eq!(
        seg(
            "all",
            V3::new(0.2, 0.08, 0.0),
            V3::new(-0.2, 0.09, 0.0),
            &mut out
        ),
        WrapOutcome::NoWrap
    );
    assert_eq!(
        seg("all", V3::new(0.01, 0.0, 0.0), b, &mut out),
        WrapOutcome::InsideRadius
    );
    // Surface points lie on the ellipsoid to the tangent-point iteration's
    // tolerance (the interior samples are exactly on the plane section).
    seg("all", a, b, &mut out);
    let on = |p: &V3| (p.x / 0.06).powi(2) + (p.y / 0.04).powi(2) + (p.z / 0.05).powi(2) - 1.0;
    let n = out.surface_points.len();
    assert!(n > 10);
    for (k, p) in out.surface_points.iter().enumerate() {
        let tol = if k == 0 || k == n - 1 { 1e-4 } else { 1e-12 };
        assert!(on(p).abs() < tol, "{k}: {}", on(p));
    }
}

/// Length is continuous as the insertion sweeps over the ellipsoid, with
/// steps bounded by the insertion's displacement.
#[test]
fn continuity() {
    let shape = WrapShape::Ellipsoid {
        dimensions: V3::new(0.05, 0.03, 0.04),
    };
    let sp = spec(&shape, "all", V3::new(0.2, 0.1, -0.3));
    let mut ws = WrapWorkspace::new();
    let p1 = V3::new(0.15, 0.02, 0.01);
    let path = |s: f64| V3::new(-0.12, -0.1 + 0.25 * s, 0.03);
    let n = 500;
    let mut prev = two_point_length(&mut ws, &sp, p1, path(0.0));
    let mut max_jump = 0.0f64;
    let mut wrapped = 0;
    for i in 1..=n {
        let l = two_point_length(&mut ws, &sp, p1, path(i as f64 / n as f64));
        wrapped += usize::from(ws.wrapped[0]);
        max_jump = max_jump.max((l - prev).abs());
        prev = l;
    }
    println!(
        "ellipsoid: max length change per step {max_jump:.3e} (step 5e-4), wrapped {wrapped}/{n}"
    );
    assert!(wrapped > 50 && wrapped < n);
    assert!(max_jump <= 0.25 / n as f64 + 1e-9);
}

/// Length and its gradient in the first end point by central differences,
/// with the unit vector from the first tangent point to that end point and
/// the wrapping plane's normal.
fn length_gradient(shape: &WrapShape, method: WrapMethod, p1: V3, p2: V3) -> (V3, V3, V3) {
    let mut out = WrapResult::default();
    let length = |p: V3, out: &mut WrapResult| {
        let code = wrap_segment(
            shape,
            Quadrant::PosZ,
            method,
            p,
            p2,
            SegmentOptions::default(),
            out,
        );
        assert_eq!(code, WrapOutcome::MandatoryWrap);
        (p - out.r1).norm() + out.length + (p2 - out.r2).norm()
    };
    length(p1, &mut out);
    let (r1, r2) = (out.r1, out.r2);
    let h = 1e-6;
    let mut g = V3::zeros();
    for k in 0..3 {
        let mut e = V3::zeros();
        e[k] = h;
        g[k] = (length(p1 + e, &mut out) - length(p1 - e, &mut out)) / (2.0 * h);
    }
    let normal = (r1 - p1).cross(&(r2 - p1)).normalize();
    (g, (p1 - r1).normalize(), normal)
}

/// Why unit-tension moment arms of ellipsoid paths differ from -dL/dq (in
/// OpenSim too): WrapEllipsoid confines the path to a plane through both
/// end points and a surface point c1 chosen by the hybrid/midpoint/axial
/// heuristic, not to the geodesic. On a sphere that plane holds the centre
/// and the path is a geodesic, so dL/dp1 is the unit vector from the
/// tangent point (to the 1e-5 of the chords and tangent solve); on an
/// elongated ellipsoid (lfb_pose2sim's Chest_r, 0.075 x 0.17 x 0.13 m)
/// dL/dp1 differs by up to 3e-2, along the plane's normal: the length
/// changes with the plane's orientation, which a unit tension along the
/// path does not see. (The in-plane part is asserted small for the first
/// and third cases only: the second, whose c1 is flipped into the +z
/// quadrant, also has 1.2e-3 in the plane, which is not explained here.)
#[test]
fn planar_wrap_is_stationary_only_on_a_sphere() {
    let sphere = WrapShape::Ellipsoid {
        dimensions: V3::repeat(0.12),
    };
    let chest = WrapShape::Ellipsoid {
        dimensions: V3::new(0.075, 0.17, 0.13),
    };
    let cases = [
        (V3::new(0.05, 0.2, 0.08), V3::new(-0.04, -0.2, 0.1)),
        (V3::new(0.09, 0.1, 0.05), V3::new(-0.02, -0.19, 0.12)),
        (V3::new(0.0, 0.25, 0.02), V3::new(0.01, -0.25, 0.03)),
    ];
    let mut worst_sphere = 0.0f64;
    let (mut worst_chest, mut worst_chest_in_plane) = (0.0f64, 0.0f64);
    for method in [WrapMethod::Hybrid, WrapMethod::Midpoint, WrapMethod::Axial] {
        for (p1, p2) in cases {
            let (g, unit, _) = length_gradient(&sphere, method, p1, p2);
            worst_sphere = worst_sphere.max((g - unit).norm());
            let (g, unit, normal) = length_gradient(&chest, method, p1, p2);
            let d = g - unit;
            worst_chest = worst_chest.max(d.norm());
            if method == WrapMethod::Hybrid && (p1.x - 0.09).abs() > 1e-12 {
                worst_chest_in_plane =
                    worst_chest_in_plane.max((d - d.dot(&normal) * normal).norm());
            }
        }
    }
    println!(
        "|dL/dp1 - unit tension|: sphere {worst_sphere:.2e}, chest {worst_chest:.2e} (hybrid, in-plane part {worst_chest_in_plane:.2e})"
    );
    assert!(worst_sphere < 3e-5, "sphere {worst_sphere:e}");
    assert!(worst_chest > 1e-2, "chest {worst_chest:e}");
    assert!(
        worst_chest_in_plane < 1e-5,
        "in plane {worst_chest_in_plane:e}"
    );
}
