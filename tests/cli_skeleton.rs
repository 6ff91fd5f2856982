//! `georibbon skeleton` end to end on a map the test writes: a plunging syncline cropping
//! out on flat ground, stations on both limbs, a depth line along the true trough.
//!
//! The horizon is `z = z0 - y' tan P + A (1 - cos(k x'))` with the axis trending north
//! and plunging `P = 10°` northward, `A = 400 m`, `2π/k = 3000 m`, `z0 = 600 m`, `x'`,
//! `y'` east and north of the map centre; the ground is flat at 1000 m, so the limbs crop
//! out where `cos(k x') = 1 - (400 + y' tan P) / A`: at phase 64° (south end) to 116°
//! (north end), as in `tests/skeleton_syncline.rs`, whose derivation of the rib's shape
//! error (at most 6-17 m from the cosine for a cubic rib with exact ends and tangents)
//! the bounds below take, measured here as the vertical offset from the horizon (which
//! exceeds the distance by 1/cos(dip), up to 1.3 on the 40° limbs).

mod common;

use std::path::{Path, PathBuf};

use georibbon::gis::{self, AttrValue, Dem, GeoTransform, Trace};
use georibbon::gocad::{self, Object};
use glam::DVec3;

const X0: f64 = 500_000.0;
const Y0: f64 = 4_100_000.0;
const GROUND: f64 = 1000.0;
const Z0: f64 = 600.0;
const A: f64 = 400.0;
const WAVELENGTH: f64 = 3000.0;

fn k() -> f64 {
    std::f64::consts::TAU / WAVELENGTH
}

fn tan_p() -> f64 {
    10f64.to_radians().tan()
}

/// The horizon's elevation at (x, y).
fn horizon(x: f64, y: f64) -> f64 {
    Z0 - (y - Y0) * tan_p() + A * (1.0 - (k() * (x - X0)).cos())
}

/// Write the DEM, the two limbs' traces (field `unit` = "S"), stations every 200 m with
/// the analytic orientation, and the true trough as a depth line.
fn write_map(dir: &Path, depth_z_shift: f64) -> [PathBuf; 4] {
    let t = GeoTransform {
        x0: X0 - 1500.0,
        y0: Y0 + 1500.0,
        dx: 20.0,
        dy: -20.0,
    };
    let dem = Dem::new(150, 150, t, vec![GROUND; 150 * 150]).expect("dem");
    let dem_path = dir.join("dem.asc");
    dem.write_asc(&dem_path).expect("write dem");
    let mut limbs = [Vec::new(), Vec::new()];
    let mut stations = String::from("id,x,y,dip,dip_direction\n");
    let mut n = 0;
    for i in 0..=100 {
        let yp = -1000.0 + 20.0 * i as f64;
        let phase = (1.0 - (GROUND - Z0 + yp * tan_p()) / A).acos();
        for (side, sign) in [(0, -1.0), (1, 1.0)] {
            let x = X0 + sign * phase / k();
            limbs[side].push((x, Y0 + yp));
            if i % 10 == 0 {
                // Way-up normal of z = h(x, y): (-dh/dx, -dh/dy, 1).
                let nrm = DVec3::new(-A * k() * (k() * (x - X0)).sin(), tan_p(), 1.0).normalize();
                let dip = nrm.z.acos().to_degrees();
                let dd = nrm.x.atan2(nrm.y).to_degrees().rem_euclid(360.0);
                n += 1;
                stations.push_str(&format!("S{n},{x},{},{dip},{dd}\n", Y0 + yp));
            }
        }
    }
    let traces: Vec<Trace> = limbs
        .iter()
        .enumerate()
        .map(|(i, l)| Trace {
            id: format!("limb{i}"),
            feature: i,
            part: 0,
            attrs: vec![
                ("name".into(), AttrValue::Text(format!("limb{i}"))),
                ("unit".into(), AttrValue::Text("S".into())),
            ],
            line: geo::LineString::from(l.clone()),
            z: None,
        })
        .collect();
    let shp = dir.join("contacts.shp");
    gis::write_traces(&shp, &traces, None).expect("write traces");
    let st = dir.join("stations.csv");
    std::fs::write(&st, stations).expect("write stations");
    let mut depth = String::from("x,y,z\n");
    for i in 0..=12 {
        let y = Y0 - 1200.0 + 200.0 * i as f64;
        depth.push_str(&format!("{X0},{y},{}\n", horizon(X0, y) + depth_z_shift));
    }
    let dl = dir.join("trough.csv");
    std::fs::write(&dl, depth).expect("write depth line");
    [shp, st, dem_path, dl]
}

