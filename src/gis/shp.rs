//! Shapefiles: map traces (Polyline/PolylineZ/PolylineM, Polygon rings) and stations
//! (Point/PointZ/PointM), read with the `shapefile` crate and written back through
//! in-memory buffers and atomic renames.

use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};

use shapefile::dbase::{self, FieldValue, FieldWriter, WritableRecord};
use shapefile::{Point, PointZ, Polyline, PolylineZ, Shape, ShapeWriter};

use super::attr::{find_attr, AttrValue};
use super::error::{write_bytes_atomic, GisError};
use super::station::{extra_attrs, Station, StationOptions};

/// A map trace (contact, fault, fold axis): one part of a Shapefile feature.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The id: the id field's value if configured or present, else `feature{N}`; a
    /// multipart feature's parts get `.{part}` appended (`feature3.0`, `feature3.1`).
    pub id: String,
    /// The feature's position in the file, 0-based: the record index of a Shapefile, the
    /// feature's position in an OGR layer (not its FID). Messages print it 1-based.
    pub feature: usize,
    /// The part index (0-based; messages print it 1-based) within the feature (ring
    /// index for polygons).
    pub part: usize,
    /// The feature's DBF record in field order.
    pub attrs: Vec<(String, AttrValue)>,
    /// The map geometry (x = east, y = north); consecutive duplicate vertices removed.
    pub line: geo::LineString<f64>,
    /// The vertex elevations of a PolylineZ/PolygonZ, one per vertex of `line`.
    pub z: Option<Vec<f64>>,
}

/// Options for [`super::read_traces`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct TraceOptions {
    /// The field holding the trace id; `None` detects [`TraceOptions::ID_NAMES`].
    pub id_field: Option<String>,
    /// Accept Polygon shapefiles, each ring becoming a closed trace (default true).
    pub polygon_rings: bool,
    /// The layer of a multi-layer source (GeoPackage, File Geodatabase, ...) read by
    /// [`super::read_traces_from`]; `None`: the only layer. A Shapefile's one layer is
    /// its file stem.
    pub layer: Option<String>,
}

impl Default for TraceOptions {
    fn default() -> Self {
        TraceOptions {
            id_field: None,
            polygon_rings: true,
            layer: None,
        }
    }
}

impl TraceOptions {
    /// Names tried (case-insensitively, in order) for the trace id when none is given.
    pub const ID_NAMES: &'static [&'static str] = &["id", "name", "trace_id"];

    /// Default options.
    pub fn new() -> Self {
        Self::default()
    }
    /// Read the id from this field (an error if the file lacks it).
    pub fn with_id_field(mut self, name: impl Into<String>) -> Self {
        self.id_field = Some(name.into());
        self
    }
    /// Read this layer of a multi-layer source (see [`TraceOptions::layer`]).
    pub fn with_layer(mut self, name: impl Into<String>) -> Self {
        self.layer = Some(name.into());
        self
    }
    /// Accept (true) or reject (false) Polygon shapefiles.
    pub fn with_polygon_rings(mut self, yes: bool) -> Self {
        self.polygon_rings = yes;
        self
    }
}

// Reading is in `shp_read.rs` (the one Shapefile reader).
#[cfg(feature = "gdal")]
pub(crate) use super::shp_read::{push_feature_traces, trace_id_column, PartPoints, Record};
pub(crate) use super::shp_read::{read_stations_shp_report, sidecar};

// ---------------------------------------------------------------- writing

/// The DBF type of a column.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ColKind {
    Text { width: u8 },
    Number { decimals: u8 },
    Bool,
    Date,
}

/// DBF numeric width used for numbers (GDAL's default for reals).
const NUM_WIDTH: u8 = 24;

struct Column {
    name: String,
    kind: ColKind,
}

fn invalid(what: &str, message: String) -> GisError {
    GisError::InvalidInput {
        what: what.to_string(),
        message,
    }
}

