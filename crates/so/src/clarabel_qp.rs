//! The reference solver: clarabel, with the problem stacked once and only
//! values updated per frame (`update_A`, `update_b`).
//!
//! Cone layout of the rows of clarabel's `A x + s = b`:
//! `[zero(A_eq), nonneg(G, -x >= -lower, x <= upper, |a| <= t for p = 1),
//! power cones (t, 1, a) for p != 1, 2]`. For p != 2 every activation gets an
//! epigraph variable `t >= |a|^p` and the cost becomes `sum w t`:
//! `(t, 1, a)` lies in clarabel's power cone with alpha = 1/p exactly when
//! `t^(1/p) >= |a|`.

// Index loops mirror the algebra (several arrays share an index).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus as CS,
    SupportedConeT,
};

use crate::error::SoError;
use crate::problem::{FrameData, Problem, Solution, Solver, SolverStatus, VarKind};

/// Where a stored value of the stacked matrix or right-hand side comes from.
#[derive(Debug, Clone, Copy)]
enum Src {
    Eq(usize),
    Ineq(usize),
    Const(f64),
}

/// Row block offsets and what each dual means.
#[derive(Debug, Clone)]
struct Layout {
    m_eq: usize,
    m_ineq: usize,
    lower_rows: Vec<(usize, usize)>,
    upper_rows: Vec<(usize, usize)>,
}

/// Clarabel behind the [`Solver`] trait.
pub struct ClarabelSolver {
    n: usize,
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    a_src: Vec<Src>,
    b: Vec<f64>,
    b_src: Vec<Src>,
    cones: Vec<SupportedConeT<f64>>,
    layout: Layout,
    settings: DefaultSettings<f64>,
    solver: Option<DefaultSolver<f64>>,
}

/// Settings used for every solve: tight tolerances; presolve off so that
/// `update_*` stays allowed.
fn settings(tol: f64) -> Result<DefaultSettings<f64>, SoError> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(tol)
        .tol_gap_rel(tol)
        .tol_feas(tol)
        .max_iter(200)
        .presolve_enable(false)
        .direct_solve_method("qdldl".to_string())
        .build()
        .map_err(|e| SoError::Solver(format!("clarabel settings: {e}")))
}

impl ClarabelSolver {
    /// Stack `problem` for clarabel (tolerance 1e-12).
    pub fn new(problem: &Problem) -> Result<Self, SoError> {
        Self::with_tolerance(problem, 1e-12)
    }

    /// Stack `problem` with a given feasibility and gap tolerance.
    pub fn with_tolerance(problem: &Problem, tol: f64) -> Result<Self, SoError> {
        let n = problem.n();
        let pexp = problem.exponent;
        let quadratic = pexp == 2.0;
        let act: Vec<usize> = (0..n)
            .filter(|&j| problem.vars[j].kind == VarKind::Activation)
            .collect();
        let n_t = if quadratic { 0 } else { act.len() };
        let nv = n + n_t;
        let m_eq = problem.eq_rows.len();
        let m_ineq = problem.ineq_rows.len();

        // Columns as (row, source) lists; rows numbered block by block.
        let mut cols: Vec<Vec<(usize, Src)>> = vec![Vec::new(); nv];
        let mut b_src: Vec<Src> = (0..m_eq).map(Src::Eq).collect();
        for j in 0..n {
            for (r, e) in problem.eq.column(j) {
                cols[j].push((r, Src::Eq(e)));
            }
            for (r, e) in problem.ineq.column(j) {
                cols[j].push((m_eq + r, Src::Ineq(e)));
            }
        }
        b_src.extend((0..m_ineq).map(Src::Ineq));
        let mut lower_rows = Vec::new();
        let mut upper_rows = Vec::new();
        for (j, v) in problem.vars.iter().enumerate() {
            if v.lower.is_finite() {
                lower_rows.push((j, b_src.len()));
                cols[j].push((b_src.len(), Src::Const(-1.0)));
                b_src.push(Src::Const(-v.lower));
            }
            if v.upper.is_finite() {
                upper_rows.push((j, b_src.len()));
                cols[j].push((b_src.len(), Src::Const(1.0)));
                b_src.push(Src::Const(v.upper));
            }
        }
        let mut q = vec![0.0; nv];
        let mut pdiag = vec![0.0; nv];
        for (j, v) in problem.vars.iter().enumerate() {
            match v.kind {
                VarKind::Activation if quadratic => pdiag[j] = 2.0 * v.cost,
                VarKind::Slack => q[j] = v.cost,
                _ => {}
            }
        }
        for (k, &j) in act.iter().enumerate() {
            if !quadratic {
                q[n + k] = problem.vars[j].cost;
            }
        }
        if pexp == 1.0 {
            // |a| <= t as a - t <= 0 and -a - t <= 0.
            for (k, &j) in act.iter().enumerate() {
                for sign in [1.0, -1.0] {
                    let r = b_src.len();
                    cols[j].push((r, Src::Const(sign)));
                    cols[n + k].push((r, Src::Const(-1.0)));
                    b_src.push(Src::Const(0.0));
                }
            }
        }
        let nonneg = b_src.len() - m_eq;
        let mut cones = vec![
            SupportedConeT::ZeroConeT(m_eq),
            SupportedConeT::NonnegativeConeT(nonneg),
        ];
        if !quadratic && pexp != 1.0 {
            for (k, &j) in act.iter().enumerate() {
                let r = b_src.len();
                cols[n + k].push((r, Src::Const(-1.0)));
                cols[j].push((r + 2, Src::Const(-1.0)));
                b_src.extend([Src::Const(0.0), Src::Const(1.0), Src::Const(0.0)]);
                cones.push(SupportedConeT::PowerConeT(1.0 / pexp));
            }
        }
        let m = b_src.len();
        let mut colptr = Vec::with_capacity(nv + 1);
        let mut rowval = Vec::new();
        let mut a_src = Vec::new();
        colptr.push(0);
        for c in &mut cols {
            c.sort_by_key(|&(r, _)| r);
            for &(r, s) in c.iter() {
                rowval.push(r);
                a_src.push(s);
            }
            colptr.push(rowval.len());
        }
        let nnz = rowval.len();
        let a = CscMatrix::new(m, nv, colptr, rowval, vec![0.0; nnz]);
        let pdi: Vec<usize> = (0..nv).filter(|&j| pdiag[j] != 0.0).collect();
        let mut pcol = vec![0; nv + 1];
        for &j in &pdi {
            pcol[j + 1] = 1;
        }
        for j in 0..nv {
            pcol[j + 1] += pcol[j];
        }
        let p = CscMatrix::new(
            nv,
            nv,
            pcol,
            pdi.clone(),
            pdi.iter().map(|&j| pdiag[j]).collect(),
        );
        Ok(Self {
            n,
            p,
            q,
            a,
            a_src,
            b: vec![0.0; m],
            b_src,
            cones,
            layout: Layout {
                m_eq,
                m_ineq,
                lower_rows,
                upper_rows,
            },
            settings: settings(tol)?,
            solver: None,
        })
    }

