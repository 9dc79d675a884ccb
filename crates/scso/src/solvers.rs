//! Which solver takes SCSO's problems, and where it starts.
//!
//! For p = 2, unless the user chose the interior point or clarabel, a
//! frame goes to msk-so's dual solver with the stability multipliers
//! bounded ([`crate::active_set`]), warm started ([`WarmStart`]); when it does
//! not finish (or was not chosen), the relaxed problem to the structured
//! interior point, and the SCSO problem's check to it too; clarabel for
//! other p and as the relaxed problem's last resort.

use msk_so::{
    ClarabelSolver, Factorization, IpmSettings, Problem, Solver, SolverChoice, StructuredIpm,
};

use crate::active_set::StabilityActiveSet;
use crate::error::ScsoError;
use crate::system::ScsoSystem;

/// Where a frame's SCSO solve starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WarmStart {
    /// From SO's solution of the same frame (SO's multipliers, the
    /// stability ones 0) when SO was solved there; otherwise from the
    /// previous frame.
    So,
    /// From the solver's own previous frame (its multipliers, and with
    /// them which stability rows are at 0, enforced or capped: these
    /// rarely change between frames; 4.2 / 16.1 factorizations per frame
    /// on gait2392 / the cyclist against 9.6 / 16.2 from SO's). A chunk's
    /// first frame starts from SO's solution.
    #[default]
    Previous,
}

/// The structured interior point for the SCSO problem, msk-so's tolerance
/// with fewer iterations: feasible frames of gait2392 converge in 12 to 19;
/// an infeasible one would spend all of msk-so's 60 before the relaxed
/// problem is tried.
const SCSO_IPM: IpmSettings = IpmSettings {
    tolerance: 1e-12,
    max_iterations: 30,
    factorization: Factorization::Envelope,
};

/// The structured interior point for the relaxed problem: msk-so's
/// settings (its penalized slacks start with multipliers at their cost;
/// an infeasible equilibrium stops it after a few short steps).
const RELAXED_IPM: IpmSettings = IpmSettings {
    tolerance: 1e-12,
    max_iterations: 60,
    factorization: Factorization::Envelope,
};

/// Whether `choice` asks for the dual active-set solver where it applies.
fn wants_dual(choice: SolverChoice) -> bool {
    matches!(choice, SolverChoice::Auto | SolverChoice::Dual)
}

/// msk-so's dual solver with bounded stability multipliers
/// ([`crate::active_set`]) for p = 2 when the dual solver is wanted and
/// takes SO's problem (no slack variables of its own).
pub(crate) fn active_set(
    system: &ScsoSystem<'_>,
    choice: SolverChoice,
) -> Option<StabilityActiveSet> {
    if !wants_dual(choice) || system.scso.exponent != 2.0 || system.spec.rows.is_empty() {
        return None;
    }
    StabilityActiveSet::new(system).ok()
}

/// The solver of the SCSO problem (no fallback: the relaxed problem is
/// the fallback).
pub(crate) fn scso_solver(
    problem: &Problem,
    choice: SolverChoice,
) -> Result<Box<dyn Solver>, ScsoError> {
    Ok(
        if choice != SolverChoice::Clarabel && problem.exponent == 2.0 {
            Box::new(StructuredIpm::new(problem, SCSO_IPM)?)
        } else {
            Box::new(ClarabelSolver::new(problem)?)
        },
    )
}

/// The solvers of the relaxed problem, in the order to try them (empty:
/// clarabel alone): the dual solver when one takes the problem, then the
/// structured interior point (a stability-infeasible frame, multipliers at
/// their cap, can take the dual more iterations than it is allowed).
pub(crate) fn relaxed_solver(
    problem: &Problem,
    choice: SolverChoice,
) -> Result<Vec<Box<dyn Solver>>, ScsoError> {
    let mut out: Vec<Box<dyn Solver>> = Vec::new();
    if choice != SolverChoice::Clarabel && problem.exponent == 2.0 {
        out.push(Box::new(StructuredIpm::new(problem, RELAXED_IPM)?));
    }
    Ok(out)
}
