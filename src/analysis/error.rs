//! `AnalysisError`: a run folder that cannot be analysed, naming the file at fault.

use std::path::{Path, PathBuf};

/// A run folder that cannot be analysed; names the file at fault.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct AnalysisError {
    /// The file (or folder) at fault.
    pub path: PathBuf,
    /// What is wrong with it.
    pub message: String,
}

impl AnalysisError {
    /// An error about `path`.
    pub fn new(path: &Path, message: &str) -> Self {
        Self { path: path.to_path_buf(), message: message.to_string() }
    }
}
