//! From the model to GOCAD files, and the report of a run.

use std::path::{Path, PathBuf};

use glam::DVec3;

use super::{build, Config, Model, OrientationSource, PipelineError, Progress};
use crate::gocad::{self, Object, PLine, TSurf, VSet};

/// The GOCAD objects of a model.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct GocadObjects {
    /// The tied stations.
    pub stations: VSet,
    /// The draped traces.
    pub traces: PLine,
    /// One TSurf per ribbon.
    pub ribbons: Vec<TSurf>,
    /// One closed TSurf per solid ribbon (empty without a thickness).
    pub solids: Vec<TSurf>,
    /// The skeleton's objects, with `[skeleton]`.
    pub skeleton: Option<SkeletonObjects>,
}

/// The GOCAD objects of a skeleton.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct SkeletonObjects {
    /// The surface (skinned ribs, DSI-smoothed), with a `dsi_shift` property (metres
    /// each vertex moved in the smoothing) when DSI ran.
    pub surface: TSurf,
    /// The ribs, one ILINE each.
    pub ribs: PLine,
    /// The ribs' control nodes (first surface point, depth point, last surface point).
    pub rib_nodes: VSet,
    /// The depth line through the depth points of the planes.
    pub depth_line: PLine,
}

/// The GOCAD objects of a model.
pub fn to_gocad(model: &Model, name: &str) -> Result<GocadObjects, PipelineError> {
    let mut vs = VSet::new(
        &format!("{name}_stations"),
        model.tied.iter().map(|t| t.position).collect(),
    );
    let dips = model.tied.iter().map(|t| t.orientation.dip_deg()).collect();
    let azis = model
        .tied
        .iter()
        .map(|t| t.orientation.dip_direction_deg())
        .collect();
    let pol = model
        .tied
        .iter()
        .map(|t| {
            if t.orientation.is_overturned() {
                -1.0
            } else {
                1.0
            }
        })
        .collect();
    let offs = model.tied.iter().map(|t| t.offset).collect();
    vs.add_property("dip", 1, dips)?;
    vs.add_property("dip_azimuth", 1, azis)?;
    vs.add_property("polarity", 1, pol)?;
    vs.add_property("offset", 1, offs)?;
    vs.crs = model.crs.clone();
    let lines: Vec<Vec<DVec3>> = model.traces.iter().map(|t| t.points.clone()).collect();
    let mut pl = PLine::from_polylines(&format!("{name}_traces"), &lines);
    pl.crs = model.crs.clone();
    let mut surfs = Vec::new();
    let mut solids = Vec::new();
    for mr in &model.ribbons {
        let r = &mr.ribbon;
        let id = &model.traces[mr.trace].trace.id;
        let mut ts = TSurf::from_triangles(
            &format!("{id}_ribbon"),
            r.points.clone(),
            r.triangles.clone(),
        );
        let per_vertex = |f: &dyn Fn(usize) -> f64| -> Vec<f64> {
            (0..r.columns)
                .flat_map(|c| std::iter::repeat_n(f(c), r.rows))
                .collect()
        };
        let o = &r.orientations;
        ts.add_property("dip", 1, per_vertex(&|c| o[c].dip_deg()))?;
        ts.add_property("dip_azimuth", 1, per_vertex(&|c| o[c].dip_direction_deg()))?;
        ts.add_property(
            "polarity",
            1,
            per_vertex(&|c| if o[c].is_overturned() { -1.0 } else { 1.0 }),
        )?;
        ts.add_property("down_dip", 1, r.down_dip.clone())?;
        ts.add_property(
            "control_distance",
            1,
            per_vertex(&|c| mr.control_distance[c]),
        )?;
        ts.add_property("source", 1, per_vertex(&|_| mr.source.code()))?;
        ts.add_property("quality", 1, per_vertex(&|c| mr.quality[c]))?;
        ts.crs = model.crs.clone();
        surfs.push(ts);
        if let Some(solid) = &mr.solid {
            let mut ts = TSurf::from_triangles(
                &format!("{id}_solid"),
                solid.points.clone(),
                solid.triangles.clone(),
            );
            ts.crs = model.crs.clone();
            solids.push(ts);
        }
    }
    let skeleton = match &model.skeleton {
        Some(ms) => {
            let sk = &ms.skeleton;
            let label = ms.horizon.as_deref().unwrap_or(name);
            let mut surface = TSurf::from_triangles(
                &format!("{label}_surface"),
                ms.surface.points.clone(),
                ms.surface.triangles.clone(),
            );
            if ms.dsi.is_some() {
                let shift = ms
                    .surface
                    .points
                    .iter()
                    .zip(&sk.skin.points)
                    .map(|(a, b)| (*a - *b).length())
                    .collect();
                surface.add_property("dsi_shift", 1, shift)?;
            }
            surface.crs = model.crs.clone();
            let rib_lines: Vec<Vec<DVec3>> = sk.ribs.iter().map(|r| r.points.clone()).collect();
            let mut ribs = PLine::from_polylines(&format!("{label}_ribs"), &rib_lines);
            ribs.crs = model.crs.clone();
            let mut rib_nodes = VSet::new(
                &format!("{label}_rib_nodes"),
                sk.ribs
                    .iter()
                    .flat_map(|r| r.nodes.iter().copied())
                    .collect(),
            );
            rib_nodes.crs = model.crs.clone();
            let mut depth_line = PLine::from_polylines(
                &format!("{label}_depth_line"),
                std::slice::from_ref(&sk.depth_points),
            );
            depth_line.crs = model.crs.clone();
            Some(SkeletonObjects {
                surface,
                ribs,
                rib_nodes,
                depth_line,
            })
        }
        None => None,
    };
    Ok(GocadObjects {
        stations: vs,
        traces: pl,
        ribbons: surfs,
        solids,
        skeleton,
    })
}

