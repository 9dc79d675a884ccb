//! DeGrooteFregly2016Muscle's analytic curves
//! (`OpenSim/Actuators/DeGrooteFregly2016Muscle.h`, constants at its end).

/// The class-specific properties of a DeGrooteFregly2016Muscle.
#[derive(Debug, Clone, PartialEq)]
pub struct DeGrooteParams {
    /// Shared muscle properties.
    pub geometry: super::MuscleGeometry,
    /// `active_force_width_scale` (default 1).
    pub active_force_width_scale: f64,
    /// `passive_fiber_strain_at_one_norm_force` (default 0.6).
    pub passive_fiber_strain_at_one_norm_force: f64,
    /// `tendon_strain_at_one_norm_force` (default 0.049).
    pub tendon_strain_at_one_norm_force: f64,
    /// `ignore_passive_fiber_force` (default false).
    pub ignore_passive_fiber_force: bool,
    /// `fiber_damping` (default 0).
    pub fiber_damping: f64,
}

/// Gaussian-like terms (b1, b2, b3, b4) of the active force-length curve.
const B: [[f64; 4]; 3] = [
    [
        0.8150671134243542,
        1.055033428970575,
        0.162384573599574,
        0.063303448465465,
    ],
    [
        0.433004984392647,
        0.716775413397760,
        -0.029947116970696,
        0.200356847296188,
    ],
    [0.1, 1.0, 0.353553390593274, 0.0],
];
/// Passive exponential shape factor.
const K_PE: f64 = 4.0;
/// Tendon curve constants.
const C1: f64 = 0.2;
const C2: f64 = 1.0;
const C3: f64 = 0.2;
/// Force-velocity constants.
const D1: f64 = -0.3211346127989808;
const D2: f64 = -8.149;
const D3: f64 = -0.374;
const D4: f64 = 0.8825327733249912;
/// Lower bound of normalized fibre length (where f_PE = 0).
pub const MIN_NORM_FIBER_LENGTH: f64 = 0.2;
/// Upper bound of normalized fibre length.
pub const MAX_NORM_FIBER_LENGTH: f64 = 1.8;

fn gaussian(x: f64, [b1, b2, b3, b4]: [f64; 4]) -> [f64; 2] {
    let s = b3 + b4 * x;
    let f = b1 * (-0.5 * (x - b2).powi(2) / (s * s)).exp();
    [f, f * (b2 - x) * (b3 + b2 * b4) / (s * s * s)]
}

impl DeGrooteParams {
    /// f_L: sum of three Gaussian-like curves, widened by the width scale.
    pub fn active_force_length(&self, l: f64) -> [f64; 2] {
        let scale = self.active_force_width_scale;
        let x = (l - 1.0) / scale + 1.0;
        B.iter().fold([0.0, 0.0], |acc, b| {
            let [f, d] = gaussian(x, *b);
            [acc[0] + f, acc[1] + d / scale]
        })
    }

    /// f_PE, zero at l~ = 0.2 and 1 at l~ = 1 + e0 (negative below 0.2).
    pub fn passive_force_length(&self, l: f64) -> [f64; 2] {
        if self.ignore_passive_fiber_force {
            return [0.0, 0.0];
        }
        let e0 = self.passive_fiber_strain_at_one_norm_force;
        let offset = (K_PE * (MIN_NORM_FIBER_LENGTH - 1.0) / e0).exp();
        let denom = K_PE.exp() - offset;
        let ex = (K_PE * (l - 1.0) / e0).exp();
        [(ex - offset) / denom, K_PE * ex / (e0 * denom)]
    }

    /// f_V(v~) = d1 ln(d2 v + d3 + sqrt((d2 v + d3)^2 + 1)) + d4.
    pub fn force_velocity(v: f64) -> [f64; 2] {
        let t = D2 * v + D3;
        let r = (t * t + 1.0).sqrt();
        [D1 * (t + r).ln() + D4, D1 * D2 / r]
    }

