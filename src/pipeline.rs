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

use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::Deserialize;

use crate::gis::{
    self, Dem, DrapeOptions, Station, StationOptions, TieOptions, Trace, TraceOptions,
};
use crate::gocad::{self, CoordinateSystem, Object, PLine, TSurf, VSet};
use crate::orient::{interpolate_along, AlongOptions, KnotSpacing, Orientation, OrientedSample};
use crate::ribbon::{build_ribbon, Extent, Ribbon, RibbonOptions, Sweep};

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
    /// Reading an input failed.
    #[error(transparent)]
    Gis(#[from] gis::GisError),
    /// A trace could not be draped on the DEM.
    #[error("draping trace {trace:?} ({source_ref}) on the DEM {}: {source}", dem.display())]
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
    /// `[tie] station_field` / `trace_field` name a field a record lacks.
    #[error("tying stations to traces: {0}")]
    Tie(String),
    /// Two inputs declare different CRSs.
    #[error(
        "{} is in {other} but the DEM {} is in {dem_crs}: georibbon does not reproject yet; \
         reproject the data, or set inputs.crs_check = false if a .prj is wrong",
        path.display(),
        dem.display()
    )]
    CrsMismatch {
        /// The input whose CRS differs.
        path: PathBuf,
        /// Its CRS.
        other: String,
        /// The DEM.
        dem: PathBuf,
        /// The DEM's CRS.
        dem_crs: String,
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
    /// An I/O error on a named file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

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
    /// Tying options.
    pub tie: TieConfig,
    /// Orientation interpolation options.
    #[serde(default)]
    pub orient: OrientConfig,
    /// Ribbon options.
    pub ribbon: RibbonConfig,
    /// Outputs.
    #[serde(default)]
    pub output: OutputConfig,
}

fn default_name() -> String {
    "georibbon".into()
}

/// `[inputs]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Inputs {
    /// Polyline Shapefile of map traces.
    pub traces: PathBuf,
    /// Stations: a Point Shapefile (`.shp`) or a CSV file (`.csv`).
    pub stations: PathBuf,
    /// DEM: ESRI ASCII grid (`.asc`) or GeoTIFF (`.tif`).
    pub dem: PathBuf,
    /// Check that the traces' and stations' `.prj` name the DEM's CRS (default true).
    /// georibbon does not reproject yet: data in different CRSs would be combined as if
    /// they were the same. Set to false when the `.prj` files are known to be wrong.
    #[serde(default = "default_true")]
    pub crs_check: bool,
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
}

/// `[drape]`.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct DrapeConfig {
    /// Densification spacing in metres (default: the DEM cell size).
    pub spacing: Option<f64>,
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

fn attr_text(attrs: &[(String, gis::AttrValue)], field: &str) -> Option<String> {
    attrs
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(field))
        .map(|(_, v)| v.to_string().trim().to_string())
}

