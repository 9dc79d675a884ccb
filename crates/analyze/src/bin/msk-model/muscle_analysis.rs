//! `msk-model muscle-analysis`: OpenSim's MuscleAnalysis files from an
//! AnalyzeTool setup's MuscleAnalysis, or from flags.
//!
//! Writes `<prefix>_MuscleAnalysis_<quantity>.sto` for lengths, fibre
//! kinematics, forces and powers, and `..._MomentArm_<coordinate>.sto`
//! and `..._Moment_<coordinate>.sto` unless moments are off, one column per
//! muscle, one row per recorded frame (see `msk_analyze::muscles`
//! for the states each muscle is evaluated at). The prefix is the setup's
//! tool name, else `--prefix`, else the model's name.

use std::path::PathBuf;

use anyhow::anyhow;
use clap::Args;

use msk_analyze::tool::Overrides;
use msk_formats::setup::AnalysisKind;
use msk_muscle::path::MomentArmMethod;

use crate::analyze::{
    analysis, parse_method, read_setup, run_tool, setup_from_flags, split_list, ToolArgs,
};
use crate::failure::{Failure, InputContext};

/// Arguments of `muscle-analysis`.
#[derive(Args, Debug)]
pub struct MuscleAnalysisArgs {
    #[command(flatten)]
    pub tool: ToolArgs,
    /// `all` or a comma/space separated list of muscle names (default: the
    /// setup's muscle_list, else all).
    #[arg(long)]
    pub muscles: Option<String>,
    /// `all` or a comma/space separated list of coordinates for moment arms
    /// (default: the setup's moment_arm_coordinate_list, else all).
    #[arg(long)]
    pub coordinates_for_moment_arms: Option<String>,
    /// Write no moment-arm or moment files (OpenSim's compute_moments false).
    #[arg(long)]
    pub no_moments: bool,
    /// An OpenSim states file (coordinates, and muscle activations and
    /// fibre states as `NAME.activation` or `/forceset/NAME/activation`);
    /// used instead of the coordinates (default: the setup's states_file).
    #[arg(long)]
    pub states: Option<PathBuf>,
    /// Equilibrate elastic-tendon muscles every frame (also on when the
    /// setup's solve_for_equilibrium_for_auxiliary_states is).
    #[arg(long)]
    pub solve_for_equilibrium: bool,
    /// `unit-tension` (OpenSim's MomentArmSolver: the generalized force of
    /// a unit muscle tension, what SO and JRA use) or `length-derivative`
    /// (exactly -dL/dq, which differs where a path wraps).
    #[arg(long, default_value = "unit-tension", value_parser = parse_method)]
    pub moment_arm_method: MomentArmMethod,
    /// File name prefix without --setup (default: the model's name).
    #[arg(long)]
    pub prefix: Option<String>,
}

/// Run the subcommand.
pub fn run(args: MuscleAnalysisArgs) -> Result<(), Failure> {
    let muscles = args.muscles.as_deref().map(split_list);
    let coordinates = args.coordinates_for_moment_arms.as_deref().map(split_list);
    let setup = match read_setup(&args.tool)? {
        Some(mut setup) => {
            for a in &mut setup.analyses {
                if let AnalysisKind::MuscleAnalysis {
                    muscle_list,
                    moment_arm_coordinate_list,
                    compute_moments,
                } = &mut a.kind
                {
                    if let Some(m) = &muscles {
                        muscle_list.clone_from(m);
                    }
                    if let Some(c) = &coordinates {
                        moment_arm_coordinate_list.clone_from(c);
                    }
                    if args.no_moments {
                        *compute_moments = false;
                    }
                }
            }
            setup
        }
        None => {
            let prefix = match &args.prefix {
                Some(p) => p.clone(),
                None => {
                    let model = args.tool.model.as_ref().ok_or_else(|| {
                        Failure::Input(anyhow!("no model: give --model or --setup"))
                    })?;
                    msk_model::osim::read(model)
                        .input("reading the model")?
                        .model
                        .name
                }
            };
            let kind = AnalysisKind::MuscleAnalysis {
                muscle_list: muscles.clone().unwrap_or_else(|| vec!["all".into()]),
                moment_arm_coordinate_list: coordinates
                    .clone()
                    .unwrap_or_else(|| vec!["all".into()]),
                compute_moments: !args.no_moments,
            };
            setup_from_flags(&args.tool, prefix, analysis("MuscleAnalysis", kind, true))?
        }
    };
    let overrides = Overrides {
        states: args.states.clone(),
        solve_for_equilibrium: args.solve_for_equilibrium,
        moment_arm_method: args.moment_arm_method,
        // Names given on the command line must exist; a setup's lists
        // drop unknown names with a warning, as OpenSim does.
        strict_names: muscles.is_some() || coordinates.is_some() || args.tool.setup.is_none(),
        ..Overrides::default()
    };
    run_tool(setup, &args.tool, overrides, Some("MuscleAnalysis"))
}
