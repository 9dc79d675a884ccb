//! WrapCylinder: OpenSim's own numbers, closed forms (arc, helix),
//! quadrants, inside/miss cases, continuity and finite differences.

mod wrap_common;

use msk_model::model::WrapShape;
use msk_muscle::wrap::{
    wrap_segment, ApplyOptions, Quadrant, SegmentOptions, WrapMethod, WrapOutcome, WrapResult,
    WrapWorkspace,
};
use std::f64::consts::PI;
use wrap_common::{perpendicular_errors, spec, two_point_length, two_point_length_with, V3};

fn cyl(radius: f64, length: f64) -> WrapShape {
    WrapShape::Cylinder { radius, length }
}

/// OpenSim/Tests/Wrapping/testWrapCylinder.cpp, "Perpendicular 1" and
/// "Perpendicular 2": results copied there from OpenSim 4.5, checked with
/// tolerance 1e-9, also with the path reversed.
#[test]
fn matches_opensim_testwrapcylinder() {
    let shape = cyl(1.0, 10.0);
    let sp = spec(&shape, "all", V3::zeros());
    let cases = [
        (
            V3::new(2.0, 0.9, 0.0),
            V3::new(-2.0, 1.0, 0.0),
            V3::new(0.0505759009075089, 0.998720220205536, 0.0),
            V3::new(0.0, 1.0, 0.0),
            0.0505974872969326,
        ),
        (
            V3::new(2.0, -2.0, 0.0),
            V3::new(-2.0, 2.1, 0.0),
            V3::new(0.911437827766147, 0.411437827766148, 0.0),
            V3::new(0.441911556159668, 0.897058624913969, 0.0),
            0.689036814042993,
        ),
    ];
    let mut ws = WrapWorkspace::new();
    for (p1, p2, r1, r2, len) in cases {
        for reversed in [false, true] {
            let (a, b, e1, e2) = if reversed {
                (p2, p1, r2, r1)
            } else {
                (p1, p2, r1, r2)
            };
            two_point_length(&mut ws, &sp, a, b);
            assert!(ws.wrapped[0]);
            let res = &ws.results[0];
            let err = (res.r1 - e1)
                .amax()
                .max((res.r2 - e2).amax())
                .max((res.length - len).abs());
            println!("testWrapCylinder case {p1:?} reversed={reversed}: max error {err:.2e}");
            assert!(err < 1e-9, "error {err}");
        }
    }
    // "Inside cylinder": no wrap.
    two_point_length(&mut ws, &sp, V3::zeros(), V3::zeros());
    assert!(!ws.wrapped[0]);
}

/// OpenSim's `testSingleWrapObjectPerpendicular` for WrapCylinder
/// (testGeometryPathWrapping.cpp, TEST_CASE "WrapCylinder"): length
/// 2r - 0.1 + r q to 1e-6 and moment arm r to 1e-4, for the rotations and
/// quadrant that test uses.
#[test]
fn perpendicular_arc_closed_form() {
    let r = 0.5;
    let shape = cyl(r, 1.0);
    for (quadrant, rot) in [
        ("all", V3::zeros()),
        ("all", V3::new(0.0, 0.0, PI / 2.0)),
        ("all", V3::new(0.0, 0.0, PI)),
        ("all", V3::new(0.0, 0.0, -PI / 2.0)),
        ("+y", V3::zeros()),
    ] {
        let (len_err, ma_err) = perpendicular_errors(&shape, quadrant, rot, r);
        println!("cylinder {quadrant} {rot:?}: length error {len_err:.2e}, moment arm error {ma_err:.2e}");
        assert!(len_err < 1e-6 && ma_err < 1e-4);
    }
}

/// Points off the surface at different heights: the geodesic unrolls to a
/// straight line, so the total length is sqrt(H^2 + dz^2) with
/// H = h1 + r theta + h2 the unrolled horizontal length. With tangent-point
/// refinement (what OpenSim does on paths with several wraps) the length is
/// that within OpenSim's 0.1 degree tangency; without (OpenSim's lone
/// cylinder) it is a longer path over the surface.
#[test]
fn helical_geodesic_closed_form() {
    let r = 0.04;
    let shape = cyl(r, 0.5);
    let sp = spec(&shape, "all", V3::zeros());
    let mut ws = WrapWorkspace::new();
    let mut worst = 0.0f64;
    for (rho1, rho2, phi, dz) in [
        (0.10, 0.12, 2.6f64, 0.05),
        (0.08, 0.15, 3.0, -0.12),
        (0.2, 0.06, 3.0, 0.2),
    ] {
        let p1 = V3::new(rho1, 0.0, -dz / 2.0);
        let p2 = V3::new(rho2 * phi.cos(), rho2 * phi.sin(), dz / 2.0);
        // Wrap on the -y side so that the short way round is through phi'.
        let p1 = V3::new(p1.x, -p1.y, p1.z);
        let p2 = V3::new(p2.x, -p2.y, p2.z);
        let opensim = two_point_length(&mut ws, &sp, p1, p2);
        assert!(ws.wrapped[0]);
        let refined = ApplyOptions {
            consistent_tangents: true,
            ..ApplyOptions::default()
        };
        let len = two_point_length_with(&mut ws, &sp, p1, p2, &refined);
        let theta = phi - (r / rho1).acos() - (r / rho2).acos();
        let h = (rho1 * rho1 - r * r).sqrt() + r * theta + (rho2 * rho2 - r * r).sqrt();
        let exact = (h * h + dz * dz).sqrt();
        let err = (len - exact).abs();
        println!("helix rho=({rho1},{rho2}) phi={phi} dz={dz}: length {len:.9}, exact {exact:.9}, error {err:.2e}; unrefined {opensim:.9}");
        worst = worst.max(err / exact);
        assert!(opensim >= exact - 1e-12);
        assert!(ws.wrapped[0]);
    }
    // OpenSim only refines tangency to 0.1 degree, which bounds the error.
    assert!(worst < 2e-5, "relative error {worst}");
}

