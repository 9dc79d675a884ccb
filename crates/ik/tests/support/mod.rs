//! Shared helpers of the IK integration tests: synthetic markers and noise.
#![allow(dead_code)]

// Not every test binary that includes this module uses the lifting fixture.
#[allow(unused_imports)]
pub use msk_fixtures::closed_loop as lift;

use msk_formats::trc::{LengthUnit, MarkerTable};
use msk_mechanics::kinematics::{self, Data};
use msk_model::model::{Marker, Model};
use nalgebra::Vector3;

/// Put six markers on every body except ground, `arm` metres either side
/// of the body's mass centre along its x, y and z axes.
pub fn add_body_markers(model: &mut Model, arm: f64) {
    for b in 1..model.bodies.len() {
        let c = model.bodies[b].mass_center;
        let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
        for (axis, offset) in ["x", "y", "z"].iter().zip(axes) {
            for (sign, s) in [("p", 1.0), ("m", -1.0)] {
                model.markers.push(Marker {
                    name: format!("{}_{sign}{axis}", model.bodies[b].name),
                    body: b,
                    location: c + offset * (s * arm),
                    fixed: false,
                });
            }
        }
    }
}

/// A deterministic normal sampler (LCG + Box-Muller).
pub struct Noise(u64);

impl Noise {
    /// Seeded sampler.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A standard normal sample.
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// Marker table (in `units`) of the model's markers along the poses `qs`,
/// with normal noise of standard deviation `sigma` metres per component.
pub fn synthesize(
    model: &Model,
    times: &[f64],
    qs: &[Vec<f64>],
    sigma: f64,
    noise: &mut Noise,
    units: LengthUnit,
) -> MarkerTable {
    let mut data = Data::new(model);
    let scale = 1.0 / units.to_meters();
    let mut positions = Vec::new();
    for q in qs {
        kinematics::update_positions(model, &mut data, q);
        for m in &model.markers {
            let p = kinematics::station_position(model, &data, m.body, &m.location);
            let e = Vector3::new(noise.normal(), noise.normal(), noise.normal()) * sigma;
            positions.push(((p + e) * scale).into());
        }
    }
    let rate = if times.len() > 1 {
        1.0 / (times[1] - times[0])
    } else {
        1.0
    };
    MarkerTable::uniform(
        model.markers.iter().map(|m| m.name.clone()).collect(),
        times.to_vec(),
        positions,
        rate,
        units,
    )
}
