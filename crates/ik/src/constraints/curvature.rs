//! The loop constraints' curvature: derivatives of their Jacobian with
//! respect to the unknowns, contracted with row weights, analytically.
//!
//! The solver's SQP step needs `sum_r nu_r dC[r, i]/dz_j` (the multiplier-
//! weighted constraint Hessian) and the same with each degenerate
//! direction's weights. Each loop row block is a difference of two frame
//! Jacobians, so in the coordinates `q` the derivative is
//! [`kinematics::frame_jacobian_derivative`] of the two frames, one pass
//! over each path to ground. The unknowns `z` reach `q` through the
//! couplers: `dq_k/dz = F_k` along one unknown, so by the chain rule
//!
//! ```text
//! dC[r, i]/dz_j = sum_{k->i, l->j} F_k F_l dJ[r, k]/dq_l
//!               + [i = j] sum_{k->i} J[r, k] d2q_k/dz_i2
//! ```
//!
//! with `d2q/dz2` of a coupler `q_d = s f(q_i)` equal to `s (f'' F_i^2 +
//! f' d2q_i/dz2)`. The rotation rows differentiate the angular Jacobian
//! (`omega_2 - omega_1`), which is the Jacobian the solver uses; the
//! result is not symmetric, and the solver symmetrizes it.

use nalgebra::Vector6;

use msk_mechanics::kinematics::{self, Data};
use msk_model::model::Model;

use super::{CoordinateMap, LoopConstraints, Role};

/// Workspace for [`LoopCurvature::evaluate`], sized once per model.
#[derive(Debug, Clone)]
pub struct LoopCurvature {
    /// The contraction in coordinates, `n x n` (Jacobian column, then the
    /// coordinate it is differentiated by).
    in_q: Vec<f64>,
    /// Per coordinate: `d2q_k/dz2` along its unknown.
    second: Vec<f64>,
    /// Per coordinate: the weighted Jacobian `sum_r w_r J[r, k]`.
    weighted: Vec<f64>,
    /// A frame Jacobian, `6 x n` column-major.
    jac: Vec<f64>,
}

impl LoopCurvature {
    /// A workspace for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.coordinates.len();
        Self {
            in_q: vec![0.0; n * n],
            second: vec![0.0; n],
            weighted: vec![0.0; n],
            jac: vec![0.0; 6 * n],
        }
    }

    /// For each of `sets` weight vectors (`weight(s, r)` for set `s`, row
    /// `r` of the loop constraints), `sum_r w_r dC[r, i]/dz_j` into
    /// `out[s m^2 + i m + j]` (overwritten), where `C` is the Jacobian
    /// [`LoopConstraints::evaluate`] gives. `data` is at the positions
    /// stage for `q`, and `map` was expanded at the same point (its
    /// `column` and `factor`). Allocates nothing.
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate(
        &mut self,
        loops: &LoopConstraints,
        model: &Model,
        data: &Data,
        map: &CoordinateMap,
        q: &[f64],
        weight: impl Fn(usize, usize) -> f64,
        sets: usize,
        out: &mut [f64],
    ) {
        let m = map.nfree();
        let n = model.coordinates.len();
        let curved = self.coupler_second_derivatives(map, q);
        for s in 0..sets {
            self.in_q.fill(0.0);
            self.weighted.fill(0.0);
            let mut r = 0;
            for (_, item) in &loops.items {
                let ([(b1, p1), (b2, p2)], angular) = item.frames();
                // Rows: angular (welds only), then linear.
                let w = if angular {
                    Vector6::from_fn(|i, _| weight(s, r + i))
                } else {
                    Vector6::from_fn(|i, _| if i < 3 { 0.0 } else { weight(s, r + i - 3) })
                };
                r += if angular { 6 } else { 3 };
                for (body, point, w) in [(b2, p2, w), (b1, p1, -w)] {
                    kinematics::frame_jacobian_derivative(
                        model,
                        data,
                        body,
                        &point,
                        &w,
                        &mut self.in_q,
                    );
                    if curved {
                        kinematics::frame_jacobian(model, data, body, &point, &mut self.jac);
                        for (k, g) in self.weighted.iter_mut().enumerate() {
                            *g += (0..6)
                                .map(|row| w[row] * self.jac[6 * k + row])
                                .sum::<f64>();
                        }
                    }
                }
            }
            let block = &mut out[s * m * m..(s + 1) * m * m];
            block.fill(0.0);
            for k in 0..n {
                let Some(i) = map.column[k] else { continue };
                let fk = map.factor[k];
                if fk == 0.0 {
                    continue;
                }
                let row = &self.in_q[k * n..(k + 1) * n];
                for (l, &v) in row.iter().enumerate() {
                    if let Some(j) = map.column[l] {
                        block[i * m + j] += fk * map.factor[l] * v;
                    }
                }
                if curved {
                    block[i * m + i] += self.second[k] * self.weighted[k];
                }
            }
        }
    }

    /// `d2q_k/dz2` of every coordinate into `second` (zero but for coupler
    /// dependents); whether any is non-zero.
    fn coupler_second_derivatives(&mut self, map: &CoordinateMap, q: &[f64]) -> bool {
        self.second.fill(0.0);
        let mut curved = false;
        for c in &map.couplers {
            if !matches!(map.roles[c.dependent], Role::Dependent(_)) {
                continue;
            }
            let [_, d1, d2] = c.function.eval(q[c.independent]);
            let f = map.factor[c.independent];
            let v = c.scale * (d2 * f * f + d1 * self.second[c.independent]);
            self.second[c.dependent] = v;
            curved |= v != 0.0;
        }
        curved
    }
}
