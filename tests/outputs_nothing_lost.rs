//! Nothing lost on the way out: the tied stations' VSet carries each station's record
//! number, the trace it is tied to, the dip and dip direction as written and every
//! numeric input field; the ids live in the `stations_tied.csv` table; draped traces and
//! tied stations come back from PolylineZ / PointZ Shapefiles with their attributes and
//! the model CRS's `.prj`.
//!
//! The data: the demo's traces and DEM, and its first 12 stations rewritten with
//! station S003 set horizontal (dip 0) with dip direction 123, S001 at dip 60, and extra
//! numeric fields (`quality`, a long-named `sample_depth_m`) and a text field (`lith`).

mod common;

use std::path::{Path, PathBuf};

use georibbon::gis::{self, AttrValue, Dem, StationOptions, TraceOptions};
use georibbon::gocad::{self, Object, PLine, VSet};
use georibbon::pipeline::{self, NoProgress};

/// One input row: id, x, y, dip, dip_direction, overturned, near, quality,
/// sample_depth_m, lith (as written in the CSV).
struct Row(Vec<String>);

const HEADER: &str = "id,x,y,dip,dip_direction,overturned,near,quality,sample_depth_m,lith";

/// Write the stations and the pipeline into `dir` (with the demo inputs); the rows.
fn setup(dir: &Path, outputs: &str) -> Vec<Row> {
    common::copy_demo(dir);
    let demo = std::fs::read_to_string(dir.join("stations.csv")).unwrap();
    let mut rows = Vec::new();
    let mut text = format!("{HEADER}\n");
    for (i, line) in demo.lines().skip(1).take(12).enumerate() {
        let mut f: Vec<String> = line.split(',').map(str::to_string).collect();
        assert_eq!(f.len(), 7, "demo stations.csv changed: {line}");
        if f[0] == "S001" {
            f[3] = "60".into();
        }
        if f[0] == "S003" {
            f[3] = "0".into();
            f[4] = "123".into();
        }
        f.push(format!("{}", 0.25 * i as f64 + 0.5)); // quality
        f.push(if i == 4 {
            String::new() // an empty cell: no data
        } else {
            format!("{}", 1.5 + 10.0 * i as f64)
        }); // sample_depth_m
        f.push(format!("lith_{}", i % 3)); // text
        text.push_str(&f.join(","));
        text.push('\n');
        rows.push(Row(f));
    }
    std::fs::write(dir.join("stations_in.csv"), text).unwrap();
    std::fs::write(
        dir.join("p.toml"),
        format!(
            r#"name = "t"
[inputs]
traces = "traces.shp"
stations = "stations_in.csv"
dem = "dem.tif"
[traces]
id_field = "name"
[stations]
id_field = "id"
dip_field = "dip"
overturned_field = "overturned"
[tie]
buffer = 100.0
[ribbon]
width = 200.0
row_spacing = 50.0
[output]
dir = "out"
{outputs}
"#
        ),
    )
    .unwrap();
    rows
}

fn prop<'a>(props: &'a [gocad::Property], name: &str) -> &'a [f64] {
    &props
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| {
            panic!(
                "no property {name}; have {:?}",
                props.iter().map(|p| &p.name).collect::<Vec<_>>()
            )
        })
        .values
}

fn read_vset(p: &Path) -> VSet {
    match gocad::read_path(p).unwrap().remove(0) {
        Object::VSet(v) => v,
        o => panic!("{}: not a VSet: {o:?}", p.display()),
    }
}

fn read_pline(p: &Path) -> PLine {
    match gocad::read_path(p).unwrap().remove(0) {
        Object::PLine(v) => v,
        o => panic!("{}: not a PLine: {o:?}", p.display()),
    }
}

