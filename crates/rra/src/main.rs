//! `msk-rra`: residual reduction from the command line, like OpenSim's
//! `opensim-cmd run-tool Setup_RRA.xml`.
//!
//! ```text
//! msk-rra --setup Setup_RRA.xml [flags override the setup]
//! msk-rra --model M.osim --actuators RRA_Actuators.xml --replace-force-set
//!         --kinematics ik.mot --tasks RRA_Tasks.xml [--constraints C.xml]
//!         [--external-loads L.xml] [--lowpass HZ] [--time T0 T1]
//!         [--window S] [--adjust-com-body torso] [--output-model M.osim]
//!         [--results DIR] [--name NAME]
//! ```
//!
//! Exit codes: 0 success, 2 bad input or usage, 1 computation failure
//! (diverging integration, no controls) or unwritable output. Nothing is
//! written unless every result was computed.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use msk_rra::setup::RraSetup;
use msk_rra::tool::{run, Inputs, Settings};
use msk_rra::RraError;

/// Residual reduction as OpenSim's RRATool computes it.
#[derive(Debug, Parser)]
#[command(name = "msk-rra", version)]
struct Args {
    /// RRATool setup file (its paths are relative to it).
    #[arg(long)]
    setup: Option<PathBuf>,
    /// Model (.osim).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Actuator-set files (replace the setup's force_set_files).
    #[arg(long, num_args = 1..)]
    actuators: Option<Vec<PathBuf>>,
    /// Replace the model's forces by the actuator sets (else append).
    #[arg(long)]
    replace_force_set: bool,
    /// Desired kinematics (.mot/.sto).
    #[arg(long)]
    kinematics: Option<PathBuf>,
    /// CMC_TaskSet file.
    #[arg(long)]
    tasks: Option<PathBuf>,
    /// ControlSet with control bounds.
    #[arg(long)]
    constraints: Option<PathBuf>,
    /// ExternalLoads XML.
    #[arg(long = "external-loads")]
    external_loads: Option<PathBuf>,
    /// FIR low-pass cutoff of the desired kinematics (Hz); negative: none.
    #[arg(long, allow_negative_numbers = true)]
    lowpass: Option<f64>,
    /// Time range.
    #[arg(long, num_args = 2, value_names = ["START", "END"], allow_negative_numbers = true)]
    time: Option<Vec<f64>>,
    /// Control interval (cmc_time_window, s).
    #[arg(long)]
    window: Option<f64>,
    /// Integrator accuracy.
    #[arg(long)]
    accuracy: Option<f64>,
    /// Body whose mass centre is adjusted.
    #[arg(long)]
    adjust_com_body: Option<String>,
    /// Do not adjust any mass centre.
    #[arg(long, conflicts_with = "adjust_com_body")]
    no_adjust_com: bool,
    /// Adjusted model (.osim).
    #[arg(long)]
    output_model: Option<PathBuf>,
    /// Results directory.
    #[arg(long)]
    results: Option<PathBuf>,
    /// Tool name (output prefix).
    #[arg(long)]
    name: Option<String>,
    /// Decimals in the .sto outputs.
    #[arg(long)]
    precision: Option<usize>,
}

fn usage(message: &str) -> RraError {
    RraError::Input(message.to_string())
}

