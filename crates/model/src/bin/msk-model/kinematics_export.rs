//! `markers`, `point-kinematics` and `body-kinematics`: the outputs of
//! OpenSim's IK marker report, PointKinematics and BodyKinematics analyses
//! for a motion.
//!
//! Positions, velocities and accelerations all come from the kinematics of
//! the motion (q from the file, q-dot and q-ddot from its quintic GCV
//! spline, as OpenSim's AnalyzeTool splines coordinates). OpenSim's analyses
//! take accelerations from forward dynamics under the model's forces
//! instead; for a motion that the model's forces do not reproduce the two
//! differ, and the kinematic one is what a motion-capture user means.

use std::path::{Path, PathBuf};

use anyhow::anyhow;
use clap::Args;
use msk_model::formats::storage::{write_storage, Precision, Table, WriteOptions};
use msk_model::formats::trc::{write_trc, LengthUnit, MarkerTable};
use msk_model::kinematics::{self, Data};
use msk_model::model::{BodyIndex, Model};
use msk_model::motion::{Motion, MotionOptions};
use nalgebra::Vector3;

use crate::failure::{Failure, InputContext};

/// Inputs shared by the kinematics exports.
#[derive(Args)]
pub struct MotionArgs {
    /// The .osim model.
    #[arg(long)]
    pub model: PathBuf,
    /// Coordinates (.mot or .sto; degrees as the header says).
    #[arg(long)]
    pub coordinates: PathBuf,
    /// Only frames with START <= time <= END.
    #[arg(long, num_args = 2, value_names = ["START", "END"])]
    pub time: Option<Vec<f64>>,
}

/// `msk-model markers`.
#[derive(Args)]
pub struct MarkersArgs {
    #[command(flatten)]
    motion: MotionArgs,
    /// Output: `.trc` (metres) or `.sto` (`<marker>_tx/_ty/_tz` columns).
    #[arg(long)]
    out: PathBuf,
}

/// `msk-model point-kinematics`.
#[derive(Args)]
pub struct PointArgs {
    #[command(flatten)]
    motion: MotionArgs,
    /// Body the point is fixed on.
    #[arg(long)]
    body: String,
    /// Point in the body frame, "x y z" (metres).
    #[arg(long, default_value = "0 0 0", value_parser = parse_vec3)]
    point: Vector3<f64>,
    /// Name used in file and column names.
    #[arg(long, default_value = "NONAME")]
    point_name: String,
    /// Express the results in this body's frame (OpenSim's relative_to_body_name).
    #[arg(long)]
    relative_to: Option<String>,
    /// Output folder.
    #[arg(long)]
    out_dir: PathBuf,
    /// File name prefix (OpenSim's tool name).
    #[arg(long, default_value = "msk")]
    prefix: String,
}

/// `msk-model body-kinematics`.
#[derive(Args)]
pub struct BodyArgs {
    #[command(flatten)]
    motion: MotionArgs,
    /// Bodies to record: `all` (adds the whole-body centre of mass) or a list.
    #[arg(long, value_delimiter = ',', default_value = "all")]
    bodies: Vec<String>,
    /// Express velocities and accelerations in each body's frame.
    #[arg(long)]
    local: bool,
    /// Write angles in radians instead of degrees.
    #[arg(long)]
    radians: bool,
    /// Output folder.
    #[arg(long)]
    out_dir: PathBuf,
    /// File name prefix (OpenSim's tool name).
    #[arg(long, default_value = "msk")]
    prefix: String,
}

fn parse_vec3(text: &str) -> Result<Vector3<f64>, String> {
    let values: Vec<f64> = text
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map(|t| t.parse::<f64>().map_err(|e| format!("{t:?}: {e}")))
        .collect::<Result<_, _>>()?;
    match values.as_slice() {
        [x, y, z] => Ok(Vector3::new(*x, *y, *z)),
        _ => Err(format!(
            "expected 3 numbers \"x y z\", found {}",
            values.len()
        )),
    }
}

/// The model and its motion, loaded and checked.
struct Loaded {
    model: Model,
    motion: Motion,
}

fn load(args: &MotionArgs) -> Result<Loaded, Failure> {
    let loaded = msk_model::osim::read(&args.model).input("reading the model")?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let mut options = MotionOptions::default();
    if let Some(range) = &args.time {
        options.time_range = Some([range[0], range[1]]);
    }
    let motion = Motion::read(&loaded.model, &args.coordinates, &options)
        .input("reading the coordinates")?;
    Ok(Loaded {
        model: loaded.model,
        motion,
    })
}

fn body_index(model: &Model, name: &str, what: &str) -> Result<BodyIndex, Failure> {
    let short = name.rsplit('/').next().unwrap_or(name);
    model.body_index(short).ok_or_else(|| {
        let known: Vec<&str> = model.bodies.iter().map(|b| b.name.as_str()).collect();
        Failure::Input(anyhow!(
            "{what} {name:?} is not a body of the model (bodies: {})",
            known.join(", ")
        ))
    })
}

