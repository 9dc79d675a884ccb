//! The analytic loop-constraint curvature (`LoopCurvature`, what the SQP
//! step's multiplier-weighted Hessian is built from) against central
//! differences of the constraint Jacobian (`LoopConstraints::evaluate`):
//! on the box-lift fixture at a closed pose of its lift, and at a random
//! open pose of the same model with a coupler (a non-linear function, so
//! `d2q/dz2` is not zero) and a point constraint added; also the
//! 5-degree-of-freedom arms.

mod support;

use msk_fixtures::closed_loop::{lift_model_with, lift_pose_with, Arms};
use msk_ik::constraints::{CoordinateMap, LoopConstraints, LoopCurvature};
use msk_mechanics::kinematics::{self, Data};
use msk_model::function::Function;
use msk_model::model::{Constraint, Model};
use nalgebra::Vector3;

/// Largest difference between the analytic contraction and central
/// differences, relative to the largest entry, over two weight sets at `z`.
fn relative_difference(model: &Model, z: &[f64]) -> f64 {
    let mut map = CoordinateMap::new(model).expect("map");
    let mut loops = LoopConstraints::new(model);
    let mut curvature = LoopCurvature::new(model);
    let (m, n, rows) = (map.nfree(), model.coordinates.len(), loops.rows());
    let weights: Vec<Vec<f64>> = (0..2)
        .map(|s| {
            (0..rows)
                .map(|r| ((3 * r + 5 * s) as f64 + 0.5).sin())
                .collect()
        })
        .collect();
    let mut data = Data::new(model);
    let mut q = vec![0.0; n];
    let (mut c, mut cz) = (vec![0.0; rows], vec![0.0; rows * m]);
    map.expand(z, &mut q);
    kinematics::update_positions(model, &mut data, &q);
    let mut analytic = vec![0.0; 2 * m * m];
    curvature.evaluate(
        &loops,
        model,
        &data,
        &map,
        &q,
        |s, r| weights[s][r],
        2,
        &mut analytic,
    );
    let h = 1e-6;
    let (mut worst, mut largest) = (0.0f64, 0.0f64);
    for j in 0..m {
        let mut side = |sign: f64| -> Vec<f64> {
            let mut zz = z.to_vec();
            zz[j] += sign * h;
            map.expand(&zz, &mut q);
            kinematics::update_positions(model, &mut data, &q);
            loops.evaluate(model, &data, &map, &mut c, &mut cz);
            cz.clone()
        };
        let (plus, minus) = (side(1.0), side(-1.0));
        for (s, w) in weights.iter().enumerate() {
            for i in 0..m {
                let fd: f64 = (0..rows)
                    .map(|r| w[r] * (plus[r * m + i] - minus[r * m + i]) / (2.0 * h))
                    .sum();
                worst = worst.max((fd - analytic[s * m * m + i * m + j]).abs());
                largest = largest.max(fd.abs());
            }
        }
    }
    assert!(largest > 0.1, "{largest}");
    worst / largest
}

fn unknowns(model: &Model, q: &[f64]) -> Vec<f64> {
    let map = CoordinateMap::new(model).expect("map");
    let mut z = vec![0.0; map.nfree()];
    map.restrict(q, &mut z);
    z
}

#[test]
fn closed_lift_pose_matches_finite_differences() {
    for arms in [Arms::Seven, Arms::Five] {
        let model = lift_model_with(true, arms);
        let z = unknowns(&model, &lift_pose_with(&model, 0.7, arms));
        let d = relative_difference(&model, &z);
        eprintln!("{arms:?} arms, closed lift pose: relative difference {d:.2e}");
        assert!(d < 1e-6, "{d}");
    }
}

#[test]
fn random_pose_with_a_coupler_and_a_point_constraint_matches_finite_differences() {
    let mut model = lift_model_with(true, Arms::Seven);
    let index = |name: &str| model.coordinate_index(name).expect(name);
    let (elbow, wrist) = (index("elbow_flex_r"), index("wrist_flex_r"));
    let (hand_r, hand_l) = (
        model.body_index("hand_r").expect("hand_r"),
        model.body_index("hand_l").expect("hand_l"),
    );
    model.constraints.push(Constraint::CoordinateCoupler {
        name: "wrist_follows_elbow".into(),
        enforced: true,
        independent: vec![elbow],
        dependent: wrist,
        function: Function::Polynomial(vec![0.3, -0.2, 0.1]),
        scale_factor: 1.5,
    });
    model.constraints.push(Constraint::Point {
        name: "hands".into(),
        enforced: true,
        body1: hand_r,
        location1: Vector3::new(0.01, -0.05, 0.02),
        body2: hand_l,
        location2: Vector3::new(-0.02, -0.04, 0.0),
    });
    let map = CoordinateMap::new(&model).expect("map");
    let z: Vec<f64> = (0..map.nfree())
        .map(|i| 0.6 * ((7 * i) as f64 + 0.3).sin())
        .collect();
    let d = relative_difference(&model, &z);
    eprintln!("random pose, coupler and point constraint: relative difference {d:.2e}");
    assert!(d < 1e-6, "{d}");
}
