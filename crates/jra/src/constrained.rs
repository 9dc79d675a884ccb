//! Forward dynamics with the model's constraints, as Simbody's
//! `realizeAcceleration` enforces them when OpenSim's JointReaction asks for
//! the accelerations (`OpenSim/Analyses/JointReaction.cpp`, `record`).
//!
//! The acceleration-level constraints `G qddot = b`, one row per
//!
//! - locked coordinate (`qddot_k = 0`) and prescribed coordinate
//!   (`qddot_k = f''(t)`);
//! - enforced coupler `q_d = s f(q_i)` (`qddot_d - s f'(q_i) qddot_i =
//!   s f''(q_i) qdot_i^2`);
//! - enforced weld: the angular accelerations of both bodies and the
//!   accelerations of the material points at frame 1's origin equal (six
//!   rows); an enforced point constraint: the two points' accelerations
//!   equal (three rows),
//!
//! are added to `M qddot = f` with multipliers `mu`: `M qddot = f + G^T mu`,
//! `(G M^-1 G^T) mu = b - G M^-1 f`. When rows are redundant (a weld
//! between two five-dof arms has rank 5) a small ridge on `G M^-1 G^T`
//! picks the least-norm multipliers, as Simbody's pseudo-inverse does. The constraint
//! forces `G^T mu` are then applied as the forces they are, mobility
//! forces for the coordinate rows and a spatial force pair at the weld or
//! point, so the joint reactions include them, as Simbody's mobilizer
//! reactions do.
//!
//! The coupled coordinates are first set from their couplers
//! ([`Constraints::assemble_positions`]), as OpenSim's assembler sets them;
//! the other positions and the speeds are taken to satisfy the constraints
//! (msk-ik's do; OpenSim does not project the speeds either).

use msk_mechanics::dense::{cholesky, cholesky_solve};
use msk_mechanics::dynamics::AppliedForces;
use msk_mechanics::kinematics::{frame_jacobian, Data};
use msk_model::coupler::{enforced_couplers, Coupler};
use msk_model::function::Function;
use msk_model::model::{Constraint, CoordIndex, Model};
use nalgebra::{Point3, Vector3};

use crate::JraError;

/// One group of constraint rows.
#[derive(Debug, Clone)]
enum Rows {
    /// `qddot_k = f''(t)` (locked: no function, zero).
    Coordinate(CoordIndex, Option<Function>),
    Coupler(Coupler),
    /// Frame 1's origin on `body1`; `rotations`: weld (six rows) or point
    /// constraint (three).
    Bodies {
        body1: usize,
        point1: Vector3<f64>,
        body2: usize,
        rotations: bool,
    },
}

impl Rows {
    fn count(&self) -> usize {
        match self {
            Self::Coordinate(..) | Self::Coupler(_) => 1,
            Self::Bodies { rotations, .. } => {
                if *rotations {
                    6
                } else {
                    3
                }
            }
        }
    }
}

/// The constraints of a model and the workspaces of their solve.
#[derive(Debug, Clone)]
pub struct Constraints {
    rows: Vec<Rows>,
    m: usize,
    /// Row-major `m x n`.
    g: Vec<f64>,
    b: Vec<f64>,
    /// Column-major `n x m`: `M^-1 G^T`.
    y: Vec<f64>,
    s: Vec<f64>,
    /// A copy of `s` before its factorization.
    normal: Vec<f64>,
    mu: Vec<f64>,
    jacobian1: Vec<f64>,
    jacobian2: Vec<f64>,
}

/// Acceleration of the material point `p` (ground) of `body`.
fn point_acceleration(kin: &Data, body: usize, p: &Vector3<f64>) -> Vector3<f64> {
    let r = p - kin.body_pose[body].translation.vector;
    let w = kin.body_angular_velocity[body];
    kin.body_linear_acceleration[body]
        + kin.body_angular_acceleration[body].cross(&r)
        + w.cross(&w.cross(&r))
}

