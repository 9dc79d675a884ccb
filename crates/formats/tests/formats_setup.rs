//! Tool setup XML on every reference setup file: includes, paths, defaults.

use std::path::Path;

use msk_formats::setup::{AnalysisKind, CoordinateValueType, IkTaskKind, SetupFile};
use msk_test_support::reference::{reference_dir, reference_file};

fn setup_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().flatten().collect();
    entries.sort_by_key(|e| e.path());
    for e in entries {
        let p = e.path();
        if p.is_dir() {
            setup_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "xml") {
            let text = std::fs::read_to_string(&p).unwrap_or_default();
            if [
                "<InverseKinematicsTool",
                "<InverseKinemtaticsTool",
                "<InverseDynamicsTool",
                "<AnalyzeTool",
                "<ScaleTool",
            ]
            .iter()
            .any(|t| text.contains(t))
            {
                out.push(p);
            }
        }
    }
}

#[test]
fn every_reference_setup_file_parses() {
    let Some(dir) = reference_dir("every_reference_setup_file_parses") else {
        return;
    };
    let mut files = Vec::new();
    setup_files(&dir, &mut files);
    assert!(files.len() >= 24, "{}", files.len());
    for f in &files {
        let s = SetupFile::read(f).unwrap_or_else(|e| panic!("{e}"));
        match s.tool_class() {
            "InverseKinematicsTool" => {
                let ik = s.inverse_kinematics().unwrap_or_else(|e| panic!("{e}"));
                assert!(
                    ik.model_file.is_some() || ik.marker_file.is_some(),
                    "{}",
                    f.display()
                );
            }
            "InverseDynamicsTool" => {
                s.inverse_dynamics().unwrap_or_else(|e| panic!("{e}"));
            }
            "AnalyzeTool" => {
                let a = s.analyze().unwrap_or_else(|e| panic!("{e}"));
                assert!(!a.analyses.is_empty(), "{}", f.display());
            }
            "ScaleTool" => {
                s.scale().unwrap_or_else(|e| panic!("{e}"));
            }
            other => panic!("{}: unexpected tool {other}", f.display()),
        }
        // A setup read as the wrong tool is an error naming the element.
        if s.tool_class() != "ScaleTool" {
            let e = s.scale().unwrap_err().to_string();
            assert!(e.contains("expected a <ScaleTool>"), "{e}");
        }
    }
}

#[test]
fn misspelt_ik_setup_with_included_task_set() {
    let Some(p) = reference_file(
        "misspelt_ik_setup_with_included_task_set",
        "opensim-core/inversekinematics/subject01_Setup_InverseKinematics.xml",
    ) else {
        return;
    };
    let s = SetupFile::read(&p).unwrap();
    assert_eq!(s.tool_class(), "InverseKinematicsTool");
    assert_eq!(s.version, Some(20302));
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("InverseKinemtaticsTool")),
        "{:?}",
        s.warnings
    );
    let ik = s.inverse_kinematics().unwrap();
    let dir = p.parent().unwrap();
    assert_eq!(ik.model_file, Some(dir.join("subject01_simbody.osim")));
    assert_eq!(
        ik.marker_file,
        Some(dir.join("subject01_synthetic_marker_data.trc"))
    );
    assert_eq!(ik.coordinate_file, None);
    assert_eq!(ik.time_range, Some([0.4, 1.6]));
    assert_eq!(ik.constraint_weight, 10.0);
    assert_eq!(ik.accuracy, 1e-5);
    assert!(!ik.report_errors && ik.report_marker_locations);
    // The IKTaskSet comes from gait2354_IK_Tasks_uniform.xml.
    let sternum = ik.tasks.iter().find(|t| t.name == "Sternum").unwrap();
    assert_eq!(
        (sternum.kind, sternum.apply, sternum.weight),
        (IkTaskKind::Marker, true, 1.0)
    );
    // 31 marker tasks, one per marker of the trial.
    assert_eq!(ik.tasks.len(), 31);
    assert!(ik.tasks.iter().all(|t| t.kind == IkTaskKind::Marker));
}

