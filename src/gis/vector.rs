//! Vector inputs by extension: Shapefiles natively, every other vector source through
//! OGR when built with the `gdal` feature (a clear error naming the file without it),
//! and the CRS of a vector input wherever it is stored (`.prj` or the layer's SRS).

use std::path::Path;

use super::crs::Crs;
use super::error::GisError;
use super::shp::{Trace, TraceOptions};
use super::station::{Station, StationOptions, StationReport};

/// Extensions read through OGR (compared case-insensitively). A `.gdb` File Geodatabase
/// is a directory.
pub const OGR_EXTENSIONS: &[&str] = &[
    "gpkg", "geojson", "json", "geojsonl", "geojsons", "gdb", "kml", "kmz", "fgb", "sqlite", "gml",
    "gpx", "tab", "mif", "gmt",
];

fn ext(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Whether `path` is read through OGR (its extension is one of [`OGR_EXTENSIONS`]).
pub fn is_ogr_source(path: &Path) -> bool {
    OGR_EXTENSIONS.contains(&ext(path).as_str())
}

/// A one-layer file (Shapefile, CSV): `layer`, if given, must be its stem.
fn check_single_layer(path: &Path, layer: Option<&str>) -> Result<(), GisError> {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    match layer {
        Some(l) if !l.eq_ignore_ascii_case(&stem) => Err(GisError::Layer {
            path: path.to_path_buf(),
            layer: Some(l.to_string()),
            available: vec![stem],
        }),
        _ => Ok(()),
    }
}

#[cfg(not(feature = "gdal"))]
fn needs_gdal(path: &Path) -> GisError {
    GisError::NeedsGdal {
        path: path.to_path_buf(),
        what: format!("a .{} vector source", ext(path)),
    }
}

/// Read map traces from a Shapefile ([`super::read_traces`]) or, with the `gdal`
/// feature, from one layer of any OGR source ([`super::read_traces_ogr`]: GeoPackage,
/// GeoJSON, File Geodatabase, ...). [`TraceOptions::layer`] chooses the layer of a
/// multi-layer source; for a Shapefile it may only be the file's stem.
pub fn read_traces_from(path: &Path, opts: &TraceOptions) -> Result<Vec<Trace>, GisError> {
    let layer = opts.layer.as_deref();
    if is_ogr_source(path) {
        #[cfg(feature = "gdal")]
        return super::ogr::read_traces_ogr(path, opts);
        #[cfg(not(feature = "gdal"))]
        return Err(needs_gdal(path));
    }
    let found = match ext(path).as_str() {
        "csv" | "tsv" | "txt" => Some("CSV table"),
        "asc" | "tif" | "tiff" => Some("raster"),
        "ts" | "pl" | "vs" | "gp" => Some("GOCAD object file"),
        _ => None,
    };
    if let Some(found) = found {
        return Err(GisError::WrongFileKind {
            path: path.to_path_buf(),
            found,
            role: "traces",
            expected: "a line or polygon Shapefile (.shp; with the gdal feature also a \
                       GeoPackage, GeoJSON or other OGR layer)",
        });
    }
    check_single_layer(path, layer)?;
    super::read_traces(path, opts)
}

/// Read stations from a Point Shapefile (`.shp`), an OGR source (with the `gdal`
/// feature, see [`OGR_EXTENSIONS`]) or otherwise a CSV file, with
/// [`StationOptions::layer`] as in [`read_traces_from`].
pub fn read_stations_from(
    path: &Path,
    opts: &StationOptions,
) -> Result<(Vec<Station>, StationReport), GisError> {
    let layer = opts.layer.as_deref();
    if is_ogr_source(path) {
        #[cfg(feature = "gdal")]
        return super::ogr::read_stations_ogr(path, opts);
        #[cfg(not(feature = "gdal"))]
        return Err(needs_gdal(path));
    }
    check_single_layer(path, layer)?;
    super::read_stations(path, opts)
}

/// The CRS of a vector input: the `.prj` beside a Shapefile or CSV file
/// ([`Crs::beside`]), the layer's spatial reference for an OGR source (with the `gdal`
/// feature; without it, the [`GisError::NeedsGdal`] error). `None` when there is none.
pub fn vector_crs(path: &Path, layer: Option<&str>) -> Result<Option<Crs>, GisError> {
    if is_ogr_source(path) {
        #[cfg(feature = "gdal")]
        return super::ogr::layer_crs(path, layer);
        #[cfg(not(feature = "gdal"))]
        return Err(needs_gdal(path));
    }
    check_single_layer(path, layer)?;
    Crs::beside(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vector_ogr_extensions_case_insensitive_and_shp_native() {
        for p in ["a.gpkg", "b.GeoJSON", "c.gdb", "d.KML", "e.fgb"] {
            assert!(is_ogr_source(Path::new(p)), "{p}");
        }
        for p in ["a.shp", "b.csv", "c", "d.txt"] {
            assert!(!is_ogr_source(Path::new(p)), "{p}");
        }
    }

    #[test]
    fn vector_layer_of_a_shapefile_must_be_its_stem() {
        let p = Path::new("/nowhere/faults.shp");
        assert!(check_single_layer(p, None).is_ok());
        assert!(check_single_layer(p, Some("FAULTS")).is_ok());
        let e = check_single_layer(p, Some("contacts"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("no layer \"contacts\"") && e.contains("faults.shp") && e.contains("faults"),
            "{e}"
        );
    }

    #[cfg(not(feature = "gdal"))]
    #[test]
    fn vector_ogr_source_without_feature_names_file_and_feature() {
        let p = Path::new("/nowhere/traces.gpkg");
        let e = read_traces_from(p, &TraceOptions::new())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("traces.gpkg") && e.contains("cargo build --features gdal"),
            "{e}"
        );
        let e = read_stations_from(p, &StationOptions::new().with_layer("x"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("built without the gdal feature"), "{e}");
        for dem in [
            "/nowhere/dem.vrt",
            "/nowhere/DEM.IMG",
            "/nowhere/n45e006.hgt",
        ] {
            let e = crate::gis::Dem::read_path(Path::new(dem))
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(dem) && e.contains("cargo build --features gdal"),
                "{e}"
            );
        }
    }
}
