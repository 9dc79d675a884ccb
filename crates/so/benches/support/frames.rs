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
