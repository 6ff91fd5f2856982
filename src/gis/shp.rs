//! Shapefiles: map traces (Polyline/PolylineZ/PolylineM, Polygon rings) and stations
//! (Point/PointZ/PointM), read with the `shapefile` crate and written back through
//! in-memory buffers and atomic renames.

use std::fs::File;
use std::io::{BufReader, Cursor, Read, Seek, Write};
use std::path::{Path, PathBuf};

use shapefile::dbase::{
    self, FieldIterator, FieldValue, FieldWriter, ReadableRecord, WritableRecord,
};
use shapefile::{Point, PointZ, Polyline, PolylineZ, Shape, ShapeReader, ShapeWriter};

use super::attr::{find_attr, AttrValue};
use super::error::{write_bytes_atomic, GisError, IoContext, SourceRef};
use super::station::{
    build_station, extra_attrs, FieldMap, Station, StationOptions, StationReport,
};

/// A map trace (contact, fault, fold axis): one part of a Shapefile feature.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The id: the id field's value if configured or present, else `feature{N}`; a
    /// multipart feature's parts get `.{part}` appended (`feature3.0`, `feature3.1`).
    pub id: String,
    /// The feature number in the file: the 0-based record index of a Shapefile, the
    /// FID of an OGR source (GeoPackage FIDs usually start at 1).
    pub feature: usize,
    /// The part index (0-based) within the feature (ring index for polygons).
    pub part: usize,
    /// The feature's DBF record in field order.
    pub attrs: Vec<(String, AttrValue)>,
    /// The map geometry (x = east, y = north); consecutive duplicate vertices removed.
    pub line: geo::LineString<f64>,
    /// The vertex elevations of a PolylineZ/PolygonZ, one per vertex of `line`.
    pub z: Option<Vec<f64>>,
}

/// Options for [`read_traces`].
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

// ---------------------------------------------------------------- reading

/// A DBF record with its fields in file order.
struct OrderedRecord(Vec<(String, FieldValue)>);

impl ReadableRecord for OrderedRecord {
    fn read_using<S, M>(it: &mut FieldIterator<S, M>) -> Result<Self, dbase::FieldError>
    where
        S: Read + Seek,
        M: Read + Seek,
    {
        let mut v = Vec::new();
        for f in it {
            let f = f?;
            v.push((f.name.to_string(), f.value));
        }
        Ok(OrderedRecord(v))
    }
}

fn to_attr(v: FieldValue) -> AttrValue {
    match v {
        FieldValue::Character(Some(s)) | FieldValue::Memo(s) => AttrValue::Text(s),
        FieldValue::Numeric(Some(x)) => AttrValue::Number(x),
        // f32 -> shortest decimal -> f64, so 30.1 stays 30.1 rather than 30.100000381...
        FieldValue::Float(Some(x)) => AttrValue::Number(x.to_string().parse().unwrap_or(x as f64)),
        FieldValue::Logical(Some(b)) => AttrValue::Bool(b),
        FieldValue::Date(Some(d)) => {
            AttrValue::Date(format!("{:04}-{:02}-{:02}", d.year(), d.month(), d.day()))
        }
        FieldValue::Integer(i) => AttrValue::Number(i as f64),
        FieldValue::Currency(x) | FieldValue::Double(x) => AttrValue::Number(x),
        FieldValue::DateTime(t) => AttrValue::Text(format!("{t:?}")),
        FieldValue::Character(None)
        | FieldValue::Numeric(None)
        | FieldValue::Float(None)
        | FieldValue::Logical(None)
        | FieldValue::Date(None) => AttrValue::Null,
    }
}

/// A sidecar file next to `path` with extension `ext` (lower case, then upper case).
pub(crate) fn sidecar(path: &Path, ext: &str) -> Option<PathBuf> {
    [ext.to_ascii_lowercase(), ext.to_ascii_uppercase()]
        .iter()
        .map(|e| path.with_extension(e))
        .find(|p| p.exists())
}

/// An open Shapefile: shapes, the DBF table and its field names.
pub(crate) struct OpenShapefile {
    pub shapes: ShapeReader<BufReader<File>>,
    pub dbf: dbase::Reader<BufReader<File>>,
    pub fields: Vec<String>,
    pub dbf_path: PathBuf,
}

