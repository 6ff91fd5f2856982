//! Vector sources read through OGR (the `gdal` feature): GeoPackage, GeoJSON, File
//! Geodatabase, KML, FlatGeobuf, SpatiaLite, GML, ... as traces or stations, one layer
//! at a time, with the same rules as the Shapefile readers (the trace id and part rules
//! of [`super::read_traces`], the field rules of [`super::StationOptions`]).
//!
//! Feature numbers are the features' 0-based positions in the layer (not their FIDs,
//! which start at 1 in a GeoPackage), printed 1-based in messages as for a Shapefile:
//! "feature 1" is the first row of the attribute table. In messages the source is named
//! `file|layername=NAME` (the GDAL/QGIS notation) when it has several layers or a
//! layer was chosen.

use std::path::{Path, PathBuf};

use gdal::vector::{
    geometry_type_flatten, geometry_type_has_z, FieldValue, Geometry, LayerAccess,
    OGRwkbGeometryType as Wkb,
};
use gdal::{Dataset, DatasetOptions, GdalOpenFlags};

use super::attr::AttrValue;
use super::crs::Crs;
use super::error::{GisError, IoContext, SourceRef};
use super::shp::{push_feature_traces, trace_id_column, PartPoints, Record, Trace, TraceOptions};
use super::station::{build_station, FieldMap, Station, StationOptions, StationReport};

/// A GDAL error as a [`GisError::Gdal`] naming `path`.
pub(crate) fn gdal_err(path: &Path) -> impl Fn(gdal::errors::GdalError) -> GisError + '_ {
    move |e| GisError::Gdal {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// An open vector dataset with the chosen layer.
struct Source {
    ds: Dataset,
    index: usize,
    /// The path for messages (`file|layername=NAME` when the layer had to be told apart).
    label: PathBuf,
}

/// Open `path` read-only as a vector dataset.
fn open_dataset(path: &Path) -> Result<Dataset, GisError> {
    // A missing file is an I/O error like everywhere else, not GDAL's "not recognized".
    std::fs::metadata(path).at(path)?;
    Dataset::open_ex(
        path,
        DatasetOptions {
            open_flags: GdalOpenFlags::GDAL_OF_VECTOR | GdalOpenFlags::GDAL_OF_READONLY,
            ..Default::default()
        },
    )
    .map_err(gdal_err(path))
}

/// What one layer of an OGR source holds, for `georibbon info`.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerSummary {
    /// The layer name.
    pub name: String,
    /// The declared geometry type (`Line String`, `3D Point`, `Unknown (any)`, ...), as
    /// GDAL names it.
    pub geometry: String,
    /// The number of features.
    pub features: u64,
    /// The fields in order, with their OGR types (`String`, `Real`, `Integer`, ...).
    pub fields: Vec<(String, String)>,
    /// The layer's CRS, if it has one.
    pub crs: Option<Crs>,
}

/// The driver (`GPKG`, `GeoJSON`, `OpenFileGDB`, ...) and every layer of an OGR source.
pub fn vector_summary(path: &Path) -> Result<(String, Vec<LayerSummary>), GisError> {
    use gdal::vector::{field_type_to_name, geometry_type_to_name};
    let ds = open_dataset(path)?;
    let mut out = Vec::new();
    for l in ds.layers() {
        let geometry = l
            .defn()
            .geom_fields()
            .next()
            .map(|g| geometry_type_to_name(g.field_type()))
            .unwrap_or_else(|| "none".into());
        let fields = l
            .defn()
            .fields()
            .map(|f| (f.name(), field_type_to_name(f.field_type())))
            .collect();
        let crs = match l.spatial_ref() {
            Some(srs) => Some(Crs::from_wkt(&srs.to_wkt().map_err(gdal_err(path))?)),
            None => None,
        };
        out.push(LayerSummary {
            name: l.name(),
            geometry,
            features: l.feature_count(),
            fields,
            crs,
        });
    }
    Ok((ds.driver().short_name(), out))
}

/// The names of the vector layers of `path`, in the source's order.
pub fn layer_names(path: &Path) -> Result<Vec<String>, GisError> {
    let ds = open_dataset(path)?;
    Ok(ds.layers().map(|l| l.name()).collect())
}

