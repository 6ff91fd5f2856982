//! The one layer that calls the georibbon library: every library signature the Python
//! package relies on is named here (and nowhere else), so a change of one at a merge is
//! fixed in this file. It knows nothing of Python: plain Rust values in and out, errors
//! as a [`Failure`] with the command line's message text.
//!
//! The compositions follow the CLI's (`src/cli/run.rs` `drape`, `src/cli/tie.rs`,
//! `src/cli/curve.rs` `build`, `src/cli/dsi.rs`) so that the same inputs give the same
//! numbers to the last bit; `python/tests` compares them with the CLI's outputs.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use georibbon::curve::{self, ParamCurve};
use georibbon::gis::{self, Dem, DrapeOptions, Outside, Sampling, Spacing, TieOptions, TiePoint};
use georibbon::gocad::{self, Object};
use georibbon::pipeline::{self, Config};
use glam::DVec3;

/// Which exception a failure becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Area {
    /// Bad arguments given from Python.
    Input,
    /// GIS inputs, draping, tying.
    Gis,
    /// GOCAD reading and writing.
    Gocad,
    /// Curves.
    Curve,
    /// Pipeline configuration and stages.
    Pipeline,
    /// Meshes and DSI.
    Surface,
}

/// An error: its area and the message the command line prints for it.
#[derive(Debug, Clone)]
pub struct Failure {
    /// The exception class.
    pub area: Area,
    /// The message.
    pub message: String,
}

impl Failure {
    fn input(message: impl Into<String>) -> Self {
        Failure {
            area: Area::Input,
            message: message.into(),
        }
    }
}

/// The CLI's message for a library error: the text of the error and its causes, each
/// once ([`georibbon::message_of_error`]).
fn fail<E: std::error::Error + 'static>(area: Area, e: E) -> Failure {
    Failure {
        area,
        message: georibbon::message_of_error(&e),
    }
}

/// A pipeline error: GIS errors under it are GIS errors.
fn fail_pipeline(e: pipeline::PipelineError) -> Failure {
    let area = match &e {
        pipeline::PipelineError::Gis(_) | pipeline::PipelineError::Drape { .. } => Area::Gis,
        pipeline::PipelineError::Options { .. } | pipeline::PipelineError::Config { .. } => {
            Area::Input
        }
        _ => Area::Pipeline,
    };
    fail(area, e)
}

/// One of a closed set of option values, by its CLI spelling (the library's serde
/// names): `"split"` -> [`Outside::Split`].
fn choice<T: serde::de::DeserializeOwned>(what: &str, value: &str) -> Result<T, Failure> {
    use serde::de::value::{Error as DeError, StrDeserializer};
    use serde::de::IntoDeserializer;
    let d: StrDeserializer<'_, DeError> = value.into_deserializer();
    T::deserialize(d).map_err(|e| Failure::input(format!("{what}={value:?}: {e}")))
}

/// Points as one flat `x, y, z, x, y, z, ...` buffer.
pub fn flatten(pts: &[DVec3]) -> Vec<f64> {
    let mut flat = Vec::with_capacity(pts.len() * 3);
    for p in pts {
        flat.extend_from_slice(&[p.x, p.y, p.z]);
    }
    flat
}

/// A DEM shared between calls (and threads): held whole, or a tiled GeoTIFF decoded
/// tile by tile as the traces touch it ([`pipeline::RunDem`], as `georibbon run` opens
/// its DEM; both sample the same values).
#[derive(Debug, Clone)]
pub struct DemHandle {
    dem: Arc<pipeline::RunDem>,
    /// The file it was read from.
    pub path: Option<String>,
}

impl DemHandle {
    /// Open a DEM as the CLI's pipeline does ([`pipeline::RunDem::open`]: a tiled
    /// GeoTIFF on demand, any other DEM read whole by [`pipeline::read_dem`]).
    pub fn open(path: &Path) -> Result<Self, Failure> {
        let dem = pipeline::RunDem::open(path).map_err(fail_pipeline)?;
        Ok(DemHandle {
            dem: Arc::new(dem),
            path: Some(path.display().to_string()),
        })
    }

    /// A DEM from its cells (row 0 = north) and `[x0, y0, dx, dy]`.
    pub fn from_parts(
        ncols: usize,
        nrows: usize,
        t: [f64; 4],
        data: Vec<f64>,
        nodata: Option<f64>,
        crs_wkt: Option<String>,
        epsg: Option<u32>,
    ) -> Result<Self, Failure> {
        let transform = gis::GeoTransform {
            x0: t[0],
            y0: t[1],
            dx: t[2],
            dy: t[3],
        };
        let dem = Dem::new(ncols, nrows, transform, data)
            .map_err(|e| fail(Area::Input, e))?
            .with_nodata(nodata)
            .with_crs_wkt(crs_wkt)
            .with_epsg(epsg);
        Ok(DemHandle {
            dem: Arc::new(pipeline::RunDem::Whole(dem)),
            path: None,
        })
    }