    /// v~(f_V) = (sinh((f_V - d4)/d1) - d3)/d2.
    pub fn force_velocity_inverse(fv: f64) -> f64 {
        (((fv - D4) / D1).sinh() - D3) / D2
    }

    /// Tendon stiffness k_T = ln((1 + c3)/c1) / (1 + e_T - c2).
    pub fn tendon_stiffness(&self) -> f64 {
        ((1.0 + C3) / C1).ln() / (1.0 + self.tendon_strain_at_one_norm_force - C2)
    }

    /// Normalized tendon length at normalized tendon force f_T
    /// (`calcTendonForceLengthInverseCurve`): ln((f_T + c3)/c1)/k_T + c2.
    pub fn tendon_force_length_inverse(&self, normalized_tendon_force: f64) -> f64 {
        ((normalized_tendon_force + C3) / C1).ln() / self.tendon_stiffness() + C2
    }

    /// f_T(strain) = c1 exp(k_T (1 + strain - c2)) - c3.
    pub fn tendon_force_length(&self, strain: f64) -> [f64; 2] {
        let kt = self.tendon_stiffness();
        let ex = (kt * (1.0 + strain - C2)).exp();
        [C1 * ex - C3, C1 * kt * ex]
    }

    /// Forces, velocities and powers at path length `length`, lengthening
    /// speed `speed`, activation `a` (not clamped) and normalized tendon
    /// force state (ignored with a rigid tendon): `calcMuscleLengthInfoHelper`,
    /// `calcFiberVelocityInfoHelper` (explicit tendon dynamics) and
    /// `calcMuscleDynamicsInfoHelper`.
    pub fn dynamics(
        &self,
        length: f64,
        speed: f64,
        a: f64,
        normalized_tendon_force: f64,
        rigid: bool,
    ) -> super::MuscleDynamics {
        let g = self.geometry;
        let width = g.optimal_fiber_length * g.pennation_angle_at_optimal.sin();
        let ntl = if rigid {
            1.0
        } else {
            self.tendon_force_length_inverse(normalized_tendon_force)
        };
        let lt = g.tendon_slack_length * ntl;
        let along = length - lt;
        let lf = (along * along + width * width).sqrt();
        let ln = lf / g.optimal_fiber_length;
        let cos = along / lf;
        let phi = (width / lf).asin();
        let fal = self.active_force_length(ln)[0];
        let fpe = self.passive_force_length(ln)[0];
        let vmax = g.max_speed();
        let (v, vn, fv, tendon_velocity) = if rigid {
            let v = speed * cos;
            (v, v / vmax, Self::force_velocity(v / vmax)[0], 0.0)
        } else {
            let fv = (normalized_tendon_force / cos - fpe) / (a * fal);
            let vn = Self::force_velocity_inverse(fv);
            let v = vn * vmax;
            (v, vn, fv, speed - v / cos)
        };
        let dphi = -v / lf * (width / along);
        let f0 = g.max_isometric_force;
        let active = f0 * a * fal * fv;
        let elastic = f0 * fpe;
        let damping = f0 * self.fiber_damping * vn;
        let total = active + elastic + damping;
        let tendon_force = if rigid {
            total * cos
        } else {
            f0 * normalized_tendon_force
        };
        super::MuscleDynamics {
            fiber_length: lf,
            tendon_length: lt,
            normalized_fiber_length: ln,
            pennation_angle: phi,
            cos_pennation: cos,
            fiber_velocity: v,
            normalized_fiber_velocity: vn,
            pennation_angular_velocity: dphi,
            tendon_force,
            fiber_force: total,
            active_fiber_force: active,
            passive_fiber_force: elastic + damping,
            fiber_active_power: -(active + damping) * v,
            fiber_passive_power: -elastic * v,
            tendon_power: -tendon_force * tendon_velocity,
            ..super::MuscleDynamics::default()
        }
    }
}
