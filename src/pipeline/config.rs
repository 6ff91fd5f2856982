//! The pipeline file's keys (`formats/pipeline.md`).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::PipelineError;
use crate::gis::{DrapeOptions, InvalidStations, Outside, Sampling, Spacing, StationOptions};
use crate::orient::{Extrapolation, Interpolation, KnotSpacing, Notation, ScalarInterpolation};
use crate::ribbon::{Sweep, WidthMode};
use crate::skeleton::{Axis, RibKind};
use crate::surface::Fixed;

/// A pipeline file (`formats/pipeline.md`). Unknown keys are errors.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Config {
    /// A name used in the GOCAD object names (default `georibbon`).
    #[serde(default = "default_name")]
    pub name: String,
    /// Input files.
    pub inputs: Inputs,
    /// How traces are read.
    #[serde(default)]
    pub traces: TracesConfig,
    /// How stations are read.
    #[serde(default)]
    pub stations: StationsConfig,
    /// Draping options.
    #[serde(default)]
    pub drape: DrapeConfig,
    /// Tying options (required when stations are given).
    #[serde(default)]
    pub tie: Option<TieConfig>,
    /// Orientation interpolation options.
    #[serde(default)]
    pub orient: OrientConfig,
    /// Ribbon options.
    pub ribbon: RibbonConfig,
    /// Comparing neighbouring ribbons of one surface.
    #[serde(default)]
    pub neighbours: NeighboursConfig,
    /// The skeleton of one horizon and its skinned surface (built when present).
    #[serde(default)]
    pub skeleton: Option<SkeletonConfig>,
    /// Discrete Smooth Interpolation of the skeleton surface (and of the ribbons with
    /// `[ribbon] smooth`).
    #[serde(default)]
    pub dsi: DsiConfig,
    /// Outputs.
    #[serde(default)]
    pub output: OutputConfig,
    /// How the run uses the machine: threads, streaming.
    #[serde(default)]
    pub run: RunConfig,
}

/// `[run]`: how a run uses the machine. Neither key changes a byte of the outputs.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct RunConfig {
    /// Worker threads for the stages that run across traces, stations and output
    /// objects; `None` (the default): rayon's choice (`RAYON_NUM_THREADS`, else one per
    /// core). The CLI's `--threads N` overrides it.
    #[serde(default)]
    pub threads: Option<usize>,
    /// Stream the ribbons to their file as they are built, a batch of traces at a time,
    /// instead of holding every ribbon in memory (default true). Used only where it
    /// gives the same files: GOCAD output only, unique trace ids, and no stage that
    /// needs every ribbon at once (`[traces] horizon_field` neighbours, `[ribbon]
    /// smooth` or `thickness`, `[skeleton]`); otherwise the run holds the model.
    #[serde(default = "default_true")]
    pub stream: bool,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            threads: None,
            stream: true,
        }
    }
}

fn default_name() -> String {
    "georibbon".into()
}

/// `[inputs]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Inputs {
    /// Polyline Shapefile of map traces (with the `gdal` feature, any OGR vector source:
    /// `.gpkg`, `.geojson`, `.gdb`, ...).
    pub traces: PathBuf,
    /// The layer of a multi-layer traces source (GeoPackage, File Geodatabase, ...);
    /// absent: the only layer.
    #[serde(default)]
    pub traces_layer: Option<String>,
    /// Stations: a Point Shapefile (`.shp`) or a CSV file (`.csv`), with the `gdal`
    /// feature any OGR vector source. Optional when the orientations come from trace
    /// attributes or the traces' geometry.
    #[serde(default)]
    pub stations: Option<PathBuf>,
    /// The layer of a multi-layer stations source; absent: the only layer.
    #[serde(default)]
    pub stations_layer: Option<String>,
    /// DEM: ESRI ASCII grid (`.asc`) or GeoTIFF (`.tif`); with the `gdal` feature any
    /// raster GDAL reads.
    pub dem: PathBuf,
    /// Read the CRS of every input and reproject traces and stations into the model
    /// CRS (default true). `false` trusts the inputs: no check and no reprojection,
    /// coordinates are combined as they are (for files whose `.prj` is wrong and
    /// cannot be overridden with `traces_crs` / `stations_crs` / `dem_crs`).
    #[serde(default = "default_true")]
    pub crs_check: bool,
    /// The traces' CRS (`EPSG:n`, WKT or a PROJ string), instead of their `.prj`.
    #[serde(default)]
    pub traces_crs: Option<String>,
    /// The stations' CRS, instead of their `.prj`.
    #[serde(default)]
    pub stations_crs: Option<String>,
    /// The DEM's CRS, instead of its `.prj` or GeoTIFF GeoKeys.
    #[serde(default)]
    pub dem_crs: Option<String>,
    /// The model CRS, in which every output is written: projected, in metres (default:
    /// the DEM's).
    #[serde(default)]
    pub model_crs: Option<String>,
}

