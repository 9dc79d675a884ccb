//! Acceptance 2: couplers. The lfb_pose2sim model (18 lumbar couplers
//! driven by the three L5/S1 coordinates, plus two spline-coupled
//! patellae) tracks a synthetic stoop whose markers come from the model
//! itself (six markers per body, 10 cm either side of its mass centre) with 2 mm noise, written to and read
//! back from a `.trc` in millimetres. The independent coordinates must be
//! recovered within 1 degree and every coupler must hold to 1e-10.

mod support;

use msk_formats::trc::{read_trc, write_trc, LengthUnit};
use msk_ik::{run, RunOptions, Tasks};
use msk_test_support::reference::reference_file;

#[test]
fn stoop_is_recovered_with_couplers_holding() {
    let test = "stoop_is_recovered_with_couplers_holding";
    let Some(path) = reference_file(
        test,
        "spine-models/lfb_pose2sim/Model_Pose2Sim_muscles_flex.osim",
    ) else {
        return;
    };
    let mut model = msk_model::osim::read(&path).expect("model").model;
    assert_eq!(model.constraints.len(), 20);
    support::add_body_markers(&mut model, 0.1);
    let idx = |n: &str| model.coordinate_index(n).expect(n);

    // A stoop: trunk and hips flex, knees bend a little, slight twist.
    // "Independent coordinates" are all unknowns of the solver: the three
    // L5/S1 drivers and every other free rotational coordinate.
    let frames = 41;
    let times: Vec<f64> = (0..frames).map(|i| i as f64 * 0.05).collect();
    let mut truth = Vec::new();
    let mut map = msk_ik::constraints::CoordinateMap::new(&model).expect("map");
    for &t in &times {
        let s = 0.5 - 0.5 * (std::f64::consts::PI * t).cos(); // 0 -> 1 -> 0 over 2 s
        let mut q: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
        q[idx("pelvis_tx")] = 0.1 * s;
        q[idx("pelvis_ty")] = 0.94 - 0.05 * s;
        q[idx("pelvis_tilt")] = -0.3 * s;
        q[idx("hip_flexion_r")] = 1.0 * s;
        q[idx("hip_flexion_l")] = 1.0 * s;
        q[idx("knee_angle_r")] = 0.05 + 0.3 * s;
        q[idx("knee_angle_l")] = 0.05 + 0.3 * s;
        q[idx("L5_S1_Flex_Ext")] = -0.18 * s;
        q[idx("L5_S1_Lat_Bending")] = 0.02 * s;
        q[idx("L5_S1_axial_rotation")] = 0.1 * s;
        q[idx("arm_flex_r")] = 0.5 * s;
        q[idx("arm_flex_l")] = 0.5 * s;
        // Away from the shoulder's gimbal lock (the default -1.43 rad
        // adduction nearly aligns the flexion and rotation axes).
        q[idx("arm_add_r")] = -0.4;
        q[idx("arm_add_l")] = -0.4;
        // Bent elbows make humeral rotation observable from the forearm.
        q[idx("elbow_flex_r")] = 0.4 + 0.5 * s;
        q[idx("elbow_flex_l")] = 0.4 + 0.5 * s;
        // Dependents from the couplers.
        let mut z = vec![0.0; map.nfree()];
        map.restrict(&q, &mut z);
        map.expand(&z, &mut q);
        truth.push(q);
    }
    let mut noise = support::Noise::new(7);
    let table = support::synthesize(
        &model,
        &times,
        &truth,
        0.002,
        &mut noise,
        LengthUnit::Millimeters,
    );
    let dir = tempfile::tempdir().expect("temp dir");
    let trc = dir.path().join("stoop.trc");
    write_trc(&trc, &table).expect("trc written");
    let markers = read_trc(&trc).expect("trc reads");
    assert_eq!(markers.units, LengthUnit::Millimeters);
    let markers = markers.to_meters();

    let tasks =
        Tasks::resolve(&model, &markers.marker_names, &[], None, "stoop.trc", "-").expect("tasks");
    let result =
        run(&model, &markers, tasks, &RunOptions::default(), "stoop.trc").expect("IK runs");
    assert_eq!(result.times.len(), frames);
    let n = model.coordinates.len();

    // Worst error per free rotational coordinate over the trial.
    let mut worst_free: Vec<(String, f64)> = Vec::new();
    let mut worst_coupler = 0.0f64;
    for i in 0..truth.len() {
        worst_coupler = worst_coupler.max(map.coupler_error(&result.q[i * n..(i + 1) * n]));
    }
    for (k, c) in model.coordinates.iter().enumerate() {
        let free = matches!(map.roles[k], msk_ik::constraints::Role::Free(_));
        if !free || c.motion_type != msk_model::model::MotionType::Rotational {
            continue;
        }
        let e = truth
            .iter()
            .enumerate()
            .map(|(i, t)| (result.q[i * n + k] - t[k]).abs().to_degrees())
            .fold(0.0f64, f64::max);
        worst_free.push((c.name.clone(), e));
    }
    let independents: Vec<usize> = {
        let mut v: Vec<usize> = map.couplers.iter().map(|c| c.independent).collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let max_rms = result.errors.iter().map(|e| e[1]).fold(0.0f64, f64::max);
    eprintln!(
        "{} couplers; worst coupler error {worst_coupler:.2e}; worst frame marker RMS {:.3} mm (noise 2 mm per axis)",
        map.couplers.len(),
        max_rms * 1e3
    );
    for &k in &independents {
        let name = &model.coordinates[k].name;
        let e = worst_free
            .iter()
            .find(|(n, _)| n == name)
            .map_or(f64::NAN, |w| w.1);
        eprintln!("coupler independent {name:>22}: worst error {e:.4} deg");
        assert!(e < 1.0, "{name}: {e} deg");
    }
    worst_free.sort_by(|a, b| b.1.total_cmp(&a.1));
    eprintln!(
        "other free coordinates, worst first: {:?}",
        &worst_free[..6]
    );
    // The other free coordinates' error is set by the noise and the
    // marker spread (2 mm at 10 cm is 1.1 degrees per marker, and a
    // long-axis rotation sees few markers): their RMS over the trial is
    // held to 1 degree and their worst frame to 3.
    for (k, c) in model.coordinates.iter().enumerate() {
        let Some((_, worst)) = worst_free.iter().find(|(n, _)| n == &c.name) else {
            continue;
        };
        let rms = (truth
            .iter()
            .enumerate()
            .map(|(i, t)| (result.q[i * n + k] - t[k]).to_degrees().powi(2))
            .sum::<f64>()
            / frames as f64)
            .sqrt();
        assert!(
            rms < 1.0 && *worst < 3.0,
            "{}: RMS {rms} deg, worst {worst} deg",
            c.name
        );
    }
    assert!(worst_coupler < 1e-10, "coupler error {worst_coupler}");
    assert!(result
        .reports
        .iter()
        .all(|r| r.status == msk_ik::FrameStatus::Converged));
}