impl Constraints {
    /// The enforced constraints, locked and prescribed coordinates of
    /// `model`; `None` when it has none.
    pub fn new(model: &Model) -> Result<Option<Self>, JraError> {
        let mut rows = Vec::new();
        for (k, c) in model.coordinates.iter().enumerate() {
            if c.prescribed {
                rows.push(Rows::Coordinate(k, c.prescribed_function.clone()));
            } else if c.locked {
                rows.push(Rows::Coordinate(k, None));
            }
        }
        let couplers = enforced_couplers(model).map_err(|e| {
            JraError::InvalidModel(format!("model {:?}: coupler constraints: {e}", model.name))
        })?;
        rows.extend(couplers.into_iter().map(Rows::Coupler));
        for c in &model.constraints {
            match c {
                Constraint::Weld {
                    enforced: true,
                    frame1,
                    frame2,
                    ..
                } => rows.push(Rows::Bodies {
                    body1: frame1.body,
                    point1: frame1.translation,
                    body2: frame2.body,
                    rotations: true,
                }),
                Constraint::Point {
                    enforced: true,
                    body1,
                    location1,
                    body2,
                    ..
                } => rows.push(Rows::Bodies {
                    body1: *body1,
                    point1: *location1,
                    body2: *body2,
                    rotations: false,
                }),
                _ => {}
            }
        }
        if rows.is_empty() {
            return Ok(None);
        }
        let n = model.coordinates.len();
        let m = rows.iter().map(Rows::count).sum();
        Ok(Some(Self {
            rows,
            m,
            g: vec![0.0; m * n],
            b: vec![0.0; m],
            y: vec![0.0; n * m],
            s: vec![0.0; m * m],
            normal: vec![0.0; m * m],
            mu: vec![0.0; m],
            jacobian1: vec![0.0; 6 * n],
            jacobian2: vec![0.0; 6 * n],
        }))
    }

    /// Set every coupler-dependent coordinate of `q` from its coupler, in
    /// chain order: where OpenSim's assembler puts them when the model has
    /// constraints (`Model::assemble`: the independent coordinates are
    /// tracked, the constraints held exactly), even when the file's values
    /// miss them by their rounding.
    pub fn assemble_positions(&self, q: &mut [f64]) {
        for rows in &self.rows {
            if let Rows::Coupler(c) = rows {
                q[c.dependent] = c.scale * c.function.value(q[c.independent]);
            }
        }
    }

    /// `G` and `b` at time `t`; `kin` at the positions, speeds and the
    /// accelerations of `qddot = 0` (the velocity-product terms).
    fn assemble(&mut self, model: &Model, kin: &Data, t: f64) {
        let n = model.coordinates.len();
        self.g.fill(0.0);
        let mut r = 0;
        for rows in &self.rows {
            match rows {
                Rows::Coordinate(k, f) => {
                    self.g[r * n + k] = 1.0;
                    self.b[r] = f.as_ref().map_or(0.0, |f| f.eval(t)[2]);
                }
                Rows::Coupler(c) => {
                    let [_, d1, d2] = c.function.eval(kin.q[c.independent]);
                    self.g[r * n + c.dependent] = 1.0;
                    self.g[r * n + c.independent] -= c.scale * d1;
                    let u = kin.qdot[c.independent];
                    self.b[r] = c.scale * d2 * u * u;
                }
                Rows::Bodies {
                    body1,
                    point1,
                    body2,
                    rotations,
                } => {
                    let p = kin.body_pose[*body1] * Point3::from(*point1);
                    let p2 = kin.body_pose[*body2].inverse() * p;
                    frame_jacobian(model, kin, *body1, point1, &mut self.jacobian1);
                    frame_jacobian(model, kin, *body2, &p2.coords, &mut self.jacobian2);
                    let bias_linear = point_acceleration(kin, *body1, &p.coords)
                        - point_acceleration(kin, *body2, &p.coords);
                    let bias_angular = kin.body_angular_acceleration[*body1]
                        - kin.body_angular_acceleration[*body2];
                    let first = if *rotations { 0 } else { 3 };
                    for (i, comp) in (first..6).enumerate() {
                        for k in 0..n {
                            self.g[(r + i) * n + k] =
                                self.jacobian1[6 * k + comp] - self.jacobian2[6 * k + comp];
                        }
                        self.b[r + i] = -if comp < 3 {
                            bias_angular[comp]
                        } else {
                            bias_linear[comp - 3]
                        };
                    }
                }
            }
            r += rows.count();
        }
    }