impl Inputs {
    /// The CRS options of these inputs.
    pub fn crs_inputs(&self) -> super::CrsInputs {
        super::CrsInputs {
            traces: self.traces_crs.clone(),
            stations: self.stations_crs.clone(),
            dem: self.dem_crs.clone(),
            model: self.model_crs.clone(),
            trust: !self.crs_check,
            traces_layer: self.traces_layer.clone(),
            stations_layer: self.stations_layer.clone(),
        }
    }

    /// Every input file (traces, stations when given, DEM).
    pub fn paths(&self) -> Vec<&PathBuf> {
        let mut v = vec![&self.traces];
        v.extend(self.stations.as_ref());
        v.push(&self.dem);
        v
    }
}

fn default_true() -> bool {
    true
}

/// `[traces]`.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct TracesConfig {
    /// The id field (detected when absent).
    pub id_field: Option<String>,
    /// A field holding each trace's dip (degrees, number or numeric text): the
    /// orientation of a trace with no tied station (faults).
    pub dip_field: Option<String>,
    /// The traces' dip direction field (degrees).
    pub dip_direction_field: Option<String>,
    /// The traces' strike field (right-hand rule), instead of a dip direction field.
    pub strike_field: Option<String>,
    /// A field holding each trace's ribbon width (down-dip, metres), instead of
    /// `[ribbon] width`.
    pub width_field: Option<String>,
    /// A field naming the surface (horizon, unit) a trace belongs to: ribbons of traces
    /// with the same value are compared with each other (`[neighbours]`).
    pub horizon_field: Option<String>,
}

/// `[stations]`: field names (each detected when absent).
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct StationsConfig {
    /// Id field.
    pub id_field: Option<String>,
    /// Dip field.
    pub dip_field: Option<String>,
    /// Dip direction field.
    pub dip_direction_field: Option<String>,
    /// Strike field (right-hand rule), instead of a dip direction.
    pub strike_field: Option<String>,
    /// Overturned flag field.
    pub overturned_field: Option<String>,
    /// CSV x column.
    pub x_field: Option<String>,
    /// CSV y column.
    pub y_field: Option<String>,
    /// One text field holding the whole orientation, in `notation`, instead of the dip
    /// and azimuth fields.
    pub orientation_field: Option<String>,
    /// The notation of `orientation_field`: `dip-direction/dip` (default),
    /// `dip/dip-direction` or `strike/dip`.
    #[serde(default)]
    pub notation: Notation,
    /// Rows with unusable values: `error` (default) or `skip` (left out and listed in
    /// the run's warnings).
    #[serde(default)]
    pub invalid: InvalidStations,
}

/// `[drape]`.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct DrapeConfig {
    /// Densification spacing in metres (default: the DEM cell size).
    pub spacing: Option<f64>,
    /// Where the DEM has no value: `error` (default), `split` or `nearest`.
    #[serde(default)]
    pub outside: Outside,
    /// `bilinear` (default) or `bicubic`.
    #[serde(default)]
    pub sampling: Sampling,
    /// Metres added to every draped elevation (default 0).
    #[serde(default)]
    pub z_offset: f64,
}

/// `[tie]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct TieConfig {
    /// Buffer distance in metres: stations farther from every trace are not used.
    pub buffer: f64,
    /// A station field naming the trace a station belongs to (a unit, a contact, a
    /// fault name): when set, a station is tied only to traces whose `trace_field` (or,
    /// without one, whose id) has the same value — so a bedding station beside a fault
    /// is not tied to the fault.
    pub station_field: Option<String>,
    /// The trace field matched against `station_field` (default: the trace id).
    pub trace_field: Option<String>,
}

/// `[orient]`.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct OrientConfig {
    /// Knot sequence: `arc-length` (default) or `uniform`.
    #[serde(default)]
    pub knots: KnotSpacing,
    /// Interpolation between controls: `spherical` (shape-preserving, the default) or
    /// `c2` (a C2 spline of the normal's components; may overshoot).
    #[serde(default)]
    pub interpolation: Interpolation,
    /// Beyond the end controls: `hold` (default) or `decay` (towards the trace's mean
    /// orientation over `decay_distance`).
    #[serde(default)]
    pub extrapolation: Extrapolation,
    /// Distance over which `decay` reaches the mean orientation, metres.
    pub decay_distance: Option<f64>,
    /// Which orientation wins on a trace that has both tied stations and attribute
    /// values: `stations` (default) or `trace`.
    #[serde(default)]
    pub prefer: OrientationPriority,
    /// Derive the orientation of traces with neither stations nor attributes from
    /// their draped 3D shape (moving-window plane fit).
    #[serde(default)]
    pub from_geometry: bool,
    /// Arc length of the plane-fit window, metres (default 500).
    pub window: Option<f64>,
}

/// Which orientation wins where a trace has both tied stations and attribute values.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum OrientationPriority {
    /// Tied stations win; the trace's attributes serve traces without stations.
    #[default]
    Stations,
    /// The trace's attributes win; stations serve traces without attribute values.
    Trace,
}