/// Open `.shp`, `.shx` and `.dbf`, each missing file named in the error.
pub(crate) fn open_shapefile(path: &Path) -> Result<OpenShapefile, GisError> {
    let shp = File::open(path).at(path)?;
    let missing = |ext: &str, what: &'static str| GisError::MissingFile {
        main: path.to_path_buf(),
        path: path.with_extension(ext),
        what,
    };
    let shx_path = sidecar(path, "shx").ok_or_else(|| missing("shx", ".shx index"))?;
    let dbf_path = sidecar(path, "dbf").ok_or_else(|| missing("dbf", ".dbf attribute table"))?;
    let shx = File::open(&shx_path).at(&shx_path)?;
    let dbf = File::open(&dbf_path).at(&dbf_path)?;
    let shapes =
        ShapeReader::with_shx(BufReader::new(shp), BufReader::new(shx)).map_err(|source| {
            GisError::Shapefile {
                path: path.to_path_buf(),
                source,
            }
        })?;
    let dbf = dbase::Reader::new(BufReader::new(dbf)).map_err(|e| GisError::Shapefile {
        path: dbf_path.clone(),
        source: shapefile::Error::DbaseError(e),
    })?;
    let fields = dbf.fields().iter().map(|f| f.name().to_string()).collect();
    Ok(OpenShapefile {
        shapes,
        dbf,
        fields,
        dbf_path,
    })
}

/// A DBF record in field order.
pub(crate) type Record = Vec<(String, AttrValue)>;

/// Every (shape, record) pair of an open Shapefile, records in field order.
pub(crate) fn read_all(
    path: &Path,
    f: &mut OpenShapefile,
) -> Result<Vec<(Shape, Record)>, GisError> {
    let shapes: Vec<Shape> =
        f.shapes
            .iter_shapes()
            .collect::<Result<_, _>>()
            .map_err(|source| GisError::Shapefile {
                path: path.to_path_buf(),
                source,
            })?;
    let records: Vec<OrderedRecord> = f
        .dbf
        .iter_records_as::<OrderedRecord>()
        .collect::<Result<_, _>>()
        .map_err(|e| GisError::Shapefile {
            path: f.dbf_path.clone(),
            source: shapefile::Error::DbaseError(e),
        })?;
    if records.len() != shapes.len() {
        return Err(GisError::BadGeometry {
            path: path.to_path_buf(),
            feature: records.len().min(shapes.len()),
            part: None,
            reason: format!(
                "the .shp has {} shapes but the .dbf has {} records",
                shapes.len(),
                records.len()
            ),
        });
    }
    Ok(shapes
        .into_iter()
        .zip(records)
        .map(|(s, r)| (s, r.0.into_iter().map(|(n, v)| (n, to_attr(v))).collect()))
        .collect())
}

/// One part's vertices, validated: finite, consecutive duplicates dropped, >= 2 left.
fn clean_part(
    path: &Path,
    feature: usize,
    part: usize,
    pts: impl Iterator<Item = (f64, f64, Option<f64>)>,
) -> Result<(Vec<geo::Coord<f64>>, Vec<f64>), GisError> {
    let bad = |reason: String| GisError::BadGeometry {
        path: path.to_path_buf(),
        feature,
        part: Some(part),
        reason,
    };
    let mut xy: Vec<geo::Coord<f64>> = Vec::new();
    let mut zs = Vec::new();
    let mut n = 0usize;
    for (i, (x, y, z)) in pts.enumerate() {
        n += 1;
        if !x.is_finite() || !y.is_finite() || z.is_some_and(|z| !z.is_finite()) {
            return Err(bad(format!(
                "vertex {i} has a non-finite coordinate ({x}, {y}, {z:?})"
            )));
        }
        let c = geo::Coord { x, y };
        if xy.last() == Some(&c) {
            continue;
        }
        xy.push(c);
        if let Some(z) = z {
            zs.push(z);
        }
    }
    if n == 0 {
        return Err(bad("is empty (no vertices)".into()));
    }
    if xy.len() < 2 {
        return Err(bad(format!(
            "has {n} vertices but {} distinct; a trace needs at least 2 distinct vertices",
            xy.len()
        )));
    }
    Ok((xy, zs))
}

/// One part's vertices `(x, y, z)` as read.
pub(crate) type PartPoints = Vec<(f64, f64, Option<f64>)>;

