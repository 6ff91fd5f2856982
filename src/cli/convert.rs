//! `georibbon convert` and `georibbon diff`.
//!
//! `convert IN OUT`: the formats are told by the extensions. Inputs: GOCAD ASCII
//! (`.ts`, `.pl`, `.vs`, `.gp`, `.gocad`, or anything else that starts like GOCAD),
//! CSV (`.csv`: points to a VSet, or lines to a PLine with `--line-field`), Shapefile
//! (`.shp`: points to a VSet, polylines and polygon rings to a PLine). Outputs: GOCAD
//! (normalised: 1-based ids, full precision), `.obj`, `.vtk` (legacy PolyData), `.vtp`
//! (VTK XML PolyData), `.ply` (binary), `.dxf` (R12), `.glb` (binary glTF 2.0), `.csv`
//! (see `formats/exports.md`).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};
use georibbon::export;
use georibbon::gis::{self, StationOptions};
use georibbon::gocad::{self, CoordinateSystem, Object, PLine, Property, VSet};
use georibbon::pipeline::{Warning, WarningKind};
use glam::DVec3;

/// What CSV or Shapefile input becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum InputKind {
    /// A VSet of points.
    Vset,
    /// A PLine of polylines.
    Pline,
}

/// Arguments of `georibbon convert`.
#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// Input file: GOCAD (.ts .pl .vs .gp), CSV (.csv) or Shapefile (.shp).
    pub input: PathBuf,
    /// Output file: GOCAD (.ts .pl .vs .gp), .obj, .vtk (legacy VTK PolyData), .vtp (VTK
    /// XML PolyData, ParaView), .ply (binary PLY: faces, edges, vertex properties), .dxf
    /// (DXF R12: 3DFACE, 3D POLYLINE, POINT; a layer per object), .glb (binary glTF 2.0,
    /// float32 positions about a local origin) or .csv.
    pub output: PathBuf,
    /// .glb output: colour the vertices by this property (viridis over its range).
    #[arg(long, value_name = "PROPERTY")]
    pub color_by: Option<String>,
    /// Object name for CSV/Shapefile input (default: the input file's stem).
    #[arg(long)]
    pub name: Option<String>,
    /// What CSV/Shapefile input becomes (default: VSet for CSV without --line-field;
    /// by geometry type for a Shapefile).
    #[arg(long, value_enum)]
    pub kind: Option<InputKind>,
    /// CSV column of x (default: the first of x, easting, east, utm_e, utm_x, lon,
    /// longitude, case-insensitively).
    #[arg(long)]
    pub x: Option<String>,
    /// CSV column of y (default: the first of y, northing, north, utm_n, utm_y, lat,
    /// latitude).
    #[arg(long)]
    pub y: Option<String>,
    /// CSV column of z (default: the first of z, elevation, elev, altitude, height;
    /// without one, --z-value is used).
    #[arg(long)]
    pub z: Option<String>,
    /// z for 2D input (CSV without a z column, 2D Shapefile shapes).
    #[arg(long, default_value_t = 0.0)]
    pub z_value: f64,
    /// CSV: rows with the same value in this column form one line (rows in file order).
    #[arg(long)]
    pub line_field: Option<String>,
    /// CSV field delimiter (default: the most frequent of `,`, `;` and tab on the
    /// header line).
    #[arg(long)]
    pub delimiter: Option<char>,
    /// Coordinate system name to attach to CSV/Shapefile input (axes X Y Z, m,
    /// ZPOSITIVE Elevation).
    #[arg(long)]
    pub crs_name: Option<String>,
    /// Also write a JSON report: the file written and every warning with its kind
    /// (formats/report.md).
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
}