/// `[ribbon]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct RibbonConfig {
    /// Down-dip width in metres (0 when `[traces] width_field` gives each trace's).
    #[serde(default)]
    pub width: f64,
    /// Up-dip width in metres (default 0).
    #[serde(default)]
    pub up_width: f64,
    /// Spacing of rows across the ribbon in metres (default 50).
    #[serde(default = "default_row_spacing")]
    pub row_spacing: f64,
    /// Direction of the rows: `dip` (down the dip vector, the default) or
    /// `across-trace` (perpendicular to the trace).
    #[serde(default)]
    pub sweep: Sweep,
    /// How `width` is measured: `along-dip` (within the plane, the default) or `depth`
    /// (the ribbon reaches that depth below the trace whatever the dip).
    #[serde(default)]
    pub width_mode: WidthMode,
    /// Remove the triangles where a ribbon overlaps itself (default false: kept and
    /// reported).
    #[serde(default)]
    pub trim_folds: bool,
    /// Also write each ribbon as a closed slab of this thickness on its way-up side,
    /// metres.
    pub thickness: Option<f64>,
    /// Smooth each ribbon with DSI (border fixed) before it is written.
    #[serde(default)]
    pub smooth: bool,
    /// Numeric station fields interpolated along each trace and written as per-vertex
    /// properties of its ribbon (`attr_` + the field name), constant across its width.
    #[serde(default)]
    pub carry: Vec<String>,
    /// How the carried fields are interpolated between stations (default `pchip`).
    #[serde(default)]
    pub carry_interpolation: ScalarInterpolation,
    /// Farther than this along the trace from the nearest station with a value, a
    /// carried field (and the lineation) has the no-data value, metres (default: no
    /// limit).
    pub carry_reach: Option<f64>,
    /// A lineation to carry: the stations' plunge and trend fields, `["PLUNGE",
    /// "TREND"]`, interpolated on the sphere into an `ESIZES 3` property.
    pub carry_lineation: Option<Vec<String>>,
    /// Write each trace's numeric fields as per-ribbon properties and its text fields
    /// as `*georibbon*NAME` keys of the ribbon's GOCAD header.
    #[serde(default)]
    pub carry_trace_fields: bool,
}

impl RibbonConfig {
    /// Whether anything is carried onto the ribbons.
    pub fn carries(&self) -> bool {
        !self.carry.is_empty() || self.carry_lineation.is_some() || self.carry_trace_fields
    }
}

/// `[skeleton]`: slicing planes along the axis, a depth line, ribs, the skin.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct SkeletonConfig {
    /// The `[traces] horizon_field` value of the traces that form the surface; absent:
    /// every trace with a ribbon.
    pub horizon: Option<String>,
    /// The structure's axis: `"auto"` (the π-axis of the ribbons' normals, the default)
    /// or `"TREND/PLUNGE"` in degrees.
    pub axis: Option<String>,
    /// Slice along this curve instead of a straight axis (a non-cylindrical fold):
    /// planes normal to its tangent at stations along it (CSV with x, y, z columns, or a
    /// GOCAD PLine: the hinge or trough line).
    pub slice_curve: Option<PathBuf>,
    /// Slicing planes every this many metres along the axis.
    pub slice_spacing: Option<f64>,
    /// Or this many slicing planes (default 20).
    pub slices: Option<usize>,
    /// A depth line (CSV with x, y, z columns, or a GOCAD PLine/VSet); absent: estimated
    /// from the limbs' dips.
    pub depth_line: Option<PathBuf>,
    /// The rib curve: `spline` (default) or `bezier`.
    #[serde(default)]
    pub rib: RibKind,
    /// Weight of a Bézier rib's middle control point (default 1).
    pub bezier_weight: Option<f64>,
    /// Points per rib (default 41).
    pub rib_samples: Option<usize>,
    /// A scalar property to interpolate over the surface by DSI from `property_values`
    /// (written as a property of that name).
    pub property: Option<String>,
    /// The control values of `property`: a CSV file with x, y, z and a value column, or
    /// a GOCAD VSet/PLine with a property (named `property_field`, default `property`).
    pub property_values: Option<PathBuf>,
    /// The column or VSet property of `property_values` holding the values.
    pub property_field: Option<String>,
    /// Weight of each control value (default 1).
    pub property_weight: Option<f64>,
    /// Hard control values: the vertex nearest to each control takes its value.
    #[serde(default)]
    pub property_hard: bool,
    /// How the ribs are skinned: `triangles` (default: the loft, smoothed by DSI) or
    /// `nurbs` (one exact NURBS surface through the ribs' curves, tessellated to
    /// `skin_tolerance`, not smoothed).
    #[serde(default)]
    pub skin: crate::skeleton::SkinKind,
    /// Chordal tolerance of the NURBS skin's tessellation, metres (default 1).
    pub skin_tolerance: Option<f64>,
}

