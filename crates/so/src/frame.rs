//! One frame end to end: solve, and when the actuators cannot balance the
//! equations of motion, solve the least-violating problem instead and say
//! which rows are violated and by how much.

use crate::clarabel_qp::ClarabelSolver;
use crate::dual::{DualActiveSet, DualSettings};
use crate::error::SoError;
use crate::ipm::{Factorization, IpmSettings, StructuredIpm};
use crate::problem::{FrameData, Problem, Solution, Solver, SolverStatus, VarKind};

/// Which solver handles the frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolverChoice {
    /// For p = 2 the dual active-set solver where it applies (equality
    /// rows, activations and free variables) and the structured interior
    /// point otherwise; clarabel for other p.
    #[default]
    Auto,
    /// Always clarabel.
    Clarabel,
    /// Always the structured interior point (p = 2 only).
    Structured,
    /// The structured interior point with a dense factorization in the
    /// rows' own order: the baseline the benchmarks compare against.
    StructuredDense,
    /// The dual active-set solver (p = 2, no inequality rows or slacks),
    /// warm-started from the previous frame.
    Dual,
}

impl SolverChoice {
    /// Whether this choice solves `problem` with the dual active set.
    /// `Auto` keeps problems with inequality rows (scso's) on the interior
    /// point; slacks are the dual solver's limit.
    fn is_dual(self, problem: &Problem) -> bool {
        let fits = problem.exponent == 2.0
            && problem.ineq_rows.is_empty()
            && problem.vars.iter().all(|v| v.kind != VarKind::Slack);
        self == Self::Dual || (self == Self::Auto && fits)
    }

    fn make(self, problem: &Problem) -> Result<Box<dyn Solver>, SoError> {
        let quadratic = problem.exponent == 2.0;
        let dual_fits = self.is_dual(problem);
        Ok(match self {
            Self::Auto if dual_fits => {
                Box::new(DualActiveSet::new(problem, DualSettings::default())?)
            }
            Self::Dual => Box::new(DualActiveSet::new(problem, DualSettings::default())?),
            Self::Clarabel => Box::new(ClarabelSolver::new(problem)?),
            Self::Auto if !quadratic => Box::new(ClarabelSolver::new(problem)?),
            _ => {
                let settings = IpmSettings {
                    factorization: if self == Self::StructuredDense {
                        Factorization::Dense
                    } else {
                        Factorization::Envelope
                    },
                    ..IpmSettings::default()
                };
                Box::new(StructuredIpm::new(problem, settings)?)
            }
        })
    }

    /// The choice for the least-violating problem (slacks on every row):
    /// the dual solver does not take slacks, the interior point does.
    fn for_relaxed(self) -> Self {
        match self {
            Self::Dual => Self::Structured,
            other => other,
        }
    }
}

/// The status column of the diagnostics file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameStatus {
    /// Optimal and feasible.
    Solved,
    /// No activations within bounds balance the equations of motion; the
    /// least-violating solution is reported.
    Infeasible,
    /// The solver failed even on the relaxed problem.
    Failed,
}

impl FrameStatus {
    /// Numeric code written to the diagnostics file (0 solved, 1
    /// infeasible, 2 failed).
    pub fn code(self) -> f64 {
        match self {
            Self::Solved => 0.0,
            Self::Infeasible => 1.0,
            Self::Failed => 2.0,
        }
    }
}

/// The result of one frame.
#[derive(Debug, Clone)]
pub struct FrameOutcome {
    /// Status.
    pub status: FrameStatus,
    /// Variables of the original problem and, for solved frames, their
    /// multipliers.
    pub solution: Solution,
    /// `b - A x` per equality row (the generalized force the actuators
    /// fail to supply).
    pub violation: Vec<f64>,
    /// `max |A x - b| / max(1, max |b|)`.
    pub residual: f64,
    /// Iterations, main and relaxed solves together.
    pub iterations: u32,
    /// How the main solver ended; anything but `Solved` means the
    /// least-violating problem was solved as well (a fallback).
    pub main_status: SolverStatus,
    /// Iterations of the main solver alone.
    pub main_iterations: u32,
}

impl FrameOutcome {
    /// Whether the frame needed the least-violating fallback solve.
    pub fn fell_back(&self) -> bool {
        self.main_status != SolverStatus::Solved
    }

    /// A zeroed outcome for `problem`.
    pub fn new(problem: &Problem) -> Self {
        Self {
            status: FrameStatus::Failed,
            solution: Solution::new(problem),
            violation: vec![0.0; problem.eq_rows.len()],
            residual: 0.0,
            iterations: 0,
            main_status: SolverStatus::Failed,
            main_iterations: 0,
        }
    }
}

/// Relative violation above which a relaxed solution counts as infeasible.
const FEASIBILITY_TOLERANCE: f64 = 1e-7;

/// Solves frames of one problem, with per-thread workspaces.
pub struct FrameSolver {
    problem: Problem,
    relaxed: Problem,
    choice: SolverChoice,
    main: Box<dyn Solver>,
    /// The interior point for the frames the dual solver stalls on.
    secondary: Option<Box<dyn Solver>>,
    dual: bool,
    fallback: Option<Box<dyn Solver>>,
    reference: Option<Box<dyn Solver>>,
    relaxed_frame: FrameData,
    relaxed_solution: Solution,
    n_eq_entries: usize,
}