#[test]
fn scale_setup_with_includes_and_bracketed_ranges() {
    let Some(p) = reference_file(
        "scale_setup_with_includes_and_bracketed_ranges",
        "spine-models/fatls_cyclist/s01_setupScale.xml",
    ) else {
        return;
    };
    let s = SetupFile::read(&p).unwrap().scale().unwrap();
    let dir = p.parent().unwrap();
    assert_eq!((s.mass, s.height, s.age), (74.0, 1.75, 22.0));
    assert_eq!(
        s.generic_model_maker.model_file,
        Some(dir.join("./cyclistFullBodyMuscle.osim"))
    );
    assert_eq!(s.model_scaler.time_range, Some([0.005, 2.0]));
    assert_eq!(s.marker_placer.time_range, Some([0.01, 2.0]));
    assert!(!s.model_scaler.measurements.is_empty());
    assert_eq!(s.model_scaler.measurements[0].name, "torso_x");
    assert!(!s.model_scaler.measurements[0].marker_pairs.is_empty());
    assert!(!s.marker_placer.tasks.is_empty());
    assert_eq!(s.marker_placer.max_marker_movement, -1.0);

    let p = reference_file(
        "scale",
        "opensim-core/scale_gait2354/subject01_Setup_Scale.xml",
    )
    .unwrap();
    let s = SetupFile::read(&p).unwrap().scale().unwrap();
    assert_eq!(s.mass, 72.6);
    assert_eq!(
        s.model_scaler.scaling_order,
        ["measurements", "manualScale"]
    );
    let thigh = s
        .model_scaler
        .measurements
        .iter()
        .find(|m| m.name == "thigh");
    assert!(thigh.is_some_and(|m| !m.body_scales.is_empty()));
}

#[test]
fn analyze_setups() {
    let t = "analyze_setups";
    let Some(p) = reference_file(
        t,
        "opensim-core/staticopt_gait10dof_spring/staticoptimization_spring_Setup.xml",
    ) else {
        return;
    };
    let dir = p.parent().unwrap();
    let a = SetupFile::read(&p).unwrap().analyze().unwrap();
    assert_eq!(a.name, "walk_subject01_ankle_spring");
    assert_eq!(
        a.force_set_files,
        [dir.join("gait10dof_Actuators_weak.xml")]
    );
    assert!(!a.replace_force_set);
    assert_eq!(a.results_directory, dir.join("ResultsSO_spring"));
    assert_eq!(a.output_precision, 8);
    assert_eq!((a.initial_time, a.final_time), (Some(0.5), Some(1.3)));
    assert_eq!(a.states_file, None);
    assert_eq!(
        a.coordinates_file,
        Some(dir.join("walk_subject01_Kinematics_q.sto"))
    );
    assert_eq!(a.external_loads_file, Some(dir.join("externalForces.xml")));
    assert_eq!(a.lowpass_cutoff_frequency_for_coordinates, -1.0);
    let so = &a.analyses[0];
    assert_eq!(
        (so.class.as_str(), so.step_interval, so.on),
        ("StaticOptimization", 10, true)
    );
    match so.kind {
        AnalysisKind::StaticOptimization {
            activation_exponent,
            optimizer_max_iterations,
            ..
        } => {
            assert_eq!((activation_exponent, optimizer_max_iterations), (2.0, 100));
        }
        ref k => panic!("{k:?}"),
    }

    // Windows separators in a JointReaction forces_file; per-joint lists.
    let p = reference_file(t, "opensim-models/gait2392_so_jra/setup_JointReaction.xml").unwrap();
    let a = SetupFile::read(&p).unwrap().analyze().unwrap();
    let jr = a
        .analyses
        .iter()
        .find(|x| x.class == "JointReaction")
        .unwrap();
    match &jr.kind {
        AnalysisKind::JointReaction {
            forces_file,
            joint_names,
            apply_on_bodies,
            express_in_frame,
        } => {
            let expected = p
                .parent()
                .unwrap()
                .join("ResultsStaticOptimization/subject01_StaticOptimization_force.sto");
            assert_eq!(forces_file.as_deref(), Some(expected.as_path()));
            assert_eq!(joint_names, &["ground_pelvis", "hip_r", "hip_r"]);
            assert_eq!(apply_on_bodies, &["child", "child", "parent"]);
            assert_eq!(express_in_frame, &["ground", "child", "child"]);
        }
        k => panic!("{k:?}"),
    }

    // MuscleAnalysis without a name takes its class name; unknown analyses are kept.
    let p = reference_file(t, "opensim-core/muscleanalysis_bothlegs/PlotterTool.xml").unwrap();
    let a = SetupFile::read(&p).unwrap().analyze().unwrap();
    assert_eq!(a.analyses[0].name, "MuscleAnalysis");
    match &a.analyses[0].kind {
        AnalysisKind::MuscleAnalysis {
            muscle_list,
            moment_arm_coordinate_list,
            compute_moments,
        } => {
            assert_eq!(muscle_list, &["RF", "VASINT"]);
            assert_eq!(moment_arm_coordinate_list, &["r_knee_angle"]);
            assert!(!compute_moments);
        }
        k => panic!("{k:?}"),
    }
    assert!(a
        .analyses
        .iter()
        .any(|x| x.class == "Actuation" && x.kind == AnalysisKind::Other));
}

