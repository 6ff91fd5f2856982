//! Placeholder: this module is being written.

/// Errors of this area.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GocadError {
    /// An I/O error.
    #[error(transparent)]
    Io(#[from] std::io::Error),
}
