//! RRATool's residual averages and the mass-centre adjustment
//! (`RRATool::adjustCOMToReduceResiduals`, `computeAverageResiduals`).
//!
//! Before tracking, the average residuals come from OpenSim's
//! InverseDynamics *analysis* on the desired kinematics: at every row of
//! the (padded, filtered) storage from `findIndex(t0)` to `findIndex(t1)`
//! the actuator forces that produce the spline accelerations exactly, of
//! least `sum (f / F0)^2` (`InverseDynamics::record`, LAPACK `dgglse`);
//! averaged over time (`Storage::computeAverage`: trapezoidal area over
//! the time span). From the averages of the actuators named `FX`, `FY`,
//! `FZ`, `MX`, `MY`, `MZ` and the body's weight `W = |g_y| m`:
//!
//! ```text
//! dx = MZ / W,  dz = -MX / W   (each clamped to 0.1 m)
//! com_x -= dx,  com_z -= dz    (the body-frame mass centre)
//! total mass change = FY / g_y, shared over the bodies by mass
//! ```
//!
//! The mass changes are only recommended (printed); the tracking then runs
//! on the model with the shifted mass centre, and its own average
//! residuals (from the Actuation records) go to `_avgResiduals.txt`.

use msk_mechanics::dense::{cholesky, cholesky_solve};
use msk_model::model::Model;

use crate::desired::Desired;
use crate::plant::Plant;
use crate::RraError;

/// The residual actuators' names, in RRATool's order.
pub const RESIDUAL_NAMES: [&str; 6] = ["FX", "FY", "FZ", "MX", "MY", "MZ"];

/// Average residual forces and moments.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Averages {
    /// FX, FY, FZ (N).
    pub force: [f64; 3],
    /// MX, MY, MZ (N m).
    pub moment: [f64; 3],
}

/// The time average (trapezoidal) of every column of `rows` (row-major,
/// `m` per row) at `time`.
pub fn time_average(time: &[f64], rows: &[f64], m: usize) -> Vec<f64> {
    let mut area = vec![0.0; m];
    if time.len() < 2 {
        return rows.get(..m).map_or(area.clone(), <[f64]>::to_vec);
    }
    for i in 0..time.len() - 1 {
        let dt = time[i + 1] - time[i];
        for j in 0..m {
            area[j] += 0.5 * (rows[i * m + j] + rows[(i + 1) * m + j]) * dt;
        }
    }
    let span = time[time.len() - 1] - time[0];
    for a in &mut area {
        *a /= span;
    }
    area
}

/// The averages of the columns named FX..MZ in `names` (0 when absent).
pub fn residual_averages(names: &[String], averages: &[f64]) -> Averages {
    let get = |n: &str| {
        names
            .iter()
            .position(|x| x == n)
            .map_or(0.0, |i| averages[i])
    };
    Averages {
        force: [get("FX"), get("FY"), get("FZ")],
        moment: [get("MX"), get("MY"), get("MZ")],
    }
}

/// InverseDynamics analysis over the desired rows `[i0, i1]`: the time
/// averages of every actuator's force (in actuator order).
pub fn inverse_dynamics_averages(
    plant: &mut Plant<'_>,
    desired: &Desired,
    i0: usize,
    i1: usize,
) -> Result<Vec<f64>, RraError> {
    let forces = inverse_dynamics_forces(plant, desired, i0, i1)?;
    Ok(time_average(
        &desired.time[i0..=i1],
        &forces,
        plant.actuators.len(),
    ))
}

/// InverseDynamics analysis over the desired rows `[i0, i1]`: every
/// actuator's force per row (row-major, one row per desired row).
pub fn inverse_dynamics_forces(
    plant: &mut Plant<'_>,
    desired: &Desired,
    i0: usize,
    i1: usize,
) -> Result<Vec<f64>, RraError> {
    let n = plant.n();
    let nr = plant.nr();
    let na = plant.actuators.len();
    let mut udot = vec![0.0; n];
    let mut a_r = vec![0.0; nr];
    let mut tau = vec![0.0; nr];
    let mut s = vec![0.0; nr * nr];
    let mut forces = Vec::with_capacity((i1 + 1 - i0) * na);
    let d2: Vec<f64> = plant
        .actuators
        .iter()
        .map(|a| a.optimal_force * a.optimal_force)
        .collect();
    for i in i0..=i1 {
        let t = desired.time[i];
        let q = &desired.q_rows[i * n..(i + 1) * n];
        let u = &desired.u_rows[i * n..(i + 1) * n];
        desired.u.eval_into(t, 1, &mut udot);
        plant.set_state(t, q, u)?;
        // Generalized forces on the independent coordinates for their
        // target accelerations: tau_r = C'MC udot_r + bias_r.
        plant.reduce_into(&udot, &mut a_r);
        for r in 0..nr {
            let mut v = plant.bias_r[r];
            for c in 0..nr {
                v += plant.mass_r[c * nr + r] * a_r[c];
            }
            tau[r] = v;
        }
        // Least sum (f/F0)^2 with G_r f = tau_r: f = D G_r' (G_r D G_r')^-1 tau_r.
        let g = &plant.gen_r;
        for r in 0..nr {
            for c in 0..=r {
                let mut v = 0.0;
                for a in 0..na {
                    v += g[a * nr + r] * d2[a] * g[a * nr + c];
                }
                s[c * nr + r] = v;
                s[r * nr + c] = v;
            }
        }
        if !cholesky(&mut s, nr) {
            let k = (0..nr)
                .find(|&k| (0..na).all(|a| g[a * nr + k] == 0.0))
                .map_or_else(String::new, |k| {
                    format!(
                        ": no actuator moves coordinate {}",
                        plant.model.coordinates[plant.independent[k]].name
                    )
                });
            return Err(RraError::Input(format!(
                "time {t}: the actuators cannot produce every generalized force{k}"
            )));
        }
        cholesky_solve(&s, nr, &mut tau);
        for a in 0..na {
            let mut v = 0.0;
            for k in 0..nr {
                v += g[a * nr + k] * tau[k];
            }
            forces.push(d2[a] * v);
        }
    }
    Ok(forces)
}

