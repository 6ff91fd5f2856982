//! `georibbon curve`: fit a curve through nodes from a CSV file, sample it, and write
//! the samples as CSV (`t,x,y,z`) or a GOCAD PLine, optionally with the nodes and the
//! intermediate (phantom) Bézier nodes as a GOCAD VSet.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::ValueEnum;
use georibbon::export::{self, Format};
use georibbon::gis::{CsvOptions, CsvTable, GisError};
use georibbon::gocad;
use georibbon::pipeline::{Warning, WarningKind};
use glam::DVec3;

use georibbon::curve::{
    arc_length, merge_duplicate_nodes, parameterize, sample_by_arc_length, sample_by_count,
    sample_by_tolerance, Bezier, C1Options, C1Spline, C2Spline, EndCondition, G2Spline, ParamCurve,
    Parameterization, RationalBezier, RationalC2Spline, Sample, Shape, TangentMethod,
    DEFAULT_ACCURACY,
};

/// The curve kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Kind {
    /// One Bézier curve with the nodes as control points (passes through the first and
    /// last node only).
    Bezier,
    /// One rational Bézier curve, weights from the weight column.
    RationalBezier,
    /// C1 cubic interpolating spline (tangent estimate + Kochanek–Bartels shape).
    C1,
    /// C2 cubic interpolating spline.
    C2,
    /// Rational C2 interpolating spline, node weights from the weight column.
    RationalC2,
    /// G2 ν-spline, tension per node.
    G2,
}

/// The end conditions of `--ends`, one per [`EndCondition`] variant.
///
/// This is the one choice the CLI selects by hand instead of deriving `clap::ValueEnum`
/// on the library enum: [`EndCondition::Clamped`] carries the two end tangents, which
/// come from `--start-tangent` and `--end-tangent`, and a value enum has fieldless
/// variants only. `build` turns the selector and the two vectors into the
/// [`EndCondition`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EndsArg {
    /// The end tangents of the parabolas through the first and the last three nodes.
    Bessel,
    /// Zero second derivative: the curve straightens out at its ends.
    Natural,
    /// Given end tangents (--start-tangent, --end-tangent).
    Clamped,
    /// Continuous third derivative at the second and next-to-last node: the first two
    /// and the last two spans are one cubic each.
    NotAKnot,
}

/// Arguments of `georibbon curve`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("sampling").required(true).args(["samples", "tolerance"])))]
pub struct CurveArgs {
    /// Input CSV with a header and columns x,y,z (optionally w, tension, bias,
    /// continuity); see formats/curve-csv.md.
    #[arg(long, short = 'i', value_name = "NODES.csv")]
    pub input: PathBuf,
    /// The curve kind.
    #[arg(long, value_enum)]
    pub kind: Kind,
    /// Shape and fitting options.
    #[command(flatten)]
    pub opts: Box<CurveOptions>,
    /// Close the curve (the last node joins the first; do not repeat the first node).
    #[arg(long)]
    pub closed: bool,
    /// Number of samples (at equal parameter steps, or equal arc length with
    /// --by-arc-length).
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Sample adaptively so the polyline stays within this chordal distance of the curve.
    #[arg(long, value_name = "T")]
    pub tolerance: Option<f64>,
    /// With --samples: space the samples at equal arc length instead of equal parameter.
    #[arg(long, requires = "samples")]
    pub by_arc_length: bool,
    /// Output file: .csv (header t,x,y,z) or .pl (GOCAD PLine).
    #[arg(long, short = 'o', value_name = "OUT.csv|OUT.pl")]
    pub output: PathBuf,
    /// Also write the nodes and the intermediate Bézier nodes as a GOCAD VSet.
    #[arg(long, value_name = "NODES.vs")]
    pub nodes_out: Option<PathBuf>,
    /// Also write a JSON report: the files written and every warning with its kind
    /// (formats/report.md).
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
}

