//! The multibody system RRA controls: the model's ideal actuators
//! (coordinate, point and torque actuators, force = control x optimal
//! force, as `ScalarActuator::computeActuation` gives for them), the
//! external loads, gravity and the passive elements msk-mechanics applies,
//! and forward dynamics `qddot = M(q)^-1 (G(q) f - b(q, qdot, t))` with the
//! mass matrix from the composite-rigid-body algorithm and the bias `b`
//! (Coriolis, gravity, external and passive loads) from Newton-Euler at
//! zero acceleration.
//!
//! Enforced coordinate couplers (`q_d = s f(q_i)`, chains allowed) are
//! eliminated: the independent coordinates `q_r` are the system's, with
//! `u = C u_r` and `udot = C udot_r + b` (`C` one coupling factor per row,
//! `b` the `s f'' u_i^2` terms along each chain), so the dynamics is
//! `C' M C udot_r = C' (G f - bias - M b)`: what the couplers' constraint
//! forces enforce in Simbody. Without couplers `C = I`, `b = 0`.
//!
//! `G` is `n x na` (column-major), the generalized force of each actuator
//! per unit force: a unit column for a coordinate actuator, `J_p^T d` for a
//! point actuator (`PointActuator::computeForce`: direction normalized,
//! point and direction in ground or in the body), `J_w^T a` on body A and
//! `-J_w^T a` on body B for a torque actuator (`TorqueActuator::computeForce`).

use nalgebra::Vector3;

use msk_mechanics::dense::{cholesky, cholesky_solve};
use msk_mechanics::dynamics::{
    add_passive_forces, inverse_dynamics, mass_matrix, treatment, AppliedForces, DynamicsData,
    PassiveForceSupport,
};
use msk_mechanics::kinematics::{frame_jacobian, update, Data};
use msk_mechanics::loads::LoadSet;
use msk_model::coupler::{enforced_couplers, Coupler};
use msk_model::model::{ForceKind, Model, PointActuator, TorqueActuator};

use crate::RraError;

/// What an actuator acts on.
#[derive(Debug, Clone, PartialEq)]
pub enum ActuatorKind {
    /// A generalized force on one coordinate.
    Coordinate(usize),
    /// A force at a point of a body.
    Point(PointActuator),
    /// A torque on body A, the opposite on body B.
    Torque(TorqueActuator),
}

/// One actuator RRA controls.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    /// Name (the output column).
    pub name: String,
    /// Optimal force (N or N m per unit control).
    pub optimal_force: f64,
    /// The actuator's own control bounds (`min_control`, `max_control`).
    pub control: [f64; 2],
    /// What it acts on.
    pub kind: ActuatorKind,
}

/// The model's actuators, in ForceSet order; muscles and other actuator
/// classes are refused.
pub fn actuators(model: &Model) -> Result<Vec<Actuator>, RraError> {
    let mut out = Vec::new();
    for f in model.forces.iter().filter(|f| f.applies_force) {
        let (kind, optimal_force, control) = match &f.kind {
            ForceKind::CoordinateActuator {
                coordinate,
                optimal_force,
                control,
            } => (ActuatorKind::Coordinate(*coordinate), *optimal_force, *control),
            ForceKind::PointActuator(p) => {
                (ActuatorKind::Point(p.clone()), p.optimal_force, p.control)
            }
            ForceKind::TorqueActuator(t) => {
                (ActuatorKind::Torque(t.clone()), t.optimal_force, t.control)
            }
            k if k.is_actuator() => {
                return Err(RraError::Input(format!(
                    "actuator {:?} ({}) is not supported; RRA here takes coordinate, point and torque actuators (use replace_force_set with the RRA actuators)",
                    f.name, f.class
                )))
            }
            _ => continue,
        };
        if !(optimal_force.is_finite() && optimal_force != 0.0) {
            return Err(RraError::Input(format!(
                "actuator {:?}: optimal_force {optimal_force}; expected a finite non-zero value",
                f.name
            )));
        }
        out.push(Actuator {
            name: f.name.clone(),
            optimal_force,
            control,
            kind,
        });
    }
    if out.is_empty() {
        return Err(RraError::Input(
            "the model has no actuators; expected the RRA actuators (force_set_files)".into(),
        ));
    }
    Ok(out)
}

