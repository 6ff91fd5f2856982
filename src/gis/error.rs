//! The error type of the GIS inputs, sorted by who is at fault.

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};

use super::drape::DrapeError;

/// Where a record came from: a file and a feature index or a CSV line, for messages.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceRef {
    /// The file the record was read from.
    pub path: PathBuf,
    /// The record inside the file.
    pub location: Location,
}

/// The position of a record inside its file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// A Shapefile feature (record). Stored 0-based (the record's index in the file);
    /// displayed 1-based (`feature 1` is the first record), as a user counts the rows of
    /// the attribute table.
    Feature(usize),
    /// A CSV line, 1-based; the header is line 1.
    Line(u64),
    /// An object built in memory (not read from a file); its index in the input slice.
    Index(usize),
}

impl SourceRef {
    /// A Shapefile feature.
    pub fn feature(path: &Path, index: usize) -> Self {
        SourceRef {
            path: path.to_path_buf(),
            location: Location::Feature(index),
        }
    }
    /// A CSV line.
    pub fn line(path: &Path, line: u64) -> Self {
        SourceRef {
            path: path.to_path_buf(),
            location: Location::Line(line),
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Feature(i) => write!(f, "feature {}", i + 1),
            Location::Line(l) => write!(f, "line {l}"),
            Location::Index(i) => write!(f, "item {i}"),
        }
    }
}

impl fmt::Display for SourceRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}, {}", fmt_path(&self.path), self.location)
    }
}

fn fmt_station(s: &Option<String>) -> String {
    match s {
        Some(id) => format!(" (station \"{id}\")"),
        None => String::new(),
    }
}

fn fmt_layer(layer: &Option<String>, available: &[String]) -> String {
    if available.is_empty() {
        return "holds no vector layer".into();
    }
    let what = match layer {
        Some(l) => format!("no layer \"{l}\""),
        None => "several layers and none chosen (choose one with --layer or --stations-layer \
                 NAME, or traces_layer or stations_layer in [inputs])"
            .into(),
    };
    format!("{what}; the layers are: {}", available.join(", "))
}

pub(crate) fn fmt_path(p: &Path) -> String {
    if p.as_os_str().is_empty() {
        "(file unknown)".to_string()
    } else {
        p.display().to_string()
    }
}

fn fmt_line(l: &Option<u64>) -> String {
    l.map(|l| format!(" line {l}:")).unwrap_or_default()
}

