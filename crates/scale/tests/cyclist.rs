//! Acceptance 4: the cyclist model scales with its own setup
//! (`spine-models/fatls_cyclist/s01_setupScale.xml`, with its marker,
//! measurement and task sets included by `file=`) and the result loads;
//! its static pose is OpenSim's.

use msk_mechanics::kinematics::{self, Data};
use msk_scale::assembler::AssemblyRun;
use msk_scale::tool::{run_setup_file, ToolOptions};
use msk_test_support::reference::reference_file;
use nalgebra::{Point3, Vector3};

#[test]
fn cyclist_scales_with_its_setup_and_loads() {
    let name = "cyclist_scales_with_its_setup_and_loads";
    let Some(setup) = reference_file(name, "spine-models/fatls_cyclist/s01_setupScale.xml") else {
        return;
    };
    let dir = setup.parent().unwrap().to_path_buf();
    let tmp = tempfile::tempdir().unwrap();
    let options = ToolOptions {
        out_dir: Some(tmp.path().to_path_buf()),
        ..Default::default()
    };
    let run = run_setup_file(&setup, &options).unwrap();
    let written = run.write().unwrap();
    for p in &written {
        assert!(p.starts_with(tmp.path()), "{}", p.display());
    }
    assert_eq!(run.measurements.len(), 22, "measurements used");

    let loaded = msk_model::osim::read(&tmp.path().join("s01modelScaled.osim")).unwrap();
    let model = loaded.model;
    let generic = msk_model::osim::read(&dir.join("cyclistFullBodyMuscle.osim"))
        .unwrap()
        .model;
    // Subject mass 74 kg with the distribution preserved.
    let ratio = 74.0 / generic.total_mass();
    assert_eq!(model.total_mass(), 74.0);
    let mut worst = 0.0f64;
    for (a, b) in model.bodies.iter().zip(&generic.bodies).skip(1) {
        assert_eq!(a.name, b.name);
        if b.mass > 0.0 {
            worst = worst.max((a.mass / b.mass / ratio - 1.0).abs());
        }
    }
    eprintln!(
        "cyclist: total {} kg, mass-ratio spread {worst:.2e}",
        model.total_mass()
    );
    assert!(worst <= 1e-12);
    assert_eq!(model.forces.len(), generic.forces.len());

    // Every measurement's factor landed on its bodies (pelvis: x, y, z apart).
    let pelvis = run.scale_set.get("pelvis").unwrap();
    let factor = |n: &str| {
        run.measurements
            .iter()
            .find(|m| m.name == n)
            .unwrap()
            .factor
    };
    assert_eq!(
        pelvis,
        Vector3::new(factor("pelvis_x"), factor("pelvis_y"), factor("pelvis_z"))
    );

    // Marker placement: at the static pose, each moved marker sits on its
    // averaged observation.
    let placement = run.placement.as_ref().unwrap();
    let trial = msk_formats::read_trc(&dir.join("s01_static.trc"))
        .unwrap()
        .to_meters();
    let mut data = Data::new(&model);
    kinematics::update_positions(&model, &mut data, &placement.q);
    let rows: Vec<usize> = (0..trial.nframes())
        .filter(|&i| trial.time[i] >= 0.01 - 1e-12 || i + 1 == trial.nframes())
        .collect();
    let (start, end) = msk_scale::measure::find_frame_range(
        &trial.time,
        [placement.time, trial.time[trial.nframes() - 1].min(2.0)],
        "trc",
    )
    .unwrap();
    assert!(!rows.is_empty());
    let mut worst = 0.0f64;
    let mut checked = 0;
    for m in model.markers.iter().filter(|m| !m.fixed) {
        let k = trial.marker_index(&m.name).unwrap();
        let (mut s, mut n) = (Vector3::zeros(), 0);
        for r in start..=end {
            let p = Vector3::from(trial.frame(r)[k]);
            if p.iter().all(|v| v.is_finite()) {
                s += p;
                n += 1;
            }
        }
        if n == 0 {
            continue;
        }
        let g = data.body_pose[m.body] * Point3::from(m.location);
        worst = worst.max((g.coords - s / n as f64).norm());
        checked += 1;
    }
    eprintln!(
        "cyclist static pose: RMS {:.2} mm; {checked} moved markers on their observations to {worst:.2e} m",
        placement.errors[1] * 1e3
    );
    assert!(checked > 0 && worst < 1e-12);
    // The couplers and locked coordinates make the assembly a constrained
    // one, which the interior-point replay solves.
    assert!(
        matches!(placement.assembler, Some(AssemblyRun::InteriorPoint(_))),
        "{:?}",
        placement.warnings
    );
}

