//! Computed-muscle-control tracking of the desired kinematics with the RRA
//! actuators, as `RRATool::run` sets CMC up and `CMC::computeControls`
//! runs each control interval `[t, t + dt]` (`dt` = `cmc_time_window`):
//!
//! 1. errors at `t`: `pErr = q_des(t) - q`, `vErr = u_des(t) - u`
//!    (`CMC_Joint::computeErrors`), recorded in `_pErr.sto`;
//! 2. desired accelerations `a_des = ka udot_des(t + dt) + kv vErr + kp pErr`
//!    (`CMC_Joint::computeDesiredAccelerations(s, ti, tf)`);
//! 3. the accelerations as a linear function of the actuator forces at the
//!    predicted state `q_des(t + dt) + (q - q_des(t))`, same for `u`, at time
//!    `t + dt` (`CMCActuatorSubsystemRep::realizeSubsystemDynamicsImpl`, the
//!    state `ActuatorForceTarget` evaluates);
//! 4. forces from ActuatorForceTarget's bounded least squares ([`crate::qp`])
//!    within the control bounds times the optimal forces, a control whose
//!    force range is under 1 pinned at its minimum (`CMC::computeControls`);
//!    controls `x = f / F0` (the root solve is exact for ideal actuators);
//! 5. the control set gets a node at `t + dt` (`ControlLinear`, linear
//!    between nodes), and the system is integrated over the interval under
//!    the interpolated controls and the external loads by Merson's
//!    Runge-Kutta method with step control on the local error estimate
//!    (Simbody's `RungeKuttaMersonIntegrator`, the Manager's default), the
//!    error of each state weighted by `1 / max(1, |y|)` against the setup's
//!    accuracy.
//!
//! The first controls are computed at `t0` with a window of `1e-8` s, as
//! RRATool does before integrating; the run stops at `final_time - dt`
//! (`finalTime = _tf - _targetDT`). Results are recorded at `t0` and at
//! the end of every interval (OpenSim's analyses also record the
//! integrator's intermediate steps); errors are recorded at every control
//! time including the final one.

use crate::desired::Desired;
use crate::plant::Plant;
use crate::qp::BoxQp;
use crate::RraError;

/// A tracked coordinate with its gains, resolved against the model.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedCoordinate {
    /// Task name.
    pub name: String,
    /// Coordinate index.
    pub coordinate: usize,
    /// Weight.
    pub weight: f64,
    /// Gains.
    pub kp: f64,
    /// Gains.
    pub kv: f64,
    /// Gains.
    pub ka: f64,
}

/// Integration and control settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSettings {
    /// Start time.
    pub initial_time: f64,
    /// End time (tracking stops one window earlier).
    pub final_time: f64,
    /// Control interval.
    pub window: f64,
    /// Integrator accuracy.
    pub accuracy: f64,
    /// Smallest step before the integration is declared diverging.
    pub min_step: f64,
    /// Largest step.
    pub max_step: f64,
    /// Step cap over the run.
    pub max_steps: usize,
}

/// A tracking error beyond this (rad or m) is a diverging run.
pub const DIVERGED_ERROR: f64 = 1.0;

/// The tracking's records.
#[derive(Debug, Clone, Default)]
pub struct Tracking {
    /// Record times.
    pub time: Vec<f64>,
    /// Coordinates (n per record).
    pub q: Vec<f64>,
    /// Speeds.
    pub u: Vec<f64>,
    /// Accelerations.
    pub udot: Vec<f64>,
    /// Actuator forces (na per record).
    pub forces: Vec<f64>,
    /// Controls (na per record).
    pub controls: Vec<f64>,
    /// Times of the control computations.
    pub error_time: Vec<f64>,
    /// Position errors (one per task per control computation).
    pub errors: Vec<f64>,
    /// Integrator steps taken.
    pub steps: usize,
}

/// Control bounds of one actuator over time.
pub type BoundsFn<'a> = &'a dyn Fn(usize, f64) -> [f64; 2];