/// Errors reading GIS inputs (Shapefile, CSV, DEM, `.prj`) and writing them back.
///
/// Variants are grouped by who is at fault: the input data (format and content errors),
/// the caller (usage), and the system (I/O). Each carries the path and, where relevant,
/// the feature or line, the field and the offending value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GisError {
    // ---- the input file is wrong or incomplete ----
    /// A file that belongs to a dataset is missing (a Shapefile's `.dbf` or `.shx`).
    #[error("{}: the {what} file {} is missing (a Shapefile needs .shp, .shx and .dbf side by side)", fmt_path(.main), .path.display())]
    MissingFile {
        /// The file that was opened (e.g. the `.shp`).
        main: PathBuf,
        /// The missing sidecar file.
        path: PathBuf,
        /// What the missing file is (".dbf attribute table", ".shx index").
        what: &'static str,
    },
    /// The Shapefile could not be decoded.
    #[error("{}: not a valid Shapefile: {source}", fmt_path(.path))]
    Shapefile {
        /// The `.shp` file.
        path: PathBuf,
        /// The decoder's error.
        #[source]
        source: shapefile::Error,
    },
    /// A file is cut short or disagrees with its sidecar (a truncated `.shp` or `.dbf`, a
    /// `.dbf` with another number of records than the `.shp` has shapes).
    #[error("{}{}: {message}", fmt_path(.path), .feature.map(|f| format!(", feature {}", f + 1)).unwrap_or_default())]
    Damaged {
        /// The damaged file.
        path: PathBuf,
        /// The first feature that cannot be read, when known (0-based; printed 1-based).
        feature: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// The Shapefile holds a geometry type this reader does not take.
    #[error("{}: {}holds {found} geometry, expected {expected}", fmt_path(.path), .feature.map(|f| format!("feature {} ", f + 1)).unwrap_or_default())]
    UnsupportedShape {
        /// The `.shp` file.
        path: PathBuf,
        /// The feature, when one feature differs from the file's type (0-based; printed
        /// 1-based).
        feature: Option<usize>,
        /// The shape type found.
        found: String,
        /// What was expected.
        expected: &'static str,
    },
    /// A file given as stations holds lines or polygons, not points.
    #[error("{}: stations must be points, but the file holds {found} geometry ({features} feature(s)); give the stations' Point file (a line or polygon file is read with --traces or [inputs] traces)", fmt_path(.path))]
    StationsNotPoints {
        /// The file.
        path: PathBuf,
        /// The file's shape type ("Polyline", "Polygon", ...).
        found: String,
        /// How many features it holds.
        features: usize,
    },
    /// A file given as traces holds points, not lines or polygons.
    #[error("{}: traces must be lines (PolylineZ/Polyline, or Polygon rings), but the file holds points ({found}, {features} record(s)); give the traces' line file (a Point file is read with --stations or [inputs] stations)", fmt_path(.path))]
    TracesNotLines {
        /// The file.
        path: PathBuf,
        /// The file's shape type ("Point", "PointZ", "Multipoint", ...).
        found: String,
        /// How many records it holds.
        features: usize,
    },
    /// A geometry is unusable: an empty part, fewer than 2 distinct vertices, a NaN.
    #[error("{}, feature {}{}: {reason}", fmt_path(.path), .feature + 1, .part.map(|p| format!(" part {}", p + 1)).unwrap_or_default())]
    BadGeometry {
        /// The file.
        path: PathBuf,
        /// The feature (0-based; printed 1-based).
        feature: usize,
        /// The part of a multipart feature (0-based; printed 1-based), when relevant.
        part: Option<usize>,
        /// What is wrong.
        reason: String,
    },
    /// A field named in the options is not in the file.
    #[error("{}: no field \"{field}\" (the {role} field); the file has: {}", fmt_path(.path), .available.join(", "))]
    MissingField {
        /// The file.
        path: PathBuf,
        /// The field name asked for.
        field: String,
        /// What the field was for ("dip", "x", ...).
        role: &'static str,
        /// The fields the file has.
        available: Vec<String>,
    },
    /// No field was given for a role and none of the common names was found.
    #[error("{}: no {role} field given and none of the usual names found (tried {}); the file has: {}; name it in the options", fmt_path(.path), .tried.join(", "), .available.join(", "))]
    NoField {
        /// The file.
        path: PathBuf,
        /// What the field is for ("dip", "dip direction or strike", ...).
        role: &'static str,
        /// The names that were tried (case-insensitively).
        tried: Vec<&'static str>,
        /// The fields the file has.
        available: Vec<String>,
    },
    /// A field value is invalid (out of range, not a number, empty, NaN).
    #[error("{at}{}, field \"{field}\": value {value:?} {reason}", fmt_station(.station))]
    InvalidValue {
        /// The file and feature or line.
        at: Box<SourceRef>,
        /// The station or trace id, when known.
        station: Option<String>,
        /// The field.
        field: String,
        /// The offending value as written in the file.
        value: String,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// An orientation text field could not be read in its notation.
    #[error("{at}{}, field \"{field}\": value {value:?} is not an orientation in {} notation: {source}", fmt_station(.station), .notation.name())]
    InvalidOrientation {
        /// The file and feature or line.
        at: Box<SourceRef>,
        /// The station id, when known.
        station: Option<String>,
        /// The field.
        field: String,
        /// The text as written.
        value: String,
        /// The notation it was read in.
        notation: crate::orient::Notation,
        /// Why it was rejected.
        source: crate::orient::OrientError,
    },
    /// The CSV file could not be parsed.
    #[error("{}:{} CSV error: {source}", fmt_path(.path), fmt_line(.line))]
    Csv {
        /// The file.
        path: PathBuf,
        /// The line, when known.
        line: Option<u64>,
        /// The parser's error.
        #[source]
        source: ::csv::Error,
    },
    /// A CSV cell is not UTF-8 text (a Latin-1 or Windows-1252 export).
    #[error("{}, line {line}, column \"{column}\": the text is not UTF-8 (it reads as {shown:?}); save the file as UTF-8 (\"CSV UTF-8\" in a spreadsheet, or iconv -f latin1 -t utf-8)", fmt_path(.path))]
    NotUtf8 {
        /// The file.
        path: PathBuf,
        /// The line (1-based).
        line: u64,
        /// The column's name (its 1-based number in the header itself).
        column: String,
        /// The cell read lossily, the bytes that are not UTF-8 shown as U+FFFD.
        shown: String,
    },
    /// A DEM file is malformed (bad header, wrong number of values, bad tags).
    #[error("{}:{} invalid DEM: {message}", fmt_path(.path), fmt_line(.line))]
    Dem {
        /// The file.
        path: PathBuf,
        /// The line (ASCII grids), when known.
        line: Option<u64>,
        /// What is wrong.
        message: String,
    },
    /// The input exceeds a [`crate::gis::DemLimits`] bound (checked before allocating).
    #[error("{}: {what} exceeds the limit of {limit} (raise it in DemLimits)", fmt_path(.path))]
    LimitExceeded {
        /// The file.
        path: PathBuf,
        /// What is too large, with its size ("4000000 x 3000000 cells").
        what: String,
        /// The limit in force.
        limit: u64,
    },
    /// The TIFF decoder or encoder failed.
    #[error("{}: TIFF error: {source}", fmt_path(.path))]
    Tiff {
        /// The file.
        path: PathBuf,
        /// The decoder's error.
        #[source]
        source: tiff::TiffError,
    },
    /// A valid file uses a feature this reader does not support (a rotated GeoTIFF, several bands).
    #[error("{}: unsupported: {message}", fmt_path(.path))]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What is not supported.
        message: String,
    },
    /// GDAL/OGR could not open or read a source (its own message).
    #[error("{}: GDAL: {message}", fmt_path(.path))]
    Gdal {
        /// The file or directory (for a layer, `file|layername=NAME`).
        path: PathBuf,
        /// GDAL's message.
        message: String,
    },
    /// The layer asked for is not in a multi-layer source, or none was asked for and the
    /// source has several.
    #[error("{}: {}", fmt_path(.path), fmt_layer(.layer, .available))]
    Layer {
        /// The file or directory.
        path: PathBuf,
        /// The layer asked for (`None`: none was given).
        layer: Option<String>,
        /// The layers the source has.
        available: Vec<String>,
    },
    /// A vector layer holds no features.
    #[error("{}: the layer has no features", fmt_path(.path))]
    NoFeatures {
        /// The file (for a layer, `file|layername=NAME`).
        path: PathBuf,
    },
    /// Draping a trace failed (off the DEM or on nodata).
    #[error("trace \"{trace}\": {source}")]
    Drape {
        /// The trace id.
        trace: String,
        /// The draping error.
        #[source]
        source: DrapeError,
    },

    // ---- the caller asked for something impossible ----
    /// The file extension does not name a format this reader knows.
    #[error("{}: unknown format (extension); expected {expected}", fmt_path(.path))]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// The extensions that are understood.
        expected: &'static str,
    },
    /// A file given for a role holds another kind of data (a CSV table as the DEM, a
    /// raster as the traces).
    #[error("{}: {role} cannot be read from a {found}; give {expected}", fmt_path(.path))]
    WrongFileKind {
        /// The file.
        path: PathBuf,
        /// What the file is, by its extension ("CSV table", "Shapefile", ...).
        found: &'static str,
        /// What it was given as ("the DEM", "traces").
        role: &'static str,
        /// What that role takes.
        expected: &'static str,
    },
    /// The file needs GDAL/OGR but this build has no `gdal` feature.
    #[error("{}: reading {what} needs GDAL, but georibbon was built without the gdal feature (cargo build --features gdal)", fmt_path(.path))]
    NeedsGdal {
        /// The file.
        path: PathBuf,
        /// What it is ("a .gpkg vector source", "a .vrt raster").
        what: String,
    },
    /// In-memory data given to a writer or constructor is invalid.
    #[error("invalid {what}: {message}")]
    InvalidInput {
        /// What was being built or written.
        what: String,
        /// What is wrong.
        message: String,
    },

    // ---- the system ----
    /// Reading or writing a file failed.
    #[error("{}: {source}", fmt_path(.path))]
    Io {
        /// The file (empty only if the error came from a context without a path).
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: io::Error,
    },
}

