//! The `msk-ik` command line.
//!
//! ```text
//! msk-ik --model M --markers TRC [--tasks IKTaskSet.xml]
//!        [--coordinates-reference MOT] [--time START END] [--accuracy A]
//!        --out MOT [--marker-errors STO] [--marker-locations STO]
//! msk-ik --setup IKTool.xml [any flag above overrides the setup]
//! ```
//!
//! With a setup, reports follow `report_errors` / `report_marker_locations`
//! and go to `<results_directory>/<name>_ik_marker_errors.sto` and
//! `..._ik_model_marker_locations.sto`; `--results-dir` moves them, and so
//! does `--out` (reports then go beside the motion), so that nothing is
//! written next to a read-only setup. With a setup, the folders of the
//! outputs are created when missing (OpenSim creates its results
//! directory). Everything is computed before the
//! first file is written, and each file is written atomically: on error,
//! nothing is written. Exit codes: 0 success, 2 bad input or usage, 1
//! computation failure.

use std::path::{Path, PathBuf};

use clap::Parser;

use msk_formats::setup::{ik_tasks, IkTask, SetupFile};
use msk_formats::storage::{read_storage, write_storage, WriteOptions};
use msk_formats::trc::read_trc;
use msk_formats::xml::{Document, Element, Reading};

use crate::error::IkError;
use crate::tasks::Tasks;
use crate::tool::{run, IkRun, RunOptions};

/// Command-line arguments.
#[derive(Debug, Parser)]
#[command(
    name = "msk-ik",
    version,
    about = "Inverse kinematics as OpenSim's InverseKinematicsTool"
)]
pub struct Cli {
    /// InverseKinematicsTool setup XML (flags override its settings).
    #[arg(long)]
    pub setup: Option<PathBuf>,
    /// Model (.osim).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Marker trajectories (.trc).
    #[arg(long)]
    pub markers: Option<PathBuf>,
    /// IKTaskSet XML (marker and coordinate tasks).
    #[arg(long)]
    pub tasks: Option<PathBuf>,
    /// Coordinate file for `from_file` coordinate tasks (.mot/.sto).
    #[arg(long = "coordinates-reference")]
    pub coordinates_reference: Option<PathBuf>,
    /// Time range START END (s).
    #[arg(long, num_args = 2, value_names = ["START", "END"])]
    pub time: Option<Vec<f64>>,
    /// Solver accuracy (default 1e-5, or the setup's).
    #[arg(long)]
    pub accuracy: Option<f64>,
    /// Output motion (.mot).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write per-frame marker errors here (.sto).
    #[arg(long = "marker-errors")]
    pub marker_errors: Option<PathBuf>,
    /// Write model marker locations here (.sto).
    #[arg(long = "marker-locations")]
    pub marker_locations: Option<PathBuf>,
    /// Folder for the setup's reports.
    #[arg(long = "results-dir")]
    pub results_dir: Option<PathBuf>,
}

/// What a finished run did.
#[derive(Debug)]
pub struct Summary {
    /// The run itself.
    pub run: IkRun,
    /// Files written.
    pub written: Vec<PathBuf>,
    /// Warnings (reading and solving).
    pub warnings: Vec<String>,
}

struct Plan {
    model: PathBuf,
    markers: PathBuf,
    tasks: Vec<IkTask>,
    tasks_source: String,
    coordinates: Option<PathBuf>,
    time_range: Option<[f64; 2]>,
    accuracy: f64,
    out: PathBuf,
    errors: Option<PathBuf>,
    locations: Option<PathBuf>,
}

fn usage(message: impl Into<String>) -> IkError {
    IkError::input("msk-ik", message)
}

fn plan(cli: &Cli, warnings: &mut Vec<String>) -> Result<Plan, IkError> {
    let setup = match &cli.setup {
        Some(p) => {
            let file = SetupFile::read(p)?;
            warnings.extend(file.warnings.iter().cloned());
            let ik = file.inverse_kinematics()?;
            Some((file, ik))
        }
        None => None,
    };
    let from_setup = |f: &dyn Fn(&msk_formats::setup::IkSetup) -> Option<PathBuf>| {
        setup.as_ref().and_then(|(_, ik)| f(ik))
    };
    let model = cli
        .model
        .clone()
        .or_else(|| from_setup(&|ik| ik.model_file.clone()))
        .ok_or_else(|| usage("expected --model MODEL.osim (or a setup with <model_file>)"))?;
    let markers = cli
        .markers
        .clone()
        .or_else(|| from_setup(&|ik| ik.marker_file.clone()))
        .ok_or_else(|| usage("expected --markers TRIAL.trc (or a setup with <marker_file>)"))?;
    let out = cli
        .out
        .clone()
        .or_else(|| from_setup(&|ik| ik.output_motion_file.clone()))
        .ok_or_else(|| usage("expected --out MOTION.mot (or a setup with <output_motion_file>)"))?;
    let (tasks, tasks_source) = match (&cli.tasks, &setup) {
        (Some(p), _) => (read_task_set(p)?, p.display().to_string()),
        (None, Some((file, ik))) => (ik.tasks.clone(), file.path.display().to_string()),
        (None, None) => (Vec::new(), "(no task set)".to_string()),
    };
    let coordinates = cli
        .coordinates_reference
        .clone()
        .or_else(|| from_setup(&|ik| ik.coordinate_file.clone()));
    let time_range = match &cli.time {
        Some(v) if v.len() == 2 => Some([v[0], v[1]]),
        Some(_) => return Err(usage("--time expects START END")),
        None => setup.as_ref().and_then(|(_, ik)| ik.time_range),
    };
    let accuracy = cli
        .accuracy
        .or(setup.as_ref().map(|(_, ik)| ik.accuracy))
        .unwrap_or(1e-5);
    if !(accuracy.is_finite() && accuracy > 0.0) {
        return Err(usage(format!(
            "--accuracy: expected a positive number, found {accuracy}"
        )));
    }
    let (mut errors, mut locations) = (cli.marker_errors.clone(), cli.marker_locations.clone());
    if let Some((_, ik)) = &setup {
        let dir = cli
            .results_dir
            .clone()
            .or_else(|| cli.out.as_ref().map(|o| parent_of(o)))
            .unwrap_or_else(|| ik.results_directory.clone());
        if errors.is_none() && ik.report_errors {
            errors = Some(dir.join(format!("{}_ik_marker_errors.sto", ik.name)));
        }
        if locations.is_none() && ik.report_marker_locations {
            locations = Some(dir.join(format!("{}_ik_model_marker_locations.sto", ik.name)));
        }
    }
    Ok(Plan {
        model,
        markers,
        tasks,
        tasks_source,
        coordinates,
        time_range,
        accuracy,
        out,
        errors,
        locations,
    })
}

