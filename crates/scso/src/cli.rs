//! The `msk-scso` command.
//!
//! Options are msk-so's (flattened: `--setup` reads an AnalyzeTool setup
//! with its StaticOptimization analysis) plus the stability options.
//!
//! Exit codes ([`msk_cli`]): 0 success; 1 a failed computation, an output
//! that could not be written, or frames whose stability (or equilibrium)
//! could not be met without `--allow-infeasible` (results are still
//! written, with the status column); 2 bad input (nothing written).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;
use msk_cli::Exit;
use msk_mechanics::loads::LoadSet;
use msk_muscle::path::PathSet;
use msk_so::cli::{Args as SoArgs, Config};
use msk_so::{load_model, Frames, SoError};

use crate::error::ScsoError;
use crate::evaluate::Workspace;
use crate::geometry::{Axis, AxisFrame};
use crate::run::{run_trial, ScsoResult};
use crate::spec::StabilitySpec;
use crate::system::{ScsoSystem, DEFAULT_PENALTY};

/// Stability-constrained static optimization: every option of `msk-so`
/// (including `--setup` with its StaticOptimization analysis) plus the
/// stability options.
#[derive(Debug, Parser)]
#[command(name = "msk-scso", version)]
#[group(id = "ScsoArgs")]
pub struct Args {
    /// Static optimization's options (`msk-so --help`).
    #[command(flatten)]
    pub so: SoArgs,
    /// Treat every row as a static posture (speeds and accelerations zero,
    /// no splines).
    #[arg(long = "static")]
    pub static_frames: bool,
    /// Muscle stiffness coefficient q for all muscles.
    #[arg(long, default_value_t = 5.0)]
    pub q: f64,
    /// Per-muscle q: lines `<muscle> <q>` (`#` comments); others keep --q.
    #[arg(long)]
    pub q_file: Option<PathBuf>,
    /// Joints to stabilize (comma-separated; default: every joint a muscle
    /// crosses). A named joint no muscle crosses is refused.
    #[arg(long, value_delimiter = ',')]
    pub joints: Option<Vec<String>>,
    /// Joint-fixed axes (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "x,z")]
    pub axes: Vec<String>,
    /// Stability level: `VALUE` for all rows, or `JOINT_AXIS=VALUE` / `JOINT=VALUE`
    /// (repeatable).
    #[arg(long = "stability-level")]
    pub stability_level: Vec<String>,
    /// Frame of the joint-fixed axes: parent, child or ground.
    #[arg(long, default_value = "parent")]
    pub axis_frame: String,
    /// Skip plain SO's solve of every frame: faster, but the stability file's
    /// SO columns are NaN and no frame can reuse SO's solution.
    #[arg(long)]
    pub no_so_reference: bool,
}

/// Read a q file: `<muscle> <q>` per line.
pub fn read_q_file(path: &Path) -> Result<Vec<(String, f64)>, ScsoError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ScsoError::Usage(format!("{}: cannot read: {e}", path.display())))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut it = line
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|s| !s.is_empty());
        let (Some(name), Some(v), None) = (it.next(), it.next(), it.next()) else {
            return Err(ScsoError::Usage(format!(
                "{}:{}: expected `<muscle> <q>`, found {line:?}",
                path.display(),
                i + 1
            )));
        };
        let q: f64 = v
            .parse()
            .ok()
            .filter(|q: &f64| q.is_finite() && *q >= 0.0)
            .ok_or_else(|| {
                ScsoError::Usage(format!(
                    "{}:{}: q {v:?} is not a non-negative number",
                    path.display(),
                    i + 1
                ))
            })?;
        out.push((name.to_string(), q));
    }
    Ok(out)
}

fn parse_levels(args: &[String]) -> Result<(f64, Vec<(String, f64)>), ScsoError> {
    let mut all = 0.0;
    let mut named = Vec::new();
    for a in args {
        let (name, v) = match a.split_once('=') {
            Some((n, v)) => (Some(n.to_string()), v),
            None => (None, a.as_str()),
        };
        let v: f64 = v
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| {
                ScsoError::Usage(format!("--stability-level {a:?}: expected a number"))
            })?;
        match name {
            Some(n) => named.push((n, v)),
            None => all = v,
        }
    }
    Ok((all, named))
}

/// Everything read and checked, ready to run.
pub struct Prepared {
    /// The model (forces merged with the actuator files).
    pub model: msk_model::Model,
    /// External loads.
    pub loads: LoadSet,
    /// The frames.
    pub frames: Frames,
    /// Static optimization's settings (setup file and flags merged).
    pub config: Config,
    /// Stability rows, levels and stiffness coefficients.
    pub spec: StabilitySpec,
    /// Notes for the user.
    pub warnings: Vec<String>,
    /// Whether plain SO is solved at every frame too (`--no-so-reference` off).
    pub so_reference: bool,
}

fn so_error(e: SoError) -> ScsoError {
    match e {
        SoError::Problem(m) => ScsoError::Usage(m),
        e => ScsoError::So(e),
    }
}