/// The mass-centre shift and mass recommendation.
#[derive(Debug, Clone, PartialEq)]
pub struct ComAdjustment {
    /// The adjusted body.
    pub body: usize,
    /// `dx`, `dz` as RRATool prints them (subtracted from the mass centre).
    pub dx: f64,
    /// See `dx`.
    pub dz: f64,
    /// The mass centre before.
    pub old_com: [f64; 3],
    /// The mass centre after.
    pub new_com: [f64; 3],
    /// Recommended total mass change (kg).
    pub total_mass_change: f64,
    /// Per body (ground excluded): name, mass, recommended mass.
    pub masses: Vec<(String, f64, f64)>,
}

/// `RRATool::adjustCOMToReduceResiduals(FAve, MAve)`: the shift of
/// `body`'s mass centre and the recommended masses.
pub fn com_adjustment(
    model: &Model,
    body: usize,
    avg: &Averages,
) -> Result<ComAdjustment, RraError> {
    let g = model.gravity;
    let b = &model.bodies[body];
    let weight = g.y.abs() * b.mass;
    if weight < 1e-14 {
        return Err(RraError::Input(format!(
            "adjusted_com_body {:?} has no weight",
            b.name
        )));
    }
    let limit = 0.1;
    let dx = (avg.moment[2] / weight).clamp(-limit, limit);
    let dz = (-avg.moment[0] / weight).clamp(-limit, limit);
    let old = b.mass_center;
    let new = [old.x - dx, old.y, old.z - dz];
    let dmass = if g.y != 0.0 { avg.force[1] / g.y } else { 0.0 };
    let bodies = &model.bodies[1..];
    let total: f64 = bodies.iter().map(|b| b.mass).sum();
    let masses = bodies
        .iter()
        .map(|b| {
            let change = if total > 0.0 {
                dmass * b.mass / total
            } else {
                0.0
            };
            (b.name.clone(), b.mass, b.mass + change)
        })
        .collect();
    Ok(ComAdjustment {
        body,
        dx,
        dz,
        old_com: [old.x, old.y, old.z],
        new_com: new,
        total_mass_change: dmass,
        masses,
    })
}

/// C++ stream formatting of a double (`%g`, 6 significant digits), as
/// RRATool's messages and `_avgResiduals.txt` print numbers.
pub fn g6(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return if v.is_nan() {
            "nan".into()
        } else if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    let exp = v.abs().log10().floor() as i32;
    let trim = |s: String| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    // Rounding may carry into the next power of ten.
    let e = format!("{v:.5e}");
    let (mantissa, e_exp) = e.split_once('e').unwrap_or((&e, "0"));
    let e_exp: i32 = e_exp.parse().unwrap_or(exp);
    if (-4..6).contains(&e_exp) {
        let decimals = (5 - e_exp).max(0) as usize;
        trim(format!("{v:.decimals$}"))
    } else {
        let m = trim(mantissa.to_string());
        let sign = if e_exp < 0 { '-' } else { '+' };
        format!("{m}e{sign}{:02}", e_exp.abs())
    }
}

impl ComAdjustment {
    /// RRATool's "Summary of Mass Adjustments" message.
    pub fn message(&self, body_name: &str) -> String {
        let mut m = String::new();
        let star = "************************************************************";
        m.push_str(&format!(
            "\n{star}\n*      Summary of Mass Adjustments to Reduce Residuals     *\n{star}\n"
        ));
        m.push_str(&format!("* Body adjusted: {body_name}\n"));
        m.push_str(&format!(
            "* Mass Center (COM) adjustment: dx ={}, dz ={}\n",
            g6(self.dx),
            g6(self.dz)
        ));
        m.push_str(&format!(
            "* New COM location: ~[{},{},{}]\n",
            g6(self.new_com[0]),
            g6(self.new_com[1]),
            g6(self.new_com[2])
        ));
        m.push_str(&format!(
            "{star}\n* Recommended mass adjustments:                             \n"
        ));
        m.push_str(&format!(
            "*  Total mass change: {}\n",
            g6(self.total_mass_change)
        ));
        for (name, old, new) in &self.masses {
            m.push_str(&format!(
                "*  {name}: orig mass = {}, new mass = {}\n",
                g6(*old),
                g6(*new)
            ));
        }
        m.push_str(&format!("{star}\n* Note: Edit the model to make recommended adjustments to  *\n*       mass properties.                                   *\n{star}\n"));
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn g6_prints_as_cpp_streams() {
        assert_eq!(g6(1.0), "1");
        assert_eq!(g6(-0.0123456789), "-0.0123457");
        assert_eq!(g6(123456.7), "123457");
        assert_eq!(g6(1234567.0), "1.23457e+06");
        assert_eq!(g6(0.00001234), "1.234e-05");
        assert_eq!(g6(999999.9), "1e+06");
    }

    #[test]
    fn trapezoidal_average_over_uneven_times() {
        let t = [0.0, 1.0, 3.0];
        let v = [0.0, 2.0, 2.0];
        let a = time_average(&t, &v, 1);
        assert!((a[0] - (1.0 + 4.0) / 3.0).abs() < 1e-15);
    }
}
