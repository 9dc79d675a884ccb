//! RRATool's output files, named as OpenSim writes them in the results
//! directory (`RRATool::run`, `AbstractTool::printResults`):
//! `<name>_Kinematics_q.sto`, `_Kinematics_u.sto`, `_Kinematics_dudt.sto`
//! (the Kinematics analysis, in degrees), `_Actuation_force.sto` (the
//! Actuation analysis), `_controls.sto`, `_pErr.sto` (the tracking errors
//! at each control time, radians or metres), `_states.sto` (coordinate
//! values and speeds by state path, radians) and `_avgResiduals.txt`; the
//! adjusted model at `output_model_file`.
//!
//! Every file is rendered in memory first; they are then written one by
//! one atomically, and when a write fails the files already written by
//! this run are removed, so a failed run leaves nothing.

use std::path::{Path, PathBuf};

use msk_formats::storage::{write_storage_to, Precision, Table, WriteOptions};
use msk_model::model::{Model, MotionType};

use crate::residuals::{g6, Averages};
use crate::tool::RraRun;
use crate::RraError;

/// One rendered output.
#[derive(Debug, Clone)]
pub struct OutputFile {
    /// Where it goes.
    pub path: PathBuf,
    /// Its text.
    pub text: String,
}

fn table_text(table: &Table, precision: usize) -> Result<String, RraError> {
    let mut buf = Vec::new();
    let options = WriteOptions {
        precision: Precision::Fixed(precision),
    };
    write_storage_to(&mut buf, table, &options)
        .map_err(|e| RraError::Failure(format!("rendering {}: {e}", table.name)))?;
    String::from_utf8(buf).map_err(|e| RraError::Failure(format!("rendering {}: {e}", table.name)))
}

fn rows_table(
    name: &str,
    labels: Vec<String>,
    time: &[f64],
    rows: &[f64],
    scale: &[f64],
    in_degrees: bool,
) -> Result<Table, RraError> {
    let m = labels.len();
    let mut t = Table::new(name, labels);
    t.in_degrees = in_degrees;
    let mut row = vec![0.0; m];
    for (i, &time) in time.iter().enumerate() {
        for j in 0..m {
            row[j] = rows[i * m + j] * scale[j];
        }
        t.push_row(time, &row)
            .map_err(|e| RraError::Failure(format!("{name}: {e}")))?;
    }
    Ok(t)
}

/// The `_avgResiduals.txt` text.
pub fn average_residuals_text(avg: &Averages) -> String {
    let mut s = String::from("Average Residuals:\n\n");
    for (name, v) in ["FX", "FY", "FZ"].iter().zip(avg.force) {
        s.push_str(&format!("{name} average = {}\n", g6(v)));
    }
    for (name, v) in ["MX", "MY", "MZ"].iter().zip(avg.moment) {
        s.push_str(&format!("{name} average = {}\n", g6(v)));
    }
    s
}

