//! The pipeline on a real map set (../shared/realdata/map/gemgis_example01_local, see
//! its README): three contact traces of planar layers digitised in QGIS, eight
//! orientation points (all dip 30.5 towards 180) and the survey's DEM. The layers are
//! planar, so the truth is known: every ribbon must dip 30.5 towards 180. These tests
//! fail, not skip, when the data are missing.

mod common;

use std::path::PathBuf;

use georibbon::orient::Orientation;
use georibbon::pipeline::{self, Config, NoProgress, OrientationSource};

/// A file of the map set; call only after [`common::realdata`] gave `Some`.
fn gemgis(name: &str) -> PathBuf {
    common::realdata_file(&format!("map/gemgis_example01_local/{name}")).expect("real data present")
}

fn config(out: &std::path::Path) -> Config {
    let mut cfg = Config::new(
        gemgis("interfaces1_lines.shp"),
        gemgis("raster1.tif"),
        150.0,
    );
    cfg.traces.horizon_field = Some("formation".into());
    cfg.ribbon.row_spacing = 25.0;
    cfg.output.dir = out.to_path_buf();
    // The files' .prj and GeoTIFF keys say WGS 84 but the coordinates are local metres
    // (see the data's README): the labels are wrong, so the CRS check is off.
    cfg.inputs.crs_check = false;
    cfg
}

fn truth() -> Orientation {
    Orientation::from_dip_direction_deg(30.5, 180.0).expect("truth")
}

#[test]
fn gemgis_ribbons_from_stations_keep_the_stations_orientation() {
    if common::realdata().is_none() {
        return;
    }
    let dir = tempfile::tempdir().expect("tmp");
    let mut cfg = config(dir.path()).with_stations(gemgis("orientations1.shp"), 200.0);
    cfg.stations.dip_direction_field = Some("azimuth".into());
    let model = pipeline::build(&cfg, &mut NoProgress).expect("build");
    assert!(!model.ribbons.is_empty(), "{:?}", model.warnings);
    for mr in &model.ribbons {
        assert_eq!(mr.source, OrientationSource::Station);
        for (c, o) in mr.ribbon.orientations.iter().enumerate() {
            let a = o.angle_to_deg(&truth());
            assert!(
                a < 1e-9 && !o.is_overturned(),
                "trace {} column {c}: {o:?} is {a} deg from every station's 30.5/180",
                model.traces[mr.trace].trace.id
            );
        }
    }
    assert!(
        !model
            .warnings
            .iter()
            .any(|w| w.message.contains("departs") || w.message.contains("opposite")),
        "{:?}",
        model.warnings
    );
    pipeline::run_config(&cfg, &mut NoProgress).expect("run");
}

/// Geometry alone on real digitised traces: the window fits must find the layers'
/// plane from the way the traces cross the topography, and say where they cannot.
///
/// The traces were digitised by hand on a 3.9 m DEM whose relief along a trace is a
/// few tens of metres per 100 m, so the V's that define the plane are faint next to
/// the digitising noise (a few metres in map view, amplified by slopes of 30-45° into
/// z): short windows (150-300 m) give tilt uncertainties of 12-14° (median) and wrong
/// planes. An 800 m window averages the noise out: where it defines a plane (the tilt
/// uncertainty below the default 3°), the fit was measured within 1.2° (median) and
/// 1.6° (p90) of the truth on `feature0`. The thresholds below, 2° and 4°, leave room
/// for the noise of a 3° tilt bound while failing any fit that is really off (a plane
/// of the wrong dip direction is 60° away). `feature1` and `feature2` cross the
/// topography too straight to define a plane at that bound: they must be reported and
/// get no ribbon, not a guessed one.
#[test]
fn gemgis_ribbons_from_geometry_alone_find_the_layers_plane() {
    if common::realdata().is_none() {
        return;
    }
    let dir = tempfile::tempdir().expect("tmp");
    let mut cfg = config(dir.path());
    cfg.orient.from_geometry = true;
    cfg.orient.window = Some(800.0);
    let model = pipeline::build(&cfg, &mut NoProgress).expect("build");
    assert!(!model.ribbons.is_empty(), "{:?}", model.warnings);
    let mut angles = Vec::new();
    for mr in &model.ribbons {
        assert_eq!(mr.source, OrientationSource::Geometry);
        for (c, o) in mr.ribbon.orientations.iter().enumerate() {
            if mr.quality[c] > 0.0 {
                angles.push(o.angle_to_deg(&truth()));
            } else {
                assert!(
                    mr.control_distance[c] > 0.0,
                    "an interpolated column is no control"
                );
            }
        }
    }
    angles.sort_by(f64::total_cmp);
    let median = angles[angles.len() / 2];
    let p90 = angles[angles.len() * 9 / 10];
    println!(
        "geometry vs truth over {} defined windows: median {median:.2} deg, p90 {p90:.2} deg, \
         worst {:.2} deg",
        angles.len(),
        angles[angles.len() - 1]
    );
    assert!(median < 2.0, "median {median} deg from 30.5/180");
    assert!(p90 < 4.0, "p90 {p90} deg from 30.5/180");
    for t in &model.traces {
        if !model
            .ribbons
            .iter()
            .any(|r| model.traces[r.trace].trace.id == t.trace.id)
        {
            assert!(
                model
                    .warnings
                    .iter()
                    .any(|w| w.message.contains(&format!("{:?}", t.trace.id))
                        && w.message.contains("no ribbon")),
                "trace {} has no ribbon and no warning: {:?}",
                t.trace.id,
                model.warnings
            );
        }
    }
}

/// The gemgis files say WGS 84 (the `.prj` files and the GeoTIFF's GeoKeys) but hold
/// local metres. With the check on, the claim is caught before any work: the DEM's
/// extent is no longitude/latitude. Trusting the inputs (`crs_check = false`, what the
/// other tests here do) runs.
#[test]
fn gemgis_wrong_wgs84_labels_are_caught_unless_the_inputs_are_trusted() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut cfg = config(dir.path()).with_stations(gemgis("orientations1.shp"), 200.0);
    cfg.stations.dip_direction_field = Some("azimuth".into());
    cfg.inputs.crs_check = true;
    let e = pipeline::build(&cfg, &mut NoProgress)
        .expect_err("WGS 84 labels on local metres")
        .to_string();
    assert!(
        e.contains("WGS 84 (EPSG:4326)")
            && e.contains("not longitude/latitude")
            && e.contains("--dem-crs"),
        "{e}"
    );
    cfg.inputs.crs_check = false;
    let model = pipeline::build(&cfg, &mut NoProgress).expect("trusted inputs");
    assert!(!model.ribbons.is_empty(), "{:?}", model.warnings);
    // The (wrong) label still reaches the outputs.
    assert_eq!(
        model.crs.as_ref().and_then(|c| c.projection.as_deref()),
        Some("EPSG:4326")
    );
}
