//! `georibbon info FILE`: what a GOCAD, Shapefile or DEM file holds.

use std::path::PathBuf;

use anyhow::{bail, Result};

use super::{gis_info, gocad_info, ogr_info};

/// Arguments of `georibbon info`.
#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    /// A GOCAD ASCII file (.ts .pl .vs ...), a Shapefile (.shp), a DEM (.asc .tif), a CRS
    /// file (.prj), or with the gdal feature an OGR vector source (.gpkg .geojson .gdb ...:
    /// its layers).
    pub file: PathBuf,
}

/// Run `georibbon info`.
pub fn run(a: &InfoArgs) -> Result<()> {
    let ext = a
        .file
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let text = match ext.as_str() {
        "ts" | "pl" | "vs" | "gp" | "so" | "wl" | "gocad" => gocad_info::describe(&a.file)?,
        "shp" | "asc" | "tif" | "tiff" | "prj" => gis_info::describe(&a.file)?,
        _ if georibbon::gis::is_ogr_source(&a.file) => ogr_info::describe(&a.file)?,
        _ => bail!(
            "{}: unknown kind of file (expected a GOCAD .ts/.pl/.vs, a Shapefile .shp, a DEM .asc/.tif, or a .prj)",
            a.file.display()
        ),
    };
    print!("{text}");
    if !text.ends_with('\n') {
        println!();
    }
    Ok(())
}