/// The map distance from (x, y) to a polyline, by brute force over its segments.
fn dist_to(line: &[glam::DVec3], x: f64, y: f64) -> f64 {
    let p = glam::DVec2::new(x, y);
    line.windows(2)
        .map(|w| {
            let (a, b) = (w[0].truncate(), w[1].truncate());
            let d = b - a;
            let t = ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0);
            (a + d * t - p).length()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn stations_vset_carries_ids_given_angles_and_numeric_fields() {
    let tmp = tempfile::tempdir().unwrap();
    let rows = setup(tmp.path(), "");
    let report = pipeline::run(&tmp.path().join("p.toml"), None, &mut NoProgress).unwrap();
    let out = tmp.path().join("out");
    assert!(report.tied >= 6, "{report:?}");
    let vs = read_vset(&out.join("stations.vs"));
    let pl = read_pline(&out.join("traces.pl"));
    assert_eq!(vs.points.len(), report.tied);
    let p = &vs.properties;
    let (si, ti) = (prop(p, "station_index"), prop(p, "trace_index"));
    let (gdip, gaz) = (prop(p, "given_dip"), prop(p, "given_dip_azimuth"));
    let (dip, az, offset) = (prop(p, "dip"), prop(p, "dip_azimuth"), prop(p, "offset"));
    // Numeric input fields, under `attr_`; text fields (id, near, lith) are not properties.
    let (a_dip, a_dd) = (prop(p, "attr_dip"), prop(p, "attr_dip_direction"));
    let (a_q, a_depth) = (prop(p, "attr_quality"), prop(p, "attr_sample_depth_m"));
    let (a_x, a_y, a_ovt) = (
        prop(p, "attr_x"),
        prop(p, "attr_y"),
        prop(p, "attr_overturned"),
    );
    for text in ["attr_id", "attr_near", "attr_lith"] {
        assert!(
            p.iter().all(|q| q.name != text),
            "{text} is text, not a property"
        );
    }
    let lines: Vec<Vec<glam::DVec3>> = pl
        .parts
        .iter()
        .map(|part| pl.points[part.vertices.clone()].to_vec())
        .collect();
    let table = std::fs::read_to_string(out.join("stations_tied.csv")).unwrap();
    let mut t = table.lines();
    assert_eq!(
        t.next().unwrap(),
        format!("station_index,station_id,trace_index,trace_id,{HEADER}")
    );
    let trace_ids: Vec<String> = gis::read_traces(
        &tmp.path().join("traces.shp"),
        &TraceOptions::new().with_id_field("name"),
    )
    .unwrap()
    .into_iter()
    .map(|t| t.id)
    .collect();
    let mut seen_dip0 = false;
    let mut seen_dip60 = false;
    for k in 0..vs.points.len() {
        let i = si[k] as usize;
        assert_eq!(si[k], i as f64, "vertex {k}: station_index {}", si[k]);
        let r = &rows[i].0;
        let num = |j: usize| r[j].parse::<f64>().unwrap();
        // The table row of this vertex: the same record, its id, the trace's id.
        let line = t.next().unwrap();
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[0], i.to_string(), "table row {k}: {line}");
        assert_eq!(cells[1], r[0], "table row {k}: {line}");
        assert_eq!(cells[2], format!("{}", ti[k]), "table row {k}: {line}");
        assert_eq!(cells[3], trace_ids[ti[k] as usize], "table row {k}: {line}");
        assert_eq!(
            &cells[4..],
            r.as_slice(),
            "table row {k}: the input record verbatim"
        );
        // The trace it is tied to is the nearest one (brute force), at the offset written.
        let d: Vec<f64> = lines.iter().map(|l| dist_to(l, num(1), num(2))).collect();
        let nearest = (0..d.len()).min_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap();
        assert_eq!(ti[k] as usize, nearest, "station {} distances {d:?}", r[0]);
        assert!((offset[k] - d[nearest]).abs() < 1e-6, "station {}", r[0]);
        // Given angles exactly as written, beside the derived ones.
        assert_eq!(gdip[k], num(3), "station {}", r[0]);
        assert_eq!(gaz[k], num(4), "station {}", r[0]);
        assert_eq!((a_dip[k], a_dd[k]), (num(3), num(4)), "station {}", r[0]);
        assert_eq!((a_x[k], a_y[k], a_ovt[k]), (num(1), num(2), num(5)));
        assert_eq!(a_q[k], num(7), "station {}", r[0]);
        let depth = if r[8].is_empty() { -99999.0 } else { num(8) };
        assert_eq!(a_depth[k], depth, "station {} (empty = no data)", r[0]);
        assert!((dip[k] - num(3)).abs() < 1e-9, "derived dip of {}", r[0]);
        if num(3) == 0.0 {
            seen_dip0 = true;
            assert_eq!(gaz[k], 123.0, "the dip-0 station keeps its dip direction");
            assert_eq!(az[k], 0.0, "derived dip direction of a horizontal plane");
        } else {
            let da = (az[k] - num(4) + 540.0).rem_euclid(360.0) - 180.0;
            assert!(da.abs() < 1e-9, "derived dip direction of {}", r[0]);
        }
        seen_dip60 |= r[0] == "S001";
    }
    assert!(t.next().is_none(), "one table row per vertex");
    assert!(seen_dip0 && seen_dip60, "S001 and S003 must be tied");

    // In the file text: dip 60 is written `60` (not 59.99999999999999).
    let text = std::fs::read_to_string(out.join("stations.vs")).unwrap();
    let names: Vec<&str> = text
        .lines()
        .find(|l| l.starts_with("PROPERTIES "))
        .unwrap()
        .split_whitespace()
        .skip(1)
        .collect();
    let col = 5 + names.iter().position(|n| *n == "given_dip").unwrap();
    let k60 = (0..vs.points.len())
        .find(|&k| rows[si[k] as usize].0[0] == "S001")
        .unwrap();
    let pvrtx: Vec<&str> = text.lines().filter(|l| l.starts_with("PVRTX")).collect();
    let tok: Vec<&str> = pvrtx[k60].split_whitespace().collect();
    assert_eq!(tok[col], "60", "{}", pvrtx[k60]);

    // The PLine: trace_index per vertex, and the traces' numeric fields.
    let pti = prop(&pl.properties, "trace_index");
    for (i, part) in pl.parts.iter().enumerate() {
        assert!(
            part.vertices.clone().all(|v| pti[v] == i as f64),
            "ILINE {i}"
        );
    }
}

/// A field of a record (case-insensitive name).
fn field<'a>(attrs: &'a [(String, AttrValue)], name: &str) -> &'a AttrValue {
    attrs
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(name))
        .map(|(_, v)| v)
        .unwrap_or_else(|| panic!("no field {name} in {attrs:?}"))
}

