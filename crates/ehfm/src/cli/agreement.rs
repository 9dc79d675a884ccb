//! `msk-ehfm agreement`: the approaches across tasks (ICC, trend lines,
//! table D.2) from the pipeline's per-task `T/aN/jra.sto` files.
//!
//! The JRA files are the input, not `compare`'s curves CSV: they hold
//! every joint, both the resultant and the compression, at the frames the
//! approaches were solved on, so the trend lines pair real frames and
//! nothing is resampled twice.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use msk_ehfm::agreement::{
    agreement, AgreementOptions, ApproachReactions, Quantity, TaskReactions,
};
use msk_ehfm::EhfmError;

/// The reaction compared.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum QuantityArg {
    /// Force magnitude (`<joint>_on_<body>_in_<frame>_resultant`).
    Resultant,
    /// Compression (`<joint>_compression`).
    Compression,
}

impl From<QuantityArg> for Quantity {
    fn from(q: QuantityArg) -> Self {
        match q {
            QuantityArg::Resultant => Quantity::Resultant,
            QuantityArg::Compression => Quantity::Compression,
        }
    }
}

/// Arguments of `agreement`.
#[derive(Debug, Args)]
pub struct AgreementArgs {
    /// Tasks (trial names), comma-separated; at least 2 for the ICC.
    #[arg(long, value_delimiter = ',', required = true)]
    trials: Vec<String>,
    /// Folder holding `<trial>/a<N>/jra.sto` (the ehfm Makefile's OUT).
    #[arg(long)]
    dir: PathBuf,
    /// Approaches, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [1u8, 2, 3, 4, 5])]
    approaches: Vec<u8>,
    /// The trend lines' x approach (D-SI.7 uses approach 2).
    #[arg(long, default_value_t = 2)]
    reference_approach: u8,
    /// Joints (JRA column prefixes), comma-separated or repeated; default:
    /// every joint with a resultant column.
    #[arg(long = "joint", value_delimiter = ',')]
    joints: Vec<String>,
    /// Approaches whose largest slope gives table D.2.
    #[arg(long, value_delimiter = ',', default_values_t = [3u8, 4, 5])]
    limit_approaches: Vec<u8>,
    /// Safe limit adjusted in table D.2 (N; NIOSH's 3400 N compression).
    #[arg(long, default_value_t = 3400.0)]
    limit: f64,
    /// 1 - confidence level of the ICC and slope intervals.
    #[arg(long, default_value_t = 0.05)]
    alpha: f64,
    /// Reaction whose maximum and mean enter the ICC (thesis 4.4.1: resultant).
    #[arg(long, value_enum, default_value_t = QuantityArg::Resultant)]
    icc_quantity: QuantityArg,
    /// Reaction of the trend lines and table D.2.
    #[arg(long, value_enum, default_value_t = QuantityArg::Compression)]
    trend_quantity: QuantityArg,
    /// Trend lines (CSV).
    #[arg(long)]
    out: PathBuf,
    /// Also write the ICCs (CSV) here.
    #[arg(long)]
    icc: Option<PathBuf>,
    /// Also write table D.2 (CSV) here.
    #[arg(long)]
    limits: Option<PathBuf>,
    /// Also write the three tables as Markdown here.
    #[arg(long)]
    markdown: Option<PathBuf>,
}

fn read(dir: &Path, trial: &str, approach: u8) -> Result<ApproachReactions, EhfmError> {
    let path = dir.join(trial).join(format!("a{approach}")).join("jra.sto");
    if !path.is_file() {
        return Err(EhfmError::input(
            &path,
            format!("no joint reactions of approach {approach} on task `{trial}` (run the ehfm Makefile's jra stage)"),
        ));
    }
    let jra = msk_formats::read_storage(&path)?;
    Ok(ApproachReactions {
        approach,
        jra,
        path,
    })
}

/// Runs `agreement`: everything is computed before the first file is written.
pub fn run(a: &AgreementArgs) -> Result<(), EhfmError> {
    let mut tasks = Vec::with_capacity(a.trials.len());
    for trial in &a.trials {
        let runs = a
            .approaches
            .iter()
            .map(|&k| read(&a.dir, trial, k))
            .collect::<Result<Vec<_>, _>>()?;
        tasks.push(TaskReactions {
            trial: trial.clone(),
            runs,
        });
    }
    let options = AgreementOptions {
        joints: a.joints.clone(),
        reference: a.reference_approach,
        limit_approaches: a.limit_approaches.clone(),
        limit: a.limit,
        alpha: a.alpha,
        icc_quantity: a.icc_quantity.into(),
        trend_quantity: a.trend_quantity.into(),
    };
    let r = agreement(&tasks, &options)?;
    let write = |path: &Path, text: String| {
        msk_formats::atomic::write_atomic_bytes(path, text.as_bytes())
            .map_err(|e| EhfmError::Computation(e.to_string()))
    };
    write(&a.out, r.trends_csv())?;
    if let Some(p) = &a.icc {
        write(p, r.icc_csv())?;
    }
    if let Some(p) = &a.limits {
        write(p, r.limits_csv())?;
    }
    let md = r.to_markdown();
    if let Some(p) = &a.markdown {
        write(p, md.clone())?;
    }
    msk_cli::print(&md).map_err(|e| EhfmError::Computation(format!("stdout: {e}")))?;
    Ok(())
}
