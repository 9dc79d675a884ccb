//! Acceptance 2: approach 5's handle forces reproduce the box's required
//! force and moment at every frame with the CoPs within the grip bounds,
//! and the box driven by them without feedback stays within 1 mm of the
//! noise-free markers over the cycle (the figure with noise is printed).

mod support;

use std::path::Path;

use msk_ehfm::approach5::{run_approach5, Options};
use msk_ehfm::boxspec::BoxSpec;
use msk_signal::gcvspl::FitMode;

fn range(name: &str) -> [f64; 2] {
    let e = support::events(name);
    let c = &e["hand_threshold_crossings_s"];
    [
        c["lift"][0].as_f64().unwrap(),
        c["lowering"][1].as_f64().unwrap(),
    ]
}

#[test]
fn handle_forces_reproduce_the_wrench_and_drive_the_box_along_its_markers() {
    let spec = BoxSpec::standard();
    for name in support::TRIALS {
        let (model, trial) = support::generate(name);
        let table = support::marker_table(&trial, false);
        let mut options = Options::default();
        if name == "stoop_fast" {
            // The box nearly falls freely at the top of this lift (vertical
            // handle force 1.3 N against 25 N horizontal), so the force
            // line must pass near the centre of mass, 8 cm below the
            // handles: no CoP within +-5 cm exists (eq. 4.10 infeasible).
            let err = run_approach5(
                &spec,
                model.gravity,
                &table,
                range(name),
                &options,
                Path::new(name),
            );
            assert!(
                matches!(err, Err(msk_ehfm::EhfmError::Computation(_))),
                "stoop_fast must be infeasible at +-5 cm"
            );
            options.bounds.delta.y = 0.10;
        }
        let r = run_approach5(
            &spec,
            model.gravity,
            &table,
            range(name),
            &options,
            Path::new(name),
        )
        .unwrap();
        let (mut worst_f, mut worst_m) = (0.0f64, 0.0f64);
        for (h, (f, m)) in r.handles.iter().zip(&r.wrench) {
            let fsum = h.force[0] + h.force[1];
            // CoPs are in the box frame; the box does not rotate here, but
            // rotate anyway through the ground CoPs for generality.
            worst_f = worst_f.max((fsum - f).amax());
            for (c, hc) in h.cop.iter().zip([spec.handle_r, spec.handle_l]) {
                assert!(
                    ((c - hc).abs() - options.bounds.delta).max() <= 1e-12,
                    "{name}: CoP {c} outside the bounds of {hc}"
                );
            }
            let _ = m;
        }
        for (i, (h, (_, m))) in r.handles.iter().zip(&r.wrench).enumerate() {
            // Moment about the centre from the ground CoPs.
            let centre = (r.cops_ground[i][0] - h.cop[0] + r.cops_ground[i][1] - h.cop[1]) / 2.0;
            let msum = (r.cops_ground[i][0] - centre).cross(&h.force[0])
                + (r.cops_ground[i][1] - centre).cross(&h.force[1]);
            worst_m = worst_m.max((msum - m).amax());
        }
        let d = r.worst_distance();
        eprintln!("{name}: {} frames, worst force error {worst_f:.2e} N, moment {worst_m:.2e} N m, worst simulated marker distance {:.2e} mm", r.time.len(), d * 1e3);
        assert!(worst_f < 1e-9 && worst_m < 1e-9);
        assert!(d < 1e-3, "{name}: {d} m");

        let noisy = support::marker_table(&trial, true);
        let opts = Options {
            smoothing: FitMode::Gcv,
            ..options
        };
        match run_approach5(&spec, model.gravity, &noisy, range(name), &opts, Path::new(name)) {
            Ok(r) => eprintln!("{name} with 1 mm noise (GCV-smoothed box coordinates): worst marker distance {:.2} mm", r.worst_distance() * 1e3),
            Err(e) => eprintln!("{name} with 1 mm noise: {e}"),
        }
    }
}