/// What [`run`] wrote.
#[derive(Debug, Clone)]
pub struct Report {
    /// Traces read and draped.
    pub traces: usize,
    /// Stations tied.
    pub tied: usize,
    /// Stations not tied.
    pub untied: usize,
    /// Ribbons built.
    pub ribbons: usize,
    /// Triangles in all ribbons.
    pub triangles: usize,
    /// Ribbons per orientation source (station, attribute, geometry).
    pub sources: Vec<(OrientationSource, usize)>,
    /// Triangles of the skeleton surface (0 without one).
    pub surface_triangles: usize,
    /// Files written.
    pub outputs: Vec<PathBuf>,
    /// Notes for the user.
    pub warnings: Vec<String>,
}

/// Run a pipeline file. `out_dir` overrides `output.dir`.
pub fn run(
    path: &Path,
    out_dir: Option<&Path>,
    progress: &mut dyn Progress,
) -> Result<Report, PipelineError> {
    let mut cfg = Config::from_path(path)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    cfg.resolve_paths(if base.as_os_str().is_empty() {
        Path::new(".")
    } else {
        &base
    });
    if let Some(d) = out_dir {
        cfg.output.dir = d.to_path_buf();
    }
    run_config(&cfg, progress)
}

/// Run a configuration whose paths are resolved, and write its outputs.
pub fn run_config(cfg: &Config, progress: &mut dyn Progress) -> Result<Report, PipelineError> {
    let model = build(cfg, progress)?;
    let objs = to_gocad(&model, &cfg.name)?;
    let out = &cfg.output;
    let inputs = cfg.inputs.paths();
    let mut planned: Vec<(PathBuf, Vec<Object>)> = Vec::new();
    if !out.stations.is_empty() && cfg.inputs.stations.is_some() {
        planned.push((
            out.dir.join(&out.stations),
            vec![Object::VSet(objs.stations)],
        ));
    }
    if !out.traces.is_empty() {
        planned.push((out.dir.join(&out.traces), vec![Object::PLine(objs.traces)]));
    }
    if !out.ribbons.is_empty() {
        planned.push((
            out.dir.join(&out.ribbons),
            objs.ribbons.into_iter().map(Object::TSurf).collect(),
        ));
    }
    if !out.solids.is_empty() && cfg.ribbon.thickness.is_some() {
        planned.push((
            out.dir.join(&out.solids),
            objs.solids.into_iter().map(Object::TSurf).collect(),
        ));
    }
    if let Some(sk) = objs.skeleton {
        for (file, obj) in [
            (&out.surface, Object::TSurf(sk.surface)),
            (&out.ribs, Object::PLine(sk.ribs)),
            (&out.rib_nodes, Object::VSet(sk.rib_nodes)),
            (&out.depth_line, Object::PLine(sk.depth_line)),
        ] {
            if !file.is_empty() {
                planned.push((out.dir.join(file), vec![obj]));
            }
        }
    }
    if out.formats.is_empty() {
        return Err(PipelineError::Options {
            message: "output.formats is empty: name at least one format (e.g. [\"gocad\"])".into(),
        });
    }
    let planned = in_formats(planned, &out.formats);
    let outputs = write_outputs(planned, &inputs, progress)?;
    Ok(Report::new(&model, outputs))
}