/// `[dsi]`: smoothing of the skeleton surface.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct DsiConfig {
    /// Smooth the skeleton surface (default true).
    #[serde(default = "default_true")]
    pub enabled: bool,
    /// Weight of each vertex's own position against the roughness (default 0.1).
    pub data_weight: Option<f64>,
    /// Vertices held fixed: `border` (default) or `none`.
    #[serde(default)]
    pub fixed: Fixed,
}

impl Default for DsiConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            data_weight: None,
            fixed: Fixed::default(),
        }
    }
}

/// `[neighbours]`: ribbons of one surface (same `[traces] horizon_field` value).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct NeighboursConfig {
    /// Ribbons closer than this are compared, metres (default 200).
    #[serde(default = "default_neighbour_distance")]
    pub distance: f64,
    /// Flip a ribbon whose polarity disagrees with the majority of its neighbours
    /// (never one with an overturned station).
    #[serde(default)]
    pub align: bool,
}

fn default_neighbour_distance() -> f64 {
    200.0
}

impl Default for NeighboursConfig {
    fn default() -> Self {
        Self {
            distance: default_neighbour_distance(),
            align: false,
        }
    }
}

fn default_row_spacing() -> f64 {
    crate::ribbon::DEFAULT_ROW_SPACING
}

/// `[output]`: file names inside `dir`; an empty name skips that output.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct OutputConfig {
    /// Output folder (relative to the pipeline file), created if missing.
    #[serde(default = "default_out_dir")]
    pub dir: PathBuf,
    /// VSet of the tied stations.
    #[serde(default = "default_vs")]
    pub stations: String,
    /// PLine of the draped traces.
    #[serde(default = "default_pl")]
    pub traces: String,
    /// TSurf of the ribbons (one object per ribbon).
    #[serde(default = "default_ts")]
    pub ribbons: String,
    /// TSurf of the solid ribbons (written when `[ribbon] thickness` is set).
    #[serde(default = "default_solids")]
    pub solids: String,
    /// TSurf of the skeleton's surface (written with `[skeleton]`).
    #[serde(default = "default_surface")]
    pub surface: String,
    /// PLine of the ribs, one ILINE each.
    #[serde(default = "default_ribs")]
    pub ribs: String,
    /// VSet of the ribs' control nodes.
    #[serde(default = "default_rib_nodes")]
    pub rib_nodes: String,
    /// PLine of the depth line (its points in the slicing planes).
    #[serde(default = "default_depth_line")]
    pub depth_line: String,
    /// CSV table of the tied stations' ids and input records, one row per vertex of the
    /// stations VSet in its order (written with the VSet).
    #[serde(default = "default_stations_csv")]
    pub stations_csv: String,
    /// PointZ Shapefile of the tied stations (default empty: not written).
    #[serde(default)]
    pub stations_shp: String,
    /// PolylineZ Shapefile of the draped traces (default empty: not written).
    #[serde(default)]
    pub traces_shp: String,
    /// JSON report of the run: counts, the files written, every warning with its kind,
    /// every untied station (default empty: not written).
    #[serde(default)]
    pub report: String,
    /// The formats every output is written in: `gocad` (the names above) and any of
    /// `obj`, `vtk`, `vtp`, `ply`, `dxf`, `glb`, `csv` (the same names with that
    /// extension). Default `["gocad"]`.
    #[serde(default = "default_formats")]
    pub formats: Vec<crate::export::Format>,
}

fn default_formats() -> Vec<crate::export::Format> {
    vec![crate::export::Format::Gocad]
}

fn default_out_dir() -> PathBuf {
    PathBuf::from("out")
}
fn default_vs() -> String {
    "stations.vs".into()
}
fn default_pl() -> String {
    "traces.pl".into()
}
fn default_ts() -> String {
    "ribbons.ts".into()
}
fn default_solids() -> String {
    "solids.ts".into()
}
fn default_surface() -> String {
    "surface.ts".into()
}
fn default_ribs() -> String {
    "ribs.pl".into()
}
fn default_rib_nodes() -> String {
    "rib_nodes.vs".into()
}
fn default_depth_line() -> String {
    "depth_line.pl".into()
}
fn default_stations_csv() -> String {
    "stations_tied.csv".into()
}

/// An output-name error's text without the file name it starts with (the caller names
/// the key and the file).
fn strip_path(e: &crate::export::ExportError, file: &str) -> String {
    let text = e.to_string();
    text.strip_prefix(&format!("{file}: "))
        .map(str::to_string)
        .unwrap_or(text)
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            dir: default_out_dir(),
            stations: default_vs(),
            traces: default_pl(),
            ribbons: default_ts(),
            solids: default_solids(),
            surface: default_surface(),
            ribs: default_ribs(),
            rib_nodes: default_rib_nodes(),
            depth_line: default_depth_line(),
            stations_csv: default_stations_csv(),
            stations_shp: String::new(),
            traces_shp: String::new(),
            report: String::new(),
            formats: default_formats(),
        }
    }
}