    /// `(ncols, nrows)`.
    pub fn shape(&self) -> (usize, usize) {
        use georibbon::gis::DemSource;
        (self.dem.ncols(), self.dem.nrows())
    }

    /// `[x0, y0, dx, dy]`.
    pub fn transform(&self) -> [f64; 4] {
        use georibbon::gis::DemSource;
        let t = self.dem.transform();
        [t.x0, t.y0, t.dx, t.dy]
    }

    /// The EPSG code.
    pub fn epsg(&self) -> Option<u32> {
        use georibbon::pipeline::DemInfo;
        self.dem.epsg()
    }

    /// The CRS WKT.
    pub fn crs_wkt(&self) -> Option<String> {
        use georibbon::pipeline::DemInfo;
        self.dem.crs_wkt().map(str::to_string)
    }

    /// For a tiled GeoTIFF opened on demand: (tiles in the file, tiles decoded so far,
    /// the most held at once); `None` for a DEM held whole.
    pub fn tiles(&self) -> Option<(usize, u64, usize)> {
        self.dem
            .tile_stats()
            .map(|s| (s.chunks, s.decoded, s.peak_cached))
    }

    /// The file, or `(array)`.
    pub fn label(&self) -> String {
        self.path.clone().unwrap_or_else(|| "(array)".to_string())
    }
}

/// The draping options of `georibbon drape` (`--spacing`, `--outside`, `--sampling`,
/// `--z-offset`), as [`Config::drape_options`] makes them.
pub fn drape_options(
    spacing: Option<f64>,
    outside: &str,
    sampling: &str,
    z_offset: f64,
) -> Result<DrapeOptions, Failure> {
    let outside: Outside = choice("outside", outside)?;
    let sampling: Sampling = choice("sampling", sampling)?;
    Ok(DrapeOptions::new()
        .with_spacing(spacing.map_or(Spacing::CellSize, Spacing::Metres))
        .with_outside(outside)
        .with_sampling(sampling)
        .with_z_offset(z_offset))
}

/// Draped pieces (flat x, y, z buffers) and the line of each.
pub struct Draped {
    /// Each piece's points, flat.
    pub pieces: Vec<Vec<f64>>,
    /// The index of the input line of each piece.
    pub line_of_piece: Vec<usize>,
    /// Pieces of fewer than 2 points dropped (`outside="split"`).
    pub dropped: usize,
}

/// Drape every line on the DEM in the DEM's CRS: [`gis::drape_parts`], the call
/// `georibbon drape` makes when the traces are in the DEM's CRS. A failure names the
/// line by its label (or its 1-based number) and the DEM, as the CLI names the trace.
pub fn drape_all(
    dem: &DemHandle,
    lines: &[geo::LineString<f64>],
    labels: Option<&[String]>,
    opts: &DrapeOptions,
) -> Result<Draped, Failure> {
    let mut out = Draped {
        pieces: Vec::new(),
        line_of_piece: Vec::new(),
        dropped: 0,
    };
    for (k, line) in lines.iter().enumerate() {
        let d = gis::drape_parts(dem.dem.as_ref(), line, opts).map_err(|e| {
            let label = labels
                .and_then(|l| l.get(k).cloned())
                .unwrap_or_else(|| format!("line {}", k + 1));
            let mut f = fail(Area::Gis, e);
            f.message = format!("draping {label} on the DEM {}: {}", dem.label(), f.message);
            f
        })?;
        out.dropped += d.dropped;
        for p in d.parts {
            out.pieces.push(flatten(&p));
            out.line_of_piece.push(k);
        }
    }
    Ok(out)
}

/// The Rust drape alone ([`gis::drape_parts`] of every line), for timing: the number
/// of points draped.
pub fn drape_points_only(
    dem: &DemHandle,
    lines: &[geo::LineString<f64>],
    opts: &DrapeOptions,
) -> Result<usize, Failure> {
    let mut n = 0;
    for line in lines {
        let d = gis::drape_parts(dem.dem.as_ref(), line, opts).map_err(|e| fail(Area::Gis, e))?;
        n += d.parts.iter().map(Vec::len).sum::<usize>();
    }
    Ok(n)
}

/// Draped traces of a file, as `georibbon drape` drapes them
/// ([`pipeline::drape_traces_in`]: the CRS check and reprojection into the model CRS,
/// then each trace part draped): the pieces and each piece's 0-based
/// `(feature, part, piece)`, and the CLI's warnings.
pub struct DrapedFile {
    /// Each piece's points, flat.
    pub pieces: Vec<Vec<f64>>,
    /// `(feature, part, piece)` of each piece.
    pub at: Vec<(usize, usize, usize)>,
    /// The trace id of each piece.
    pub ids: Vec<String>,
    /// The warnings the CLI prints (CRS, drape).
    pub warnings: Vec<String>,
}