/// Workspace of the forward and inverse dynamics of one model.
pub struct Plant<'a> {
    /// The model.
    pub model: &'a Model,
    loads: Option<&'a LoadSet>,
    /// The actuators.
    pub actuators: &'a [Actuator],
    passive: Vec<bool>,
    /// Kinematics workspace.
    pub kin: Data,
    dynamics: DynamicsData,
    applied: AppliedForces,
    /// Mass matrix (n x n).
    pub mass: Vec<f64>,
    jac: Vec<f64>,
    /// Generalized force per unit actuator force, n x na column-major.
    pub gen: Vec<f64>,
    /// Bias forces `C - G - f_applied` at the current state.
    pub bias: Vec<f64>,
    zeros: Vec<f64>,
    couplers: Vec<Coupler>,
    /// The independent coordinates (model order).
    pub independent: Vec<usize>,
    /// Per coordinate: the reduced index of its independent root.
    root: Vec<usize>,
    /// Per coordinate: `dq / dq_root` at the current state.
    factor: Vec<f64>,
    /// Per coordinate: the acceleration at zero `udot_r` (the `b` above).
    acc_bias: Vec<f64>,
    /// Reduced mass matrix `C' M C` (nr x nr), and its Cholesky factor.
    pub mass_r: Vec<f64>,
    mass_r_chol: Vec<f64>,
    /// Reduced actuator matrix `C' G` (nr x na).
    pub gen_r: Vec<f64>,
    /// Reduced bias `C' (bias + M b)`.
    pub bias_r: Vec<f64>,
    work: Vec<f64>,
}

impl<'a> Plant<'a> {
    /// A workspace for `model` with `actuators` and optional external
    /// loads; fails on couplers that cannot be evaluated in chain order.
    pub fn new(
        model: &'a Model,
        actuators: &'a [Actuator],
        loads: Option<&'a LoadSet>,
    ) -> Result<Self, RraError> {
        let n = model.coordinates.len();
        let couplers = enforced_couplers(model)
            .map_err(|e| RraError::Input(format!("model {:?}: {e}", model.name)))?;
        let mut is_dependent = vec![false; n];
        for c in &couplers {
            is_dependent[c.dependent] = true;
        }
        let independent: Vec<usize> = (0..n).filter(|&k| !is_dependent[k]).collect();
        let mut root = vec![0; n];
        for (r, &k) in independent.iter().enumerate() {
            root[k] = r;
        }
        for c in &couplers {
            root[c.dependent] = root[c.independent];
        }
        let nr = independent.len();
        let na = actuators.len();
        let kin = Data::new(model);
        let dynamics = DynamicsData::new(model, &kin);
        let passive = model
            .forces
            .iter()
            .map(|f| treatment(f) == PassiveForceSupport::Applied)
            .collect();
        Ok(Self {
            model,
            loads,
            actuators,
            passive,
            kin,
            dynamics,
            applied: AppliedForces::new(model),
            mass: vec![0.0; n * n],
            jac: vec![0.0; 6 * n],
            gen: vec![0.0; n * na],
            bias: vec![0.0; n],
            zeros: vec![0.0; n],
            couplers,
            independent,
            root,
            factor: vec![1.0; n],
            acc_bias: vec![0.0; n],
            mass_r: vec![0.0; nr * nr],
            mass_r_chol: vec![0.0; nr * nr],
            gen_r: vec![0.0; nr * na],
            bias_r: vec![0.0; nr],
            work: vec![0.0; n],
        })
    }

    /// Number of independent coordinates.
    pub fn nr(&self) -> usize {
        self.independent.len()
    }

    /// Complete coordinates and speeds from the independent ones
    /// (`q_r`, `u_r`): the couplers applied in chain order.
    pub fn expand(&self, q_r: &[f64], u_r: &[f64], q: &mut [f64], u: &mut [f64]) {
        for (r, &k) in self.independent.iter().enumerate() {
            q[k] = q_r[r];
            u[k] = u_r[r];
        }
        for c in &self.couplers {
            let [v, d1, _] = c.function.eval(q[c.independent]);
            q[c.dependent] = c.scale * v;
            u[c.dependent] = c.scale * d1 * u[c.independent];
        }
    }

    /// The couplers applied to complete coordinates and speeds in place.
    pub fn enforce(&self, q: &mut [f64], u: &mut [f64]) {
        for c in &self.couplers {
            let [v, d1, _] = c.function.eval(q[c.independent]);
            q[c.dependent] = c.scale * v;
            u[c.dependent] = c.scale * d1 * u[c.independent];
        }
    }

