//! The `msk-scale` command line.
//!
//! ```text
//! msk-scale --setup ScaleTool.xml [--out MODEL.osim] [--out-dir DIR]
//!           [--scaled-model OSIM] [--scale-set XML] [--marker-file XML]
//!           [--motion MOT] [--no-move-markers]
//! msk-scale --model M.osim --mass KG --out MODEL.osim
//! ```
//!
//! With a setup, outputs go where the setup names them (relative to its
//! folder) unless `--out-dir` moves them all or a file flag replaces one;
//! `--out` is the final model. Everything is computed before the first
//! file is written: on error nothing is written. Exit codes: 0 success, 2
//! bad input or usage, 1 computation failure.

use std::path::PathBuf;

use clap::Parser;

use crate::error::ScaleError;
use crate::tool::{run_setup_file, scale_to_mass, Output, ScaleRun, ToolOptions};

/// Command-line arguments.
#[derive(Debug, Parser)]
#[command(
    name = "msk-scale",
    version,
    about = "Scale a model to a subject as OpenSim's ScaleTool"
)]
pub struct Cli {
    /// ScaleTool setup XML.
    #[arg(long, conflicts_with_all = ["model", "mass"])]
    pub setup: Option<PathBuf>,
    /// Model to scale to a mass (with --mass).
    #[arg(long, requires = "mass")]
    pub model: Option<PathBuf>,
    /// Target total mass in kg, distribution preserved (with --model).
    #[arg(long, requires = "model")]
    pub mass: Option<f64>,
    /// Final model output.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Folder for every output the setup names.
    #[arg(long = "out-dir")]
    pub out_dir: Option<PathBuf>,
    /// ModelScaler output model (scaled, markers not placed).
    #[arg(long = "scaled-model")]
    pub scaled_model: Option<PathBuf>,
    /// ModelScaler scale-set output.
    #[arg(long = "scale-set")]
    pub scale_set: Option<PathBuf>,
    /// MarkerPlacer marker-set output.
    #[arg(long = "marker-file")]
    pub marker_file: Option<PathBuf>,
    /// MarkerPlacer static-pose output (the model's states at the pose).
    #[arg(long)]
    pub motion: Option<PathBuf>,
    /// Keep model markers where they are after the static-pose IK.
    #[arg(long = "no-move-markers")]
    pub no_move_markers: bool,
    /// Solve the static pose to the exact optimum instead of stopping
    /// where OpenSim's assembler stops (the default, which reproduces
    /// OpenSim's placed markers).
    #[arg(long = "exact-static-pose")]
    pub exact_static_pose: bool,
}

/// What a finished run did.
#[derive(Debug)]
pub struct Summary {
    /// The ScaleTool run, if a setup was given.
    pub run: Option<ScaleRun>,
    /// Files written.
    pub written: Vec<PathBuf>,
    /// Remarks.
    pub warnings: Vec<String>,
}

/// Run the command line.
pub fn run_cli(cli: &Cli) -> Result<Summary, ScaleError> {
    if let Some(setup) = &cli.setup {
        let mut options = ToolOptions {
            out: cli.out.clone(),
            out_dir: cli.out_dir.clone(),
            scaled_model_out: cli.scaled_model.clone(),
            scale_set_out: cli.scale_set.clone(),
            marker_file_out: cli.marker_file.clone(),
            motion_out: cli.motion.clone(),
            ..Default::default()
        };
        options.placer.move_model_markers = !cli.no_move_markers;
        if cli.exact_static_pose {
            options.placer.solver = crate::placer::OPTIMUM;
        }
        let run = run_setup_file(setup, &options)?;
        let written = run.write()?;
        let warnings = run.warnings.clone();
        return Ok(Summary {
            run: Some(run),
            written,
            warnings,
        });
    }
    let (Some(model_path), Some(mass)) = (&cli.model, cli.mass) else {
        return Err(ScaleError::input(
            "msk-scale",
            "expected --setup ScaleTool.xml, or --model M.osim --mass KG --out MODEL.osim",
        ));
    };
    let Some(out) = &cli.out else {
        return Err(ScaleError::input(
            "msk-scale",
            "--mass needs --out MODEL.osim",
        ));
    };
    let loaded = msk_model::osim::read(model_path).map_err(|e| ScaleError::Model {
        path: model_path.clone(),
        message: e.to_string(),
    })?;
    msk_cli::check_outputs(
        &[("--model", model_path.as_path())],
        &[("--out", out.as_path())],
    )?;
    let mut model = loaded.model;
    scale_to_mass(&mut model, mass)?;
    let run = ScaleRun {
        scale_set: crate::ScaleSet::unit(&model),
        outputs: vec![Output {
            path: out.clone(),
            what: "mass-scaled model",
            text: msk_model::osim::to_string(&model),
        }],
        model,
        measurements: Vec::new(),
        scaling: None,
        placement: None,
        warnings: loaded.warnings,
    };
    let written = run.write()?;
    Ok(Summary {
        warnings: run.warnings,
        run: None,
        written,
    })
}
