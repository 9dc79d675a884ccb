//! `markers`, `point-kinematics` and `body-kinematics`: the outputs of
//! OpenSim's IK marker report, PointKinematics and BodyKinematics analyses
//! for a motion.
//!
//! `point-kinematics` and `body-kinematics` run through the AnalyzeTool
//! runner (`msk_analyze`): from an AnalyzeTool setup's analyses of
//! their class, or from flags. Velocities and accelerations come from the
//! quintic GCV spline of the coordinates, low-passed first with
//! `--lowpass` or the setup's `lowpass_cutoff_frequency_for_coordinates`
//! (OpenSim's analyses realize accelerations by forward dynamics instead;
//! see `msk_analyze::kinematics`). `markers` needs positions only.

use std::path::{Path, PathBuf};

use anyhow::anyhow;
use clap::Args;
use msk_analyze::tool::Overrides;
use msk_formats::setup::AnalysisKind;
use msk_formats::storage::{write_storage, Precision, Table, WriteOptions};
use msk_formats::trc::{write_trc, LengthUnit, MarkerTable};
use msk_mechanics::kinematics::{self, Data};
use msk_mechanics::motion::{Motion, MotionOptions, StatesMotion};
use msk_model::model::Model;
use nalgebra::Vector3;

use crate::analyze::{analysis, read_setup, run_tool, setup_from_flags, ToolArgs};
use crate::failure::{Failure, InputContext};

/// `msk-model markers`.
#[derive(Args)]
pub struct MarkersArgs {
    /// An AnalyzeTool setup: its model_file, coordinates_file,
    /// lowpass_cutoff_frequency_for_coordinates, initial_time and final_time.
    #[arg(long)]
    setup: Option<PathBuf>,
    /// The .osim model (default: the setup's model_file).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Coordinates (.mot or .sto; degrees as the header says; default: the
    /// setup's coordinates_file).
    #[arg(long)]
    coordinates: Option<PathBuf>,
    /// Only frames with START <= time <= END.
    #[arg(long, num_args = 2, value_names = ["START", "END"])]
    time: Option<Vec<f64>>,
    /// Low-pass the coordinates at HZ first (default: the setup's cutoff,
    /// else none).
    #[arg(long, value_name = "HZ")]
    lowpass: Option<f64>,
    /// Output: `.trc` (metres) or `.sto` (`<marker>_tx/_ty/_tz` columns).
    #[arg(long)]
    out: PathBuf,
}

/// `msk-model point-kinematics`.
#[derive(Args)]
pub struct PointArgs {
    #[command(flatten)]
    tool: ToolArgs,
    /// Body the point is fixed on (required without --setup).
    #[arg(long)]
    body: Option<String>,
    /// Point in the body frame, "x y z" (metres; default 0 0 0).
    #[arg(long, value_parser = parse_vec3)]
    point: Option<Vector3<f64>>,
    /// Name used in file and column names (default NONAME).
    #[arg(long)]
    point_name: Option<String>,
    /// Express the results in this body's frame (OpenSim's relative_to_body_name).
    #[arg(long)]
    relative_to: Option<String>,
    /// File name prefix without --setup (OpenSim's tool name).
    #[arg(long, default_value = "msk")]
    prefix: String,
}