impl Report {
    /// The report of a model whose outputs were written to `outputs`.
    pub fn new(model: &Model, outputs: Vec<PathBuf>) -> Self {
        Report {
            traces: model.traces.len(),
            tied: model.tied.len(),
            untied: model.untied.len(),
            ribbons: model.ribbons.len(),
            triangles: model.ribbons.iter().map(|r| r.ribbon.triangles.len()).sum(),
            sources: [
                OrientationSource::Station,
                OrientationSource::Attribute,
                OrientationSource::Geometry,
            ]
            .into_iter()
            .map(|s| (s, model.ribbons.iter().filter(|r| r.source == s).count()))
            .collect(),
            surface_triangles: model
                .skeleton
                .as_ref()
                .map_or(0, |s| s.surface.triangles.len()),
            outputs,
            warnings: model.warnings.clone(),
        }
    }
}

/// Each planned GOCAD output in every format: GOCAD under its own name, the others
/// under the same name with their extension (`ribbons.ts` -> `ribbons.vtp`).
pub fn in_formats(
    planned: Vec<(PathBuf, Vec<Object>)>,
    formats: &[crate::export::Format],
) -> Vec<(PathBuf, Vec<Object>)> {
    let mut out = Vec::new();
    for (p, objs) in planned {
        for &f in formats {
            let path = if f == crate::export::Format::Gocad {
                p.clone()
            } else {
                p.with_extension(f.extension(&objs))
            };
            if !out.iter().any(|(q, _): &(PathBuf, _)| *q == path) {
                out.push((path, objs.clone()));
            }
        }
    }
    out
}

/// Write the planned files (path, objects) — GOCAD, or the export format their
/// extension names — after checking that none of them is one
/// of the `inputs`, creating missing folders. All of them are staged in temporary files
/// first and renamed into place together, so a failure leaves no output changed.
/// Returns the paths written.
pub fn write_outputs(
    planned: Vec<(PathBuf, Vec<Object>)>,
    inputs: &[&PathBuf],
    progress: &mut dyn Progress,
) -> Result<Vec<PathBuf>, PipelineError> {
    for (p, _) in &planned {
        check_not_input(p, inputs)?;
        if p.is_dir() {
            return Err(PipelineError::Io {
                path: p.clone(),
                source: std::io::Error::other("is a folder, not a file"),
            });
        }
    }
    progress.stage("writing GOCAD", planned.len() as u64);
    let mut staged = crate::fsutil::StagedFiles::new();
    for (p, objs) in &planned {
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|source| PipelineError::Io {
                path: dir.to_path_buf(),
                source,
            })?;
        }
        match crate::export::Format::from_path(p) {
            Some(f) if f != crate::export::Format::Gocad => staged
                .stage::<crate::export::ExportError, _>(p, |w| crate::export::write(w, objs, f))
                .map_err(|source| PipelineError::Export {
                    path: p.clone(),
                    source,
                })?,
            _ => staged
                .stage::<gocad::GocadError, _>(p, |w| gocad::write(w, objs))
                .map_err(|source| PipelineError::Write {
                    path: p.clone(),
                    source,
                })?,
        }
        progress.advance(1);
    }
    staged.commit().map_err(|source| PipelineError::Io {
        path: planned.first().map(|p| p.0.clone()).unwrap_or_default(),
        source,
    })
}

/// Refuse to write over an input file (same path after resolving links).
pub fn check_not_input(out: &Path, inputs: &[&PathBuf]) -> Result<(), PipelineError> {
    let canon = |p: &Path| std::fs::canonicalize(p).ok();
    if let Some(o) = canon(out) {
        for i in inputs {
            if canon(i).as_deref() == Some(o.as_path()) {
                return Err(PipelineError::OutputIsInput {
                    path: out.to_path_buf(),
                });
            }
        }
    }
    Ok(())
}
