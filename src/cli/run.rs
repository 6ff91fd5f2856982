//! `georibbon run`, `georibbon drape` and `georibbon ribbon`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use georibbon::export;
use georibbon::gis::{InvalidStations, Outside, Sampling, StationOptions, TraceOptions};
use georibbon::gocad::{Object, PLine};
use georibbon::orient::{Extrapolation, Interpolation, KnotSpacing, Notation, ScalarInterpolation};
use georibbon::pipeline::{self, Config, OrientationPriority, Report, Warning, WarningKind};
use georibbon::ribbon::{Sweep, WidthMode};

/// Arguments of `georibbon run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The pipeline file (TOML; see formats/pipeline.md).
    pub pipeline: PathBuf,
    /// Write the outputs into this folder instead of the file's `output.dir`.
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    /// Also write the run's report as JSON: counts, files written, every warning with
    /// its kind, every untied station (formats/report.md).
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
}

/// Arguments of `georibbon drape`.
#[derive(Debug, clap::Args)]
pub struct DrapeArgs {
    /// Polyline Shapefile of map traces (with the gdal feature, any OGR vector source:
    /// .gpkg, .geojson, .gdb, ...).
    #[arg(long, value_name = "TRACES.shp")]
    pub traces: PathBuf,
    /// The layer of a multi-layer --traces source (GeoPackage, File Geodatabase, ...).
    #[arg(long, value_name = "NAME")]
    pub layer: Option<String>,
    /// DEM: ESRI ASCII grid (.asc) or GeoTIFF (.tif); with the gdal feature any raster
    /// GDAL reads.
    #[arg(long, value_name = "DEM")]
    pub dem: PathBuf,
    /// Output: a GOCAD PLine (.pl), or with `.shp` a PolylineZ Shapefile (the draped
    /// vertices, the traces' attributes, `trace_idx`, and the DEM's CRS as `.prj`).
    #[arg(short, long, value_name = "OUT.pl|OUT.shp")]
    pub output: PathBuf,
    /// Densify to this spacing in metres (default: the DEM cell size).
    #[arg(long, value_name = "METRES")]
    pub spacing: Option<f64>,
    /// The trace id field (detected when absent).
    #[arg(long, value_name = "NAME")]
    pub id_field: Option<String>,
    /// How the DEM is sampled.
    #[command(flatten)]
    pub drape: DrapeFlags,
    /// Coordinate systems of the inputs and of the model.
    #[command(flatten)]
    pub crs: CrsArgs,
    /// Also write a JSON report: counts, files written, every warning with its kind
    /// (formats/report.md).
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
}

/// The draping options on the command line (`drape`, `ribbon`, `tie`).
#[derive(Debug, clap::Args)]
pub struct DrapeFlags {
    /// Where the DEM has no value (off its extent, or nodata): fail naming the trace and
    /// vertex, split the trace into the pieces on valid cells, or take the nearest
    /// valid cell's value.
    #[arg(long, value_enum, default_value_t = Outside::Error)]
    pub outside: Outside,
    /// DEM interpolation: bilinear, or bicubic (Catmull-Rom; bilinear near nodata and
    /// the edges).
    #[arg(long, value_enum, default_value_t = Sampling::Bilinear)]
    pub sampling: Sampling,
    /// Metres added to every draped elevation.
    #[arg(
        long,
        value_name = "METRES",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub z_offset: f64,
}

impl DrapeFlags {
    /// Put the options into a configuration.
    pub fn apply(&self, cfg: &mut Config) {
        cfg.drape.outside = self.outside;
        cfg.drape.sampling = self.sampling;
        cfg.drape.z_offset = self.z_offset;
    }
}

/// The inputs' and the model's CRSs on the command line (`drape`, `ribbon`,
/// `skeleton`). Each takes `EPSG:n`, WKT text or a PROJ string.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct CrsArgs {
    /// The traces' CRS, instead of their .prj (a wrong or missing one).
    #[arg(long, value_name = "CRS")]
    pub traces_crs: Option<String>,
    /// The stations' CRS, instead of their .prj.
    #[arg(long, value_name = "CRS")]
    pub stations_crs: Option<String>,
    /// The DEM's CRS, instead of its .prj or GeoTIFF GeoKeys.
    #[arg(long, value_name = "CRS")]
    pub dem_crs: Option<String>,
    /// The model CRS of the outputs: projected, in metres (default: the DEM's).
    #[arg(long, value_name = "CRS")]
    pub model_crs: Option<String>,
    /// Trust the inputs: no CRS check and no reprojection (coordinates are combined as
    /// they are).
    #[arg(long)]
    pub no_crs_check: bool,
}

impl CrsArgs {
    /// Set the `[inputs]` CRS keys.
    pub fn apply(&self, cfg: &mut Config) {
        cfg.inputs.traces_crs = self.traces_crs.clone();
        cfg.inputs.stations_crs = self.stations_crs.clone();
        cfg.inputs.dem_crs = self.dem_crs.clone();
        cfg.inputs.model_crs = self.model_crs.clone();
        cfg.inputs.crs_check = !self.no_crs_check;
    }
}

