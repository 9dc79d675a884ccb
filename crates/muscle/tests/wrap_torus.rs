//! WrapTorus: a path in a meridional plane over the inner side of the tube
//! is a circular arc of the tube's radius.

mod wrap_common;

use msk_model::model::WrapShape;
use msk_muscle::wrap::WrapWorkspace;
use wrap_common::{spec, two_point_length, V3};

#[test]
fn meridional_arc_closed_form() {
    let (big_r, r) = (0.2, 0.03);
    let shape = WrapShape::Torus {
        inner_radius: r,
        outer_radius: big_r,
    };
    let sp = spec(&shape, "all", V3::zeros());
    let mut ws = WrapWorkspace::new();
    for h in [0.05, 0.08, 0.12] {
        // Vertical segment at x = R - r/2 through the tube, in the plane y = 0.
        let p1 = V3::new(big_r - r / 2.0, 0.0, h);
        let p2 = V3::new(big_r - r / 2.0, 0.0, -h);
        let len = two_point_length(&mut ws, &sp, p1, p2);
        assert!(ws.wrapped[0]);
        let d = ((r / 2.0).powi(2) + h * h).sqrt();
        let alpha = h.atan2(r / 2.0);
        let theta = 2.0 * alpha - 2.0 * (r / d).acos();
        let exact = 2.0 * (d * d - r * r).sqrt() + r * theta;
        println!(
            "torus h={h}: length {len:.10}, exact {exact:.10}, diff {:.2e}",
            len - exact
        );
        assert!((len - exact).abs() < 1e-9);
        // The wrap is on the side facing the torus's centre.
        assert!(ws.results[0].r1.x < big_r && ws.results[0].r2.x < big_r);
    }
}