/// Choose a column type for the values of one field.
fn column_for(name: &str, values: &[&AttrValue]) -> Result<Column, GisError> {
    if name.is_empty() {
        return Err(invalid(
            "DBF field name",
            "an attribute has an empty name; DBF fields need one".into(),
        ));
    }
    let non_null: Vec<&AttrValue> = values
        .iter()
        .copied()
        .filter(|v| !matches!(v, AttrValue::Null))
        .collect();
    let all = |f: fn(&AttrValue) -> bool| !non_null.is_empty() && non_null.iter().all(|v| f(v));
    let kind = if all(|v| matches!(v, AttrValue::Number(_))) {
        let mut decimals = 15u8;
        let mut whole = true;
        for v in &non_null {
            if let AttrValue::Number(x) = v {
                if !x.is_finite() {
                    return Err(invalid(
                        "DBF value",
                        format!("field \"{name}\" holds {x}; DBF numbers must be finite"),
                    ));
                }
                whole &= x.fract() == 0.0;
                while decimals > 0
                    && format!("{x:.*}", decimals as usize).len() > NUM_WIDTH as usize
                {
                    decimals -= 1;
                }
                if format!("{x:.*}", decimals as usize).len() > NUM_WIDTH as usize {
                    return Err(invalid(
                        "DBF value",
                        format!("field \"{name}\": {x} does not fit in {NUM_WIDTH} characters"),
                    ));
                }
            }
        }
        ColKind::Number {
            decimals: if whole { 0 } else { decimals },
        }
    } else if all(|v| matches!(v, AttrValue::Bool(_))) {
        ColKind::Bool
    } else if all(|v| matches!(v, AttrValue::Date(d) if dbf_date(d).is_some())) {
        ColKind::Date
    } else {
        let w = values
            .iter()
            .map(|v| v.to_string().len())
            .max()
            .unwrap_or(1)
            .max(1);
        if w > 254 {
            return Err(invalid(
                "DBF value",
                format!("field \"{name}\" holds text of {w} bytes; the limit is 254"),
            ));
        }
        ColKind::Text { width: w as u8 }
    };
    Ok(Column {
        name: name.to_string(),
        kind,
    })
}

fn cell(kind: ColKind, v: &AttrValue) -> FieldValue {
    match kind {
        ColKind::Text { .. } => {
            FieldValue::Character((!matches!(v, AttrValue::Null)).then(|| v.to_string()))
        }
        ColKind::Number { .. } => FieldValue::Numeric(v.as_f64()),
        ColKind::Bool => FieldValue::Logical(match v {
            AttrValue::Bool(b) => Some(*b),
            _ => None,
        }),
        ColKind::Date => FieldValue::Date(match v {
            AttrValue::Date(d) => dbf_date(d),
            _ => None,
        }),
    }
}

/// A `YYYY-MM-DD` date (as the reader gives them) as a dBase date.
fn dbf_date(text: &str) -> Option<dbase::Date> {
    let mut it = text.split('-').map(|p| p.parse::<u32>().ok());
    let (y, m, d) = (it.next()??, it.next()??, it.next()??);
    if it.next().is_some() {
        return None;
    }
    dbase::Date::new(d, m, y).ok()
}

/// The longest DBF field name (bytes) written: 10, as GDAL and ArcGIS write them (the
/// 11th byte of the header slot is the terminating NUL).
pub const DBF_NAME_MAX: usize = 10;

/// DBF field names for attribute names: names longer than [`DBF_NAME_MAX`] bytes are cut
/// to it (at a character boundary); a cut name that repeats another name
/// (case-insensitively: an uncut one anywhere, or an earlier cut one) ends in `_1`,
/// `_2`, ... instead, within the same length.
pub fn dbf_field_names(names: &[String]) -> Vec<String> {
    let cut = |s: &str, n: usize| -> String {
        let mut end = n.min(s.len());
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        s[..end].to_string()
    };
    let mut used: Vec<String> = names
        .iter()
        .filter(|n| n.len() <= DBF_NAME_MAX)
        .cloned()
        .collect();
    let mut out: Vec<String> = Vec::with_capacity(names.len());
    for name in names {
        if name.len() <= DBF_NAME_MAX {
            out.push(name.clone());
            continue;
        }
        let taken = |c: &str, used: &[String]| used.iter().any(|o| o.eq_ignore_ascii_case(c));
        let mut candidate = cut(name, DBF_NAME_MAX);
        let mut k = 1usize;
        while taken(&candidate, &used) {
            let suffix = format!("_{k}");
            candidate = format!("{}{suffix}", cut(name, DBF_NAME_MAX - suffix.len()));
            k += 1;
        }
        used.push(candidate.clone());
        out.push(candidate);
    }
    out
}

struct Row(Vec<FieldValue>);

impl WritableRecord for Row {
    fn write_using<W: Write>(&self, w: &mut FieldWriter<'_, W>) -> Result<(), dbase::FieldError> {
        for v in &self.0 {
            w.write_next_field_value(v)?;
        }
        Ok(())
    }
}

