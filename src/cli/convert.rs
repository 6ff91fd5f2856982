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
use georibbon::gocad::{self, CoordinateSystem, Object, PLine, Property, VSet};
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
    /// CSV column of x (default: the first of x, easting, east, lon, longitude).
    #[arg(long)]
    pub x: Option<String>,
    /// CSV column of y (default: the first of y, northing, north, lat, latitude).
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
    /// CSV field delimiter.
    #[arg(long, default_value_t = ',')]
    pub delimiter: char,
    /// Coordinate system name to attach to CSV/Shapefile input (axes X Y Z, m,
    /// ZPOSITIVE Elevation).
    #[arg(long)]
    pub crs_name: Option<String>,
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

fn is_gocad_ext(e: &str) -> bool {
    matches!(
        e,
        "ts" | "pl" | "vs" | "gp" | "gocad" | "so" | "tsurf" | "pline" | "vset"
    )
}

/// Read a GOCAD file with its warnings.
pub(crate) fn read_gocad(path: &Path, quiet: bool) -> anyhow::Result<Vec<Object>> {
    let out = gocad::read_path_with(path, &gocad::ReadOptions::default())
        .with_context(|| format!("reading {}", path.display()))?;
    if !quiet {
        for w in &out.warnings {
            eprintln!("warning: {}: {w}", path.display());
        }
    }
    Ok(out.objects)
}

