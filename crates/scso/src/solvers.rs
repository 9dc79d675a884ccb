//! Which solver takes SCSO's problems, and where it starts.
//!
//! For p = 2 the SCSO and relaxed problems go to msk-so's dual active-set
//! solver when it takes them (inequality rows, penalized slacks), warm
//! started ([`WarmStart`]); with `--solver dual` and an msk-so that does
//! not take them, to [`crate::dual_box::BoxDual`]; otherwise, or when the
//! user chose the interior point, to the structured interior point (also
//! the relaxed problem's second try after a dual solver); clarabel for
//! other p and as the relaxed problem's last resort.

use msk_so::{
    ClarabelSolver, DualActiveSet, DualSettings, Factorization, IpmSettings, Problem, Solver,
    SolverChoice, StructuredIpm, VarKind,
};

use crate::dual_box::BoxDual;
use crate::error::ScsoError;

/// Where a frame's SCSO solve starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WarmStart {
    /// From SO's multipliers of the same frame (stability multipliers 0)
    /// when SO was solved there; otherwise from the previous frame.
    #[default]
    So,
    /// From the SCSO solver's own previous frame.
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

/// The dual solver for `problem`: msk-so's for equality rows alone (the
/// default where it applies); with inequality rows or slacks only when the
/// user chose the dual solver, and then [`BoxDual`], exact on them
/// (msk-so's dual takes inequality rows as equalities with a lightly
/// weighted slack, whose error grows with the slack: 9.5e-5 in the
/// activations of the trunk fixture with every row at level -1e6).
fn dual(problem: &Problem, choice: SolverChoice) -> Option<Box<dyn Solver>> {
    if !wants_dual(choice) || problem.exponent != 2.0 {
        return None;
    }
    let plain =
        problem.ineq_rows.is_empty() && problem.vars.iter().all(|v| v.kind != VarKind::Slack);
    if plain {
        return DualActiveSet::new(problem, DualSettings::default())
            .ok()
            .map(|d| Box::new(d) as Box<dyn Solver>);
    }
    // Opt-in only: on gait2392 it solves the stable frames in 4 to 9
    // iterations from SO's multipliers, exactly, but stability-infeasible
    // frames (multipliers at their cap) exhaust it and go on to the
    // interior point, and on the cyclist it needs 28 to 37 iterations of a
    // dense 129-row factorization for the relaxed problem.
    if choice != SolverChoice::Dual {
        return None;
    }
    BoxDual::new(problem)
        .ok()
        .map(|d| Box::new(d) as Box<dyn Solver>)
}

/// The solver of the SCSO problem (no fallback: the relaxed problem is
/// the fallback).
pub(crate) fn scso_solver(
    problem: &Problem,
    choice: SolverChoice,
) -> Result<Box<dyn Solver>, ScsoError> {
    if let Some(d) = dual(problem, choice) {
        return Ok(d);
    }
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
    let mut out = Vec::new();
    if let Some(d) = dual(problem, choice) {
        out.push(d);
    }
    if choice != SolverChoice::Clarabel && problem.exponent == 2.0 {
        out.push(Box::new(StructuredIpm::new(problem, RELAXED_IPM)?));
    }
    Ok(out)
}
