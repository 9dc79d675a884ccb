//! Reading and writing `.osim` models.
//!
//! Reading is three steps: text to an XML tree ([`msk_formats::xml`]), the tree
//! upgraded in place to the OpenSim 4 layout ([`upgrade`], the port of the
//! `updateFromXMLNode` methods), and the upgraded tree turned into a typed
//! [`Model`] ([`read`]). The builder therefore only knows one layout.
//! Writing produces a Version 40000 document that OpenSim 4.x reads.

pub mod defaults;
mod force_sets;
mod forces;
mod frames;
mod functions;
mod joints;
mod paths;
mod read;
mod tree;
pub mod upgrade;
mod write;

use std::path::{Path, PathBuf};

use crate::model::Model;
use msk_formats::xml::XmlError;

pub use force_sets::read_with_force_sets;
pub use forces::fill_muscle_defaults;
pub use tree::multibody_tree_order;
pub use write::{to_string, write};

/// A model as read, with the non-fatal remarks made while reading it.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The model.
    pub model: Model,
    /// Things that were ignored or assumed (one line each).
    pub warnings: Vec<String>,
}

/// Why a model could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum OsimError {
    /// The XML could not be read, or an element does not hold what the
    /// model needs (the message names file, line, element and expectation).
    #[error(transparent)]
    Xml(#[from] XmlError),
    /// The file could not be written.
    #[error("{path}: cannot write: {source}")]
    Write {
        /// Target file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
}

/// Read an `.osim` file of any version (1.x to 4.x).
pub fn read(path: &Path) -> Result<Loaded, OsimError> {
    let text = std::fs::read_to_string(path).map_err(|source| XmlError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text, path)
}

/// Parse `.osim` text; `path` names the document in error messages.
pub fn parse(text: &str, path: &Path) -> Result<Loaded, OsimError> {
    let doc = msk_formats::xml::Document::parse(text, path)?;
    let mut warnings = Vec::new();
    let upgraded = upgrade::upgrade(doc.root, path, &mut warnings)?;
    let model = read::build(&upgraded, path, &mut warnings)?;
    Ok(Loaded { model, warnings })
}
