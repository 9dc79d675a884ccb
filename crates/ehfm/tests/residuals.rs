//! Acceptance 5 (thesis table 4.2): on the fast trials, the approaches
//! that account for the load's acceleration give a lower vertical pelvis
//! residual RMS than approach 1's static half-weights. The whole chain runs
//! on the fixture files (noisy markers, force plates): motion cycle, IK
//! without box markers, each approach's loads or model, then ID over the
//! handling phase with the base residuals of `msk_id`.

mod support;

use std::path::Path;

use msk_ehfm::approach1::{hand_loads, Hands};
use msk_ehfm::approach2::add_box_mass;
use msk_ehfm::approach5::{run_approach5, Options};
use msk_ehfm::boxspec::BoxSpec;
use msk_ehfm::cycle::{detect, hand_signal_from_markers, CycleOptions};
use msk_ehfm::loads::write_merged;
use msk_ehfm::onset::{refine, OnsetWindow};
use msk_ehfm::welded::weld_box;
use msk_formats::{read_trc, write_storage, WriteOptions};
use msk_id::tool::{run as run_id, IdOptions};
use msk_ik::{run as run_ik, RunOptions, Tasks};
use msk_mechanics::loads::LoadSet;
use msk_model::model::Model;
use msk_signal::gcvspl::FitMode;

/// RMS of the vertical (ground Y) base residual force over `range`.
fn vertical_rms(model: &Model, motion: &Path, loads: &Path, range: [f64; 2]) -> f64 {
    let table = msk_formats::read_storage(motion).unwrap();
    let loads = LoadSet::read(model, loads).unwrap();
    let options = IdOptions {
        lowpass: Some(6.0),
        time_range: Some(range),
        ..IdOptions::default()
    };
    let r = run_id(model, &table, motion, Some(loads), &options).unwrap();
    let res = r.residuals.unwrap();
    let k = res
        .table
        .labels
        .iter()
        .position(|l| l == "FY_ground_at_com")
        .unwrap();
    res.rms[k]
}

#[test]
fn load_acceleration_lowers_the_vertical_residual_on_fast_trials() {
    for (name, noisy) in [
        ("stoop_fast", false),
        ("squat_fast", false),
        ("stoop_fast", true),
        ("squat_fast", true),
    ] {
        let fx = support::fixtures();
        let model_path = fx.join("models/lifting_75kg.osim");
        let model = msk_model::osim::read(&model_path).unwrap().model;
        let trc = fx.join(format!("trials/{name}_markers.trc"));
        let grf = fx.join(format!("trials/{name}_grf.xml"));
        let markers = if noisy {
            read_trc(&trc).unwrap().to_meters()
        } else {
            support::marker_table(&support::generate(name).1, false)
        };
        let opts = CycleOptions::default();
        let s = hand_signal_from_markers(
            &markers,
            &model.gravity.normalize().scale(-1.0),
            &opts,
            &trc,
        )
        .unwrap();
        let c = detect(&s, &opts, &trc).unwrap();
        let cycle = refine(&markers, &c, &opts, OnsetWindow::default(), &trc).unwrap();
        let range = cycle.handling();
        let hands = Hands::default();
        let spec = BoxSpec::standard();
        let dir = tempfile::tempdir().unwrap();

        // IK without box markers (they are not in the model).
        let src = trc.display().to_string();
        let tasks = Tasks::resolve(&model, &markers.marker_names, &[], None, &src, "-").unwrap();
        let ik = run_ik(&model, &markers, tasks, &RunOptions::default(), &src).unwrap();
        let motion = dir.path().join("ik.mot");
        write_storage(&motion, &ik.motion_table(&model), &WriteOptions::default()).unwrap();

        // Approach 1: static half-weights on the hands, merged with the plates.
        let h1 = hand_loads(
            &model,
            &markers,
            &cycle,
            spec.mass,
            &hands,
            &model_path,
            &trc,
        )
        .unwrap();
        let l1 = dir.path().join("a1.xml");
        write_merged(&h1, Some(&grf), &l1, &dir.path().join("a1.mot")).unwrap();
        let a1 = vertical_rms(&model, &motion, &l1, range);

        // Approach 2: half the box mass in each hand, plates only.
        let m2 = add_box_mass(&model, spec.mass, &hands, &model_path).unwrap();
        let a2 = vertical_rms(&m2, &motion, &grf, range);

        // Approach 3 (= 4 for ID, which ignores constraints): the welded
        // half boxes, posed from the IK solution at load on.
        let nq = model.coordinates.len();
        let i1 = ik.times.iter().position(|&t| t >= cycle.load_on).unwrap();
        let row = markers.nearest_row(cycle.load_on).unwrap();
        let columns = spec.marker_columns(&markers.marker_names).unwrap();
        let w = weld_box(
            &model,
            &ik.q[i1 * nq..(i1 + 1) * nq],
            &spec,
            markers.frame(row),
            &columns,
            &hands,
            true,
            &model_path,
        )
        .unwrap();
        let a3 = vertical_rms(&w.model, &motion, &grf, range);

        // Approach 5: the tracked box's handle forces, reversed on the hands;
        // with noise the box coordinates are GCV-smoothed (interpolating
        // them gives box moments no grip can balance).
        let a5_options = Options {
            smoothing: if noisy {
                FitMode::Gcv
            } else {
                FitMode::ErrorVariance(0.0)
            },
            ..Options::default()
        };
        let mut a5_options = a5_options;
        if name == "stoop_fast" || noisy {
            // The box nearly falls freely at the top of the stoop lift: no
            // CoP within +-5 cm vertically balances it (tests/approach5.rs);
            // with noise the squat's lowering has such instants too.
            a5_options.bounds.delta.y = 0.10;
        }
        let a5 = match run_approach5(&spec, model.gravity, &markers, range, &a5_options, &trc) {
            Ok(r5) => {
                let h5 = r5.hand_loads([&hands.bodies[0], &hands.bodies[1]]);
                let l5 = dir.path().join("a5.xml");
                write_merged(&h5, Some(&grf), &l5, &dir.path().join("a5.mot")).unwrap();
                Some(vertical_rms(&model, &motion, &l5, range))
            }
            // With noise the smoothed box accelerations can ask for a
            // pitch moment no CoP within the grip bounds gives; reported.
            Err(e) if noisy => {
                eprintln!("{name} (noisy): approach 5 not run: {e}");
                None
            }
            Err(e) => panic!("{name}: approach 5: {e}"),
        };
        eprintln!(
            "{name} (noisy {noisy}): vertical residual RMS over handling [{:.3}, {:.3}] s: approach 1 {a1:.2} N, 2 {a2:.2} N, 3/4 {a3:.2} N, 5 {a5:.2?} N",
            range[0], range[1]
        );
        // Approach 1 leaves out exactly the box's m a_y (the plates carry
        // it): its residual must be that, as the generator knows it.
        let (_, trial) = support::generate(name);
        let (mut ss, mut count) = (0.0, 0);
        for (t, a) in trial.time.iter().zip(&trial.box_acceleration) {
            if *t >= range[0] && *t <= range[1] {
                ss += (spec.mass * a.y).powi(2);
                count += 1;
            }
        }
        let may = (ss / count as f64).sqrt();
        eprintln!("{name}: RMS of the box's m a_y {may:.2} N");
        assert!((a1 - may).abs() < 0.05 * may, "{name}: {a1} N vs {may} N");
        for (k, a) in [(2, Some(a2)), (3, Some(a3)), (5, a5)] {
            let Some(a) = a else { continue };
            assert!(a < a1, "{name}: approach {k} {a} N >= approach 1 {a1} N");
        }
    }
}
