//! `georibbon dsi`: smooth every TSurf of a GOCAD file by Discrete Smooth Interpolation
//! ([`georibbon::surface::dsi`]), optionally pulled toward constraint points from a
//! GOCAD VSet/PLine or a CSV file with x,y,z columns. Vertices, triangles, properties,
//! header and CRS are kept; only the positions change.
//!
//! With `--property NAME --values POINTS`, the geometry is kept and a scalar property is
//! interpolated over every TSurf from the control values instead
//! ([`georibbon::surface::dsi_scalar`]).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use georibbon::export::{self, Format};
use georibbon::gocad::Object;
use georibbon::surface::{
    dsi, dsi_scalar, Constraint, DsiOptions, Fixed, ScalarControl, ScalarDsiOptions, Solver,
    SurfaceError, TriMesh, DEFAULT_DATA_WEIGHT,
};
use glam::DVec3;

/// Arguments of `georibbon dsi`.
#[derive(Debug, clap::Args)]
pub struct DsiArgs {
    /// Input GOCAD file holding one or more TSurfs (other objects are copied unchanged).
    #[arg(value_name = "IN.ts")]
    pub input: PathBuf,
    /// Output GOCAD file.
    #[arg(long, short = 'o', value_name = "OUT.ts")]
    pub output: PathBuf,
    /// Weight of each vertex's pull toward its input position (>= 0; smaller smooths
    /// harder).
    #[arg(long, value_name = "W", default_value_t = DEFAULT_DATA_WEIGHT, allow_hyphen_values = true)]
    pub data_weight: f64,
    /// Which vertices keep their positions.
    #[arg(long, value_enum, default_value = "border")]
    pub fixed: Fixed,
    /// Constraint points: the vertices of a GOCAD VSet/PLine (.vs .pl) or a CSV file
    /// with x,y,z columns; each pulls the nearest point of every surface toward it.
    #[arg(long, value_name = "POINTS.(vs|pl|csv)")]
    pub constraints: Option<PathBuf>,
    /// Weight of each constraint point (>= 0).
    #[arg(
        long,
        value_name = "W",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    pub constraint_weight: f64,
    /// The linear solver.
    #[arg(long, value_enum, default_value = "auto")]
    pub solver: Solver,
    /// Also write a JSON report: the file written and every warning with its kind
    /// (formats/report.md).
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
    /// Interpolate this scalar property over every TSurf from --values (the geometry is
    /// kept): the same roughness, applied to the property; written as a property of
    /// that name (replacing one of that name).
    #[arg(
        long,
        value_name = "NAME",
        requires = "values",
        conflicts_with = "constraints"
    )]
    pub property: Option<String>,
    /// The control values of --property: a CSV file with x, y, z and a value column, or
    /// a GOCAD VSet/PLine with a property (named --value-field, default --property).
    #[arg(long, value_name = "POINTS.(vs|csv)", requires = "property")]
    pub values: Option<PathBuf>,
    /// The column or VSet property of --values holding the values (default: --property).
    #[arg(long, value_name = "FIELD", requires = "property")]
    pub value_field: Option<String>,
    /// Weight of each control value (>= 0; larger passes closer to the controls).
    #[arg(
        long,
        value_name = "W",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    pub value_weight: f64,
    /// Hard control values: the vertex nearest to each control takes its value exactly.
    #[arg(long, requires = "property")]
    pub hard: bool,
}

