//! The one Shapefile reader of the library: `.shp` + `.dbf` bytes are checked for
//! truncation record by record (so a damaged file is an error naming the file and the
//! feature, never a panic or a huge allocation), decoded with the `shapefile` and
//! `dbase` crates, and turned into [`Feature`]s. [`read_traces`], [`read_stations_shp`],
//! `georibbon convert` and `georibbon info` all read through it.
//!
//! Rules, the same for every use:
//! - a null-shape record is an error naming the feature (delete the record or give it a
//!   geometry in the GIS): a feature is never dropped silently;
//! - a polygon ring keeps its closing vertex (a closed ring is a closed line whose last
//!   vertex repeats its first);
//! - a non-finite coordinate, a line feature without parts and an empty part are errors;
//! - the `.dbf` must hold one record per shape.

use std::fs::File;
use std::io::{Cursor, Read, Seek};
use std::path::{Path, PathBuf};

use shapefile::dbase::{self, FieldIterator, FieldValue, ReadableRecord};
use shapefile::{Shape, ShapeReader};

use super::attr::{find_attr, AttrValue};
use super::error::{GisError, IoContext, SourceRef};
use super::shp::{FieldSummary, Trace, TraceOptions};
use super::station::{build_station, FieldMap, Station, StationOptions, StationReport};

/// One vertex of a Shapefile geometry (M values are not kept).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vertex {
    /// Easting.
    pub x: f64,
    /// Northing.
    pub y: f64,
    /// Elevation, for the Z shape types.
    pub z: Option<f64>,
}

/// The geometry of one feature.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// Point, PointM, PointZ (one vertex) or Multipoint* (one or more).
    Points(Vec<Vertex>),
    /// Polyline* parts, or Polygon* rings (`rings`), each with its vertices as stored:
    /// a ring keeps its closing vertex.
    Lines {
        /// The parts (rings), none empty.
        parts: Vec<Vec<Vertex>>,
        /// Whether the parts are polygon rings.
        rings: bool,
    },
}

/// One Shapefile feature: its geometry and its DBF record.
#[derive(Debug, Clone, PartialEq)]
pub struct Feature {
    /// The feature (record) index, 0-based.
    pub index: usize,
    /// The geometry.
    pub geometry: Geometry,
    /// The DBF record in field order.
    pub attrs: Vec<(String, AttrValue)>,
}

/// A whole Shapefile: header type, fields and features.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeTable {
    /// The `.shp` file (empty when read from memory).
    pub path: PathBuf,
    /// The geometry type in the `.shp` header (`Polyline`, `PointZ`, ...).
    pub shape_type: String,
    /// The DBF fields in file order.
    pub fields: Vec<FieldSummary>,
    /// The features in file order.
    pub features: Vec<Feature>,
}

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

fn damaged(path: &Path, feature: Option<usize>, message: String) -> GisError {
    GisError::Damaged {
        path: path.to_path_buf(),
        feature,
        message,
    }
}

