//! AnalyzeTool setups through `msk-model` (issue 18, defect 7): the
//! analyses a setup names run with their own properties, into
//! `<tool>_<analysis>_<suffix>.sto` in a results directory created when
//! missing; `step_interval` counts rows of the (filtered, padded) states
//! storage as `AnalyzeTool::run` does; the tool's time range (0 to 1 s
//! when the setup has none) bounds every analysis.
//!
//! The expected rows follow OpenSim's rule: from the row at or before
//! `initial_time` to the row at or before `final_time`, the first, the last
//! and every row whose index in the states storage is a multiple of the
//! step interval, the storage holding `n / 2` padding rows before the data
//! when the coordinates are low-passed. The same setups run through
//! OpenSim 4.6 gave the same times (199- and 201-row motions at 64 Hz,
//! filtered and not, step 10).

mod analyses_support;

use std::ffi::OsStr;

use analyses_support::{files_in, model_path, read, run_ok, times_64hz, write_motion, write_setup};

/// Indices of the data rows an analysis records.
fn expected_rows(n: usize, filtered: bool, first: usize, last: usize, step: usize) -> Vec<usize> {
    let pad = if filtered { n / 2 } else { 0 };
    (first..=last)
        .filter(|&i| i == first || i == last || (pad + i) % step == 0)
        .collect()
}

fn smooth(t: f64) -> [f64; 3] {
    let s = (std::f64::consts::PI * t).sin();
    [0.31 + 0.01 * s, 0.30 + 0.05 * t, 0.5 * s]
}

fn assert_times(table: &msk_formats::Table, rows: &[usize], what: &str) {
    let want: Vec<f64> = rows.iter().map(|&i| i as f64 / 64.0).collect();
    assert_eq!(table.nrows(), want.len(), "{what}: rows {:?}", table.time);
    for (a, b) in table.time.iter().zip(&want) {
        assert!((a - b).abs() < 1e-9, "{what}: time {a}, expected {b}");
    }
}

const TOOL: &str = r#"<model_file>MODEL</model_file>
    <coordinates_file>motion.mot</coordinates_file>
    <results_directory>Results/nested</results_directory>
    <output_precision>10</output_precision>
    <initial_time>0.5</initial_time>
    <final_time>2.5</final_time>
    <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>"#;

const ANALYSES: &str = r#"<MuscleAnalysis name="MA">
          <on>true</on><start_time>1.0</start_time><end_time>1.2</end_time>
          <step_interval>10</step_interval>
          <muscle_list>all</muscle_list>
          <moment_arm_coordinate_list>x_a x_b</moment_arm_coordinate_list>
          <compute_moments>true</compute_moments>
        </MuscleAnalysis>
        <PointKinematics name="Tip">
          <step_interval>1</step_interval>
          <body_name>rod</body_name><relative_to_body_name>none</relative_to_body_name>
          <point_name>tip</point_name><point>0 -1 0</point>
        </PointKinematics>
        <BodyKinematics name="BK">
          <step_interval>5</step_interval><in_degrees>false</in_degrees>
          <bodies>rod center_of_mass</bodies>
          <express_results_in_body_local_frame>true</express_results_in_body_local_frame>
        </BodyKinematics>
        <StaticOptimization name="SO"><on>true</on></StaticOptimization>
        <PointKinematics name="Off"><on>false</on><body_name>rod</body_name><point_name>off</point_name></PointKinematics>"#;

fn fixture_setup(dir: &std::path::Path) -> std::path::PathBuf {
    write_motion(dir, "motion.mot", &times_64hz(201), smooth);
    let tool = TOOL.replace("MODEL", &model_path().display().to_string());
    write_setup(dir, "run", &tool, ANALYSES)
}