/// `georibbon drape --traces T --dem D` in memory; `opts` by flag name with
/// underscores (`spacing`, `outside`, `sampling`, `z_offset`, `id_field`, `layer`, the
/// CRS flags).
pub fn drape_file(
    traces: &Path,
    dem: &Path,
    opts: &HashMap<String, String>,
) -> Result<DrapedFile, Failure> {
    let get = |k: &str| opts.get(k).cloned();
    let mut topts = gis::TraceOptions::new();
    if let Some(f) = get("id_field") {
        topts = topts.with_id_field(f);
    }
    if let Some(l) = get("layer") {
        topts = topts.with_layer(l);
    }
    let spacing = match get("spacing") {
        Some(v) => Some(
            v.parse::<f64>()
                .map_err(|_| Failure::input(format!("spacing={v:?}: not a number")))?,
        ),
        None => None,
    };
    let z_offset = match get("z_offset") {
        Some(v) => v
            .parse::<f64>()
            .map_err(|_| Failure::input(format!("z_offset={v:?}: not a number")))?,
        None => 0.0,
    };
    let mut cfg = Config::new(traces.to_path_buf(), dem.to_path_buf(), 0.0);
    cfg.drape.spacing = spacing;
    cfg.drape.outside = choice("outside", &get("outside").unwrap_or("error".into()))?;
    cfg.drape.sampling = choice("sampling", &get("sampling").unwrap_or("bilinear".into()))?;
    cfg.drape.z_offset = z_offset;
    cfg.inputs.traces_crs = get("traces_crs");
    cfg.inputs.dem_crs = get("dem_crs");
    cfg.inputs.model_crs = get("model_crs");
    cfg.inputs.crs_check = get("no_crs_check").is_none_or(|v| v != "true");
    let (_, georef, draped, report) = pipeline::drape_traces_in(
        traces,
        None,
        dem,
        &cfg.inputs.crs_inputs(),
        &topts,
        &cfg.drape_options(),
    )
    .map_err(fail_pipeline)?;
    let mut warnings = georef.warnings.clone();
    warnings.extend(report.messages());
    Ok(DrapedFile {
        at: draped
            .iter()
            .map(|t| (t.trace.feature, t.trace.part, t.piece))
            .collect(),
        ids: draped.iter().map(|t| t.trace.id.clone()).collect(),
        pieces: draped.iter().map(|t| flatten(&t.points)).collect(),
        warnings,
    })
}

/// The columns of `georibbon tie`'s CSV (`formats/ties.md`); `angle` and `foot_z` are
/// NaN where the CSV cell is empty.
#[derive(Debug, Default)]
pub struct TieTable {
    /// Station id.
    pub station_id: Vec<String>,
    /// Trace id.
    pub trace_id: Vec<String>,
    /// Part of the trace's feature (0-based).
    pub part: Vec<usize>,
    /// Piece of the draped part (0-based).
    pub piece: Vec<usize>,
    /// Arc length along the line at the foot point.
    pub s: Vec<f64>,
    /// Map distance from the station to the foot point.
    pub distance: Vec<f64>,
    /// `left`, `right` or `on`.
    pub side: Vec<String>,
    /// Strike angle to the trace, degrees.
    pub angle: Vec<f64>,
    /// Station easting.
    pub x: Vec<f64>,
    /// Station northing.
    pub y: Vec<f64>,
    /// Foot point.
    pub foot_x: Vec<f64>,
    /// Foot point.
    pub foot_y: Vec<f64>,
    /// Foot point elevation (with a DEM).
    pub foot_z: Vec<f64>,
    /// The warnings the CLI prints.
    pub warnings: Vec<String>,
}

