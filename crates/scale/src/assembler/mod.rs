//! The static-pose solve as OpenSim's MarkerPlacer runs it:
//! `InverseKinematicsSolver::assemble`, i.e. Simbody's `Assembler`.
//!
//! What OpenSim sets up (MarkerPlacer.cpp, AssemblySolver.cpp,
//! InverseKinematicsSolver.cpp, Simbody Assembler.cpp):
//!
//! - the start is the model's default pose (`initSystem`; the coordinate
//!   file only feeds `from_file` coordinate tasks, evaluated at the start
//!   of the time range), and the coordinate tasks of `default_value` hold
//!   the coordinates there;
//! - the problem ([`problem`]): the free q, the goal (markers and
//!   coordinate tasks), the constraint errors of the locked and
//!   prescribed coordinates and the enforced couplers, the ranges of the
//!   clamped coordinates as bounds;
//! - `Optimizer(BestAvailable)` picks IPOPT ([`crate::ipopt`]) when
//!   there are constraint errors, else L-BFGS-B ([`crate::lbfgsb`]) if
//!   any free q is bounded, else L-BFGS ([`crate::lbfgs`]); history 50,
//!   convergence tolerance the AssemblySolver's accuracy 1e-4 and
//!   constraint tolerance a tenth of it (Simbody's own default accuracy
//!   would be 1e-3).
//!
//! `Assembler::assemble` returns a start whose errors are within the
//! tolerance and whose goal is already below the squared tolerance
//! untouched, undoes a result worse than a feasible start, and fails when
//! the constraint errors end above the tolerance; all three are kept.
//!
//! The default pose: the coordinates' defaults with each enforced
//! coupler's dependent set from its independent (OpenSim assembles the
//! default state with IPOPT at accuracy 1e-9; when the defaults already
//! satisfy the couplers, as in the models of `../shared/reference`, both
//! are the defaults).
//!
//! Weld and point constraints are declined with [`Declined`]; the caller
//! then solves the exact optimum instead.

mod problem;

use nalgebra::Vector3;

use msk_ik::tasks::{Target, Tasks};
use msk_model::model::{CoordIndex, Model};

use crate::ipopt::{self, IterLog};
use crate::lbfgs;
use crate::lbfgsb::{self, Options, Report};
use problem::Problem;

/// OpenSim's AssemblySolver accuracy (`_accuracy = 1e-4`), used as the
/// L-BFGS-B convergence tolerance.
pub const OPENSIM_ACCURACY: f64 = 1e-4;

/// Why a model cannot be assembled the way OpenSim's assembler does.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Declined(pub String);

/// Which optimizer the assembler ran, and how it ended.
#[derive(Debug, Clone)]
pub enum AssemblyRun {
    /// The start already met the tolerances and was returned untouched.
    Untouched,
    /// L-BFGS-B or L-BFGS (no constraint errors).
    QuasiNewton(Report),
    /// IPOPT (constraint errors).
    InteriorPoint(IpoptRun),
}

/// How the interior-point solve ended.
#[derive(Debug, Clone)]
pub struct IpoptRun {
    /// IPOPT's status.
    pub status: ipopt::Status,
    /// Iterations taken.
    pub iterations: usize,
    /// The iteration summary, as IPOPT prints it.
    pub log: Vec<IterLog>,
    /// Free q (all coordinates but the locked ones with a coordinate task).
    pub free: usize,
    /// Constraint errors.
    pub constraints: usize,
}

/// The assembled pose.
#[derive(Debug, Clone)]
pub struct Assembled {
    /// One value per coordinate.
    pub q: Vec<f64>,
    /// The assembler's goal at `q`.
    pub goal: f64,
    /// How the optimizer ended.
    pub run: AssemblyRun,
}

/// The default pose: defaults, couplers' dependents from their
/// independents (in the couplers' evaluation order).
pub fn default_pose(model: &Model) -> Result<Vec<f64>, Declined> {
    let mut q: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
    let couplers =
        msk_model::coupler::enforced_couplers(model).map_err(|e| Declined(e.to_string()))?;
    for c in &couplers {
        q[c.dependent] = c.scale * c.function.value(q[c.independent]);
    }
    Ok(q)
}