/// Run `georibbon dsi`: read, smooth every TSurf, then write (atomically) only if all
/// succeeded.
pub fn run(args: &DsiArgs, quiet: bool, verbose: bool) -> anyhow::Result<()> {
    let input = args.input.display();
    for (what, w) in [
        ("--data-weight", args.data_weight),
        ("--constraint-weight", args.constraint_weight),
    ] {
        if !(w.is_finite() && w >= 0.0) {
            bail!("{what} {w}: expected a finite number >= 0");
        }
    }
    if same_file(&args.input, &args.output) {
        bail!(
            "{}: refusing to write over the input {input}",
            args.output.display()
        );
    }
    let mut inputs = vec![&args.input];
    inputs.extend(args.constraints.as_ref());
    inputs.extend(args.values.as_ref());
    super::run::check_report_path(args.report.as_ref(), &inputs)?;
    let mut warnings = Vec::new();
    let mut objects = super::convert::read_gocad_noting(&args.input, &mut warnings)?;
    if !quiet {
        super::run::print_warnings(&warnings, verbose);
    }
    if !objects.iter().any(|o| matches!(o, Object::TSurf(_))) {
        let found: Vec<String> = objects
            .iter()
            .map(|o| format!("{} '{}'", o.kind(), o.name()))
            .collect();
        bail!(
            "{input}: no TSurf to smooth (found: {})",
            if found.is_empty() {
                "nothing".to_string()
            } else {
                found.join(", ")
            }
        );
    }
    // The output's name is checked before the smoothing (DSI does not change the kinds).
    let format = export::check_output(&args.output, &objects, &Format::ALL)?;
    if let (Some(name), Some(values)) = (&args.property, &args.values) {
        let lines = interpolate_property(args, name, values, &mut objects)?;
        return write(args, format, &objects, &lines, warnings, quiet);
    }
    let constraints = match &args.constraints {
        Some(p) => read_constraints(p)?
            .into_iter()
            .map(|q| Constraint::new(q, args.constraint_weight))
            .collect(),
        None => Vec::new(),
    };
    let opts = DsiOptions::default()
        .with_data_weight(args.data_weight)
        .with_fixed(args.fixed)
        .with_constraints(constraints)
        .with_solver(args.solver);
    let mut lines = Vec::new();
    for o in &mut objects {
        let Object::TSurf(ts) = o else { continue };
        let name = ts.header.name.clone();
        let triangles: Vec<[usize; 3]> = ts
            .parts
            .iter()
            .flat_map(|p| p.triangles.iter().copied())
            .collect();
        let smooth = || -> Result<_, SurfaceError> {
            let mesh = TriMesh::new(ts.points.clone(), triangles)?;
            dsi(&mesh, &opts)
        };
        let (out, rep) = smooth().with_context(|| format!("{input}: TSurf '{name}'"))?;
        ts.points = out.points;
        lines.push(format!(
            "TSurf '{name}': {} vertices ({} fixed), {}, {} iterations, relative residual {:.1e}",
            rep.vertices,
            rep.fixed,
            match rep.solver {
                Solver::Cholesky => "cholesky",
                Solver::ConjugateGradient => "conjugate gradients",
                _ => "auto",
            },
            rep.iterations,
            rep.residual
        ));
    }
    write(args, format, &objects, &lines, warnings, quiet)
}

/// Write the objects (atomically), the report when asked, and print what was done.
fn write(
    args: &DsiArgs,
    format: Format,
    objects: &[Object],
    lines: &[String],
    warnings: Vec<georibbon::pipeline::Warning>,
    quiet: bool,
) -> anyhow::Result<()> {
    super::progress::write_objects(&args.output, objects, format, quiet)?;
    let mut report = super::run::report_of(vec![args.output.clone()], warnings);
    super::run::write_report(&mut report, args.report.as_ref(), "dsi")?;
    if !quiet {
        for l in lines {
            eprintln!("{l}");
        }
        eprintln!(
            "wrote {} object(s) to {}",
            objects.len(),
            args.output.display()
        );
        if let Some(p) = &args.report {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// `--property NAME --values POINTS`: DSI of the property over every TSurf.
fn interpolate_property(
    args: &DsiArgs,
    name: &str,
    values: &Path,
    objects: &mut [Object],
) -> anyhow::Result<Vec<String>> {
    let input = args.input.display();
    if !(args.value_weight.is_finite() && args.value_weight >= 0.0) {
        bail!(
            "--value-weight {}: expected a finite number >= 0",
            args.value_weight
        );
    }
    let field = args.value_field.as_deref().unwrap_or(name);
    let read = georibbon::pipeline::read_values(values, field)?;
    let controls: Vec<ScalarControl> = read
        .points
        .iter()
        .map(|&(p, v)| {
            if args.hard {
                ScalarControl::hard(p, v)
            } else {
                ScalarControl::soft(p, v)
            }
        })
        .collect();
    let opts = ScalarDsiOptions::default()
        .with_control_weight(args.value_weight)
        .with_solver(args.solver);
    let mut lines = Vec::new();
    if read.skipped > 0 {
        lines.push(format!(
            "{}: {} point(s) without a value of {field:?} left out",
            values.display(),
            read.skipped
        ));
    }
    for o in objects.iter_mut() {
        let Object::TSurf(ts) = o else { continue };
        let tname = ts.header.name.clone();
        let triangles: Vec<[usize; 3]> = ts
            .parts
            .iter()
            .flat_map(|p| p.triangles.iter().copied())
            .collect();
        let run = || -> Result<_, SurfaceError> {
            let mesh = TriMesh::new(ts.points.clone(), triangles)?;
            dsi_scalar(&mesh, &controls, &opts)
        };
        let (v, rep) = run().with_context(|| format!("{input}: TSurf '{tname}'"))?;
        ts.properties.retain(|p| p.name != name);
        ts.add_property(name, 1, v)
            .with_context(|| format!("{input}: TSurf '{tname}'"))?;
        lines.push(format!(
            "TSurf '{tname}': {name} from {} soft and {} hard control(s) (farthest {:.3} m \
             from the surface), RMS misfit {:.3e}, largest {:.3e}",
            rep.soft, rep.hard, rep.max_distance, rep.rms_misfit, rep.max_misfit
        ));
    }
    Ok(lines)
}

/// The constraint points: a CSV's x,y,z rows, or the vertices of the VSets and PLines
/// of a GOCAD file (the pipeline's points reader).
fn read_constraints(path: &Path) -> anyhow::Result<Vec<DVec3>> {
    Ok(georibbon::pipeline::read_points(path)?)
}

/// Whether `a` and `b` name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}
