//! The benchmarks' frames near a model's default pose, shared by msk-so's
//! and msk-scso's benches and the tests that replay them (included with
//! `#[path]`).

/// 16 consecutive frames (0.01 s apart) near the default pose: each free
/// coordinate moved by `0.02 sin(w t)` with `w` growing with its index,
/// rates and accelerations consistent with it; locked coordinates stay.
pub fn default_frames(model: &msk_model::Model) -> msk_so::Frames {
    let n = model.coordinates.len();
    let mut f = msk_so::Frames {
        time: Vec::new(),
        n,
        q: Vec::new(),
        qdot: Vec::new(),
        qddot: Vec::new(),
    };
    for i in 0..16 {
        let t = i as f64 * 0.01;
        f.time.push(t);
        for (k, c) in model.coordinates.iter().enumerate() {
            let w = 1.0 + 0.1 * k as f64;
            let moving = if c.locked { 0.0 } else { 1.0 };
            f.q.push(c.default_value + moving * 0.02 * (w * t).sin());
            f.qdot.push(moving * 0.02 * w * (w * t).cos());
            f.qddot.push(moving * -0.02 * w * w * (w * t).sin());
        }
    }
    f
}

/// A weak reserve (`<coordinate>_weak_reserve`, `optimal_force`, unbounded
/// control) on every unlocked coordinate no actuator drives yet. With
/// OpenSim's default minimum activation of 0.01 the cyclist's muscles
/// cannot balance some of these frames alone (clarabel proves frames 0 to
/// 2 and 13 to 15 infeasible without them); a weak reserve costs
/// `(M / optimal_force)^2`, so the muscles still carry what they can.
pub fn add_weak_reserves(model: &mut msk_model::Model, optimal_force: f64) {
    use msk_model::model::{Force, ForceKind};
    let driven: Vec<usize> = model
        .forces
        .iter()
        .filter_map(|f| match f.kind {
            ForceKind::CoordinateActuator { coordinate, .. } => Some(coordinate),
            _ => None,
        })
        .collect();
    for k in 0..model.coordinates.len() {
        let c = &model.coordinates[k];
        if c.locked || driven.contains(&k) {
            continue;
        }
        let name = format!("{}_weak_reserve", c.name);
        model.forces.push(Force {
            name,
            class: "CoordinateActuator".into(),
            applies_force: true,
            kind: ForceKind::CoordinateActuator {
                coordinate: k,
                optimal_force,
                control: [f64::NEG_INFINITY, f64::INFINITY],
            },
            extra: Vec::new(),
        });
    }
}
