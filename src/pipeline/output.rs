//! From the model to GOCAD files, and the report of a run.

use std::path::{Path, PathBuf};

use glam::DVec3;

use super::{build, Config, DrapedTrace, Model, OrientationSource, PipelineError, Progress};
use crate::gis::{self, AttrValue, Station, Trace};
use crate::gocad::{self, Object, PLine, TSurf, VSet, DEFAULT_NO_DATA};

/// The prefix of the GOCAD properties that carry input fields (`attr_dip`, ...).
pub const ATTR_PREFIX: &str = "attr_";

/// A numeric value of an input field for a GOCAD property: numbers, text that reads as a
/// finite number (CSV cells), booleans as 1/0; `Some(None)` for an empty cell, `None`
/// for a value that is not numeric.
pub(crate) fn numeric_value(v: &AttrValue) -> Option<Option<f64>> {
    match v {
        AttrValue::Null => Some(None),
        AttrValue::Number(x) => x.is_finite().then_some(Some(*x)),
        AttrValue::Bool(b) => Some(Some(if *b { 1.0 } else { 0.0 })),
        AttrValue::Text(t) if t.trim().is_empty() => Some(None),
        AttrValue::Text(t) => t
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .map(Some),
        AttrValue::Date(_) => None,
    }
}

/// The numeric input fields of some records, as GOCAD properties: (name, one value per
/// record). A field is numeric when every record's value is a number, a number as text
/// or a boolean, or empty, and at least one is not empty; empty or missing cells are
/// [`DEFAULT_NO_DATA`]. Names are `attr_` + the field name (whitespace and quotes made
/// `_`), in order of first appearance; a name already taken gets `_2`, `_3`, ...
pub fn numeric_attribute_properties(
    records: &[&[(String, AttrValue)]],
    taken: &[&str],
) -> Vec<(String, Vec<f64>)> {
    let mut fields: Vec<&str> = Vec::new();
    for r in records {
        for (n, _) in r.iter() {
            if !fields.contains(&n.as_str()) {
                fields.push(n);
            }
        }
    }
    let mut used: Vec<String> = taken.iter().map(|s| s.to_string()).collect();
    let mut out = Vec::new();
    'field: for f in fields {
        let mut values = Vec::with_capacity(records.len());
        let mut any = false;
        for r in records {
            let v = r
                .iter()
                .find(|(n, _)| n == f)
                .map_or(Some(None), |(_, v)| numeric_value(v));
            match v {
                None => continue 'field,
                Some(x) => {
                    any |= x.is_some();
                    values.push(x.unwrap_or(DEFAULT_NO_DATA));
                }
            }
        }
        if !any {
            continue;
        }
        let base: String = format!("{ATTR_PREFIX}{f}")
            .chars()
            .map(|c| {
                if c.is_whitespace() || c == '"' {
                    '_'
                } else {
                    c
                }
            })
            .collect();
        let mut name = base.clone();
        let mut k = 2;
        while used.contains(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        used.push(name.clone());
        out.push((name, values));
    }
    out
}

/// The properties every ribbon TSurf has, in order (carried fields come after them).
pub const RIBBON_PROPERTIES: [&str; 7] = [
    "dip",
    "dip_azimuth",
    "polarity",
    "down_dip",
    "control_distance",
    "source",
    "quality",
];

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

