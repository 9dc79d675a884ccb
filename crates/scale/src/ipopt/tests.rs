//! Checks of the IPOPT replica on problems with known solutions.

use nalgebra::{DMatrix, DVector};

use super::hessian::LimMem;
use super::{solve, Evals, Iterate, Nlp, Options, Status};

/// `1/2 |x - a|^2` subject to `A x = b`.
struct Qp {
    a: Vec<f64>,
    rows: Vec<(Vec<f64>, f64)>,
}

impl Nlp for Qp {
    fn eval_f(&mut self, x: &[f64]) -> f64 {
        x.iter()
            .zip(&self.a)
            .map(|(x, a)| 0.5 * (x - a).powi(2))
            .sum()
    }
    fn eval_grad_f(&mut self, x: &[f64], g: &mut [f64]) {
        for ((g, x), a) in g.iter_mut().zip(x).zip(&self.a) {
            *g = x - a;
        }
    }
    fn eval_c(&mut self, x: &[f64], c: &mut [f64]) {
        for (c, (row, b)) in c.iter_mut().zip(&self.rows) {
            *c = row.iter().zip(x).map(|(r, x)| r * x).sum::<f64>() - b;
        }
    }
    fn eval_jac_c(&mut self, _x: &[f64], jac: &mut DMatrix<f64>) {
        for (r, (row, _)) in self.rows.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                jac[(r, j)] = *v;
            }
        }
    }
}

/// The projection of `a` onto `x0 + x1 = 1` with `x2` held at 0.3 by a
/// constraint and `x3` bounded to `[0, 0.5]`: the solution is known in
/// closed form, and IPOPT reaches it to its tolerances.
#[test]
fn equality_constrained_projection_with_a_bound() {
    let mut qp = Qp {
        a: vec![0.8, 0.6, 0.0, 0.9],
        rows: vec![
            (vec![1.0, 1.0, 0.0, 0.0], 1.0),
            (vec![0.0, 0.0, 1.0, 0.0], 0.3),
        ],
    };
    let inf = f64::INFINITY;
    let out = solve(
        &mut qp,
        &[0.0, 0.0, 0.3, 0.2],
        &[-inf, -inf, -inf, 0.0],
        &[inf, inf, inf, 0.5],
        2,
        &Options::assembler(1e-8),
    )
    .unwrap();
    assert_eq!(out.status, Status::Converged);
    // x0 + x1 = 1 splits the excess 0.4 evenly; x3 stops at its bound.
    let want = [0.6, 0.4, 0.3, 0.5];
    for (x, w) in out.x.iter().zip(want) {
        assert!((x - w).abs() < 1e-6, "{:?}", out.x);
    }
}

/// The dense compact matrix equals the BFGS updates applied one after
/// the other from `sigma I` (the limited-memory matrix IPOPT builds).
#[test]
fn compact_limited_memory_matrix_equals_sequential_bfgs() {
    let n = 4;
    let mut lm = LimMem::new(n, 10);
    let quad = DMatrix::from_row_slice(
        4,
        4,
        &[
            4.0, 1.0, 0.0, 0.5, 1.0, 3.0, 0.2, 0.0, 0.0, 0.2, 2.0, 0.1, 0.5, 0.0, 0.1, 1.0,
        ],
    );
    let mut xs = Vec::new();
    let mut info = String::new();
    for k in 0..4 {
        let x = DVector::from_iterator(n, (0..n).map(|i| ((k * 3 + i) as f64 * 0.7).sin()));
        let ev = Evals {
            f: 0.0,
            grad: &quad * &x,
            c: DVector::zeros(0),
            jac: DMatrix::zeros(0, n),
        };
        let it = Iterate {
            x: x.clone(),
            y: DVector::zeros(0),
            zl: DVector::zeros(0),
            zu: DVector::zeros(0),
        };
        lm.update(&it, &ev, &mut info);
        xs.push(x);
    }
    assert!(info.is_empty(), "{info}");
    let pairs: Vec<(DVector<f64>, DVector<f64>)> = xs
        .windows(2)
        .map(|w| {
            let s = &w[1] - &w[0];
            let y = &quad * &s;
            (s, y)
        })
        .collect();
    let (s_last, y_last) = pairs.last().unwrap();
    let sigma = s_last.dot(y_last) / s_last.norm_squared();
    let mut b = DMatrix::identity(n, n) * sigma;
    for (s, y) in &pairs {
        let bs = &b * s;
        b = &b - &bs * bs.transpose() / s.dot(&bs) + y * y.transpose() / s.dot(y);
    }
    let diff = (lm.w() - &b).amax();
    assert!(diff < 1e-12, "compact vs sequential: {diff:e}");
}

/// A constraint given twice makes the Jacobian rank deficient: the
/// perturbation handler regularizes the constraint block (`delta_c`) until
/// it declares the Jacobian degenerate, and the solution is the same as
/// with the constraint once.
#[test]
fn duplicated_constraint_is_regularized_and_solved() {
    let row = vec![1.0, 1.0, 0.0, 0.0];
    let mut qp = Qp {
        a: vec![0.8, 0.6, 0.0, 0.9],
        rows: vec![
            (row.clone(), 1.0),
            (row, 1.0),
            (vec![0.0, 0.0, 1.0, 0.0], 0.3),
        ],
    };
    let inf = f64::INFINITY;
    let out = solve(
        &mut qp,
        &[0.0, 0.0, 0.3, 0.2],
        &[-inf, -inf, -inf, 0.0],
        &[inf, inf, inf, 0.5],
        3,
        &Options::assembler(1e-8),
    )
    .unwrap();
    assert_eq!(out.status, Status::Converged);
    let info: String = out.log.iter().map(|l| l.info.as_str()).collect();
    assert!(
        info.contains("Dj"),
        "the Jacobian is found degenerate: {info}"
    );
    let want = [0.6, 0.4, 0.3, 0.5];
    for (x, w) in out.x.iter().zip(want) {
        assert!((x - w).abs() < 1e-6, "{:?}", out.x);
    }
}