fn output_options() -> WriteOptions {
    WriteOptions {
        precision: Precision::Fixed(8),
    }
}

fn write_table(path: &Path, table: &Table) -> Result<(), Failure> {
    write_storage(path, table, &output_options()).compute("writing the output")
}

/// Create the output folder (as OpenSim creates `results_directory`).
fn ensure_dir(dir: &Path) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).map_err(|e| {
        Failure::Input(anyhow!(
            "cannot create output folder {}: {e}",
            dir.display()
        ))
    })
}

/// Run `markers`.
pub fn markers(args: &MarkersArgs) -> Result<(), Failure> {
    let Loaded { model, motion } = load(&args.motion)?;
    if model.markers.is_empty() {
        return Err(Failure::Input(anyhow!(
            "{} has no markers",
            args.motion.model.display()
        )));
    }
    let mut data = Data::new(&model);
    let nmarkers = model.markers.len();
    let mut positions = Vec::with_capacity(motion.len() * nmarkers);
    for frame in 0..motion.len() {
        kinematics::update_positions(&model, &mut data, motion.q(frame));
        for marker in &model.markers {
            positions.push(kinematics::station_position(
                &model,
                &data,
                marker.body,
                &marker.location,
            ));
        }
    }
    let is_trc = args
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("trc"));
    if is_trc {
        let rate = frame_rate(&motion.time);
        let table = MarkerTable {
            marker_names: model.markers.iter().map(|m| m.name.clone()).collect(),
            frame_numbers: (1..=motion.len() as i64).collect(),
            time: motion.time.clone(),
            positions,
            data_rate: rate,
            camera_rate: rate,
            units: LengthUnit::Meters,
            orig_data_rate: rate,
            orig_data_start_frame: 1,
            orig_num_frames: motion.len() as i64,
        };
        write_trc(&args.out, &table).compute("writing the output")
    } else {
        let labels = model
            .markers
            .iter()
            .flat_map(|m| ["tx", "ty", "tz"].map(|s| format!("{}_{s}", m.name)))
            .collect();
        let mut table = Table::new("Model marker locations", labels);
        let mut row = vec![0.0; 3 * nmarkers];
        for (frame, chunk) in positions.chunks(nmarkers).enumerate() {
            for (k, p) in chunk.iter().enumerate() {
                row[3 * k..3 * k + 3].copy_from_slice(p.as_slice());
            }
            table
                .push_row(motion.time[frame], &row)
                .compute("building the output")?;
        }
        write_table(&args.out, &table)
    }
}

fn frame_rate(time: &[f64]) -> f64 {
    match (time.first(), time.last()) {
        (Some(t0), Some(t1)) if time.len() > 1 && t1 > t0 => (time.len() - 1) as f64 / (t1 - t0),
        _ => 0.0,
    }
}

/// Run `point-kinematics`.
pub fn point(args: &PointArgs) -> Result<(), Failure> {
    let Loaded { model, motion } = load(&args.motion)?;
    let body = body_index(&model, &args.body, "--body")?;
    let relative = match &args.relative_to {
        Some(name) if name != "none" => Some(body_index(&model, name, "--relative-to")?),
        _ => None,
    };
    let labels: Vec<String> = ["X", "Y", "Z"]
        .iter()
        .map(|a| format!("{}_{a}", args.point_name))
        .collect();
    let mut tables = [
        Table::new("PointPosition", labels.clone()),
        Table::new("PointVelocity", labels.clone()),
        Table::new("PointAcceleration", labels),
    ];
    let mut data = Data::new(&model);
    for frame in 0..motion.len() {
        let (q, qdot, qddot) = (motion.q(frame), motion.qdot(frame), motion.qddot(frame));
        kinematics::update(&model, &mut data, q, qdot, qddot);
        let mut p = kinematics::station_position(&model, &data, body, &args.point);
        let mut v = kinematics::station_velocity(&model, &data, body, &args.point);
        let mut a = kinematics::station_acceleration(&model, &data, body, &args.point);
        if let Some(r) = relative {
            // As PointKinematics: the position becomes a station of the
            // other body; velocity and acceleration are only re-expressed.
            let pose = &data.body_pose[r];
            p = pose.inverse_transform_point(&p.into()).coords;
            v = pose.rotation.inverse_transform_vector(&v);
            a = pose.rotation.inverse_transform_vector(&a);
        }
        for (table, value) in tables.iter_mut().zip([p, v, a]) {
            table
                .push_row(motion.time[frame], value.as_slice())
                .compute("building the output")?;
        }
    }
    ensure_dir(&args.out_dir)?;
    for (table, suffix) in tables.iter().zip(["pos", "vel", "acc"]) {
        let name = format!(
            "{}_PointKinematics_{}_{suffix}.sto",
            args.prefix, args.point_name
        );
        write_table(&args.out_dir.join(name), table)?;
    }
    Ok(())
}