/// A TOML error in one paragraph: `line L, column C: what` (1-based, from the error's
/// span) with, for an unknown key, the nearest known one ("did you mean ...?"); not the
/// parser's multi-line snippet.
fn toml_message(text: &str, e: &toml::de::Error) -> String {
    let what = e.message().trim_end().replace('\n', " ");
    let Some(span) = e.span() else {
        return what;
    };
    let before = &text[..span.start.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    let hint = unknown_key_hint(&what);
    format!("line {line}, column {column}: {what}{hint}")
}

/// For serde's "unknown field `x`, expected one of `a`, `b`": "; did you mean `b`?" when
/// a known key is within two edits of `x`.
fn unknown_key_hint(what: &str) -> String {
    let Some(rest) = what.strip_prefix("unknown field `") else {
        return String::new();
    };
    let Some((key, known)) = rest.split_once('`') else {
        return String::new();
    };
    let best = known
        .split('`')
        .skip(1)
        .step_by(2)
        .map(|k| (edit_distance(key, k), k))
        .min();
    match best {
        Some((d, k)) if d <= 2 => format!("; did you mean `{k}`?"),
        _ => String::new(),
    }
}

/// The Levenshtein distance between two short strings (in chars).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for j in 0..b.len() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != b[j]))
                .min(row[j] + 1)
                .min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

impl Config {
    /// A configuration with the given inputs and down-dip width, and defaults for
    /// everything else (for callers that build it in code, like the CLI's `ribbon`);
    /// stations need a `tie` buffer too ([`Config::with_stations`]).
    pub fn new(traces: PathBuf, dem: PathBuf, width: f64) -> Self {
        Self {
            name: default_name(),
            inputs: Inputs {
                traces,
                traces_layer: None,
                stations: None,
                stations_layer: None,
                dem,
                crs_check: true,
                traces_crs: None,
                stations_crs: None,
                dem_crs: None,
                model_crs: None,
            },
            traces: TracesConfig::default(),
            stations: StationsConfig::default(),
            drape: DrapeConfig::default(),
            tie: None,
            orient: OrientConfig::default(),
            ribbon: RibbonConfig {
                width,
                up_width: 0.0,
                row_spacing: default_row_spacing(),
                sweep: Sweep::default(),
                width_mode: WidthMode::default(),
                trim_folds: false,
                thickness: None,
                smooth: false,
                carry: Vec::new(),
                carry_interpolation: ScalarInterpolation::default(),
                carry_reach: None,
                carry_lineation: None,
                carry_trace_fields: false,
            },
            neighbours: NeighboursConfig::default(),
            skeleton: None,
            dsi: DsiConfig::default(),
            output: OutputConfig::default(),
            run: RunConfig::default(),
        }
    }

    /// Use these stations, tied within `buffer` metres of a trace.
    pub fn with_stations(mut self, stations: PathBuf, buffer: f64) -> Self {
        self.inputs.stations = Some(stations);
        self.tie = Some(TieConfig {
            buffer,
            station_field: None,
            trace_field: None,
        });
        self
    }

    /// Check the values (distances positive and finite) of a configuration built in
    /// code, such as from command-line options: errors are [`PipelineError::Options`].
    pub fn check(&self) -> Result<(), PipelineError> {
        self.validate(Path::new("")).map_err(|e| match e {
            PipelineError::Config { message, .. } => PipelineError::Options { message },
            other => other,
        })
    }

    /// Parse a pipeline file's text; `path` is used in messages.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, PipelineError> {
        let cfg: Config = toml::from_str(text).map_err(|e| PipelineError::Config {
            path: path.to_path_buf(),
            message: toml_message(text, &e),
        })?;
        cfg.validate(path)?;
        Ok(cfg)
    }

    /// Read and parse a pipeline file.
    pub fn from_path(path: &Path) -> Result<Self, PipelineError> {
        let text = std::fs::read_to_string(path).map_err(|source| PipelineError::ReadConfig {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    fn validate(&self, path: &Path) -> Result<(), PipelineError> {
        let bad = |key: &str, v: f64, why: &str| PipelineError::Config {
            path: path.to_path_buf(),
            message: format!("{key} = {v}: {why}"),
        };
        let msg = |message: String| PipelineError::Config {
            path: path.to_path_buf(),
            message,
        };
        for (key, file) in [
            ("output.stations_shp", &self.output.stations_shp),
            ("output.traces_shp", &self.output.traces_shp),
        ] {
            let is_shp = Path::new(file)
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("shp"));
            if !file.is_empty() && !is_shp {
                return Err(msg(format!(
                    "{key} = {file:?}: a Shapefile output must end in .shp (or be empty: not \
                     written)"
                )));
            }
        }
        if self.run.threads == Some(0) {
            return Err(msg(
                "run.threads = 0: give at least 1 thread (or leave it out: one per core)".into(),
            ));
        }
        let o = &self.output;
        for (key, file, kind) in [
            ("output.stations", &o.stations, "VSet"),
            ("output.traces", &o.traces, "PLine"),
            ("output.ribbons", &o.ribbons, "TSurf"),
            ("output.solids", &o.solids, "TSurf"),
            ("output.surface", &o.surface, "TSurf"),
            ("output.ribs", &o.ribs, "PLine"),
            ("output.rib_nodes", &o.rib_nodes, "VSet"),
            ("output.depth_line", &o.depth_line, "PLine"),
        ] {
            if !file.is_empty() {
                crate::export::check_output_name(
                    Path::new(file),
                    &[kind],
                    &crate::export::Format::ALL,
                )
                .map_err(|e| msg(format!("{key} = {file:?}: {}", strip_path(&e, file))))?;
            }
        }
        let is_json = Path::new(&self.output.report)
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        if !self.output.report.is_empty() && !is_json {
            return Err(msg(format!(
                "output.report = {:?}: the report is JSON and must end in .json (or be empty: \
                 not written)",
                self.output.report
            )));
        }
        match (&self.inputs.stations, &self.tie) {
            (Some(_), None) => {
                return Err(msg(
                    "inputs.stations is given but [tie] buffer is missing: say how far from a \
                     trace a station may lie (e.g. [tie] buffer = 100.0)"
                        .into(),
                ))
            }
            (_, Some(t)) if !(t.buffer.is_finite() && t.buffer > 0.0) => {
                return Err(bad("tie.buffer", t.buffer, "must be a distance > 0 metres"));
            }
            _ => {}
        }
        let t = &self.traces;
        let has_attr = t.dip_field.is_some();
        if has_attr != (t.dip_direction_field.is_some() || t.strike_field.is_some()) {
            return Err(msg(
                "traces.dip_field needs traces.dip_direction_field or traces.strike_field, and \
                 they need traces.dip_field"
                    .into(),
            ));
        }
        if t.dip_direction_field.is_some() && t.strike_field.is_some() {
            return Err(msg(
                "give traces.dip_direction_field or traces.strike_field, not both".into(),
            ));
        }
        if self.inputs.stations.is_none() && !has_attr && !self.orient.from_geometry {
            return Err(msg(
                "no orientation source: give inputs.stations, [traces] dip_field with \
                 dip_direction_field (or strike_field), or [orient] from_geometry = true"
                    .into(),
            ));
        }
        if let Some(w) = self.orient.window {
            if !(w.is_finite() && w > 0.0) {
                return Err(bad("orient.window", w, "must be a distance > 0 metres"));
            }
        }
        if let Some(d) = self.orient.decay_distance {
            if !(d.is_finite() && d > 0.0) {
                return Err(bad(
                    "orient.decay_distance",
                    d,
                    "must be a distance > 0 metres",
                ));
            }
        }
        if self.orient.extrapolation == Extrapolation::Decay && self.orient.decay_distance.is_none()
        {
            return Err(msg(
                "orient.extrapolation = \"decay\" needs orient.decay_distance (metres)".into(),
            ));
        }
        if let Some(th) = self.ribbon.thickness {
            if !(th.is_finite() && th > 0.0) {
                return Err(bad(
                    "ribbon.thickness",
                    th,
                    "must be a thickness > 0 metres",
                ));
            }
        }
        if let Some(sk) = &self.skeleton {
            if sk.horizon.is_some() && self.traces.horizon_field.is_none() {
                return Err(msg(
                    "[skeleton] horizon needs [traces] horizon_field (the field it is a value of)"
                        .into(),
                ));
            }
            if let Some(a) = sk
                .axis
                .as_deref()
                .filter(|a| !a.eq_ignore_ascii_case("auto"))
            {
                Axis::parse(a).map_err(|e| msg(format!("skeleton.axis: {e}")))?;
                if sk.slice_curve.is_some() {
                    return Err(msg(
                        "give skeleton.axis or skeleton.slice_curve, not both: a curve's planes follow \
                         its own tangent"
                            .into(),
                    ));
                }
            }
            match (sk.slice_spacing, sk.slices) {
                (Some(_), Some(_)) => {
                    return Err(msg(
                        "give skeleton.slice_spacing or skeleton.slices, not both".into(),
                    ))
                }
                (Some(d), None) if !(d.is_finite() && d > 0.0) => {
                    return Err(bad(
                        "skeleton.slice_spacing",
                        d,
                        "must be a distance > 0 metres",
                    ))
                }
                (None, Some(n)) if n < 2 => {
                    return Err(msg(format!(
                        "skeleton.slices = {n}: at least 2 planes make a surface"
                    )))
                }
                _ => {}
            }
            if let Some(w) = sk.bezier_weight {
                if !(w.is_finite() && w > 0.0) {
                    return Err(bad("skeleton.bezier_weight", w, "must be a weight > 0"));
                }
            }
            if sk.property.is_some() != sk.property_values.is_some() {
                return Err(msg(
                    "[skeleton] property and property_values go together: the property's \
                     name and the file of its control values"
                        .into(),
                ));
            }
            if let Some(w) = sk.property_weight {
                if !(w.is_finite() && w >= 0.0) {
                    return Err(bad("skeleton.property_weight", w, "must be a weight >= 0"));
                }
            }
            if let Some(n) = sk.rib_samples {
                if n < 2 {
                    return Err(msg(format!(
                        "skeleton.rib_samples = {n}: a rib needs at least 2 points"
                    )));
                }
            }
            if let Some(t) = sk.skin_tolerance {
                if !(t.is_finite() && t > 0.0) {
                    return Err(bad(
                        "skeleton.skin_tolerance",
                        t,
                        "must be a number of metres > 0",
                    ));
                }
            }
        }
        if let Some(w) = self.dsi.data_weight {
            if !(w.is_finite() && w >= 0.0) {
                return Err(bad("dsi.data_weight", w, "must be a weight >= 0"));
            }
        }
        if !(self.neighbours.distance.is_finite() && self.neighbours.distance > 0.0) {
            return Err(bad(
                "neighbours.distance",
                self.neighbours.distance,
                "must be a distance > 0 metres",
            ));
        }
        let per_trace_width = self.traces.width_field.is_some();
        if !(self.ribbon.width.is_finite() && self.ribbon.width >= 0.0) {
            return Err(bad(
                "ribbon.width",
                self.ribbon.width,
                "must be a distance >= 0 metres",
            ));
        }
        if !(self.ribbon.up_width.is_finite() && self.ribbon.up_width >= 0.0) {
            return Err(bad(
                "ribbon.up_width",
                self.ribbon.up_width,
                "must be a distance >= 0 metres",
            ));
        }
        if self.ribbon.width + self.ribbon.up_width <= 0.0 && !per_trace_width {
            return Err(msg(format!(
                "ribbon.width = {}: the ribbon must have a width (give [ribbon] width, \
                 up_width, or [traces] width_field)",
                self.ribbon.width
            )));
        }
        if !(self.ribbon.row_spacing.is_finite() && self.ribbon.row_spacing > 0.0) {
            return Err(bad(
                "ribbon.row_spacing",
                self.ribbon.row_spacing,
                "must be a distance > 0 metres",
            ));
        }
        if let Some(r) = self.ribbon.carry_reach {
            if !(r.is_finite() && r >= 0.0) {
                return Err(bad(
                    "ribbon.carry_reach",
                    r,
                    "must be a distance >= 0 metres",
                ));
            }
        }
        if let Some(l) = &self.ribbon.carry_lineation {
            if l.len() != 2 {
                return Err(msg(format!(
                    "ribbon.carry_lineation = {l:?}: give two station fields, the plunge's and \
                     the trend's, e.g. [\"PLUNGE\", \"TREND\"]"
                )));
            }
        }
        if (!self.ribbon.carry.is_empty() || self.ribbon.carry_lineation.is_some())
            && self.inputs.stations.is_none()
        {
            return Err(msg(
                "ribbon.carry and ribbon.carry_lineation carry station fields: they need \
                 inputs.stations"
                    .into(),
            ));
        }
        if let Some(s) = self.drape.spacing {
            if !(s.is_finite() && s > 0.0) {
                return Err(bad("drape.spacing", s, "must be a distance > 0 metres"));
            }
        }
        if !self.drape.z_offset.is_finite() {
            return Err(bad(
                "drape.z_offset",
                self.drape.z_offset,
                "must be a finite number of metres",
            ));
        }
        Ok(())
    }

    /// Make every relative path absolute against `base` (the pipeline file's folder).
    pub fn resolve_paths(&mut self, base: &Path) {
        let abs = |p: &mut PathBuf| {
            if p.is_relative() {
                *p = base.join(&*p);
            }
        };
        abs(&mut self.inputs.traces);
        if let Some(st) = &mut self.inputs.stations {
            abs(st);
        }
        abs(&mut self.inputs.dem);
        abs(&mut self.output.dir);
        if let Some(sk) = self.skeleton.as_mut() {
            for d in [
                sk.depth_line.as_mut(),
                sk.slice_curve.as_mut(),
                sk.property_values.as_mut(),
            ]
            .into_iter()
            .flatten()
            {
                abs(d);
            }
        }
    }

    pub(crate) fn station_options(&self) -> StationOptions {
        let s = &self.stations;
        let mut o = StationOptions::new();
        let set = |o: StationOptions,
                   f: &Option<String>,
                   w: fn(StationOptions, String) -> StationOptions| match f {
            Some(v) => w(o, v.clone()),
            None => o,
        };
        o = set(o, &s.id_field, |o, v| o.with_id_field(v));
        o = set(o, &s.dip_field, |o, v| o.with_dip_field(v));
        o = set(o, &s.dip_direction_field, |o, v| {
            o.with_dip_direction_field(v)
        });
        o = set(o, &s.strike_field, |o, v| o.with_strike_field(v));
        o = set(o, &s.overturned_field, |o, v| o.with_overturned_field(v));
        o = set(o, &s.x_field, |o, v| o.with_x_field(v));
        o = set(o, &s.y_field, |o, v| o.with_y_field(v));
        if let Some(f) = &s.orientation_field {
            o = o.with_orientation_field(f.clone(), s.notation);
        }
        o = set(o, &self.inputs.stations_layer, |o, v| o.with_layer(v));
        o.with_invalid(s.invalid)
    }

    /// The draping options of `[drape]`.
    pub fn drape_options(&self) -> DrapeOptions {
        let d = &self.drape;
        DrapeOptions::new()
            .with_spacing(d.spacing.map_or(Spacing::CellSize, Spacing::Metres))
            .with_outside(d.outside)
            .with_sampling(d.sampling)
            .with_z_offset(d.z_offset)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
[inputs]
traces = "t.shp"
stations = "s.csv"
dem = "d.tif"
[tie]
buffer = 100.0
[ribbon]
width = 300.0
"#;

    #[test]
    fn config_minimal_gets_defaults() {
        let c = Config::from_toml(MINIMAL, Path::new("p.toml")).unwrap();
        assert_eq!(c.ribbon.row_spacing, crate::ribbon::DEFAULT_ROW_SPACING);
        assert_eq!(c.output.ribbons, "ribbons.ts");
        assert_eq!(c.orient.knots, KnotSpacing::ArcLength);
    }

    #[test]
    fn config_drape_and_station_options_are_read() {
        let c = Config::from_toml(MINIMAL, Path::new("p.toml")).unwrap();
        assert_eq!(c.drape_options(), DrapeOptions::new());
        assert_eq!(c.station_options().invalid, InvalidStations::Error);
        let text = MINIMAL.to_string()
            + "[drape]\noutside = \"split\"\nsampling = \"bicubic\"\nz_offset = -2.5\n\
               spacing = 5.0\n[stations]\ninvalid = \"skip\"\n";
        let c = Config::from_toml(&text, Path::new("p.toml")).unwrap();
        assert_eq!(
            c.drape_options(),
            DrapeOptions::new()
                .with_outside(Outside::Split)
                .with_sampling(Sampling::Bicubic)
                .with_z_offset(-2.5)
                .with_spacing(Spacing::Metres(5.0))
        );
        assert_eq!(c.station_options().invalid, InvalidStations::Skip);
        for bad in [
            "outside = \"skip\"",
            "sampling = \"cubic\"",
            "z_offset = nan",
        ] {
            let e = Config::from_toml(
                &(MINIMAL.to_string() + "[drape]\n" + bad + "\n"),
                Path::new("p.toml"),
            )
            .unwrap_err()
            .to_string();
            assert!(e.contains("p.toml"), "{bad}: {e}");
        }
    }

    #[test]
    fn config_unknown_key_is_named() {
        let text = MINIMAL.replace("width = 300.0", "width = 300.0\nwidht = 3");
        let e = Config::from_toml(&text, Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("widht") && e.contains("p.toml"), "{e}");
    }

    #[test]
    fn config_bad_values_are_named() {
        for (from, to, key) in [
            ("buffer = 100.0", "buffer = -1.0", "tie.buffer"),
            ("width = 300.0", "width = nan", "ribbon.width"),
            ("width = 300.0", "width = 0.0", "ribbon.width"),
        ] {
            let e = Config::from_toml(&MINIMAL.replace(from, to), Path::new("p.toml"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(key), "{to}: {e}");
        }
        let e = Config::from_toml(
            &MINIMAL.replace("[tie]\nbuffer = 100.0\n", ""),
            Path::new("p.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("tie"), "{e}");
    }

    #[test]
    fn config_skeleton_and_dsi_sections_are_checked() {
        let ok = MINIMAL.to_string()
            + "[traces]\nhorizon_field = \"unit\"\n[skeleton]\nhorizon = \"S\"\naxis = \"20/10\"\n\
               slices = 12\nrib = \"bezier\"\n[dsi]\ndata_weight = 0.5\nfixed = \"none\"\n";
        let c = Config::from_toml(&ok, Path::new("p.toml")).unwrap();
        let sk = c.skeleton.as_ref().unwrap();
        assert_eq!((sk.slices, sk.rib), (Some(12), RibKind::Bezier));
        assert_eq!((c.dsi.data_weight, c.dsi.fixed), (Some(0.5), Fixed::None));
        assert!(c.dsi.enabled);
        for (from, to, want) in [
            ("horizon_field = \"unit\"\n", "", "horizon_field"),
            ("axis = \"20/10\"", "axis = \"20/100\"", "skeleton.axis"),
            (
                "slices = 12",
                "slices = 12\nslice_spacing = 100.0",
                "not both",
            ),
            ("slices = 12", "slices = 1", "skeleton.slices"),
            ("data_weight = 0.5", "data_weight = -1.0", "dsi.data_weight"),
            ("rib = \"bezier\"", "rib = \"cubic\"", "cubic"),
        ] {
            let e = Config::from_toml(&ok.replace(from, to), Path::new("p.toml"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(want) && e.contains("p.toml"), "{to}: {e}");
        }
    }
}
