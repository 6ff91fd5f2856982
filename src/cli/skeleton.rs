//! `georibbon skeleton`: from one horizon's map traces and stations to a 3D surface —
//! ribbons guide the ribs, slicing planes along the axis cut the draped traces, ribs
//! through the depth line are skinned and smoothed by DSI.

use std::path::PathBuf;

use anyhow::Result;
use georibbon::gocad::Object;
use georibbon::pipeline::{self, Config, Report, SkeletonConfig};
use georibbon::skeleton::{RibKind, SkinKind, DEFAULT_SKIN_TOLERANCE};

use super::run::{check_report_path, print_report, write_report, Bars, StationFields};

/// Arguments of `georibbon skeleton`.
#[derive(Debug, clap::Args)]
pub struct SkeletonArgs {
    /// Polyline Shapefile of map traces (with the gdal feature, any OGR vector source).
    #[arg(long, value_name = "TRACES.shp")]
    pub traces: PathBuf,
    /// The layer of a multi-layer --traces source (GeoPackage, File Geodatabase, ...).
    #[arg(long, value_name = "NAME")]
    pub layer: Option<String>,
    /// Strike/dip stations: Point Shapefile (.shp) or CSV (.csv), with the gdal feature
    /// any OGR vector source.
    #[arg(long, value_name = "STATIONS")]
    pub stations: PathBuf,
    /// The layer of a multi-layer --stations source.
    #[arg(long, value_name = "NAME")]
    pub stations_layer: Option<String>,
    /// DEM: ESRI ASCII grid (.asc) or GeoTIFF (.tif); with the gdal feature any raster
    /// GDAL reads.
    #[arg(long, value_name = "DEM")]
    pub dem: PathBuf,
    /// Buffer distance in metres: stations farther from every trace are not used.
    #[arg(long, value_name = "METRES")]
    pub buffer: f64,
    /// Trace field naming the horizon each trace belongs to.
    #[arg(long, value_name = "NAME", requires = "horizon")]
    pub horizon_field: Option<String>,
    /// The horizon to build: traces whose --horizon-field has this value (default: all).
    #[arg(long, value_name = "VALUE", requires = "horizon_field")]
    pub horizon: Option<String>,
    /// The structure's axis as TREND/PLUNGE in degrees, or `auto` (the π-axis of the
    /// stations' and ribbons' normals).
    #[arg(long, value_name = "TREND/PLUNGE|auto", default_value = "auto")]
    pub axis: String,
    /// Slice along this curve (the hinge or trough line of a non-cylindrical fold; CSV
    /// with x,y,z columns or a GOCAD PLine): planes normal to its tangent, instead of a
    /// straight axis.
    #[arg(long, value_name = "LINE.(csv|pl)")]
    pub slice_curve: Option<PathBuf>,
    /// Slicing planes every this many metres along the axis.
    #[arg(long, value_name = "METRES", conflicts_with = "slices")]
    pub slice_spacing: Option<f64>,
    /// Or this many slicing planes (default 20).
    #[arg(long, value_name = "N")]
    pub slices: Option<usize>,
    /// A depth line where the structure bottoms out (CSV with x,y,z columns, or a GOCAD
    /// PLine); without it the depth is estimated from the limbs' dips.
    #[arg(long, value_name = "LINE.(csv|pl)")]
    pub depth_line: Option<PathBuf>,
    /// The rib curve.
    #[arg(long, value_enum, default_value_t = RibKind::Spline)]
    pub rib: RibKind,
    /// Do not smooth the skinned surface with DSI.
    #[arg(long)]
    pub no_dsi: bool,
    /// Width of the ribbons that guide the ribs, metres.
    #[arg(long, value_name = "METRES", default_value_t = 500.0)]
    pub width: f64,
    /// How the stations' and traces' fields are named.
    #[command(flatten)]
    pub fields: StationFields,
    /// Coordinate systems of the inputs and of the model.
    #[command(flatten)]
    pub crs: super::run::CrsArgs,
    /// Output GOCAD TSurf of the surface.
    #[arg(short, long, value_name = "SURFACE.ts")]
    pub output: PathBuf,
    /// Also write the ribs as a GOCAD PLine (one ILINE each).
    #[arg(long, value_name = "RIBS.pl")]
    pub ribs_out: Option<PathBuf>,
    /// Also write the depth line as a GOCAD PLine.
    #[arg(long, value_name = "DEPTH.pl")]
    pub depth_line_out: Option<PathBuf>,
    /// Also write the ribbons as a GOCAD TSurf.
    #[arg(long, value_name = "RIBBONS.ts")]
    pub ribbons_out: Option<PathBuf>,
    /// How the ribs are skinned: `triangles` (the ribs' samples lofted, smoothed by
    /// DSI) or `nurbs` (one exact NURBS surface through the ribs' curves, written
    /// tessellated to --tolerance; not smoothed by DSI: it is smooth already).
    #[arg(long, value_enum, default_value_t = SkinKind::Triangles)]
    pub skin: SkinKind,
    /// Chordal tolerance of the NURBS skin's tessellation, metres (with --skin nurbs).
    #[arg(long, value_name = "METRES", default_value_t = DEFAULT_SKIN_TOLERANCE)]
    pub tolerance: f64,
    /// The NURBS skin's exact outputs (with --skin nurbs).
    #[command(flatten)]
    pub exact: super::patch::ExactOutputs,
    /// Also write a JSON report: counts, files written, every warning with its kind,
    /// every untied station (formats/report.md).
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
}

