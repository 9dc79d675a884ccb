//! `posture`: a static `.mot` for a total trunk flexion, split between the
//! pelvis and the lumbar levels by the lumbopelvic ratio
//! ([`msk_analyze::posture`]).

use std::path::PathBuf;

use clap::Args;
use msk_analyze::posture::{compose, to_table};
use msk_formats::storage::{write_storage, Precision, WriteOptions};

use crate::failure::{Failure, InputContext};

/// `msk-model posture`.
#[derive(Args)]
pub struct PostureArgs {
    /// The .osim model.
    #[arg(long)]
    model: PathBuf,
    /// Total trunk flexion (degrees): pelvis plus lumbar levels.
    #[arg(long, allow_negative_numbers = true)]
    flexion: f64,
    /// Rows of the static motion, 0.01 s apart (the solvers' quintic
    /// splines need at least 6).
    #[arg(long, default_value_t = 6)]
    frames: usize,
    /// Output motion (.mot, degrees).
    #[arg(long)]
    out: PathBuf,
}

/// Writes the posture and prints the split (pelvis, lumbar levels, abdomen).
pub fn run(a: &PostureArgs) -> Result<(), Failure> {
    msk_cli::check_outputs(&[("--model", &a.model)], &[("--out", &a.out)])
        .input("checking the output")?;
    if a.frames == 0 {
        return Err(Failure::Input(anyhow::anyhow!(
            "--frames must be at least 1"
        )));
    }
    let loaded = msk_model::osim::read(&a.model).input("reading the model")?;
    let posture = compose(&loaded.model, a.flexion).input("composing the posture")?;
    let table = to_table(&loaded.model, &posture, a.frames);
    let options = WriteOptions {
        precision: Precision::Fixed(10),
    };
    write_storage(&a.out, &table, &options).compute("writing the motion")?;
    let mut line = format!(
        "flexion {} deg: ratio {:.6}, pelvis {:.6} deg, lumbar {:.6} deg (",
        a.flexion,
        posture.ratio,
        posture.pelvis_deg,
        posture.lumbar_total_deg()
    );
    let levels: Vec<String> = posture
        .lumbar_deg
        .iter()
        .map(|(l, d)| format!("{l} {d:.6}"))
        .collect();
    line.push_str(&levels.join(", "));
    line.push(')');
    if let Some(d) = posture.abdomen_deg {
        line.push_str(&format!(", abdomen {d:.6} deg"));
    }
    msk_cli::print(&format!("{line}\n")).compute("writing stdout")?;
    Ok(())
}
