//! Write the demo data set from the analytic demo model (`georibbon::demo`).
//!
//! ```text
//! cargo run --release --example make_demo            # writes testdata/demo/
//! cargo run --release --example make_demo -- DIR     # writes DIR/
//! ```
//!
//! Output: `dem.asc` + `dem.prj`, `dem.tif` (float32 GeoTIFF), `traces.shp/.shx/.dbf/.prj`
//! (Polyline: three contacts and a fault; fields `name`, `kind` and `horizon`, the
//! horizon's name for every part of a contact, `fault` for the fault),
//! `stations.shp/.shx/.dbf/.prj` and `stations.csv` (+ `.prj`) with the same stations,
//! `depth_line.csv` (x, y, z: the true trough of `top_A`'s syncline, the skeleton's
//! depth line), and `map.svg`, a picture of the map.
//! Everything is deterministic (fixed seed).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use georibbon::demo::{DemoModel, DemoStation, DemoTrace, Grid, HORIZON_NAMES};
use georibbon::gis::{self, AttrValue, Dem, GeoTransform, Location, SourceRef, Station, Trace};

/// WGS 84 / UTM zone 11N (EPSG:32611), ESRI-style WKT as GIS packages write in `.prj`.
const PRJ: &str = "PROJCS[\"WGS_1984_UTM_Zone_11N\",GEOGCS[\"GCS_WGS_1984\",DATUM[\"D_WGS_1984\",SPHEROID[\"WGS_1984\",6378137.0,298.257223563]],PRIMEM[\"Greenwich\",0.0],UNIT[\"Degree\",0.0174532925199433]],PROJECTION[\"Transverse_Mercator\"],PARAMETER[\"False_Easting\",500000.0],PARAMETER[\"False_Northing\",0.0],PARAMETER[\"Central_Meridian\",-117.0],PARAMETER[\"Scale_Factor\",0.9996],PARAMETER[\"Latitude_Of_Origin\",0.0],UNIT[\"Meter\",1.0]]";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("testdata/demo"));
    std::fs::create_dir_all(&out)?;
    let model = DemoModel::default();
    let grid = model.dem();
    let transform = GeoTransform {
        x0: grid.x0,
        y0: grid.ytop,
        dx: grid.cell,
        dy: -grid.cell,
    };
    let dem = Dem::new(grid.ncols, grid.nrows, transform, grid.values.clone())?
        .with_crs_wkt(Some(PRJ.to_string()))
        .with_epsg(Some(32611));
    dem.write_asc(&out.join("dem.asc"))?;
    dem.write_geotiff_with(&out.join("dem.tif"), gis::dem::TiffSampleType::F32)?;

    let demo_traces = model.traces(&grid);
    let traces: Vec<Trace> = demo_traces
        .iter()
        .enumerate()
        .map(|(i, t)| Trace {
            id: t.name.clone(),
            feature: i,
            part: 0,
            attrs: vec![
                ("name".into(), AttrValue::Text(t.name.clone())),
                ("kind".into(), AttrValue::Text(t.kind.clone())),
                (
                    "horizon".into(),
                    AttrValue::Text(match t.horizon {
                        Some(h) => HORIZON_NAMES[h].to_string(),
                        None => "fault".to_string(),
                    }),
                ),
            ],
            line: geo::LineString::from(t.points.clone()),
            z: None,
        })
        .collect();
    gis::write_traces(&out.join("traces.shp"), &traces, Some(PRJ))?;

    let demo_stations = model.stations(&grid, &demo_traces);
    let csv_path = out.join("stations.csv");
    let stations: Vec<Station> = demo_stations
        .iter()
        .enumerate()
        .map(|(i, s)| Station {
            id: s.id.clone(),
            x: s.x,
            y: s.y,
            z: None,
            dip_deg: s.dip,
            dip_direction_deg: s.dip_direction,
            overturned: s.overturned,
            attrs: vec![("near".into(), AttrValue::Text(s.near.clone()))],
            source: SourceRef {
                path: csv_path.clone(),
                location: Location::Index(i),
            },
        })
        .collect();
    gis::write_stations_csv(&csv_path, &stations, Some(PRJ))?;
    gis::write_stations_shp(&out.join("stations.shp"), &stations, Some(PRJ))?;
    // The skeleton's depth line: the true trough, a point every 250 m of northing.
    let mut csv = String::from("x,y,z\n");
    for p in model.depth_line(21) {
        let _ = writeln!(csv, "{:.3},{:.3},{:.3}", p.x, p.y, p.z);
    }
    std::fs::write(out.join("depth_line.csv"), csv)?;
    std::fs::write(
        out.join("map.svg"),
        map_svg(&grid, &demo_traces, &demo_stations),
    )?;
    println!(
        "wrote {}: DEM {}x{} cells of {} m, {} traces, {} stations ({} overturned)",
        out.display(),
        grid.ncols,
        grid.nrows,
        grid.cell,
        traces.len(),
        stations.len(),
        stations.iter().filter(|s| s.overturned).count()
    );
    Ok(())
}

/// A small SVG map: shaded DEM (5x5-cell blocks), traces, stations.
fn map_svg(g: &Grid, traces: &[DemoTrace], stations: &[DemoStation]) -> String {
    let (w, h) = (g.ncols as f64 * g.cell, g.nrows as f64 * g.cell);
    let (mn, mx) = g
        .values
        .iter()
        .fold((f64::MAX, f64::MIN), |a, &v| (a.0.min(v), a.1.max(v)));
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns='http://www.w3.org/2000/svg' width='900' height='{}' viewBox='0 0 {w} {h}'>",
        (900.0 * h / w).round()
    );
    let b = 5;
    for r in (0..g.nrows).step_by(b) {
        for c in (0..g.ncols).step_by(b) {
            let v = g.values[r * g.ncols + c];
            let k = ((v - mn) / (mx - mn) * 180.0 + 60.0) as u8;
            let _ = writeln!(
                s,
                "<rect x='{}' y='{}' width='{}' height='{}' fill='rgb({k},{k},{k})'/>",
                c as f64 * g.cell,
                r as f64 * g.cell,
                b as f64 * g.cell + 1.0,
                b as f64 * g.cell + 1.0
            );
        }
    }
    for t in traces {
        let col = match (t.kind.as_str(), t.horizon) {
            ("fault", _) => "#d62728",
            (_, Some(0)) => "#1f77b4",
            (_, Some(1)) => "#2ca02c",
            _ => "#9467bd",
        };
        let pts: Vec<String> = t
            .points
            .iter()
            .map(|(x, y)| format!("{:.1},{:.1}", x - g.x0, g.ytop - y))
            .collect();
        let _ = writeln!(
            s,
            "<polyline points='{}' fill='none' stroke='{col}' stroke-width='18'><title>{}</title></polyline>",
            pts.join(" "),
            t.name
        );
    }
    for p in stations {
        let col = if p.overturned {
            "#ff7f0e"
        } else if p.near.is_empty() {
            "#e377c2"
        } else {
            "#ffdd33"
        };
        let _ = writeln!(
            s,
            "<circle cx='{:.1}' cy='{:.1}' r='45' fill='{col}' stroke='black' stroke-width='6'><title>{} {}/{}</title></circle>",
            p.x - g.x0,
            g.ytop - p.y,
            p.id,
            p.dip,
            p.dip_direction
        );
    }
    s.push_str("</svg>\n");
    s
}