/// Read and check the inputs.
pub fn prepare(args: &Args) -> Result<Prepared, ScsoError> {
    let config = msk_so::cli::config(&args.so).map_err(so_error)?;
    if let Some(mu) = config.options.barrier_mu {
        return Err(ScsoError::Usage(format!(
            "--barrier-mu {mu} / --match-ipopt: msk-scso reports exact optima only; \
             expected neither flag"
        )));
    }
    let prefix = config.prefix.as_deref().unwrap_or("scso");
    let mut names = msk_so::cli::OUTPUT_NAMES.to_vec();
    names.extend(["SCSO_stability.sto", "SO_activation.sto"]);
    msk_so::cli::check_outputs(&config, &args.so.out_dir, prefix, &names).map_err(so_error)?;
    let loaded = load_model(&config.model, &config.actuators, config.replace_force_set)?;
    let model = loaded.model;
    let axes: Vec<Axis> = args
        .axes
        .iter()
        .map(|s| {
            Axis::parse(s)
                .ok_or_else(|| ScsoError::Usage(format!("--axes: {s:?} is not x, y or z")))
        })
        .collect::<Result<_, _>>()?;
    let axis_frame = match args.axis_frame.as_str() {
        "parent" => AxisFrame::Parent,
        "child" => AxisFrame::Child,
        "ground" => AxisFrame::Ground,
        s => {
            return Err(ScsoError::Usage(format!(
                "--axis-frame {s:?}: expected parent, child or ground"
            )))
        }
    };
    if !(args.q.is_finite() && args.q >= 0.0) {
        return Err(ScsoError::Usage(format!(
            "--q {}: expected a number >= 0",
            args.q
        )));
    }
    let (level, named) = parse_levels(&args.stability_level)?;
    let acts = msk_so::actuators(&model)?;
    let paths = PathSet::new(&model)?;
    let mut spec = StabilitySpec::new(
        &model,
        &paths,
        args.joints.as_deref(),
        &axes,
        level,
        args.q,
        acts.len(),
    )?;
    spec.set_levels(&named)?;
    spec.axis_frame = axis_frame;
    if let Some(path) = &args.q_file {
        for (name, q) in read_q_file(path)? {
            let i = acts.iter().position(|a| a.name == name).ok_or_else(|| {
                ScsoError::Usage(format!(
                    "{}: {name:?} is not an actuator of the model",
                    path.display()
                ))
            })?;
            spec.q[i] = q;
        }
    }
    let frames = if args.static_frames {
        msk_mechanics::motion::static_frames(&model, &config.coordinates, config.states.time_range)?
    } else {
        let table = msk_formats::read_storage(&config.coordinates)?;
        if let (Some(r), Some(&a), Some(&b)) = (
            config.states.time_range,
            table.time.first(),
            table.time.last(),
        ) {
            if let Some(w) = msk_mechanics::motion::window_warning(&config.coordinates, r, [a, b]) {
                eprintln!("msk-scso: warning: {w}");
            }
        }
        msk_so::frames(&model, &table, &config.coordinates, &config.states)?
    };
    // Only the load rows the frames need are splined.
    let window = frames
        .time
        .first()
        .zip(frames.time.last())
        .map(|(&a, &b)| [a, b]);
    let loads = match (&config.external_loads, window) {
        (Some(p), Some(w)) => LoadSet::read_for_window(&model, p, w)?,
        (Some(p), None) => LoadSet::read(&model, p)?,
        (None, _) => LoadSet::default(),
    };
    Ok(Prepared {
        model,
        loads,
        frames,
        config,
        spec,
        warnings: loaded.warnings,
        so_reference: !args.no_so_reference,
    })
}

/// The problems of a prepared trial.
pub fn system(p: &Prepared) -> Result<ScsoSystem<'_>, ScsoError> {
    ScsoSystem::new(
        &p.model,
        p.loads.clone(),
        p.config.options,
        |_, _| Ok(p.spec.clone()),
        DEFAULT_PENALTY,
    )
}

/// Run a prepared trial.
pub fn run(p: &Prepared) -> Result<ScsoResult, ScsoError> {
    run_with(p, true)
}

/// Run a prepared trial; `reuse_stable_so` as [`Workspace::reuse_stable_so`]
/// (false: every frame through the SCSO solver, for tests of the solver).
pub fn run_with(p: &Prepared, reuse_stable_so: bool) -> Result<ScsoResult, ScsoError> {
    let system = system(p)?;
    let mut ws = Workspace::new(&system, p.config.options.solver, p.config.options.penalty)?;
    ws.reuse_stable_so = reuse_stable_so;
    ws.so_reference = p.so_reference;
    run_trial(&system, &mut ws, &p.frames)
}

