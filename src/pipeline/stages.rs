//! The stages, in memory: read, drape, tie, orient, build ribbons.

use std::path::{Path, PathBuf};

use glam::DVec3;

use super::{Config, PipelineError};
use crate::curve::polyline_arc_lengths;
use crate::gis::{
    self, Dem, DrapeOptions, Station, StationOptions, TieOptions, Trace, TraceOptions,
};
use crate::gocad::CoordinateSystem;
use crate::orient::{interpolate_along, AlongOptions, Orientation, OrientedSample};
use crate::ribbon::{build_ribbon, Extent, Ribbon, RibbonOptions};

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
    let along = AlongOptions::default().with_knots(cfg.orient.knots);
    let extent = match (cfg.ribbon.up_width > 0.0, cfg.ribbon.width > 0.0) {
        (true, true) => Extent::Both {
            up: cfg.ribbon.up_width,
            down: cfg.ribbon.width,
        },
        (true, false) => Extent::UpDip(cfg.ribbon.up_width),
        _ => Extent::DownDip(cfg.ribbon.width),
    };
    let ropts = RibbonOptions::default()
        .with_sweep(cfg.ribbon.sweep)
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
        let at = polyline_arc_lengths(&t.points);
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
                "ribbon of trace {:?}: {} of its {} triangles fold over (face away from the \
                 way-up side), where the trace doubles back across the dip, as it does in \
                 valleys, or where stations' polarity disagrees; see formats/pipeline.md",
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