/// Build a DBF table from named rows: the column set is the union of names in order of
/// first appearance; absent cells are null.
fn dbf_bytes(path: &Path, rows: &[Vec<(String, AttrValue)>]) -> Result<Vec<u8>, GisError> {
    let mut names: Vec<String> = Vec::new();
    for r in rows {
        for (n, _) in r {
            if !names.iter().any(|m| m.eq_ignore_ascii_case(n)) {
                names.push(n.clone());
            }
        }
    }
    let null = AttrValue::Null;
    let table: Vec<Vec<&AttrValue>> = rows
        .iter()
        .map(|r| {
            names
                .iter()
                .map(|n| find_attr(r, n).unwrap_or(&null))
                .collect()
        })
        .collect();
    let mut cols = Vec::new();
    for (j, n) in dbf_field_names(&names).iter().enumerate() {
        let vals: Vec<&AttrValue> = table.iter().map(|r| r[j]).collect();
        cols.push(column_for(n, &vals)?);
    }
    let mut b = dbase::TableWriterBuilder::new();
    for c in &cols {
        let name = dbase::FieldName::try_from(c.name.as_str())
            .map_err(|e| invalid("DBF field name", format!("\"{}\": {e}", c.name)))?;
        b = match c.kind {
            ColKind::Text { width } => b.add_character_field(name, width),
            ColKind::Number { decimals } => b.add_numeric_field(name, NUM_WIDTH, decimals),
            ColKind::Bool => b.add_logical_field(name),
            ColKind::Date => b.add_date_field(name),
        };
    }
    let mut cur = Cursor::new(Vec::new());
    {
        let mut w = b.build_with_dest(&mut cur);
        for r in &table {
            let row = Row(cols.iter().zip(r).map(|(c, v)| cell(c.kind, v)).collect());
            w.write_record(&row).map_err(|e| GisError::Shapefile {
                path: path.with_extension("dbf"),
                source: shapefile::Error::DbaseError(e),
            })?;
        }
        w.finalize().map_err(|e| GisError::Shapefile {
            path: path.with_extension("dbf"),
            source: shapefile::Error::DbaseError(e),
        })?;
    }
    Ok(cur.into_inner())
}

fn shp_err(path: &Path) -> impl Fn(shapefile::Error) -> GisError + '_ {
    move |source| GisError::Shapefile {
        path: path.to_path_buf(),
        source,
    }
}

/// The files of a Shapefile (path, bytes): `.shp .shx .dbf .cpg` and a `.prj` when `prj`
/// is given, assembled in memory.
pub(crate) type ShapefileFiles = Vec<(PathBuf, Vec<u8>)>;

/// Assemble shapes, table and optional `.prj` in memory.
fn shapefile_files<S: shapefile::record::EsriShape>(
    path: &Path,
    shapes: &[S],
    rows: &[Vec<(String, AttrValue)>],
    prj: Option<&str>,
) -> Result<ShapefileFiles, GisError> {
    let (mut shp, mut shx) = (Cursor::new(Vec::new()), Cursor::new(Vec::new()));
    {
        let mut w = ShapeWriter::with_shx(&mut shp, &mut shx);
        for s in shapes {
            w.write_shape(s).map_err(shp_err(path))?;
        }
        w.finalize().map_err(shp_err(path))?;
    }
    let dbf = dbf_bytes(path, rows)?;
    let mut files = vec![
        (path.to_path_buf(), shp.into_inner()),
        (path.with_extension("shx"), shx.into_inner()),
        (path.with_extension("dbf"), dbf),
        (path.with_extension("cpg"), b"UTF-8".to_vec()),
    ];
    if let Some(p) = prj {
        files.push((path.with_extension("prj"), p.as_bytes().to_vec()));
    }
    Ok(files)
}

/// Write files assembled by [`shapefile_files`], each by an atomic rename, so a failure
/// never leaves a half-written file.
fn write_files(files: &ShapefileFiles) -> Result<(), GisError> {
    for (p, bytes) in files {
        write_bytes_atomic(p, bytes)?;
    }
    Ok(())
}

/// Write traces as a Polyline (or, when every trace has z, PolylineZ) Shapefile: one
/// single-part feature per trace, `.shp .shx .dbf .cpg` and a `.prj` when `prj` is given.
///
/// The DBF holds an `id` field with [`Trace::id`] (unless the attributes already have an
/// id field) followed by the union of the traces' attributes in order of first
/// appearance. Numbers are written as 24-character numeric fields with up to 15
/// decimals (integral columns with none), booleans as logical fields, dates as date
/// fields, anything else as text; names longer than 10 bytes are cut as
/// [`dbf_field_names`] says.
pub fn write_traces(path: &Path, traces: &[Trace], prj: Option<&str>) -> Result<(), GisError> {
    write_files(&traces_shp_files(path, traces, prj)?)
}