/// The GOCAD object names of the ribbons (before `_ribbon` / `_solid`): each trace's id,
/// made unique where several ribbons share one (traces with the same id-field value) by
/// the trace's 1-based feature number, `ID (feature N)`, then if need be `#2`, `#3`...
/// in model order. Also gives the note saying so (`None` when every id is unique).
pub(crate) fn ribbon_names(ids: &[(&str, usize)]) -> (Vec<String>, Option<String>) {
    use std::collections::{BTreeMap, HashSet};
    let mut count: BTreeMap<&str, usize> = BTreeMap::new();
    for (id, _) in ids {
        *count.entry(id).or_default() += 1;
    }
    let mut taken: HashSet<String> = ids
        .iter()
        .filter(|(id, _)| count[id] == 1)
        .map(|(id, _)| id.to_string())
        .collect();
    let mut names = Vec::with_capacity(ids.len());
    for (id, feature) in ids {
        if count[id] == 1 {
            names.push(id.to_string());
            continue;
        }
        let base = format!("{id} (feature {})", feature + 1);
        let mut name = base.clone();
        let mut k = 2;
        while !taken.insert(name.clone()) {
            name = format!("{base}#{k}");
            k += 1;
        }
        names.push(name);
    }
    let shared: Vec<String> = count
        .iter()
        .filter(|(_, &n)| n > 1)
        .map(|(id, n)| format!("{id:?} x{n}"))
        .collect();
    let note = (!shared.is_empty()).then(|| {
        let example = ids
            .iter()
            .zip(&names)
            .find(|((id, _), _)| count[id] > 1)
            .map(|(_, n)| n.clone())
            .unwrap_or_default();
        format!(
            "{} trace id(s) are shared by several ribbons ({}): their GOCAD objects are \
             named with the feature number to keep names unique, e.g. \"{example}_ribbon\"",
            shared.len(),
            shared.join(", ")
        )
    });
    (names, note)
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
    let per_station =
        |f: &dyn Fn(&super::TiedStation) -> f64| -> Vec<f64> { model.tied.iter().map(f).collect() };
    vs.add_property("given_dip", 1, per_station(&|t| t.station.dip_deg))?;
    vs.add_property(
        "given_dip_azimuth",
        1,
        per_station(&|t| t.station.dip_direction_deg),
    )?;
    vs.add_property("station_index", 1, per_station(&|t| t.index as f64))?;
    vs.add_property("trace_index", 1, per_station(&|t| t.trace as f64))?;
    vs.add_property("arc_length", 1, per_station(&|t| t.s))?;
    let records: Vec<&[(String, AttrValue)]> = model
        .tied
        .iter()
        .map(|t| t.station.attrs.as_slice())
        .collect();
    let taken: Vec<String> = vs.properties.iter().map(|p| p.name.clone()).collect();
    let taken: Vec<&str> = taken.iter().map(String::as_str).collect();
    for (n, v) in numeric_attribute_properties(&records, &taken) {
        vs.add_property(&n, 1, v)?;
    }
    vs.crs = model.crs.clone();
    let lines: Vec<Vec<DVec3>> = model.traces.iter().map(|t| t.points.clone()).collect();
    let mut pl = PLine::from_polylines(&format!("{name}_traces"), &lines);
    let per_vertex = |f: &dyn Fn(usize) -> f64| -> Vec<f64> {
        lines
            .iter()
            .enumerate()
            .flat_map(|(i, l)| std::iter::repeat_n(f(i), l.len()))
            .collect()
    };
    pl.add_property("trace_index", 1, per_vertex(&|i| i as f64))?;
    let records: Vec<&[(String, AttrValue)]> = model
        .traces
        .iter()
        .map(|t| t.trace.attrs.as_slice())
        .collect();
    for (n, v) in numeric_attribute_properties(&records, &["trace_index"]) {
        pl.add_property(&n, 1, per_vertex(&|i| v[i]))?;
    }
    pl.crs = model.crs.clone();
    let mut surfs = Vec::new();
    let mut solids = Vec::new();
    let ids: Vec<(&str, usize)> = model
        .ribbons
        .iter()
        .map(|mr| {
            let t = &model.traces[mr.trace].trace;
            (t.id.as_str(), t.feature)
        })
        .collect();
    let (names, _) = ribbon_names(&ids);
    for (mr, id) in model.ribbons.iter().zip(&names) {
        let r = &mr.ribbon;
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
        for p in &mr.carried.properties {
            let e = p.esize;
            let values: Vec<f64> = (0..r.columns)
                .flat_map(|c| {
                    let v = &p.per_column[c * e..(c + 1) * e];
                    std::iter::repeat_n(v, r.rows).flatten().copied()
                })
                .collect();
            ts.add_property(&p.name, e, values)?;
        }
        for (n, v) in &mr.carried.constants {
            ts.add_property(n, 1, vec![*v; r.points.len()])?;
        }
        for (k, v) in &mr.carried.header {
            ts.header.set(k, v);
        }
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
            if let Some((n, v)) = &ms.property {
                surface.add_property(n, 1, v.clone())?;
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

/// The key columns of the tied-stations table, before the input record.
pub const STATIONS_TABLE_KEYS: [&str; 4] =
    ["station_index", "station_id", "trace_index", "trace_id"];

/// The tied stations as CSV text, one row per vertex of the stations VSet in its order:
/// [`STATIONS_TABLE_KEYS`] (the station's 0-based record number and id, the index of the
/// trace it is tied to — its `ILINE` in the traces PLine — and that trace's id), then
/// the station's input record verbatim (every field, text included, under its own
/// name; a field named like a key column is written `input_{name}`). GOCAD vertices
/// carry numbers only, so this table is where the text ids live; join on
/// `station_index`.
pub fn stations_table(model: &Model) -> Result<Vec<u8>, PipelineError> {
    let mut fields: Vec<&str> = Vec::new();
    for t in &model.tied {
        for (n, _) in &t.station.attrs {
            if !fields.contains(&n.as_str()) {
                fields.push(n);
            }
        }
    }
    let mut header: Vec<String> = STATIONS_TABLE_KEYS.iter().map(|s| s.to_string()).collect();
    header.extend(fields.iter().map(|f| {
        if STATIONS_TABLE_KEYS
            .iter()
            .any(|k| k.eq_ignore_ascii_case(f))
        {
            format!("input_{f}")
        } else {
            f.to_string()
        }
    }));
    let mut w = ::csv::Writer::from_writer(Vec::new());
    let err = |e: ::csv::Error| PipelineError::Io {
        path: PathBuf::from("stations table"),
        source: std::io::Error::other(e.to_string()),
    };
    w.write_record(&header).map_err(err)?;
    for t in &model.tied {
        let mut row = vec![
            t.index.to_string(),
            t.station.id.clone(),
            t.trace.to_string(),
            model
                .traces
                .get(t.trace)
                .map_or(String::new(), |d| d.trace.id.clone()),
        ];
        for f in &fields {
            row.push(
                t.station
                    .attrs
                    .iter()
                    .find(|(n, _)| n == f)
                    .map_or(String::new(), |(_, v)| v.to_string()),
            );
        }
        w.write_record(&row).map_err(err)?;
    }
    w.into_inner().map_err(|e| err(e.into_error().into()))
}

/// The draped traces as traces with z, for a PolylineZ Shapefile ([`gis::write_traces`]):
/// the densified draped vertices, the input attributes, and `trace_idx` (the trace's
/// index: its `ILINE` in the traces PLine, the stations' `trace_index`).
pub fn draped_traces_for_shapefile(traces: &[DrapedTrace]) -> Vec<Trace> {
    traces
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let mut t = d.trace.clone();
            t.line = geo::LineString::from(d.points.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>());
            t.z = Some(d.points.iter().map(|p| p.z).collect());
            t.attrs
                .retain(|(n, _)| !n.eq_ignore_ascii_case("trace_idx"));
            t.attrs
                .push(("trace_idx".into(), AttrValue::Number(i as f64)));
            t
        })
        .collect()
}

/// The tie fields [`tied_stations_for_shapefile`] appends (DBF names, at most 10 bytes).
pub const STATION_TIE_FIELDS: [&str; 5] = ["st_index", "trace_idx", "trace_id", "offset", "s"];

/// Text that is a number written in its shortest form (`60`, `131.3`, not `060` or
/// `1e3`) as that number, so a CSV column of numbers becomes a numeric DBF field.
fn typed(v: &AttrValue) -> AttrValue {
    match v {
        AttrValue::Text(t) => match t.trim().parse::<f64>() {
            Ok(x) if x.is_finite() && format!("{x}") == t.trim() => AttrValue::Number(x),
            _ => v.clone(),
        },
        _ => v.clone(),
    }
}

/// The tied stations for a PointZ Shapefile ([`gis::write_stations_shp`]): at their
/// draped position, dip and dip direction as given, the input attributes (numbers written
/// as text in a CSV typed as numbers), then [`STATION_TIE_FIELDS`]: the record number,
/// the tied trace's index and id, the map distance to it and the arc length along it of
/// the foot point (input fields with those names are replaced).
pub fn tied_stations_for_shapefile(model: &Model) -> Vec<Station> {
    model
        .tied
        .iter()
        .map(|t| {
            let mut s = t.station.clone();
            s.x = t.position.x;
            s.y = t.position.y;
            s.z = Some(t.position.z);
            s.attrs = s
                .attrs
                .iter()
                .filter(|(n, _)| !STATION_TIE_FIELDS.iter().any(|f| f.eq_ignore_ascii_case(n)))
                .map(|(n, v)| (n.clone(), typed(v)))
                .collect();
            let trace_id = model
                .traces
                .get(t.trace)
                .map_or(String::new(), |d| d.trace.id.clone());
            s.attrs.extend([
                ("st_index".to_string(), AttrValue::Number(t.index as f64)),
                ("trace_idx".to_string(), AttrValue::Number(t.trace as f64)),
                ("trace_id".to_string(), AttrValue::Text(trace_id)),
                ("offset".to_string(), AttrValue::Number(t.offset)),
                ("s".to_string(), AttrValue::Number(t.s)),
            ]);
            s
        })
        .collect()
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
    /// Notes for the user, each with its kind.
    pub warnings: Vec<super::Warning>,
    /// The ids of the stations not tied.
    pub untied_ids: Vec<String>,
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
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    let prj = model.crs_wkt.as_deref();
    if cfg.inputs.stations.is_some() {
        if !out.stations_csv.is_empty() {
            files.push((out.dir.join(&out.stations_csv), stations_table(&model)?));
        }
        if !out.stations_shp.is_empty() {
            files.extend(gis::stations_shp_files(
                &out.dir.join(&out.stations_shp),
                &tied_stations_for_shapefile(&model),
                prj,
            )?);
        }
    }
    if !out.traces_shp.is_empty() {
        files.extend(gis::traces_shp_files(
            &out.dir.join(&out.traces_shp),
            &draped_traces_for_shapefile(&model.traces),
            prj,
        )?);
    }
    if !out.report.is_empty() {
        // The report lists every file written, itself last, and is staged with them.
        let path = out.dir.join(&out.report);
        let mut paths: Vec<PathBuf> = planned.iter().map(|(p, _)| p.clone()).collect();
        paths.extend(files.iter().map(|(p, _)| p.clone()));
        paths.push(path.clone());
        let bytes = Report::new(&model, paths).to_json_bytes("run");
        files.push((path, bytes));
    }
    let outputs = write_outputs_and_files(planned, files, &inputs, progress)?;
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
            untied_ids: model.untied.clone(),
        }
    }

    /// The report as JSON (see formats/report.md): the `command` that ran, `counts`,
    /// `outputs` (the files written), `warnings` (each with its `kind` and `message`)
    /// and `untied_stations` (their ids).
    pub fn to_json(&self, command: &str) -> serde_json::Value {
        let sources: serde_json::Map<String, serde_json::Value> = self
            .sources
            .iter()
            .map(|(s, n)| (s.name().to_string(), serde_json::Value::from(*n)))
            .collect();
        serde_json::json!({
            "georibbon": env!("CARGO_PKG_VERSION"),
            "command": command,
            "counts": {
                "traces": self.traces,
                "tied": self.tied,
                "untied": self.untied,
                "ribbons": self.ribbons,
                "triangles": self.triangles,
                "sources": sources,
                "surface_triangles": self.surface_triangles,
            },
            "outputs": self.outputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "warnings": self.warnings,
            "untied_stations": self.untied_ids,
        })
    }

    /// [`Report::to_json`] as pretty-printed text with a final newline.
    pub fn to_json_bytes(&self, command: &str) -> Vec<u8> {
        let mut b = serde_json::to_vec_pretty(&self.to_json(command)).unwrap_or_default();
        b.push(b'\n');
        b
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
    write_outputs_and_files(planned, Vec::new(), inputs, progress)
}

