//! Derivatives of the assembler's problem against central differences.

use nalgebra::{DMatrix, Vector3};

use msk_ik::tasks::Tasks;
use msk_mechanics::kinematics::{self, Data};

use super::problem::Problem;
use crate::ipopt::Nlp;

/// The goal's gradient and the constraint Jacobian over the free q
/// match central differences on the cyclist model (two couplers, 54
/// locked coordinates; two locked ones held out of the problem), markers
/// offset from a perturbed pose.
#[test]
fn goal_gradient_and_constraint_jacobian_match_finite_differences() {
    let name = "goal_gradient_and_constraint_jacobian_match_finite_differences";
    let Some(path) = msk_test_support::reference::reference_file(
        name,
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
    ) else {
        return;
    };
    let model = msk_model::osim::read(&path).unwrap().model;
    let names: Vec<String> = model.markers.iter().map(|m| m.name.clone()).collect();
    let tasks = Tasks::resolve(&model, &names, &[], None, "test", "-").unwrap();
    let n = model.coordinates.len();
    let q0: Vec<f64> = (0..n).map(|k| 0.05 * ((k as f64) * 0.7).sin()).collect();
    let mut d = Data::new(&model);
    kinematics::update_positions(&model, &mut d, &vec![0.0; n]);
    let frame: Vec<Vector3<f64>> = model
        .markers
        .iter()
        .enumerate()
        .map(|(i, m)| {
            kinematics::station_position(&model, &d, m.body, &m.location)
                + Vector3::new(0.01, -0.02, 0.001 * i as f64)
        })
        .collect();
    let locked: Vec<usize> = (0..n).filter(|&k| model.coordinates[k].locked).collect();
    assert!(locked.len() > 2);
    let held = &locked[..2];
    let mut p = Problem::new(&model, &tasks, &frame, vec![], held, &q0, 0.0).unwrap();
    let x0 = p.free_values(&q0);
    let nx = x0.len();
    assert_eq!(nx, n - 2);
    let m = p.rows.len();
    assert_eq!(
        m,
        locked.len() - 2 + 2,
        "locks not held plus the two couplers"
    );
    let mut g = vec![0.0; nx];
    p.eval_grad_f(&x0, &mut g);
    let mut jac = DMatrix::zeros(m, nx);
    p.eval_jac_c(&x0, &mut jac);
    let (mut worst_g, mut worst_j) = (0.0f64, 0.0f64);
    let h = 1e-6;
    let (mut cp, mut cm) = (vec![0.0; m], vec![0.0; m]);
    for k in 0..nx {
        let mut xp = x0.clone();
        xp[k] += h;
        let fp = p.eval_f(&xp);
        p.eval_c(&xp, &mut cp);
        xp[k] -= 2.0 * h;
        let fm = p.eval_f(&xp);
        p.eval_c(&xp, &mut cm);
        let fd = (fp - fm) / (2.0 * h);
        worst_g = worst_g.max((fd - g[k]).abs() / g[k].abs().max(1e-3));
        for r in 0..m {
            worst_j = worst_j.max(((cp[r] - cm[r]) / (2.0 * h) - jac[(r, k)]).abs());
        }
    }
    assert!(
        worst_g < 1e-6,
        "gradient vs central differences: {worst_g:e}"
    );
    assert!(
        worst_j < 1e-8,
        "Jacobian vs central differences: {worst_j:e}"
    );
}