#[test]
fn shapefile_outputs_are_z_with_attributes_and_prj() {
    let tmp = tempfile::tempdir().unwrap();
    let rows = setup(
        tmp.path(),
        "stations_shp = \"stations.shp\"\ntraces_shp = \"draped.shp\"",
    );
    let report = pipeline::run(&tmp.path().join("p.toml"), None, &mut NoProgress).unwrap();
    let out = tmp.path().join("out");
    let written: Vec<String> = report
        .outputs
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for f in [
        "draped.shp",
        "draped.prj",
        "stations.shp",
        "stations.dbf",
        "stations.prj",
    ] {
        assert!(written.iter().any(|w| w == f), "{f} not in {written:?}");
    }
    let dem = Dem::read_path(&tmp.path().join("dem.tif")).unwrap();
    let wkt = dem.crs_wkt.clone().expect("the demo DEM has a .prj");
    for prj in ["draped.prj", "stations.prj"] {
        assert_eq!(
            std::fs::read_to_string(out.join(prj)).unwrap(),
            wkt,
            "{prj}"
        );
    }

    // Traces: PolylineZ, z = the draped z of traces.pl, attributes = the input's.
    let sum = gis::shapefile_summary(&out.join("draped.shp")).unwrap();
    assert_eq!(sum.shape_type, "PolylineZ");
    let pl = read_pline(&out.join("traces.pl"));
    let opts = TraceOptions::new().with_id_field("name");
    let inputs = gis::read_traces(&tmp.path().join("traces.shp"), &opts).unwrap();
    let back = gis::read_traces(&out.join("draped.shp"), &opts).unwrap();
    assert_eq!(back.len(), pl.parts.len());
    for (i, (b, part)) in back.iter().zip(&pl.parts).enumerate() {
        let want = &pl.points[part.vertices.clone()];
        let z = b.z.as_ref().expect("z");
        assert_eq!(b.line.0.len(), want.len(), "trace {i}");
        for (j, (c, w)) in b.line.0.iter().zip(want).enumerate() {
            assert_eq!((c.x, c.y, z[j]), (w.x, w.y, w.z), "trace {i} vertex {j}");
        }
        assert_eq!(b.id, inputs[i].id);
        for (n, v) in &inputs[i].attrs {
            assert_eq!(field(&b.attrs, n), v, "trace {i} field {n}");
        }
        assert_eq!(field(&b.attrs, "trace_idx"), &AttrValue::Number(i as f64));
    }

    // Stations: PointZ at the VSet's points, given angles, typed input fields, tie fields.
    let sum = gis::shapefile_summary(&out.join("stations.shp")).unwrap();
    assert_eq!(sum.shape_type, "PointZ");
    let kind = |n: &str| {
        sum.fields
            .iter()
            .find(|f| f.name == n)
            .unwrap_or_else(|| panic!("no DBF field {n}: {:?}", sum.fields))
            .kind
            .clone()
    };
    assert_eq!(kind("quality"), "Numeric");
    assert_eq!(
        kind("sample_dep"),
        "Numeric",
        "sample_depth_m cut to 10 bytes"
    );
    assert_eq!(kind("lith"), "Character");
    assert_eq!(kind("trace_id"), "Character");
    let vs = read_vset(&out.join("stations.vs"));
    let si = prop(&vs.properties, "station_index");
    let sts = gis::read_stations_shp(&out.join("stations.shp"), &StationOptions::new()).unwrap();
    assert_eq!(sts.len(), vs.points.len());
    for (k, s) in sts.iter().enumerate() {
        let r = &rows[si[k] as usize].0;
        let num = |j: usize| r[j].parse::<f64>().unwrap();
        let p = vs.points[k];
        assert_eq!((s.x, s.y, s.z), (p.x, p.y, Some(p.z)), "station {}", r[0]);
        assert_eq!(s.id, r[0]);
        assert_eq!(
            (s.dip_deg, s.dip_direction_deg),
            (num(3), num(4)),
            "{}",
            r[0]
        );
        assert_eq!(field(&s.attrs, "quality"), &AttrValue::Number(num(7)));
        let depth = if r[8].is_empty() {
            AttrValue::Null
        } else {
            AttrValue::Number(num(8))
        };
        assert_eq!(field(&s.attrs, "sample_dep"), &depth, "{}", r[0]);
        assert_eq!(field(&s.attrs, "lith"), &AttrValue::Text(r[9].clone()));
        assert_eq!(field(&s.attrs, "st_index"), &AttrValue::Number(si[k]));
        let ti = prop(&vs.properties, "trace_index")[k];
        assert_eq!(field(&s.attrs, "trace_idx"), &AttrValue::Number(ti));
        assert_eq!(
            field(&s.attrs, "trace_id"),
            &AttrValue::Text(inputs[ti as usize].id.clone())
        );
        let off = prop(&vs.properties, "offset")[k];
        assert_eq!(field(&s.attrs, "offset").as_f64().unwrap(), off);
    }
}