/// Run `georibbon convert`.
pub fn run_convert(args: &ConvertArgs, quiet: bool) -> anyhow::Result<()> {
    let in_ext = ext(&args.input);
    let mut objects = match in_ext.as_str() {
        "csv" | "txt" | "tsv" => read_csv(args, quiet)?,
        "shp" => read_shp(args, quiet)?,
        _ => read_gocad(&args.input, quiet)?,
    };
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
    let out_ext = ext(&args.output);
    if is_gocad_ext(&out_ext) {
        gocad::write_path(&args.output, &objects)
            .with_context(|| format!("writing {}", args.output.display()))?;
    } else if out_ext == "glb" {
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
        georibbon::fsutil::write_atomic_streamed(&args.output, |w| {
            export::write_glb(w, &objects, &opts)
        })
        .with_context(|| format!("writing {}", args.output.display()))?;
    } else if export::Format::from_path(&args.output).is_some() {
        if args.color_by.is_some() {
            bail!("--color-by applies to .glb output only");
        }
        export::write_path(&args.output, &objects)
            .with_context(|| format!("writing {}", args.output.display()))?;
    } else {
        bail!(
            "{}: unknown output format '.{out_ext}' (use .ts .pl .vs .gp, .obj, .vtk, .vtp, .ply, .dxf, .glb or .csv)",
            args.output.display()
        );
    }
    if !quiet {
        let v: usize = objects.iter().map(Object::vertex_count).sum();
        eprintln!(
            "wrote {} object(s), {v} vertices to {}",
            objects.len(),
            args.output.display()
        );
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

fn find_col(
    headers: &[String],
    given: &Option<String>,
    names: &[&str],
    what: &str,
) -> anyhow::Result<Option<usize>> {
    if let Some(g) = given {
        return match headers.iter().position(|h| h == g) {
            Some(i) => Ok(Some(i)),
            None => bail!("no column '{g}' for {what}; columns are {headers:?}"),
        };
    }
    Ok(names.iter().find_map(|n| {
        headers
            .iter()
            .position(|h| h.trim().eq_ignore_ascii_case(n))
    }))
}

const NO_DATA: f64 = -99999.0;

/// Numeric columns become properties; empty cells get the no-data value -99999.
fn read_csv(args: &ConvertArgs, quiet: bool) -> anyhow::Result<Vec<Object>> {
    let path = &args.input;
    let delim = u8::try_from(args.delimiter).context("--delimiter must be one ASCII character")?;
    let mut rd = csv::ReaderBuilder::new()
        .delimiter(delim)
        .flexible(false)
        .from_path(path)
        .with_context(|| format!("opening {}", path.display()))?;
    let headers: Vec<String> = rd
        .headers()
        .with_context(|| format!("reading the header of {}", path.display()))?
        .iter()
        .map(|s| s.to_string())
        .collect();
    let xi = find_col(
        &headers,
        &args.x,
        &["x", "easting", "east", "lon", "longitude"],
        "x",
    )?
    .with_context(|| {
        format!(
            "{}: no x column (name one with --x); columns are {headers:?}",
            path.display()
        )
    })?;
    let yi = find_col(
        &headers,
        &args.y,
        &["y", "northing", "north", "lat", "latitude"],
        "y",
    )?
    .with_context(|| {
        format!(
            "{}: no y column (name one with --y); columns are {headers:?}",
            path.display()
        )
    })?;
    let zi = find_col(
        &headers,
        &args.z,
        &["z", "elevation", "elev", "altitude", "height"],
        "z",
    )?;
    let li = match &args.line_field {
        Some(f) => Some(headers.iter().position(|h| h == f).with_context(|| {
            format!("no column '{f}' for --line-field; columns are {headers:?}")
        })?),
        None => None,
    };
    let mut points = Vec::new();
    let mut groups: Vec<String> = Vec::new();
    let mut cells: Vec<Vec<String>> = Vec::new();
    for (r, rec) in rd.records().enumerate() {
        let rec = rec.with_context(|| format!("{}: reading row {}", path.display(), r + 2))?;
        let num = |i: usize, what: &str| -> anyhow::Result<f64> {
            let s = rec.get(i).unwrap_or("").trim();
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .with_context(|| {
                    format!(
                        "{}: row {}, column '{}' ({what}): {s:?} is not a number",
                        path.display(),
                        r + 2,
                        headers[i]
                    )
                })
        };
        let z = match zi {
            Some(i) => num(i, "z")?,
            None => args.z_value,
        };
        points.push(DVec3::new(num(xi, "x")?, num(yi, "y")?, z));
        if let Some(i) = li {
            groups.push(rec.get(i).unwrap_or("").to_string());
        }
        cells.push(rec.iter().map(|s| s.trim().to_string()).collect());
    }
    let skip = [Some(xi), Some(yi), zi, li];
    let mut props = Vec::new();
    for (c, h) in headers.iter().enumerate() {
        if skip.contains(&Some(c)) {
            continue;
        }
        let vals: Option<Vec<f64>> = cells
            .iter()
            .map(|row| {
                let s = row.get(c).map(String::as_str).unwrap_or("");
                if s.is_empty() {
                    Some(NO_DATA)
                } else {
                    s.parse::<f64>().ok().filter(|v| v.is_finite())
                }
            })
            .collect();
        match vals {
            Some(v) => {
                let mut p = Property::new(h, 1, v);
                if cells
                    .iter()
                    .any(|row| row.get(c).is_none_or(|s| s.is_empty()))
                {
                    p.no_data = Some(NO_DATA);
                }
                props.push(p);
            }
            None => {
                if !quiet {
                    eprintln!("note: column '{h}' is not numeric; not kept as a property");
                }
            }
        }
    }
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

fn field_number(v: &shapefile::dbase::FieldValue) -> Option<Option<f64>> {
    use shapefile::dbase::FieldValue as F;
    match v {
        F::Numeric(x) => Some(*x),
        F::Float(x) => Some(x.map(f64::from)),
        F::Integer(i) => Some(Some(f64::from(*i))),
        F::Double(d) => Some(Some(*d)),
        F::Currency(c) => Some(Some(*c)),
        F::Logical(b) => Some(b.map(|b| if b { 1.0 } else { 0.0 })),
        _ => None,
    }
}

fn read_shp(args: &ConvertArgs, quiet: bool) -> anyhow::Result<Vec<Object>> {
    use shapefile::Shape;
    let path = &args.input;
    let mut rd = shapefile::Reader::from_path(path)
        .with_context(|| format!("opening {}", path.display()))?;
    let z0 = args.z_value;
    let mut point_feats: Vec<(Vec<DVec3>, shapefile::dbase::Record)> = Vec::new();
    // Parts of line features, each with whether it is a closed polygon ring.
    type Parts = Vec<(Vec<DVec3>, bool)>;
    let mut line_feats: Vec<(Parts, shapefile::dbase::Record)> = Vec::new();
    let xy = |x: f64, y: f64| DVec3::new(x, y, z0);
    // A polygon ring repeats its first vertex at the end: drop the repeat and close
    // the line with a segment back to the first vertex instead.
    let ring = |pts: Vec<DVec3>| {
        let mut pts = pts;
        if pts.len() > 2 && pts.first() == pts.last() {
            pts.pop();
        }
        (pts, true)
    };
    let open = |pts: Vec<DVec3>| (pts, false);
    for (k, item) in rd.iter_shapes_and_records().enumerate() {
        let (shape, rec) =
            item.with_context(|| format!("{}: reading feature {k}", path.display()))?;
        match shape {
            Shape::NullShape => {}
            Shape::Point(p) => point_feats.push((vec![xy(p.x, p.y)], rec)),
            Shape::PointM(p) => point_feats.push((vec![xy(p.x, p.y)], rec)),
            Shape::PointZ(p) => point_feats.push((vec![DVec3::new(p.x, p.y, p.z)], rec)),
            Shape::Multipoint(m) => {
                point_feats.push((m.points().iter().map(|p| xy(p.x, p.y)).collect(), rec))
            }
            Shape::MultipointM(m) => {
                point_feats.push((m.points().iter().map(|p| xy(p.x, p.y)).collect(), rec))
            }
            Shape::MultipointZ(m) => point_feats.push((
                m.points()
                    .iter()
                    .map(|p| DVec3::new(p.x, p.y, p.z))
                    .collect(),
                rec,
            )),
            Shape::Polyline(l) => line_feats.push((
                l.parts()
                    .iter()
                    .map(|p| open(p.iter().map(|q| xy(q.x, q.y)).collect()))
                    .collect(),
                rec,
            )),
            Shape::PolylineM(l) => line_feats.push((
                l.parts()
                    .iter()
                    .map(|p| open(p.iter().map(|q| xy(q.x, q.y)).collect()))
                    .collect(),
                rec,
            )),
            Shape::PolylineZ(l) => line_feats.push((
                l.parts()
                    .iter()
                    .map(|p| open(p.iter().map(|q| DVec3::new(q.x, q.y, q.z)).collect()))
                    .collect(),
                rec,
            )),
            Shape::Polygon(g) => line_feats.push((
                g.rings()
                    .iter()
                    .map(|r| ring(r.points().iter().map(|q| xy(q.x, q.y)).collect()))
                    .collect(),
                rec,
            )),
            Shape::PolygonM(g) => line_feats.push((
                g.rings()
                    .iter()
                    .map(|r| ring(r.points().iter().map(|q| xy(q.x, q.y)).collect()))
                    .collect(),
                rec,
            )),
            Shape::PolygonZ(g) => line_feats.push((
                g.rings()
                    .iter()
                    .map(|r| {
                        ring(
                            r.points()
                                .iter()
                                .map(|q| DVec3::new(q.x, q.y, q.z))
                                .collect(),
                        )
                    })
                    .collect(),
                rec,
            )),
            Shape::Multipatch(_) => {
                if !quiet {
                    eprintln!("note: feature {k} is a Multipatch; skipped");
                }
            }
        }
    }
    let name = default_name(args);
    let want_lines = match args.kind {
        Some(InputKind::Pline) => true,
        Some(InputKind::Vset) => false,
        None => !line_feats.is_empty(),
    };
    // Numeric attribute names (sorted: dBase records carry no order here).
    let recs: Vec<&shapefile::dbase::Record> = if want_lines {
        line_feats.iter().map(|f| &f.1).collect()
    } else {
        point_feats.iter().map(|f| &f.1).collect()
    };
    let mut fields: Vec<String> = Vec::new();
    if let Some(r) = recs.first() {
        let rr: shapefile::dbase::Record = (*r).clone();
        for (n, v) in rr {
            if field_number(&v).is_some() {
                fields.push(n);
            }
        }
    }
    fields.sort();
    let attr = |r: &shapefile::dbase::Record, f: &str| {
        r.get(f)
            .and_then(field_number)
            .flatten()
            .filter(|v| v.is_finite())
    };
    let make_props = |counts: &[(usize, &shapefile::dbase::Record)]| -> Vec<Property> {
        fields
            .iter()
            .map(|f| {
                let mut any_missing = false;
                let values: Vec<f64> = counts
                    .iter()
                    .flat_map(|(n, r)| {
                        let v = attr(r, f).unwrap_or_else(|| {
                            any_missing = true;
                            NO_DATA
                        });
                        std::iter::repeat_n(v, *n)
                    })
                    .collect();
                let mut p = Property::new(f, 1, values);
                if any_missing {
                    p.no_data = Some(NO_DATA);
                }
                p
            })
            .collect()
    };
    let obj: Object = if want_lines {
        if line_feats.is_empty() && !point_feats.is_empty() {
            bail!(
                "{}: --kind pline but the Shapefile has only points",
                path.display()
            );
        }
        let mut l = PLine::new(&name);
        let mut counts = Vec::new();
        for (parts, rec) in &line_feats {
            let n: usize = parts.iter().map(|p| p.0.len()).sum();
            counts.push((n, rec));
            for (pts, closed) in parts {
                l.push_polyline(pts);
                if let Some(part) = l.parts.last_mut() {
                    let r = part.vertices.clone();
                    if *closed && r.len() > 2 {
                        part.segments.push([r.end - 1, r.start]);
                    }
                }
            }
        }
        l.properties = make_props(&counts);
        l.into()
    } else {
        let mut pts: Vec<DVec3> = point_feats.iter().flat_map(|f| f.0.clone()).collect();
        let mut counts: Vec<(usize, &shapefile::dbase::Record)> =
            point_feats.iter().map(|(p, r)| (p.len(), r)).collect();
        if point_feats.is_empty() {
            // --kind vset on lines: their vertices.
            for (parts, rec) in &line_feats {
                let n: usize = parts.iter().map(|p| p.0.len()).sum();
                pts.extend(parts.iter().flat_map(|p| p.0.iter().copied()));
                counts.push((n, rec));
            }
        }
        let mut v = VSet::new(&name, pts);
        v.properties = make_props(&counts);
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