/// [`write_outputs`], with other files (path, bytes: a CSV table, a Shapefile's files)
/// staged and renamed into place with the GOCAD files.
pub fn write_outputs_and_files(
    planned: Vec<(PathBuf, Vec<Object>)>,
    files: Vec<(PathBuf, Vec<u8>)>,
    inputs: &[&PathBuf],
    progress: &mut dyn Progress,
) -> Result<Vec<PathBuf>, PipelineError> {
    let mut inputs_and_sidecars: Vec<PathBuf> = Vec::new();
    for i in inputs {
        inputs_and_sidecars.push((*i).clone());
        for ext in ["shx", "dbf", "prj", "cpg"] {
            inputs_and_sidecars.push(i.with_extension(ext));
        }
    }
    let all_inputs: Vec<&PathBuf> = inputs_and_sidecars.iter().collect();
    for (p, _) in &files {
        check_not_input(p, &all_inputs)?;
    }
    let mut formats = Vec::with_capacity(planned.len());
    for (p, objs) in &planned {
        formats.push(
            crate::export::check_output(p, objs, &crate::export::Format::ALL)
                .map_err(PipelineError::OutputName)?,
        );
        check_not_input(p, inputs)?;
        if p.is_dir() {
            return Err(PipelineError::Io {
                path: p.clone(),
                source: std::io::Error::other("is a folder, not a file"),
            });
        }
    }
    for (p, _) in &files {
        if p.is_dir() {
            return Err(PipelineError::Io {
                path: p.clone(),
                source: std::io::Error::other("is a folder, not a file"),
            });
        }
    }
    // Each file is a stage counted in bytes: "writing out/ribbons.ts (2/5)".
    let count = planned.len() + files.len();
    let mut k = 0;
    let mut stage = |progress: &mut dyn Progress, p: &Path| {
        k += 1;
        progress.stage_bytes(&format!("writing {} ({k}/{count})", p.display()));
    };
    let mut staged = crate::fsutil::StagedFiles::new();
    let first = planned
        .first()
        .map(|p| p.0.clone())
        .or_else(|| files.first().map(|f| f.0.clone()))
        .unwrap_or_default();
    for ((p, objs), format) in planned.iter().zip(formats) {
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            make_folder(dir)?;
        }
        stage(progress, p);
        let mut bytes = |n| progress.advance(n);
        match format {
            crate::export::Format::Gocad => staged
                .stage::<gocad::GocadError, _>(p, |w| {
                    gocad::write(&mut crate::fsutil::CountingWriter::new(w, &mut bytes), objs)
                })
                .map_err(|source| PipelineError::Write {
                    path: p.clone(),
                    source,
                })?,
            f => staged
                .stage::<crate::export::ExportError, _>(p, |w| {
                    let mut w = crate::fsutil::CountingWriter::new(w, &mut bytes);
                    crate::export::write(&mut w, objs, f)
                })
                .map_err(|source| PipelineError::Export {
                    path: p.clone(),
                    source,
                })?,
        }
    }
    for (p, bytes) in &files {
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            make_folder(dir)?;
        }
        stage(progress, p);
        staged
            .stage::<std::io::Error, _>(p, |w| {
                let mut w = crate::fsutil::CountingWriter::new(w, |n| progress.advance(n));
                std::io::Write::write_all(&mut w, bytes)
            })
            .map_err(|source| PipelineError::Io {
                path: p.clone(),
                source,
            })?;
    }
    staged.commit().map_err(|source| PipelineError::Io {
        path: first,
        source,
    })
}