fn base_args(p: &[PathBuf; 4], out: &Path) -> Vec<String> {
    [
        "skeleton",
        "--traces",
        p[0].to_str().unwrap(),
        "--stations",
        p[1].to_str().unwrap(),
        "--dem",
        p[2].to_str().unwrap(),
        "--buffer",
        "30",
        "--horizon-field",
        "unit",
        "--trace-id-field",
        "name",
        "-o",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn run(args: &[String]) -> (i32, String, String) {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let r = common::georibbon(&a);
    (
        r.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&r.stdout).into_owned(),
        String::from_utf8_lossy(&r.stderr).into_owned(),
    )
}

fn surface(path: &Path) -> (Vec<DVec3>, Vec<[usize; 3]>) {
    let objs = gocad::read_path(path).expect("read surface");
    let Some(Object::TSurf(ts)) = objs.into_iter().next() else {
        panic!("no TSurf in {}", path.display())
    };
    let tris = ts.parts.iter().flat_map(|p| p.triangles.clone()).collect();
    (ts.points, tris)
}

#[test]
fn skeleton_of_a_plunging_syncline_from_the_command_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = write_map(dir.path(), 0.0);
    let out = dir.path().join("surface.ts");
    let ribs = dir.path().join("ribs.pl");
    let mut args = base_args(&p, &out);
    for a in [
        "--horizon",
        "S",
        "--depth-line",
        p[3].to_str().unwrap(),
        "--axis",
        "0/10",
        "--ribs-out",
        ribs.to_str().unwrap(),
    ] {
        args.push(a.to_string());
    }
    let (code, stdout, stderr) = run(&args);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("skeleton surface:"), "{stdout}");
    let (pts, tris) = surface(&out);
    let mut off: Vec<f64> = pts
        .iter()
        .map(|q| (q.z - horizon(q.x, q.y)).abs())
        .collect();
    off.sort_by(f64::total_cmp);
    let (median, p90) = (common::percentile(&off, 0.5), common::percentile(&off, 0.9));
    let max = off[off.len() - 1];
    eprintln!(
        "vertical offset from the horizon: median {median:.2} m, p90 {p90:.2} m, max {max:.2} m"
    );
    assert!(
        median < 8.0 && p90 < 15.0 && max < 22.0,
        "median {median}, p90 {p90}, max {max}"
    );
    for t in &tris {
        let n = (pts[t[1]] - pts[t[0]]).cross(pts[t[2]] - pts[t[0]]);
        assert!(
            n.z > 0.0,
            "triangle {t:?} faces down in an upright syncline"
        );
    }
    let r = gocad::read_path(&ribs).expect("ribs");
    assert!(r[0].part_count() >= 10, "{} ribs", r[0].part_count());

    // The axis estimated from the stations' and ribbons' normals, and reported.
    let out2 = dir.path().join("auto.ts");
    let mut args = base_args(&p, &out2);
    for a in ["--horizon", "S", "--depth-line", p[3].to_str().unwrap()] {
        args.push(a.to_string());
    }
    let (code, _, stderr) = run(&args);
    assert_eq!(code, 0, "{stderr}");
    let line = stderr
        .lines()
        .find(|l| l.contains("estimated axis"))
        .unwrap_or_else(|| panic!("no axis report: {stderr}"));
    let tp: Vec<f64> = line
        .split("estimated axis ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .map(|s| s.split('/').filter_map(|v| v.parse().ok()).collect())
        .unwrap_or_default();
    assert_eq!(tp.len(), 2, "{line}");
    let trend_off = ((tp[0] + 180.0).rem_euclid(360.0) - 180.0).abs();
    assert!(
        trend_off < 2.0 && (tp[1] - 10.0).abs() < 2.0,
        "estimated {tp:?}: {line}"
    );
}

