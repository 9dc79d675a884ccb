//! `MuscleFixedWidthPennationModel` (`OpenSim/Actuators/MuscleFixedWidthPennationModel.cpp`):
//! the fibre keeps a constant height h = l_opt sin(alpha_opt).

/// The fixed-width pennation model of one muscle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedWidthPennation {
    /// Optimal fibre length (m).
    pub optimal_fiber_length: f64,
    /// Pennation angle at optimal fibre length (rad).
    pub pennation_angle_at_optimal: f64,
    /// Maximum pennation angle (rad).
    pub maximum_pennation_angle: f64,
    /// Parallelogram height h.
    pub height: f64,
    /// sin of the maximum pennation angle.
    pub maximum_sin_pennation: f64,
    /// Minimum fibre length: h / sin(alpha_max), or 1% of l_opt when
    /// alpha_max is 0.
    pub minimum_fiber_length: f64,
    /// Minimum fibre length along the tendon.
    pub minimum_fiber_length_along_tendon: f64,
}

pub use msk_model::model::SIGNIFICANT_REAL;

impl FixedWidthPennation {
    /// The model (`extendFinalizeFromProperties`).
    pub fn new(
        optimal_fiber_length: f64,
        pennation_angle_at_optimal: f64,
        maximum_pennation_angle: f64,
    ) -> Self {
        let height = optimal_fiber_length * pennation_angle_at_optimal.sin();
        let maximum_sin_pennation = maximum_pennation_angle.sin();
        let minimum_fiber_length = if maximum_pennation_angle > SIGNIFICANT_REAL {
            height / maximum_sin_pennation
        } else {
            optimal_fiber_length * 0.01
        };
        Self {
            optimal_fiber_length,
            pennation_angle_at_optimal,
            maximum_pennation_angle,
            height,
            maximum_sin_pennation,
            minimum_fiber_length,
            minimum_fiber_length_along_tendon: minimum_fiber_length * maximum_pennation_angle.cos(),
        }
    }

    /// Pennation angle of a fibre of this length (`calcPennationAngle`).
    pub fn pennation_angle(&self, fiber_length: f64) -> f64 {
        if self.pennation_angle_at_optimal <= f64::EPSILON {
            return 0.0;
        }
        if fiber_length > self.minimum_fiber_length {
            let s = self.height / fiber_length;
            if s < self.maximum_sin_pennation {
                s.asin()
            } else {
                self.maximum_pennation_angle
            }
        } else {
            self.maximum_pennation_angle
        }
    }

    /// Fibre length from musculotendon and tendon lengths (`calcFiberLength`):
    /// sqrt(h^2 + (L - l_T)^2), or the minimum length when the fibre would
    /// be shorter along the tendon than its minimum.
    pub fn fiber_length(&self, musculotendon_length: f64, tendon_length: f64) -> f64 {
        let along = musculotendon_length - tendon_length;
        if along >= self.minimum_fiber_length_along_tendon {
            (self.height * self.height + along * along).sqrt()
        } else {
            self.minimum_fiber_length
        }
    }

    /// `clampFiberLength`.
    pub fn clamp_fiber_length(&self, fiber_length: f64) -> f64 {
        fiber_length.max(self.minimum_fiber_length)
    }

    /// Fibre velocity (`calcFiberVelocity`): (L' - l_T') cos(alpha).
    pub fn fiber_velocity(
        &self,
        cos_pennation: f64,
        musculotendon_speed: f64,
        tendon_speed: f64,
    ) -> f64 {
        (musculotendon_speed - tendon_speed) * cos_pennation
    }
}