/// Arguments of `georibbon ribbon`.
#[derive(Debug, clap::Args)]
pub struct RibbonArgs {
    /// Polyline Shapefile of map traces (with the gdal feature, any OGR vector source:
    /// .gpkg, .geojson, .gdb, ...).
    #[arg(long, value_name = "TRACES.shp")]
    pub traces: PathBuf,
    /// The layer of a multi-layer --traces source (GeoPackage, File Geodatabase, ...).
    #[arg(long, value_name = "NAME")]
    pub layer: Option<String>,
    /// Strike/dip stations: Point Shapefile (.shp) or CSV (.csv), with the gdal feature
    /// any OGR vector source. Optional when the orientations come from trace attributes
    /// or --from-geometry.
    #[arg(long, value_name = "STATIONS", requires = "buffer")]
    pub stations: Option<PathBuf>,
    /// The layer of a multi-layer --stations source.
    #[arg(long, value_name = "NAME", requires = "stations")]
    pub stations_layer: Option<String>,
    /// DEM: ESRI ASCII grid (.asc) or GeoTIFF (.tif); with the gdal feature any raster
    /// GDAL reads.
    #[arg(long, value_name = "DEM")]
    pub dem: PathBuf,
    /// Buffer distance in metres: stations farther from every trace are not used.
    #[arg(long, value_name = "METRES", requires = "stations")]
    pub buffer: Option<f64>,
    /// Down-dip width of the ribbons in metres (or the depth, with --width-mode depth).
    #[arg(long, value_name = "METRES", required_unless_present = "width_field")]
    pub width: Option<f64>,
    /// A trace field holding each ribbon's width in metres, instead of --width.
    #[arg(long, value_name = "NAME")]
    pub width_field: Option<String>,
    /// How the width is measured: within the plane, or as a depth below the trace.
    #[arg(long, value_enum, default_value_t = WidthMode::AlongDip)]
    pub width_mode: WidthMode,
    /// Up-dip width in metres (default 0).
    #[arg(long, value_name = "METRES", default_value_t = 0.0)]
    pub up_width: f64,
    /// Spacing of the rows across a ribbon, metres.
    #[arg(long, value_name = "METRES", default_value_t = georibbon::ribbon::DEFAULT_ROW_SPACING)]
    pub row_spacing: f64,
    /// How the stations' fields are named.
    #[command(flatten)]
    pub fields: StationFields,
    /// Coordinate systems of the inputs and of the model.
    #[command(flatten)]
    pub crs: CrsArgs,
    /// Trace field holding the dip (degrees; numbers or numeric text) of traces without
    /// a tied station, such as faults. Empty cells and -999 etc. mean "no value".
    #[arg(long, value_name = "NAME", requires = "trace_azimuth")]
    pub trace_dip_field: Option<String>,
    /// Trace field holding the dip direction (degrees).
    #[arg(long, value_name = "NAME", group = "trace_azimuth")]
    pub trace_dip_direction_field: Option<String>,
    /// Trace field holding the strike (right-hand rule), instead of a dip direction.
    #[arg(long, value_name = "NAME", group = "trace_azimuth")]
    pub trace_strike_field: Option<String>,
    /// Which orientation wins on a trace with both tied stations and attribute values.
    #[arg(long, value_enum, default_value_t = OrientationPriority::Stations)]
    pub orientation: OrientationPriority,
    /// Derive the orientation of traces with neither stations nor attributes from their
    /// draped 3D shape (best-fit plane over a moving window).
    #[arg(long)]
    pub from_geometry: bool,
    /// Arc length of the --from-geometry window, metres (default 500).
    #[arg(long, value_name = "METRES", requires = "from_geometry")]
    pub window: Option<f64>,
    /// Interpolation of orientations between controls along a trace.
    #[arg(long, value_enum, default_value_t = Interpolation::Spherical)]
    pub interpolation: Interpolation,
    /// Beyond the end controls: hold the end orientation, or decay towards the trace's
    /// mean orientation over --decay-distance.
    #[arg(long, value_enum, default_value_t = Extrapolation::Hold)]
    pub extrapolation: Extrapolation,
    /// Distance over which --extrapolation decay reaches the mean, metres.
    #[arg(long, value_name = "METRES")]
    pub decay_distance: Option<f64>,
    /// Remove the triangles where a ribbon overlaps itself (a V across a valley).
    #[arg(long)]
    pub trim_folds: bool,
    /// Trace field naming the surface a trace belongs to: ribbons with the same value
    /// are compared, and opposite polarities reported.
    #[arg(long, value_name = "NAME")]
    pub horizon_field: Option<String>,
    /// Ribbons of one surface closer than this are compared, metres.
    #[arg(long, value_name = "METRES", default_value_t = 200.0)]
    pub neighbour_distance: f64,
    /// Flip a ribbon whose polarity disagrees with the majority of its neighbours
    /// (never one with an overturned station).
    #[arg(long, requires = "horizon_field")]
    pub align_neighbours: bool,
    /// Also write each ribbon as a closed slab of this thickness (metres) on its way-up
    /// side, into --solids-out.
    #[arg(
        long,
        value_name = "METRES",
        requires = "solids_out",
        allow_negative_numbers = true
    )]
    pub thickness: Option<f64>,
    /// Output GOCAD TSurf of the solid ribbons (.ts).
    #[arg(long, value_name = "OUT.ts", requires = "thickness")]
    pub solids_out: Option<PathBuf>,
    /// Knot sequence for interpolating orientations along a trace.
    #[arg(long, value_enum, default_value_t = KnotSpacing::ArcLength)]
    pub knots: KnotSpacing,
    /// Direction of the ribbon rows within the local plane.
    #[arg(long, value_enum, default_value_t = Sweep::DipVector)]
    pub sweep: Sweep,
    /// A numeric station field to interpolate along each trace and write as a property
    /// of its ribbon (`attr_NAME`, constant across the width); repeatable.
    #[arg(long = "carry-field", value_name = "NAME", requires = "stations")]
    pub carry_fields: Vec<String>,
    /// How carried fields are interpolated between stations: monotone cubic (never
    /// outside the neighbouring stations' values), linear, or the nearest station's.
    #[arg(long, value_enum, default_value_t = ScalarInterpolation::Pchip)]
    pub carry_interpolation: ScalarInterpolation,
    /// Carried fields have the no-data value farther than this from the nearest
    /// station along the trace, metres (default: no limit).
    #[arg(long, value_name = "METRES")]
    pub carry_reach: Option<f64>,
    /// A lineation to carry: the stations' plunge and trend fields, interpolated on the
    /// sphere into the ESIZES 3 property `lineation` (and `lineation_plunge`,
    /// `lineation_trend`).
    #[arg(
        long,
        value_name = "PLUNGE,TREND",
        value_delimiter = ',',
        requires = "stations"
    )]
    pub carry_lineation: Option<Vec<String>>,
    /// Write each trace's numeric fields as per-ribbon properties and its text fields
    /// into the ribbon's GOCAD header (`*georibbon*NAME: value`).
    #[arg(long)]
    pub carry_trace_fields: bool,
    /// Output GOCAD TSurf of the ribbons (.ts).
    #[arg(short, long, value_name = "OUT.ts")]
    pub output: PathBuf,
    /// Also write the tied stations as a GOCAD VSet.
    #[arg(long, value_name = "OUT.vs")]
    pub stations_out: Option<PathBuf>,
    /// Also write the draped traces as a GOCAD PLine.
    #[arg(long, value_name = "OUT.pl")]
    pub traces_out: Option<PathBuf>,
    /// Also write a JSON report: counts, files written, every warning with its kind,
    /// every untied station (formats/report.md).
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
    /// How the DEM is sampled.
    #[command(flatten)]
    pub drape: DrapeFlags,
}