#[test]
fn analyze_runs_every_named_analysis_with_its_own_properties() {
    let dir = tempfile::tempdir().expect("temp dir");
    let setup = fixture_setup(dir.path());
    let results = dir.path().join("Results/nested");
    assert!(!results.exists());
    let stderr = run_ok(&[
        OsStr::new("analyze"),
        OsStr::new("--setup"),
        setup.as_os_str(),
    ]);
    assert!(
        stderr.contains("SO"),
        "the StaticOptimization is reported as not run: {stderr}"
    );

    let mut want: Vec<String> = Vec::new();
    for q in msk_analyze::muscles::QUANTITIES {
        want.push(format!("run_MA_{q}.sto"));
    }
    for c in ["x_a", "x_b"] {
        want.push(format!("run_MA_MomentArm_{c}.sto"));
        want.push(format!("run_MA_Moment_{c}.sto"));
    }
    for s in ["pos", "vel", "acc"] {
        want.push(format!("run_Tip_tip_{s}.sto"));
    }
    for s in ["pos_global", "vel_bodyLocal", "acc_bodyLocal"] {
        want.push(format!("run_BK_{s}.sto"));
    }
    want.sort();
    assert_eq!(files_in(&results), want);

    // 0.5 s and 2.5 s are rows 32 and 160; the storage has 100 padding rows.
    let ma = read(&results.join("run_MA_TendonForce.sto"));
    assert_eq!(ma.labels, ["thelen", "degroote"]);
    assert_times(
        &ma,
        &expected_rows(201, true, 32, 160, 10),
        "MuscleAnalysis",
    );
    let tip = read(&results.join("run_Tip_tip_pos.sto"));
    assert_eq!(tip.labels, ["tip_X", "tip_Y", "tip_Z"]);
    assert_times(
        &tip,
        &expected_rows(201, true, 32, 160, 1),
        "PointKinematics",
    );
    let bk = read(&results.join("run_BK_acc_bodyLocal.sto"));
    let bk_labels: Vec<&str> = bk.labels.iter().map(String::as_str).collect();
    assert_eq!(
        bk_labels,
        [
            "rod_X",
            "rod_Y",
            "rod_Z",
            "rod_Ox",
            "rod_Oy",
            "rod_Oz",
            "center_of_mass_X",
            "center_of_mass_Y",
            "center_of_mass_Z"
        ]
    );
    assert!(!bk.in_degrees, "in_degrees false: radians");
    assert_times(&bk, &expected_rows(201, true, 32, 160, 5), "BodyKinematics");
    // The rod's Oz is theta, in radians.
    let pos = read(&results.join("run_BK_pos_global.sto"));
    let oz = analyses_support::column(&pos, "rod_Oz");
    for (t, v) in pos.time.iter().zip(oz) {
        assert!((v - smooth(*t)[2]).abs() < 2e-3, "t={t}: Oz {v}");
    }

    // output_precision 10.
    let text = std::fs::read_to_string(results.join("run_Tip_tip_pos.sto")).expect("text");
    let line = text
        .lines()
        .skip_while(|l| !l.starts_with("time"))
        .nth(1)
        .expect("a data row");
    let decimals = line
        .split_whitespace()
        .nth(1)
        .and_then(|v| v.split('.').nth(1));
    assert_eq!(decimals.map(str::len), Some(10), "{line}");
}

#[test]
fn each_subcommand_runs_only_its_class_from_a_setup() {
    let dir = tempfile::tempdir().expect("temp dir");
    let setup = fixture_setup(dir.path());
    for (sub, prefix) in [
        ("point-kinematics", "run_Tip_"),
        ("body-kinematics", "run_BK_"),
        ("muscle-analysis", "run_MA_"),
    ] {
        let out = dir.path().join(sub);
        run_ok(&[
            OsStr::new(sub),
            OsStr::new("--setup"),
            setup.as_os_str(),
            OsStr::new("--out-dir"),
            out.as_os_str(),
        ]);
        let files = files_in(&out);
        assert!(!files.is_empty());
        assert!(
            files.iter().all(|f| f.starts_with(prefix)),
            "{sub}: {files:?}"
        );
    }
}