/// Run `body-kinematics`.
pub fn body(args: &BodyArgs) -> Result<(), Failure> {
    let Loaded { model, motion } = load(&args.motion)?;
    let mut bodies: Vec<BodyIndex> = Vec::new();
    let mut record_com = false;
    for name in &args.bodies {
        match name.as_str() {
            "all" => {
                bodies = (1..model.bodies.len()).collect();
                record_com = true;
                break;
            }
            "center_of_mass" => record_com = true,
            other => bodies.push(body_index(&model, other, "--bodies")?),
        }
    }
    let mut labels = Vec::new();
    for &b in &bodies {
        let n = &model.bodies[b].name;
        for s in ["X", "Y", "Z", "Ox", "Oy", "Oz"] {
            labels.push(format!("{n}_{s}"));
        }
    }
    if record_com {
        labels.extend(["X", "Y", "Z"].map(|s| format!("center_of_mass_{s}")));
    }
    let mut tables = [
        Table::new("Positions", labels.clone()),
        Table::new("Velocities", labels.clone()),
        Table::new("Accelerations", labels.clone()),
    ];
    let angle_scale = if args.radians {
        1.0
    } else {
        180.0 / std::f64::consts::PI
    };
    for t in &mut tables {
        t.in_degrees = !args.radians;
    }
    let mut data = Data::new(&model);
    let mut rows = [
        vec![0.0; labels.len()],
        vec![0.0; labels.len()],
        vec![0.0; labels.len()],
    ];
    for frame in 0..motion.len() {
        let (q, qdot, qddot) = (motion.q(frame), motion.qdot(frame), motion.qddot(frame));
        kinematics::update(&model, &mut data, q, qdot, qddot);
        for (k, &b) in bodies.iter().enumerate() {
            let com = model.bodies[b].mass_center;
            let pose = &data.body_pose[b];
            let p = kinematics::station_position(&model, &data, b, &com);
            let angles = body_fixed_xyz(pose.rotation.matrix());
            let mut v = kinematics::station_velocity(&model, &data, b, &com);
            let mut w = data.body_angular_velocity[b];
            let mut a = kinematics::station_acceleration(&model, &data, b, &com);
            let mut alpha = data.body_angular_acceleration[b];
            if args.local {
                let r = &pose.rotation;
                v = r.inverse_transform_vector(&v);
                w = r.inverse_transform_vector(&w);
                a = r.inverse_transform_vector(&a);
                alpha = r.inverse_transform_vector(&alpha);
            }
            let i = 6 * k;
            rows[0][i..i + 3].copy_from_slice(p.as_slice());
            rows[1][i..i + 3].copy_from_slice(v.as_slice());
            rows[2][i..i + 3].copy_from_slice(a.as_slice());
            for j in 0..3 {
                rows[0][i + 3 + j] = angles[j] * angle_scale;
                rows[1][i + 3 + j] = w[j] * angle_scale;
                rows[2][i + 3 + j] = alpha[j] * angle_scale;
            }
        }
        if record_com {
            let com = kinematics::mass_center(&model, &data);
            let i = 6 * bodies.len();
            rows[0][i..i + 3].copy_from_slice(com.position.as_slice());
            rows[1][i..i + 3].copy_from_slice(com.velocity.as_slice());
            rows[2][i..i + 3].copy_from_slice(com.acceleration.as_slice());
        }
        for (table, row) in tables.iter_mut().zip(&rows) {
            table
                .push_row(motion.time[frame], row)
                .compute("building the output")?;
        }
    }
    let frame = if args.local { "bodyLocal" } else { "global" };
    let names = [
        "pos_global".to_string(),
        format!("vel_{frame}"),
        format!("acc_{frame}"),
    ];
    ensure_dir(&args.out_dir)?;
    for (table, suffix) in tables.iter().zip(names) {
        let name = format!("{}_BodyKinematics_{suffix}.sto", args.prefix);
        write_table(&args.out_dir.join(name), table)?;
    }
    Ok(())
}

/// Body-fixed X-Y-Z Euler angles of a rotation matrix (Simbody's
/// `convertRotationToBodyFixedXYZ`): R = Rx(a) Ry(b) Rz(c).
pub fn body_fixed_xyz(r: &nalgebra::Matrix3<f64>) -> [f64; 3] {
    let b = r[(0, 2)].clamp(-1.0, 1.0).asin();
    let a = (-r[(1, 2)]).atan2(r[(2, 2)]);
    let c = (-r[(0, 1)]).atan2(r[(0, 0)]);
    [a, b, c]
}