    /// Correct the unconstrained accelerations `qddot = M^-1 f` (`mass`:
    /// the Cholesky factor of `M`) to satisfy the constraints, and add the
    /// constraint forces to `applied`.
    pub fn correct(
        &mut self,
        model: &Model,
        kin: &Data,
        t: f64,
        mass: &[f64],
        qddot: &mut [f64],
        applied: &mut AppliedForces,
    ) -> Result<(), JraError> {
        let (n, m) = (model.coordinates.len(), self.m);
        self.assemble(model, kin, t);
        for r in 0..m {
            let col = &mut self.y[r * n..(r + 1) * n];
            col.copy_from_slice(&self.g[r * n..(r + 1) * n]);
            cholesky_solve(mass, n, col);
        }
        let mut trace = 0.0;
        for a in 0..m {
            let ga = &self.g[a * n..(a + 1) * n];
            for c in 0..m {
                let yc = &self.y[c * n..(c + 1) * n];
                self.s[a * m + c] = ga.iter().zip(yc).map(|(x, y)| x * y).sum();
            }
            trace += self.s[a * m + a];
            let gq: f64 = ga.iter().zip(qddot.iter()).map(|(x, y)| x * y).sum();
            self.mu[a] = self.b[a] - gq;
        }
        // G M^-1 G^T is symmetric positive definite unless rows are
        // redundant; then a small ridge picks the least-norm multipliers.
        self.normal.copy_from_slice(&self.s);
        if !cholesky(&mut self.s, m) {
            let ridge = 1e-12 * (trace / m as f64).max(f64::MIN_POSITIVE);
            self.s.copy_from_slice(&self.normal);
            for a in 0..m {
                self.s[a * m + a] += ridge;
            }
            if !cholesky(&mut self.s, m) {
                return Err(JraError::Computation(format!(
                    "forward dynamics at t = {t}: the {m} constraint rows cannot be solved \
                     (G M^-1 G^T is not positive definite)"
                )));
            }
        }
        cholesky_solve(&self.s, m, &mut self.mu);
        for (r, &mu) in self.mu.iter().enumerate() {
            for (q, y) in qddot.iter_mut().zip(&self.y[r * n..(r + 1) * n]) {
                *q += y * mu;
            }
        }
        self.apply_forces(kin, applied);
        Ok(())
    }

    /// The constraint forces `G^T mu` as the forces they are.
    fn apply_forces(&self, kin: &Data, applied: &mut AppliedForces) {
        let mut r = 0;
        for rows in &self.rows {
            match rows {
                Rows::Coordinate(k, _) => applied.add_mobility(*k, self.mu[r]),
                Rows::Coupler(c) => {
                    let [_, d1, _] = c.function.eval(kin.q[c.independent]);
                    applied.add_mobility(c.dependent, self.mu[r]);
                    applied.add_mobility(c.independent, -c.scale * d1 * self.mu[r]);
                }
                Rows::Bodies {
                    body1,
                    point1,
                    body2,
                    rotations,
                } => {
                    let p = (kin.body_pose[*body1] * Point3::from(*point1)).coords;
                    let (moment, force) = if *rotations {
                        (
                            Vector3::new(self.mu[r], self.mu[r + 1], self.mu[r + 2]),
                            Vector3::new(self.mu[r + 3], self.mu[r + 4], self.mu[r + 5]),
                        )
                    } else {
                        (
                            Vector3::zeros(),
                            Vector3::new(self.mu[r], self.mu[r + 1], self.mu[r + 2]),
                        )
                    };
                    applied.add_force_at(*body1, &p, &force);
                    applied.add_torque(*body1, &moment);
                    applied.add_force_at(*body2, &p, &(-force));
                    applied.add_torque(*body2, &(-moment));
                }
            }
            r += rows.count();
        }
    }
}