/// Assemble `model` onto the marker observations `frame` (the trial's
/// columns, metres, NaN = missing) from the default pose, with the
/// coordinate goals of `tasks` evaluated at time `t`, stopping where
/// Simbody's Assembler stops for `accuracy`. `held` are the locked
/// coordinates that have a coordinate task (locked out of the problem).
pub fn assemble(
    model: &Model,
    tasks: &Tasks,
    frame: &[Vector3<f64>],
    t: f64,
    accuracy: f64,
    held: &[CoordIndex],
) -> Result<Assembled, Declined> {
    let start = default_pose(model)?;
    assemble_from(model, tasks, frame, t, accuracy, held, &start)
}

/// [`assemble`] from the pose `start` (one value per coordinate), as
/// `Assembler::assemble` from the state it is given.
pub fn assemble_from(
    model: &Model,
    tasks: &Tasks,
    frame: &[Vector3<f64>],
    t: f64,
    accuracy: f64,
    held: &[CoordIndex],
    start: &[f64],
) -> Result<Assembled, Declined> {
    let mut spline_values = vec![0.0; tasks.splines.as_ref().map_or(0, |s| s.len())];
    if let Some(s) = &tasks.splines {
        s.eval_into(t, 0, &mut spline_values);
    }
    let targets = tasks
        .coordinates
        .iter()
        .map(|c| match c.target {
            Target::Constant(v) => v,
            Target::Spline(i) => spline_values[i],
        })
        .collect();
    let mut problem = Problem::new(model, tasks, frame, targets, held, start, t)?;
    let x0 = problem.free_values(start);
    let (lower, upper) = problem.bounds();
    let m = problem.rows.len();
    let mut g = vec![0.0; x0.len()];
    let initial = lbfgsb::Objective::evaluate(&mut problem, &x0, &mut g);
    let initial_error = problem.error_norm(&x0);
    let tolerance = accuracy / 10.0;
    if initial_error <= tolerance && initial <= tolerance * tolerance {
        return Ok(Assembled {
            q: start.to_vec(),
            goal: initial,
            run: AssemblyRun::Untouched,
        });
    }
    let mut x = x0.clone();
    let run = if m > 0 {
        let out = ipopt::solve(
            &mut problem,
            &x0,
            &lower,
            &upper,
            m,
            &ipopt::Options::assembler(accuracy),
        )
        .map_err(|e| Declined(format!("the interior-point replay stopped: {e}")))?;
        // A failed status throws in SimTKmath, and the Assembler keeps the
        // point if its errors are within the tolerance anyway; the checks
        // below are the same.
        x.clone_from(&out.x);
        AssemblyRun::InteriorPoint(IpoptRun {
            status: out.status,
            iterations: out.iterations,
            log: out.log,
            free: x0.len(),
            constraints: m,
        })
    } else {
        let options = Options {
            pgtol: accuracy,
            ..Options::default()
        };
        let bounded = lower.iter().chain(&upper).any(|v| v.is_finite());
        AssemblyRun::QuasiNewton(if bounded {
            lbfgsb::minimize(&mut problem, &mut x, &lower, &upper, &options)
        } else {
            lbfgs::minimize(&mut problem, &mut x, &options)
        })
    };
    let mut value = lbfgsb::Objective::evaluate(&mut problem, &x, &mut g);
    let mut error = problem.error_norm(&x);
    // A result worse than a feasible start is undone ...
    if initial_error <= tolerance && value > initial {
        x = x0;
        value = initial;
        error = initial_error;
    }
    // ... and errors above the tolerance are a failure.
    if error > tolerance {
        return Err(Declined(format!(
            "the assembly ends with constraint error {error:e} above the tolerance {tolerance:e}"
        )));
    }
    Ok(Assembled {
        q: problem.full_pose(&x),
        goal: value,
        run,
    })
}

#[cfg(test)]
mod tests;
