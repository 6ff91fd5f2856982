//! `georibbon tie`: tie strike/dip stations to map traces and write one CSV row per tie
//! (`formats/ties.md`).

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use georibbon::gis::{self, Tie, TieOptions, TiePoint, Trace};
use georibbon::pipeline::{self, Config, Report, Warning, WarningKind};
use glam::DVec3;

use super::run::{
    check_report_path, of_kind, print_warnings, write_report, CrsArgs, DrapeFlags, StationFields,
};

/// Arguments of `georibbon tie`.
#[derive(Debug, clap::Args)]
pub struct TieArgs {
    /// Polyline Shapefile of map traces.
    #[arg(long, value_name = "TRACES.shp")]
    pub traces: PathBuf,
    /// Strike/dip stations: Point Shapefile (.shp) or CSV (.csv).
    #[arg(long, value_name = "STATIONS")]
    pub stations: PathBuf,
    /// DEM (.asc or .tif): when given, the traces are draped and `s` is the arc length
    /// along the draped 3D line; without it, the 2D map length.
    #[arg(long, value_name = "DEM")]
    pub dem: Option<PathBuf>,
    /// Buffer distance in metres: a station farther from every trace is not tied.
    #[arg(long, value_name = "METRES")]
    pub buffer: f64,
    /// Keep only ties where the station's strike is within this many degrees (0..=90) of
    /// the trace direction at the foot point (strike is axial: 0 and 180 are one line).
    #[arg(long, value_name = "DEG")]
    pub max_angle: Option<f64>,
    /// Tie each station to every trace within the buffer, not only the nearest.
    #[arg(long)]
    pub all: bool,
    /// With --dem, densify the traces to this spacing in metres (default: the cell size).
    #[arg(long, value_name = "METRES", requires = "dem")]
    pub spacing: Option<f64>,
    /// How the stations' and traces' fields are named.
    #[command(flatten)]
    pub fields: StationFields,
    /// How the DEM is sampled (with --dem).
    #[command(flatten)]
    pub drape: DrapeFlags,
    /// Coordinate systems of the inputs and of the model (without --dem, the model CRS
    /// is the traces').
    #[command(flatten)]
    pub crs: CrsArgs,
    /// Output CSV, one row per tie (formats/ties.md).
    #[arg(short, long, value_name = "TIES.csv")]
    pub output: PathBuf,
    /// Also write a JSON report: counts, files written, every warning with its kind,
    /// every untied station (formats/report.md).
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
}

/// One line the stations are tied to: a trace part, or one piece of it.
struct TieLine {
    trace: usize,
    piece: usize,
    points: Vec<DVec3>,
}

/// The header of the ties CSV.
pub const HEADER: [&str; 13] = [
    "station_id",
    "trace_id",
    "part",
    "piece",
    "s",
    "distance",
    "side",
    "angle",
    "x",
    "y",
    "foot_x",
    "foot_y",
    "foot_z",
];

fn lines_of(
    a: &TieArgs,
    cfg: &Config,
    traces: &[Trace],
    dem: Option<&(georibbon::gis::Dem, pipeline::Georef)>,
    warnings: &mut Vec<Warning>,
) -> Result<Vec<TieLine>> {
    let (Some(dem_path), Some((dem, georef))) = (&a.dem, dem) else {
        return Ok(traces
            .iter()
            .enumerate()
            .map(|(trace, t)| TieLine {
                trace,
                piece: 0,
                points: t.line.0.iter().map(|c| DVec3::new(c.x, c.y, 0.0)).collect(),
            })
            .collect());
    };
    let opts = cfg.drape_options();
    let mut out = Vec::new();
    let mut dropped = 0;
    for (trace, t) in traces.iter().enumerate() {
        let d = georef
            .drape(dem, &t.line, &opts, a.spacing)
            .with_context(|| {
                format!(
                    "draping trace {:?} ({}, feature {} part {}) on the DEM {}",
                    t.id,
                    a.traces.display(),
                    t.feature + 1,
                    t.part + 1,
                    dem_path.display()
                )
            })?;
        dropped += d.dropped;
        for (piece, points) in d.parts.into_iter().enumerate() {
            out.push(TieLine {
                trace,
                piece,
                points,
            });
        }
    }
    if dropped > 0 {
        warnings.push(Warning::new(
            WarningKind::Drape,
            format!("{dropped} trace piece(s) of fewer than 2 points on valid DEM cells dropped"),
        ));
    }
    Ok(out)
}

fn num(v: f64) -> String {
    format!("{v}")
}

