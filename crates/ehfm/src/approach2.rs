//! Approach 2 (thesis 4.3.4.2): half the box mass added to each hand.
//!
//! The added mass `m_a` (half the box, all of it with one hand) is a point
//! mass at the hand marker (the base of the third metacarpal, where
//! approach 1 applies its force), so the two approaches load the same
//! point. The hand's centre of mass moves to the combined centre `c' =
//! (m_h c_h + m_a p) / (m_h + m_a)` and its inertia becomes, by the
//! parallel-axis theorem about `c'`, `I' = I_h + m_h (|d_h|^2 E - d_h
//! d_h^T) + m_a (|d_a|^2 E - d_a d_a^T)` with `d_h = c_h - c'`, `d_a = p -
//! c'` (the point mass has no inertia of its own). The box's own rotational
//! inertia is not represented, as in the thesis.
//!
//! The hand force this model implies (B-SI.7) is `-m_a (a_p - g)`, `a_p`
//! the acceleration of the hand marker; it equals approach 1's `m_a g` when
//! the hands do not accelerate and differs from it by `-m_a a_p`.

use std::path::Path;

use msk_model::model::Model;
use nalgebra::{Matrix3, Vector3};

use crate::approach1::Hands;
use crate::EhfmError;

/// `model` with the box mass shared among the hands (rules in the module
/// docs); the model is renamed `<name>_approach2`.
pub fn add_box_mass(
    model: &Model,
    box_mass: f64,
    hands: &Hands,
    source: &Path,
) -> Result<Model, EhfmError> {
    let bodies = hands.body_indices(model, source)?;
    let added = box_mass / bodies.len() as f64;
    let mut out = model.clone();
    out.name = format!("{}_approach2", model.name);
    for (b, marker) in bodies.iter().zip(&hands.markers) {
        let k = model.marker_index(marker).ok_or_else(|| {
            EhfmError::input(
                source,
                format!("hand marker `{marker}` not found in model `{}`", model.name),
            )
        })?;
        if model.markers[k].body != *b {
            return Err(EhfmError::input(
                source,
                format!(
                    "hand marker `{marker}` is on body `{}`, not on hand `{}`",
                    model.bodies[model.markers[k].body].name, model.bodies[*b].name
                ),
            ));
        }
        let p = model.markers[k].location;
        let body = &mut out.bodies[*b];
        let (mh, ch) = (body.mass, body.mass_center);
        let m = mh + added;
        let c = (mh * ch + added * p) / m;
        let shift = |mass: f64, d: Vector3<f64>| {
            mass * (d.norm_squared() * Matrix3::identity() - d * d.transpose())
        };
        let i = body.inertia_matrix() + shift(mh, ch - c) + shift(added, p - c);
        body.mass = m;
        body.mass_center = c;
        body.set_inertia_matrix(&i);
    }
    Ok(out)
}

/// The hand force approach 2 implies, `-m_a (a - g)`, for a hand marker
/// acceleration `a` in ground.
pub fn implied_hand_force(
    added_mass: f64,
    acceleration: &Vector3<f64>,
    gravity: &Vector3<f64>,
) -> Vector3<f64> {
    -added_mass * (acceleration - gravity)
}

/// Per frame and hand, the implied force `-m_a (a - g)` with `a` the hand
/// marker acceleration from a quintic GCVSPL fit of its trajectory
/// (`smoothing`: `ErrorVariance(0)` interpolates).
pub fn implied_forces(
    markers: &msk_formats::MarkerTable,
    hand_markers: &[String],
    added_mass: f64,
    gravity: &Vector3<f64>,
    smoothing: msk_signal::gcvspl::FitMode,
    source: &Path,
) -> Result<Vec<Vec<Vector3<f64>>>, EhfmError> {
    let markers = markers.to_meters();
    let n = markers.nframes();
    let mut fitter = msk_signal::gcvspl::Fitter::new(5, &markers.time, None)
        .map_err(|e| EhfmError::input(source, format!("marker times: {e}")))?;
    let mut out = vec![vec![Vector3::zeros(); hand_markers.len()]; n];
    let mut column = vec![0.0; n];
    for (h, name) in hand_markers.iter().enumerate() {
        let k = markers.marker_index(name).ok_or_else(|| {
            EhfmError::input(
                source,
                format!("hand marker `{name}` is not in the marker file"),
            )
        })?;
        let mut acc = vec![Vector3::zeros(); n];
        for axis in 0..3 {
            for (i, c) in column.iter_mut().enumerate() {
                *c = markers.frame(i)[k][axis];
            }
            let s = fitter
                .fit(&column, smoothing)
                .map_err(|e| EhfmError::Computation(format!("spline of `{name}`: {e}")))?;
            for (i, a) in acc.iter_mut().enumerate() {
                a[axis] = s.derivative(markers.time[i], 2);
            }
        }
        for i in 0..n {
            out[i][h] = implied_hand_force(added_mass, &acc[i], gravity);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_axis_keeps_the_inertia_about_the_old_centre_consistent() {
        // A hand of 0.5 kg with its centre at the origin, 5 kg added at
        // (0, -0.1, 0): the combined centre is at -0.1 * 5 / 5.5; the
        // moment about z through it is m_h c^2 + m_a (0.1 - c)^2 + I_zz.
        let mut b = msk_model_builder::ModelBuilder::new("h");
        b.add_body(
            "hand_r",
            0.5,
            Vector3::zeros(),
            [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0],
        );
        b.add_free_joint(
            "free",
            "ground",
            msk_model_builder::Offset::identity(),
            "hand_r",
            msk_model_builder::Offset::identity(),
            ["a", "b", "c", "x", "y", "z"],
        );
        b.add_marker("RMC3", "hand_r", Vector3::new(0.0, -0.1, 0.0));
        let model = b.build().unwrap();
        let out = add_box_mass(&model, 5.0, &Hands::one('r'), Path::new("h")).unwrap();
        let h = &out.bodies[1];
        let c = 0.1 * 5.0 / 5.5;
        assert!((h.mass - 5.5).abs() < 1e-15);
        assert!((h.mass_center.y + c).abs() < 1e-15);
        let izz = 1e-3 + 0.5 * c * c + 5.0 * (0.1 - c) * (0.1 - c);
        assert!((h.inertia[2] - izz).abs() < 1e-15);
        assert!(
            (h.inertia[1] - 1e-3).abs() < 1e-15,
            "no change about the offset axis"
        );
    }
}
