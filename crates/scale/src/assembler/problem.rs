//! The problem Simbody's Assembler hands its optimizer for a model: which
//! q are free, the goal and its gradient over them, and the constraint
//! errors (`qerr`) with their Jacobian.
//!
//! - Free q: every coordinate except the locked ones that have a
//!   coordinate reference (`AssemblySolver::setupGoals` locks those with
//!   `lockQ` and unlocks the coordinate).
//! - Constraint errors, unit-scaled as Simbody computes them: a locked
//!   coordinate without a reference keeps its `PrescribedMotion` lock,
//!   `q - v` (`Coordinate::extendAddToSystem`, `PrescribedMotionImpl`); a
//!   prescribed coordinate `q - f(t)`; an enforced coupler
//!   `s f(q_indep) - q_dep` (`CoordinateCouplerConstraint`'s
//!   `CompoundFunction`, `CoordinateCouplerImpl::calcPositionErrors`).
//! - Bounds: the range of every free clamped coordinate (`restrictQ`).
//! - Goal: `sum w_i |p_i - o_i|^2 / (2 sum w_i)` over the observed
//!   markers (`Markers::calcGoal`) plus `sum w_j (q_j - v_j)^2 / 2` over
//!   the coordinate goals (`QValue`).

use nalgebra::{DMatrix, Vector3};

use msk_ik::tasks::Tasks;
use msk_mechanics::kinematics::{self, Data};
use msk_model::coupler::Coupler;
use msk_model::model::{Constraint, CoordIndex, Model};

use super::Declined;
use crate::ipopt::Nlp;
use crate::lbfgsb::Objective;

/// One row of `qerr`.
#[derive(Debug, Clone)]
pub(crate) enum Row {
    /// `q[k] - value` (a lock or a prescribed value).
    Hold { coordinate: CoordIndex, value: f64 },
    /// `s f(q[indep]) - q[dep]`.
    Couple(Coupler),
}

/// The Assembler's problem.
pub(crate) struct Problem<'a> {
    model: &'a Model,
    tasks: &'a Tasks,
    frame: &'a [Vector3<f64>],
    targets: Vec<f64>,
    /// Coordinate of each free q.
    pub free: Vec<CoordIndex>,
    /// Free position of each coordinate, if free.
    free_of: Vec<Option<usize>>,
    /// Full q; the entries of fixed coordinates never change.
    q: Vec<f64>,
    pub rows: Vec<Row>,
    data: Data,
    jq: Vec<f64>,
    grad_full: Vec<f64>,
    cached: Option<(Vec<f64>, f64, Vec<f64>)>,
}

impl<'a> Problem<'a> {
    /// Set the problem up at the pose `start` (one value per coordinate)
    /// and time `t`; `held` are the coordinates locked out of the free
    /// set; `targets` the coordinate goals' values.
    pub(crate) fn new(
        model: &'a Model,
        tasks: &'a Tasks,
        frame: &'a [Vector3<f64>],
        targets: Vec<f64>,
        held: &[CoordIndex],
        start: &[f64],
        t: f64,
    ) -> Result<Self, Declined> {
        let n = model.coordinates.len();
        let mut free = Vec::new();
        let mut free_of = vec![None; n];
        for (k, slot) in free_of.iter_mut().enumerate() {
            if !held.contains(&k) {
                *slot = Some(free.len());
                free.push(k);
            }
        }
        let mut rows = Vec::new();
        for (k, c) in model.coordinates.iter().enumerate() {
            if c.locked && !held.contains(&k) {
                rows.push(Row::Hold {
                    coordinate: k,
                    value: start[k],
                });
            }
            if c.prescribed {
                let Some(f) = &c.prescribed_function else {
                    continue;
                };
                rows.push(Row::Hold {
                    coordinate: k,
                    value: f.value(t),
                });
            }
        }
        for c in &model.constraints {
            match c {
                Constraint::Weld { name, enforced, .. }
                | Constraint::Point { name, enforced, .. }
                    if *enforced =>
                {
                    return Err(Declined(format!(
                        "constraint {name:?} (weld or point) is enforced; only coordinate couplers and locked or prescribed coordinates are replayed"
                    )));
                }
                _ => {}
            }
        }
        let couplers =
            msk_model::coupler::enforced_couplers(model).map_err(|e| Declined(e.to_string()))?;
        rows.extend(couplers.into_iter().map(Row::Couple));
        Ok(Self {
            model,
            tasks,
            frame,
            targets,
            free,
            free_of,
            q: start.to_vec(),
            rows,
            data: Data::new(model),
            jq: vec![0.0; 3 * n],
            grad_full: vec![0.0; n],
            cached: None,
        })
    }

    /// The free q of the full pose `q`.
    pub(crate) fn free_values(&self, q: &[f64]) -> Vec<f64> {
        self.free.iter().map(|&k| q[k]).collect()
    }

    /// The full pose for the free values `x`.
    pub(crate) fn full_pose(&self, x: &[f64]) -> Vec<f64> {
        let mut q = self.q.clone();
        for (&k, &v) in self.free.iter().zip(x) {
            q[k] = v;
        }
        q
    }