/// `georibbon tie`, composed as `src/cli/tie.rs` composes it. `opts` holds the
/// command line's other options by flag name without dashes and with underscores
/// (`spacing`, `outside`, `sampling`, `z_offset`, `dip_field`, `trace_id_field`, ...).
pub fn tie_table(
    traces_path: &Path,
    stations_path: &Path,
    dem_path: Option<&Path>,
    buffer: f64,
    max_angle: Option<f64>,
    all: bool,
    opts: &HashMap<String, String>,
) -> Result<TieTable, Failure> {
    if !(buffer.is_finite() && buffer > 0.0) {
        return Err(Failure::input(format!(
            "--buffer {buffer}: must be a distance > 0 metres"
        )));
    }
    if let Some(m) = max_angle {
        if !(m.is_finite() && (0.0..=90.0).contains(&m)) {
            return Err(Failure::input(format!(
                "--max-angle {m}: must be an angle within [0, 90] degrees (strike is axial)"
            )));
        }
    }
    let get = |k: &str| opts.get(k).cloned();
    let num = |k: &str| -> Result<Option<f64>, Failure> {
        get(k)
            .map(|v| {
                v.parse::<f64>()
                    .map_err(|_| Failure::input(format!("{k}={v:?}: not a number")))
            })
            .transpose()
    };
    let mut cfg = Config::new(
        traces_path.to_path_buf(),
        dem_path.map(Path::to_path_buf).unwrap_or_default(),
        0.0,
    );
    cfg.inputs.traces_crs = get("traces_crs");
    cfg.inputs.stations_crs = get("stations_crs");
    cfg.inputs.dem_crs = get("dem_crs");
    cfg.inputs.model_crs = get("model_crs");
    cfg.inputs.crs_check = get("no_crs_check").is_none_or(|v| v != "true");
    let spacing = num("spacing")?;
    cfg.drape.spacing = spacing;
    cfg.drape.outside = choice("outside", &get("outside").unwrap_or("error".into()))?;
    cfg.drape.sampling = choice("sampling", &get("sampling").unwrap_or("bilinear".into()))?;
    cfg.drape.z_offset = num("z_offset")?.unwrap_or(0.0);
    let station_opts = station_options(opts)?;
    let trace_id_field = get("trace_id_field");
    let trace_opts = match &trace_id_field {
        Some(f) => gis::TraceOptions::new().with_id_field(f.clone()),
        None => gis::TraceOptions::new(),
    };
    let crs = cfg.inputs.crs_inputs();
    let dem = match dem_path {
        Some(p) => {
            let dem = pipeline::read_dem(p).map_err(fail_pipeline)?;
            let g = pipeline::Georef::new(&crs, &dem, p, traces_path, Some(stations_path))
                .map_err(fail_pipeline)?;
            Some((dem, g))
        }
        None => None,
    };
    let map_only;
    let georef = match &dem {
        Some((_, g)) => g,
        None => {
            map_only = pipeline::Georef::without_dem(&crs, traces_path, Some(stations_path))
                .map_err(fail_pipeline)?;
            &map_only
        }
    };
    let mut table = TieTable {
        warnings: georef.warnings.clone(),
        ..TieTable::default()
    };
    let mut traces =
        gis::read_traces_from(traces_path, &trace_opts).map_err(|e| fail(Area::Gis, e))?;
    georef
        .reproject_traces(traces_path, &mut traces)
        .map_err(fail_pipeline)?;
    let (mut stations, report) =
        pipeline::read_stations(stations_path, &station_opts).map_err(fail_pipeline)?;
    georef
        .reproject_stations(&mut stations)
        .map_err(fail_pipeline)?;
    // The lines: each trace part, draped into its pieces with a DEM.
    let mut lines: Vec<(usize, usize, Vec<DVec3>)> = Vec::new();
    match (&dem, dem_path) {
        (Some((dem, georef)), Some(dem_path)) => {
            let dopts = cfg.drape_options();
            let mut dropped = 0;
            for (ti, t) in traces.iter().enumerate() {
                let d = georef.drape(dem, &t.line, &dopts, spacing).map_err(|e| {
                    let mut f = fail(Area::Gis, e);
                    f.message = format!(
                        "draping trace {:?} ({}, feature {} part {}) on the DEM {}: {}",
                        t.id,
                        traces_path.display(),
                        t.feature + 1,
                        t.part + 1,
                        dem_path.display(),
                        f.message
                    );
                    f
                })?;
                dropped += d.dropped;
                for (piece, points) in d.parts.into_iter().enumerate() {
                    lines.push((ti, piece, points));
                }
            }
            if dropped > 0 {
                table.warnings.push(format!(
                    "{dropped} trace piece(s) of fewer than 2 points on valid DEM cells dropped"
                ));
            }
        }
        _ => {
            for (ti, t) in traces.iter().enumerate() {
                let pts = t.line.0.iter().map(|c| DVec3::new(c.x, c.y, 0.0)).collect();
                lines.push((ti, 0, pts));
            }
        }
    }
    let points: Vec<TiePoint> = stations
        .iter()
        .map(|s| {
            let strike = (s.dip_deg > 0.0).then(|| (s.dip_direction_deg - 90.0).rem_euclid(360.0));
            TiePoint::new(s.x, s.y).with_strike(strike)
        })
        .collect();
    let topts = TieOptions::new(buffer)
        .with_max_angle(max_angle)
        .with_all(all);
    let pts: Vec<Vec<DVec3>> = lines.iter().map(|l| l.2.clone()).collect();
    let ties = gis::ties_per_station(&pts, &points, &topts);
    let trace_id = |t: &gis::Trace| -> String {
        match &trace_id_field {
            Some(f) => t
                .attrs
                .iter()
                .find(|(n, _)| n.eq_ignore_ascii_case(f))
                .map(|(_, v)| v.to_string().trim().to_string())
                .unwrap_or_default(),
            None => t.feature.to_string(),
        }
    };
    let by_id = get("station_id_field").is_some();
    for (i, (st, st_ties)) in stations.iter().zip(&ties).enumerate() {
        let station_id = if by_id {
            st.id.clone()
        } else {
            report.records[i].to_string()
        };
        for t in st_ties {
            let (ti, piece, _) = &lines[t.trace];
            let tr = &traces[*ti];
            table.station_id.push(station_id.clone());
            table.trace_id.push(trace_id(tr));
            table.part.push(tr.part);
            table.piece.push(*piece);
            table.s.push(t.s);
            table.distance.push(t.offset);
            table.side.push(t.side.name().to_string());
            table.angle.push(t.angle_deg.unwrap_or(f64::NAN));
            table.x.push(st.x);
            table.y.push(st.y);
            table.foot_x.push(t.foot.x);
            table.foot_y.push(t.foot.y);
            table
                .foot_z
                .push(if dem.is_some() { t.foot.z } else { f64::NAN });
        }
    }
    table.warnings.extend(report.messages(stations_path));
    Ok(table)
}