/// Create the output folder `dir` (and its parents); a file in its place is said to
/// be one (rather than the system's "File exists").
fn make_folder(dir: &Path) -> Result<(), PipelineError> {
    let io = |source| PipelineError::Io {
        path: dir.to_path_buf(),
        source,
    };
    if dir.exists() && !dir.is_dir() {
        return Err(io(std::io::Error::other(
            "is a file, not a folder: the output cannot be written into it",
        )));
    }
    std::fs::create_dir_all(dir).map_err(io)
}

/// Refuse to write over an input file (same path after resolving links, and `..` through
/// folders not created yet: `out/../traces.shp` is `traces.shp`).
pub fn check_not_input(out: &Path, inputs: &[&PathBuf]) -> Result<(), PipelineError> {
    if let Some(o) = canonical(out) {
        for i in inputs {
            if canonical(i).as_deref() == Some(o.as_path()) {
                return Err(PipelineError::OutputIsInput {
                    path: out.to_path_buf(),
                });
            }
        }
    }
    Ok(())
}

/// The canonical path of an existing file; for a path through a folder that does not
/// exist (yet), that of its lexically normalised form (`a/b/../c` as `a/c`).
fn canonical(p: &Path) -> Option<PathBuf> {
    if let Ok(c) = std::fs::canonicalize(p) {
        return Some(c);
    }
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().ok()?.join(p)
    };
    let mut norm = PathBuf::new();
    for c in abs.components() {
        match c {
            std::path::Component::ParentDir => {
                norm.pop();
            }
            std::path::Component::CurDir => {}
            other => norm.push(other.as_os_str()),
        }
    }
    std::fs::canonicalize(&norm).ok()
}

#[cfg(test)]
mod name_tests {
    use super::ribbon_names;

    #[test]
    fn shared_ids_get_the_feature_number_and_one_note() {
        let ids = [("A", 0), ("J", 3), ("B", 1), ("J", 7), ("J", 7)];
        let (names, note) = ribbon_names(&ids);
        assert_eq!(
            names,
            [
                "A",
                "J (feature 4)",
                "B",
                "J (feature 8)",
                "J (feature 8)#2"
            ],
            "{ids:?}"
        );
        let note = note.expect("a note");
        assert!(
            note.contains("1 trace id(s)") && note.contains("\"J\" x3"),
            "{note}"
        );
        assert!(note.contains("\"J (feature 4)_ribbon\""), "{note}");
        // Unique ids stay as they are, with no note.
        let (names, note) = ribbon_names(&[("A", 0), ("B", 1)]);
        assert_eq!(names, ["A", "B"]);
        assert!(note.is_none());
    }
}