/// Fitting and shape options of `georibbon curve`.
#[derive(Debug, clap::Args)]
pub struct CurveOptions {
    /// Parameterization of the nodes (interpolating kinds). [default: chord]
    #[arg(long, value_enum)]
    pub param: Option<Parameterization>,
    /// End conditions (c2, rational-c2, g2; open curves). [default: not-a-knot]
    #[arg(long, value_enum)]
    pub ends: Option<EndsArg>,
    /// Tangent at the first node for --ends clamped, as "x,y,z" (dP/dt).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub start_tangent: Option<String>,
    /// Tangent at the last node for --ends clamped, as "x,y,z" (dP/dt).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub end_tangent: Option<String>,
    /// Tangent estimate (c1). [default: bessel]
    #[arg(long, value_enum)]
    pub tangents: Option<TangentMethod>,
    /// Tension: Kochanek–Bartels tension (c1, <= 1) or ν-spline tension (g2, >= 0).
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub tension: Option<f64>,
    /// Kochanek–Bartels bias in [-1, 1] (c1).
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub bias: Option<f64>,
    /// Kochanek–Bartels continuity in [-1, 1] (c1).
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub continuity: Option<f64>,
    /// Tangent length scale >= 0 (c1).
    #[arg(long, value_name = "V")]
    pub tangent_scale: Option<f64>,
    /// Name of the weight column (rational kinds). [default: w, or unit weights if absent]
    #[arg(long, value_name = "NAME")]
    pub weight_column: Option<String>,
    /// Merge consecutive nodes closer than this distance instead of failing on them.
    #[arg(long, value_name = "DIST")]
    pub merge_duplicates: Option<f64>,
}

/// Nodes read from the CSV file.
struct Nodes {
    points: Vec<DVec3>,
    weights: Option<Vec<f64>>,
    tension: Option<Vec<f64>>,
    bias: Option<Vec<f64>>,
    continuity: Option<Vec<f64>>,
    lines: Vec<u64>,
}

/// The nodes of the CSV file at `path`, through the library's one CSV reader: columns
/// `x`, `y`, `z` required (case-insensitively), the weight column (`w` unless named)
/// and `tension`, `bias`, `continuity` optional; every cell a finite number, else an
/// error naming the file, line, column and value.
fn read_nodes(path: &Path, weight_column: Option<&str>) -> Result<Nodes, GisError> {
    let t = CsvTable::read_path(path, &CsvOptions::new())?;
    let need = |name: &'static str| t.require_column(Some(name), &[], name);
    let (ix, iy, iz) = (need("x")?, need("y")?, need("z")?);
    let iw = match weight_column {
        Some(name) => Some(t.require_column(Some(name), &[], "weight")?),
        None => t.column("w"),
    };
    let (it, ib, ic) = (
        t.column("tension"),
        t.column("bias"),
        t.column("continuity"),
    );
    let mut n = Nodes {
        points: Vec::new(),
        weights: iw.map(|_| Vec::new()),
        tension: it.map(|_| Vec::new()),
        bias: ib.map(|_| Vec::new()),
        continuity: ic.map(|_| Vec::new()),
        lines: Vec::new(),
    };
    for r in 0..t.rows.len() {
        n.points.push(DVec3::new(
            t.number(r, ix)?,
            t.number(r, iy)?,
            t.number(r, iz)?,
        ));
        for (idx, col) in [
            (iw, &mut n.weights),
            (it, &mut n.tension),
            (ib, &mut n.bias),
            (ic, &mut n.continuity),
        ] {
            if let (Some(i), Some(v)) = (idx, col.as_mut()) {
                v.push(t.number(r, i)?);
            }
        }
        n.lines.push(t.rows[r].line);
    }
    Ok(n)
}

fn parse_vec(s: &str, flag: &str) -> anyhow::Result<DVec3> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("{flag} needs three comma-separated numbers x,y,z, got '{s}'");
    }
    let mut v = [0.0; 3];
    for (k, p) in parts.iter().enumerate() {
        v[k] = p
            .parse()
            .with_context(|| format!("{flag}: '{p}' is not a number"))?;
    }
    Ok(DVec3::from_array(v))
}