/// The files [`write_traces`] writes, in memory (for callers that stage several outputs
/// and rename them together).
pub(crate) fn traces_shp_files(
    path: &Path,
    traces: &[Trace],
    prj: Option<&str>,
) -> Result<ShapefileFiles, GisError> {
    let with_z = traces.iter().filter(|t| t.z.is_some()).count();
    if with_z != 0 && with_z != traces.len() {
        return Err(invalid(
            "traces",
            "some traces have z and some do not; write all with or all without".into(),
        ));
    }
    for (i, t) in traces.iter().enumerate() {
        if t.line.0.len() < 2 {
            return Err(invalid(
                "trace",
                format!(
                    "trace {i} (\"{}\") has {} vertices; at least 2 are needed",
                    t.id,
                    t.line.0.len()
                ),
            ));
        }
        if let Some(z) = &t.z {
            if z.len() != t.line.0.len() {
                return Err(invalid(
                    "trace",
                    format!(
                        "trace {i} (\"{}\") has {} vertices but {} z values",
                        t.id,
                        t.line.0.len(),
                        z.len()
                    ),
                ));
            }
        }
    }
    let rows: Vec<Vec<(String, AttrValue)>> = traces
        .iter()
        .map(|t| {
            let mut r = Vec::new();
            if find_attr(&t.attrs, "id").is_none() {
                r.push(("id".to_string(), AttrValue::Text(t.id.clone())));
            }
            r.extend(t.attrs.iter().cloned());
            r
        })
        .collect();
    if with_z > 0 {
        let shapes: Vec<PolylineZ> = traces
            .iter()
            .map(|t| {
                let z = t.z.as_deref().unwrap_or(&[]);
                PolylineZ::new(
                    t.line
                        .0
                        .iter()
                        .zip(z)
                        .map(|(c, &z)| PointZ::new(c.x, c.y, z, 0.0))
                        .collect(),
                )
            })
            .collect();
        shapefile_files(path, &shapes, &rows, prj)
    } else {
        let shapes: Vec<Polyline> = traces
            .iter()
            .map(|t| Polyline::new(t.line.0.iter().map(|c| Point::new(c.x, c.y)).collect()))
            .collect();
        shapefile_files(path, &shapes, &rows, prj)
    }
}

/// Write stations as a Point (or, when every station has z, PointZ) Shapefile with a
/// `.prj` when `prj` is given. DBF fields: `id`, `dip`, `dip_dir` (dip direction),
/// `overturned` (logical), then the station's other attributes, leaving out any whose
/// name is one of the detected orientation, id or coordinate names (so reading the file
/// back gives the same orientation).
pub fn write_stations_shp(
    path: &Path,
    stations: &[Station],
    prj: Option<&str>,
) -> Result<(), GisError> {
    write_files(&stations_shp_files(path, stations, prj)?)
}

/// The files [`write_stations_shp`] writes, in memory.
pub(crate) fn stations_shp_files(
    path: &Path,
    stations: &[Station],
    prj: Option<&str>,
) -> Result<ShapefileFiles, GisError> {
    let with_z = stations.iter().filter(|s| s.z.is_some()).count();
    if with_z != 0 && with_z != stations.len() {
        return Err(invalid(
            "stations",
            "some stations have z and some do not".into(),
        ));
    }
    let rows = station_rows(stations)?;
    if with_z > 0 {
        let shapes: Vec<PointZ> = stations
            .iter()
            .map(|s| PointZ::new(s.x, s.y, s.z.unwrap_or(0.0), 0.0))
            .collect();
        shapefile_files(path, &shapes, &rows, prj)
    } else {
        let shapes: Vec<Point> = stations.iter().map(|s| Point::new(s.x, s.y)).collect();
        shapefile_files(path, &shapes, &rows, prj)
    }
}