#[test]
fn skeleton_sliced_along_the_trough_curve() {
    // The trough line as the slicing curve (here straight: planes normal to it, as with
    // the true axis); planes beyond the traces' ends are reported and skipped.
    let dir = tempfile::tempdir().expect("tmp");
    let p = write_map(dir.path(), 0.0);
    let out = dir.path().join("curve.ts");
    let mut args = base_args(&p, &out);
    for a in [
        "--horizon",
        "S",
        "--depth-line",
        p[3].to_str().unwrap(),
        "--slice-curve",
        p[3].to_str().unwrap(),
    ] {
        args.push(a.to_string());
    }
    let (code, _, stderr) = run(&args);
    assert_eq!(code, 0, "{stderr}");
    let (pts, tris) = surface(&out);
    let mut off: Vec<f64> = pts
        .iter()
        .map(|q| (q.z - horizon(q.x, q.y)).abs())
        .collect();
    off.sort_by(f64::total_cmp);
    let p90 = common::percentile(&off, 0.9);
    assert!(p90 < 15.0, "p90 vertical offset {p90} m");
    assert!(tris.len() > 1000, "{} triangles", tris.len());
    // A curve and an axis together are refused.
    args.extend(["--axis".to_string(), "0/10".to_string()]);
    let (code, _, stderr) = run(&args);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("give --axis or --slice-curve, not both"),
        "in flag terms: {stderr}"
    );
}

fn fails(args: &[String], dir: &Path, wants: &[&str]) {
    let before = common::files_in(dir);
    let (code, _, stderr) = run(args);
    assert_eq!(code, 2, "{args:?}: {stderr}");
    for w in wants {
        assert!(stderr.contains(w), "missing {w:?} in: {stderr}");
    }
    assert_eq!(
        stderr
            .trim()
            .lines()
            .filter(|l| l.starts_with("error"))
            .count(),
        1,
        "{stderr}"
    );
    assert_eq!(common::files_in(dir), before, "{args:?} wrote something");
}

#[test]
fn skeleton_bad_input_is_named_and_nothing_is_written() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("surface.ts");
    // A horizon value no trace has.
    let p = write_map(dir.path(), 0.0);
    let mut args = base_args(&p, &out);
    args.extend(["--horizon".to_string(), "Q".to_string()]);
    fails(&args, dir.path(), &["\"Q\"", "unit", "S"]);
    // A depth line 800 m above the trough: above the surface points everywhere.
    let p = write_map(dir.path(), 800.0);
    let mut args = base_args(&p, &out);
    for a in ["--horizon", "S", "--depth-line", p[3].to_str().unwrap()] {
        args.push(a.to_string());
    }
    fails(
        &args,
        dir.path(),
        &["depth line", "not below the surface points"],
    );
    // A depth line file of one point.
    let one = dir.path().join("one.csv");
    std::fs::write(&one, "x,y,z\n500000,4100000,100\n").expect("write");
    let mut args = base_args(&p, &out);
    for a in ["--horizon", "S", "--depth-line", one.to_str().unwrap()] {
        args.push(a.to_string());
    }
    fails(&args, dir.path(), &["one.csv", "at least 2"]);
    // Slicing planes across an axis along the limbs' strike meet each limb once at most:
    // no plane can carry a rib.
    let mut args = base_args(&p, &out);
    for a in ["--horizon", "S", "--axis", "90/0"] {
        args.push(a.to_string());
    }
    fails(
        &args,
        dir.path(),
        &[
            "skeleton of horizon \"S\"",
            "0 of 20 slicing planes",
            "cuts the traces 1 times",
        ],
    );
}

/// The numbers of an IGES file's parameter section (its one entity).
fn iges_params(text: &str) -> Vec<f64> {
    let data: String = text
        .lines()
        .filter(|l| l.len() == 80 && l.as_bytes()[72] == b'P')
        .map(|l| &l[..64])
        .collect();
    data.trim_end()
        .trim_end_matches(';')
        .split(',')
        .map(|f| f.trim().parse::<f64>().expect("IGES real"))
        .collect()
}