fn be_i32(b: &[u8], at: usize) -> i32 {
    i32::from_be_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn le_i32(b: &[u8], at: usize) -> i32 {
    i32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// The bytes a record's content needs for its declared counts, `None` for a shape type
/// this reader does not know.
fn content_needed(c: &[u8]) -> Result<usize, String> {
    if c.len() < 4 {
        return Err(format!(
            "the record has {} bytes of content, fewer than its shape type's 4",
            c.len()
        ));
    }
    let ty = le_i32(c, 0);
    let counts = |at: usize| -> Result<(usize, usize), String> {
        if c.len() < at + 8 {
            return Err(format!(
                "the record has {} bytes, too few for a shape of type {ty}",
                c.len()
            ));
        }
        let (np, nv) = (le_i32(c, at), le_i32(c, at + 4));
        if np < 0 || nv < 0 {
            return Err(format!("negative part or point count ({np}, {nv})"));
        }
        Ok((np as usize, nv as usize))
    };
    // A Multipoint has no part count: its point count follows the bounding box.
    let points = |at: usize| -> Result<usize, String> {
        if c.len() < at + 4 {
            return Err(format!(
                "the record has {} bytes, too few for a shape of type {ty}",
                c.len()
            ));
        }
        usize::try_from(le_i32(c, at))
            .map_err(|_| format!("negative point count {}", le_i32(c, at)))
    };
    let z = |nv: usize| 16 + 8 * nv;
    Ok(match ty {
        0 => 4,
        1 => 20,
        21 => 28,
        11 => 28, // x y z, the M value is optional
        3 | 5 | 23 | 25 => {
            let (np, nv) = counts(36)?;
            44 + 4 * np + 16 * nv
        }
        13 | 15 => {
            let (np, nv) = counts(36)?;
            44 + 4 * np + 16 * nv + z(nv)
        }
        8 | 28 => 40 + 16 * points(36)?,
        18 => {
            let nv = points(36)?;
            40 + 16 * nv + z(nv)
        }
        31 => {
            let (np, nv) = counts(36)?;
            44 + 8 * np + 16 * nv + z(nv)
        }
        other => return Err(format!("unknown shape type {other}")),
    })
}

/// Check the `.shp` structure: the 100-byte header, then every record's header and
/// content fit in the file and hold what their counts say. Returns the byte length the
/// header declares (trailing bytes beyond it are ignored).
fn check_shp(path: &Path, b: &[u8]) -> Result<usize, GisError> {
    if b.len() < 100 {
        return Err(damaged(
            path,
            None,
            format!(
                "truncated in the header: the file has {} bytes, a .shp header has 100",
                b.len()
            ),
        ));
    }
    if be_i32(b, 0) != 9994 {
        return Err(damaged(
            path,
            None,
            format!(
                "not a .shp file (file code {}, expected 9994)",
                be_i32(b, 0)
            ),
        ));
    }
    let declared = be_i32(b, 24);
    if declared < 50 {
        return Err(damaged(
            path,
            None,
            format!("the header gives a file length of {declared} 16-bit words, fewer than the header's 50"),
        ));
    }
    let declared = declared as usize * 2;
    let end = declared.min(b.len());
    let mut at = 100usize;
    let mut feature = 0usize;
    while at < end {
        if at + 8 > end {
            return Err(damaged(
                path,
                Some(feature),
                format!(
                    "truncated in the record header at byte {at} (the file ends at byte {})",
                    b.len()
                ),
            ));
        }
        let words = be_i32(b, at + 4);
        if words < 2 {
            return Err(damaged(
                path,
                Some(feature),
                format!("the record at byte {at} has a content length of {words} 16-bit words"),
            ));
        }
        let len = words as usize * 2;
        let stop = at + 8 + len;
        if stop > end {
            return Err(damaged(
                path,
                Some(feature),
                format!(
                    "truncated: the record at byte {at} needs {} bytes, the file ends at byte {}",
                    8 + len,
                    b.len()
                ),
            ));
        }
        let need = content_needed(&b[at + 8..stop]).map_err(|m| damaged(path, Some(feature), m))?;
        if need > len {
            return Err(damaged(
                path,
                Some(feature),
                format!("the record holds {len} bytes but its counts need {need}"),
            ));
        }
        at = stop;
        feature += 1;
    }
    if declared > b.len() {
        return Err(damaged(
            path,
            Some(feature),
            format!(
                "truncated: the header says the file has {declared} bytes, it has {}; the features from this one on are missing",
                b.len()
            ),
        ));
    }
    Ok(declared)
}

/// The header's shape type, extent and z range, and the shapes of a `.shp`.
type ShpContent = (String, [f64; 4], Option<[f64; 2]>, Vec<Shape>);

/// A DBF record in field order.
pub(crate) type Record = Vec<(String, AttrValue)>;

/// The shapes of a checked `.shp`.
fn decode_shp(path: &Path, b: &[u8]) -> Result<ShpContent, GisError> {
    let end = check_shp(path, b)?;
    let mut rd =
        ShapeReader::new(Cursor::new(&b[..end])).map_err(|source| GisError::Shapefile {
            path: path.to_path_buf(),
            source,
        })?;
    let h = *rd.header();
    let mut shapes = Vec::new();
    for (k, s) in rd.iter_shapes().enumerate() {
        shapes.push(s.map_err(|e| damaged(path, Some(k), format!("cannot be decoded: {e}")))?);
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
    Ok((
        st.to_string(),
        [h.bbox.min.x, h.bbox.min.y, h.bbox.max.x, h.bbox.max.y],
        is_z.then_some([h.bbox.min.z, h.bbox.max.z]),
        shapes,
    ))
}

/// The fields and records of a `.dbf` that must hold `n` records for the `.shp` at
/// `shp_path`.
fn decode_dbf(
    shp_path: &Path,
    path: &Path,
    b: &[u8],
    n: usize,
) -> Result<(Vec<FieldSummary>, Vec<Record>), GisError> {
    if b.len() < 32 {
        return Err(damaged(
            path,
            None,
            format!(
                "truncated in the header: the file has {} bytes, a .dbf header has at least 32",
                b.len()
            ),
        ));
    }
    let records = u32::from_le_bytes([b[4], b[5], b[6], b[7]]) as usize;
    let header = u16::from_le_bytes([b[8], b[9]]) as usize;
    let size = u16::from_le_bytes([b[10], b[11]]) as usize;
    if header > b.len() {
        return Err(damaged(
            path,
            None,
            format!(
                "truncated in the header: it needs {header} bytes, the file has {}",
                b.len()
            ),
        ));
    }
    let held = (b.len() - header).checked_div(size).unwrap_or(records);
    if records > held {
        return Err(damaged(
            path,
            Some(held),
            format!(
                "truncated: the header says {records} records of {size} bytes, the file holds {held}; this feature's attribute record is cut short or missing"
            ),
        ));
    }
    if records != n {
        let feature = records.min(n);
        return Err(damaged(
            shp_path,
            Some(feature),
            if records < n {
                format!(
                    "has no attribute record: {} holds {records} records for the {n} shapes of the .shp",
                    super::error::fmt_path(path)
                )
            } else {
                format!(
                    "is missing from the .shp: it has {n} shapes but {} holds {records} records",
                    super::error::fmt_path(path)
                )
            },
        ));
    }
    let mut rd = dbase::Reader::new(Cursor::new(b)).map_err(|e| GisError::Shapefile {
        path: path.to_path_buf(),
        source: shapefile::Error::DbaseError(e),
    })?;
    let fields: Vec<FieldSummary> = rd
        .fields()
        .iter()
        .map(|fi| FieldSummary {
            name: fi.name().to_string(),
            kind: format!("{:?}", fi.field_type()),
            length: fi.length(),
        })
        .collect();
    let mut out = Vec::with_capacity(records);
    for (k, r) in rd.iter_records_as::<OrderedRecord>().enumerate() {
        let r = r.map_err(|e| damaged(path, Some(k), unreadable_cell(b, &fields, k, &e)))?;
        out.push(r.0.into_iter().map(|(n, v)| (n, to_attr(v))).collect());
    }
    if out.len() != n {
        return Err(damaged(
            path,
            Some(out.len()),
            format!("holds {} readable records for {n} shapes", out.len()),
        ));
    }
    Ok((fields, out))
}

/// What is wrong with record `k` of the `.dbf` bytes `b`, in the user's terms: the field,
/// its type, and the text the cell holds ("field \"dip\" (Numeric) holds \"steep\", which
/// is not a number"), not the decoder's own record and field indices (0-based).
fn unreadable_cell(b: &[u8], fields: &[FieldSummary], k: usize, e: &dbase::Error) -> String {
    use dbase::ErrorKind as K;
    let what = match e.kind() {
        K::ParseFloatError(_) | K::ParseIntError(_) => "which is not a number",
        K::InvalidDate(_) => "which is not a date (YYYYMMDD)",
        K::InvalidTime(_) => "which is not a time",
        K::StringDecodeError(_) => "which is not text in the file's encoding (see its .cpg)",
        K::IoError(_) => return "the attribute record is cut short (truncated .dbf)".into(),
        _ => "which cannot be read",
    };
    let Some(j) = e.field_index().map(|i| i.0).filter(|&j| j < fields.len()) else {
        return format!("the attribute record cannot be read ({})", e.kind());
    };
    let f = &fields[j];
    let cell = (|| {
        let header = u16::from_le_bytes([*b.get(8)?, *b.get(9)?]) as usize;
        let record = u16::from_le_bytes([*b.get(10)?, *b.get(11)?]) as usize;
        let start =
            header + k * record + 1 + fields[..j].iter().map(|f| f.length as usize).sum::<usize>();
        let raw = b.get(start..start + f.length as usize)?;
        Some(String::from_utf8_lossy(raw).trim().to_string())
    })();
    match cell {
        Some(c) => format!("field \"{}\" ({}) holds {c:?}, {what}", f.name, f.kind),
        None => format!("field \"{}\" ({}): a value {what}", f.name, f.kind),
    }
}

fn vertex(
    shp: &Path,
    feature: usize,
    part: Option<usize>,
    i: usize,
    (x, y, z): (f64, f64, Option<f64>),
) -> Result<Vertex, GisError> {
    if !x.is_finite() || !y.is_finite() || z.is_some_and(|z| !z.is_finite()) {
        return Err(GisError::BadGeometry {
            path: shp.to_path_buf(),
            feature,
            part,
            reason: format!(
                "vertex {} has a non-finite coordinate ({x}, {y}, {z:?})",
                i + 1
            ),
        });
    }
    Ok(Vertex { x, y, z })
}

fn geometry(shp: &Path, feature: usize, shape: Shape) -> Result<Geometry, GisError> {
    let bad = |part: Option<usize>, reason: String| GisError::BadGeometry {
        path: shp.to_path_buf(),
        feature,
        part,
        reason,
    };
    let points = |pts: Vec<(f64, f64, Option<f64>)>| -> Result<Geometry, GisError> {
        if pts.is_empty() {
            return Err(bad(None, "has no points".into()));
        }
        let v = pts
            .into_iter()
            .enumerate()
            .map(|(i, p)| vertex(shp, feature, None, i, p))
            .collect::<Result<_, _>>()?;
        Ok(Geometry::Points(v))
    };
    let lines =
        |parts: Vec<Vec<(f64, f64, Option<f64>)>>, rings: bool| -> Result<Geometry, GisError> {
            if parts.is_empty() {
                return Err(bad(None, "has no parts".into()));
            }
            let mut out = Vec::with_capacity(parts.len());
            for (p, pts) in parts.into_iter().enumerate() {
                if pts.is_empty() {
                    return Err(bad(Some(p), "is empty (no vertices)".into()));
                }
                out.push(
                    pts.into_iter()
                        .enumerate()
                        .map(|(i, q)| vertex(shp, feature, Some(p), i, q))
                        .collect::<Result<_, _>>()?,
                );
            }
            Ok(Geometry::Lines { parts: out, rings })
        };
    let xy = |p: &shapefile::Point| (p.x, p.y, None);
    let xym = |p: &shapefile::PointM| (p.x, p.y, None);
    let xyz = |p: &shapefile::PointZ| (p.x, p.y, Some(p.z));
    match shape {
        Shape::NullShape => Err(bad(
            None,
            "has no geometry (a null shape); delete the record or give it a geometry".into(),
        )),
        Shape::Point(p) => points(vec![xy(&p)]),
        Shape::PointM(p) => points(vec![xym(&p)]),
        Shape::PointZ(p) => points(vec![xyz(&p)]),
        Shape::Multipoint(m) => points(m.points().iter().map(xy).collect()),
        Shape::MultipointM(m) => points(m.points().iter().map(xym).collect()),
        Shape::MultipointZ(m) => points(m.points().iter().map(xyz).collect()),
        Shape::Polyline(l) => lines(
            l.parts()
                .iter()
                .map(|q| q.iter().map(xy).collect())
                .collect(),
            false,
        ),
        Shape::PolylineM(l) => lines(
            l.parts()
                .iter()
                .map(|q| q.iter().map(xym).collect())
                .collect(),
            false,
        ),
        Shape::PolylineZ(l) => lines(
            l.parts()
                .iter()
                .map(|q| q.iter().map(xyz).collect())
                .collect(),
            false,
        ),
        Shape::Polygon(g) => lines(
            g.rings()
                .iter()
                .map(|r| r.points().iter().map(xy).collect())
                .collect(),
            true,
        ),
        Shape::PolygonM(g) => lines(
            g.rings()
                .iter()
                .map(|r| r.points().iter().map(xym).collect())
                .collect(),
            true,
        ),
        Shape::PolygonZ(g) => lines(
            g.rings()
                .iter()
                .map(|r| r.points().iter().map(xyz).collect())
                .collect(),
            true,
        ),
        Shape::Multipatch(_) => Err(GisError::UnsupportedShape {
            path: shp.to_path_buf(),
            feature: Some(feature),
            found: "Multipatch".into(),
            expected: "points, lines or polygons",
        }),
    }
}

/// The raw decoded content, for [`read_shapefile`] and the summary.
pub(crate) struct Decoded {
    pub shape_type: String,
    pub extent: [f64; 4],
    pub z_range: Option<[f64; 2]>,
    pub shapes: Vec<Shape>,
    pub fields: Vec<FieldSummary>,
    pub records: Vec<Record>,
}

pub(crate) fn decode(
    shp_path: &Path,
    shp: &[u8],
    dbf_path: &Path,
    dbf: &[u8],
) -> Result<Decoded, GisError> {
    let (shape_type, extent, z_range, shapes) = decode_shp(shp_path, shp)?;
    let (fields, records) = decode_dbf(shp_path, dbf_path, dbf, shapes.len())?;
    Ok(Decoded {
        shape_type,
        extent,
        z_range,
        shapes,
        fields,
        records,
    })
}

/// The bytes of a Shapefile's `.shp` and `.dbf` (the `.shx` must exist beside them,
/// as GIS software expects, but is not needed to read), each missing file named.
pub(crate) fn load(path: &Path) -> Result<(Vec<u8>, PathBuf, Vec<u8>), GisError> {
    let shp = std::fs::read(path).at(path)?;
    let missing = |ext: &str, what: &'static str| GisError::MissingFile {
        main: path.to_path_buf(),
        path: path.with_extension(ext),
        what,
    };
    sidecar(path, "shx").ok_or_else(|| missing("shx", ".shx index"))?;
    let dbf_path = sidecar(path, "dbf").ok_or_else(|| missing("dbf", ".dbf attribute table"))?;
    let mut dbf = Vec::new();
    File::open(&dbf_path)
        .at(&dbf_path)?
        .read_to_end(&mut dbf)
        .at(&dbf_path)?;
    Ok((shp, dbf_path, dbf))
}

fn table(shp_path: &Path, d: Decoded) -> Result<ShapeTable, GisError> {
    let mut features = Vec::with_capacity(d.shapes.len());
    for (index, (shape, attrs)) in d.shapes.into_iter().zip(d.records).enumerate() {
        features.push(Feature {
            index,
            geometry: geometry(shp_path, index, shape)?,
            attrs,
        });
    }
    Ok(ShapeTable {
        path: shp_path.to_path_buf(),
        shape_type: d.shape_type,
        fields: d.fields,
        features,
    })
}

/// Read every feature of the Shapefile at `path` (`.shp`, with `.shx` and `.dbf` beside
/// it). Errors name the file and the 0-based feature: a truncated `.shp` or `.dbf`, a
/// `.dbf` with another number of records than the `.shp` has shapes, a null shape, a
/// Multipatch, a non-finite coordinate, a line feature without parts or an empty part.
pub fn read_shapefile(path: &Path) -> Result<ShapeTable, GisError> {
    let (shp, dbf_path, dbf) = load(path)?;
    table(path, decode(path, &shp, &dbf_path, &dbf)?)
}

/// [`read_shapefile`] from the bytes of a `.shp` and its `.dbf` (the `.shx` is not
/// needed); errors name `(file unknown)`.
pub fn read_shapefile_from<R1: Read, R2: Read>(
    mut shp: R1,
    mut dbf: R2,
) -> Result<ShapeTable, GisError> {
    let (mut s, mut d) = (Vec::new(), Vec::new());
    shp.read_to_end(&mut s)?;
    dbf.read_to_end(&mut d)?;
    let none = Path::new("");
    table(none, decode(none, &s, none, &d)?)
}

/// One part's vertices for a trace: consecutive duplicates dropped, >= 2 left.
fn clean_part(
    path: &Path,
    feature: usize,
    part: usize,
    pts: &[Vertex],
) -> Result<(Vec<geo::Coord<f64>>, Vec<f64>), GisError> {
    let mut xy: Vec<geo::Coord<f64>> = Vec::new();
    let mut zs = Vec::new();
    for v in pts {
        let c = geo::Coord { x: v.x, y: v.y };
        if xy.last() == Some(&c) {
            continue;
        }
        xy.push(c);
        if let Some(z) = v.z {
            zs.push(z);
        }
    }
    if xy.len() < 2 {
        return Err(GisError::BadGeometry {
            path: path.to_path_buf(),
            feature,
            part: Some(part),
            reason: format!(
                "has {} vertices but {} distinct; a trace needs at least 2 distinct vertices",
                pts.len(),
                xy.len()
            ),
        });
    }
    Ok((xy, zs))
}

/// The traces of a table (see [`read_traces`]).
pub fn traces_from_table(t: &ShapeTable, opts: &TraceOptions) -> Result<Vec<Trace>, GisError> {
    let path = t.path.as_path();
    if t.shape_type.starts_with("Point") || t.shape_type.starts_with("Multipoint") {
        return Err(GisError::TracesNotLines {
            path: path.to_path_buf(),
            found: t.shape_type.clone(),
            features: t.features.len(),
        });
    }
    let names: Vec<String> = t.fields.iter().map(|f| f.name.clone()).collect();
    let id_col = trace_id_column(path, &names, opts)?;
    let mut out = Vec::new();
    for f in &t.features {
        let feature = f.index;
        let parts = match &f.geometry {
            Geometry::Lines { parts, rings } if !rings || opts.polygon_rings => parts,
            g => {
                return Err(GisError::UnsupportedShape {
                    path: path.to_path_buf(),
                    feature: Some(feature),
                    found: match g {
                        Geometry::Points(_) => t.shape_type.clone(),
                        Geometry::Lines { .. } => {
                            format!("{} (polygon rings refused by the options)", t.shape_type)
                        }
                    },
                    expected: "Polyline, PolylineZ, PolylineM (or Polygon rings)",
                })
            }
        };
        let has_z = parts.iter().flatten().any(|v| v.z.is_some());
        push_parts(
            path,
            feature,
            parts,
            has_z,
            &f.attrs,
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

/// One part's points as read by another reader (OGR): x, y and z when it has one.
#[cfg(feature = "gdal")]
pub(crate) type PartPoints = Vec<(f64, f64, Option<f64>)>;

/// One feature's parts read by another reader (OGR) as traces, appended to `out`: the
/// same validation and ids as the Shapefile reader.
#[cfg(feature = "gdal")]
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
    let parts: Vec<Vec<Vertex>> = parts
        .into_iter()
        .map(|p| p.into_iter().map(|(x, y, z)| Vertex { x, y, z }).collect())
        .collect();
    push_parts(path, feature, &parts, has_z, &attrs, id_col, out)
}

/// A feature's parts as traces (ids as documented on [`Trace::id`]).
fn push_parts(
    path: &Path,
    feature: usize,
    parts: &[Vec<Vertex>],
    has_z: bool,
    attrs: &Record,
    id_col: Option<&str>,
    out: &mut Vec<Trace>,
) -> Result<(), GisError> {
    let base = match id_col.and_then(|c| find_attr(attrs, c)) {
        Some(v) if !v.is_empty() => v.to_string().trim().to_string(),
        _ => format!("feature{feature}"),
    };
    let multi = parts.len() > 1;
    for (part, pts) in parts.iter().enumerate() {
        let (xy, zs) = clean_part(path, feature, part, pts)?;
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

/// Read the map traces of a Polyline / PolylineZ / PolylineM Shapefile (and, unless
/// disabled, Polygon rings as closed traces that keep their closing vertex). Each part
/// of a multipart feature becomes its own [`Trace`]; consecutive duplicate vertices are
/// dropped.
///
/// Errors: those of [`read_shapefile`]; a part with fewer than 2 distinct vertices
/// names the feature and part; a Point file is [`GisError::TracesNotLines`].
pub fn read_traces(path: &Path, opts: &TraceOptions) -> Result<Vec<Trace>, GisError> {
    traces_from_table(&read_shapefile(path)?, opts)
}

/// Read strike/dip stations from a Point / PointZ / PointM Shapefile; orientation, id and
/// overturned fields come from the DBF as configured or detected (see [`StationOptions`]).
/// A PointZ's z becomes [`Station::z`] unless a z field is named. Errors: those of
/// [`read_shapefile`], and a Multipoint or line file is [`GisError::UnsupportedShape`].
///
/// Under [`super::InvalidStations::Skip`] rows with unusable field values are left out
/// ([`super::read_stations`] gives the report).
pub fn read_stations_shp(path: &Path, opts: &StationOptions) -> Result<Vec<Station>, GisError> {
    read_stations_shp_report(path, opts).map(|(s, _)| s)
}

/// [`read_stations_shp`] with its [`StationReport`].
pub(crate) fn read_stations_shp_report(
    path: &Path,
    opts: &StationOptions,
) -> Result<(Vec<Station>, StationReport), GisError> {
    stations_from_table_report(&read_shapefile(path)?, opts)
}

/// The stations of a table (see [`read_stations_shp`]).
pub fn stations_from_table(
    t: &ShapeTable,
    opts: &StationOptions,
) -> Result<Vec<Station>, GisError> {
    stations_from_table_report(t, opts).map(|(s, _)| s)
}

/// [`stations_from_table`] with its [`StationReport`].
fn stations_from_table_report(
    t: &ShapeTable,
    opts: &StationOptions,
) -> Result<(Vec<Station>, StationReport), GisError> {
    let path = t.path.as_path();
    // The geometry first: a line file given as stations is the wrong file, whatever its
    // fields (a Multipoint is checked feature by feature below).
    if !t.shape_type.starts_with("Point") && !t.shape_type.starts_with("Multipoint") {
        return Err(GisError::StationsNotPoints {
            path: path.to_path_buf(),
            found: t.shape_type.clone(),
            features: t.features.len(),
        });
    }
    let names: Vec<String> = t.fields.iter().map(|f| f.name.clone()).collect();
    let map = FieldMap::resolve(path, &names, opts, false)?;
    let mut out = Vec::new();
    let mut report = StationReport::default();
    for f in &t.features {
        let v = match &f.geometry {
            Geometry::Points(v) if v.len() == 1 => v[0],
            _ => {
                return Err(GisError::UnsupportedShape {
                    path: path.to_path_buf(),
                    feature: Some(f.index),
                    found: t.shape_type.clone(),
                    expected: "Point, PointZ or PointM",
                })
            }
        };
        out.extend(build_station(
            &map,
            f.attrs.clone(),
            Some((v.x, v.y, v.z)),
            SourceRef::feature(path, f.index),
            f.index,
            &mut report,
        )?);
    }
    Ok((out, report))
}