/// OpenSim 4.6's static pose on this setup, from its ScaleTool run
/// (`opensim.ScaleTool(setup).run()` with the outputs redirected to a
/// temporary folder; the values at full precision from the same solve
/// replayed through `InverseKinematicsSolver::assemble`, which matches
/// the ScaleTool's `.mot` to its 8 printed decimals): the coordinates the
/// markers determine worst (forearm rotation, shoulder rotation, elbow,
/// patellae) and some well determined ones.
const OPENSIM_POSE: [(&str, f64); 14] = [
    ("pro_sup_r", 0.572091917819172),
    ("pro_sup_l", 0.5645885048025422),
    ("shoulder_rot_r", -0.21047915757447483),
    ("shoulder_rot_l", 0.12593488856932958),
    ("elbow_flex_r", 0.5298535947665733),
    ("elbow_flex_l", 0.48036136700462195),
    ("elv_angle_r", -0.22794677117517465),
    ("knee_angle_r_beta", 0.03994476968458535),
    ("knee_angle_l_beta", 0.10522278745623741),
    ("T1_r1R_X", 0.18551939035705747),
    ("hip_flexion_l", -0.10848749386798083),
    ("SternumRotY", 0.010350074390671047),
    ("pelvis_ty", 1.0160940969784384),
    ("L5_S1_AR", -0.03149864398371713),
];

/// OpenSim 4.6's placed markers (its `output_model_file`), the ones on
/// the bodies the static pose moved most.
const OPENSIM_MARKERS: [(&str, [f64; 3]); 4] = [
    (
        "rfa",
        [
            -0.009615734256973818,
            -0.11224615535543658,
            0.05469109524463178,
        ],
    ),
    (
        "lfa",
        [
            -0.007571103070214247,
            -0.1102535279670156,
            -0.05247542951043083,
        ],
    ),
    (
        "lmfc",
        [
            -0.048868532487263694,
            -0.45443422764492564,
            0.03559390568748988,
        ],
    ),
    (
        "rua",
        [
            -0.010501216110243516,
            -0.13970434733988157,
            0.045760836404311556,
        ],
    ),
];

/// The static pose is where OpenSim's assembler stops: the IPOPT in
/// SimTKmath stops after 44 iterations at goal 1.6919924774624152e-4
/// (its `ipopt.out` for this setup), with the forearm pronation near 33
/// degrees rather than at the range limit of 90 degrees the exact
/// optimum has (the markers hardly determine it).
///
/// Tolerances: the replay agreed to 2.6e-11 rad and 2.1e-12 m; the stop
/// amplifies relative input changes about 7000 times (a 1e-14 relative
/// change of the averaged markers moved OpenSim's pose by 7e-11 rad), so
/// rounding differences between builds stay far below 1e-8 rad and 1e-8
/// m, the bounds used here (1e-4 m is what the brief asks for).
#[test]
fn cyclist_static_pose_matches_opensims_assembler() {
    let name = "cyclist_static_pose_matches_opensims_assembler";
    let Some(setup) = reference_file(name, "spine-models/fatls_cyclist/s01_setupScale.xml") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let options = ToolOptions {
        out_dir: Some(tmp.path().to_path_buf()),
        ..Default::default()
    };
    let run = run_setup_file(&setup, &options).unwrap();
    let placement = run.placement.as_ref().unwrap();
    let Some(AssemblyRun::InteriorPoint(ipopt)) = &placement.assembler else {
        panic!("{:?}", placement.warnings);
    };
    for line in &ipopt.log {
        eprintln!("{line}");
    }
    assert_eq!((ipopt.free, ipopt.constraints), (171, 56));
    assert_eq!(ipopt.iterations, 44);
    let last = ipopt.log.last().unwrap();
    assert!(
        (last.objective / 1.6919924774624152e-4 - 1.0).abs() < 1e-9,
        "goal {:e}",
        last.objective
    );
    let model = &run.model;
    let mut worst = 0.0f64;
    for (coordinate, value) in OPENSIM_POSE {
        let k = model.coordinate_index(coordinate).unwrap();
        let d = (placement.q[k] - value).abs();
        eprintln!(
            "{coordinate}: {:.12} vs OpenSim {value:.12} ({d:.1e})",
            placement.q[k]
        );
        worst = worst.max(d);
    }
    assert!(worst < 1e-8, "static pose {worst:e} from OpenSim's");
    let mut worst = 0.0f64;
    for (marker, location) in OPENSIM_MARKERS {
        let m = &model.markers[model.marker_index(marker).unwrap()];
        worst = worst.max((m.location - Vector3::from(location)).amax());
    }
    eprintln!("placed markers: {worst:.1e} m from OpenSim's");
    assert!(worst < 1e-8, "placed markers {worst:e} m from OpenSim's");
}
