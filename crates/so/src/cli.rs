//! The `msk-so` command: inputs are read and checked here; the per-frame
//! loop needs muscle moment arms (`msk_model::path`) and inverse-dynamics
//! generalized forces (`msk_model::dynamics`), which are not on main yet,
//! so after validation the command stops with exit code 3 and says so.
//!
//! Exit codes: 0 success, 1 infeasible frames without `--allow-infeasible`,
//! 2 bad input (nothing written), 3 not available in this build.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;

use crate::actuators::{actuators, load_model, ActuatorKind};
use crate::error::SoError;
use crate::structure::structure;

/// Static optimization: muscle activations that balance inverse dynamics.
#[derive(Debug, Parser)]
#[command(name = "msk-so", version)]
pub struct Args {
    /// Model file (.osim).
    #[arg(long)]
    pub model: PathBuf,
    /// Coordinates (.mot/.sto from IK).
    #[arg(long)]
    pub coordinates: PathBuf,
    /// ExternalLoads XML.
    #[arg(long)]
    pub external_loads: Option<PathBuf>,
    /// Actuator-set files appended to the model's forces.
    #[arg(long = "actuators", num_args = 1..)]
    pub actuators: Vec<PathBuf>,
    /// Replace the model's forces by the actuator files.
    #[arg(long)]
    pub replace_force_set: bool,
    /// Activation exponent p >= 1.
    #[arg(long, default_value_t = 2.0)]
    pub exponent: f64,
    /// F_opt = F0 (no force-length-velocity scaling).
    #[arg(long)]
    pub no_physiology: bool,
    /// Time window.
    #[arg(long, num_args = 2, value_names = ["START", "END"])]
    pub time: Option<Vec<f64>>,
    /// Low-pass cutoff for the coordinates (Hz).
    #[arg(long)]
    pub lowpass: Option<f64>,
    /// Write results even when some frames are infeasible.
    #[arg(long)]
    pub allow_infeasible: bool,
    /// Output directory.
    #[arg(long)]
    pub out_dir: PathBuf,
}

/// Check the inputs: the model with its actuator files loads, and the
/// motion has a column for every free coordinate an actuator acts on.
pub fn validate(args: &Args) -> Result<(), SoError> {
    let loaded = load_model(&args.model, &args.actuators, args.replace_force_set)?;
    let model = &loaded.model;
    let acts = actuators(model)?;
    let st = structure(model, &acts);
    let motion = msk_model::formats::read_storage(&args.coordinates)?;
    let mut missing = Vec::new();
    for (a, rows) in acts.iter().zip(&st.actuator_rows) {
        if !matches!(a.kind, ActuatorKind::Muscle(_)) {
            continue;
        }
        for &r in rows {
            let c = &model.coordinates[st.rows[r]];
            let present = motion
                .labels
                .iter()
                .any(|l| model.coordinate_index(l) == Some(st.rows[r]));
            if !present && !missing.contains(&c.name) {
                missing.push(c.name.clone());
            }
        }
    }
    if !missing.is_empty() {
        return Err(SoError::Input {
            path: args.coordinates.clone(),
            message: format!(
                "no column for coordinate(s) {} that muscles cross",
                missing.join(", ")
            ),
        });
    }
    if args.exponent.is_nan() || args.exponent < 1.0 {
        return Err(SoError::Problem(format!(
            "--exponent {} must be >= 1",
            args.exponent
        )));
    }
    Ok(())
}

/// Entry point of the binary.
pub fn main() -> ExitCode {
    let args = Args::parse();
    if let Err(e) = validate(&args) {
        eprintln!("msk-so: error: {e}");
        return ExitCode::from(2);
    }
    eprintln!(
        "msk-so: inputs are valid, but this build cannot run static optimization yet: \
         muscle moment arms (msk_model::path) and inverse-dynamics generalized forces \
         (msk_model::dynamics) are not implemented on main"
    );
    ExitCode::from(3)
}