impl FrameSolver {
    /// Prepare for `problem`; `penalty` is the cost per unit of violation
    /// in the least-violating problem (1e6 is far above any activation
    /// multiplier of a musculoskeletal model).
    pub fn new(problem: &Problem, choice: SolverChoice, penalty: f64) -> Result<Self, SoError> {
        let (relaxed, first) = problem.relaxed(penalty)?;
        let mut relaxed_frame = relaxed.frame();
        let n_eq_entries = problem.eq.rowval.len();
        for k in 0..problem.eq_rows.len() {
            // Slack entries were declared after the original ones, in pairs.
            relaxed_frame.eq[n_eq_entries + 2 * k] = 1.0;
            relaxed_frame.eq[n_eq_entries + 2 * k + 1] = -1.0;
        }
        debug_assert_eq!(first, problem.n());
        Ok(Self {
            main: choice.make(problem)?,
            relaxed_solution: Solution::new(&relaxed),
            problem: problem.clone(),
            relaxed,
            choice,
            secondary: None,
            dual: choice.is_dual(problem),
            fallback: None,
            reference: None,
            relaxed_frame,
            n_eq_entries,
        })
    }

    /// The problem solved.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// Forget the warm start: the next frame starts cold. Every solver
    /// is reset, the fallbacks too, so that nothing a thread solved before
    /// (in another chunk of frames) shapes the next result.
    pub fn reset(&mut self) {
        self.main.reset();
        for s in [&mut self.secondary, &mut self.fallback, &mut self.reference]
            .into_iter()
            .flatten()
        {
            s.reset();
        }
    }

    /// Start the next frame's solve from these multipliers (see
    /// [`Solver::warm_start`]).
    pub fn warm_start(&mut self, y: &[f64], v: &[f64]) {
        self.main.warm_start(y, v);
    }

    /// Solve one frame into `out`.
    pub fn solve(&mut self, frame: &FrameData, out: &mut FrameOutcome) -> Result<(), SoError> {
        self.main.solve(frame, &mut out.solution)?;
        if self.dual && out.solution.status == SolverStatus::MaxIterations {
            // A safeguard: should the dual solver stall (none of the
            // benchmark frames does since its flat-row search), the
            // interior point solves the frame, and its multipliers
            // restart the dual solver on the next frame.
            if self.secondary.is_none() {
                self.secondary = Some(SolverChoice::Structured.make(&self.problem)?);
            }
            let dual_iterations = out.solution.iterations;
            if let Some(s) = self.secondary.as_mut() {
                s.solve(frame, &mut out.solution)?;
            }
            out.solution.iterations += dual_iterations;
            if out.solution.status == SolverStatus::Solved {
                self.main.warm_start(&out.solution.y, &out.solution.v);
            }
        }
        out.iterations = out.solution.iterations;
        out.main_status = out.solution.status;
        out.main_iterations = out.solution.iterations;
        let b_scale = frame.b.iter().fold(1.0f64, |a, b| a.max(b.abs()));
        if out.solution.status == SolverStatus::Solved {
            out.residual = self.violation(frame, &out.solution.x[..], &mut out.violation) / b_scale;
            out.status = FrameStatus::Solved;
            return Ok(());
        }
        if self.fallback.is_none() {
            // The least-violating problem (an exact penalty, costs of very
            // different sizes, often degenerate) goes to the main solver's
            // kind first, as infeasible frames come in runs and clarabel
            // costs several times more; clarabel's homogeneous embedding
            // takes the frames the structured solver does not finish.
            self.fallback = Some(self.choice.for_relaxed().make(&self.relaxed)?);
        }
        let rf = &mut self.relaxed_frame;
        rf.eq[..self.n_eq_entries].copy_from_slice(&frame.eq);
        rf.b.copy_from_slice(&frame.b);
        rf.ineq.copy_from_slice(&frame.ineq);
        rf.h.copy_from_slice(&frame.h);
        if let Some(f) = self.fallback.as_mut() {
            f.solve(&self.relaxed_frame, &mut self.relaxed_solution)?;
        }
        out.iterations += self.relaxed_solution.iterations;
        let structured = !matches!(self.choice, SolverChoice::Clarabel)
            && (self.choice != SolverChoice::Auto || self.problem.exponent == 2.0);
        if self.relaxed_solution.status != SolverStatus::Solved && structured {
            if self.reference.is_none() {
                self.reference = Some(SolverChoice::Clarabel.make(&self.relaxed)?);
            }
            if let Some(f) = self.reference.as_mut() {
                f.solve(&self.relaxed_frame, &mut self.relaxed_solution)?;
            }
            out.iterations += self.relaxed_solution.iterations;
        }
        let rs = &self.relaxed_solution;
        let n = self.problem.n();
        out.solution.x.copy_from_slice(&rs.x[..n]);
        out.solution.y.copy_from_slice(&rs.y);
        out.solution.v.copy_from_slice(&rs.v);
        out.solution.z_lower.copy_from_slice(&rs.z_lower[..n]);
        out.solution.z_upper.copy_from_slice(&rs.z_upper[..n]);
        out.solution.status = rs.status;
        let x = std::mem::take(&mut out.solution.x);
        let worst = self.violation(frame, &x, &mut out.violation);
        out.solution.x = x;
        out.residual = worst / b_scale;
        out.status = if rs.status != SolverStatus::Solved {
            FrameStatus::Failed
        } else if out.residual > FEASIBILITY_TOLERANCE {
            FrameStatus::Infeasible
        } else {
            FrameStatus::Solved
        };
        Ok(())
    }

    /// `b - A x` into `out`; returns its largest magnitude.
    fn violation(&self, frame: &FrameData, x: &[f64], out: &mut [f64]) -> f64 {
        self.problem.eq_product(frame, x, out);
        let mut worst: f64 = 0.0;
        for (v, b) in out.iter_mut().zip(&frame.b) {
            *v = b - *v;
            worst = worst.max(v.abs());
        }
        worst
    }
}
