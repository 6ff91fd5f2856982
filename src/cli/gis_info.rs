//! What `georibbon info FILE` prints for a Shapefile or a DEM.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context as _;
use georibbon::gis::{shapefile_summary, Crs, Dem};

use super::numfmt::num;

fn crs_line(crs: Option<&Crs>, epsg: Option<u32>) -> String {
    match (crs, epsg) {
        (Some(c), _) => {
            let c = Crs {
                epsg: c.epsg.or(epsg),
                ..c.clone()
            };
            c.label()
        }
        (None, Some(e)) => match Crs::from_epsg(e) {
            Ok(c) => c.label(),
            Err(_) => format!("EPSG:{e}"),
        },
        (None, None) => "none (no .prj)".to_string(),
    }
}

/// Describe a Shapefile (`.shp`), a DEM (`.asc`, `.tif`, `.tiff`) or a `.prj`: kind,
/// counts, extent, CRS (with the EPSG code identified by its parameters), and the DBF fields with their types or the DEM's grid and nodata.
pub fn describe(path: &Path) -> anyhow::Result<String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let mut s = String::new();
    match ext.as_str() {
        "shp" => {
            let i =
                shapefile_summary(path).with_context(|| format!("reading {}", path.display()))?;
            let _ = writeln!(s, "{}: Shapefile, {}", path.display(), i.shape_type);
            let _ = writeln!(
                s,
                "  features: {}  parts: {}  vertices: {}",
                i.features, i.parts, i.vertices
            );
            let [x0, y0, x1, y1] = i.extent;
            let _ = writeln!(
                s,
                "  extent:   x {} .. {}, y {} .. {}",
                num(x0, 3),
                num(x1, 3),
                num(y0, 3),
                num(y1, 3)
            );
            if let Some([z0, z1]) = i.z_range {
                let _ = writeln!(s, "  z range:  {} .. {}", num(z0, 3), num(z1, 3));
            }
            let _ = writeln!(s, "  CRS:      {}", crs_line(i.crs.as_ref(), None));
            let _ = writeln!(s, "  fields ({}):", i.fields.len());
            for f in &i.fields {
                let _ = writeln!(s, "    {:<11} {} ({})", f.name, f.kind, f.length);
            }
        }
        "asc" | "tif" | "tiff" => {
            let d = Dem::read_path(path).with_context(|| format!("reading {}", path.display()))?;
            let kind = if ext == "asc" {
                "ESRI ASCII grid"
            } else {
                "GeoTIFF"
            };
            let _ = writeln!(s, "{}: DEM ({kind})", path.display());
            let _ = writeln!(s, "  size:      {} columns x {} rows", d.ncols, d.nrows);
            let (dx, dy) = d.cell_size();
            let _ = writeln!(s, "  cell size: {} x {}", num(dx, 6), num(dy, 6));
            let e = d.extent();
            let _ = writeln!(
                s,
                "  extent:    x {} .. {}, y {} .. {}",
                num(e.xmin, 3),
                num(e.xmax, 3),
                num(e.ymin, 3),
                num(e.ymax, 3)
            );
            match d.nodata {
                Some(nd) => {
                    let _ = writeln!(
                        s,
                        "  nodata:    {} ({} of {} cells)",
                        num(nd, 3),
                        d.nodata_count(),
                        d.data.len()
                    );
                }
                None => {
                    let _ = writeln!(s, "  nodata:    none ({} NaN cells)", d.nodata_count());
                }
            }
            match d.z_range() {
                Some((lo, hi)) => {
                    let _ = writeln!(s, "  z range:   {} .. {}", num(lo, 3), num(hi, 3));
                }
                None => {
                    let _ = writeln!(s, "  z range:   none (every cell is nodata)");
                }
            }
            let crs = d.crs_wkt.as_deref().map(Crs::from_wkt);
            let _ = writeln!(s, "  CRS:       {}", crs_line(crs.as_ref(), d.epsg));
        }
        "prj" => {
            let c = Crs::read_prj_strict(path)?;
            let _ = writeln!(s, "{}: CRS (.prj)", path.display());
            let _ = writeln!(s, "  CRS:      {}", c.label());
            if let Some(d) = &c.definition {
                let kind = if c.is_geographic() {
                    "geographic"
                } else {
                    "projected"
                };
                let _ = writeln!(s, "  kind:     {kind}");
                let _ = writeln!(s, "  PROJ:     {}", d.proj4());
            }
        }
        _ => anyhow::bail!(
            "{}: not a Shapefile, DEM or .prj (expected .shp, .asc, .tif, .tiff or .prj)",
            path.display()
        ),
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn describe_dem_and_shapefile() {
        let dir = tempfile::tempdir().unwrap();
        let t = georibbon::gis::GeoTransform {
            x0: 10.0,
            y0: 20.0,
            dx: 2.0,
            dy: -2.0,
        };
        let d = Dem::new(2, 2, t, vec![1.0, -9999.0, 3.0, 4.0])
            .unwrap()
            .with_nodata(Some(-9999.0))
            .with_epsg(Some(32611));
        let p = dir.path().join("d.tif");
        d.write_geotiff(&p).unwrap();
        let out = describe(&p).unwrap();
        for want in [
            "GeoTIFF",
            "2 columns x 2 rows",
            "cell size: 2 x 2",
            "x 10 .. 14, y 16 .. 20",
            "-9999 (1 of 4 cells)",
            "1 .. 4",
            "EPSG:32611",
        ] {
            assert!(out.contains(want), "missing {want:?} in\n{out}");
        }
        let tr = georibbon::gis::Trace {
            id: "a".into(),
            feature: 0,
            part: 0,
            attrs: vec![(
                "kind".into(),
                georibbon::gis::AttrValue::Text("fault".into()),
            )],
            line: geo::LineString::from(vec![(0.0, 0.0), (3.0, 4.0), (5.0, 1.0)]),
            z: None,
        };
        let p = dir.path().join("t.shp");
        georibbon::gis::write_traces(&p, &[tr.clone(), tr], None).unwrap();
        let out = describe(&p).unwrap();
        for want in [
            "Polyline",
            "features: 2  parts: 2  vertices: 6",
            "x 0 .. 5, y 0 .. 4",
            "none (no .prj)",
            "fields (2)",
            "kind",
            "Character",
        ] {
            assert!(out.contains(want), "missing {want:?} in\n{out}");
        }
        assert!(describe(&dir.path().join("x.txt")).is_err());
    }
}
