//! GIS inputs: map traces and strike/dip stations from Shapefiles and CSV, DEMs from ESRI
//! ASCII grids and GeoTIFF, `.prj` CRS text, draping lines on a DEM and tying stations to
//! draped traces.
//!
//! Conventions: coordinates are `f64`, x = east, y = north, z = up, in the units of the
//! input files (no reprojection yet). Feature indices are 0-based (as in QGIS and GDAL
//! for Shapefiles); CSV line numbers are 1-based, counted from the file's first line
//! whatever its line endings.
//!
//! One reader per format: [`read_shapefile`] (all Shapefile uses), [`CsvTable`] (all
//! CSV uses), [`Dem::read_path`]. The readers take streams too (errors then name
//! `(file unknown)`); the path forms attach the file with [`GisError::in_file`].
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
mod shp_read;
mod station;
mod tie;

pub use attr::{numeric_columns, AttrValue, NumericColumn, NumericColumns, PROPERTY_NO_DATA};
pub use crs::Crs;
pub use csv::{
    read_points_csv, read_points_csv_from, read_stations_csv, read_stations_csv_from,
    write_stations_csv, CsvOptions, CsvRow, CsvTable,
};
pub use dem::{Dem, DemLimits, GeoTransform, SampleError};
pub use drape::{
    drape, drape_point, DrapeError, DrapeOptions, InvalidPointPolicy, LinePosition, Spacing,
};
pub use error::{GisError, Location, SourceRef};
pub use shp::{
    shapefile_summary, write_stations_shp, write_traces, FieldSummary, ShapefileSummary, Trace,
    TraceOptions,
};
pub use shp_read::{
    read_shapefile, read_shapefile_from, read_stations_shp, read_traces, stations_from_table,
    traces_from_table, Feature, Geometry, ShapeTable, Vertex,
};
pub use station::{Station, StationOptions};
pub use tie::{tie, Tie, TieOptions};