/// Tie each station to the nearest trace within the buffer, restricted to the traces
/// whose key matches the station's when `[tie] station_field` is set.
fn tie_stations(
    cfg: &Config,
    traces: &[DrapedTrace],
    stations: &[Station],
) -> Result<Vec<Option<gis::Tie>>, PipelineError> {
    let lines: Vec<Vec<DVec3>> = traces.iter().map(|t| t.points.clone()).collect();
    let xy: Vec<(f64, f64)> = stations.iter().map(|s| (s.x, s.y)).collect();
    let opts = TieOptions::new(cfg.tie.buffer);
    let Some(sfield) = &cfg.tie.station_field else {
        return Ok(gis::tie(&lines, &xy, &opts));
    };
    let bad = PipelineError::Tie;
    let mut trace_keys = Vec::with_capacity(traces.len());
    for t in traces {
        let key = match &cfg.tie.trace_field {
            None => t.trace.id.clone(),
            Some(f) => attr_text(&t.trace.attrs, f).ok_or_else(|| {
                bad(format!(
                    "trace_field {f:?}: trace {:?} (feature {}) has no such field",
                    t.trace.id, t.trace.feature
                ))
            })?,
        };
        trace_keys.push(key);
    }
    let mut station_keys = Vec::with_capacity(stations.len());
    for st in stations {
        let key = attr_text(&st.attrs, sfield).ok_or_else(|| {
            bad(format!(
                "station_field {sfield:?}: station {:?} ({}) has no such field",
                st.id, st.source
            ))
        })?;
        station_keys.push(key);
    }
    let mut out = vec![None; stations.len()];
    let mut keys: Vec<&String> = station_keys.iter().collect();
    keys.sort();
    keys.dedup();
    for key in keys {
        let tsel: Vec<usize> = (0..traces.len())
            .filter(|&i| &trace_keys[i] == key)
            .collect();
        if tsel.is_empty() {
            continue;
        }
        let ssel: Vec<usize> = (0..stations.len())
            .filter(|&i| &station_keys[i] == key)
            .collect();
        let sub_lines: Vec<Vec<DVec3>> = tsel.iter().map(|&i| lines[i].clone()).collect();
        let sub_xy: Vec<(f64, f64)> = ssel.iter().map(|&i| xy[i]).collect();
        for (k, tie) in gis::tie(&sub_lines, &sub_xy, &opts).into_iter().enumerate() {
            out[ssel[k]] = tie.map(|mut t| {
                t.trace = tsel[t.trace];
                t
            });
        }
    }
    Ok(out)
}

/// `[orient]`.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct OrientConfig {
    /// Knot sequence: `arc-length` (default) or `uniform`.
    #[serde(default)]
    pub knots: KnotsConfig,
}

/// Knot sequence names in the pipeline file.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum KnotsConfig {
    /// Arc-length knots.
    #[default]
    ArcLength,
    /// Uniform knots.
    Uniform,
}

/// `[ribbon]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct RibbonConfig {
    /// Down-dip width in metres.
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
    pub sweep: SweepConfig,
}

/// Sweep names in the pipeline file.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum SweepConfig {
    /// Down the dip vector.
    #[default]
    Dip,
    /// Perpendicular to the trace.
    AcrossTrace,
}

fn default_row_spacing() -> f64 {
    50.0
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

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            dir: default_out_dir(),
            stations: default_vs(),
            traces: default_pl(),
            ribbons: default_ts(),
        }
    }
}

impl Config {
    /// A configuration with the given inputs, buffer and down-dip width, and defaults for
    /// everything else (for callers that build it in code, like the CLI's `ribbon`).
    pub fn new(traces: PathBuf, stations: PathBuf, dem: PathBuf, buffer: f64, width: f64) -> Self {
        Self {
            name: default_name(),
            inputs: Inputs {
                traces,
                stations,
                dem,
                crs_check: true,
            },
            traces: TracesConfig::default(),
            stations: StationsConfig::default(),
            drape: DrapeConfig::default(),
            tie: TieConfig {
                buffer,
                station_field: None,
                trace_field: None,
            },
            orient: OrientConfig::default(),
            ribbon: RibbonConfig {
                width,
                up_width: 0.0,
                row_spacing: default_row_spacing(),
                sweep: SweepConfig::default(),
            },
            output: OutputConfig::default(),
        }
    }

    /// Check the values (distances positive and finite); `path` names the source.
    pub fn check(&self, path: &Path) -> Result<(), PipelineError> {
        self.validate(path)
    }