fn main_inner(args: Args) -> Result<String, RraError> {
    let (mut s, mut warnings) = match &args.setup {
        Some(p) => msk_rra::setup::read(p)?,
        None => (
            RraSetup::defaults("rra", std::path::Path::new(".")),
            Vec::new(),
        ),
    };
    if let Some(m) = args.model {
        s.model_file = Some(m);
    }
    if let Some(a) = args.actuators {
        s.force_set_files = a;
    }
    s.replace_force_set |= args.replace_force_set;
    if let Some(k) = args.kinematics {
        s.desired_kinematics_file = Some(k);
    }
    if let Some(t) = args.tasks {
        s.task_set_file = Some(t);
    }
    if let Some(c) = args.constraints {
        s.constraints_file = Some(c);
    }
    if let Some(l) = args.external_loads {
        s.external_loads_file = Some(l);
    }
    if let Some(f) = args.lowpass {
        s.lowpass_cutoff_frequency = f;
    }
    if let Some(t) = args.time {
        s.initial_time = t[0];
        s.final_time = t[1];
    }
    if let Some(w) = args.window {
        s.cmc_time_window = w;
    }
    if let Some(a) = args.accuracy {
        s.integrator_error_tolerance = a;
    }
    if let Some(b) = args.adjust_com_body {
        s.adjust_com_to_reduce_residuals = true;
        s.adjusted_com_body = Some(b);
    }
    if args.no_adjust_com {
        s.adjust_com_to_reduce_residuals = false;
    }
    if let Some(m) = args.output_model {
        s.output_model_file = Some(m);
    }
    if let Some(r) = args.results {
        s.results_directory = r;
    }
    if let Some(n) = args.name {
        s.name = n;
    }
    if let Some(p) = args.precision {
        s.output_precision = p;
    }
    if s.use_curvature_filter {
        warnings.push("use_curvature_filter ignored (RRATool turns it off)".into());
    }
    let model_path = s
        .model_file
        .clone()
        .ok_or_else(|| usage("no model: give --model or a setup with <model_file>"))?;
    let kin_path = s.desired_kinematics_file.clone().ok_or_else(|| {
        usage("no desired kinematics: give --kinematics or a setup with <desired_kinematics_file>")
    })?;
    let task_path = s
        .task_set_file
        .clone()
        .ok_or_else(|| usage("no task set: give --tasks or a setup with <task_set_file>"))?;
    let adjust_body = if s.adjust_com_to_reduce_residuals {
        Some(s.adjusted_com_body.clone().ok_or_else(|| {
            usage("adjust_com_to_reduce_residuals is true but adjusted_com_body is not set")
        })?)
    } else {
        None
    };
    let loaded = msk_rra::tool::load(&model_path, &s, &kin_path, &task_path)?;
    warnings.extend(loaded.warnings.iter().cloned());
    let (model, original, loads, table, tasks, bounds) = (
        &loaded.model,
        &loaded.original,
        &loaded.loads,
        &loaded.kinematics,
        &loaded.tasks,
        &loaded.bounds,
    );
    let kin_file = kin_path.display().to_string();
    let inputs = Inputs {
        model,
        loads: loads.as_ref(),
        kinematics: table,
        kinematics_file: &kin_file,
        tasks,
        bounds,
    };
    let settings = Settings {
        initial_time: s.initial_time,
        final_time: s.final_time,
        window: s.cmc_time_window,
        accuracy: s.integrator_error_tolerance,
        min_step: s.minimum_integrator_step_size,
        max_step: s.maximum_integrator_step_size,
        max_steps: s.maximum_number_of_integrator_steps,
        lowpass: s.lowpass_cutoff_frequency,
        adjust_com_body: adjust_body.clone(),
        com_time: s.com_adjustment_time,
    };
    let result = run(&inputs, &settings)?;
    warnings.extend(result.warnings.iter().cloned());
    let model_out = adjust_body.as_ref().map(|_| {
        s.output_model_file.clone().unwrap_or_else(|| {
            args.setup
                .as_deref()
                .and_then(|p| p.parent())
                .unwrap_or(std::path::Path::new("."))
                .join("adjusted_model.osim")
        })
    });
    let files = msk_rra::output::render(
        &result,
        model,
        original,
        &s.name,
        &s.results_directory,
        s.output_precision,
        model_out.as_deref(),
    )?;
    msk_rra::output::write_all(&files)?;
    for w in &warnings {
        eprintln!("msk-rra: warning: {w}");
    }
    let mut report = String::new();
    if let (Some(adj), Some(body)) = (&result.adjustment, &adjust_body) {
        report.push_str(&adj.message(body));
        for (label, avg) in [
            ("before", result.before),
            ("after", result.after_adjustment),
        ] {
            if let Some(a) = avg {
                report.push_str(&format!(
                    "* Average residuals {label} adjusting {body} COM:\n*  FX={} FY={} FZ={}\n*  MX={} MY={} MZ={}\n",
                    msk_rra::residuals::g6(a.force[0]),
                    msk_rra::residuals::g6(a.force[1]),
                    msk_rra::residuals::g6(a.force[2]),
                    msk_rra::residuals::g6(a.moment[0]),
                    msk_rra::residuals::g6(a.moment[1]),
                    msk_rra::residuals::g6(a.moment[2]),
                ));
            }
        }
    }
    let a = result.final_residuals;
    report.push_str(&format!(
        "* Final average residuals (after COM and kinematics adjustments):\n*  FX={} FY={} FZ={}\n*  MX={} MY={} MZ={}\n",
        msk_rra::residuals::g6(a.force[0]),
        msk_rra::residuals::g6(a.force[1]),
        msk_rra::residuals::g6(a.force[2]),
        msk_rra::residuals::g6(a.moment[0]),
        msk_rra::residuals::g6(a.moment[1]),
        msk_rra::residuals::g6(a.moment[2]),
    ));
    Ok(report)
}

fn main() -> ExitCode {
    let args = match Args::try_parse() {
        Ok(a) => a,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match main_inner(args) {
        Ok(report) => {
            if let Err(e) = msk_cli::print(&report) {
                return msk_cli::fail("msk-rra", msk_cli::Exit::Failure, &e);
            }
            ExitCode::SUCCESS
        }
        Err(e) => msk_cli::fail("msk-rra", msk_cli::Exit::input_or_failure(e.is_input()), &e),
    }
}