    fn fill(&mut self, frame: &FrameData) {
        let val = |s: Src| match s {
            Src::Eq(e) => frame.eq[e],
            Src::Ineq(e) => frame.ineq[e],
            Src::Const(c) => c,
        };
        for (dst, &s) in self.a.nzval.iter_mut().zip(&self.a_src) {
            *dst = val(s);
        }
        for (dst, &s) in self.b.iter_mut().zip(&self.b_src) {
            *dst = match s {
                Src::Eq(r) => frame.b[r],
                Src::Ineq(r) => frame.h[r],
                Src::Const(c) => c,
            };
        }
    }
}

impl Solver for ClarabelSolver {
    /// Drop the set-up solver: the next solve sets clarabel up afresh from
    /// its own frame. An updated solver keeps the equilibration it computed
    /// from the frame it was set up with, so without this its results would
    /// depend on which frames a thread solved before (the thread count).
    fn reset(&mut self) {
        self.solver = None;
    }

    fn solve(&mut self, frame: &FrameData, out: &mut Solution) -> Result<(), SoError> {
        self.fill(frame);
        let upd =
            |e: clarabel::solver::DataUpdateError| SoError::Solver(format!("clarabel update: {e}"));
        match &mut self.solver {
            Some(s) => {
                s.update_A(&self.a.nzval).map_err(upd)?;
                s.update_b(&self.b).map_err(upd)?;
            }
            None => {
                let s = DefaultSolver::new(
                    &self.p,
                    &self.q,
                    &self.a,
                    &self.b,
                    &self.cones,
                    self.settings.clone(),
                )
                .map_err(|e| SoError::Solver(format!("clarabel setup: {e}")))?;
                self.solver = Some(s);
            }
        }
        let Some(s) = self.solver.as_mut() else {
            return Err(SoError::Solver("clarabel solver missing".into()));
        };
        s.solve();
        let sol = &s.solution;
        out.status = match sol.status {
            CS::Solved | CS::AlmostSolved => SolverStatus::Solved,
            CS::PrimalInfeasible | CS::AlmostPrimalInfeasible => SolverStatus::PrimalInfeasible,
            CS::MaxIterations | CS::MaxTime => SolverStatus::MaxIterations,
            _ => SolverStatus::Failed,
        };
        out.iterations = sol.iterations;
        out.x.copy_from_slice(&sol.x[..self.n]);
        let l = &self.layout;
        for (y, z) in out.y.iter_mut().zip(&sol.z[..l.m_eq]) {
            *y = -z;
        }
        out.v.copy_from_slice(&sol.z[l.m_eq..l.m_eq + l.m_ineq]);
        out.z_lower.fill(0.0);
        out.z_upper.fill(0.0);
        for &(j, r) in &l.lower_rows {
            out.z_lower[j] = sol.z[r];
        }
        for &(j, r) in &l.upper_rows {
            out.z_upper[j] = sol.z[r];
        }
        Ok(())
    }
}
