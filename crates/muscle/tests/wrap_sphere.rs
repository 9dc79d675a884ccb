//! WrapSphere: OpenSim's perpendicular test, the great-circle closed form,
//! quadrants, inside and miss cases.

mod wrap_common;

use msk_model::model::WrapShape;
use msk_muscle::wrap::{
    wrap_segment, Quadrant, SegmentOptions, WrapMethod, WrapOutcome, WrapResult, WrapWorkspace,
};
use std::f64::consts::PI;
use wrap_common::{perpendicular_errors, spec, two_point_length, V3};

/// testGeometryPathWrapping.cpp TEST_CASE "WrapSphere": every rotation and
/// the "+y" quadrant it checks; length to 1e-6, moment arm to 1e-4.
#[test]
fn perpendicular_arc_closed_form() {
    let r = 0.5;
    let shape = WrapShape::Sphere { radius: r };
    let h = PI / 2.0;
    for (quadrant, rot) in [
        ("all", V3::zeros()),
        ("all", V3::new(0.0, 0.0, h)),
        ("all", V3::new(0.0, 0.0, PI)),
        ("all", V3::new(0.0, 0.0, -h)),
        ("all", V3::new(0.0, h, 0.0)),
        ("all", V3::new(0.0, PI, 0.0)),
        ("all", V3::new(0.0, -h, 0.0)),
        ("all", V3::new(h, 0.0, 0.0)),
        ("all", V3::new(PI, 0.0, 0.0)),
        ("all", V3::new(-h, 0.0, 0.0)),
        ("+y", V3::zeros()),
    ] {
        let (len_err, ma_err) = perpendicular_errors(&shape, quadrant, rot, r);
        println!(
            "sphere {quadrant} {rot:?}: length error {len_err:.2e}, moment arm error {ma_err:.2e}"
        );
        assert!(len_err < 1e-6 && ma_err < 1e-4);
    }
}

/// Arbitrary 3-D points: tangent lengths plus r times the great-circle
/// angle between the tangent points.
#[test]
fn great_circle_closed_form() {
    let r = 0.07;
    let shape = WrapShape::Sphere { radius: r };
    let sp = spec(&shape, "all", V3::new(0.4, -0.3, 1.1));
    let mut ws = WrapWorkspace::new();
    let mut worst = 0.0f64;
    for (p1, p2) in [
        (V3::new(0.2, 0.03, 0.05), V3::new(-0.15, -0.01, 0.02)),
        (V3::new(0.1, 0.1, 0.1), V3::new(-0.1, -0.12, -0.05)),
        (V3::new(0.0, 0.3, 0.01), V3::new(0.02, -0.25, -0.03)),
    ] {
        let len = two_point_length(&mut ws, &sp, p1, p2);
        assert!(ws.wrapped[0]);
        let (d1, d2) = (p1.norm(), p2.norm());
        let theta = p1.angle(&p2) - (r / d1).acos() - (r / d2).acos();
        let exact = (d1 * d1 - r * r).sqrt() + r * theta + (d2 * d2 - r * r).sqrt();
        println!("sphere great circle: length {len:.12}, exact {exact:.12}");
        worst = worst.max((len - exact).abs());
    }
    assert!(worst < 1e-12, "{worst}");
}

#[test]
fn quadrant_inside_and_miss() {
    let shape = WrapShape::Sphere { radius: 0.05 };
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
    assert_eq!(seg("all", a, b, &mut out), WrapOutcome::Wrapped);
    assert!(out.r1.y > 0.0 && out.r2.y > 0.0 && out.length > 0.0);
    let short = out.length;
    // Constrained to -y: the wrap goes round the -y side, which is longer.
    assert_eq!(seg("-y", a, b, &mut out), WrapOutcome::Wrapped);
    assert!(out.r1.y < 0.0 && out.r2.y < 0.0 && out.length > short);
    // +y active, a point on the active side, the segment intersects: mandatory.
    assert_eq!(seg("+y", a, b, &mut out), WrapOutcome::MandatoryWrap);
    // A miss, and a point inside.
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
    // The whole path: a segment through the -y half with +y active is sent
    // round the +y side; a segment that misses is left straight even then.
    let sp = spec(&shape, "+y", V3::zeros());
    let mut ws = WrapWorkspace::new();
    two_point_length(
        &mut ws,
        &sp,
        V3::new(0.2, -0.02, 0.0),
        V3::new(-0.2, -0.03, 0.0),
    );
    assert!(ws.wrapped[0] && ws.results[0].r1.y > 0.0);
    let (c, d) = (V3::new(0.2, -0.08, 0.0), V3::new(-0.2, -0.09, 0.0));
    let l = two_point_length(&mut ws, &sp, c, d);
    assert!(!ws.wrapped[0]);
    assert!((l - (c - d).norm()).abs() < 1e-15);
}
