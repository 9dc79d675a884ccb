//! The normal matrix `C W C'` (`C = [A; G]`, `W` a non-negative diagonal
//! over the columns) shared by the interior-point and the dual active-set
//! solvers, with the free variables' saddle-point rows.
//!
//! Both solvers factor the same shape: the interior point with
//! `W = H^-1` of its barrier Hessian, the dual solver with `W = 1/(2w)` on
//! the activations strictly inside their bounds. The pattern work is done
//! once per problem: the columns as one CSC matrix, an envelope ordering
//! ([`crate::envelope`]), columns with the same row pattern grouped so
//! their contributions are summed in a small dense block, and runs of
//! consecutive permuted rows so the updates are contiguous AXPYs.
//!
//! Free variables (zero cost, unbounded) have no `W`: the factored matrix
//! is `[M C_f; C_f' 0]` of size `m + nf` with `M` augmented by
//! `gamma C_f C_f'` (exact for the caller that adds `gamma C_f` times the
//! free rows' right-hand side), factored as `L S L'` with negative signs
//! on the free rows, which go last in the order.

// Index loops mirror the algebra (several arrays share an index).

use crate::envelope::{self, Envelope};
use crate::ipm::Factorization;
use crate::problem::{FrameData, Problem};

/// [`Normal::factor`] updates the last `C W C'` instead of forming it
/// anew when at most one column in this many changed weight.
const UPDATE_FRACTION: usize = 8;

/// Source of a stored value of `C`.
#[derive(Debug, Clone, Copy)]
enum Src {
    Eq(usize),
    Ineq(usize),
}

/// Columns of `C` with identical row patterns (muscles crossing the same
/// joints), whose contributions to the normal matrix are summed in a
/// small dense block and scattered once: the per-column work becomes
/// contiguous and vectorisable.
#[derive(Debug, Clone, Default)]
struct Groups {
    /// Columns, group after group.
    cols: Vec<usize>,
    /// Start of each group in `cols` (length groups + 1).
    ptr: Vec<usize>,
    /// Column whose (permuted) rows are the group's pattern.
    lead: Vec<usize>,
    /// Runs of consecutive permuted rows in each pattern, as (first
    /// index in the pattern, length): the normal-matrix updates become
    /// contiguous AXPYs over these runs instead of indexed scatters.
    runs: Vec<(usize, usize)>,
    /// Start of each group's runs in `runs` (length groups + 1).
    run_ptr: Vec<usize>,
    /// Group of each column (`usize::MAX` for a column with no rows).
    group_of: Vec<usize>,
}

impl Groups {
    fn new(n: usize, colptr: &[usize], prow: &[usize]) -> Self {
        let mut index: std::collections::HashMap<&[usize], usize> = Default::default();
        let mut members: Vec<Vec<usize>> = Vec::new();
        for j in 0..n {
            let rows = &prow[colptr[j]..colptr[j + 1]];
            if rows.is_empty() {
                continue;
            }
            let g = *index.entry(rows).or_insert_with(|| {
                members.push(Vec::new());
                members.len() - 1
            });
            members[g].push(j);
        }
        let mut out = Self {
            ptr: vec![0],
            run_ptr: vec![0],
            group_of: vec![usize::MAX; n],
            ..Self::default()
        };
        for (g, m) in members.into_iter().enumerate() {
            for &j in &m {
                out.group_of[j] = g;
            }
            let rows = &prow[colptr[m[0]]..colptr[m[0] + 1]];
            out.runs.extend(runs(rows));
            out.run_ptr.push(out.runs.len());
            out.lead.push(m[0]);
            out.cols.extend(m);
            out.ptr.push(out.cols.len());
        }
        out
    }

    /// Rows of the largest pattern.
    fn max_rows(&self, colptr: &[usize]) -> usize {
        self.lead
            .iter()
            .map(|&j| colptr[j + 1] - colptr[j])
            .max()
            .unwrap_or(0)
    }
}