/// Render every output of `run` (tool `name`, results in `dir`); the
/// adjusted model (`original` with the shifted mass centre) goes to
/// `model_path` when the run adjusted one.
pub fn render(
    run: &RraRun,
    model: &Model,
    original: &Model,
    name: &str,
    dir: &Path,
    precision: usize,
    model_path: Option<&Path>,
) -> Result<Vec<OutputFile>, RraError> {
    let tr = &run.tracking;
    let coords: Vec<String> = model.coordinates.iter().map(|c| c.name.clone()).collect();
    let to_deg: Vec<f64> = model
        .coordinates
        .iter()
        .map(|c| {
            if c.motion_type == MotionType::Rotational {
                180.0 / std::f64::consts::PI
            } else {
                1.0
            }
        })
        .collect();
    let actuators: Vec<String> = run.actuators.iter().map(|a| a.name.clone()).collect();
    let ones_a = vec![1.0; actuators.len()];
    let file = |suffix: &str| dir.join(format!("{name}_{suffix}"));
    let mut out = Vec::new();
    for (suffix, title, rows) in [
        ("Kinematics_q.sto", "Coordinates", &tr.q),
        ("Kinematics_u.sto", "Speeds", &tr.u),
        ("Kinematics_dudt.sto", "Accelerations", &tr.udot),
    ] {
        let mut t = rows_table(title, coords.clone(), &tr.time, rows, &to_deg, true)?;
        t.description = vec![
            String::new(),
            "Units are S.I. units (second, meters, Newtons, ...)".into(),
            "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).".into(),
            String::new(),
        ];
        out.push(OutputFile {
            path: file(suffix),
            text: table_text(&t, precision)?,
        });
    }
    let t = rows_table(
        "Actuation_force",
        actuators.clone(),
        &tr.time,
        &tr.forces,
        &ones_a,
        false,
    )?;
    out.push(OutputFile {
        path: file("Actuation_force.sto"),
        text: table_text(&t, precision)?,
    });
    let t = rows_table(
        "Controls",
        actuators,
        &tr.time,
        &tr.controls,
        &ones_a,
        false,
    )?;
    out.push(OutputFile {
        path: file("controls.sto"),
        text: table_text(&t, precision)?,
    });
    let task_names: Vec<String> = run.tasks.iter().map(|t| t.name.clone()).collect();
    let ones_t = vec![1.0; task_names.len()];
    let t = rows_table(
        "PositionErrors",
        task_names,
        &tr.error_time,
        &tr.errors,
        &ones_t,
        false,
    )?;
    out.push(OutputFile {
        path: file("pErr.sto"),
        text: table_text(&t, precision)?,
    });
    let n = model.coordinates.len();
    let mut labels = Vec::with_capacity(2 * n);
    for c in &model.coordinates {
        let joint = &model.joints[c.joint].name;
        labels.push(format!("/jointset/{joint}/{}/value", c.name));
        labels.push(format!("/jointset/{joint}/{}/speed", c.name));
    }
    let mut states = Vec::with_capacity(tr.time.len() * 2 * n);
    for i in 0..tr.time.len() {
        for k in 0..n {
            states.push(tr.q[i * n + k]);
            states.push(tr.u[i * n + k]);
        }
    }
    let t = rows_table(name, labels, &tr.time, &states, &vec![1.0; 2 * n], false)?;
    out.push(OutputFile {
        path: file("states.sto"),
        text: table_text(&t, precision)?,
    });
    out.push(OutputFile {
        path: file("avgResiduals.txt"),
        text: average_residuals_text(&run.final_residuals),
    });
    if let (Some(adj), Some(path)) = (&run.adjustment, model_path) {
        let mut adjusted = original.clone();
        let body = &model.bodies[adj.body].name;
        let b = adjusted.body_index(body).ok_or_else(|| {
            RraError::Input(format!("body {body:?} is not in model {:?}", original.name))
        })?;
        adjusted.bodies[b].mass_center = nalgebra::Vector3::from(adj.new_com);
        out.push(OutputFile {
            path: path.to_path_buf(),
            text: msk_model::osim::to_string(&adjusted),
        });
    }
    Ok(out)
}

/// Write rendered outputs; on a failure remove what this call wrote.
pub fn write_all(files: &[OutputFile]) -> Result<(), RraError> {
    for (i, f) in files.iter().enumerate() {
        if let Some(dir) = f.path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if let Err(e) = std::fs::create_dir_all(dir) {
                remove(&files[..i]);
                return Err(RraError::Failure(format!(
                    "{}: cannot create the folder: {e}",
                    dir.display()
                )));
            }
        }
        if let Err(e) = msk_formats::atomic::write_atomic_str(&f.path, &f.text) {
            remove(&files[..i]);
            return Err(RraError::Format(e));
        }
    }
    Ok(())
}

fn remove(files: &[OutputFile]) {
    for f in files {
        // Best effort: the file was just written by this run.
        let _ = std::fs::remove_file(&f.path);
    }
}