struct Controller<'p, 'm> {
    plant: &'p mut Plant<'m>,
    desired: &'p Desired,
    tasks: &'p [TrackedCoordinate],
    na: usize,
    qp: BoxQp,
    a0: Vec<f64>,
    acc: Vec<f64>,
    h: Vec<f64>,
    g: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    f: Vec<f64>,
    ades: Vec<f64>,
    qd: Vec<f64>,
    ud: Vec<f64>,
    ad: Vec<f64>,
    qp_state: Vec<f64>,
    up_state: Vec<f64>,
    tmp_r: Vec<f64>,
}

impl<'p, 'm> Controller<'p, 'm> {
    fn new(plant: &'p mut Plant<'m>, desired: &'p Desired, tasks: &'p [TrackedCoordinate]) -> Self {
        let n = plant.n();
        let na = plant.actuators.len();
        let nr = plant.nr();
        Self {
            tmp_r: vec![0.0; nr],
            plant,
            desired,
            tasks,
            na,
            qp: BoxQp::new(na),
            a0: vec![0.0; n],
            acc: vec![0.0; n * na],
            h: vec![0.0; na * na],
            g: vec![0.0; na],
            lo: vec![0.0; na],
            hi: vec![0.0; na],
            f: vec![0.0; na],
            ades: vec![0.0; tasks.len()],
            qd: vec![0.0; n],
            ud: vec![0.0; n],
            ad: vec![0.0; n],
            qp_state: vec![0.0; n],
            up_state: vec![0.0; n],
        }
    }

    /// Forces for the interval `[ti, tf]` from the state `(q, u)` at `ti`;
    /// the position errors go to `errors`.
    fn compute(
        &mut self,
        ti: f64,
        tf: f64,
        q: &[f64],
        u: &[f64],
        bounds: BoundsFn<'_>,
        errors: &mut [f64],
    ) -> Result<(), RraError> {
        let n = self.plant.n();
        let na = self.na;
        let model = self.plant.model;
        self.desired.q.eval_into(ti, 0, &mut self.qd);
        self.desired.u.eval_into(ti, 0, &mut self.ud);
        for (k, t) in self.tasks.iter().enumerate() {
            let c = t.coordinate;
            let p_err = self.qd[c] - q[c];
            let v_err = self.ud[c] - u[c];
            if p_err.is_nan() || p_err.abs() > DIVERGED_ERROR || !v_err.is_finite() {
                return Err(RraError::Failure(format!(
                    "time {ti}: the tracking diverged: coordinate {} is {p_err:.4} from its desired value",
                    model.coordinates[c].name
                )));
            }
            errors[k] = p_err;
            self.ades[k] = t.kp * p_err + t.kv * v_err;
        }
        // Predicted state at tf.
        self.desired.q.eval_into(tf, 0, &mut self.qp_state);
        self.desired.u.eval_into(tf, 0, &mut self.up_state);
        self.desired.udot.eval_into(tf, 0, &mut self.ad);
        for k in 0..n {
            self.qp_state[k] += q[k] - self.qd[k];
            self.up_state[k] += u[k] - self.ud[k];
        }
        for (k, t) in self.tasks.iter().enumerate() {
            self.ades[k] += t.ka * self.ad[t.coordinate];
        }
        self.plant.enforce(&mut self.qp_state, &mut self.up_state);
        self.plant.set_state(tf, &self.qp_state, &self.up_state)?;
        let nr = self.plant.nr();
        for r in 0..nr {
            self.tmp_r[r] = -self.plant.bias_r[r];
        }
        self.plant.solve_mass_r(&mut self.tmp_r);
        self.plant
            .expand_accelerations(&self.tmp_r, true, &mut self.a0);
        for a in 0..na {
            self.tmp_r
                .copy_from_slice(&self.plant.gen_r[a * nr..(a + 1) * nr]);
            self.plant.solve_mass_r(&mut self.tmp_r);
            self.plant
                .expand_accelerations(&self.tmp_r, false, &mut self.acc[a * n..(a + 1) * n]);
        }
        // Normal equations of the weighted least squares.
        for a in 0..na {
            let f0 = self.plant.actuators[a].optimal_force;
            for b in 0..=a {
                let mut s = 0.0;
                for t in self.tasks {
                    let c = t.coordinate;
                    s += t.weight * self.acc[a * n + c] * self.acc[b * n + c];
                }
                if a == b {
                    s += 1.0 / (f0 * f0);
                }
                self.h[a * na + b] = s;
                self.h[b * na + a] = s;
            }
            let mut s = 0.0;
            for (k, t) in self.tasks.iter().enumerate() {
                let c = t.coordinate;
                s += t.weight * self.acc[a * n + c] * (self.ades[k] - self.a0[c]);
            }
            self.g[a] = s;
            let [xmin, xmax] = bounds(a, ti);
            let (mut f1, mut f2) = (xmin * f0, xmax * f0);
            if f1 > f2 {
                std::mem::swap(&mut f1, &mut f2);
            }
            if f2 - f1 < 1.0 {
                f2 = f1;
            }
            self.lo[a] = f1;
            self.hi[a] = f2;
        }
        self.qp
            .solve(&self.h, &self.g, &self.lo, &self.hi, &mut self.f)
            .map_err(|e| {
                RraError::Failure(format!(
                    "time {ti}: no controls found for the tracked coordinates: {e}"
                ))
            })?;
        if self.f.iter().any(|v| !v.is_finite()) {
            return Err(RraError::Failure(format!(
                "time {ti}: the control problem gave non-finite forces"
            )));
        }
        Ok(())
    }
}