/// The columns of `C`, the ordering, and the factor of the current
/// normal matrix.
pub(crate) struct Normal {
    /// Rows of `C`.
    pub m: usize,
    /// The free variables' columns.
    pub free: Vec<usize>,
    /// Column pointers of `C` (length n + 1).
    pub colptr: Vec<usize>,
    /// Original row of each stored value (equality rows first, then
    /// `me +` inequality row), by increasing permuted row in a column.
    pub crow: Vec<usize>,
    /// The frame's stored values of `C` (see [`Normal::load`]).
    pub cval: Vec<f64>,
    /// The augmentation of the last factorization.
    pub gamma: f64,
    csrc: Vec<Src>,
    env: Envelope,
    /// Permuted normal-matrix row of each stored value of `C`.
    prow: Vec<usize>,
    groups: Groups,
    /// Runs of consecutive permuted rows of each free column, with their
    /// starts (length free + 1).
    free_runs: Vec<(usize, usize)>,
    free_run_ptr: Vec<usize>,
    nmat: Vec<f64>,
    /// `C W C'` (lower triangle, permuted) of the weights `formed_weights`
    /// and this frame's `C`, kept for [`Normal::factor`]'s update.
    formed: Vec<f64>,
    formed_weights: Vec<f64>,
    /// Whether `formed` is of this frame's `C` (false after a load).
    formed_valid: bool,
    /// A group's dense block of the normal matrix.
    block: Vec<f64>,
    /// Right-hand side in the factor's (permuted) order.
    tp: Vec<f64>,
}

impl Normal {
    /// The pattern of `problem`'s `C`, with `free` kept as saddle-point
    /// rows.
    pub fn new(problem: &Problem, free: Vec<usize>, factorization: Factorization) -> Self {
        let n = problem.n();
        let me = problem.eq_rows.len();
        let m = me + problem.ineq_rows.len();
        let mut colptr = vec![0];
        let mut crow = Vec::new();
        let mut csrc = Vec::new();
        for j in 0..n {
            for (r, e) in problem.eq.column(j) {
                crow.push(r);
                csrc.push(Src::Eq(e));
            }
            for (r, e) in problem.ineq.column(j) {
                crow.push(me + r);
                csrc.push(Src::Ineq(e));
            }
            colptr.push(crow.len());
        }
        let nf = free.len();
        // Every column couples its rows (gamma adds the free columns' own
        // cliques).
        let mut adjacency = vec![Vec::new(); m];
        for j in 0..n {
            let rows = &crow[colptr[j]..colptr[j + 1]];
            for &a in rows {
                adjacency[a].extend(rows.iter().copied().filter(|&b| b != a));
            }
        }
        for a in adjacency.iter_mut() {
            a.sort_unstable();
            a.dedup();
        }
        // The free variables' rows [C_f' 0] go last, after the ordered
        // normal-matrix rows.
        let env = match factorization {
            Factorization::Envelope => {
                let rows = Envelope::new(&adjacency);
                let mut perm = rows.perm;
                perm.extend(m..m + nf);
                adjacency.resize(m + nf, Vec::new());
                for (f, &j) in free.iter().enumerate() {
                    for &r in &crow[colptr[j]..colptr[j + 1]] {
                        adjacency[m + f].push(r);
                        adjacency[r].push(m + f);
                    }
                }
                Envelope::with_order(&adjacency, perm)
            }
            Factorization::Dense => Envelope::dense(m + nf),
        };
        // Within a column, stored values go by increasing permuted row, so
        // that the normal-matrix update visits only the lower triangle.
        for j in 0..n {
            let r = colptr[j]..colptr[j + 1];
            let mut pairs: Vec<(usize, Src)> = crow[r.clone()]
                .iter()
                .copied()
                .zip(csrc[r.clone()].iter().copied())
                .collect();
            pairs.sort_by_key(|&(row, _)| env.inv[row]);
            for (k, (row, src)) in r.zip(pairs) {
                crow[k] = row;
                csrc[k] = src;
            }
        }
        let prow: Vec<usize> = crow.iter().map(|&r| env.inv[r]).collect();
        let groups = Groups::new(n, &colptr, &prow);
        let mut free_runs = Vec::new();
        let mut free_run_ptr = vec![0];
        for &j in &free {
            free_runs.extend(runs(&prow[colptr[j]..colptr[j + 1]]));
            free_run_ptr.push(free_runs.len());
        }
        let r = groups.max_rows(&colptr);
        Self {
            m,
            cval: vec![0.0; crow.len()],
            free,
            colptr,
            crow,
            gamma: 0.0,
            csrc,
            env,
            prow,
            groups,
            free_runs,
            free_run_ptr,
            nmat: vec![0.0; (m + nf) * (m + nf)],
            formed: vec![0.0; (m + nf) * (m + nf)],
            formed_weights: vec![0.0; n],
            formed_valid: false,
            block: vec![0.0; r * r],
            tp: vec![0.0; m + nf],
        }
    }