fn shape_parts(
    path: &Path,
    feature: usize,
    shape: &Shape,
    opts: &TraceOptions,
) -> Result<(Vec<PartPoints>, bool), GisError> {
    let xy = |p: &Point| (p.x, p.y, None);
    let unsupported = |found: String| GisError::UnsupportedShape {
        path: path.to_path_buf(),
        feature: Some(feature),
        found,
        expected: "Polyline, PolylineZ, PolylineM (or Polygon rings)",
    };
    Ok(match shape {
        Shape::Polyline(p) => (
            p.parts()
                .iter()
                .map(|q| q.iter().map(xy).collect())
                .collect(),
            false,
        ),
        Shape::PolylineM(p) => (
            p.parts()
                .iter()
                .map(|q| q.iter().map(|p| (p.x, p.y, None)).collect())
                .collect(),
            false,
        ),
        Shape::PolylineZ(p) => (
            p.parts()
                .iter()
                .map(|q| q.iter().map(|p| (p.x, p.y, Some(p.z))).collect())
                .collect(),
            true,
        ),
        Shape::Polygon(p) if opts.polygon_rings => (
            p.rings()
                .iter()
                .map(|r| r.points().iter().map(xy).collect())
                .collect(),
            false,
        ),
        Shape::PolygonM(p) if opts.polygon_rings => (
            p.rings()
                .iter()
                .map(|r| r.points().iter().map(|p| (p.x, p.y, None)).collect())
                .collect(),
            false,
        ),
        Shape::PolygonZ(p) if opts.polygon_rings => (
            p.rings()
                .iter()
                .map(|r| r.points().iter().map(|p| (p.x, p.y, Some(p.z))).collect())
                .collect(),
            true,
        ),
        Shape::NullShape => {
            return Err(GisError::BadGeometry {
                path: path.to_path_buf(),
                feature,
                part: None,
                reason: "has no geometry (null shape)".into(),
            })
        }
        other => return Err(unsupported(other.shapetype().to_string())),
    })
}

/// Read the map traces of a Polyline / PolylineZ / PolylineM Shapefile (and, unless
/// disabled, Polygon rings as closed traces). Each part of a multipart feature becomes
/// its own [`Trace`].
///
/// Errors: a missing `.shx` or `.dbf` names the missing file; an empty part or one with
/// fewer than 2 distinct vertices names the feature and part; a Point file is
/// [`GisError::UnsupportedShape`].
pub fn read_traces(path: &Path, opts: &TraceOptions) -> Result<Vec<Trace>, GisError> {
    let mut f = open_shapefile(path)?;
    let id_col = trace_id_column(path, &f.fields, opts)?;
    let mut out = Vec::new();
    for (feature, (shape, attrs)) in read_all(path, &mut f)?.into_iter().enumerate() {
        let (parts, has_z) = shape_parts(path, feature, &shape, opts)?;
        push_feature_traces(
            path,
            feature,
            parts,
            has_z,
            attrs,
            id_col.as_deref(),
            &mut out,
        )?;
    }
    Ok(out)
}

/// The field holding the trace id: the configured one (an error if absent) or the first
/// of [`TraceOptions::ID_NAMES`] found. Shared by the Shapefile and OGR readers.
pub(crate) fn trace_id_column(
    path: &Path,
    fields: &[String],
    opts: &TraceOptions,
) -> Result<Option<String>, GisError> {
    Ok(match &opts.id_field {
        Some(name) => Some(
            fields
                .iter()
                .find(|n| n.eq_ignore_ascii_case(name))
                .cloned()
                .ok_or_else(|| GisError::MissingField {
                    path: path.to_path_buf(),
                    field: name.clone(),
                    role: "trace id",
                    available: fields.to_vec(),
                })?,
        ),
        None => TraceOptions::ID_NAMES
            .iter()
            .find_map(|t| fields.iter().find(|n| n.eq_ignore_ascii_case(t)).cloned()),
    })
}

/// One feature's parts as traces (validated, ids as documented on [`Trace::id`]),
/// appended to `out`. Shared by the Shapefile and OGR readers.
pub(crate) fn push_feature_traces(
    path: &Path,
    feature: usize,
    parts: Vec<PartPoints>,
    has_z: bool,
    attrs: Record,
    id_col: Option<&str>,
    out: &mut Vec<Trace>,
) -> Result<(), GisError> {
    if parts.is_empty() {
        return Err(GisError::BadGeometry {
            path: path.to_path_buf(),
            feature,
            part: None,
            reason: "has no parts".into(),
        });
    }
    let base = match id_col.and_then(|c| find_attr(&attrs, c)) {
        Some(v) if !v.is_empty() => v.to_string().trim().to_string(),
        _ => format!("feature{feature}"),
    };
    let multi = parts.len() > 1;
    for (part, pts) in parts.into_iter().enumerate() {
        let (xy, zs) = clean_part(path, feature, part, pts.into_iter())?;
        out.push(Trace {
            id: if multi {
                format!("{base}.{part}")
            } else {
                base.clone()
            },
            feature,
            part,
            attrs: attrs.clone(),
            line: geo::LineString::new(xy),
            z: has_z.then_some(zs),
        });
    }
    Ok(())
}