    /// The independent entries of a complete vector.
    pub fn reduce_into(&self, full: &[f64], out: &mut [f64]) {
        for (r, &k) in self.independent.iter().enumerate() {
            out[r] = full[k];
        }
    }

    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.model.coordinates.len()
    }

    /// Bring the state to `(t, q, u)`: kinematics, the actuator matrix
    /// [`Plant::gen`], the bias [`Plant::bias`] and the factored mass
    /// matrix. Fails when the mass matrix is not positive definite.
    pub fn set_state(&mut self, t: f64, q: &[f64], u: &[f64]) -> Result<(), RraError> {
        let n = self.n();
        update(self.model, &mut self.kin, q, u, &self.zeros);
        self.applied.clear();
        if let Some(loads) = self.loads {
            loads.apply(t, &self.kin, &mut self.applied);
        }
        add_passive_forces(self.model, &self.kin, &self.passive, &mut self.applied);
        inverse_dynamics(
            self.model,
            &self.kin,
            &mut self.dynamics,
            &self.applied,
            &mut self.bias,
        );
        self.actuator_matrix();
        mass_matrix(self.model, &self.kin, &mut self.dynamics, &mut self.mass);
        // Coupling factors and the chain accelerations at zero udot_r.
        self.factor.fill(1.0);
        self.acc_bias.fill(0.0);
        for c in &self.couplers {
            let (i, d) = (c.independent, c.dependent);
            let [_, d1, d2] = c.function.eval(q[i]);
            self.factor[d] = c.scale * d1 * self.factor[i];
            self.acc_bias[d] = c.scale * (d1 * self.acc_bias[i] + d2 * u[i] * u[i]);
        }
        let nr = self.nr();
        let na = self.actuators.len();
        for j in 0..n {
            let mut s = 0.0;
            for k in 0..n {
                s += self.mass[k * n + j] * self.acc_bias[k];
            }
            self.work[j] = self.bias[j] + s;
        }
        self.mass_r.fill(0.0);
        self.gen_r.fill(0.0);
        self.bias_r.fill(0.0);
        for j in 0..n {
            let (rj, fj) = (self.root[j], self.factor[j]);
            for k in 0..n {
                self.mass_r[self.root[k] * nr + rj] += fj * self.factor[k] * self.mass[k * n + j];
            }
            for a in 0..na {
                self.gen_r[a * nr + rj] += fj * self.gen[a * n + j];
            }
            self.bias_r[rj] += fj * self.work[j];
        }
        self.mass_r_chol.copy_from_slice(&self.mass_r);
        if !cholesky(&mut self.mass_r_chol, nr) {
            return Err(RraError::Failure(format!(
                "time {t}: the mass matrix is not positive definite"
            )));
        }
        Ok(())
    }

    fn actuator_matrix(&mut self) {
        let n = self.n();
        self.gen.fill(0.0);
        for (a, act) in self.actuators.iter().enumerate() {
            let col = &mut self.gen[a * n..(a + 1) * n];
            match &act.kind {
                ActuatorKind::Coordinate(k) => col[*k] = 1.0,
                ActuatorKind::Point(p) => {
                    if p.body == 0 {
                        continue;
                    }
                    let pose = &self.kin.body_pose[p.body];
                    let d = p.force_in_ground(&pose.rotation, 1.0);
                    let station = p.point_in_body(pose);
                    frame_jacobian(self.model, &self.kin, p.body, &station, &mut self.jac);
                    for (k, g) in col.iter_mut().enumerate() {
                        let j = &self.jac[6 * k + 3..6 * k + 6];
                        *g += j[0] * d.x + j[1] * d.y + j[2] * d.z;
                    }
                }
                ActuatorKind::Torque(t) => {
                    let m = t.torque_in_ground(&self.kin.body_pose[t.body_a].rotation, 1.0);
                    for (body, sign) in [(t.body_a, 1.0), (t.body_b, -1.0)] {
                        if body == 0 {
                            continue;
                        }
                        frame_jacobian(
                            self.model,
                            &self.kin,
                            body,
                            &Vector3::zeros(),
                            &mut self.jac,
                        );
                        for (k, g) in col.iter_mut().enumerate() {
                            let j = &self.jac[6 * k..6 * k + 3];
                            *g += sign * (j[0] * m.x + j[1] * m.y + j[2] * m.z);
                        }
                    }
                }
            }
        }
    }

    /// Independent accelerations at the current state under actuator
    /// forces `f`: `udot_r = (C'MC)^-1 (C'G f - bias_r)`.
    pub fn accelerations_r(&self, f: &[f64], a_r: &mut [f64]) {
        let nr = self.nr();
        for r in 0..nr {
            let mut s = -self.bias_r[r];
            for (a, fa) in f.iter().enumerate() {
                s += self.gen_r[a * nr + r] * fa;
            }
            a_r[r] = s;
        }
        cholesky_solve(&self.mass_r_chol, nr, a_r);
    }

    /// `(C'MC)^-1 v` in place (after [`Plant::set_state`]).
    pub fn solve_mass_r(&self, v: &mut [f64]) {
        cholesky_solve(&self.mass_r_chol, self.nr(), v);
    }

    /// Complete accelerations `C a_r (+ b when with_bias)`.
    pub fn expand_accelerations(&self, a_r: &[f64], with_bias: bool, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o =
                self.factor[k] * a_r[self.root[k]] + if with_bias { self.acc_bias[k] } else { 0.0 };
        }
    }
}