#[test]
fn step_interval_counts_storage_rows_as_opensim() {
    let dir = tempfile::tempdir().expect("temp dir");
    for (n, lowpass) in [(201, -1.0), (201, 6.0), (199, -1.0), (199, 6.0)] {
        let motion = format!("motion{n}.mot");
        write_motion(dir.path(), &motion, &times_64hz(n), smooth);
        let tool = format!(
            "<model_file>{}</model_file><coordinates_file>{motion}</coordinates_file>
             <results_directory>out_{n}_{lowpass}</results_directory>
             <initial_time>0</initial_time><final_time>4</final_time>
             <lowpass_cutoff_frequency_for_coordinates>{lowpass}</lowpass_cutoff_frequency_for_coordinates>",
            model_path().display()
        );
        let analyses = "<MuscleAnalysis name=\"MuscleAnalysis\"><step_interval>10</step_interval>\
                        <moment_arm_coordinate_list>x_b</moment_arm_coordinate_list></MuscleAnalysis>";
        let setup = write_setup(dir.path(), &format!("s{n}"), &tool, analyses);
        run_ok(&[
            OsStr::new("analyze"),
            OsStr::new("--setup"),
            setup.as_os_str(),
        ]);
        let table = read(
            &dir.path()
                .join(format!("out_{n}_{lowpass}/s{n}_MuscleAnalysis_Length.sto")),
        );
        let rows = expected_rows(n, lowpass > 0.0, 0, n - 1, 10);
        assert_times(&table, &rows, &format!("{n} rows, lowpass {lowpass}"));
        if n == 201 {
            // The issue's case: 21 rows where the motion has 201.
            assert_eq!(table.nrows(), 21);
        }
    }
}

#[test]
fn setup_without_times_analyses_zero_to_one_second() {
    let dir = tempfile::tempdir().expect("temp dir");
    write_motion(dir.path(), "motion.mot", &times_64hz(201), smooth);
    let tool = format!(
        "<model_file>{}</model_file><coordinates_file>motion.mot</coordinates_file>
         <results_directory>out</results_directory>",
        model_path().display()
    );
    let analyses = "<PointKinematics name=\"PK\"><body_name>rod</body_name><point_name>p</point_name></PointKinematics>";
    let setup = write_setup(dir.path(), "t", &tool, analyses);
    run_ok(&[
        OsStr::new("analyze"),
        OsStr::new("--setup"),
        setup.as_os_str(),
    ]);
    let table = read(&dir.path().join("out/t_PK_p_pos.sto"));
    assert_times(
        &table,
        &expected_rows(201, false, 0, 64, 1),
        "default 0 to 1 s",
    );
}

#[test]
fn compute_moments_false_and_unknown_names_as_opensim() {
    let dir = tempfile::tempdir().expect("temp dir");
    write_motion(dir.path(), "motion.mot", &times_64hz(65), smooth);
    let tool = format!(
        "<model_file>{}</model_file><coordinates_file>motion.mot</coordinates_file>
         <results_directory>out</results_directory>",
        model_path().display()
    );
    let analyses = "<MuscleAnalysis><muscle_list>degroote no_such_muscle</muscle_list>\
                    <moment_arm_coordinate_list>x_b</moment_arm_coordinate_list>\
                    <compute_moments>false</compute_moments></MuscleAnalysis>";
    let setup = write_setup(dir.path(), "m", &tool, analyses);
    let stderr = run_ok(&[
        OsStr::new("analyze"),
        OsStr::new("--setup"),
        setup.as_os_str(),
    ]);
    assert!(stderr.contains("no_such_muscle"), "{stderr}");
    let files = files_in(&dir.path().join("out"));
    assert_eq!(files.len(), 18, "no moment-arm or moment files: {files:?}");
    assert!(files.iter().all(|f| !f.contains("Moment")));
    let table = read(&dir.path().join("out/m_MuscleAnalysis_FiberLength.sto"));
    assert_eq!(table.labels, ["degroote"]);
}

#[test]
fn markers_reads_model_motion_window_and_filter_from_a_setup() {
    let dir = tempfile::tempdir().expect("temp dir");
    let setup = fixture_setup(dir.path());
    let out = dir.path().join("markers.sto");
    run_ok(&[
        OsStr::new("markers"),
        OsStr::new("--setup"),
        setup.as_os_str(),
        OsStr::new("--out"),
        out.as_os_str(),
    ]);
    let table = read(&out);
    assert_eq!(table.labels, ["tip_tx", "tip_ty", "tip_tz"]);
    assert_times(
        &table,
        &expected_rows(201, false, 32, 160, 1),
        "0.5 to 2.5 s",
    );
    // The tip of the rod on the pin at (0, 2, 0): (sin theta, 2 - cos theta).
    let (x, y) = (
        analyses_support::column(&table, "tip_tx"),
        analyses_support::column(&table, "tip_ty"),
    );
    for (f, &t) in table.time.iter().enumerate() {
        let th = smooth(t)[2];
        assert!(
            (x[f] - th.sin()).abs() < 2e-3 && (y[f] - (2.0 - th.cos())).abs() < 2e-3,
            "t={t}"
        );
    }
}