/// Integrator workspace (Merson's five stages).
struct Merson {
    k: [Vec<f64>; 5],
    y_tmp: Vec<f64>,
    y_new: Vec<f64>,
    f_tmp: Vec<f64>,
    a_r: Vec<f64>,
    q: Vec<f64>,
    u: Vec<f64>,
    qddot: Vec<f64>,
}

/// Piecewise-linear controls between two nodes.
#[derive(Clone, Copy)]
struct Nodes<'a> {
    t0: f64,
    x0: &'a [f64],
    t1: f64,
    x1: &'a [f64],
}

impl Nodes<'_> {
    fn force(&self, t: f64, plant: &Plant<'_>, out: &mut [f64]) {
        let s = if self.t1 > self.t0 {
            ((t - self.t0) / (self.t1 - self.t0)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        for (a, o) in out.iter_mut().enumerate() {
            let x = self.x0[a] + s * (self.x1[a] - self.x0[a]);
            *o = x * plant.actuators[a].optimal_force;
        }
    }
}

impl Merson {
    fn new(n: usize, nr: usize, na: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| vec![0.0; 2 * nr]),
            y_tmp: vec![0.0; 2 * nr],
            y_new: vec![0.0; 2 * nr],
            f_tmp: vec![0.0; na],
            a_r: vec![0.0; nr],
            q: vec![0.0; n],
            u: vec![0.0; n],
            qddot: vec![0.0; n],
        }
    }

    fn rhs(
        &mut self,
        plant: &mut Plant<'_>,
        nodes: Nodes<'_>,
        t: f64,
        y_is_tmp: bool,
        y: &[f64],
        stage: usize,
    ) -> Result<(), RraError> {
        let nr = plant.nr();
        let y = if y_is_tmp { &self.y_tmp[..] } else { y };
        let (q_r, u_r) = y.split_at(nr);
        plant.expand(q_r, u_r, &mut self.q, &mut self.u);
        plant.set_state(t, &self.q, &self.u)?;
        nodes.force(t, plant, &mut self.f_tmp);
        plant.accelerations_r(&self.f_tmp, &mut self.a_r);
        let k = &mut self.k[stage];
        k[..nr].copy_from_slice(u_r);
        k[nr..].copy_from_slice(&self.a_r);
        Ok(())
    }

    /// One Merson step of size `h` from `(t, y)`: the new state in
    /// `y_new`, the weighted error norm returned.
    fn step(
        &mut self,
        plant: &mut Plant<'_>,
        nodes: Nodes<'_>,
        t: f64,
        y: &[f64],
        h: f64,
        accuracy: f64,
    ) -> Result<f64, RraError> {
        let m = y.len();
        self.rhs(plant, nodes, t, false, y, 0)?;
        for i in 0..m {
            self.y_tmp[i] = y[i] + h / 3.0 * self.k[0][i];
        }
        self.rhs(plant, nodes, t + h / 3.0, true, y, 1)?;
        for i in 0..m {
            self.y_tmp[i] = y[i] + h / 6.0 * (self.k[0][i] + self.k[1][i]);
        }
        self.rhs(plant, nodes, t + h / 3.0, true, y, 2)?;
        for i in 0..m {
            self.y_tmp[i] = y[i] + h / 8.0 * (self.k[0][i] + 3.0 * self.k[2][i]);
        }
        self.rhs(plant, nodes, t + h / 2.0, true, y, 3)?;
        for i in 0..m {
            self.y_tmp[i] =
                y[i] + h * (0.5 * self.k[0][i] - 1.5 * self.k[2][i] + 2.0 * self.k[3][i]);
        }
        self.rhs(plant, nodes, t + h, true, y, 4)?;
        let mut norm: f64 = 0.0;
        for i in 0..m {
            self.y_new[i] = y[i] + h / 6.0 * (self.k[0][i] + 4.0 * self.k[3][i] + self.k[4][i]);
            let err = h / 30.0
                * (2.0 * self.k[0][i] - 9.0 * self.k[2][i] + 8.0 * self.k[3][i] - self.k[4][i]);
            let e = err.abs() / (accuracy * self.y_new[i].abs().max(1.0));
            norm = if e.is_nan() {
                f64::INFINITY
            } else {
                norm.max(e)
            };
        }
        Ok(norm)
    }
}