#[test]
fn id_setup() {
    let Some(p) = reference_file(
        "id_setup",
        "opensim-models/gait2354/subject01_Setup_InverseDynamics.xml",
    ) else {
        return;
    };
    let s = SetupFile::read(&p).unwrap();
    let id = s.inverse_dynamics().unwrap();
    let dir = p.parent().unwrap();
    assert_eq!(
        id.coordinates_file,
        Some(dir.join("subject01_walk1_ik.mot"))
    );
    assert_eq!(
        id.external_loads_file,
        Some(dir.join("subject01_walk1_grf.xml"))
    );
    assert!(id.lowpass_cutoff_frequency_for_coordinates > 0.0);
    assert!(id.time_range.is_some());
    assert_eq!(id.results_directory, dir.join("ResultsInverseDynamics"));
    assert_eq!(id.forces_to_exclude, ["Muscles"]);
    assert_eq!(id.output_gen_force_file, "inverse_dynamics.sto");
}

#[test]
fn includes_resolve_relative_to_the_including_file_and_detect_cycles() {
    let tmp = tempfile::tempdir().unwrap();
    let sub = tmp.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    std::fs::write(
        tmp.path().join("setup.xml"),
        r#"<OpenSimDocument Version="40000"><InverseKinematicsTool name="x">
        <IKTaskSet file="sub\tasks.xml"/><marker_file>Unassigned</marker_file>
        <model_file>..\m.osim</model_file></InverseKinematicsTool></OpenSimDocument>"#,
    )
    .unwrap();
    std::fs::write(
        sub.join("tasks.xml"),
        r#"<OpenSimDocument><IKTaskSet><objects><IKCoordinateTask name="q">
        <weight>5</weight><value_type>manual_value</value_type><value>0.3</value>
        </IKCoordinateTask></objects></IKTaskSet></OpenSimDocument>"#,
    )
    .unwrap();
    let ik = SetupFile::read(&tmp.path().join("setup.xml"))
        .unwrap()
        .inverse_kinematics()
        .unwrap();
    assert_eq!(ik.marker_file, None);
    assert_eq!(ik.model_file, Some(tmp.path().join("../m.osim")));
    assert_eq!(ik.tasks.len(), 1);
    assert_eq!(ik.tasks[0].value_type, CoordinateValueType::ManualValue);
    assert_eq!((ik.tasks[0].weight, ik.tasks[0].value), (5.0, 0.3));

    std::fs::write(sub.join("loop.xml"), r#"<IKTaskSet file="loop.xml"/>"#).unwrap();
    std::fs::write(
        tmp.path().join("cycle.xml"),
        r#"<InverseKinematicsTool><IKTaskSet file="sub/loop.xml"/></InverseKinematicsTool>"#,
    )
    .unwrap();
    let e = SetupFile::read(&tmp.path().join("cycle.xml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("nested deeper"), "{e}");
    std::fs::write(
        tmp.path().join("missing.xml"),
        "<InverseKinematicsTool>\n<IKTaskSet file=\"nope.xml\"/></InverseKinematicsTool>",
    )
    .unwrap();
    let e = SetupFile::read(&tmp.path().join("missing.xml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.xml:2") && e.contains("nope.xml"), "{e}");
}