/// The station reader's options from the CLI's station flags.
fn station_options(opts: &HashMap<String, String>) -> Result<gis::StationOptions, Failure> {
    let invalid: gis::InvalidStations = choice(
        "invalid",
        opts.get("invalid").map_or("error", String::as_str),
    )?;
    let mut o = gis::StationOptions::new().with_invalid(invalid);
    if let Some(v) = opts.get("dip_field") {
        o = o.with_dip_field(v.clone());
    }
    if let Some(v) = opts.get("dip_direction_field") {
        o = o.with_dip_direction_field(v.clone());
    }
    if let Some(v) = opts.get("strike_field") {
        o = o.with_strike_field(v.clone());
    }
    if let Some(v) = opts.get("overturned_field") {
        o = o.with_overturned_field(v.clone());
    }
    if let Some(v) = opts.get("station_id_field") {
        o = o.with_id_field(v.clone());
    }
    if let Some(f) = opts.get("orientation_field") {
        let notation = choice(
            "notation",
            opts.get("notation")
                .map_or("dip-direction/dip", String::as_str),
        )?;
        o = o.with_orientation_field(f.clone(), notation);
    }
    Ok(o)
}

/// A GOCAD-like object in plain values: kind, name, vertices, triangles (TSurf) or
/// segments (PLine), properties `(name, esize, values)`.
#[derive(Debug, Clone)]
pub struct Obj {
    /// `TSurf`, `PLine` or `VSet`.
    pub kind: &'static str,
    /// The object's name.
    pub name: String,
    /// Vertices.
    pub points: Vec<DVec3>,
    /// Triangles of a TSurf (all parts).
    pub triangles: Option<Vec<[usize; 3]>>,
    /// Segments of a PLine (all parts).
    pub segments: Option<Vec<[usize; 2]>>,
    /// Properties: name, values per vertex, values.
    pub properties: Vec<(String, usize, Vec<f64>)>,
}

fn props_of(p: &[gocad::Property]) -> Vec<(String, usize, Vec<f64>)> {
    p.iter()
        .map(|p| (p.name.clone(), p.esize.max(1), p.values.clone()))
        .collect()
}

/// A library object in plain values.
pub fn obj_of(o: &Object) -> Obj {
    match o {
        Object::TSurf(t) => Obj {
            kind: "TSurf",
            name: t.header.name.clone(),
            points: t.points.clone(),
            triangles: Some(
                t.parts
                    .iter()
                    .flat_map(|p| p.triangles.iter().copied())
                    .collect(),
            ),
            segments: None,
            properties: props_of(&t.properties),
        },
        Object::PLine(l) => Obj {
            kind: "PLine",
            name: l.header.name.clone(),
            points: l.points.clone(),
            triangles: None,
            segments: Some(
                l.parts
                    .iter()
                    .flat_map(|p| p.segments.iter().copied())
                    .collect(),
            ),
            properties: props_of(&l.properties),
        },
        Object::VSet(v) => Obj {
            kind: "VSet",
            name: v.header.name.clone(),
            points: v.points.clone(),
            triangles: None,
            segments: None,
            properties: props_of(&v.properties),
        },
    }
}

/// A library object from plain values (one part).
fn object_of(o: &Obj) -> Result<Object, Failure> {
    let n = o.points.len();
    let mut obj = match o.kind {
        "TSurf" => Object::TSurf(gocad::TSurf::from_triangles(
            &o.name,
            o.points.clone(),
            o.triangles.clone().unwrap_or_default(),
        )),
        "PLine" => {
            let mut l = gocad::PLine::new(&o.name);
            l.points = o.points.clone();
            l.parts = vec![gocad::ILine::new(
                0..n,
                o.segments.clone().unwrap_or_default(),
            )];
            Object::PLine(l)
        }
        _ => Object::VSet(gocad::VSet::new(&o.name, o.points.clone())),
    };
    for (name, esize, values) in &o.properties {
        let r = match &mut obj {
            Object::TSurf(t) => t.add_property(name, *esize, values.clone()),
            Object::PLine(t) => t.add_property(name, *esize, values.clone()),
            Object::VSet(t) => t.add_property(name, *esize, values.clone()),
        };
        r.map_err(|e| fail(Area::Gocad, e))?;
    }
    Ok(obj)
}

/// Every object of a GOCAD file ([`gocad::read_path`]).
pub fn gocad_read(path: &Path) -> Result<Vec<Obj>, Failure> {
    let objs = gocad::read_path(path).map_err(|e| fail(Area::Gocad, e))?;
    Ok(objs.iter().map(obj_of).collect())
}

/// Write objects as GOCAD ASCII ([`gocad::write_path`], atomic).
pub fn gocad_write(path: &Path, objs: &[Obj]) -> Result<(), Failure> {
    let objects: Vec<Object> = objs.iter().map(object_of).collect::<Result<_, _>>()?;
    gocad::write_path(path, &objects).map_err(|e| fail(Area::Gocad, e))
}

