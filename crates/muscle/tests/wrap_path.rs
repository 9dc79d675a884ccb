//! The path loop (GeometryPath::applyWrapObjects): ranges, inactive points,
//! several wraps, frames, and the point sequence.

use msk_model::model::WrapShape;
use msk_muscle::wrap::{
    body_fixed_xyz_pose, ApplyOptions, PathElement, PathWrapSpec, Quadrant, WrapMethod,
    WrapWorkspace,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

type V3 = Vector3<f64>;

fn cyl_spec(shape: &WrapShape, object: usize, at: V3, range: [i32; 2]) -> PathWrapSpec<'_> {
    PathWrapSpec {
        object,
        shape,
        quadrant: Quadrant::All,
        method: WrapMethod::Hybrid,
        active: true,
        range,
        body_to_ground: Isometry3::translation(at.x, at.y, at.z),
        object_in_body: body_fixed_xyz_pose(&V3::zeros(), &V3::zeros()),
    }
}

fn straight(points: &[V3]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// A cylinder across the segment B-C: wrapped with range -1 or [2, 3],
/// not with range [1, 2] (OpenSim considers only segments inside the range).
#[test]
fn range_restricts_segments() {
    let shape = WrapShape::Cylinder {
        radius: 0.02,
        length: 0.2,
    };
    let pts = [
        V3::new(0.0, 0.3, 0.0),
        V3::new(0.1, 0.01, 0.0),
        V3::new(-0.1, 0.01, 0.0),
    ];
    let mut ws = WrapWorkspace::new();
    let opts = ApplyOptions::default();
    for (range, expect) in [([-1, -1], true), ([2, 3], true), ([1, 2], false)] {
        let w = [cyl_spec(&shape, 0, V3::zeros(), range)];
        let l = ws.apply(&pts, &[true; 3], &w, &opts);
        assert_eq!(ws.wrapped[0], expect, "{range:?}");
        if expect {
            assert_eq!(ws.elements[2], PathElement::WrapStart(0));
            assert!(l > straight(&pts));
        } else {
            assert_eq!(l, straight(&pts));
        }
    }
    // An inactive middle point drops out (the straight A-C clears the
    // cylinder), and the range still counts it: [2, 3] then holds a single
    // active point and no segment.
    for range in [[-1, -1], [2, 3]] {
        let w = [cyl_spec(&shape, 0, V3::zeros(), range)];
        let l = ws.apply(&pts, &[true, false, true], &w, &opts);
        assert!(!ws.wrapped[0]);
        assert_eq!(l, (pts[2] - pts[0]).norm());
    }
}

/// Two cylinders over two different segments: the total is the sum of
/// each segment wrapped on its own (they do not interact), and moving
/// everything rigidly leaves the length unchanged.
#[test]
fn two_wraps_and_rigid_motion() {
    let s1 = WrapShape::Cylinder {
        radius: 0.02,
        length: 0.2,
    };
    let s2 = WrapShape::Cylinder {
        radius: 0.015,
        length: 0.2,
    };
    let c1 = V3::new(0.0, 0.0, 0.0);
    let c2 = V3::new(0.0, 0.3, 0.0);
    let pts = [
        V3::new(0.1, 0.01, 0.0),
        V3::new(-0.1, 0.01, 0.0),
        V3::new(-0.1, 0.29, 0.02),
        V3::new(0.1, 0.31, -0.01),
    ];
    let mut ws = WrapWorkspace::new();
    let opts = ApplyOptions::default();
    let both = [
        cyl_spec(&s1, 0, c1, [-1, -1]),
        cyl_spec(&s2, 1, c2, [-1, -1]),
    ];
    let l = ws.apply(&pts, &[true; 4], &both, &opts);
    assert!(ws.wrapped[0] && ws.wrapped[1]);
    // A lone cylinder is refined only on request (OpenSim refines it on
    // paths with several wraps, as here).
    let refined = ApplyOptions {
        consistent_tangents: true,
        ..opts
    };
    let l1 = ws.apply(
        &pts[..2],
        &[true; 2],
        &[cyl_spec(&s1, 0, c1, [-1, -1])],
        &refined,
    );
    let l2 = ws.apply(
        &pts[2..],
        &[true; 2],
        &[cyl_spec(&s2, 1, c2, [-1, -1])],
        &refined,
    );
    let lm = (pts[2] - pts[1]).norm();
    println!("two wraps: {l:.12} vs parts {:.12}", l1 + lm + l2);
    assert!((l - (l1 + lm + l2)).abs() < 1e-12);

    let g = Isometry3::from_parts(
        Translation3::new(0.3, -1.0, 0.7),
        UnitQuaternion::from_euler_angles(0.4, -1.1, 2.0),
    );
    let moved: Vec<V3> = pts
        .iter()
        .map(|p| g.transform_point(&(*p).into()).coords)
        .collect();
    let mut both_moved = both;
    for w in &mut both_moved {
        w.body_to_ground = g * w.body_to_ground;
    }
    let lg = ws.apply(&moved, &[true; 4], &both_moved, &opts);
    println!("rigid motion: {l:.12} vs {lg:.12}");
    assert!((l - lg).abs() < 1e-9);

    // The point sequence runs from origin to insertion, and its polyline
    // length equals the path length to the surface sampling's chord error.
    let mut seq = Vec::new();
    ws.point_sequence(&both_moved, &mut seq);
    assert_eq!(seq.first(), moved.first());
    assert_eq!(seq.last(), moved.last());
    let poly = straight(&seq);
    println!(
        "point sequence: {} points, polyline {poly:.9} vs length {lg:.9}",
        seq.len()
    );
    assert!(seq.len() > 6);
    assert!(poly <= lg + 1e-12 && lg - poly < 1e-4);
}

/// A lone cylinder wrap: OpenSim (4.4 and later) leaves its tangent points
/// unrefined, with visualization on or off (off only samples two surface
/// points); refining them (as for paths with several wraps) leaves a
/// perpendicular path unchanged and shortens a skew one.
#[test]
fn cylinder_single_wrap_refinement() {
    let shape = WrapShape::Cylinder {
        radius: 0.05,
        length: 0.5,
    };
    let w = [cyl_spec(&shape, 0, V3::zeros(), [-1, -1])];
    let mut ws = WrapWorkspace::new();
    let on = ApplyOptions::default();
    let off = ApplyOptions {
        visualization_enabled: false,
        ..ApplyOptions::default()
    };
    let refined = ApplyOptions {
        consistent_tangents: true,
        ..ApplyOptions::default()
    };
    let flat = [V3::new(0.2, 0.02, 0.0), V3::new(-0.2, 0.03, 0.0)];
    let a = ws.apply(&flat, &[true; 2], &w, &on);
    let c = ws.apply(&flat, &[true; 2], &w, &refined);
    assert!((a - c).abs() < 1e-15);
    let skew = [V3::new(0.2, 0.02, -0.1), V3::new(-0.2, 0.03, 0.12)];
    let a = ws.apply(&skew, &[true; 2], &w, &on);
    let many = ws.results[0].surface_points.len();
    let b = ws.apply(&skew, &[true; 2], &w, &off);
    assert_eq!(ws.results[0].surface_points.len(), 2);
    assert!(many > 2);
    assert!((a - b).abs() < 1e-15, "{a} {b}");
    let c = ws.apply(&skew, &[true; 2], &w, &refined);
    println!("helix without/with tangent refinement: {a:.9} / {c:.9}");
    assert!(c < a && a - c < 1e-3);
}