    /// The ordering and envelope of the normal matrix.
    pub fn envelope(&self) -> &Envelope {
        &self.env
    }

    /// Take the frame's values of `A` and `G`.
    pub fn load(&mut self, frame: &FrameData) {
        self.formed_valid = false;
        for (dst, s) in self.cval.iter_mut().zip(&self.csrc) {
            *dst = match *s {
                Src::Eq(e) => frame.eq[e],
                Src::Ineq(e) => frame.ineq[e],
            };
        }
    }

    /// Stored values of column `j`: `(original row, value)`.
    #[inline]
    pub fn column(&self, j: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let r = self.colptr[j]..self.colptr[j + 1];
        self.crow[r.clone()]
            .iter()
            .copied()
            .zip(self.cval[r].iter().copied())
    }

    /// Factor `[C W C' + diag(row_diag) + gamma C_f C_f', C_f; C_f', 0]`
    /// (`weights` per column, 0 to leave a column out; `row_diag` per
    /// original row).
    pub fn factor(&mut self, weights: &[f64], row_diag: &[f64]) {
        let m = self.m;
        let mf = m + self.free.len();
        self.form(weights);
        self.nmat.copy_from_slice(&self.formed);
        for (i, &d) in row_diag.iter().enumerate() {
            if d != 0.0 {
                let p = self.env.inv[i];
                self.nmat[p * mf + p] += d;
            }
        }
        if !self.free.is_empty() {
            // The trace does not depend on the order (the free rows, last,
            // have no diagonal).
            let tr_n: f64 = (0..m).map(|i| self.nmat[i * mf + i]).sum();
            let mut tr_f = 0.0;
            for &j in &self.free {
                tr_f += self.cval[self.colptr[j]..self.colptr[j + 1]]
                    .iter()
                    .map(|c| c * c)
                    .sum::<f64>();
            }
            let gamma = if tr_f > 0.0 {
                (tr_n / tr_f).max(1e-8)
            } else {
                1.0
            };
            for (f, &j) in self.free.iter().enumerate() {
                let r = self.colptr[j]..self.colptr[j + 1];
                let runs = &self.free_runs[self.free_run_ptr[f]..self.free_run_ptr[f + 1]];
                accumulate(
                    &mut self.nmat,
                    mf,
                    &self.prow[r.clone()],
                    runs,
                    &self.cval[r],
                    gamma,
                );
            }
            self.gamma = gamma;
        }
        for (f, &j) in self.free.iter().enumerate() {
            let base = (m + f) * mf;
            for k in self.colptr[j]..self.colptr[j + 1] {
                self.nmat[base + self.prow[k]] = self.cval[k];
            }
        }
        envelope::factor_signed(&mut self.nmat, mf, &self.env.first, m);
    }

