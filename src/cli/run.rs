//! `georibbon run`, `georibbon drape` and `georibbon ribbon`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use georibbon::gis::TraceOptions;
use georibbon::gocad::{self, Object, PLine};
use georibbon::orient::KnotSpacing;
use georibbon::pipeline::{self, Config, Progress, Report};
use georibbon::ribbon::Sweep;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Arguments of `georibbon run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The pipeline file (TOML; see formats/pipeline.md).
    pub pipeline: PathBuf,
    /// Write the outputs into this folder instead of the file's `output.dir`.
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
}

/// Arguments of `georibbon drape`.
#[derive(Debug, clap::Args)]
pub struct DrapeArgs {
    /// Polyline Shapefile of map traces.
    #[arg(long, value_name = "TRACES.shp")]
    pub traces: PathBuf,
    /// DEM: ESRI ASCII grid (.asc) or GeoTIFF (.tif).
    #[arg(long, value_name = "DEM")]
    pub dem: PathBuf,
    /// Output GOCAD PLine (.pl).
    #[arg(short, long, value_name = "OUT.pl")]
    pub output: PathBuf,
    /// Densify to this spacing in metres (default: the DEM cell size).
    #[arg(long, value_name = "METRES")]
    pub spacing: Option<f64>,
    /// The trace id field (detected when absent).
    #[arg(long, value_name = "NAME")]
    pub id_field: Option<String>,
}

/// Arguments of `georibbon ribbon`.
#[derive(Debug, clap::Args)]
pub struct RibbonArgs {
    /// Polyline Shapefile of map traces.
    #[arg(long, value_name = "TRACES.shp")]
    pub traces: PathBuf,
    /// Strike/dip stations: Point Shapefile (.shp) or CSV (.csv).
    #[arg(long, value_name = "STATIONS")]
    pub stations: PathBuf,
    /// DEM: ESRI ASCII grid (.asc) or GeoTIFF (.tif).
    #[arg(long, value_name = "DEM")]
    pub dem: PathBuf,
    /// Buffer distance in metres: stations farther from every trace are not used.
    #[arg(long, value_name = "METRES")]
    pub buffer: f64,
    /// Down-dip width of the ribbons in metres.
    #[arg(long, value_name = "METRES")]
    pub width: f64,
    /// Up-dip width in metres (default 0).
    #[arg(long, value_name = "METRES", default_value_t = 0.0)]
    pub up_width: f64,
    /// Spacing of the rows across a ribbon, metres.
    #[arg(long, value_name = "METRES", default_value_t = georibbon::ribbon::DEFAULT_ROW_SPACING)]
    pub row_spacing: f64,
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
    /// Trace id field (detected when absent).
    #[arg(long, value_name = "NAME")]
    pub trace_id_field: Option<String>,
    /// Knot sequence for interpolating orientations along a trace.
    #[arg(long, value_enum, default_value_t = KnotSpacing::ArcLength)]
    pub knots: KnotSpacing,
    /// Direction of the ribbon rows within the local plane.
    #[arg(long, value_enum, default_value_t = Sweep::DipVector)]
    pub sweep: Sweep,
    /// Output GOCAD TSurf of the ribbons (.ts).
    #[arg(short, long, value_name = "OUT.ts")]
    pub output: PathBuf,
    /// Also write the tied stations as a GOCAD VSet.
    #[arg(long, value_name = "OUT.vs")]
    pub stations_out: Option<PathBuf>,
    /// Also write the draped traces as a GOCAD PLine.
    #[arg(long, value_name = "OUT.pl")]
    pub traces_out: Option<PathBuf>,
}

/// Progress bars on stderr (hidden with --quiet or when stderr is not a terminal).
pub struct Bars {
    bar: ProgressBar,
}

impl Bars {
    /// New bars; `quiet` hides them.
    pub fn new(quiet: bool) -> Self {
        let bar = ProgressBar::new(0);
        if quiet {
            bar.set_draw_target(ProgressDrawTarget::hidden());
        }
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg} {pos}/{len}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Self { bar }
    }
}

impl Progress for Bars {
    fn stage(&mut self, name: &str, total: u64) {
        self.bar.set_length(total);
        self.bar.set_position(0);
        self.bar.set_message(name.to_string());
        self.bar.tick();
    }
    fn advance(&mut self, n: u64) {
        self.bar.inc(n);
    }
}

impl Drop for Bars {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}

fn print_report(r: &Report, quiet: bool) {
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    if quiet {
        return;
    }
    println!(
        "{} traces draped, {} stations tied ({} outside every buffer), {} ribbons ({} triangles)",
        r.traces, r.tied, r.untied, r.ribbons, r.triangles
    );
    for p in &r.outputs {
        println!("wrote {}", p.display());
    }
}

/// Run `georibbon run`.
pub fn run(a: &RunArgs, quiet: bool) -> Result<()> {
    let mut bars = Bars::new(quiet);
    let r = pipeline::run(&a.pipeline, a.out_dir.as_deref(), &mut bars)
        .with_context(|| format!("running pipeline {}", a.pipeline.display()))?;
    drop(bars);
    print_report(&r, quiet);
    Ok(())
}

/// Run `georibbon drape`.
pub fn drape(a: &DrapeArgs, quiet: bool) -> Result<()> {
    let mut opts = TraceOptions::new();
    if let Some(f) = &a.id_field {
        opts = opts.with_id_field(f.clone());
    }
    pipeline::check_not_input(&a.output, &[&a.traces, &a.dem])?;
    let (dem, traces) = pipeline::drape_traces(&a.traces, &a.dem, &opts, a.spacing)?;
    let lines: Vec<_> = traces.iter().map(|t| t.points.clone()).collect();
    let name = a
        .traces
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "traces".into());
    let mut pl = PLine::from_polylines(&name, &lines);
    pl.crs = pipeline::gocad_crs(&dem);
    gocad::write_path(&a.output, &[Object::PLine(pl)])
        .with_context(|| format!("writing {}", a.output.display()))?;
    if !quiet {
        let n: usize = lines.iter().map(Vec::len).sum();
        println!(
            "{} traces draped ({n} vertices); wrote {}",
            lines.len(),
            a.output.display()
        );
    }
    Ok(())
}

fn file_name(p: &Path) -> Result<(PathBuf, String)> {
    let name = p
        .file_name()
        .with_context(|| format!("{} is not a file path", p.display()))?
        .to_string_lossy()
        .into_owned();
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((dir, name))
}

/// Run `georibbon ribbon`.
pub fn ribbon(a: &RibbonArgs, quiet: bool) -> Result<()> {
    let mut cfg = Config::new(
        a.traces.clone(),
        a.stations.clone(),
        a.dem.clone(),
        a.buffer,
        a.width,
    );
    cfg.ribbon.up_width = a.up_width;
    cfg.ribbon.row_spacing = a.row_spacing;
    cfg.stations.dip_field = a.dip_field.clone();
    cfg.stations.dip_direction_field = a.dip_direction_field.clone();
    cfg.stations.strike_field = a.strike_field.clone();
    cfg.stations.overturned_field = a.overturned_field.clone();
    cfg.stations.id_field = a.station_id_field.clone();
    cfg.traces.id_field = a.trace_id_field.clone();
    cfg.ribbon.sweep = a.sweep;
    cfg.orient.knots = a.knots;
    cfg.check(Path::new("the command line"))?;
    let (dir, ts) = file_name(&a.output)?;
    cfg.output.dir = dir.clone();
    cfg.output.ribbons = ts;
    cfg.output.stations = String::new();
    cfg.output.traces = String::new();
    // The optional outputs may live in other folders: give them as paths relative to
    // the ribbon's folder only when they share it, else write them separately below.
    let mut bars = Bars::new(quiet);
    let model = pipeline::build(&cfg, &mut bars)?;
    let (vs, pl, surfs) = pipeline::to_gocad(&model, &cfg.name)?;
    let inputs = [&cfg.inputs.traces, &cfg.inputs.stations, &cfg.inputs.dem];
    let mut planned = vec![(
        a.output.clone(),
        surfs.into_iter().map(Object::TSurf).collect::<Vec<_>>(),
    )];
    if let Some(p) = &a.stations_out {
        planned.push((p.clone(), vec![Object::VSet(vs)]));
    }
    if let Some(p) = &a.traces_out {
        planned.push((p.clone(), vec![Object::PLine(pl)]));
    }
    let outputs = pipeline::write_outputs(planned, &inputs, &mut bars)?;
    drop(bars);
    let report = Report::new(&model, outputs);
    print_report(&report, quiet);
    Ok(())
}