/// Reject options that do not apply to the chosen kind, so nothing is silently ignored.
fn check_applicable(a: &CurveArgs) -> anyhow::Result<()> {
    let k = a.kind;
    let name = k
        .to_possible_value()
        .map(|v| v.get_name().to_string())
        .unwrap_or_default();
    let interp = !matches!(k, Kind::Bezier | Kind::RationalBezier);
    let checks: [(bool, bool, &str); 10] = [
        (a.opts.param.is_some(), interp, "--param"),
        (
            a.opts.ends.is_some(),
            matches!(k, Kind::C2 | Kind::RationalC2 | Kind::G2) && !a.closed,
            "--ends",
        ),
        (a.opts.tangents.is_some(), k == Kind::C1, "--tangents"),
        (
            a.opts.tension.is_some(),
            matches!(k, Kind::C1 | Kind::G2),
            "--tension",
        ),
        (a.opts.bias.is_some(), k == Kind::C1, "--bias"),
        (a.opts.continuity.is_some(), k == Kind::C1, "--continuity"),
        (
            a.opts.tangent_scale.is_some(),
            k == Kind::C1,
            "--tangent-scale",
        ),
        (
            a.opts.weight_column.is_some(),
            matches!(k, Kind::RationalBezier | Kind::RationalC2),
            "--weight-column",
        ),
        (
            a.opts.start_tangent.is_some(),
            a.opts.ends == Some(EndsArg::Clamped),
            "--start-tangent",
        ),
        (
            a.opts.end_tangent.is_some(),
            a.opts.ends == Some(EndsArg::Clamped),
            "--end-tangent",
        ),
    ];
    for (given, ok, flag) in checks {
        if given && !ok {
            let ctx = if a.closed { " closed" } else { "" };
            bail!("{flag} does not apply to a{ctx} {name} curve");
        }
    }
    Ok(())
}

fn build(a: &CurveArgs, n: &Nodes) -> anyhow::Result<Box<dyn ParamCurve>> {
    let pts = &n.points;
    let unit = vec![1.0; pts.len()];
    let weights = n.weights.as_ref().unwrap_or(&unit);
    let param = a.opts.param.unwrap_or(Parameterization::ChordLength);
    let ends = || -> anyhow::Result<EndCondition> {
        Ok(match a.opts.ends.unwrap_or(EndsArg::NotAKnot) {
            EndsArg::Bessel => EndCondition::Bessel,
            EndsArg::Natural => EndCondition::Natural,
            EndsArg::NotAKnot => EndCondition::NotAKnot,
            EndsArg::Clamped => {
                let (Some(s), Some(e)) = (&a.opts.start_tangent, &a.opts.end_tangent) else {
                    bail!("--ends clamped needs --start-tangent and --end-tangent");
                };
                EndCondition::Clamped {
                    start: parse_vec(s, "--start-tangent")?,
                    end: parse_vec(e, "--end-tangent")?,
                }
            }
        })
    };
    let t = || parameterize(pts, param, a.closed);
    let closed = a.closed;
    Ok(match a.kind {
        Kind::Bezier => Box::new(if closed {
            Bezier::new_closed(pts.clone())?
        } else {
            Bezier::new(pts.clone())?
        }),
        Kind::RationalBezier => Box::new(if closed {
            RationalBezier::new_closed(pts, weights)?
        } else {
            RationalBezier::new(pts, weights)?
        }),
        Kind::C2 => {
            let t = t()?;
            Box::new(if closed {
                C2Spline::interpolate_closed(&t, pts)?
            } else {
                C2Spline::interpolate(&t, pts, ends()?)?
            })
        }
        Kind::RationalC2 => {
            let t = t()?;
            Box::new(if closed {
                RationalC2Spline::interpolate_closed(&t, pts, weights)?
            } else {
                RationalC2Spline::interpolate(&t, pts, weights, ends()?)?
            })
        }
        Kind::G2 => {
            let t = t()?;
            let nu = match &n.tension {
                Some(v) => v.clone(),
                None => vec![a.opts.tension.unwrap_or(0.0); pts.len()],
            };
            Box::new(if closed {
                G2Spline::interpolate_closed(&t, pts, &nu)?
            } else {
                G2Spline::interpolate(&t, pts, &nu, ends()?)?
            })
        }
        Kind::C1 => {
            let t = t()?;
            let method = a.opts.tangents.unwrap_or(TangentMethod::Bessel);
            let g = Shape::default()
                .with_tension(a.opts.tension.unwrap_or(0.0))
                .with_bias(a.opts.bias.unwrap_or(0.0))
                .with_continuity(a.opts.continuity.unwrap_or(0.0))
                .with_scale(a.opts.tangent_scale.unwrap_or(1.0));
            let per: Vec<Option<Shape>> =
                if n.tension.is_some() || n.bias.is_some() || n.continuity.is_some() {
                    (0..pts.len())
                        .map(|i| {
                            let mut s = g;
                            if let Some(v) = &n.tension {
                                s = s.with_tension(v[i]);
                            }
                            if let Some(v) = &n.bias {
                                s = s.with_bias(v[i]);
                            }
                            if let Some(v) = &n.continuity {
                                s = s.with_continuity(v[i]);
                            }
                            Some(s)
                        })
                        .collect()
                } else {
                    Vec::new()
                };
            let o = C1Options::default()
                .with_tangents(method)
                .with_shape(g)
                .with_per_node(per);
            Box::new(if closed {
                C1Spline::interpolate_closed(&t, pts, &o)?
            } else {
                C1Spline::interpolate(&t, pts, &o)?
            })
        }
    })
}