/// The stations' and traces' field names on the command line (`ribbon`, `skeleton`).
#[derive(Debug, clap::Args)]
pub struct StationFields {
    /// Dip field of the stations (detected when absent).
    #[arg(long, value_name = "NAME")]
    pub dip_field: Option<String>,
    /// Dip direction field of the stations (detected when absent).
    #[arg(long, value_name = "NAME", conflicts_with = "strike_field")]
    pub dip_direction_field: Option<String>,
    /// Strike field (right-hand rule), instead of a dip direction field.
    #[arg(long, value_name = "NAME")]
    pub strike_field: Option<String>,
    /// Overturned flag field (detected when absent; no field means upright).
    #[arg(long, value_name = "NAME")]
    pub overturned_field: Option<String>,
    /// Station id field (detected when absent).
    #[arg(long, value_name = "NAME")]
    pub station_id_field: Option<String>,
    /// One station field holding the whole orientation as text (`120/45`,
    /// `N30E/45SE`), instead of dip and azimuth fields; read in --notation.
    #[arg(long, value_name = "NAME")]
    pub orientation_field: Option<String>,
    /// The notation of --orientation-field.
    #[arg(long, value_enum, default_value_t = Notation::DipDirectionDip, requires = "orientation_field")]
    pub notation: Notation,
    /// Trace id field (detected when absent).
    #[arg(long, value_name = "NAME")]
    pub trace_id_field: Option<String>,
    /// Station rows with unusable values (text in a dip field, a dip of 120, an azimuth
    /// beyond [-360, 720)): fail naming the file, row and field, or skip them (reported).
    #[arg(long, value_enum, default_value_t = InvalidStations::Error)]
    pub invalid: InvalidStations,
}

