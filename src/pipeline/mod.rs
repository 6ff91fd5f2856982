//! The whole flow from one TOML file: read traces, stations and a DEM; drape; tie;
//! orient; build ribbons; write GOCAD ASCII. The CLI's `run`, `drape` and `ribbon`
//! subcommands are thin layers over this module.
//!
//! The keys of the pipeline file are specified in `formats/pipeline.md`. Paths in the
//! file are relative to the file's own folder.
//!
//! Everything is computed in memory first; only when every stage has succeeded are the
//! outputs written, each to a temporary file renamed into place, so a failed run leaves
//! no output at all.
//!
//! The module is split by concern: `config` (the file's keys), `stages` (reading,
//! draping, tying, orienting, building ribbons in memory) and `output` (GOCAD objects,
//! writing, the report).

use std::path::PathBuf;

use crate::gis;
use crate::gocad;

mod carry;
mod config;
mod georef;
mod output;
mod par;
mod stages;
mod values;
mod warning;

pub use carry::{carried_name, Carried, CarriedProperty, HEADER_PREFIX, LINEATION_PROPERTY};
pub use config::{
    Config, DrapeConfig, DsiConfig, Inputs, NeighboursConfig, OrientConfig, OrientationPriority,
    OutputConfig, RibbonConfig, RunConfig, SkeletonConfig, StationsConfig, TieConfig, TracesConfig,
};
pub use georef::{dem_crs, gocad_crs, gocad_crs_of, CrsInputs, DemInfo, Georef};
pub use output::{
    check_not_input, draped_traces_for_shapefile, in_formats, numeric_attribute_properties, run,
    run_config, run_with, stations_table, tied_stations_for_shapefile, to_gocad, write_outputs,
    write_outputs_and_files, GocadObjects, Report, SkeletonObjects, ATTR_PREFIX,
    STATIONS_TABLE_KEYS, STATION_TIE_FIELDS,
};
pub use stages::{
    build, drape_traces, drape_traces_in, read_dem, read_points, read_stations, DrapeReport,
    DrapedTrace, Model, ModelRibbon, ModelSkeleton, NoProgress, OrientationSource, Progress,
    RunDem, TiedStation, NO_VALUE_NUMBERS, NO_VALUE_TEXTS,
};
pub use values::{read_values, ValuePoints};
pub use warning::{summarise, Warning, WarningKind};

/// What to do about a point that cannot be sampled (off the DEM, or nodata).
fn outside_hint(e: &gis::DrapeError) -> &'static str {
    match e {
        gis::DrapeError::Sample { .. } => {
            " (--outside split keeps the pieces on valid cells, --outside nearest takes the \
             nearest valid cell's value; [drape] outside in a pipeline file)"
        }
        _ => "",
    }
}