/// Arguments of `georibbon diff`.
#[derive(Debug, clap::Args)]
pub struct DiffArgs {
    /// First GOCAD file.
    pub a: PathBuf,
    /// Second GOCAD file.
    pub b: PathBuf,
    /// Tolerance in metres for vertex positions (and property values).
    #[arg(long, default_value_t = 0.0)]
    pub tol: f64,
    /// Compare geometry only: skip header entries, geology keywords, property class
    /// headers, unmodelled lines, REGION lines and atom-region indicators,
    /// BSTONE/BORDER, and property units/classes/kinds/subclasses/legal ranges.
    #[arg(long)]
    pub ignore_metadata: bool,
}

fn ext(p: &Path) -> String {
    p.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Read a GOCAD file, printing its warnings (unless `quiet`).
pub(crate) fn read_gocad(path: &Path, quiet: bool) -> anyhow::Result<Vec<Object>> {
    let mut warnings = Vec::new();
    let objects = read_gocad_noting(path, &mut warnings)?;
    if !quiet {
        super::run::print_warnings(&warnings, true);
    }
    Ok(objects)
}

/// Read a GOCAD file; its warnings (lines skipped or read leniently) are added to
/// `warnings`, each naming the file and line.
pub(crate) fn read_gocad_noting(
    path: &Path,
    warnings: &mut Vec<Warning>,
) -> anyhow::Result<Vec<Object>> {
    let out = gocad::read_path_with(path, &gocad::ReadOptions::default())
        .with_context(|| format!("reading {}", path.display()))?;
    warnings.extend(
        out.warnings
            .iter()
            .map(|w| Warning::new(WarningKind::Gocad, format!("{}: {w}", path.display()))),
    );
    Ok(out.objects)
}

/// Run `georibbon convert`.
pub fn run_convert(args: &ConvertArgs, quiet: bool, verbose: bool) -> anyhow::Result<()> {
    super::run::check_report_path(args.report.as_ref(), &[&args.input])?;
    let in_ext = ext(&args.input);
    let mut warnings = Vec::new();
    let mut objects = match in_ext.as_str() {
        "csv" | "txt" | "tsv" => read_csv(args, &mut warnings)?,
        "shp" => read_shp(args, &mut warnings)?,
        _ => read_gocad_noting(&args.input, &mut warnings)?,
    };
    if objects.is_empty() {
        bail!(
            "{}: no GOCAD object found (the file is empty or holds only comments): nothing \
             to convert",
            args.input.display()
        );
    }
    if !quiet {
        super::run::print_warnings(&warnings, verbose);
    }
    if let Some(c) = &args.crs_name {
        for o in &mut objects {
            let crs = CoordinateSystem::new(c);
            match o {
                Object::VSet(v) => v.crs = Some(crs),
                Object::PLine(v) => v.crs = Some(crs),
                Object::TSurf(v) => v.crs = Some(crs),
            }
        }
    }
    let format = export::check_output(&args.output, &objects, &export::Format::ALL)?;
    if format == export::Format::Gocad {
        super::progress::write_objects(&args.output, &objects, format, quiet)?;
    } else if format == export::Format::Glb {
        if let Some(name) = &args.color_by {
            let known = objects.iter().any(|o| {
                o.properties()
                    .iter()
                    .any(|p| &p.name == name && p.esize == 1)
            });
            if !known {
                bail!(
                    "--color-by {name:?}: no object of {} has a property of that name with one value per vertex",
                    args.input.display()
                );
            }
        }
        let opts = export::GlbOptions {
            color_by: args.color_by.clone(),
            ..Default::default()
        };
        super::progress::write_with_bar(&args.output, quiet, |mut w| {
            Ok(export::write_glb(&mut w, &objects, &opts)?)
        })?;
    } else {
        if args.color_by.is_some() {
            bail!("--color-by applies to .glb output only");
        }
        super::progress::write_objects(&args.output, &objects, format, quiet)?;
    }
    let mut report = super::run::report_of(vec![args.output.clone()], warnings);
    super::run::write_report(&mut report, args.report.as_ref(), "convert")?;
    if !quiet {
        let v: usize = objects.iter().map(Object::vertex_count).sum();
        eprintln!(
            "wrote {} object(s), {v} vertices to {}",
            objects.len(),
            args.output.display()
        );
        if let Some(p) = &args.report {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

fn default_name(args: &ConvertArgs) -> String {
    args.name.clone().unwrap_or_else(|| {
        args.input
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "object".into())
    })
}

/// GOCAD properties from the records' numeric attributes (see
/// [`gis::numeric_columns`]); the others are named in a note.
fn properties<'a>(
    rows: impl IntoIterator<Item = (&'a [(String, gis::AttrValue)], usize)>,
    skip: &[&str],
    warnings: &mut Vec<Warning>,
) -> Vec<Property> {
    let p = gis::numeric_columns(rows, skip);
    for n in &p.not_numeric {
        warnings.push(Warning::new(
            WarningKind::NotNumeric,
            format!("field '{n}' is not numeric; not kept as a property"),
        ));
    }
    p.columns
        .into_iter()
        .map(|c| {
            let mut p = Property::new(&c.name, 1, c.values);
            p.no_data = c.no_data;
            p
        })
        .collect()
}

/// A CSV table (the library's one CSV reader): numeric columns become properties with
/// the no-data value -99999 for empty cells.
fn read_csv(args: &ConvertArgs, warnings: &mut Vec<Warning>) -> anyhow::Result<Vec<Object>> {
    let path = &args.input;
    let mut opts = gis::CsvOptions::new();
    if let Some(d) = args.delimiter {
        opts = opts.with_delimiter(
            u8::try_from(d)
                .ok()
                .filter(u8::is_ascii)
                .context("--delimiter must be one ASCII character")?,
        );
    }
    let t = gis::CsvTable::read_path(path, &opts)?;
    let xi = t.require_column(args.x.as_deref(), StationOptions::X_NAMES, "x")?;
    let yi = t.require_column(args.y.as_deref(), StationOptions::Y_NAMES, "y")?;
    let zi = t.find_column(args.z.as_deref(), StationOptions::Z_NAMES, "z")?;
    let li = t.find_column(args.line_field.as_deref(), &[], "--line-field")?;
    let mut points = Vec::with_capacity(t.rows.len());
    let mut groups: Vec<String> = Vec::new();
    for r in 0..t.rows.len() {
        let z = match zi {
            Some(i) => t.number(r, i)?,
            None => args.z_value,
        };
        points.push(DVec3::new(t.number(r, xi)?, t.number(r, yi)?, z));
        if let Some(i) = li {
            groups.push(t.rows[r].cells[i].clone());
        }
    }
    let skip: Vec<&str> = [Some(xi), Some(yi), zi, li]
        .into_iter()
        .flatten()
        .map(|i| t.names[i].as_str())
        .collect();
    let attrs: Vec<Vec<(String, gis::AttrValue)>> = (0..t.rows.len()).map(|r| t.attrs(r)).collect();
    let props = properties(attrs.iter().map(|a| (&a[..], 1)), &skip, warnings);
    let name = default_name(args);
    let kind = args.kind.unwrap_or(if li.is_some() {
        InputKind::Pline
    } else {
        InputKind::Vset
    });
    let obj: Object = match kind {
        InputKind::Vset => {
            let mut v = VSet::new(&name, points);
            v.properties = props;
            v.into()
        }
        InputKind::Pline => {
            // Group rows into lines by the line field (one line if none), keeping
            // first-appearance order; properties follow the vertices.
            let mut order: Vec<String> = Vec::new();
            let mut members: HashMap<String, Vec<usize>> = HashMap::new();
            for (i, g) in groups.iter().enumerate() {
                if !members.contains_key(g) {
                    order.push(g.clone());
                }
                members.entry(g.clone()).or_default().push(i);
            }
            if li.is_none() {
                order = vec![String::new()];
                members.insert(String::new(), (0..points.len()).collect());
            }
            let perm: Vec<usize> = order.iter().flat_map(|g| members[g].clone()).collect();
            let lines: Vec<Vec<DVec3>> = order
                .iter()
                .map(|g| members[g].iter().map(|&i| points[i]).collect())
                .collect();
            let mut l = PLine::from_polylines(&name, &lines);
            for mut p in props {
                p.values = perm.iter().map(|&i| p.values[i]).collect();
                l.properties.push(p);
            }
            l.into()
        }
    };
    Ok(vec![obj])
}

/// A Shapefile through the library's one reader ([`gis::read_shapefile`]: a null shape
/// is an error, a polygon ring keeps its closing vertex): points (and Multipoints) to a
/// VSet, lines and rings to a PLine; numeric attributes become properties.
fn read_shp(args: &ConvertArgs, warnings: &mut Vec<Warning>) -> anyhow::Result<Vec<Object>> {
    let path = &args.input;
    let t = gis::read_shapefile(path)?;
    let z0 = args.z_value;
    let p3 = |v: &gis::Vertex| DVec3::new(v.x, v.y, v.z.unwrap_or(z0));
    let (mut point_feats, mut line_feats) = (Vec::new(), Vec::new());
    for f in &t.features {
        match &f.geometry {
            gis::Geometry::Points(v) => point_feats.push((v, f)),
            gis::Geometry::Lines { parts, .. } => line_feats.push((parts, f)),
        }
    }
    let name = default_name(args);
    let want_lines = match args.kind {
        Some(InputKind::Pline) => true,
        Some(InputKind::Vset) => false,
        None => !line_feats.is_empty(),
    };
    let obj: Object = if want_lines {
        if line_feats.is_empty() {
            bail!(
                "{}: --kind pline but the Shapefile has only points",
                path.display()
            );
        }
        let mut l = PLine::new(&name);
        let mut counts = Vec::new();
        for (parts, f) in &line_feats {
            counts.push((&f.attrs[..], parts.iter().map(Vec::len).sum()));
            for part in parts.iter() {
                let pts: Vec<DVec3> = part.iter().map(p3).collect();
                l.push_polyline(&pts);
            }
        }
        l.properties = properties(counts, &[], warnings);
        l.into()
    } else {
        let mut pts = Vec::new();
        let mut counts = Vec::new();
        for (v, f) in &point_feats {
            pts.extend(v.iter().map(p3));
            counts.push((&f.attrs[..], v.len()));
        }
        // --kind vset on lines: their vertices.
        for (parts, f) in &line_feats {
            let n: usize = parts.iter().map(Vec::len).sum();
            pts.extend(parts.iter().flatten().map(p3));
            counts.push((&f.attrs[..], n));
        }
        let mut v = VSet::new(&name, pts);
        v.properties = properties(counts, &[], warnings);
        v.into()
    };
    Ok(vec![obj])
}

/// Run `georibbon diff`: `Ok(ExitCode::from(1))` when the files differ.
pub fn run_diff(args: &DiffArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    if !(args.tol >= 0.0 && args.tol.is_finite()) {
        bail!(
            "--tol must be a finite, non-negative number of metres, not {}",
            args.tol
        );
    }
    let a = read_gocad(&args.a, quiet)?;
    let b = read_gocad(&args.b, quiet)?;
    let d = gocad::diff_with(
        &a,
        &b,
        &gocad::DiffOptions::default()
            .with_tol(args.tol)
            .with_ignore_metadata(args.ignore_metadata),
    );
    for x in &d {
        println!("{x}");
    }
    if d.is_empty() {
        if !quiet {
            eprintln!(
                "{} and {} agree ({} object(s), tolerance {} m)",
                args.a.display(),
                args.b.display(),
                a.len(),
                args.tol
            );
        }
        Ok(ExitCode::SUCCESS)
    } else {
        if !quiet {
            eprintln!("{} difference(s)", d.len());
        }
        Ok(ExitCode::from(1))
    }
}
