//! GIS inputs: map traces and strike/dip stations from Shapefiles and CSV, DEMs from ESRI
//! ASCII grids and GeoTIFF, CRSs (`.prj`, GeoKeys, `EPSG:n`) and their transformation, draping lines on a DEM and tying stations to
//! draped traces.
//!
//! Conventions: coordinates are `f64`, x = east, y = north, z = up, in the units of the
//! input files, or of the model CRS once reprojected ([`Transform`]). Feature indices are 0-based (as in QGIS and GDAL
//! for Shapefiles); CSV line numbers are 1-based with the header on line 1.
//!
//! The file formats and field-name conventions are specified in `formats/stations.md`
//! and `formats/dem.md`.

mod attr;
mod crs;
mod csv;
pub mod dem;
mod drape;
mod error;
mod shp;
mod station;
mod tie;
mod transform;

pub use attr::AttrValue;
pub use crs::{
    AxisOrder, Crs, CrsDef, CrsError, CrsKind, Ellipsoid, Projection, TOL_ANGLE_DEG,
    TOL_ELLIPSOID_REL, TOL_FALSE_EN_M, TOL_SCALE, TOL_TOWGS84, TOL_UNIT_REL,
};
pub use csv::{read_points_csv, read_stations_csv, write_stations_csv};
pub use dem::{Dem, GeoTransform, SampleError};
pub use drape::{
    drape, drape_point, DrapeError, DrapeOptions, InvalidPointPolicy, LinePosition, Spacing,
};
pub use error::{GisError, Location, SourceRef};
pub use shp::{
    read_stations_shp, read_traces, shapefile_summary, write_stations_shp, write_traces,
    FieldSummary, ShapefileSummary, Trace, TraceOptions,
};
pub use station::{Station, StationOptions};
pub use tie::{tie, Tie, TieOptions};
pub use transform::Transform;