/// When stability rows are short in every infeasible frame, a sentence
/// naming them, the muscles that cross their joints and how to leave the
/// joints out: the usual cause is a joint that the model's muscles cross
/// but cannot stiffen enough (the psoas alone at the hips of a trunk model).
pub fn always_short_hint(
    p: &Prepared,
    infeasible: &[crate::run::InfeasibleFrame],
) -> Option<String> {
    let (first, rest) = infeasible.split_first()?;
    let always: Vec<&str> = first
        .2
        .iter()
        .map(|(r, _)| r.as_str())
        .filter(|r| {
            rest.iter()
                .all(|(_, _, rows)| rows.iter().any(|(x, _)| x == r))
        })
        .collect();
    if always.is_empty() {
        return None;
    }
    let paths = msk_muscle::path::PathSet::new(&p.model).ok()?;
    let mut joints: Vec<msk_model::model::JointIndex> = Vec::new();
    for row in &p.spec.rows {
        if always.contains(&row.name.as_str()) && !joints.contains(&row.joint) {
            joints.push(row.joint);
        }
    }
    let crossing: Vec<String> = joints
        .iter()
        .map(|&j| {
            let muscles = crate::spec::crossing_muscles(&p.model, &paths, j);
            let shown = muscles
                .iter()
                .take(6)
                .copied()
                .collect::<Vec<_>>()
                .join(", ");
            let more = muscles.len().saturating_sub(6);
            let more = if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            };
            format!(
                "{} by {} muscle(s): {shown}{more}",
                p.model.joints[j].name,
                muscles.len()
            )
        })
        .collect();
    let mut keep: Vec<&str> = Vec::new();
    for r in p.spec.rows.iter().filter(|r| !joints.contains(&r.joint)) {
        let name = p.model.joints[r.joint].name.as_str();
        if !keep.contains(&name) {
            keep.push(name);
        }
    }
    let suggestion = if keep.is_empty() {
        "lower --stability-level or raise --q".to_string()
    } else {
        format!("leave them out with --joints {}", keep.join(","))
    };
    Some(format!(
        "{} short in all {} infeasible frames: the muscles crossing these joints cannot \
         stiffen them enough ({}); {suggestion}",
        always.join(", "),
        infeasible.len(),
        crossing.join("; ")
    ))
}

/// Entry point of the binary.
pub fn main() -> ExitCode {
    let args = Args::parse();
    let prepared = match prepare(&args) {
        Ok(p) => p,
        Err(e) => return msk_cli::fail("msk-scso", Exit::BadInput, &e),
    };
    for w in &prepared.warnings {
        eprintln!("msk-scso: warning: {w}");
    }
    let mut result = match run(&prepared) {
        Ok(r) => r,
        Err(e) => return msk_cli::fail("msk-scso", e.exit(), &e),
    };
    let mut settings = prepared.config.settings();
    if args.static_frames {
        // Static postures are read as they are: no filter.
        settings.lowpass_hz = None;
    }
    result.record_settings(&settings);
    let out_dir = &args.so.out_dir;
    if let Err(e) = std::fs::create_dir_all(out_dir) {
        let e = format!("{}: cannot create: {e}", out_dir.display());
        return msk_cli::fail("msk-scso", Exit::Failure, &e);
    }
    let prefix = prepared.config.prefix.as_deref().unwrap_or("scso");
    match result.write(out_dir, prefix, prepared.config.precision) {
        Ok(paths) => {
            for p in paths {
                eprintln!("msk-scso: wrote {}", p.display());
            }
        }
        Err(e) => return msk_cli::fail("msk-scso", Exit::Failure, &e),
    }
    if prepared.so_reference {
        eprintln!(
            "msk-scso: {} frames; SO violated stability in {}",
            prepared.frames.len(),
            result.so_violating_frames
        );
    } else {
        eprintln!("msk-scso: {} frames (SO not solved)", prepared.frames.len());
    }
    let diagnostics = &result.scso.diagnostics;
    for (t, status, rows) in &result.infeasible {
        let mut list: Vec<String> = rows
            .iter()
            .map(|(r, d)| format!("{r} short by {d:.6} N m"))
            .collect();
        if *status == crate::evaluate::ScsoStatus::EquilibriumInfeasible {
            // Equilibrium itself failed: name what the actuators could not
            // supply (the diagnostics' unbalanced_<coordinate> columns), as
            // msk-so does, before the stability rows left short.
            let mut unbalanced = Vec::new();
            if let Some(i) = diagnostics.time.iter().position(|x| x == t) {
                let row = diagnostics.row(i);
                for (label, v) in diagnostics.labels.iter().zip(row) {
                    if let Some(c) = label.strip_prefix("unbalanced_") {
                        if v.abs() > 1e-6 {
                            unbalanced.push(format!("unbalanced {c} by {v:.4}"));
                        }
                    }
                }
            }
            list.splice(0..0, unbalanced);
        }
        if list.is_empty() {
            list.push("no detail from the solver".into());
        }
        eprintln!("msk-scso: t = {t}: {status:?}: {}", list.join(", "));
    }
    if let Some(hint) = always_short_hint(&prepared, &result.infeasible) {
        eprintln!("msk-scso: {hint}");
    }
    if !result.infeasible.is_empty() && !args.so.allow_infeasible {
        return msk_cli::infeasible("msk-scso", result.infeasible.len());
    }
    ExitCode::SUCCESS
}
