//! `georibbon patch`: surface patches from boundary curves (`patch coons`), and the
//! exact-surface outputs shared with `georibbon skeleton --skin nurbs` (control net as
//! a GOCAD VSet or PLine grid, IGES entity 128, OBJ free-form).

use std::path::PathBuf;

use anyhow::Result;
use georibbon::curve::Nurbs;
use georibbon::export::{check_output_name, Format};
use georibbon::gocad::{CoordinateSystem, Object, PLine, TSurf, VSet};
use georibbon::patch::{self, NurbsSurface};
use georibbon::pipeline::{self, NoProgress};

/// Arguments of `georibbon patch`.
#[derive(Debug, clap::Args)]
pub struct PatchArgs {
    /// The kind of patch.
    #[command(subcommand)]
    pub kind: PatchKind,
}

/// The kinds of patch.
#[derive(Debug, clap::Subcommand)]
pub enum PatchKind {
    /// A bilinearly blended Coons patch from four boundary curves given in order around
    /// the boundary (each may run either way).
    Coons(CoonsArgs),
}

/// Arguments of `georibbon patch coons`.
#[derive(Debug, clap::Args)]
pub struct CoonsArgs {
    /// The four boundary curves in order around the patch: GOCAD PLines (their vertices
    /// in order) or CSV files with x, y, z columns.
    #[arg(long, num_args = 1.., required = true, value_name = "CURVE.pl")]
    pub curves: Vec<PathBuf>,
    /// How far apart two curves' ends may be at a corner, metres.
    #[arg(long, value_name = "METRES", default_value_t = 1e-3)]
    pub corner_tolerance: f64,
    /// Chordal tolerance of the tessellation written to --output, metres.
    #[arg(long, value_name = "METRES", default_value_t = georibbon::skeleton::DEFAULT_SKIN_TOLERANCE)]
    pub tolerance: f64,
    /// Output GOCAD TSurf of the tessellated patch.
    #[arg(short, long, value_name = "SURFACE.ts")]
    pub output: PathBuf,
    /// The exact surface's outputs.
    #[command(flatten)]
    pub exact: ExactOutputs,
}

/// Outputs of an exact (NURBS) surface besides its tessellation.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ExactOutputs {
    /// Also write the control net's points as a GOCAD VSet (with a `weight` property).
    #[arg(long, value_name = "NET.vs")]
    pub net_out: Option<PathBuf>,
    /// Also write the control net as a GOCAD PLine grid (one ILINE per row and column).
    #[arg(long, value_name = "NET.pl")]
    pub net_lines_out: Option<PathBuf>,
    /// Also write the exact surface as IGES (entity 128, rational B-spline surface).
    #[arg(long, value_name = "SURFACE.igs")]
    pub iges_out: Option<PathBuf>,
    /// Also write the exact surface as Wavefront OBJ free-form (`cstype bspline`).
    #[arg(long, value_name = "SURFACE.obj")]
    pub obj_out: Option<PathBuf>,
}

impl ExactOutputs {
    /// Check every output's name before anything is computed.
    pub fn check_names(&self) -> Result<()> {
        if let Some(p) = &self.net_out {
            check_output_name(p, &["VSet"], &[Format::Gocad])?;
        }
        if let Some(p) = &self.net_lines_out {
            check_output_name(p, &["PLine"], &[Format::Gocad])?;
        }
        if let Some(p) = &self.iges_out {
            patch::check_iges_name(p)?;
        }
        if let Some(p) = &self.obj_out {
            check_output_name(p, &[], &[Format::Obj])?;
        }
        Ok(())
    }

    /// Plan the outputs of `surface` named `name`: GOCAD objects to `planned`, the
    /// IGES and OBJ texts to `files`.
    pub fn plan(
        &self,
        surface: &NurbsSurface,
        name: &str,
        crs: Option<&CoordinateSystem>,
        planned: &mut Vec<(PathBuf, Vec<Object>)>,
        files: &mut Vec<(PathBuf, Vec<u8>)>,
    ) -> Result<()> {
        if let Some(p) = &self.net_out {
            let mut vs = VSet::new(&format!("{name}_control_net"), surface.control_points());
            vs.crs = crs.cloned();
            vs.add_property("weight", 1, surface.weights())?;
            planned.push((p.clone(), vec![Object::VSet(vs)]));
        }
        if let Some(p) = &self.net_lines_out {
            let mut pl =
                PLine::from_polylines(&format!("{name}_control_net"), &surface.control_net_lines());
            pl.crs = crs.cloned();
            planned.push((p.clone(), vec![Object::PLine(pl)]));
        }
        if let Some(p) = &self.iges_out {
            let text = patch::write_iges(surface, name, &now_iges());
            files.push((p.clone(), text.into_bytes()));
        }
        if let Some(p) = &self.obj_out {
            files.push((
                p.clone(),
                patch::write_obj_freeform(surface, name).into_bytes(),
            ));
        }
        Ok(())
    }
}

/// The current UTC time as IGES writes it, `YYYYMMDD.HHNNSS`.
fn now_iges() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}{m:02}{d:02}.{:02}{:02}{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Run `georibbon patch`.
pub fn run(a: &PatchArgs, _quiet: bool) -> Result<()> {
    match &a.kind {
        PatchKind::Coons(c) => coons(c),
    }
}

fn coons(a: &CoonsArgs) -> Result<()> {
    if a.curves.len() != 4 {
        anyhow::bail!(
            "--curves: a Coons patch needs exactly 4 boundary curves in order around it, got {}",
            a.curves.len()
        );
    }
    for (what, v) in [
        ("--corner-tolerance", a.corner_tolerance),
        ("--tolerance", a.tolerance),
    ] {
        if !(v.is_finite() && v >= 0.0) || (what == "--tolerance" && v == 0.0) {
            anyhow::bail!(
                "{what} {v}: expected a finite number {}",
                if what == "--tolerance" { "> 0" } else { ">= 0" }
            );
        }
    }
    check_output_name(&a.output, &["TSurf"], &Format::ALL)?;
    a.exact.check_names()?;
    let mut curves = Vec::with_capacity(4);
    for p in &a.curves {
        let pts = pipeline::read_points(p)?;
        let c = Nurbs::from_polyline(&pts).map_err(|e| match e {
            // Vertices numbered 1-based, as every message does.
            georibbon::curve::CurveError::DuplicateNode { index, x, y, z } => anyhow::anyhow!(
                "{}: vertices {index} and {} coincide at ({x}, {y}, {z}); remove or merge \
                 duplicate consecutive vertices",
                p.display(),
                index + 1
            ),
            other => anyhow::Error::new(other).context(format!("{}: the curve", p.display())),
        })?;
        curves.push(c);
    }
    let surface = patch::coons(&curves, a.corner_tolerance).map_err(|e| match e {
        patch::PatchError::Corners(_) => anyhow::anyhow!(
            "{e} (curves: {})",
            a.curves
                .iter()
                .enumerate()
                .map(|(k, p)| format!("{} = {}", k + 1, p.display()))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        other => other.into(),
    })?;
    let t = patch::tessellate(&surface, a.tolerance, false)?;
    let name = a
        .output
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("patch")
        .to_string();
    let ts = TSurf::from_triangles(&name, t.points, t.triangles);
    let mut planned = vec![(a.output.clone(), vec![Object::TSurf(ts)])];
    let mut files = Vec::new();
    a.exact
        .plan(&surface, &name, None, &mut planned, &mut files)?;
    let inputs: Vec<&PathBuf> = a.curves.iter().collect();
    pipeline::write_outputs_and_files(planned, files, &inputs, &mut NoProgress)?;
    Ok(())
}