    /// Parse a pipeline file's text; `path` is used in messages.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, PipelineError> {
        let cfg: Config = toml::from_str(text).map_err(|e| PipelineError::Config {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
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
        if !(self.tie.buffer.is_finite() && self.tie.buffer > 0.0) {
            return Err(bad(
                "tie.buffer",
                self.tie.buffer,
                "must be a distance > 0 metres",
            ));
        }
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
        if self.ribbon.width + self.ribbon.up_width <= 0.0 {
            return Err(bad(
                "ribbon.width",
                self.ribbon.width,
                "the ribbon must have a width",
            ));
        }
        if !(self.ribbon.row_spacing.is_finite() && self.ribbon.row_spacing > 0.0) {
            return Err(bad(
                "ribbon.row_spacing",
                self.ribbon.row_spacing,
                "must be a distance > 0 metres",
            ));
        }
        if let Some(s) = self.drape.spacing {
            if !(s.is_finite() && s > 0.0) {
                return Err(bad("drape.spacing", s, "must be a distance > 0 metres"));
            }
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
        abs(&mut self.inputs.stations);
        abs(&mut self.inputs.dem);
        abs(&mut self.output.dir);
    }

    fn station_options(&self) -> StationOptions {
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
        o
    }
}

/// Observes the progress of a run (the CLI draws bars with it).
pub trait Progress {
    /// A stage starts with `total` steps (0 when unknown).
    fn stage(&mut self, _name: &str, _total: u64) {}
    /// `n` more steps of the current stage are done.
    fn advance(&mut self, _n: u64) {}
}

/// Progress that shows nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoProgress;
impl Progress for NoProgress {}

/// A map trace draped on the DEM.
#[derive(Debug, Clone, PartialEq)]
pub struct DrapedTrace {
    /// The trace as read.
    pub trace: Trace,
    /// Its vertices draped on the DEM (densified).
    pub points: Vec<DVec3>,
}

/// A station tied to a trace.
#[derive(Debug, Clone, PartialEq)]
pub struct TiedStation {
    /// The station as read.
    pub station: Station,
    /// Its position draped on the DEM.
    pub position: DVec3,
    /// Its orientation (polarity from the overturned flag).
    pub orientation: Orientation,
    /// The trace index it is tied to.
    pub trace: usize,
    /// Arc length along the draped trace of its foot point, metres.
    pub s: f64,
    /// Map distance from the trace, metres.
    pub offset: f64,
}

/// What a run produced, in memory.
#[derive(Debug, Clone)]
pub struct Model {
    /// Draped traces.
    pub traces: Vec<DrapedTrace>,
    /// Stations tied to traces.
    pub tied: Vec<TiedStation>,
    /// Ids of the stations outside every buffer.
    pub untied: Vec<String>,
    /// One ribbon per trace with at least one tied station: (trace index, ribbon).
    pub ribbons: Vec<(usize, Ribbon)>,
    /// The model CRS (the DEM's), for the GOCAD block.
    pub crs: Option<CoordinateSystem>,
    /// Notes for the user (traces without stations, polarity conflicts, ...).
    pub warnings: Vec<String>,
}

/// Read the DEM and the traces and drape every trace.
pub fn drape_traces(
    traces_path: &Path,
    dem_path: &Path,
    trace_opts: &TraceOptions,
    spacing: Option<f64>,
) -> Result<(Dem, Vec<DrapedTrace>), PipelineError> {
    let dem = Dem::read_path(dem_path)?;
    let traces = gis::read_traces(traces_path, trace_opts)?;
    let mut opts = DrapeOptions::default();
    if let Some(s) = spacing {
        opts = opts.with_spacing(gis::Spacing::Metres(s));
    }
    let mut out = Vec::with_capacity(traces.len());
    for t in traces {
        let points = gis::drape(&dem, &t.line, &opts).map_err(|source| PipelineError::Drape {
            trace: t.id.clone(),
            source_ref: format!(
                "{}, feature {} part {}",
                traces_path.display(),
                t.feature,
                t.part
            ),
            dem: dem_path.to_path_buf(),
            source,
        })?;
        out.push(DrapedTrace { trace: t, points });
    }
    Ok((dem, out))
}

/// Arc length at every vertex of a 3D polyline.
pub fn arc_lengths(points: &[DVec3]) -> Vec<f64> {
    let mut s = Vec::with_capacity(points.len());
    let mut acc = 0.0;
    for (i, p) in points.iter().enumerate() {
        if i > 0 {
            acc += (*p - points[i - 1]).length();
        }
        s.push(acc);
    }
    s
}

/// Run the stages on a configuration whose paths are already resolved.
pub fn build(cfg: &Config, progress: &mut dyn Progress) -> Result<Model, PipelineError> {
    progress.stage("reading and draping traces", 0);
    let mut trace_opts = TraceOptions::new();
    if let Some(f) = &cfg.traces.id_field {
        trace_opts = trace_opts.with_id_field(f.clone());
    }
    let (dem, traces) = drape_traces(
        &cfg.inputs.traces,
        &cfg.inputs.dem,
        &trace_opts,
        cfg.drape.spacing,
    )?;
    if cfg.inputs.crs_check {
        check_crs(
            &dem,
            &cfg.inputs.dem,
            &[&cfg.inputs.traces, &cfg.inputs.stations],
        )?;
    }
    progress.stage("reading stations", 0);
    let sopts = cfg.station_options();
    let stations = read_stations(&cfg.inputs.stations, &sopts)?;
    progress.stage("tying stations", stations.len() as u64);
    let ties = tie_stations(cfg, &traces, &stations)?;
    let mut tied = Vec::new();
    let mut untied = Vec::new();
    for (st, tie) in stations.into_iter().zip(ties) {
        progress.advance(1);
        let Some(tie) = tie else {
            untied.push(st.id.clone());
            continue;
        };
        let orientation = Orientation::from_dip_direction_deg(st.dip_deg, st.dip_direction_deg)
            .map_err(|source| PipelineError::Station {
                station: st.id.clone(),
                source_ref: st.source.to_string(),
                source,
            })?
            .with_overturned(st.overturned);
        let z =
            gis::drape_point(&dem, st.x, st.y).map_err(|source| PipelineError::StationDrape {
                station: st.id.clone(),
                source_ref: st.source.to_string(),
                x: st.x,
                y: st.y,
                source,
            })?;
        tied.push(TiedStation {
            position: z,
            orientation,
            trace: tie.trace,
            s: tie.s,
            offset: tie.offset,
            station: st,
        });
    }
    if tied.is_empty() {
        return Err(PipelineError::NothingTied {
            stations: untied.len(),
            buffer: cfg.tie.buffer,
        });
    }
    progress.stage("orienting and building ribbons", traces.len() as u64);
    let along = AlongOptions::default().with_knots(match cfg.orient.knots {
        KnotsConfig::ArcLength => KnotSpacing::ArcLength,
        KnotsConfig::Uniform => KnotSpacing::Uniform,
    });
    let extent = match (cfg.ribbon.up_width > 0.0, cfg.ribbon.width > 0.0) {
        (true, true) => Extent::Both {
            up: cfg.ribbon.up_width,
            down: cfg.ribbon.width,
        },
        (true, false) => Extent::UpDip(cfg.ribbon.up_width),
        _ => Extent::DownDip(cfg.ribbon.width),
    };
    let ropts = RibbonOptions::default()
        .with_sweep(match cfg.ribbon.sweep {
            SweepConfig::Dip => Sweep::DipVector,
            SweepConfig::AcrossTrace => Sweep::AcrossTrace,
        })
        .with_extent(extent)
        .with_row_spacing(cfg.ribbon.row_spacing);
    let mut ribbons = Vec::new();
    let mut warnings = Vec::new();
    for (ti, t) in traces.iter().enumerate() {
        progress.advance(1);
        let samples: Vec<OrientedSample> = tied
            .iter()
            .filter(|s| s.trace == ti)
            .map(|s| OrientedSample {
                s: s.s,
                orientation: s.orientation,
            })
            .collect();
        if samples.is_empty() {
            warnings.push(format!(
                "trace {:?} has no station within {} m: no ribbon",
                t.trace.id, cfg.tie.buffer
            ));
            continue;
        }
        let at = arc_lengths(&t.points);
        let orients =
            interpolate_along(&at, &samples, &along).map_err(|source| PipelineError::Orient {
                trace: t.trace.id.clone(),
                source,
            })?;
        let r =
            build_ribbon(&t.points, &orients, &ropts).map_err(|source| PipelineError::Ribbon {
                trace: t.trace.id.clone(),
                source,
            })?;
        if !r.upward_columns.is_empty() {
            warnings.push(format!(
                "ribbon of trace {:?} points upward at {} of its {} vertices: the stations' \
                 polarity disagrees along it (an overturned station not marked as such?)",
                t.trace.id,
                r.upward_columns.len(),
                r.columns
            ));
        }
        if !r.folded_triangles.is_empty() {
            warnings.push(format!(
                "ribbon of trace {:?}: {} of its {} triangles face away from the way-up side: \
                 the ribbon folds where the trace turns back across the sweep or bends more \
                 tightly than the ribbon is wide, or the stations' polarity disagrees (an \
                 overturned station not marked as such?)",
                t.trace.id,
                r.folded_triangles.len(),
                r.triangles.len()
            ));
        }
        ribbons.push((ti, r));
    }
    if !untied.is_empty() {
        warnings.push(format!(
            "{} station(s) farther than {} m from every trace were not used: {}",
            untied.len(),
            cfg.tie.buffer,
            untied.join(", ")
        ));
    }
    let crs = gocad_crs(&dem);
    Ok(Model {
        traces,
        tied,
        untied,
        ribbons,
        crs,
        warnings,
    })
}

/// The GOCAD coordinate-system block for a DEM's CRS: its WKT name (spaces replaced by
/// underscores, as GOCAD names are single tokens), or `None` when the DEM has no CRS.
pub fn gocad_crs(dem: &Dem) -> Option<CoordinateSystem> {
    let wkt = dem.crs_wkt.as_deref()?;
    let crs = gis::Crs::from_wkt(wkt);
    let name = match (crs.name, crs.epsg) {
        (Some(n), _) => n.split_whitespace().collect::<Vec<_>>().join("_"),
        (None, Some(e)) => format!("EPSG_{e}"),
        (None, None) => return None,
    };
    Some(CoordinateSystem::new(&name))
}

/// Two CRSs are taken as the same when both carry the same EPSG code, or else the same
/// name (ignoring case, spaces and underscores); a file without a `.prj` is not checked.
fn same_crs(a: &gis::Crs, b: &gis::Crs) -> bool {
    if let (Some(x), Some(y)) = (a.epsg, b.epsg) {
        return x == y;
    }
    let norm = |n: &Option<String>| {
        n.as_ref().map(|s| {
            s.chars()
                .filter(|c| c.is_alphanumeric())
                .collect::<String>()
                .to_ascii_lowercase()
        })
    };
    match (norm(&a.name), norm(&b.name)) {
        (Some(x), Some(y)) => x == y,
        _ => a.wkt.trim() == b.wkt.trim(),
    }
}

fn check_crs(dem: &Dem, dem_path: &Path, others: &[&PathBuf]) -> Result<(), PipelineError> {
    let mut dem_crs = match dem.crs_wkt.as_deref() {
        Some(wkt) => gis::Crs::from_wkt(wkt),
        None if dem.epsg.is_some() => gis::Crs::from_wkt(""),
        None => return Ok(()),
    };
    if dem_crs.epsg.is_none() {
        dem_crs.epsg = dem.epsg;
    }
    for p in others {
        if let Some(c) = gis::Crs::beside(p)? {
            if !same_crs(&c, &dem_crs) {
                return Err(PipelineError::CrsMismatch {
                    path: (*p).clone(),
                    other: c.label(),
                    dem: dem_path.to_path_buf(),
                    dem_crs: dem_crs.label(),
                });
            }
        }
    }
    Ok(())
}

/// Read stations from a `.shp` (Point) or `.csv` file, by extension.
pub fn read_stations(path: &Path, opts: &StationOptions) -> Result<Vec<Station>, PipelineError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    Ok(if ext == "shp" {
        gis::read_stations_shp(path, opts)?
    } else {
        gis::read_stations_csv(path, opts)?
    })
}

/// The GOCAD objects of a model: (stations VSet, traces PLine, ribbon TSurfs).
pub fn to_gocad(model: &Model, name: &str) -> Result<(VSet, PLine, Vec<TSurf>), PipelineError> {
    let mut vs = VSet::new(
        &format!("{name}_stations"),
        model.tied.iter().map(|t| t.position).collect(),
    );
    let dips = model.tied.iter().map(|t| t.orientation.dip_deg()).collect();
    let azis = model
        .tied
        .iter()
        .map(|t| t.orientation.dip_direction_deg())
        .collect();
    let pol = model
        .tied
        .iter()
        .map(|t| {
            if t.orientation.is_overturned() {
                -1.0
            } else {
                1.0
            }
        })
        .collect();
    let offs = model.tied.iter().map(|t| t.offset).collect();
    vs.add_property("dip", 1, dips)?;
    vs.add_property("dip_azimuth", 1, azis)?;
    vs.add_property("polarity", 1, pol)?;
    vs.add_property("offset", 1, offs)?;
    vs.crs = model.crs.clone();
    let lines: Vec<Vec<DVec3>> = model.traces.iter().map(|t| t.points.clone()).collect();
    let mut pl = PLine::from_polylines(&format!("{name}_traces"), &lines);
    pl.crs = model.crs.clone();
    let mut surfs = Vec::new();
    for (ti, r) in &model.ribbons {
        let mut ts = TSurf::from_triangles(
            &format!("{}_ribbon", model.traces[*ti].trace.id),
            r.points.clone(),
            r.triangles.clone(),
        );
        let mut dip = Vec::with_capacity(r.points.len());
        let mut azi = Vec::with_capacity(r.points.len());
        let mut pol = Vec::with_capacity(r.points.len());
        let mut off = Vec::with_capacity(r.points.len());
        for o in &r.orientations {
            for k in 0..r.rows {
                dip.push(o.dip_deg());
                azi.push(o.dip_direction_deg());
                pol.push(if o.is_overturned() { -1.0 } else { 1.0 });
                off.push(r.offsets[k]);
            }
        }
        ts.add_property("dip", 1, dip)?;
        ts.add_property("dip_azimuth", 1, azi)?;
        ts.add_property("polarity", 1, pol)?;
        ts.add_property("down_dip", 1, off)?;
        ts.crs = model.crs.clone();
        surfs.push(ts);
    }
    Ok((vs, pl, surfs))
}

/// What [`run`] wrote.
#[derive(Debug, Clone)]
pub struct Report {
    /// Traces read and draped.
    pub traces: usize,
    /// Stations tied.
    pub tied: usize,
    /// Stations not tied.
    pub untied: usize,
    /// Ribbons built.
    pub ribbons: usize,
    /// Triangles in all ribbons.
    pub triangles: usize,
    /// Files written.
    pub outputs: Vec<PathBuf>,
    /// Notes for the user.
    pub warnings: Vec<String>,
}

/// Run a pipeline file. `out_dir` overrides `output.dir`.
pub fn run(
    path: &Path,
    out_dir: Option<&Path>,
    progress: &mut dyn Progress,
) -> Result<Report, PipelineError> {
    let mut cfg = Config::from_path(path)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    cfg.resolve_paths(if base.as_os_str().is_empty() {
        Path::new(".")
    } else {
        &base
    });
    if let Some(d) = out_dir {
        cfg.output.dir = d.to_path_buf();
    }
    run_config(&cfg, progress)
}

/// Run a configuration whose paths are resolved, and write its outputs.
pub fn run_config(cfg: &Config, progress: &mut dyn Progress) -> Result<Report, PipelineError> {
    let model = build(cfg, progress)?;
    let (vs, pl, surfs) = to_gocad(&model, &cfg.name)?;
    let out = &cfg.output;
    let inputs = [&cfg.inputs.traces, &cfg.inputs.stations, &cfg.inputs.dem];
    let mut planned: Vec<(PathBuf, Vec<Object>)> = Vec::new();
    if !out.stations.is_empty() {
        planned.push((out.dir.join(&out.stations), vec![Object::VSet(vs)]));
    }
    if !out.traces.is_empty() {
        planned.push((out.dir.join(&out.traces), vec![Object::PLine(pl)]));
    }
    if !out.ribbons.is_empty() {
        planned.push((
            out.dir.join(&out.ribbons),
            surfs.into_iter().map(Object::TSurf).collect(),
        ));
    }
    let outputs = write_outputs(planned, &inputs, progress)?;
    Ok(Report::new(&model, outputs))
}

impl Report {
    /// The report of a model whose outputs were written to `outputs`.
    pub fn new(model: &Model, outputs: Vec<PathBuf>) -> Self {
        Report {
            traces: model.traces.len(),
            tied: model.tied.len(),
            untied: model.untied.len(),
            ribbons: model.ribbons.len(),
            triangles: model.ribbons.iter().map(|(_, r)| r.triangles.len()).sum(),
            outputs,
            warnings: model.warnings.clone(),
        }
    }
}

/// Write the planned GOCAD files (path, objects) after checking that none of them is one
/// of the `inputs`, creating missing folders. All of them are staged in temporary files
/// first and renamed into place together, so a failure leaves no output changed.
/// Returns the paths written.
pub fn write_outputs(
    planned: Vec<(PathBuf, Vec<Object>)>,
    inputs: &[&PathBuf],
    progress: &mut dyn Progress,
) -> Result<Vec<PathBuf>, PipelineError> {
    for (p, _) in &planned {
        check_not_input(p, inputs)?;
        if p.is_dir() {
            return Err(PipelineError::Io {
                path: p.clone(),
                source: std::io::Error::other("is a folder, not a file"),
            });
        }
    }
    progress.stage("writing GOCAD", planned.len() as u64);
    let mut staged = crate::fsutil::StagedFiles::new();
    for (p, objs) in &planned {
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|source| PipelineError::Io {
                path: dir.to_path_buf(),
                source,
            })?;
        }
        staged
            .stage::<gocad::GocadError, _>(p, |w| gocad::write(w, objs))
            .map_err(|source| PipelineError::Write {
                path: p.clone(),
                source,
            })?;
        progress.advance(1);
    }
    staged.commit().map_err(|source| PipelineError::Io {
        path: planned.first().map(|p| p.0.clone()).unwrap_or_default(),
        source,
    })
}

/// Refuse to write over an input file (same path after resolving links).
pub fn check_not_input(out: &Path, inputs: &[&PathBuf]) -> Result<(), PipelineError> {
    let canon = |p: &Path| std::fs::canonicalize(p).ok();
    if let Some(o) = canon(out) {
        for i in inputs {
            if canon(i).as_deref() == Some(o.as_path()) {
                return Err(PipelineError::OutputIsInput {
                    path: out.to_path_buf(),
                });
            }
        }
    }
    Ok(())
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
        assert_eq!(c.ribbon.row_spacing, 50.0);
        assert_eq!(c.output.ribbons, "ribbons.ts");
        assert_eq!(c.orient.knots, KnotsConfig::ArcLength);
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
    fn arc_lengths_closed_form() {
        let p = [
            DVec3::ZERO,
            DVec3::new(3.0, 4.0, 0.0),
            DVec3::new(3.0, 4.0, 12.0),
        ];
        assert_eq!(arc_lengths(&p), vec![0.0, 5.0, 17.0]);
    }
}