/// Errors of the pipeline, each naming the file and the feature, station or key.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// The pipeline file could not be read.
    #[error("cannot read pipeline file {}: {source}", path.display())]
    ReadConfig {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The pipeline file is not valid (unknown key, wrong type, missing key, bad value).
    #[error("pipeline file {}: {message}", path.display())]
    Config {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line and key.
        message: String,
    },
    /// Options given in code or on the command line are not valid.
    #[error("invalid options: {message}")]
    Options {
        /// What is wrong, with the key and value.
        message: String,
    },
    /// Reading an input failed.
    #[error(transparent)]
    Gis(#[from] gis::GisError),
    /// A trace could not be draped on the DEM.
    #[error("draping trace {trace:?} ({source_ref}) on the DEM {}: {source}{}", dem.display(), outside_hint(source))]
    Drape {
        /// The trace id.
        trace: String,
        /// Where it was read from.
        source_ref: String,
        /// The DEM file.
        dem: PathBuf,
        /// What went wrong.
        source: gis::DrapeError,
    },
    /// A station could not be draped.
    #[error("station {station:?} ({source_ref}) at ({x}, {y}): {source}")]
    StationDrape {
        /// The station id.
        station: String,
        /// Where it was read from.
        source_ref: String,
        /// Easting.
        x: f64,
        /// Northing.
        y: f64,
        /// What went wrong.
        source: gis::SampleError,
    },
    /// A station's orientation is invalid.
    #[error("station {station:?} ({source_ref}): {source}")]
    Station {
        /// The station id.
        station: String,
        /// Where it was read from.
        source_ref: String,
        /// What went wrong.
        source: crate::orient::OrientError,
    },
    /// Orientations could not be interpolated along a trace.
    #[error("orienting trace {trace:?}: {source}")]
    Orient {
        /// The trace id.
        trace: String,
        /// What went wrong.
        source: crate::orient::OrientError,
    },
    /// A ribbon could not be built.
    #[error("ribbon of trace {trace:?}: {source}")]
    Ribbon {
        /// The trace id.
        trace: String,
        /// What went wrong.
        source: crate::ribbon::RibbonError,
    },
    /// A trace's attribute field (dip, dip direction, width, horizon) is missing or
    /// holds a value that is not what the field is for.
    #[error(
        "trace {trace:?} ({source_ref}), field \"{field}\": value {value:?} is not {expected}"
    )]
    TraceField {
        /// The trace id.
        trace: String,
        /// The file, feature and part.
        source_ref: String,
        /// The field.
        field: String,
        /// The value as written.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A trace lacks a field the configuration names.
    #[error("trace {trace:?} ({source_ref}) has no field \"{field}\"; its fields are: {}", available.join(", "))]
    NoTraceField {
        /// The trace id.
        trace: String,
        /// The file, feature and part.
        source_ref: String,
        /// The field asked for.
        field: String,
        /// The fields the trace has.
        available: Vec<String>,
    },
    /// A carried station field (`[ribbon] carry`, `carry_lineation`) holds a value that
    /// is not what the field is for.
    #[error(
        "station {station:?} ({source_ref}), field \"{field}\": value {value:?} is not {expected}"
    )]
    StationField {
        /// The station id.
        station: String,
        /// The file and record (1-based).
        source_ref: String,
        /// The field.
        field: String,
        /// The value as written.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// No tied station has a field the configuration names.
    #[error("{}: no station has a field \"{field}\"; the stations' fields are: {}", path.display(), available.join(", "))]
    NoStationField {
        /// The stations file.
        path: PathBuf,
        /// The field asked for.
        field: String,
        /// The fields the stations have.
        available: Vec<String>,
    },
    /// `[tie] station_field` / `trace_field` name a field a record lacks.
    #[error("tying stations to traces: {0}")]
    Tie(String),
    /// A CRS cannot be read, or the coordinates cannot be transformed between two CRSs.
    #[error("{what}: {source}{hint}")]
    Crs {
        /// Which input (file, key) or point.
        what: String,
        /// What went wrong, naming the CRSs.
        source: gis::CrsError,
        /// What to do about it (may be empty).
        hint: String,
    },
    /// The model CRS is geographic.
    #[error(
        "the model CRS {crs}{} is geographic (longitude/latitude in degrees): ribbon widths, \
         tie buffers, spacings and the 3D outputs are in metres, so the model needs a \
         projected CRS; choose one with --model-crs EPSG:n or [inputs] model_crs{hint}",
        if *chosen { "" } else { " (the DEM's)" }
    )]
    GeographicModel {
        /// The CRS.
        crs: String,
        /// Whether it was chosen (else it is the DEM's).
        chosen: bool,
        /// A suggestion.
        hint: String,
    },
    /// `[tie] station_field` is set and none of its values is a trace's id (or
    /// `trace_field` value), so no station can be tied.
    #[error(
        "tie.station_field {station_field:?}: no station's value matches {}; stations have \
         {station_values}, traces have {trace_values}; check the field names and that the \
         values are written alike",
        match trace_field {
            Some(f) => format!("a trace's {f:?} value (tie.trace_field)"),
            None => "a trace id".to_string(),
        }
    )]
    TieKeysUnmatched {
        /// The stations' field.
        station_field: String,
        /// The traces' field (`None`: the trace id).
        trace_field: Option<String>,
        /// Some of the stations' values, quoted.
        station_values: String,
        /// Some of the traces' keys, quoted.
        trace_values: String,
    },
    /// No station was within the buffer of any trace.
    #[error(
        "none of the {stations} stations lies within {buffer} m of a trace: no ribbon can be \
         built (raise tie.buffer, or check that traces and stations share a CRS)"
    )]
    NothingTied {
        /// Stations read.
        stations: usize,
        /// The buffer.
        buffer: f64,
    },
    /// The skeleton could not be built.
    #[error("skeleton of {what}: {source}")]
    Skeleton {
        /// Which traces (the horizon).
        what: String,
        /// What went wrong.
        source: crate::skeleton::SkeletonError,
    },
    /// A surface patch (the NURBS skin) could not be built.
    #[error("{what}: {source}")]
    Patch {
        /// Which surface.
        what: String,
        /// What went wrong.
        source: crate::patch::PatchError,
    },
    /// A surface could not be smoothed.
    #[error("smoothing {what}: {source}")]
    Surface {
        /// Which surface.
        what: String,
        /// What went wrong.
        source: crate::surface::SurfaceError,
    },
    /// A points file (depth line) could not be used.
    #[error("{}: {message}", path.display())]
    Points {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// An output path is one of the inputs.
    #[error("output {} is also an input: refusing to overwrite it", path.display())]
    OutputIsInput {
        /// The path.
        path: PathBuf,
    },
    /// Writing GOCAD failed.
    #[error(transparent)]
    Gocad(#[from] gocad::GocadError),
    /// Writing an output file failed.
    #[error("writing {}: {source}", path.display())]
    Write {
        /// The output file.
        path: PathBuf,
        /// What went wrong.
        source: gocad::GocadError,
    },
    /// An output's name does not say what it holds (see
    /// [`crate::export::check_output_name`]).
    #[error(transparent)]
    OutputName(crate::export::ExportError),
    /// Writing an output file in an export format failed.
    #[error("writing {}: {source}", path.display())]
    Export {
        /// The output file.
        path: PathBuf,
        /// What went wrong.
        source: crate::export::ExportError,
    },
    /// An I/O error on a named file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}
