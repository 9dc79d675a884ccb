//! Approach 1 (thesis 4.3.4.1): a gravity-oriented share of the box weight
//! on each hand during handling.
//!
//! Force `m g / n_hands` in ground (half the weight with two hands, all of
//! it with one), applied to the hand body at the hand marker (the base of
//! the third metacarpal, RMC3/LMC3) as measured, from load on to load off;
//! zero outside handling. The box markers are not used.

use std::path::Path;

use msk_formats::MarkerTable;
use msk_model::model::Model;
use nalgebra::Vector3;

use crate::cycle::Cycle;
use crate::loads::{HandLoad, HandLoads};
use crate::EhfmError;

/// The hands: body names and the marker on each (right first).
#[derive(Debug, Clone, PartialEq)]
pub struct Hands {
    /// Hand bodies.
    pub bodies: Vec<String>,
    /// Hand markers (base of the third metacarpal).
    pub markers: Vec<String>,
}

impl Default for Hands {
    fn default() -> Self {
        Self {
            bodies: vec!["hand_r".into(), "hand_l".into()],
            markers: vec!["RMC3".into(), "LMC3".into()],
        }
    }
}

impl Hands {
    /// One hand only (`r` or `l`): the Elev1Hand tasks of chapter 6.
    pub fn one(side: char) -> Self {
        let (b, m) = if side == 'l' {
            ("hand_l", "LMC3")
        } else {
            ("hand_r", "RMC3")
        };
        Self {
            bodies: vec![b.into()],
            markers: vec![m.into()],
        }
    }

    /// Body indices in `model`, or an error naming what is missing.
    pub fn body_indices(&self, model: &Model, source: &Path) -> Result<Vec<usize>, EhfmError> {
        if self.bodies.is_empty() || self.bodies.len() != self.markers.len() {
            return Err(EhfmError::input(
                source,
                format!(
                    "expected one marker per hand body, got bodies {:?} and markers {:?}",
                    self.bodies, self.markers
                ),
            ));
        }
        self.bodies
            .iter()
            .map(|b| {
                model.body_index(b).ok_or_else(|| {
                    EhfmError::input(
                        source,
                        format!("hand body `{b}` not found in model `{}`", model.name),
                    )
                })
            })
            .collect()
    }
}

/// Approach 1's hand loads at the marker frames.
pub fn hand_loads(
    model: &Model,
    markers: &MarkerTable,
    cycle: &Cycle,
    box_mass: f64,
    hands: &Hands,
    model_source: &Path,
    markers_source: &Path,
) -> Result<HandLoads, EhfmError> {
    hands.body_indices(model, model_source)?;
    let markers = markers.to_meters();
    let share = box_mass / hands.bodies.len() as f64;
    let weight: Vector3<f64> = share * model.gravity;
    let mut out = HandLoads {
        time: markers.time.clone(),
        hands: Vec::new(),
    };
    for (body, name) in hands.bodies.iter().zip(&hands.markers) {
        let k = markers.marker_index(name).ok_or_else(|| {
            EhfmError::input(
                markers_source,
                format!("hand marker `{name}` is not in the marker file"),
            )
        })?;
        let mut h = HandLoad {
            body: body.clone(),
            force: Vec::with_capacity(markers.nframes()),
            point: Vec::with_capacity(markers.nframes()),
        };
        for (i, &t) in markers.time.iter().enumerate() {
            let p = Vector3::from(markers.frame(i)[k]);
            let on = cycle.is_handling(t);
            if on && !p.iter().all(|v| v.is_finite()) {
                return Err(EhfmError::input(
                    markers_source,
                    format!("hand marker `{name}` is missing at t = {t} during handling"),
                ));
            }
            h.force.push(if on { weight } else { Vector3::zeros() });
            h.point.push(if p.iter().all(|v| v.is_finite()) {
                p
            } else {
                Vector3::zeros()
            });
        }
        out.hands.push(h);
    }
    Ok(out)
}