fn parent_of(p: &Path) -> PathBuf {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Read an IKTaskSet file (root `<IKTaskSet>`, optionally inside
/// `<OpenSimDocument>`).
pub fn read_task_set(path: &Path) -> Result<Vec<IkTask>, IkError> {
    let doc = Document::read(path).map_err(msk_formats::FormatError::from)?;
    let root = if doc.root.tag == "OpenSimDocument" {
        doc.root
            .children
            .first()
            .cloned()
            .unwrap_or(doc.root.clone())
    } else {
        doc.root.clone()
    };
    if root.tag != "IKTaskSet" {
        return Err(IkError::input(
            path.display().to_string(),
            format!(
                "line {}: expected an <IKTaskSet> root element, found <{}>",
                root.line, root.tag
            ),
        ));
    }
    let holder = Element::new("holder").with_child(root);
    Ok(ik_tasks(&Reading { path }, &holder)?)
}

/// Run `msk-ik` with parsed arguments.
pub fn run_cli(cli: &Cli) -> Result<Summary, IkError> {
    let mut warnings = Vec::new();
    let plan = plan(cli, &mut warnings)?;
    let mut inputs = vec![
        ("--model", plan.model.as_path()),
        ("--markers", plan.markers.as_path()),
    ];
    if let Some(p) = &cli.setup {
        inputs.push(("--setup", p.as_path()));
    }
    if let Some(p) = &cli.tasks {
        inputs.push(("--tasks", p.as_path()));
    }
    if let Some(p) = &plan.coordinates {
        inputs.push(("--coordinates-reference", p.as_path()));
    }
    let mut outputs = vec![("--out", plan.out.as_path())];
    if let Some(p) = &plan.errors {
        outputs.push(("--marker-errors", p.as_path()));
    }
    if let Some(p) = &plan.locations {
        outputs.push(("--marker-locations", p.as_path()));
    }
    msk_cli::check_outputs(&inputs, &outputs)?;
    let loaded = msk_model::osim::read(&plan.model).map_err(|e| IkError::Model {
        path: plan.model.clone(),
        message: format!("cannot read the model (expected an OpenSim .osim file): {e}"),
    })?;
    let model = loaded.model;
    let markers = read_trc(&plan.markers)?.to_meters();
    let coordinates = match &plan.coordinates {
        Some(p) => Some(read_storage(p)?),
        None => None,
    };
    let markers_source = plan.markers.display().to_string();
    let tasks = Tasks::resolve(
        &model,
        &markers.marker_names,
        &plan.tasks,
        coordinates.as_ref(),
        &markers_source,
        &plan.tasks_source,
    )?;
    let mut options = RunOptions {
        time_range: plan.time_range,
        ..RunOptions::default()
    };
    options.settings.accuracy = plan.accuracy;
    let result = run(&model, &markers, tasks, &options, &markers_source)?;
    warnings.extend(result.warnings.iter().cloned());

    if cli.setup.is_some() {
        // OpenSim creates the results directory its reports go to; the
        // folders of every output are created here, so that a setup's
        // `Results/...` paths work on a fresh checkout.
        for path in std::iter::once(&plan.out)
            .chain(&plan.errors)
            .chain(&plan.locations)
        {
            let dir = parent_of(path);
            std::fs::create_dir_all(&dir).map_err(|e| {
                IkError::input(
                    dir.display().to_string(),
                    format!("cannot create the results folder: {e}"),
                )
            })?;
        }
    }
    let write = WriteOptions::default();
    let mut written = Vec::new();
    write_storage(&plan.out, &result.motion_table(&model), &write)?;
    written.push(plan.out.clone());
    if let Some(p) = &plan.errors {
        write_storage(p, &result.error_table(), &write)?;
        written.push(p.clone());
    }
    if let Some(p) = &plan.locations {
        write_storage(p, &result.locations_table(), &write)?;
        written.push(p.clone());
    }
    Ok(Summary {
        run: result,
        written,
        warnings,
    })
}
