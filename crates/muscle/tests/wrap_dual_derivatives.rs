//! The wrap geometry run in dual numbers (what `moment_arms_exact` does)
//! gives the derivative of the `f64` length: for each shape (cylinder with
//! and without a quadrant, sphere, ellipsoid with its three methods, torus)
//! and a two-point path that wraps, the points and the object's pose are
//! moved along a fixed direction and the dual derivative is compared with
//! central differences of the `f64` length (steps 1e-6 and 2e-6 must agree,
//! else the length is not smooth there and the case is counted, not
//! compared). The real part must equal the `f64` length to rounding.

use msk_model::model::WrapShape;
use msk_muscle::wrap::{ApplyOptions, PathWrapSpec, Quadrant, Real, WrapMethod, WrapWorkspace};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use num_dual::Dual64;

type V3 = Vector3<f64>;

const H: f64 = 1e-6;

/// The object's body pose at "time" t: a screw about a fixed axis.
fn pose<T: Real>(t: T) -> Isometry3<T> {
    let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
    let axis = nalgebra::Unit::new_normalize(axis.map(T::from));
    let base = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), T::from(0.2));
    let v = Vector3::new(0.01, -0.02, 0.015).map(T::from);
    Isometry3::from_parts(
        Translation3::from(v * t),
        UnitQuaternion::from_axis_angle(&axis, t * 0.7) * base,
    )
}

fn length<T: Real>(shape: &WrapShape, quadrant: Quadrant, method: WrapMethod, t: T) -> T {
    let (p1, p2) = match shape {
        // Through the tube, near the central circle (radius 0.1).
        WrapShape::Torus { .. } => (V3::new(0.1, 0.01, 0.08), V3::new(0.09, -0.01, -0.08)),
        _ => (V3::new(0.1, 0.02, 0.03), V3::new(-0.1, 0.01, -0.02)),
    };
    let (d1, d2) = (V3::new(0.2, -0.1, 0.3), V3::new(-0.3, 0.2, 0.1));
    let at = |p: V3, d: V3| p.map(T::from) + d.map(T::from) * t;
    let spec = PathWrapSpec {
        object: 0,
        shape,
        quadrant,
        method,
        active: true,
        range: [-1, -1],
        body_to_ground: pose(t),
        object_in_body: Isometry3::identity(),
    };
    let mut ws = WrapWorkspace::<T>::new();
    let l = ws.apply(
        &[at(p1, d1), at(p2, d2)],
        &[true, true],
        std::slice::from_ref(&spec),
        &ApplyOptions::default(),
    );
    assert!(
        ws.wrapped[0],
        "{shape:?} {quadrant:?}: the test path must wrap"
    );
    l
}

#[test]
fn dual_derivative_matches_central_differences_for_every_shape() {
    let cases = [
        (
            WrapShape::Cylinder {
                radius: 0.05,
                length: 0.5,
            },
            Quadrant::All,
            WrapMethod::Hybrid,
        ),
        (
            WrapShape::Cylinder {
                radius: 0.05,
                length: 0.5,
            },
            Quadrant::PosY,
            WrapMethod::Hybrid,
        ),
        (
            WrapShape::Sphere { radius: 0.05 },
            Quadrant::All,
            WrapMethod::Hybrid,
        ),
        (
            WrapShape::Ellipsoid {
                dimensions: V3::new(0.06, 0.04, 0.05),
            },
            Quadrant::All,
            WrapMethod::Hybrid,
        ),
        (
            WrapShape::Ellipsoid {
                dimensions: V3::new(0.06, 0.04, 0.05),
            },
            Quadrant::PosY,
            WrapMethod::Midpoint,
        ),
        (
            WrapShape::Ellipsoid {
                dimensions: V3::new(0.06, 0.04, 0.05),
            },
            Quadrant::All,
            WrapMethod::Axial,
        ),
        (
            WrapShape::Torus {
                inner_radius: 0.03,
                outer_radius: 0.1,
            },
            Quadrant::All,
            WrapMethod::Hybrid,
        ),
    ];
    let (mut compared, mut rough, mut worst) = (0, 0, 0.0f64);
    for (shape, quadrant, method) in &cases {
        let f = |t: f64| length(shape, *quadrant, *method, t);
        let dual = length(shape, *quadrant, *method, Dual64::new(0.0, 1.0));
        // Equal to rounding: the ellipsoid's dual arithmetic rounds a few
        // operations differently (measured: 1 ulp).
        assert!(
            (dual.re - f(0.0)).abs() <= 1e-15,
            "{shape:?}: real part {} vs {}",
            dual.re,
            f(0.0)
        );
        let fd = (f(H) - f(-H)) / (2.0 * H);
        let fd2 = (f(2.0 * H) - f(-2.0 * H)) / (4.0 * H);
        eprintln!(
            "{shape:?} {quadrant:?} {method:?}: L {:.6} dual dL/dt {:.9} fd {fd:.9} fd(2h) {fd2:.9}",
            dual.re, dual.eps
        );
        if (fd - fd2).abs() > 1e-8 {
            rough += 1;
            continue;
        }
        compared += 1;
        worst = worst.max((dual.eps - fd).abs());
        assert!(
            (dual.eps - fd).abs() < 1e-7,
            "{shape:?} {quadrant:?} {method:?}: dual {} fd {fd}",
            dual.eps
        );
    }
    eprintln!("{compared} compared, {rough} not smooth at 1e-6, worst {worst:.2e}");
    assert!(
        compared >= cases.len() - 1,
        "{rough} of {} not smooth",
        cases.len()
    );
}