/// Track the desired kinematics from their values at the initial time.
pub fn track(
    plant: &mut Plant<'_>,
    desired: &Desired,
    tasks: &[TrackedCoordinate],
    bounds: BoundsFn<'_>,
    settings: &TrackSettings,
) -> Result<Tracking, RraError> {
    let n = plant.n();
    let nr = plant.nr();
    let na = plant.actuators.len();
    let ti = settings.initial_time;
    let dt = settings.window;
    let t_end = settings.final_time - dt;
    if dt.is_nan() || dt <= 0.0 || t_end <= ti {
        return Err(RraError::Input(format!(
            "time window {dt} s does not fit between {ti} and {}; expected 0 < cmc_time_window < final_time - initial_time",
            settings.final_time
        )));
    }
    let intervals = ((t_end - ti) / dt - 1e-9).ceil().max(1.0) as usize;
    let mut out = Tracking::default();
    let nt = tasks.len();
    let mut qf = vec![0.0; n];
    let mut uf = vec![0.0; n];
    desired.q.eval_into(ti, 0, &mut qf);
    desired.u.eval_into(ti, 0, &mut uf);
    let mut y = vec![0.0; 2 * nr];
    plant.reduce_into(&qf, &mut y[..nr]);
    plant.reduce_into(&uf, &mut y[nr..]);
    let mut errors = vec![0.0; nt];
    let mut x_prev = vec![0.0; na];
    let mut x_next = vec![0.0; na];
    let mut merson = Merson::new(n, nr, na);
    let mut ctl = Controller::new(plant, desired, tasks);
    ctl.plant.expand(&y[..nr], &y[nr..], &mut qf, &mut uf);
    ctl.compute(ti, ti + 1e-8, &qf, &uf, bounds, &mut errors)?;
    for a in 0..na {
        x_prev[a] = ctl.f[a] / ctl.plant.actuators[a].optimal_force;
    }
    let mut t_prev_node = ti + 1e-8;
    let record = |out: &mut Tracking,
                  ctl: &mut Controller<'_, '_>,
                  merson: &mut Merson,
                  t: f64,
                  y: &[f64],
                  x: &[f64]|
     -> Result<(), RraError> {
        ctl.plant
            .expand(&y[..nr], &y[nr..], &mut merson.q, &mut merson.u);
        ctl.plant.set_state(t, &merson.q, &merson.u)?;
        for a in 0..na {
            merson.f_tmp[a] = x[a] * ctl.plant.actuators[a].optimal_force;
        }
        ctl.plant.accelerations_r(&merson.f_tmp, &mut merson.a_r);
        ctl.plant
            .expand_accelerations(&merson.a_r, true, &mut merson.qddot);
        out.time.push(t);
        out.q.extend_from_slice(&merson.q);
        out.u.extend_from_slice(&merson.u);
        out.udot.extend_from_slice(&merson.qddot);
        out.forces.extend_from_slice(&merson.f_tmp);
        out.controls.extend_from_slice(x);
        Ok(())
    };
    record(&mut out, &mut ctl, &mut merson, ti, &y, &x_prev)?;
    let mut h = dt.min(settings.max_step);
    for i in 0..intervals {
        let t0 = ti + i as f64 * dt;
        let t1 = (ti + (i + 1) as f64 * dt).min(t_end);
        ctl.plant.expand(&y[..nr], &y[nr..], &mut qf, &mut uf);
        ctl.compute(t0, t0 + dt, &qf, &uf, bounds, &mut errors)?;
        out.error_time.push(t0);
        out.errors.extend_from_slice(&errors);
        for a in 0..na {
            x_next[a] = ctl.f[a] / ctl.plant.actuators[a].optimal_force;
        }
        let nodes = Nodes {
            t0: t_prev_node,
            x0: &x_prev,
            t1: t0 + dt,
            x1: &x_next,
        };
        let mut t = t0;
        while t < t1 - 1e-12 {
            let step = h.min(t1 - t);
            let norm = merson.step(ctl.plant, nodes, t, &y, step, settings.accuracy)?;
            out.steps += 1;
            if out.steps > settings.max_steps {
                return Err(RraError::Failure(format!(
                    "time {t}: more than {} integrator steps (maximum_number_of_integrator_steps)",
                    settings.max_steps
                )));
            }
            if norm <= 1.0 {
                t += step;
                y.copy_from_slice(&merson.y_new);
                let grow = if norm > 0.0 {
                    0.9 * norm.powf(-0.2)
                } else {
                    5.0
                };
                h = (step * grow.clamp(0.2, 5.0))
                    .min(settings.max_step)
                    .max(step);
            } else {
                h = step * (0.9 * norm.powf(-0.2)).clamp(0.1, 0.5);
                if h < settings.min_step || !h.is_finite() {
                    let worst = (0..2 * nr)
                        .max_by(|&a, &b| {
                            merson.y_new[a]
                                .abs()
                                .partial_cmp(&merson.y_new[b].abs())
                                .unwrap_or(std::cmp::Ordering::Equal)
                        })
                        .unwrap_or(0)
                        % nr;
                    let worst = ctl.plant.independent[worst];
                    return Err(RraError::Failure(format!(
                        "time {t}: the integration diverged (step {h:e} s below minimum_integrator_step_size); coordinate {} among the largest states",
                        ctl.plant.model.coordinates[worst].name
                    )));
                }
            }
        }
        x_prev.copy_from_slice(&x_next);
        t_prev_node = t0 + dt;
        record(&mut out, &mut ctl, &mut merson, t1, &y, &x_next)?;
    }
    // The control event at the final time still fires in OpenSim and
    // records its errors (its controls are never integrated).
    ctl.plant.expand(&y[..nr], &y[nr..], &mut qf, &mut uf);
    ctl.compute(t_end, t_end + dt, &qf, &uf, bounds, &mut errors)?;
    out.error_time.push(t_end);
    out.errors.extend_from_slice(&errors);
    Ok(out)
}