#[test]
fn skeleton_skin_nurbs_writes_the_exact_surface_and_its_net() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = write_map(dir.path(), 0.0);
    let out = dir.path().join("nurbs.ts");
    let (net, lines, igs, obj) = (
        dir.path().join("net.vs"),
        dir.path().join("net.pl"),
        dir.path().join("skin.igs"),
        dir.path().join("skin.obj"),
    );
    let mut args = base_args(&p, &out);
    for a in [
        "--horizon",
        "S",
        "--depth-line",
        p[3].to_str().unwrap(),
        "--axis",
        "0/10",
        "--skin",
        "nurbs",
        "--tolerance",
        "0.5",
        "--net-out",
        net.to_str().unwrap(),
        "--net-lines-out",
        lines.to_str().unwrap(),
        "--iges-out",
        igs.to_str().unwrap(),
        "--obj-out",
        obj.to_str().unwrap(),
    ] {
        args.push(a.to_string());
    }
    let (code, _, stderr) = run(&args);
    assert_eq!(code, 0, "{stderr}");
    // The tessellation: as close to the horizon as the triangle skin's bounds, facing up.
    let (pts, tris) = surface(&out);
    let mut off: Vec<f64> = pts
        .iter()
        .map(|q| (q.z - horizon(q.x, q.y)).abs())
        .collect();
    off.sort_by(f64::total_cmp);
    let (median, p90) = (common::percentile(&off, 0.5), common::percentile(&off, 0.9));
    eprintln!(
        "NURBS skin: {} triangles, vertical offset median {median:.2} m, p90 {p90:.2} m",
        tris.len()
    );
    assert!(median < 8.0 && p90 < 15.0, "median {median}, p90 {p90}");
    for t in &tris {
        let n = (pts[t[1]] - pts[t[0]]).cross(pts[t[2]] - pts[t[0]]);
        assert!(n.z > 0.0, "triangle {t:?} faces down");
    }
    // The net as a VSet with weights, and as a PLine grid of rows and columns.
    let vs = gocad::read_path(&net).expect("net");
    let Object::VSet(vs) = &vs[0] else {
        panic!("not a VSet")
    };
    let w = vs.property("weight").expect("weight property");
    assert!(
        w.values.iter().all(|w| *w == 1.0),
        "spline ribs: a polynomial surface"
    );
    // The IGES control points and the OBJ vertices are the VSet's points.
    let f = iges_params(&std::fs::read_to_string(&igs).expect("igs"));
    let (k1, k2, m1, m2) = (f[1] as usize, f[2] as usize, f[3] as usize, f[4] as usize);
    let n = (k1 + 1) * (k2 + 1);
    assert_eq!(n, vs.points.len());
    let lp = gocad::read_path(&lines).expect("net lines");
    assert_eq!(
        lp[0].part_count(),
        (k1 + 1) + (k2 + 1),
        "one line per row and column"
    );
    let xyz = &f[14 + k1 + k2 + m1 + m2 + n..];
    for (k, q) in vs.points.iter().enumerate() {
        assert_eq!(
            [xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]],
            q.to_array(),
            "point {k}"
        );
    }
    let text = std::fs::read_to_string(&obj).expect("obj");
    let ov: Vec<Vec<f64>> = text
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(ov.len(), n);
    for (a, b) in ov.iter().zip(&vs.points) {
        assert_eq!(a, &b.to_array().to_vec());
    }
    assert!(text.contains("\ncstype bspline\n") && text.contains(&format!("\ndeg {m1} {m2}\n")));

    // Bad names are refused before anything is built, and nothing is written.
    for (flag, name, want) in [
        ("--iges-out", "skin.stp", ".igs, .iges"),
        ("--net-out", "net.pl", "name it .vs"),
        ("--obj-out", "skin.vtk", ".obj"),
    ] {
        let bad = dir.path().join(name);
        let mut args = base_args(&p, &dir.path().join("again.ts"));
        for a in [
            "--horizon",
            "S",
            "--skin",
            "nurbs",
            flag,
            bad.to_str().unwrap(),
        ] {
            args.push(a.to_string());
        }
        fails(&args, dir.path(), &[name, want]);
    }
    // The exact outputs need --skin nurbs.
    let mut args = base_args(&p, &dir.path().join("again.ts"));
    for a in ["--horizon", "S", "--iges-out", igs.to_str().unwrap()] {
        args.push(a.to_string());
    }
    fails(&args, dir.path(), &["--skin nurbs"]);
}
