//! Placeholder: the whole flow from one TOML file.

/// Errors of the pipeline.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// An I/O error.
    #[error(transparent)]
    Io(#[from] std::io::Error),
}