impl StationFields {
    /// Put the field names into a configuration.
    pub fn apply(&self, cfg: &mut Config) {
        cfg.stations.dip_field = self.dip_field.clone();
        cfg.stations.dip_direction_field = self.dip_direction_field.clone();
        cfg.stations.strike_field = self.strike_field.clone();
        cfg.stations.overturned_field = self.overturned_field.clone();
        cfg.stations.id_field = self.station_id_field.clone();
        cfg.stations.orientation_field = self.orientation_field.clone();
        cfg.stations.notation = self.notation;
        cfg.stations.invalid = self.invalid;
        cfg.traces.id_field = self.trace_id_field.clone();
    }

    /// The station reader's options.
    pub fn station_options(&self) -> StationOptions {
        let mut o = StationOptions::new().with_invalid(self.invalid);
        if let Some(v) = &self.dip_field {
            o = o.with_dip_field(v.clone());
        }
        if let Some(v) = &self.dip_direction_field {
            o = o.with_dip_direction_field(v.clone());
        }
        if let Some(v) = &self.strike_field {
            o = o.with_strike_field(v.clone());
        }
        if let Some(v) = &self.overturned_field {
            o = o.with_overturned_field(v.clone());
        }
        if let Some(v) = &self.station_id_field {
            o = o.with_id_field(v.clone());
        }
        if let Some(f) = &self.orientation_field {
            o = o.with_orientation_field(f.clone(), self.notation);
        }
        o
    }

    /// The trace reader's options.
    pub fn trace_options(&self) -> TraceOptions {
        match &self.trace_id_field {
            Some(f) => TraceOptions::new().with_id_field(f.clone()),
            None => TraceOptions::new(),
        }
    }
}

pub use super::progress::Bars;

/// More warnings of one kind than this are summarised in one line (unless --verbose).
pub(crate) const MAX_EACH: usize = 3;

/// Print warnings on stderr, `warning: ` first: each, or with more than [`MAX_EACH`] of
/// one kind and not `verbose`, one line with their count.
pub(crate) fn print_warnings(warnings: &[Warning], verbose: bool) {
    for l in pipeline::summarise(warnings, verbose, MAX_EACH) {
        eprintln!("warning: {l}");
    }
}

/// Some messages as warnings of one kind.
pub(crate) fn of_kind(kind: WarningKind, messages: &[String]) -> Vec<Warning> {
    messages
        .iter()
        .map(|m| Warning::new(kind, m.clone()))
        .collect()
}

/// The report of a command that counts no traces, stations nor ribbons (`convert`,
/// `dsi`, `curve`): its outputs and warnings.
pub(crate) fn report_of(outputs: Vec<PathBuf>, warnings: Vec<Warning>) -> Report {
    Report {
        traces: 0,
        tied: 0,
        untied: 0,
        ribbons: 0,
        triangles: 0,
        sources: Vec::new(),
        surface_triangles: 0,
        outputs,
        warnings,
        untied_ids: Vec::new(),
    }
}

/// Refuse a `--report` path that is not `.json` or is one of the inputs.
pub(crate) fn check_report_path(report: Option<&PathBuf>, inputs: &[&PathBuf]) -> Result<()> {
    let Some(p) = report else {
        return Ok(());
    };
    if !p
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
    {
        anyhow::bail!(
            "--report {}: the report is JSON; name it with the extension .json",
            p.display()
        );
    }
    pipeline::check_not_input(p, inputs)?;
    if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            anyhow::bail!(
                "--report {}: the folder {} does not exist (create it first)",
                p.display(),
                dir.display()
            );
        }
    }
    if p.is_dir() {
        anyhow::bail!("--report {}: is a folder, not a file", p.display());
    }
    Ok(())
}

/// Write `--report` (when given): the report of `command` as JSON, listing itself among
/// the outputs; the path is added to `r.outputs`.
pub(crate) fn write_report(r: &mut Report, report: Option<&PathBuf>, command: &str) -> Result<()> {
    let Some(p) = report else {
        return Ok(());
    };
    r.outputs.push(p.clone());
    let bytes = r.to_json_bytes(command);
    georibbon::fsutil::write_atomic::<std::io::Error, _>(p, |f| {
        std::io::Write::write_all(f, &bytes)
    })
    .with_context(|| format!("writing the report {}", p.display()))?;
    Ok(())
}

