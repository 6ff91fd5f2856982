//! DEMs read through GDAL (the `gdal` feature): band 1 of any raster GDAL opens, its
//! geotransform (north-up only; a south-up or east-to-west grid is flipped into the
//! north-up layout, a rotated or sheared one refused), nodata, scale/offset and CRS.

use std::path::Path;

use gdal::{Dataset, DatasetOptions, GdalOpenFlags};

use super::{Dem, GeoTransform};
use crate::gis::error::{GisError, IoContext};

fn gdal_err(path: &Path) -> impl Fn(gdal::errors::GdalError) -> GisError + '_ {
    move |e| GisError::Gdal {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn bad(path: &Path, message: String) -> GisError {
    GisError::Dem {
        path: path.to_path_buf(),
        line: None,
        message,
    }
}

/// Read band 1 of a raster through GDAL.
///
/// Cells keep their values with the band's nodata value in [`Dem::nodata`], as the
/// native readers do; when the band has a scale or offset, the values are scaled
/// (`raw * scale + offset`) and nodata cells become NaN. The CRS is GDAL's WKT of the
/// dataset's spatial reference, the EPSG code its authority code when the authority is
/// EPSG.
pub(super) fn read(path: &Path) -> Result<Dem, GisError> {
    std::fs::metadata(path).at(path)?;
    let ds = Dataset::open_ex(
        path,
        DatasetOptions {
            open_flags: GdalOpenFlags::GDAL_OF_RASTER | GdalOpenFlags::GDAL_OF_READONLY,
            ..Default::default()
        },
    )
    .map_err(gdal_err(path))?;
    if ds.raster_count() == 0 {
        return Err(bad(path, "has no raster band".into()));
    }
    let gt = ds.geo_transform().map_err(|e| {
        bad(
            path,
            format!("has no geotransform (the raster is not georeferenced): {e}"),
        )
    })?;
    let [mut x0, mut dx, rx, mut y0, ry, mut dy] = gt;
    if rx != 0.0 || ry != 0.0 {
        return Err(GisError::Unsupported {
            path: path.to_path_buf(),
            message: format!(
                "rotated or sheared geotransform {gt:?} (row/column rotation terms {rx}, {ry}); \
                 georibbon needs a north-up grid: warp it first (gdalwarp)"
            ),
        });
    }
    let (w, h) = ds.raster_size();
    let band = ds.rasterband(1).map_err(gdal_err(path))?;
    let buf = band
        .read_as::<f64>((0, 0), (w, h), (w, h), None)
        .map_err(gdal_err(path))?;
    let (_, mut data) = buf.into_shape_and_vec();
    let mut nodata = band.no_data_value();
    let scale = band.scale().unwrap_or(1.0);
    let offset = band.offset().unwrap_or(0.0);
    if scale != 1.0 || offset != 0.0 {
        for v in &mut data {
            *v = if v.is_nan() || nodata == Some(*v) {
                f64::NAN
            } else {
                *v * scale + offset
            };
        }
        nodata = None;
    }
    if dy > 0.0 && w > 0 {
        // South-up: row 0 is the southernmost; reverse the rows.
        let rows: Vec<&[f64]> = data.chunks(w).rev().collect();
        data = rows.concat();
        y0 += h as f64 * dy;
        dy = -dy;
    }
    if dx < 0.0 && w > 0 {
        for row in data.chunks_mut(w) {
            row.reverse();
        }
        x0 += w as f64 * dx;
        dx = -dx;
    }
    let t = GeoTransform { x0, y0, dx, dy };
    let dem = Dem::new(w, h, t, data)
        .map_err(|e| bad(path, e.to_string()))?
        .with_nodata(nodata);
    Ok(match ds.spatial_ref() {
        Ok(srs) => {
            let epsg = srs
                .auth_name()
                .filter(|a| a.eq_ignore_ascii_case("EPSG"))
                .and_then(|_| srs.auth_code().ok())
                .and_then(|c| u32::try_from(c).ok());
            let wkt = srs.to_wkt().map_err(gdal_err(path))?;
            dem.with_epsg(epsg).with_crs_wkt(Some(wkt))
        }
        Err(_) => dem,
    })
}
