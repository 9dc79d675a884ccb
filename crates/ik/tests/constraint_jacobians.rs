//! Finite-difference checks of the constraint machinery: the coupler
//! chain rule `dq/dz` (lfb_pose2sim: linear and spline couplers) and the
//! loop-constraint Jacobian of the box-lift weld (position rows at any
//! pose; all six rows at a closed pose, where the rotation rows are exact).

mod support;

use msk_ik::constraints::{CoordinateMap, LoopConstraints};
use msk_mechanics::kinematics::{self, Data};
use msk_test_support::reference::reference_file;

#[test]
fn coupler_chain_rule_matches_finite_differences() {
    let Some(path) = reference_file(
        "coupler_chain_rule_matches_finite_differences",
        "spine-models/lfb_pose2sim/Model_Pose2Sim_muscles_flex.osim",
    ) else {
        return;
    };
    let model = msk_model::osim::read(&path).expect("model").model;
    let mut map = CoordinateMap::new(&model).expect("map");
    let m = map.nfree();
    let n = model.coordinates.len();
    let z: Vec<f64> = (0..m).map(|i| 0.05 + 0.01 * (i as f64).sin()).collect();
    let mut q = vec![0.0; n];
    map.expand(&z, &mut q);
    let (column, factor) = (map.column.clone(), map.factor.clone());
    let h = 1e-6;
    let mut worst = 0.0f64;
    for i in 0..m {
        let (mut zp, mut zm) = (z.clone(), z.clone());
        zp[i] += h;
        zm[i] -= h;
        let (mut qp, mut qm) = (vec![0.0; n], vec![0.0; n]);
        map.expand(&zp, &mut qp);
        map.expand(&zm, &mut qm);
        for k in 0..n {
            let fd = (qp[k] - qm[k]) / (2.0 * h);
            let analytic = if column[k] == Some(i) { factor[k] } else { 0.0 };
            worst = worst.max((fd - analytic).abs());
        }
    }
    eprintln!("dq/dz: worst difference from central differences {worst:.2e}");
    assert!(worst < 1e-6, "{worst}");
    assert!(map.coupler_error(&q) < 1e-15);
}

#[test]
fn weld_jacobian_matches_finite_differences() {
    let model = support::lift::lift_model(true);
    let mut map = CoordinateMap::new(&model).expect("map");
    let mut loops = LoopConstraints::new(&model);
    let (m, n, rows) = (map.nfree(), model.coordinates.len(), loops.rows());
    assert_eq!(rows, 6);
    let mut data = Data::new(&model);
    let mut q = vec![0.0; n];
    let (mut c, mut cz) = (vec![0.0; rows], vec![0.0; rows * m]);
    let mut check = |z: &[f64], rows_checked: std::ops::Range<usize>| {
        map.expand(z, &mut q);
        kinematics::update_positions(&model, &mut data, &q);
        loops.evaluate(&model, &data, &map, &mut c, &mut cz);
        let analytic = cz.clone();
        let h = 1e-6;
        let mut worst = 0.0f64;
        for i in 0..m {
            let mut cp = vec![0.0; rows];
            let mut cm = vec![0.0; rows];
            for (sign, out) in [(1.0, &mut cp), (-1.0, &mut cm)] {
                let mut zz = z.to_vec();
                zz[i] += sign * h;
                map.expand(&zz, &mut q);
                kinematics::update_positions(&model, &mut data, &q);
                loops.residual(&data, out);
            }
            for r in rows_checked.clone() {
                let fd = (cp[r] - cm[r]) / (2.0 * h);
                worst = worst.max((fd - analytic[r * m + i]).abs());
            }
        }
        worst
    };
    // A closed pose (the fixture's lift) and an open one (arms apart).
    let closed_q = support::lift::lift_pose(&model, 0.7);
    let mut z = vec![0.0; m];
    map_restrict(&model, &closed_q, &mut z);
    let closed = check(&z, 0..6);
    for (i, v) in z.iter_mut().enumerate() {
        *v += 0.1 * ((i * 7) as f64).cos();
    }
    let open = check(&z, 3..6);
    eprintln!(
        "weld Jacobian: closed pose (6 rows) {closed:.2e}, open pose (position rows) {open:.2e}"
    );
    assert!(closed < 1e-8 && open < 1e-8, "{closed} {open}");
}

fn map_restrict(model: &msk_model::model::Model, q: &[f64], z: &mut [f64]) {
    CoordinateMap::new(model).expect("map").restrict(q, z);
}