pub(crate) fn print_report(r: &Report, quiet: bool, verbose: bool) {
    // --quiet prints nothing but errors.
    if quiet {
        return;
    }
    print_warnings(&r.warnings, verbose);
    let stations = if r.tied + r.untied > 0 {
        format!(
            "{} stations tied ({} outside every buffer), ",
            r.tied, r.untied
        )
    } else {
        String::new()
    };
    let sources: Vec<String> = r
        .sources
        .iter()
        .filter(|(_, n)| *n > 0)
        .map(|(s, n)| format!("{n} from {}", s.plural()))
        .collect();
    let count = |n: usize, one: &str| format!("{n} {one}{}", if n == 1 { "" } else { "s" });
    println!(
        "{} draped, {stations}{} ({} triangles{}{})",
        count(r.traces, "trace"),
        count(r.ribbons, "ribbon"),
        r.triangles,
        if sources.is_empty() { "" } else { "; " },
        sources.join(", ")
    );
    if r.surface_triangles > 0 {
        println!("skeleton surface: {} triangles", r.surface_triangles);
    }
    for p in &r.outputs {
        println!("wrote {}", p.display());
    }
}

/// Run `georibbon run`.
pub fn run(a: &RunArgs, threads: Option<usize>, quiet: bool, verbose: bool) -> Result<()> {
    check_report_path(a.report.as_ref(), &[&a.pipeline])?;
    let mut bars = Bars::new(quiet);
    let mut r = pipeline::run_with(&a.pipeline, a.out_dir.as_deref(), threads, &mut bars)
        .map_err(|e| in_pipeline_terms(e, &a.pipeline))
        .with_context(|| format!("running pipeline {}", a.pipeline.display()))?;
    drop(bars);
    write_report(&mut r, a.report.as_ref(), "run")?;
    print_report(&r, quiet, verbose);
    Ok(())
}

/// The draping values of the command line (`drape`, `tie`), under the rules of
/// `[drape] spacing` and `z_offset`, in flag terms.
pub(crate) fn check_drape_flags(spacing: Option<f64>, flags: &DrapeFlags) -> Result<()> {
    if let Some(s) = spacing {
        if !(s.is_finite() && s > 0.0) {
            anyhow::bail!("--spacing {s}: must be a distance > 0 metres");
        }
    }
    if !flags.z_offset.is_finite() {
        anyhow::bail!(
            "--z-offset {}: must be a finite number of metres",
            flags.z_offset
        );
    }
    Ok(())
}