#[test]
fn drape_command_writes_a_polylinez_shapefile_by_extension() {
    let tmp = tempfile::tempdir().unwrap();
    common::copy_demo(tmp.path());
    let shp = tmp.path().join("d.shp");
    let pl = tmp.path().join("d.pl");
    let arg = |p: &PathBuf| p.to_string_lossy().into_owned();
    let (t, d) = (
        arg(&tmp.path().join("traces.shp")),
        arg(&tmp.path().join("dem.tif")),
    );
    for o in [&shp, &pl] {
        let r = common::georibbon(&["drape", "--traces", &t, "--dem", &d, "-o", &arg(o)]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    assert_eq!(
        gis::shapefile_summary(&shp).unwrap().shape_type,
        "PolylineZ"
    );
    let want = std::fs::read_to_string(tmp.path().join("dem.prj")).unwrap();
    assert_eq!(
        std::fs::read_to_string(tmp.path().join("d.prj")).unwrap(),
        want.trim()
    );
    let back = gis::read_traces(&shp, &TraceOptions::new()).unwrap();
    let pl = read_pline(&pl);
    assert_eq!(back.len(), pl.parts.len());
    for (b, part) in back.iter().zip(&pl.parts) {
        let want = &pl.points[part.vertices.clone()];
        let z = b.z.as_ref().unwrap();
        let got: Vec<[f64; 3]> = b
            .line
            .0
            .iter()
            .zip(z)
            .map(|(c, z)| [c.x, c.y, *z])
            .collect();
        let want: Vec<[f64; 3]> = want.iter().map(|p| [p.x, p.y, p.z]).collect();
        assert_eq!(got, want, "trace {}", b.id);
    }
}

#[test]
fn dbf_names_are_cut_to_ten_bytes_and_kept_unique() {
    let names: Vec<String> = [
        "sample_depth_m",
        "sample_depth_x",
        "id",
        "sample_dep_1x",
        "Sample_Depth",
        "sample_d_4",
        "formation_name",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    assert_eq!(
        gis::dbf_field_names(&names),
        [
            "sample_dep",
            "sample_d_1",
            "id",
            "sample_d_2",
            "Sample_D_3",
            "sample_d_4",
            "formation_"
        ],
        "{names:?}"
    );
}

#[test]
fn shapefile_output_names_must_end_in_shp() {
    for key in ["stations_shp", "traces_shp"] {
        let text = format!(
            "[inputs]\ntraces = \"t.shp\"\ndem = \"d.tif\"\n[ribbon]\nwidth = 1.0\n[output]\n{key} = \"x.pl\"\n"
        );
        let e = pipeline::Config::from_toml(&text, Path::new("p.toml"))
            .expect_err(key)
            .to_string();
        assert!(
            e.contains(&format!("output.{key}")) && e.contains(".shp") && e.contains("p.toml"),
            "{e}"
        );
    }
}

#[test]
fn orientation_text_keeps_the_written_angles() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("s.csv");
    std::fs::write(&p, "id,x,y,o\na,0,0,123/0\nb,1,1,131.3/60\n").unwrap();
    let opts = StationOptions::new()
        .with_orientation_field("o", georibbon::orient::Notation::DipDirectionDip);
    let mut st = gis::read_stations_csv(&p, &opts).unwrap();
    let strike =
        StationOptions::new().with_orientation_field("o", georibbon::orient::Notation::StrikeDip);
    std::fs::write(&p, "id,x,y,o\nc,2,2,N30E/45SE OT\n").unwrap();
    st.extend(gis::read_stations_csv(&p, &strike).unwrap());
    let got: Vec<(f64, f64, bool)> = st
        .iter()
        .map(|s| (s.dip_deg, s.dip_direction_deg, s.overturned))
        .collect();
    assert_eq!(
        got,
        [
            (0.0, 123.0, false),
            (60.0, 131.3, false),
            (45.0, 120.0, true)
        ],
        "{st:?}"
    );
}

#[test]
fn a_shapefile_output_that_cannot_be_written_leaves_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    setup(tmp.path(), "stations_shp = \"stations.shp\"");
    // A 300-byte text cell: more than a DBF character field holds.
    let p = tmp.path().join("stations_in.csv");
    let text = std::fs::read_to_string(&p).unwrap();
    let long = "x".repeat(300);
    let text = text.replacen("lith_0", &long, 1);
    std::fs::write(&p, text).unwrap();
    let e = pipeline::run(&tmp.path().join("p.toml"), None, &mut NoProgress)
        .expect_err("a 300-byte DBF text")
        .to_string();
    assert!(e.contains("lith") && e.contains("254"), "{e}");
    let out = tmp.path().join("out");
    assert!(
        common::files_in(&out).is_empty(),
        "{:?}",
        common::files_in(&out)
    );

    // A Shapefile output onto an input (its .dbf would be overwritten) is refused.
    setup(tmp.path(), "traces_shp = \"../traces.shp\"");
    let e = pipeline::run(&tmp.path().join("p.toml"), None, &mut NoProgress)
        .expect_err("output onto the input traces")
        .to_string();
    assert!(e.contains("traces.shp") && e.contains("input"), "{e}");
    assert!(
        common::files_in(&out).is_empty(),
        "{:?}",
        common::files_in(&out)
    );
}