    /// `formed = C W C'` (lower triangle, permuted) for `weights`: an
    /// update of the last one when few columns changed weight since (the
    /// dual solver's iterations within a frame move a few activations
    /// across their bounds), else formed anew. An update sums the same
    /// terms in another order: equal to rounding.
    fn form(&mut self, weights: &[f64]) {
        let mf = self.m + self.free.len();
        // Only without free rows: with them (welds), the dual solver's
        // stall test and its interior-point fallback meet rounding-level
        // changes of the factor as different iterations (activations
        // within the interior point's tolerance, 1e-7, rather than equal),
        // so those problems keep the formation anew.
        if self.formed_valid && self.free.is_empty() {
            let changed = weights
                .iter()
                .zip(&self.formed_weights)
                .filter(|(w, f)| w != f)
                .count();
            if changed * UPDATE_FRACTION <= weights.len() {
                let g = &self.groups;
                for (j, (&w, f)) in weights
                    .iter()
                    .zip(self.formed_weights.iter_mut())
                    .enumerate()
                {
                    if w == *f {
                        continue;
                    }
                    let delta = w - *f;
                    *f = w;
                    let k = g.group_of[j];
                    if k == usize::MAX {
                        continue;
                    }
                    let r = self.colptr[j]..self.colptr[j + 1];
                    let runs = &g.runs[g.run_ptr[k]..g.run_ptr[k + 1]];
                    accumulate(
                        &mut self.formed,
                        mf,
                        &self.prow[r.clone()],
                        runs,
                        &self.cval[r],
                        delta,
                    );
                }
                return;
            }
        }
        self.formed.fill(0.0);
        self.formed_weights.copy_from_slice(weights);
        self.formed_valid = true;
        let g = &self.groups;
        for k in 0..g.lead.len() {
            let cols = &g.cols[g.ptr[k]..g.ptr[k + 1]];
            let lead = g.lead[k];
            let rows = &self.prow[self.colptr[lead]..self.colptr[lead + 1]];
            let runs = &g.runs[g.run_ptr[k]..g.run_ptr[k + 1]];
            if let [j] = *cols {
                if weights[j] != 0.0 {
                    let vals = &self.cval[self.colptr[j]..self.colptr[j + 1]];
                    accumulate(&mut self.formed, mf, rows, runs, vals, weights[j]);
                }
                continue;
            }
            let r = rows.len();
            let block = &mut self.block[..r * r];
            block.fill(0.0);
            let mut any = false;
            for &j in cols {
                let hi = weights[j];
                if hi == 0.0 {
                    continue;
                }
                any = true;
                let vals = &self.cval[self.colptr[j]..self.colptr[j + 1]];
                for a in 0..r {
                    let ca = vals[a] * hi;
                    let row = &mut block[a * r..a * r + a + 1];
                    for (x, vb) in row.iter_mut().zip(&vals[..=a]) {
                        *x += ca * vb;
                    }
                }
            }
            if !any {
                continue;
            }
            for a in 0..r {
                let src = &block[a * r..a * r + a + 1];
                add_row(&mut self.formed, rows[a] * mf, rows, runs, a, src, 1.0);
            }
        }
    }

    /// Solve with the last factor: `rows` (length m, original order) and
    /// `free` (length nf) are the right-hand side on entry and the
    /// solution on return.
    pub fn solve(&mut self, rows: &mut [f64], free: &mut [f64]) {
        let m = self.m;
        let mf = m + self.free.len();
        for (p, &o) in self.env.perm[..m].iter().enumerate() {
            self.tp[p] = rows[o];
        }
        self.tp[m..].copy_from_slice(free);
        envelope::solve_signed(&self.nmat, mf, &self.env.first, m, &mut self.tp);
        for (p, &o) in self.env.perm[..m].iter().enumerate() {
            rows[o] = self.tp[p];
        }
        free.copy_from_slice(&self.tp[m..]);
    }
}

/// Runs of consecutive values in the increasing `rows`, as (first index,
/// length).
fn runs(rows: &[usize]) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for (k, &r) in rows.iter().enumerate() {
        match out.last_mut() {
            Some((s, len)) if rows[*s] + *len == r => *len += 1,
            _ => out.push((k, 1)),
        }
    }
    out
}