/// Open `path` and choose the layer: `layer` (exact name, else the only case-insensitive
/// match), or the only layer when `None`.
fn open(path: &Path, layer: Option<&str>) -> Result<Source, GisError> {
    let ds = open_dataset(path)?;
    let names: Vec<String> = ds.layers().map(|l| l.name()).collect();
    if names.is_empty() {
        return Err(GisError::Layer {
            path: path.to_path_buf(),
            layer: layer.map(str::to_string),
            available: names,
        });
    }
    let index = match layer {
        Some(want) => names.iter().position(|n| n == want).or_else(|| {
            let ci: Vec<usize> = (0..names.len())
                .filter(|&i| names[i].eq_ignore_ascii_case(want))
                .collect();
            (ci.len() == 1).then(|| ci[0])
        }),
        None => (names.len() == 1).then_some(0),
    }
    .ok_or_else(|| GisError::Layer {
        path: path.to_path_buf(),
        layer: layer.map(str::to_string),
        available: names.clone(),
    })?;
    let label = if names.len() > 1 || layer.is_some() {
        PathBuf::from(format!("{}|layername={}", path.display(), names[index]))
    } else {
        path.to_path_buf()
    };
    Ok(Source { ds, index, label })
}

fn to_attr(v: Option<FieldValue>) -> AttrValue {
    let join = |v: Vec<String>| AttrValue::Text(v.join(","));
    match v {
        None => AttrValue::Null,
        Some(FieldValue::IntegerValue(i)) => AttrValue::Number(i as f64),
        Some(FieldValue::Integer64Value(i)) => AttrValue::Number(i as f64),
        Some(FieldValue::RealValue(x)) => AttrValue::Number(x),
        Some(FieldValue::StringValue(s)) => AttrValue::Text(s),
        Some(FieldValue::DateValue(d)) => AttrValue::Date(d.to_string()),
        Some(FieldValue::DateTimeValue(t)) => AttrValue::Text(t.to_string()),
        Some(FieldValue::IntegerListValue(v)) => join(v.iter().map(i32::to_string).collect()),
        Some(FieldValue::Integer64ListValue(v)) => join(v.iter().map(i64::to_string).collect()),
        Some(FieldValue::RealListValue(v)) => join(v.iter().map(f64::to_string).collect()),
        Some(FieldValue::StringListValue(v)) => join(v),
    }
}

/// One OGR feature: its number, record (every field of the layer, in order; fields of a
/// type OGR cannot hand over, such as binary, are null) and geometry.
struct Feat {
    number: usize,
    attrs: Record,
    geometry: Option<Geometry>,
}

/// The layer's field names and every feature.
fn read_features(src: &Source) -> Result<(Vec<String>, Vec<Feat>), GisError> {
    let mut layer = src.ds.layer(src.index).map_err(gdal_err(&src.label))?;
    let fields: Vec<String> = layer.defn().fields().map(|f| f.name()).collect();
    let mut out = Vec::new();
    for (i, f) in layer.features().enumerate() {
        let attrs = fields
            .iter()
            .enumerate()
            .map(|(j, n)| (n.clone(), to_attr(f.field(j).ok().flatten())))
            .collect();
        out.push(Feat {
            // The position in the layer (0-based, printed 1-based), not the FID: a
            // GeoPackage's FIDs start at 1, a GeoJSON's at 0; the position is the row a
            // user counts in QGIS's attribute table, as for a Shapefile.
            number: i,
            attrs,
            // gdal 0.19 hands a null geometry over as a geometry with a null handle, on
            // which GDAL reports "empty" and refuses to export: tell it from an empty one.
            geometry: f
                .geometry()
                .filter(|g| !(g.is_empty() && g.wkt().is_err()))
                .cloned(),
        });
    }
    if out.is_empty() {
        return Err(GisError::NoFeatures {
            path: src.label.clone(),
        });
    }
    Ok((fields, out))
}

fn null_geometry(path: &Path, feature: usize) -> GisError {
    GisError::BadGeometry {
        path: path.to_path_buf(),
        feature,
        part: None,
        reason: "has no geometry (null geometry)".into(),
    }
}

fn points(g: &Geometry, has_z: bool) -> PartPoints {
    let mut v = Vec::new();
    g.get_points(&mut v);
    v.into_iter()
        .map(|(x, y, z)| (x, y, has_z.then_some(z)))
        .collect()
}

/// The parts of a (Multi)LineString, or the rings of a (Multi)Polygon, and whether it has z.
fn trace_parts(
    path: &Path,
    feature: usize,
    g: &Geometry,
    opts: &TraceOptions,
) -> Result<(Vec<PartPoints>, bool), GisError> {
    let ty = g.geometry_type();
    let has_z = geometry_type_has_z(ty);
    let subs = |g: &Geometry| -> Vec<PartPoints> {
        (0..g.geometry_count())
            .map(|i| points(&g.get_geometry(i), has_z))
            .collect()
    };
    let parts = match geometry_type_flatten(ty) {
        Wkb::wkbLineString => vec![points(g, has_z)],
        Wkb::wkbMultiLineString => subs(g),
        Wkb::wkbPolygon if opts.polygon_rings => subs(g),
        Wkb::wkbMultiPolygon if opts.polygon_rings => (0..g.geometry_count())
            .flat_map(|i| subs(&g.get_geometry(i)))
            .collect(),
        _ => {
            return Err(GisError::UnsupportedShape {
                path: path.to_path_buf(),
                feature: Some(feature),
                found: g.geometry_name(),
                expected: "LineString or MultiLineString, 2D or 3D (or Polygon rings)",
            })
        }
    };
    Ok((parts, has_z))
}