/// A model built in memory.
pub struct BuiltModel {
    /// One TSurf per ribbon.
    pub ribbons: Vec<Obj>,
    /// For each ribbon, its trace's 0-based feature (record) and part numbers.
    pub ribbon_traces: Vec<(usize, usize)>,
    /// Solid slabs.
    pub solids: Vec<Obj>,
    /// The draped traces (PLine).
    pub traces: Obj,
    /// The tied stations (VSet).
    pub stations: Obj,
    /// Surface, ribs, rib nodes, depth line, with `[skeleton]`.
    pub skeleton: Option<Vec<Obj>>,
    /// The report (`formats/report.md`) as JSON.
    pub report_json: String,
}

/// Parse and check a pipeline configuration given as text; `name` is the file name its
/// messages give.
fn config_of(text: &str, base: &Path, name: &Path) -> Result<Config, Failure> {
    let mut cfg = Config::from_toml(text, name).map_err(fail_pipeline)?;
    cfg.resolve_paths(base);
    Ok(cfg)
}

/// [`pipeline::build`] and [`pipeline::to_gocad`] of a configuration, as
/// `georibbon ribbon` and `georibbon skeleton` run them, writing nothing.
pub fn build_model(text: &str, base: &Path, name: &Path) -> Result<BuiltModel, Failure> {
    let cfg = config_of(text, base, name)?;
    cfg.check().map_err(fail_pipeline)?;
    let model = pipeline::build(&cfg, &mut pipeline::NoProgress).map_err(fail_pipeline)?;
    let objs = pipeline::to_gocad(&model, &cfg.name).map_err(fail_pipeline)?;
    let report = pipeline::Report::new(&model, Vec::new());
    let wrap = |o: Object| obj_of(&o);
    let ribbon_traces = model
        .ribbons
        .iter()
        .map(|r| {
            let t = &model.traces[r.trace].trace;
            (t.feature, t.part)
        })
        .collect();
    Ok(BuiltModel {
        ribbon_traces,
        ribbons: objs
            .ribbons
            .into_iter()
            .map(|t| wrap(Object::TSurf(t)))
            .collect(),
        solids: objs
            .solids
            .into_iter()
            .map(|t| wrap(Object::TSurf(t)))
            .collect(),
        traces: wrap(Object::PLine(objs.traces)),
        stations: wrap(Object::VSet(objs.stations)),
        skeleton: objs.skeleton.map(|s| {
            vec![
                wrap(Object::TSurf(s.surface)),
                wrap(Object::PLine(s.ribs)),
                wrap(Object::VSet(s.rib_nodes)),
                wrap(Object::PLine(s.depth_line)),
            ]
        }),
        report_json: String::from_utf8_lossy(&report.to_json_bytes("python")).into_owned(),
    })
}

/// `georibbon run FILE [--out-dir DIR]` ([`pipeline::run`]), or the same for TOML text
/// ([`pipeline::run_config`]); the report as JSON.
pub fn run_pipeline(
    path: Option<&Path>,
    text: Option<&str>,
    base: Option<&Path>,
    out_dir: Option<&Path>,
) -> Result<String, Failure> {
    let report = match (path, text) {
        (Some(p), None) => pipeline::run(p, out_dir, &mut pipeline::NoProgress).map_err(|e| {
            let mut f = fail_pipeline(e);
            // The CLI's context, dropped when the error names the file (message_of).
            let ctx = format!("running pipeline {}", p.display());
            f.message = georibbon::message_of(&[ctx, f.message]);
            f
        })?,
        (None, Some(t)) => {
            let base = base.unwrap_or(Path::new("."));
            let mut cfg = config_of(t, base, Path::new("(pipeline text)"))?;
            if let Some(d) = out_dir {
                cfg.output.dir = d.to_path_buf();
            }
            pipeline::run_config(&cfg, &mut pipeline::NoProgress).map_err(fail_pipeline)?
        }
        _ => return Err(Failure::input("run: give a pipeline file or its TOML text")),
    };
    Ok(String::from_utf8_lossy(&report.to_json_bytes("run")).into_owned())
}

/// [`georibbon::surface::dsi`] of a TSurf, as `georibbon dsi` runs it; `opts`:
/// `data_weight`, `fixed` (0 none, 1 border...: given as the CLI name through
/// `fixed_name`), `solver`.
pub fn dsi(o: &Obj, opts: &HashMap<String, f64>) -> Result<Vec<DVec3>, Failure> {
    use georibbon::surface::{self, DsiOptions, TriMesh};
    let w = opts
        .get("data_weight")
        .copied()
        .unwrap_or(surface::DEFAULT_DATA_WEIGHT);
    if !(w.is_finite() && w >= 0.0) {
        return Err(Failure::input(format!(
            "--data-weight {w}: expected a finite number >= 0"
        )));
    }
    let fixed = match opts.get("fixed").copied().unwrap_or(1.0) as i64 {
        0 => "none",
        _ => "border",
    };
    let dopts = DsiOptions::default()
        .with_data_weight(w)
        .with_fixed(choice("fixed", fixed)?);
    let tris = o.triangles.clone().unwrap_or_default();
    let mesh = TriMesh::new(o.points.clone(), tris).map_err(|e| {
        let mut f = fail(Area::Surface, e);
        f.message = format!("TSurf '{}': {}", o.name, f.message);
        f
    })?;
    let (out, _) = surface::dsi(&mesh, &dopts).map_err(|e| {
        let mut f = fail(Area::Surface, e);
        f.message = format!("TSurf '{}': {}", o.name, f.message);
        f
    })?;
    Ok(out.points)
}

