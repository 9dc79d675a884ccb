//! Acceptance 3: approach 2's implied hand forces `-m/2 (a_hand - g)`
//! equal approach 1's static half-weights within 1 % while the box does
//! not accelerate (the standing hold), and on the fast trial differ from
//! them by the box's `m a` (the fixture's exact box acceleration).

mod support;

use std::path::Path;

use msk_ehfm::approach2::implied_forces;
use msk_signal::gcvspl::FitMode;

#[test]
fn implied_hand_forces_match_static_loads_at_rest_and_differ_by_m_a_when_fast() {
    for name in ["stoop_slow", "stoop_fast", "squat_fast"] {
        let (model, trial) = support::generate(name);
        let table = support::marker_table(&trial, false);
        let hands = vec!["RMC3".to_string(), "LMC3".to_string()];
        let f = implied_forces(
            &table,
            &hands,
            5.0,
            &model.gravity,
            FitMode::ErrorVariance(0.0),
            Path::new(name),
        )
        .unwrap();
        let static_load = 5.0 * model.gravity;
        let e = support::events(name);
        let hold = [
            e["phases_s"]["standing_hold"][0].as_f64().unwrap(),
            e["phases_s"]["standing_hold"][1].as_f64().unwrap(),
        ];
        let (mut worst_hold, mut worst_ma, mut peak_ma) = (0.0f64, 0.0f64, 0.0f64);
        for (i, &t) in trial.time.iter().enumerate() {
            if !trial.handling[i] {
                continue;
            }
            let diff = f[i][0] + f[i][1] - 2.0 * static_load;
            let ma = -10.0 * trial.box_acceleration[i];
            if t > hold[0] + 0.02 && t < hold[1] - 0.02 {
                for fh in &f[i] {
                    worst_hold = worst_hold.max((fh - static_load).norm() / static_load.norm());
                }
            }
            // Interior frames: the spline's end conditions do not matter.
            if i > 3 && i + 4 < trial.nframes() {
                worst_ma = worst_ma.max((diff - ma).norm());
                peak_ma = peak_ma.max(ma.norm());
            }
        }
        eprintln!("{name}: hold relative difference {:.2e}; |(F2 - F1) - (-m a)| max {worst_ma:.3e} N (peak m a {peak_ma:.1} N)", worst_hold);
        assert!(worst_hold < 0.01);
        assert!(
            worst_ma < 0.01 * peak_ma.max(1.0),
            "{worst_ma} vs {peak_ma}"
        );
    }
}