/// Run `georibbon drape`.
pub fn drape(a: &DrapeArgs, quiet: bool, verbose: bool) -> Result<()> {
    check_drape_flags(a.spacing, &a.drape)?;
    let mut opts = TraceOptions::new();
    if let Some(f) = &a.id_field {
        opts = opts.with_id_field(f.clone());
    }
    if let Some(l) = &a.layer {
        opts = opts.with_layer(l.clone());
    }
    pipeline::check_not_input(&a.output, &[&a.traces, &a.dem])?;
    let is_shp = a
        .output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("shp"));
    let format = if is_shp {
        None
    } else {
        Some(
            export::check_output_name(&a.output, &["PLine"], &export::Format::ALL)
                .map_err(|e| e.also_supported(".shp"))?,
        )
    };
    check_report_path(a.report.as_ref(), &[&a.traces, &a.dem])?;
    let mut cfg = Config::new(a.traces.clone(), a.dem.clone(), 0.0);
    cfg.drape.spacing = a.spacing;
    a.drape.apply(&mut cfg);
    a.crs.apply(&mut cfg);
    let (_, georef, traces, report) = pipeline::drape_traces_in(
        &a.traces,
        None,
        &a.dem,
        &cfg.inputs.crs_inputs(),
        &opts,
        &cfg.drape_options(),
    )?;
    if !quiet {
        print_warnings(&of_kind(WarningKind::Crs, &georef.warnings), verbose);
    }
    let lines: Vec<_> = traces.iter().map(|t| t.points.clone()).collect();
    let mut outputs = vec![a.output.clone()];
    if is_shp {
        // A PolylineZ Shapefile with the traces' attributes and the model CRS as `.prj`.
        let inputs = [&a.traces, &a.dem];
        for ext in ["shx", "dbf", "prj", "cpg"] {
            pipeline::check_not_input(&a.output.with_extension(ext), &inputs)?;
        }
        let records = pipeline::draped_traces_for_shapefile(&traces);
        let prj = georef.model.as_ref().map(|c| c.wkt.as_str());
        georibbon::gis::write_traces(&a.output, &records, prj)
            .with_context(|| format!("writing {}", a.output.display()))?;
        for ext in ["shx", "dbf", "prj", "cpg"] {
            let p = a.output.with_extension(ext);
            if p.exists() {
                outputs.push(p);
            }
        }
    } else {
        let name = a
            .traces
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "traces".into());
        let mut pl = PLine::from_polylines(&name, &lines);
        pl.crs = georef.model.as_ref().and_then(pipeline::gocad_crs_of);
        let objs = [Object::PLine(pl)];
        let format = format.unwrap_or(export::Format::Gocad);
        super::progress::write_objects(&a.output, &objs, format, quiet)?;
    }
    let drape_warnings = of_kind(WarningKind::Drape, &report.messages());
    let mut warnings = of_kind(WarningKind::Crs, &georef.warnings);
    warnings.extend(drape_warnings.iter().cloned());
    let mut rep = Report {
        traces: lines.len(),
        ..report_of(outputs, warnings)
    };
    write_report(&mut rep, a.report.as_ref(), "drape")?;
    if !quiet {
        print_warnings(&drape_warnings, verbose);
        let n: usize = lines.iter().map(Vec::len).sum();
        println!(
            "{} traces draped ({n} vertices); wrote {}",
            lines.len(),
            a.output.display()
        );
        if let Some(p) = &a.report {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// The checks of [`Config::check`] whose messages would name pipeline keys, in the
/// command line's terms: the ribbon's extent (the rule of `[ribbon] width` and
/// `up_width`: each a distance >= 0 metres, together > 0 unless `--width-field` gives
/// each trace's) and an orientation source.
fn check_widths(a: &RibbonArgs) -> Result<()> {
    let width = a.width.unwrap_or(0.0);
    for (flag, v) in [("--width", width), ("--up-width", a.up_width)] {
        if !(v.is_finite() && v >= 0.0) {
            anyhow::bail!("{flag} {v}: must be a distance >= 0 metres");
        }
    }
    if a.stations.is_none() && a.trace_dip_field.is_none() && !a.from_geometry {
        anyhow::bail!(
            "no orientation source: give --stations FILE --buffer M, --trace-dip-field \
             NAME with --trace-dip-direction-field NAME (or --trace-strike-field NAME), or \
             --from-geometry"
        );
    }
    if a.width_field.is_none() && width + a.up_width <= 0.0 {
        anyhow::bail!(
            "--width {width}: the ribbon must have a width: give --width > 0 metres (or \
             --up-width > 0 for a ribbon reaching only up-dip, or --width-field NAME)"
        );
    }
    Ok(())
}

/// The pipeline keys the library's option checks ([`Config::check`], and those of
/// [`pipeline::build`]) name, and the flags of the `ribbon`, `skeleton`, `tie` and
/// `drape` commands that set them. Keys no command-line flag sets (`dsi.data_weight`,
/// `skeleton.bezier_weight`, `skeleton.rib_samples`, `output.*`) keep their names.
pub(crate) const KEY_FLAGS: [(&str, &str); 29] = [
    ("inputs.stations", "--stations"),
    ("ribbon.carry_reach", "--carry-reach"),
    ("ribbon.carry", "--carry-field"),
    ("ribbon.carry_lineation", "--carry-lineation"),
    ("skeleton.skin_tolerance", "--tolerance"),
    ("tie.buffer", "--buffer"),
    ("ribbon.width", "--width"),
    ("ribbon.up_width", "--up-width"),
    ("ribbon.row_spacing", "--row-spacing"),
    ("ribbon.thickness", "--thickness"),
    ("drape.spacing", "--spacing"),
    ("drape.z_offset", "--z-offset"),
    ("orient.window", "--window"),
    ("orient.decay_distance", "--decay-distance"),
    ("orient.extrapolation", "--extrapolation"),
    ("orient.from_geometry", "--from-geometry"),
    ("neighbours.distance", "--neighbour-distance"),
    ("skeleton.slice_spacing", "--slice-spacing"),
    ("skeleton.slices", "--slices"),
    ("skeleton.axis", "--axis"),
    ("skeleton.slice_curve", "--slice-curve"),
    ("skeleton.horizon", "--horizon"),
    ("skeleton.depth_line", "--depth-line"),
    ("traces.dip_field", "--trace-dip-field"),
    ("traces.dip_direction_field", "--trace-dip-direction-field"),
    ("traces.strike_field", "--trace-strike-field"),
    ("traces.horizon_field", "--horizon-field"),
    ("traces.width_field", "--width-field"),
    ("traces.id_field", "--trace-id-field"),
];

/// A message of the library's option checks in the command line's terms: every pipeline
/// key (`tie.buffer = 0`, `[traces] dip_field`, `orient.decay_distance`) replaced by its
/// flag (`--buffer 0`, `--trace-dip-field`, `--decay-distance`), and a section named
/// alone (`[skeleton]: ...`) dropped.
pub(crate) fn flag_terms(message: &str) -> String {
    let mut m = message.to_string();
    // `[section] name` as `section.name`.
    for (key, _) in KEY_FLAGS {
        if let Some((section, name)) = key.split_once('.') {
            m = m.replace(&format!("[{section}] {name}"), key);
        }
    }
    // Longest keys first, so `traces.dip_field` is not taken for a part of a longer key.
    let mut table = KEY_FLAGS.to_vec();
    table.sort_by_key(|(k, _)| std::cmp::Reverse(k.len()));
    for (key, flag) in table {
        m = m.replace(&format!("{key} = "), &format!("{flag} "));
        m = m.replace(key, flag);
    }
    for section in [
        "[skeleton]: ",
        "[skeleton] ",
        "[traces] ",
        "[ribbon] ",
        "[orient] ",
    ] {
        m = m.replace(section, "");
    }
    m
}

/// An options error of a configuration built from the command line in flag terms
/// ([`flag_terms`]: `--buffer 0: must be a distance > 0 metres`, never the pipeline key
/// nor "pipeline file"); other errors unchanged.
pub(crate) fn in_flag_terms(e: pipeline::PipelineError) -> anyhow::Error {
    match e {
        pipeline::PipelineError::Options { message } => {
            let m = flag_terms(&message);
            if m.starts_with("--") {
                anyhow::anyhow!(m)
            } else {
                anyhow::anyhow!("invalid options: {m}")
            }
        }
        other => other.into(),
    }
}

/// An options error of a configuration read from the pipeline file `path`, naming the
/// file with the key (`pipeline file p.toml: orient.window = 3: ...`); other errors
/// unchanged.
pub(crate) fn in_pipeline_terms(
    e: pipeline::PipelineError,
    path: &std::path::Path,
) -> anyhow::Error {
    match e {
        pipeline::PipelineError::Options { message } => pipeline::PipelineError::Config {
            path: path.to_path_buf(),
            message,
        }
        .into(),
        other => other.into(),
    }
}

/// Run `georibbon ribbon`.
pub fn ribbon(a: &RibbonArgs, quiet: bool, verbose: bool) -> Result<()> {
    check_widths(a)?;
    let mut cfg = Config::new(a.traces.clone(), a.dem.clone(), a.width.unwrap_or(0.0));
    if let (Some(st), Some(buffer)) = (&a.stations, a.buffer) {
        cfg = cfg.with_stations(st.clone(), buffer);
    }
    cfg.inputs.traces_layer = a.layer.clone();
    cfg.inputs.stations_layer = a.stations_layer.clone();
    cfg.ribbon.up_width = a.up_width;
    cfg.ribbon.row_spacing = a.row_spacing;
    cfg.ribbon.sweep = a.sweep;
    cfg.ribbon.width_mode = a.width_mode;
    cfg.ribbon.trim_folds = a.trim_folds;
    cfg.ribbon.thickness = a.thickness;
    cfg.ribbon.carry = a.carry_fields.clone();
    cfg.ribbon.carry_interpolation = a.carry_interpolation;
    cfg.ribbon.carry_reach = a.carry_reach;
    if let Some(l) = a.carry_lineation.as_ref().filter(|l| l.len() != 2) {
        anyhow::bail!(
            "--carry-lineation {}: give the stations' plunge field and trend field, separated \
             by a comma (--carry-lineation PLUNGE,TREND)",
            l.join(",")
        );
    }
    cfg.ribbon.carry_lineation = a.carry_lineation.clone();
    cfg.ribbon.carry_trace_fields = a.carry_trace_fields;
    a.fields.apply(&mut cfg);
    a.drape.apply(&mut cfg);
    a.crs.apply(&mut cfg);
    cfg.traces.dip_field = a.trace_dip_field.clone();
    cfg.traces.dip_direction_field = a.trace_dip_direction_field.clone();
    cfg.traces.strike_field = a.trace_strike_field.clone();
    cfg.traces.width_field = a.width_field.clone();
    cfg.traces.horizon_field = a.horizon_field.clone();
    cfg.orient.knots = a.knots;
    cfg.orient.interpolation = a.interpolation;
    cfg.orient.extrapolation = a.extrapolation;
    cfg.orient.decay_distance = a.decay_distance;
    cfg.orient.prefer = a.orientation;
    cfg.orient.from_geometry = a.from_geometry;
    cfg.orient.window = a.window;
    cfg.neighbours.distance = a.neighbour_distance;
    cfg.neighbours.align = a.align_neighbours;
    cfg.check().map_err(in_flag_terms)?;
    check_report_path(a.report.as_ref(), &cfg.inputs.paths())?;
    let named = [
        (Some(&a.output), "TSurf"),
        (a.stations_out.as_ref(), "VSet"),
        (a.traces_out.as_ref(), "PLine"),
        (a.solids_out.as_ref(), "TSurf"),
    ];
    for (p, kind) in named {
        if let Some(p) = p {
            export::check_output_name(p, &[kind], &export::Format::ALL)?;
        }
    }
    let mut bars = Bars::new(quiet);
    let model = pipeline::build(&cfg, &mut bars).map_err(in_flag_terms)?;
    let objs = pipeline::to_gocad(&model, &cfg.name)?;
    let inputs = cfg.inputs.paths();
    let mut planned = vec![(
        a.output.clone(),
        objs.ribbons
            .into_iter()
            .map(Object::TSurf)
            .collect::<Vec<_>>(),
    )];
    if let Some(p) = &a.stations_out {
        planned.push((p.clone(), vec![Object::VSet(objs.stations)]));
    }
    if let Some(p) = &a.traces_out {
        planned.push((p.clone(), vec![Object::PLine(objs.traces)]));
    }
    if let Some(p) = &a.solids_out {
        planned.push((
            p.clone(),
            objs.solids.into_iter().map(Object::TSurf).collect(),
        ));
    }
    let outputs = pipeline::write_outputs(planned, &inputs, &mut bars)?;
    drop(bars);
    let mut report = Report::new(&model, outputs);
    write_report(&mut report, a.report.as_ref(), "ribbon")?;
    print_report(&report, quiet, verbose);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{flag_terms, KEY_FLAGS};

    /// Keys the option checks may name that no command-line flag sets (a command-line
    /// configuration always holds a valid default for them; the commands check their
    /// own output names, so every `output.*` key is empty).
    const NO_FLAG: [&str; 8] = [
        "skeleton.bezier_weight",
        "skeleton.property",
        "skeleton.property_values",
        "skeleton.property_weight",
        "skeleton.rib_samples",
        "dsi.data_weight",
        "tie.station_field",
        "tie.trace_field",
    ];

    /// Every `section.key` (and `[section] key`) named in a string of `text`.
    fn keys_named(text: &str) -> Vec<String> {
        const SECTIONS: [&str; 10] = [
            "inputs",
            "tie",
            "ribbon",
            "drape",
            "orient",
            "neighbours",
            "skeleton",
            "traces",
            "dsi",
            "output",
        ];
        let mut keys = Vec::new();
        for line in text.lines().filter(|l| l.contains('"')) {
            for s in SECTIONS {
                for pat in [format!("{s}."), format!("[{s}] ")] {
                    let mut from = 0;
                    while let Some(at) = line[from..].find(&pat) {
                        let start = from + at;
                        from = start + pat.len();
                        let before = line[..start].chars().last();
                        if pat.ends_with('.')
                            && before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_')
                        {
                            continue;
                        }
                        let name: String = line[from..]
                            .chars()
                            .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                            .collect();
                        if !name.is_empty() {
                            keys.push(format!("{s}.{name}"));
                        }
                    }
                }
            }
        }
        keys.sort();
        keys.dedup();
        keys
    }

    #[test]
    fn every_key_the_option_checks_name_has_its_flag() {
        // The messages of `Config::validate` and of the stages' option errors.
        let config = include_str!("../pipeline/config.rs");
        let start = config.find("fn validate(").expect("Config::validate");
        let end = start + config[start..].find("\n    }\n").expect("end of validate");
        let stages = include_str!("../pipeline/stages.rs");
        let mut named = keys_named(&config[start..end]);
        named.extend(keys_named(stages).into_iter().filter(|k| {
            stages.contains(&format!("\"{k} = ")) || stages.contains(&format!("\"[{k}]"))
        }));
        assert!(named.len() > 20, "the scan finds the keys: {named:?}");
        for key in &named {
            let flagged = KEY_FLAGS.iter().any(|(k, _)| k == key);
            assert!(
                flagged || NO_FLAG.contains(&key.as_str()) || key.starts_with("output."),
                "the option check names {key}: give it its flag in KEY_FLAGS"
            );
        }
    }

    #[test]
    fn messages_in_flag_terms_name_no_pipeline_key() {
        let cases = [
            (
                "tie.buffer = 0: must be a distance > 0 metres",
                "--buffer 0: must be a distance > 0 metres",
            ),
            (
                "orient.extrapolation = \"decay\" needs orient.decay_distance (metres)",
                "--extrapolation \"decay\" needs --decay-distance (metres)",
            ),
            (
                "traces.dip_field needs traces.dip_direction_field or traces.strike_field, and \
                 they need traces.dip_field",
                "--trace-dip-field needs --trace-dip-direction-field or --trace-strike-field, \
                 and they need --trace-dip-field",
            ),
            (
                "give skeleton.slice_spacing or skeleton.slices, not both",
                "give --slice-spacing or --slices, not both",
            ),
            (
                "[skeleton] horizon needs [traces] horizon_field (the field it is a value of)",
                "--horizon needs --horizon-field (the field it is a value of)",
            ),
            (
                "skeleton.horizon = \"B\": no trace has that horizon value (the traces have: A)",
                "--horizon \"B\": no trace has that horizon value (the traces have: A)",
            ),
            (
                "skeleton.slices = 1: at least 2 planes make a surface",
                "--slices 1: at least 2 planes make a surface",
            ),
            (
                "inputs.stations is given but [tie] buffer is missing",
                "--stations is given but --buffer is missing",
            ),
            (
                "neighbours.distance = -1: must be a distance > 0 metres",
                "--neighbour-distance -1: must be a distance > 0 metres",
            ),
        ];
        for (lib, cli) in cases {
            assert_eq!(flag_terms(lib), cli, "{lib}");
        }
        for (key, flag) in KEY_FLAGS {
            let m = flag_terms(&format!("{key} = 3: bad"));
            assert_eq!(m, format!("{flag} 3: bad"), "{key}");
        }
    }
}