/// What `georibbon curve` fits: the kind, whether closed, the options by CLI name
/// (`param`, `ends`, `tangents`, `tension`, `bias`, `continuity`, `tangent_scale`,
/// `merge_duplicates`), and per-node columns.
pub struct CurveSpec {
    /// `bezier`, `rational-bezier`, `c1`, `c2`, `rational-c2`, `g2`.
    pub kind: String,
    /// Closed curve.
    pub closed: bool,
    /// Options by CLI name.
    pub options: HashMap<String, String>,
    /// Weights (rational kinds).
    pub weights: Option<Vec<f64>>,
    /// Tension per node.
    pub tension: Option<Vec<f64>>,
    /// Bias per node (c1).
    pub bias: Option<Vec<f64>>,
    /// Continuity per node (c1).
    pub continuity: Option<Vec<f64>>,
    /// `--start-tangent`.
    pub start_tangent: Option<[f64; 3]>,
    /// `--end-tangent`.
    pub end_tangent: Option<[f64; 3]>,
}

/// A curve, shareable across threads.
pub struct CurveHandle {
    curve: Box<dyn ParamCurve + Send + Sync>,
}

impl CurveHandle {
    /// Fit the curve as `src/cli/curve.rs` `build` does.
    pub fn build(nodes: &[DVec3], spec: &CurveSpec) -> Result<Self, Failure> {
        let c = |e: curve::CurveError| fail(Area::Curve, e);
        let opt = |k: &str| spec.options.get(k).map(String::as_str);
        let num = |k: &str| -> Result<Option<f64>, Failure> {
            opt(k)
                .map(|v| {
                    v.parse::<f64>()
                        .map_err(|_| Failure::input(format!("{k}={v:?}: not a number")))
                })
                .transpose()
        };
        let n = nodes.len();
        for (what, col) in [
            ("weights", &spec.weights),
            ("tension", &spec.tension),
            ("bias", &spec.bias),
            ("continuity", &spec.continuity),
        ] {
            if let Some(v) = col {
                if v.len() != n {
                    return Err(Failure::input(format!(
                        "{what}: {} values for {n} nodes",
                        v.len()
                    )));
                }
            }
        }
        let mut pts = nodes.to_vec();
        let pick = |v: &Option<Vec<f64>>| v.clone();
        let (mut weights, mut tension, mut bias, mut continuity) = (
            pick(&spec.weights),
            pick(&spec.tension),
            pick(&spec.bias),
            pick(&spec.continuity),
        );
        if let Some(tol) = num("merge_duplicates")? {
            let (kept, idx) = curve::merge_duplicate_nodes(&pts, tol, spec.closed).map_err(c)?;
            for x in [&mut weights, &mut tension, &mut bias, &mut continuity]
                .into_iter()
                .flatten()
            {
                *x = idx.iter().map(|&i| x[i]).collect();
            }
            pts = kept;
        }
        let unit = vec![1.0; pts.len()];
        let w = weights.as_ref().unwrap_or(&unit);
        let param: curve::Parameterization = choice("param", opt("param").unwrap_or("chord"))?;
        let ends = || -> Result<curve::EndCondition, Failure> {
            Ok(match opt("ends").unwrap_or("not-a-knot") {
                "bessel" => curve::EndCondition::Bessel,
                "natural" => curve::EndCondition::Natural,
                "not-a-knot" => curve::EndCondition::NotAKnot,
                "clamped" => {
                    let (Some(s), Some(e)) = (spec.start_tangent, spec.end_tangent) else {
                        return Err(Failure::input(
                            "--ends clamped needs --start-tangent and --end-tangent",
                        ));
                    };
                    curve::EndCondition::Clamped {
                        start: DVec3::from_array(s),
                        end: DVec3::from_array(e),
                    }
                }
                other => {
                    return Err(Failure::input(format!(
                        "ends={other:?}: expected one of bessel, natural, clamped, not-a-knot"
                    )))
                }
            })
        };
        let closed = spec.closed;
        let t = || curve::parameterize(&pts, param, closed).map_err(c);
        let curve: Box<dyn ParamCurve + Send + Sync> = match spec.kind.as_str() {
            "bezier" => Box::new(if closed {
                curve::Bezier::new_closed(pts.clone()).map_err(c)?
            } else {
                curve::Bezier::new(pts.clone()).map_err(c)?
            }),
            "rational-bezier" => Box::new(if closed {
                curve::RationalBezier::new_closed(&pts, w).map_err(c)?
            } else {
                curve::RationalBezier::new(&pts, w).map_err(c)?
            }),
            "c2" => {
                let t = t()?;
                Box::new(if closed {
                    curve::C2Spline::interpolate_closed(&t, &pts).map_err(c)?
                } else {
                    curve::C2Spline::interpolate(&t, &pts, ends()?).map_err(c)?
                })
            }
            "rational-c2" => {
                let t = t()?;
                Box::new(if closed {
                    curve::RationalC2Spline::interpolate_closed(&t, &pts, w).map_err(c)?
                } else {
                    curve::RationalC2Spline::interpolate(&t, &pts, w, ends()?).map_err(c)?
                })
            }
            "g2" => {
                let t = t()?;
                let nu = match &tension {
                    Some(v) => v.clone(),
                    None => vec![num("tension")?.unwrap_or(0.0); pts.len()],
                };
                Box::new(if closed {
                    curve::G2Spline::interpolate_closed(&t, &pts, &nu).map_err(c)?
                } else {
                    curve::G2Spline::interpolate(&t, &pts, &nu, ends()?).map_err(c)?
                })
            }
            "c1" => {
                let t = t()?;
                let method: curve::TangentMethod =
                    choice("tangents", opt("tangents").unwrap_or("bessel"))?;
                let g = curve::Shape::default()
                    .with_tension(num("tension")?.unwrap_or(0.0))
                    .with_bias(num("bias")?.unwrap_or(0.0))
                    .with_continuity(num("continuity")?.unwrap_or(0.0))
                    .with_scale(num("tangent_scale")?.unwrap_or(1.0));
                let per: Vec<Option<curve::Shape>> =
                    if tension.is_some() || bias.is_some() || continuity.is_some() {
                        (0..pts.len())
                            .map(|i| {
                                let mut s = g;
                                if let Some(v) = &tension {
                                    s = s.with_tension(v[i]);
                                }
                                if let Some(v) = &bias {
                                    s = s.with_bias(v[i]);
                                }
                                if let Some(v) = &continuity {
                                    s = s.with_continuity(v[i]);
                                }
                                Some(s)
                            })
                            .collect()
                    } else {
                        Vec::new()
                    };
                let o = curve::C1Options::default()
                    .with_tangents(method)
                    .with_shape(g)
                    .with_per_node(per);
                Box::new(if closed {
                    curve::C1Spline::interpolate_closed(&t, &pts, &o).map_err(c)?
                } else {
                    curve::C1Spline::interpolate(&t, &pts, &o).map_err(c)?
                })
            }
            other => {
                return Err(Failure::input(format!(
                    "kind={other:?}: expected one of bezier, rational-bezier, c1, c2, \
                     rational-c2, g2"
                )))
            }
        };
        Ok(CurveHandle { curve })
    }