/// Read strike/dip stations from a Point / PointZ / PointM Shapefile; orientation, id and
/// overturned fields come from the DBF as configured or detected (see [`StationOptions`]).
/// A PointZ's z becomes [`Station::z`] unless a z field is named. Under
/// [`super::InvalidStations::Skip`] rows with unusable field values are left out
/// ([`super::read_stations`] gives the report).
pub fn read_stations_shp(path: &Path, opts: &StationOptions) -> Result<Vec<Station>, GisError> {
    read_stations_shp_report(path, opts).map(|(s, _)| s)
}

/// [`read_stations_shp`] with its [`StationReport`].
pub(crate) fn read_stations_shp_report(
    path: &Path,
    opts: &StationOptions,
) -> Result<(Vec<Station>, StationReport), GisError> {
    let mut f = open_shapefile(path)?;
    let map = FieldMap::resolve(path, &f.fields, opts, false)?;
    let mut out = Vec::new();
    let mut report = StationReport::default();
    for (feature, (shape, attrs)) in read_all(path, &mut f)?.into_iter().enumerate() {
        let (x, y, z) = match &shape {
            Shape::Point(p) => (p.x, p.y, None),
            Shape::PointM(p) => (p.x, p.y, None),
            Shape::PointZ(p) => (p.x, p.y, Some(p.z)),
            Shape::NullShape => {
                return Err(GisError::BadGeometry {
                    path: path.to_path_buf(),
                    feature,
                    part: None,
                    reason: "has no geometry (null shape)".into(),
                })
            }
            other => {
                return Err(GisError::UnsupportedShape {
                    path: path.to_path_buf(),
                    feature: Some(feature),
                    found: other.shapetype().to_string(),
                    expected: "Point, PointZ or PointM",
                })
            }
        };
        if !x.is_finite() || !y.is_finite() || z.is_some_and(|z: f64| !z.is_finite()) {
            return Err(GisError::BadGeometry {
                path: path.to_path_buf(),
                feature,
                part: None,
                reason: format!("has a non-finite coordinate ({x}, {y}, {z:?})"),
            });
        }
        out.extend(build_station(
            &map,
            attrs,
            Some((x, y, z)),
            SourceRef::feature(path, feature),
            feature,
            &mut report,
        )?);
    }
    Ok((out, report))
}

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

/// Summarise a Shapefile: type, counts, extent, fields and CRS (reads every shape).
pub fn shapefile_summary(path: &Path) -> Result<ShapefileSummary, GisError> {
    let mut f = open_shapefile(path)?;
    let h = *f.shapes.header();
    let fields = f
        .dbf
        .fields()
        .iter()
        .map(|fi| FieldSummary {
            name: fi.name().to_string(),
            kind: format!("{:?}", fi.field_type()),
            length: fi.length(),
        })
        .collect();
    let (mut parts, mut vertices, mut features) = (0usize, 0usize, 0usize);
    for s in f.shapes.iter_shapes() {
        let s = s.map_err(|source| GisError::Shapefile {
            path: path.to_path_buf(),
            source,
        })?;
        features += 1;
        let (p, v) = match &s {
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
    let st = h.shape_type;
    let is_z = matches!(
        st,
        shapefile::ShapeType::PointZ
            | shapefile::ShapeType::PolylineZ
            | shapefile::ShapeType::PolygonZ
            | shapefile::ShapeType::MultipointZ
            | shapefile::ShapeType::Multipatch
    );
    Ok(ShapefileSummary {
        shape_type: st.to_string(),
        features,
        parts,
        vertices,
        extent: [h.bbox.min.x, h.bbox.min.y, h.bbox.max.x, h.bbox.max.y],
        z_range: is_z.then_some([h.bbox.min.z, h.bbox.max.z]),
        fields,
        crs: super::crs::Crs::beside(path)?,
    })
}