impl From<io::Error> for GisError {
    /// An I/O error without its path; every function of this module attaches the path
    /// with [`GisError::in_file`] before returning.
    fn from(source: io::Error) -> Self {
        GisError::Io {
            path: PathBuf::new(),
            source,
        }
    }
}

impl GisError {
    /// Attach `path` to an error that has none: the one way a path reaches an error.
    ///
    /// The readers over [`std::io::Read`] do not know their file; their errors carry an
    /// empty path (printed as `(file unknown)`), and the `*_path` wrappers call this to
    /// name the file. A path already set (a sidecar `.dbf`, say) is kept.
    pub fn in_file(mut self, path: &Path) -> Self {
        let fill = |p: &mut PathBuf| {
            if p.as_os_str().is_empty() {
                *p = path.to_path_buf();
            }
        };
        match &mut self {
            GisError::MissingFile { main, .. } => fill(main),
            GisError::InvalidValue { at, .. } | GisError::InvalidOrientation { at, .. } => {
                fill(&mut at.path)
            }
            GisError::Shapefile { path: p, .. }
            | GisError::UnsupportedShape { path: p, .. }
            | GisError::StationsNotPoints { path: p, .. }
            | GisError::TracesNotLines { path: p, .. }
            | GisError::BadGeometry { path: p, .. }
            | GisError::MissingField { path: p, .. }
            | GisError::NoField { path: p, .. }
            | GisError::Damaged { path: p, .. }
            | GisError::Csv { path: p, .. }
            | GisError::NotUtf8 { path: p, .. }
            | GisError::Dem { path: p, .. }
            | GisError::Tiff { path: p, .. }
            | GisError::Unsupported { path: p, .. }
            | GisError::UnknownFormat { path: p, .. }
            | GisError::LimitExceeded { path: p, .. }
            | GisError::Gdal { path: p, .. }
            | GisError::Layer { path: p, .. }
            | GisError::NoFeatures { path: p }
            | GisError::NeedsGdal { path: p, .. }
            | GisError::WrongFileKind { path: p, .. }
            | GisError::Io { path: p, .. } => fill(p),
            GisError::Drape { .. } | GisError::InvalidInput { .. } => {}
        }
        self
    }
}

/// `io::Result` or `Result<_, GisError>` -> `Result<_, GisError>` naming the file (through
/// [`GisError::in_file`]).
pub(crate) trait IoContext<T> {
    fn at(self, path: &Path) -> Result<T, GisError>;
}

impl<T> IoContext<T> for io::Result<T> {
    fn at(self, path: &Path) -> Result<T, GisError> {
        self.map_err(|source| GisError::from(source).in_file(path))
    }
}

impl<T> IoContext<T> for Result<T, GisError> {
    fn at(self, path: &Path) -> Result<T, GisError> {
        self.map_err(|e| e.in_file(path))
    }
}

/// Write `bytes` to `path` atomically, with the path in any error.
pub(crate) fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), GisError> {
    use std::io::Write;
    crate::fsutil::write_atomic::<io::Error, _>(path, |w| w.write_all(bytes)).at(path)
}