/// `msk-model body-kinematics`.
#[derive(Args)]
pub struct BodyArgs {
    #[command(flatten)]
    tool: ToolArgs,
    /// Bodies to record: `all` (adds the whole-body centre of mass) or a
    /// list (default: all).
    #[arg(long, value_delimiter = ',')]
    bodies: Option<Vec<String>>,
    /// Express velocities and accelerations in each body's frame.
    #[arg(long)]
    local: bool,
    /// Write angles in radians instead of degrees.
    #[arg(long)]
    radians: bool,
    /// File name prefix without --setup (OpenSim's tool name).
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

fn write_table(path: &Path, table: &Table) -> Result<(), Failure> {
    let options = WriteOptions {
        precision: Precision::Fixed(8),
    };
    write_storage(path, table, &options).compute("writing the output")
}

/// The model and the positions of the motion `markers` reads.
fn load_markers_motion(args: &MarkersArgs) -> Result<(Model, PathBuf, Motion), Failure> {
    let setup = match &args.setup {
        Some(path) => Some(
            msk_formats::SetupFile::read(path)
                .and_then(|s| s.analyze())
                .input("reading the setup")?,
        ),
        None => None,
    };
    let model_path = args
        .model
        .clone()
        .or_else(|| setup.as_ref().and_then(|s| s.model_file.clone()))
        .ok_or_else(|| Failure::Input(anyhow!("no model: give --model or --setup")))?;
    let coordinates = args
        .coordinates
        .clone()
        .or_else(|| setup.as_ref().and_then(|s| s.coordinates_file.clone()))
        .ok_or_else(|| Failure::Input(anyhow!("no coordinates: give --coordinates or --setup")))?;
    let mut inputs = vec![
        ("--model", model_path.as_path()),
        ("--coordinates", coordinates.as_path()),
    ];
    inputs.extend(args.setup.as_deref().map(|p| ("--setup", p)));
    msk_cli::check_outputs(&inputs, &[("--out", args.out.as_path())])
        .map_err(|e| Failure::Input(anyhow::Error::new(e)))?;
    let loaded = msk_model::osim::read(&model_path).input("reading the model")?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let time_range = match (&args.time, &setup) {
        (Some(range), _) => Some([range[0], range[1]]),
        (None, Some(s)) => Some([s.initial_time.unwrap_or(0.0), s.final_time.unwrap_or(1.0)]),
        (None, None) => None,
    };
    let options = MotionOptions {
        time_range,
        ..MotionOptions::default()
    };
    let lowpass = args.lowpass.or_else(|| {
        setup
            .as_ref()
            .map(|s| s.lowpass_cutoff_frequency_for_coordinates)
    });
    let motion = StatesMotion::read(&loaded.model, &coordinates, &options, lowpass)
        .input("reading the coordinates")?
        .motion;
    Ok((loaded.model, model_path, motion))
}

/// Run `markers`.
pub fn markers(args: &MarkersArgs) -> Result<(), Failure> {
    let (model, model_path, motion) = load_markers_motion(args)?;
    if model.markers.is_empty() {
        return Err(Failure::Input(anyhow!(
            "{} has no markers",
            model_path.display()
        )));
    }
    let mut data = Data::new(&model);
    let nmarkers = model.markers.len();
    let mut positions = Vec::with_capacity(motion.len() * nmarkers);
    for frame in 0..motion.len() {
        kinematics::update_positions(&model, &mut data, motion.q(frame));
        for marker in &model.markers {
            let p = kinematics::station_position(&model, &data, marker.body, &marker.location);
            positions.push(<[f64; 3]>::from(p));
        }
    }
    let is_trc = args
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("trc"));
    if is_trc {
        let rate = frame_rate(&motion.time);
        let table = MarkerTable::uniform(
            model.markers.iter().map(|m| m.name.clone()).collect(),
            motion.time.clone(),
            positions,
            rate,
            LengthUnit::Meters,
        );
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
                row[3 * k..3 * k + 3].copy_from_slice(p);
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
    let setup = match read_setup(&args.tool)? {
        Some(mut setup) => {
            for a in &mut setup.analyses {
                if let AnalysisKind::PointKinematics {
                    body_name,
                    relative_to_body_name,
                    point_name,
                    point,
                } = &mut a.kind
                {
                    if let Some(b) = &args.body {
                        body_name.clone_from(b);
                    }
                    if let Some(r) = &args.relative_to {
                        relative_to_body_name.clone_from(r);
                    }
                    if let Some(n) = &args.point_name {
                        point_name.clone_from(n);
                    }
                    if let Some(p) = &args.point {
                        *point = [p.x, p.y, p.z];
                    }
                }
            }
            setup
        }
        None => {
            let body = args.body.clone().ok_or_else(|| {
                Failure::Input(anyhow!("point-kinematics needs --body (or --setup)"))
            })?;
            let p = args.point.unwrap_or_else(Vector3::zeros);
            let kind = AnalysisKind::PointKinematics {
                body_name: body,
                relative_to_body_name: args.relative_to.clone().unwrap_or_else(|| "none".into()),
                point_name: args.point_name.clone().unwrap_or_else(|| "NONAME".into()),
                point: [p.x, p.y, p.z],
            };
            setup_from_flags(
                &args.tool,
                args.prefix.clone(),
                analysis("PointKinematics", kind, true),
            )?
        }
    };
    run_tool(
        setup,
        &args.tool,
        Overrides::default(),
        Some("PointKinematics"),
    )
}

/// Run `body-kinematics`.
pub fn body(args: &BodyArgs) -> Result<(), Failure> {
    let setup = match read_setup(&args.tool)? {
        Some(mut setup) => {
            for a in &mut setup.analyses {
                if let AnalysisKind::BodyKinematics {
                    bodies,
                    express_results_in_body_local_frame,
                } = &mut a.kind
                {
                    if let Some(b) = &args.bodies {
                        bodies.clone_from(b);
                    }
                    if args.local {
                        *express_results_in_body_local_frame = true;
                    }
                    if args.radians {
                        a.in_degrees = false;
                    }
                }
            }
            setup
        }
        None => {
            let kind = AnalysisKind::BodyKinematics {
                bodies: args.bodies.clone().unwrap_or_else(|| vec!["all".into()]),
                express_results_in_body_local_frame: args.local,
            };
            setup_from_flags(
                &args.tool,
                args.prefix.clone(),
                analysis("BodyKinematics", kind, !args.radians),
            )?
        }
    };
    run_tool(
        setup,
        &args.tool,
        Overrides::default(),
        Some("BodyKinematics"),
    )
}
