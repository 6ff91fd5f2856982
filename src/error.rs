//! The crate-wide error type.
//!
//! Each area of the library has its own typed error (sorted by who is at fault); this
//! enum wraps them so callers that compose stages can use one `Result`.

use thiserror::Error;

/// Any error georibbon's library can return.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// Curve construction or evaluation failed.
    #[error(transparent)]
    Curve(#[from] crate::curve::CurveError),
    /// Reading or writing GOCAD ASCII failed.
    #[error(transparent)]
    Gocad(#[from] crate::gocad::GocadError),
    /// Reading GIS inputs (Shapefile, CSV, DEM) or draping/tying failed.
    #[error(transparent)]
    Gis(#[from] crate::gis::GisError),
    /// An orientation was invalid or could not be parsed.
    #[error(transparent)]
    Orient(#[from] crate::orient::OrientError),
    /// A ribbon could not be built.
    #[error(transparent)]
    Ribbon(#[from] crate::ribbon::RibbonError),
    /// A skeleton (ribs and skin of a horizon) could not be built.
    #[error(transparent)]
    Skeleton(#[from] crate::skeleton::SkeletonError),
    /// A pipeline file was invalid, or a stage of the pipeline failed.
    #[error(transparent)]
    Pipeline(#[from] crate::pipeline::PipelineError),
    /// A triangle mesh was invalid, or smoothing it failed.
    #[error(transparent)]
    Surface(#[from] crate::surface::SurfaceError),
    /// Writing another 3D format failed.
    #[error(transparent)]
    Export(#[from] crate::export::ExportError),
    /// A surface patch (skin, Coons patch, tessellation) could not be built.
    #[error(transparent)]
    Patch(#[from] crate::patch::PatchError),
}

/// `Result` with the crate's [`Error`](enum@Error).
pub type Result<T, E = Error> = std::result::Result<T, E>;