    /// The parameter domain.
    pub fn domain(&self) -> (f64, f64) {
        self.curve.domain()
    }

    /// Closed or not.
    pub fn is_closed(&self) -> bool {
        self.curve.is_closed()
    }

    /// Points at parameters.
    pub fn eval_many(&self, t: &[f64]) -> Vec<DVec3> {
        self.curve.eval_many(t)
    }

    /// Derivatives at parameters.
    pub fn derivative_many(&self, t: &[f64], order: usize) -> Vec<DVec3> {
        t.iter().map(|&t| self.curve.derivative(t, order)).collect()
    }

    /// Samples as `georibbon curve` takes them.
    pub fn sample(
        &self,
        n: Option<usize>,
        by_arc_length: bool,
        tolerance: Option<f64>,
    ) -> Result<(Vec<f64>, Vec<DVec3>), Failure> {
        let c = self.curve.as_ref() as &dyn ParamCurve;
        let s = match (n, tolerance) {
            (Some(n), None) if by_arc_length => {
                curve::sample_by_arc_length(c, n, curve::DEFAULT_ACCURACY)
            }
            (Some(n), None) => curve::sample_by_count(c, n),
            (None, Some(t)) => curve::sample_by_tolerance(c, t),
            _ => return Err(Failure::input("sample: give n or tolerance (one of them)")),
        }
        .map_err(|e| fail(Area::Curve, e))?;
        Ok((
            s.iter().map(|s| s.t).collect(),
            s.iter().map(|s| s.point).collect(),
        ))
    }

    /// Arc length.
    pub fn length(&self, accuracy: f64) -> Result<f64, Failure> {
        curve::arc_length(self.curve.as_ref() as &dyn ParamCurve, accuracy)
            .map_err(|e| fail(Area::Curve, e))
    }

    /// Intermediate Bézier nodes.
    pub fn intermediate_nodes(&self) -> Vec<DVec3> {
        self.curve.intermediate_nodes()
    }

    /// Degree, knots, control points, weights of the exact NURBS.
    pub fn to_nurbs(&self) -> (usize, Vec<f64>, Vec<DVec3>, Vec<f64>) {
        let n = self.curve.to_nurbs();
        (
            n.degree(),
            n.knots().to_vec(),
            n.control_points(),
            n.weights(),
        )
    }
}
