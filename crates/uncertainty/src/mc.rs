//! The Monte Carlo driver: any model whose inputs are drawn source by
//! source ([`Sampled`]), run over Saltelli's design in parallel, and the
//! summaries ([`Summary`]): per-point bands of its curves, the
//! distribution of its scalars and their Sobol indices per source.
//!
//! Run order never matters: each run draws from streams keyed by the seed,
//! its row and the matrix each source is taken from ([`crate::rng`]), and
//! the results are stored by run, so 1 and N threads give the same bytes.

use rayon::prelude::*;

use crate::rng::{stream, Matrix, Stream};
use crate::stats::{levels, sobol, Distribution, Indices};

/// Where one run takes each source's draws from.
#[derive(Debug, Clone)]
pub struct Draw {
    seed: u64,
    row: usize,
    from: Vec<Matrix>,
}

impl Draw {
    /// The draw of row `row` with every source from `matrix`.
    pub fn new(seed: u64, row: usize, sources: usize, matrix: Matrix) -> Self {
        Self {
            seed,
            row,
            from: vec![matrix; sources],
        }
    }

    /// The random stream of source `s` for this run.
    pub fn stream(&self, s: usize) -> Stream {
        stream(self.seed, self.row, self.from[s], s)
    }
}

/// A model of sampled inputs: curves over a common axis and scalars.
pub trait Sampled: Sync {
    /// The error of one run.
    type Error: std::fmt::Display;
    /// Names of the sources, one stream each.
    fn sources(&self) -> Vec<String>;
    /// Labels of the curves.
    fn curves(&self) -> Vec<String>;
    /// Points of each curve.
    fn points(&self) -> usize;
    /// Labels of the scalars.
    fn scalars(&self) -> Vec<String>;
    /// One run: `curves` (point-major, `points * curves().len()`) and
    /// `scalars` are filled.
    fn run(&self, draw: &Draw, curves: &mut [f64], scalars: &mut [f64]) -> Result<(), Self::Error>;
}

/// The design: seed, rows and whether the A_B^i runs for the indices are made.
#[derive(Debug, Clone, Copy)]
pub struct Design {
    /// Seed of every stream.
    pub seed: u64,
    /// Rows N of A (and B).
    pub rows: usize,
    /// Also run B and every A_B^i (N (k + 2) runs in all) for the Sobol
    /// indices; without, the N runs of A.
    pub sensitivity: bool,
}

impl Design {
    /// Runs this design makes for `k` sources.
    pub fn runs(&self, k: usize) -> usize {
        if self.sensitivity {
            self.rows * (k + 2)
        } else {
            self.rows
        }
    }

    /// Run `r`'s draw: row r / per, then A, B, A_B^0, ... within the row.
    fn draw(&self, r: usize, k: usize) -> (Draw, Variant) {
        let per = if self.sensitivity { k + 2 } else { 1 };
        let (row, v) = (r / per, r % per);
        let variant = match v {
            0 => Variant::A,
            1 => Variant::B,
            i => Variant::AB(i - 2),
        };
        let mut d = Draw::new(self.seed, row, k, Matrix::A);
        match variant {
            Variant::A => {}
            Variant::B => d.from.iter_mut().for_each(|m| *m = Matrix::B),
            Variant::AB(i) => d.from[i] = Matrix::B,
        }
        (d, variant)
    }
}

/// Which matrix a run belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// Matrix A.
    A,
    /// Matrix B.
    B,
    /// A with source i from B.
    AB(usize),
}

/// One run's results.
#[derive(Debug, Clone)]
pub struct Run {
    /// Row of the design.
    pub row: usize,
    /// Matrix.
    pub variant: Variant,
    /// Curves, point-major (empty when the run failed).
    pub curves: Vec<f64>,
    /// Scalars (empty when the run failed).
    pub scalars: Vec<f64>,
    /// Why the run failed.
    pub error: Option<String>,
}