    /// Bounds of the free q (`restrictQ` on clamped coordinates).
    pub(crate) fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let lower = self
            .free
            .iter()
            .map(|&k| {
                let c = &self.model.coordinates[k];
                if c.clamped {
                    c.range[0]
                } else {
                    f64::NEG_INFINITY
                }
            })
            .collect();
        let upper = self
            .free
            .iter()
            .map(|&k| {
                let c = &self.model.coordinates[k];
                if c.clamped {
                    c.range[1]
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        (lower, upper)
    }

    /// Goal and its gradient over the free q (cached on `x`).
    fn goal(&mut self, x: &[f64]) -> (f64, &[f64]) {
        let hit = self
            .cached
            .as_ref()
            .is_some_and(|(cx, _, _)| cx.as_slice() == x);
        if !hit {
            let (value, grad) = self.compute(x);
            self.cached = Some((x.to_vec(), value, grad));
        }
        let (_, value, grad) = self.cached.as_ref().expect("just cached");
        (*value, grad)
    }

    fn compute(&mut self, x: &[f64]) -> (f64, Vec<f64>) {
        for (&k, &v) in self.free.iter().zip(x) {
            self.q[k] = v;
        }
        let model = self.model;
        kinematics::update_positions(model, &mut self.data, &self.q);
        self.grad_full.fill(0.0);
        let (mut wtot, mut markers) = (0.0, 0.0);
        for task in &self.tasks.markers {
            let o = self.frame[task.column];
            if task.weight <= 0.0 || !o.iter().all(|v| v.is_finite()) {
                continue;
            }
            let marker = &model.markers[task.marker];
            let p = kinematics::station_position(model, &self.data, marker.body, &marker.location);
            let e = p - o;
            markers += task.weight * e.norm_squared();
            wtot += task.weight;
            kinematics::station_jacobian(
                model,
                &self.data,
                marker.body,
                &marker.location,
                &mut self.jq,
            );
            for (k, gk) in self.grad_full.iter_mut().enumerate() {
                let col = &self.jq[3 * k..3 * k + 3];
                *gk += task.weight * (col[0] * e.x + col[1] * e.y + col[2] * e.z);
            }
        }
        let mut goal = 0.0;
        if wtot > 0.0 {
            goal = markers / (2.0 * wtot);
            for gk in self.grad_full.iter_mut() {
                *gk /= wtot;
            }
        }
        for (task, &v) in self.tasks.coordinates.iter().zip(&self.targets) {
            let r = self.q[task.coordinate] - v;
            goal += task.weight * r * r / 2.0;
            self.grad_full[task.coordinate] += task.weight * r;
        }
        let grad = self.free.iter().map(|&k| self.grad_full[k]).collect();
        (goal, grad)
    }

    /// `qerr` at the free values `x`.
    pub(crate) fn errors(&self, x: &[f64], out: &mut [f64]) {
        let q = |k: CoordIndex| self.free_of[k].map_or(self.q[k], |i| x[i]);
        for (e, row) in out.iter_mut().zip(&self.rows) {
            *e = match row {
                Row::Hold { coordinate, value } => q(*coordinate) - value,
                Row::Couple(c) => c.scale * c.function.value(q(c.independent)) - q(c.dependent),
            };
        }
    }

    /// The largest constraint error at `x`.
    pub(crate) fn error_norm(&self, x: &[f64]) -> f64 {
        let mut e = vec![0.0; self.rows.len()];
        self.errors(x, &mut e);
        e.iter().fold(0.0f64, |a, v| a.max(v.abs()))
    }

    fn jacobian(&self, x: &[f64], jac: &mut DMatrix<f64>) {
        jac.fill(0.0);
        let q = |k: CoordIndex| self.free_of[k].map_or(self.q[k], |i| x[i]);
        for (r, row) in self.rows.iter().enumerate() {
            match row {
                Row::Hold { coordinate, .. } => {
                    if let Some(i) = self.free_of[*coordinate] {
                        jac[(r, i)] = 1.0;
                    }
                }
                Row::Couple(c) => {
                    if let Some(i) = self.free_of[c.independent] {
                        jac[(r, i)] += c.scale * c.function.eval(q(c.independent))[1];
                    }
                    if let Some(i) = self.free_of[c.dependent] {
                        jac[(r, i)] -= 1.0;
                    }
                }
            }
        }
    }
}

impl Objective for Problem<'_> {
    fn evaluate(&mut self, x: &[f64], g: &mut [f64]) -> f64 {
        let (value, grad) = self.goal(x);
        g.copy_from_slice(grad);
        value
    }
}

impl Nlp for Problem<'_> {
    fn eval_f(&mut self, x: &[f64]) -> f64 {
        self.goal(x).0
    }

    fn eval_grad_f(&mut self, x: &[f64], g: &mut [f64]) {
        g.copy_from_slice(self.goal(x).1);
    }

    fn eval_c(&mut self, x: &[f64], c: &mut [f64]) {
        self.errors(x, c);
    }

    fn eval_jac_c(&mut self, x: &[f64], jac: &mut DMatrix<f64>) {
        self.jacobian(x, jac);
    }
}