/// Run `georibbon tie`.
pub fn run(a: &TieArgs, quiet: bool, verbose: bool) -> Result<()> {
    if !(a.buffer.is_finite() && a.buffer > 0.0) {
        bail!("--buffer {}: must be a distance > 0 metres", a.buffer);
    }
    if let Some(m) = a.max_angle {
        if !(m.is_finite() && (0.0..=90.0).contains(&m)) {
            bail!("--max-angle {m}: must be an angle within [0, 90] degrees (strike is axial)");
        }
    }
    super::run::check_drape_flags(a.spacing, &a.drape)?;
    let mut inputs = vec![&a.traces, &a.stations];
    inputs.extend(a.dem.as_ref());
    pipeline::check_not_input(&a.output, &inputs)?;
    check_report_path(a.report.as_ref(), &inputs)?;
    // The ties are a CSV table.
    georibbon::export::check_output_name(&a.output, &[], &[georibbon::export::Format::Csv])?;
    // The CRSs first, before any reading: the model CRS is the DEM's (or --model-crs);
    // without a DEM, the traces'.
    // One configuration for the command line's CRS and draping options.
    let mut cfg = Config::new(a.traces.clone(), a.dem.clone().unwrap_or_default(), 0.0);
    a.crs.apply(&mut cfg);
    cfg.drape.spacing = a.spacing;
    a.drape.apply(&mut cfg);
    let crs = cfg.inputs.crs_inputs();
    let dem = match &a.dem {
        Some(p) => {
            let dem = pipeline::read_dem(p)?;
            let g = pipeline::Georef::new(&crs, &dem, p, &a.traces, Some(&a.stations))?;
            Some((dem, g))
        }
        None => None,
    };
    let map_only;
    let georef = match &dem {
        Some((_, g)) => g,
        None => {
            map_only = pipeline::Georef::without_dem(&crs, &a.traces, Some(&a.stations))?;
            &map_only
        }
    };
    if !quiet {
        print_warnings(&of_kind(WarningKind::Crs, &georef.warnings), verbose);
    }
    // The warnings after the CRS ones (printed now, before any reading), for the end.
    let mut warnings = Vec::new();
    let mut traces = gis::read_traces_from(&a.traces, &a.fields.trace_options())?;
    georef.reproject_traces(&a.traces, &mut traces)?;
    let (mut stations, report) = pipeline::read_stations(&a.stations, &a.fields.station_options())?;
    georef.reproject_stations(&mut stations)?;
    let lines = lines_of(a, &cfg, &traces, dem.as_ref(), &mut warnings)?;
    let points: Vec<TiePoint> = stations
        .iter()
        .map(|s| {
            let strike = (s.dip_deg > 0.0).then(|| (s.dip_direction_deg - 90.0).rem_euclid(360.0));
            TiePoint::new(s.x, s.y).with_strike(strike)
        })
        .collect();
    let opts = TieOptions::new(a.buffer)
        .with_max_angle(a.max_angle)
        .with_all(a.all);
    let pts: Vec<Vec<DVec3>> = lines.iter().map(|l| l.points.clone()).collect();
    let ties = gis::ties_per_station(&pts, &points, &opts);

    let trace_id = |t: &Trace| -> String {
        match &a.fields.trace_id_field {
            Some(f) => t
                .attrs
                .iter()
                .find(|(n, _)| n.eq_ignore_ascii_case(f))
                .map(|(_, v)| v.to_string().trim().to_string())
                .unwrap_or_default(),
            None => t.feature.to_string(),
        }
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(HEADER)?;
    let (mut n_rows, mut n_tied) = (0usize, 0usize);
    let mut untied_ids = Vec::new();
    for (i, (st, st_ties)) in stations.iter().zip(&ties).enumerate() {
        n_tied += usize::from(!st_ties.is_empty());
        let station_id = match &a.fields.station_id_field {
            Some(_) => st.id.clone(),
            None => report.records[i].to_string(),
        };
        if st_ties.is_empty() {
            untied_ids.push(station_id.clone());
        }
        for t in st_ties {
            let Tie {
                trace: li,
                s,
                offset,
                foot,
                side,
                angle_deg,
                ..
            } = *t;
            let line = &lines[li];
            let tr = &traces[line.trace];
            w.write_record([
                station_id.clone(),
                trace_id(tr),
                tr.part.to_string(),
                line.piece.to_string(),
                num(s),
                num(offset),
                side.name().to_string(),
                angle_deg.map(num).unwrap_or_default(),
                num(st.x),
                num(st.y),
                num(foot.x),
                num(foot.y),
                if a.dem.is_some() {
                    num(foot.z)
                } else {
                    String::new()
                },
            ])?;
            n_rows += 1;
        }
    }
    let bytes = w.into_inner().context("building the ties CSV")?;
    georibbon::fsutil::write_atomic::<std::io::Error, _>(&a.output, |f| f.write_all(&bytes))
        .with_context(|| format!("writing {}", a.output.display()))?;
    warnings.extend(of_kind(
        WarningKind::Stations,
        &report.messages(&a.stations),
    ));
    let mut all = of_kind(WarningKind::Crs, &georef.warnings);
    all.extend(warnings.iter().cloned());
    let mut rep = Report {
        traces: traces.len(),
        tied: n_tied,
        untied: stations.len() - n_tied,
        ribbons: 0,
        triangles: 0,
        sources: Vec::new(),
        surface_triangles: 0,
        outputs: vec![a.output.clone()],
        warnings: all,
        untied_ids,
    };
    write_report(&mut rep, a.report.as_ref(), "tie")?;
    if !quiet {
        print_warnings(&warnings, verbose);
        println!(
            "{} stations: {n_tied} tied ({n_rows} ties), {} outside every buffer; wrote {}",
            stations.len(),
            stations.len() - n_tied,
            a.output.display()
        );
        if let Some(p) = &a.report {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}