/// The reserved names not copied from a station's attributes by the writers.
pub(crate) fn reserved_names() -> Vec<&'static str> {
    let mut v = Vec::new();
    for l in [
        StationOptions::DIP_NAMES,
        StationOptions::DIP_DIRECTION_NAMES,
        StationOptions::STRIKE_NAMES,
        StationOptions::OVERTURNED_NAMES,
        StationOptions::ID_NAMES,
        StationOptions::X_NAMES,
        StationOptions::Y_NAMES,
        StationOptions::Z_NAMES,
    ] {
        v.extend_from_slice(l);
    }
    v
}

fn station_rows(stations: &[Station]) -> Result<Vec<Vec<(String, AttrValue)>>, GisError> {
    let skip = reserved_names();
    stations
        .iter()
        .enumerate()
        .map(|(i, s)| {
            if !s.x.is_finite() || !s.y.is_finite() || s.z.is_some_and(|z| !z.is_finite()) {
                return Err(invalid(
                    "station",
                    format!("station {i} (\"{}\") has a non-finite position", s.id),
                ));
            }
            let mut r = vec![
                ("id".to_string(), AttrValue::Text(s.id.clone())),
                ("dip".to_string(), AttrValue::Number(s.dip_deg)),
                (
                    "dip_dir".to_string(),
                    AttrValue::Number(s.dip_direction_deg),
                ),
                ("overturned".to_string(), AttrValue::Bool(s.overturned)),
            ];
            r.extend(extra_attrs(s, &skip));
            Ok(r)
        })
        .collect()
}

// ---------------------------------------------------------------- summary

/// One DBF field of a Shapefile.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldSummary {
    /// The field name.
    pub name: String,
    /// The dBase type, as its name (`Character`, `Numeric`, `Logical`, `Date`, ...).
    pub kind: String,
    /// The field width in bytes.
    pub length: u8,
}

/// What a Shapefile holds, for `georibbon info`.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapefileSummary {
    /// The geometry type in the file header (`Polyline`, `PointZ`, ...).
    pub shape_type: String,
    /// The number of features (records).
    pub features: usize,
    /// The number of parts (rings for polygons; 1 per point).
    pub parts: usize,
    /// The number of vertices.
    pub vertices: usize,
    /// The header's bounding box `[xmin, ymin, xmax, ymax]`.
    pub extent: [f64; 4],
    /// The header's z range, for Z types.
    pub z_range: Option<[f64; 2]>,
    /// The DBF fields in file order.
    pub fields: Vec<FieldSummary>,
    /// The CRS from the `.prj`, if present.
    pub crs: Option<super::crs::Crs>,
}

/// Summarise a Shapefile: type, counts, extent, fields and CRS (reads every shape; null
/// shapes count as features with no parts). A damaged file is an error as for
/// [`super::read_shapefile`].
pub fn shapefile_summary(path: &Path) -> Result<ShapefileSummary, GisError> {
    let (shp, dbf_path, dbf) = super::shp_read::load(path)?;
    let d = super::shp_read::decode(path, &shp, &dbf_path, &dbf)?;
    let (mut parts, mut vertices) = (0usize, 0usize);
    for s in &d.shapes {
        let (p, v) = match s {
            Shape::NullShape => (0, 0),
            Shape::Point(_) | Shape::PointM(_) | Shape::PointZ(_) => (1, 1),
            Shape::Polyline(p) => (p.parts().len(), p.parts().iter().map(Vec::len).sum()),
            Shape::PolylineM(p) => (p.parts().len(), p.parts().iter().map(Vec::len).sum()),
            Shape::PolylineZ(p) => (p.parts().len(), p.parts().iter().map(Vec::len).sum()),
            Shape::Polygon(p) => (
                p.rings().len(),
                p.rings().iter().map(|r| r.points().len()).sum(),
            ),
            Shape::PolygonM(p) => (
                p.rings().len(),
                p.rings().iter().map(|r| r.points().len()).sum(),
            ),
            Shape::PolygonZ(p) => (
                p.rings().len(),
                p.rings().iter().map(|r| r.points().len()).sum(),
            ),
            Shape::Multipoint(m) => (1, m.points().len()),
            Shape::MultipointM(m) => (1, m.points().len()),
            Shape::MultipointZ(m) => (1, m.points().len()),
            Shape::Multipatch(m) => (
                m.patches().len(),
                m.patches().iter().map(|p| p.points().len()).sum(),
            ),
        };
        parts += p;
        vertices += v;
    }
    Ok(ShapefileSummary {
        shape_type: d.shape_type,
        features: d.shapes.len(),
        parts,
        vertices,
        extent: d.extent,
        z_range: d.z_range,
        fields: d.fields,
        crs: super::crs::Crs::beside(path)?,
    })
}