/// Run `georibbon skeleton`.
pub fn run(a: &SkeletonArgs, quiet: bool, verbose: bool) -> Result<()> {
    let mut cfg = Config::new(a.traces.clone(), a.dem.clone(), a.width)
        .with_stations(a.stations.clone(), a.buffer);
    cfg.inputs.traces_layer = a.layer.clone();
    cfg.inputs.stations_layer = a.stations_layer.clone();
    a.fields.apply(&mut cfg);
    a.crs.apply(&mut cfg);
    cfg.traces.horizon_field = a.horizon_field.clone();
    let mut sk = SkeletonConfig::default();
    sk.horizon = a.horizon.clone();
    sk.axis = Some(a.axis.clone());
    sk.slice_curve = a.slice_curve.clone();
    sk.slice_spacing = a.slice_spacing;
    sk.slices = a.slices;
    sk.depth_line = a.depth_line.clone();
    sk.rib = a.rib;
    sk.skin = a.skin;
    sk.skin_tolerance = Some(a.tolerance);
    cfg.skeleton = Some(sk);
    cfg.dsi.enabled = !a.no_dsi;
    let exact_given = [
        &a.exact.net_out,
        &a.exact.net_lines_out,
        &a.exact.iges_out,
        &a.exact.obj_out,
    ]
    .iter()
    .any(|o| o.is_some());
    if a.skin == SkinKind::Triangles && exact_given {
        anyhow::bail!(
            "--net-out, --net-lines-out, --iges-out and --obj-out write the NURBS skin: give --skin nurbs"
        );
    }
    if !(a.tolerance.is_finite() && a.tolerance > 0.0) {
        anyhow::bail!(
            "--tolerance {}: expected a finite number of metres > 0",
            a.tolerance
        );
    }
    cfg.check().map_err(super::run::in_flag_terms)?;
    check_report_path(a.report.as_ref(), &cfg.inputs.paths())?;
    let named = [
        (Some(&a.output), "TSurf"),
        (a.ribs_out.as_ref(), "PLine"),
        (a.depth_line_out.as_ref(), "PLine"),
        (a.ribbons_out.as_ref(), "TSurf"),
    ];
    for (p, kind) in named {
        if let Some(p) = p {
            georibbon::export::check_output_name(p, &[kind], &georibbon::export::Format::ALL)?;
        }
    }
    a.exact.check_names()?;
    let mut bars = Bars::new(quiet);
    let model = pipeline::build(&cfg, &mut bars).map_err(super::run::in_flag_terms)?;
    let exact = model.skeleton.as_ref().and_then(|ms| {
        let label = ms.horizon.clone().unwrap_or_else(|| cfg.name.clone());
        ms.nurbs
            .as_ref()
            .map(|n| (n.skinned.surface.clone(), format!("{label}_surface")))
    });
    let objs = pipeline::to_gocad(&model, &cfg.name)?;
    let Some(sk) = objs.skeleton else {
        anyhow::bail!("no skeleton was built");
    };
    let mut inputs = cfg.inputs.paths();
    inputs.extend(a.depth_line.iter().chain(&a.slice_curve));
    let mut planned = vec![(a.output.clone(), vec![Object::TSurf(sk.surface)])];
    if let Some(p) = &a.ribs_out {
        planned.push((p.clone(), vec![Object::PLine(sk.ribs)]));
    }
    if let Some(p) = &a.depth_line_out {
        planned.push((p.clone(), vec![Object::PLine(sk.depth_line)]));
    }
    if let Some(p) = &a.ribbons_out {
        planned.push((
            p.clone(),
            objs.ribbons.into_iter().map(Object::TSurf).collect(),
        ));
    }
    let mut files = Vec::new();
    if let Some((surface, name)) = &exact {
        a.exact
            .plan(surface, name, model.crs.as_ref(), &mut planned, &mut files)?;
    }
    let outputs = pipeline::write_outputs_and_files(planned, files, &inputs, &mut bars)?;
    drop(bars);
    let mut report = Report::new(&model, outputs);
    write_report(&mut report, a.report.as_ref(), "skeleton")?;
    print_report(&report, quiet, verbose);
    Ok(())
}