/// Run every run of `design` on rayon's pool; `tick` is called after each.
pub fn run_design<M: Sampled>(model: &M, design: &Design, tick: &(dyn Fn() + Sync)) -> Vec<Run> {
    let k = model.sources().len();
    let nc = model.curves().len() * model.points();
    let ns = model.scalars().len();
    (0..design.runs(k))
        .into_par_iter()
        .map(|r| {
            let (draw, variant) = design.draw(r, k);
            let mut curves = vec![0.0; nc];
            let mut scalars = vec![0.0; ns];
            let result = model.run(&draw, &mut curves, &mut scalars);
            tick();
            let error = result.err().map(|e| e.to_string()).or_else(|| {
                let bad = curves.iter().chain(&scalars).any(|v| !v.is_finite());
                bad.then(|| "non-finite result".to_string())
            });
            if error.is_some() {
                curves.clear();
                scalars.clear();
            }
            Run {
                row: draw.row,
                variant,
                curves,
                scalars,
                error,
            }
        })
        .collect()
}

/// What the runs say.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Source names.
    pub sources: Vec<String>,
    /// Curve labels.
    pub curves: Vec<String>,
    /// Scalar labels.
    pub scalars: Vec<String>,
    /// Per curve, per point: quantiles at [`crate::stats::LEVELS`].
    pub bands: Vec<Vec<[f64; 5]>>,
    /// Per scalar: its distribution over the successful A (and B) runs.
    pub distributions: Vec<Distribution>,
    /// Per scalar: the indices per source (`None` without sensitivity
    /// runs, or when the scalar does not vary).
    pub indices: Vec<Option<Vec<Indices>>>,
    /// Rows whose every run succeeded (those the indices use).
    pub complete_rows: usize,
    /// Failed runs: row, variant, message.
    pub failures: Vec<(usize, Variant, String)>,
}

/// Summarize `runs` of `model`; `threshold` is the exceedance threshold
/// of every scalar.
pub fn summarize<M: Sampled>(model: &M, runs: &[Run], threshold: &[f64]) -> Summary {
    let sources = model.sources();
    let curves = model.curves();
    let scalars = model.scalars();
    let k = sources.len();
    let np = model.points();
    let pooled: Vec<&Run> = runs
        .iter()
        .filter(|r| r.error.is_none() && matches!(r.variant, Variant::A | Variant::B))
        .collect();
    let mut column = Vec::with_capacity(pooled.len());
    let mut bands = Vec::with_capacity(curves.len());
    for c in 0..curves.len() {
        let mut per_point = Vec::with_capacity(np);
        for p in 0..np {
            column.clear();
            column.extend(pooled.iter().map(|r| r.curves[p * curves.len() + c]));
            per_point.push(levels(&mut column));
        }
        bands.push(per_point);
    }
    let distributions = (0..scalars.len())
        .map(|s| {
            let v: Vec<f64> = pooled.iter().map(|r| r.scalars[s]).collect();
            Distribution::of(&v, threshold.get(s).copied().unwrap_or(f64::INFINITY))
        })
        .collect();
    // Rows with A, B and every A_B^i successful.
    let mut rows: Vec<Vec<Option<&Run>>> = Vec::new();
    let has_sensitivity = runs.iter().any(|r| r.variant == Variant::B);
    if has_sensitivity {
        let nrows = runs.iter().map(|r| r.row + 1).max().unwrap_or(0);
        rows = vec![vec![None; k + 2]; nrows];
        for r in runs.iter().filter(|r| r.error.is_none()) {
            let slot = match r.variant {
                Variant::A => 0,
                Variant::B => 1,
                Variant::AB(i) => i + 2,
            };
            rows[r.row][slot] = Some(r);
        }
        rows.retain(|row| row.iter().all(Option::is_some));
    }
    let complete_rows = rows.len();
    let indices = (0..scalars.len())
        .map(|s| {
            if !has_sensitivity {
                return None;
            }
            let pick = |slot: usize| -> Vec<f64> {
                rows.iter()
                    .filter_map(|row| row[slot].map(|r| r.scalars[s]))
                    .collect()
            };
            let ab: Vec<Vec<f64>> = (0..k).map(|i| pick(i + 2)).collect();
            sobol(&pick(0), &pick(1), &ab)
        })
        .collect();
    let failures = runs
        .iter()
        .filter_map(|r| r.error.clone().map(|e| (r.row, r.variant, e)))
        .collect();
    Summary {
        sources,
        curves,
        scalars,
        bands,
        distributions,
        indices,
        complete_rows,
        failures,
    }
}
