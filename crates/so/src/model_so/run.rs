//! Running a model's static optimization: one frame filled and solved
//! (with the barrier-point refinement when asked), the force file's row of
//! a frame, every frame of a trial in parallel with results that do not
//! depend on the number of threads, and the result tables.

use rayon::prelude::*;

use super::{ModelSo, SoWorkspace};
use crate::error::SoError;
use crate::frame::{FrameOutcome, FrameStatus};
use crate::output::SoTables;
use crate::problem::SolverStatus;
use msk_mechanics::motion::Frames;

/// Consecutive frames solved in order on one thread by [`ModelSo::run`],
/// each warm-started from the previous one (the first from scratch).
pub const FRAMES_PER_CHUNK: usize = 16;

/// Results of a run, frame-major.
#[derive(Debug, Clone)]
pub struct SoRun {
    /// Frame times.
    pub time: Vec<f64>,
    /// Activations, `n_actuators` per frame.
    pub activations: Vec<f64>,
    /// Forces `a * F_opt`.
    pub forces: Vec<f64>,
    /// The force file's rows ([`ModelSo::records`]' columns per frame).
    pub records: Vec<f64>,
    /// Per frame outcome.
    pub outcomes: Vec<FrameOutcome>,
}

impl SoRun {
    /// Frames that were not solved feasibly.
    pub fn infeasible(&self) -> impl Iterator<Item = (f64, &FrameOutcome)> {
        self.time
            .iter()
            .copied()
            .zip(&self.outcomes)
            .filter(|(_, o)| o.status != FrameStatus::Solved)
    }
}

impl ModelSo<'_> {
    /// Fill and solve one frame into `out`.
    pub fn solve_frame(
        &self,
        ws: &mut SoWorkspace,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        qddot: &[f64],
        out: &mut FrameOutcome,
    ) -> Result<(), SoError> {
        self.fill(ws, t, q, qdot, qddot)?;
        ws.solver.solve(&ws.frame, out)?;
        if let (Some(barrier), FrameStatus::Solved) = (ws.barrier.as_mut(), out.status) {
            // The exact optimum is the start; the barrier point is within
            // about mu / z of it.
            ws.start.copy_from_slice(&out.solution.x);
            barrier.solve(&ws.frame, &ws.start, &mut out.solution)?;
            out.iterations += out.solution.iterations;
            if out.solution.status != SolverStatus::Solved {
                // Keep the exact optimum's activations rather than a
                // half-converged iterate; the status says it failed.
                out.solution.x.copy_from_slice(&ws.start);
                out.status = FrameStatus::Failed;
            }
            let problem = self.system.problem();
            problem.eq_product(&ws.frame, &out.solution.x, &mut out.violation);
            let mut worst: f64 = 0.0;
            for (v, b) in out.violation.iter_mut().zip(&ws.frame.b) {
                *v = b - *v;
                worst = worst.max(v.abs());
            }
            let b_scale = ws.frame.b.iter().fold(1.0f64, |a, b| a.max(b.abs()));
            out.residual = worst / b_scale;
        }
        Ok(())
    }

    /// The force file's row ([`ModelSo::records`]) of the frame last
    /// filled into `ws`, at time `t`, with these actuator forces.
    pub fn record_row(
        &self,
        ws: &mut SoWorkspace,
        t: f64,
        actuator_forces: &[f64],
        out: &mut [f64],
    ) {
        self.records.fill(
            self.model,
            &ws.id.kin,
            &self.loads,
            t,
            actuator_forces,
            &mut ws.records,
            out,
        );
    }

    /// Solve every frame, in parallel on rayon's pool; results in frame
    /// order whatever the scheduling. Frames go in chunks of
    /// [`FRAMES_PER_CHUNK`] consecutive frames, each chunk on one thread
    /// in order, each frame warm-started from the one before and the
    /// start forgotten at a chunk's first frame: the output does not
    /// depend on the number of threads.
    pub fn run(&self, frames: &Frames) -> Result<SoRun, SoError> {
        let na = self.actuators.len();
        let nf = frames.len();
        let problem = self.system.problem();
        let mut activations = vec![0.0; nf * na];
        let mut forces = vec![0.0; nf * na];
        let nr = self.records.len();
        let mut records = vec![0.0; nf * nr];
        let mut outcomes: Vec<FrameOutcome> = (0..nf).map(|_| FrameOutcome::new(problem)).collect();
        let per = FRAMES_PER_CHUNK;
        activations
            .par_chunks_mut(per * na.max(1))
            .zip(forces.par_chunks_mut(per * na.max(1)))
            .zip(records.par_chunks_mut(per * nr.max(1)))
            .zip(outcomes.par_chunks_mut(per))
            .enumerate()
            .try_for_each_init(
                || self.workspace(),
                |ws, (c, (((act, force), record), outs))| -> Result<(), SoError> {
                    let ws = match ws {
                        Ok(ws) => ws,
                        Err(e) => return Err(SoError::Problem(e.to_string())),
                    };
                    ws.solver.reset();
                    for (k, out) in outs.iter_mut().enumerate() {
                        let i = c * per + k;
                        let (q, qd, qdd) = frames.state(i);
                        self.solve_frame(ws, frames.time[i], q, qd, qdd, out)?;
                        let range = k * na..(k + 1) * na;
                        for (j, (a, f)) in act[range.clone()]
                            .iter_mut()
                            .zip(force[range.clone()].iter_mut())
                            .enumerate()
                        {
                            let x = out.solution.x[self.system.actuator_var(j)];
                            *a = x;
                            *f = x * ws.optimal_force[j];
                        }
                        self.record_row(
                            ws,
                            frames.time[i],
                            &force[range],
                            &mut record[k * nr..(k + 1) * nr],
                        );
                    }
                    Ok(())
                },
            )?;
        Ok(SoRun {
            time: frames.time.clone(),
            activations,
            forces,
            records,
            outcomes,
        })
    }

    /// The result tables of a run.
    pub fn tables(&self, run: &SoRun) -> Result<SoTables, SoError> {
        let names: Vec<String> = self.actuators.iter().map(|a| a.name.clone()).collect();
        let coords: Vec<String> = self
            .structure
            .rows
            .iter()
            .map(|&k| self.model.coordinates[k].name.clone())
            .collect();
        let mut tables = SoTables::with_force_columns(&names, &self.records.labels, &coords);
        let (na, nr) = (names.len(), self.records.len());
        for (i, &t) in run.time.iter().enumerate() {
            tables.push(
                t,
                &run.activations[i * na..(i + 1) * na],
                &run.records[i * nr..(i + 1) * nr],
                &run.outcomes[i],
            )?;
        }
        Ok(tables)
    }
}