/// Add `scale * c c'` (the column's values `vals` on the increasing
/// permuted rows `rows`, whose consecutive runs are `runs`) to the lower
/// triangle of the row-major `m x m` matrix `nmat`.
fn accumulate(
    nmat: &mut [f64],
    m: usize,
    rows: &[usize],
    runs: &[(usize, usize)],
    vals: &[f64],
    scale: f64,
) {
    for a in 0..rows.len() {
        let base = rows[a] * m;
        add_row(nmat, base, rows, runs, a, &vals[..=a], vals[a] * scale);
    }
}

/// `nmat[base + rows[b]] += scale * src[b]` for `b <= a`, run by run.
#[inline]
fn add_row(
    nmat: &mut [f64],
    base: usize,
    rows: &[usize],
    runs: &[(usize, usize)],
    a: usize,
    src: &[f64],
    scale: f64,
) {
    for &(s, len) in runs {
        if s > a {
            break;
        }
        let e = (s + len).min(a + 1);
        let start = base + rows[s];
        let dst = &mut nmat[start..start + (e - s)];
        for (x, v) in dst.iter_mut().zip(&src[s..e]) {
            *x += scale * v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::ProblemBuilder;

    /// A banded problem: 12 rows, 40 activations crossing 1 to 4
    /// consecutive rows (some sharing a pattern, as muscles crossing the
    /// same joints do), values from a fixed stream.
    fn problem() -> (Problem, FrameData) {
        let mut seed = 11u64;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut b = ProblemBuilder::new(2.0);
        let rows: Vec<usize> = (0..12).map(|r| b.add_eq_row(format!("q{r}"))).collect();
        let mut entries = Vec::new();
        for j in 0..40 {
            let v = b.add_activation(format!("m{j}"), [0.0, 1.0]);
            let (start, len) = ((j * 7) % 10, 1 + j % 4);
            for r in start..(start + len).min(12) {
                entries.push(b.eq_entry(rows[r], v));
            }
        }
        let problem = b.build().expect("problem");
        let mut frame = problem.frame();
        for e in entries {
            frame.set_eq(e, rnd() - 0.3);
        }
        (problem, frame)
    }

    /// The normal matrix updated by the columns whose weight changed
    /// factors to the same solution as the one formed anew, to rounding;
    /// a load forms it anew.
    #[test]
    fn updated_matrix_solves_as_the_fresh_one() {
        let (problem, frame) = problem();
        let n = problem.n();
        let mut updated = Normal::new(&problem, Vec::new(), Factorization::Envelope);
        updated.load(&frame);
        let diag = vec![1e-3; updated.m];
        let mut w: Vec<f64> = (0..n).map(|j| 0.5 + (j % 3) as f64).collect();
        updated.factor(&w, &diag);
        let rhs: Vec<f64> = (0..updated.m).map(|i| 1.0 - 0.1 * i as f64).collect();
        for step in 0..4 {
            // Two columns leave the interior set, one comes back.
            w[(7 * step) % n] = 0.0;
            w[(7 * step + 3) % n] = 0.0;
            w[(5 * step + 1) % n] = 1.25;
            updated.factor(&w, &diag);
            let mut fresh = Normal::new(&problem, Vec::new(), Factorization::Envelope);
            fresh.load(&frame);
            fresh.factor(&w, &diag);
            let (mut xu, mut xf) = (rhs.clone(), rhs.clone());
            updated.solve(&mut xu, &mut []);
            fresh.solve(&mut xf, &mut []);
            let scale = xf.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for (u, f) in xu.iter().zip(&xf) {
                assert!((u - f).abs() <= 1e-12 * scale, "step {step}: {u} vs {f}");
            }
            assert_ne!(updated.formed_weights, vec![0.0; n]);
        }
        updated.load(&frame);
        assert!(!updated.formed_valid);
    }
}