#[test]
fn quadrant_inside_and_miss() {
    let shape = cyl(0.05, 0.3);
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
    // A segment that passes through the cylinder on the +y side.
    let (a, b) = (V3::new(0.2, 0.02, 0.0), V3::new(-0.2, 0.03, 0.0));
    assert_eq!(seg("all", a, b, &mut out), WrapOutcome::MandatoryWrap);
    assert!(out.r1.y > 0.0 && out.r2.y > 0.0);
    assert_eq!(seg("+y", a, b, &mut out), WrapOutcome::MandatoryWrap);
    // Constrained to -y with both points on +y: OpenSim skips the
    // intersection test (it runs only when a point is on the active side)
    // and returns a plain wrap, round the far (-y) side.
    assert_eq!(seg("-y", a, b, &mut out), WrapOutcome::Wrapped);
    assert!(out.r1.y < 0.0 && out.r2.y < 0.0);
    // A segment clear of the cylinder on the +y side: no wrap unconstrained,
    // and no wrap when the active side is +y either.
    let (c, d) = (V3::new(0.2, 0.08, 0.0), V3::new(-0.2, 0.09, 0.0));
    assert_eq!(seg("all", c, d, &mut out), WrapOutcome::NoWrap);
    assert_eq!(seg("+y", c, d, &mut out), WrapOutcome::NoWrap);
    // With -y active, a far-side wrap is offered even for a clear segment;
    // the path loop takes it only if it is the smallest length change.
    assert_eq!(seg("-y", c, d, &mut out), WrapOutcome::Wrapped);
    assert!(out.r1.y < 0.0);
    // A segment crossing from +y to -y that clears the cylinder on +y, with
    // +y active: OpenSim offers a wrap only if the closest point of the
    // line is not on the active side; here it is, so no wrap.
    let (g, k) = (V3::new(0.3, 0.12, 0.0), V3::new(-0.3, -0.005, 0.0));
    assert_eq!(seg("all", g, k, &mut out), WrapOutcome::NoWrap);
    assert_eq!(seg("+y", g, k, &mut out), WrapOutcome::NoWrap);
    // A point inside.
    assert_eq!(
        seg("all", V3::new(0.01, 0.0, 0.0), d, &mut out),
        WrapOutcome::InsideRadius
    );
    // Beyond the ends of the cylinder: no wrap.
    let (e, f) = (V3::new(0.2, 0.02, 0.4), V3::new(-0.2, 0.03, 0.4));
    assert_eq!(seg("all", e, f, &mut out), WrapOutcome::NoWrap);
}

/// The wrapped length varies continuously as the insertion moves through
/// the onset of wrapping, and its derivative matches central differences.
#[test]
fn continuity_and_finite_differences() {
    let shape = cyl(0.03, 0.4);
    let sp = spec(&shape, "all", V3::new(0.3, -0.2, 0.0));
    let mut ws = WrapWorkspace::new();
    let p1 = V3::new(0.12, 0.05, -0.04);
    let path = |s: f64| V3::new(-0.1, -0.12 + 0.3 * s, 0.06 - 0.05 * s);
    let n = 2000;
    let mut prev = two_point_length(&mut ws, &sp, p1, path(0.0));
    let mut max_jump = 0.0f64;
    let mut wrapped_s = Vec::new();
    for i in 1..=n {
        let s = i as f64 / n as f64;
        let l = two_point_length(&mut ws, &sp, p1, path(s));
        if ws.wrapped[0] {
            wrapped_s.push(s);
        }
        max_jump = max_jump.max((l - prev).abs());
        prev = l;
    }
    // Step in the insertion is 0.3/2000 * |direction| < 1.6e-4 m, which
    // bounds the change of the length; a jump would exceed it.
    let wrapped_count = wrapped_s.len();
    println!("max length change per step {max_jump:.3e}, wrapped in {wrapped_count}/{n} steps");
    assert!(wrapped_count > 100 && wrapped_count < n);
    assert!(max_jump < 1.6e-4);
    // dL/ds against central differences at wrapped configurations, compared
    // with the straight-line derivative of the tangent segments (the
    // surface part's derivative is the projection of the point velocity on
    // the unit tangent at the insertion end).
    let mut worst = 0.0f64;
    for k in [1, 2, 3] {
        let s = wrapped_s[k * wrapped_count / 4];
        let h = 1e-6;
        let lp = two_point_length(&mut ws, &sp, p1, path(s + h));
        let lm = two_point_length(&mut ws, &sp, p1, path(s - h));
        let fd = (lp - lm) / (2.0 * h);
        two_point_length(&mut ws, &sp, p1, path(s));
        assert!(ws.wrapped[0]);
        let n_ = ws.positions.len();
        let t = (ws.positions[n_ - 1] - ws.positions[n_ - 2]).normalize();
        let analytic = t.dot(&V3::new(0.0, 0.3, -0.05));
        worst = worst.max((fd - analytic).abs());
    }
    println!("cylinder dL/ds: worst |fd - analytic| = {worst:.2e}");
    assert!(worst < 1e-3);
}