/// Read the map traces of one layer of an OGR vector source: LineString and
/// MultiLineString features (2D or 3D; Polygon and MultiPolygon rings as closed traces
/// unless [`TraceOptions::polygon_rings`] is off), one [`Trace`] per part, ids and
/// attributes as [`super::read_traces`] makes them. [`TraceOptions::layer`] chooses the
/// layer (`None`: the only one; a source with several is an error listing them).
///
/// Errors name the source (and layer) and the feature: a missing layer, a feature of
/// another geometry type, a null geometry, a layer with no features.
pub fn read_traces_ogr(path: &Path, opts: &TraceOptions) -> Result<Vec<Trace>, GisError> {
    let src = open(path, opts.layer.as_deref())?;
    let p = src.label.as_path();
    let (fields, feats) = read_features(&src)?;
    let id_col = trace_id_column(p, &fields, opts)?;
    let mut out = Vec::new();
    for f in feats {
        let g = f
            .geometry
            .as_ref()
            .ok_or_else(|| null_geometry(p, f.number))?;
        let (parts, has_z) = trace_parts(p, f.number, g, opts)?;
        push_feature_traces(
            p,
            f.number,
            parts,
            has_z,
            f.attrs,
            id_col.as_deref(),
            &mut out,
        )?;
    }
    Ok(out)
}

/// Read strike/dip stations from one layer of an OGR vector source: Point features
/// (2D or 3D; a MultiPoint of exactly one point is taken as that point), fields as
/// [`StationOptions`] says (the same resolution as [`super::read_stations_shp`]).
/// [`StationOptions::layer`] chooses the layer as in [`read_traces_ogr`].
pub fn read_stations_ogr(
    path: &Path,
    opts: &StationOptions,
) -> Result<(Vec<Station>, StationReport), GisError> {
    let src = open(path, opts.layer.as_deref())?;
    let p = src.label.as_path();
    let (fields, feats) = read_features(&src)?;
    let map = FieldMap::resolve(p, &fields, opts, false)?;
    let mut report = StationReport::default();
    let mut out = Vec::new();
    for f in feats {
        let feature = f.number;
        let g = f
            .geometry
            .as_ref()
            .ok_or_else(|| null_geometry(p, feature))?;
        let ty = g.geometry_type();
        let has_z = geometry_type_has_z(ty);
        let point = match geometry_type_flatten(ty) {
            Wkb::wkbPoint if g.point_count() == 1 => Some(g.get_point(0)),
            Wkb::wkbMultiPoint if g.geometry_count() == 1 => {
                let q = g.get_geometry(0);
                (q.point_count() == 1).then(|| q.get_point(0))
            }
            _ => None,
        };
        let Some((x, y, z)) = point else {
            return Err(if g.is_empty() {
                GisError::BadGeometry {
                    path: p.to_path_buf(),
                    feature,
                    part: None,
                    reason: "has an empty geometry".into(),
                }
            } else {
                GisError::UnsupportedShape {
                    path: p.to_path_buf(),
                    feature: Some(feature),
                    found: g.geometry_name(),
                    expected: "Point, 2D or 3D (or a MultiPoint of one point)",
                }
            });
        };
        let z = has_z.then_some(z);
        if !x.is_finite() || !y.is_finite() || z.is_some_and(|z: f64| !z.is_finite()) {
            return Err(GisError::BadGeometry {
                path: p.to_path_buf(),
                feature,
                part: None,
                reason: format!("has a non-finite coordinate ({x}, {y}, {z:?})"),
            });
        }
        out.extend(build_station(
            &map,
            f.attrs,
            Some((x, y, z)),
            SourceRef::feature(p, feature),
            feature,
            &mut report,
        )?);
    }
    Ok((out, report))
}

/// The CRS of one layer of an OGR source (its spatial reference as WKT), `None` when it
/// has none.
pub fn layer_crs(path: &Path, layer: Option<&str>) -> Result<Option<Crs>, GisError> {
    let src = open(path, layer)?;
    let l = src.ds.layer(src.index).map_err(gdal_err(&src.label))?;
    let Some(srs) = l.spatial_ref() else {
        return Ok(None);
    };
    let wkt = srs.to_wkt().map_err(gdal_err(&src.label))?;
    Ok(Some(Crs::from_wkt(&wkt)))
}