/// Run `georibbon curve`.
pub fn run(args: &CurveArgs, quiet: bool, verbose: bool) -> anyhow::Result<()> {
    check_applicable(args)?;
    super::run::check_report_path(args.report.as_ref(), &[&args.input])?;
    let input = args.input.display().to_string();
    let mut nodes = read_nodes(&args.input, args.opts.weight_column.as_deref())?;
    let mut warnings = Vec::new();
    if let Some(tol) = args.opts.merge_duplicates {
        let (kept, idx) = merge_duplicate_nodes(&nodes.points, tol, args.closed)
            .with_context(|| format!("merging duplicate nodes of {input}"))?;
        let merged: Vec<String> = (0..nodes.points.len())
            .filter(|i| !idx.contains(i))
            .map(|i| nodes.lines[i].to_string())
            .collect();
        if !merged.is_empty() {
            warnings.push(Warning::new(
                WarningKind::MergedNodes,
                format!(
                    "{input}: {} node(s) within --merge-duplicates {tol} of a neighbouring \
                     node merged into it (lines {})",
                    merged.len(),
                    merged.join(", ")
                ),
            ));
        }
        let pick = |v: &mut Option<Vec<f64>>| {
            if let Some(x) = v {
                *x = idx.iter().map(|&i| x[i]).collect();
            }
        };
        pick(&mut nodes.weights);
        pick(&mut nodes.tension);
        pick(&mut nodes.bias);
        pick(&mut nodes.continuity);
        nodes.lines = idx.iter().map(|&i| nodes.lines[i]).collect();
        nodes.points = kept;
    }
    let curve = build(args, &nodes).map_err(|e| {
        // Name the CSV lines of offending nodes (the library counts nodes from 0).
        if let Some(&georibbon::curve::CurveError::DuplicateNode { index, x, y, z }) =
            e.downcast_ref::<georibbon::curve::CurveError>()
        {
            if let (Some(a), Some(b)) = (
                index.checked_sub(1).and_then(|i| nodes.lines.get(i)),
                nodes.lines.get(index),
            ) {
                return anyhow::anyhow!(
                    "{input}: the nodes on lines {a} and {b} coincide at ({x}, {y}, {z}); \
                     remove one, or merge such nodes with --merge-duplicates DIST"
                );
            }
        }
        if let Some(georibbon::curve::CurveError::NonFiniteNode { index, .. }) =
            e.downcast_ref::<georibbon::curve::CurveError>()
        {
            if let Some(line) = nodes.lines.get(*index) {
                return e.context(format!("{input}: node on line {line}"));
            }
        }
        e.context(format!("building the {:?} curve from {input}", args.kind))
    })?;
    let samples: Vec<Sample> = match (args.samples, args.tolerance) {
        (Some(n), _) if args.by_arc_length => {
            sample_by_arc_length(curve.as_ref(), n, DEFAULT_ACCURACY)?
        }
        (Some(n), _) => sample_by_count(curve.as_ref(), n)?,
        (None, Some(t)) => sample_by_tolerance(curve.as_ref(), t)?,
        (None, None) => bail!("give --samples N or --tolerance T"),
    };
    let out = &args.output;
    let format = export::check_output_name(out, &["PLine"], &[Format::Csv, Format::Gocad])?;
    if let Some(vs) = &args.nodes_out {
        export::check_output_name(vs, &["VSet"], &[Format::Gocad])?;
    }
    let name = out
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("curve")
        .to_string();
    match format {
        Format::Csv => write_csv(out, &samples),
        _ => write_gocad_pline(out, &name, &samples, curve.is_closed()),
    }
    .with_context(|| format!("writing {}", out.display()))?;
    if let Some(vs) = &args.nodes_out {
        let inter = curve.intermediate_nodes();
        let vname = vs
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("nodes")
            .to_string();
        write_gocad_vset(vs, &vname, &nodes.points, &inter)
            .with_context(|| format!("writing {}", vs.display()))?;
    }
    let mut outputs = vec![out.clone()];
    outputs.extend(args.nodes_out.clone());
    let mut report = super::run::report_of(outputs, warnings);
    super::run::write_report(&mut report, args.report.as_ref(), "curve")?;
    if !quiet {
        super::run::print_warnings(&report.warnings, verbose);
        let len = arc_length(curve.as_ref(), 1e-6)?;
        eprintln!(
            "{:?} curve through {} nodes, length {len:.6}: wrote {} samples to {}",
            args.kind,
            nodes.points.len(),
            samples.len(),
            out.display()
        );
        if let Some(p) = &args.report {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

fn write_csv(path: &Path, samples: &[Sample]) -> anyhow::Result<()> {
    georibbon::fsutil::write_atomic::<anyhow::Error, _>(path, |w| {
        writeln!(w, "t,x,y,z")?;
        for s in samples {
            writeln!(w, "{},{},{},{}", s.t, s.point.x, s.point.y, s.point.z)?;
        }
        Ok(())
    })
}

/// The sampled curve as a GOCAD PLine: one ILINE, closed curves closed by a last SEG
/// back to the first vertex.
fn write_gocad_pline(
    path: &Path,
    name: &str,
    samples: &[Sample],
    closed: bool,
) -> anyhow::Result<()> {
    let mut pts: Vec<DVec3> = samples.iter().map(|s| s.point).collect();
    if closed && pts.len() > 2 && pts[0] == pts[pts.len() - 1] {
        pts.pop();
    }
    let mut pl = gocad::PLine::from_polylines(name, &[pts]);
    if closed {
        if let Some(part) = pl.parts.first_mut() {
            let n = part.vertices.end;
            if n - part.vertices.start > 2 {
                part.segments.push([n - 1, part.vertices.start]);
            }
        }
    }
    let params: Vec<f64> = samples.iter().map(|s| s.t).take(pl.points.len()).collect();
    pl.add_property("t", 1, params)?;
    gocad::write_path(path, &[gocad::Object::PLine(pl)])?;
    Ok(())
}

/// The nodes (property `kind` = 0) then the intermediate Bézier nodes (`kind` = 1) as a
/// GOCAD VSet.
fn write_gocad_vset(
    path: &Path,
    name: &str,
    nodes: &[DVec3],
    inter: &[DVec3],
) -> anyhow::Result<()> {
    let points: Vec<DVec3> = nodes.iter().chain(inter).copied().collect();
    let kind: Vec<f64> = nodes
        .iter()
        .map(|_| 0.0)
        .chain(inter.iter().map(|_| 1.0))
        .collect();
    let mut vs = gocad::VSet::new(name, points);
    vs.add_property("kind", 1, kind)?;
    gocad::write_path(path, &[gocad::Object::VSet(vs)])?;
    Ok(())
}
