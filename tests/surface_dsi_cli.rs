//! `georibbon dsi` on TSurfs written here and on a third-party TSurf: vertex and
//! triangle counts, properties, header and CRS survive; constraint points pull the
//! surface; bad input exits 2 with one clear message and writes nothing.

mod common;

use std::path::{Path, PathBuf};

use georibbon::demo::SplitMix64;
use georibbon::gocad::{self, CoordinateSystem, Object, PLine, TSurf, VSet};
use glam::DVec3;

/// A 20 x 15 grid at 10 m spacing at UTM-like coordinates, z = a bump plus noise, in two
/// TFACE parts, with a property and a CRS.
fn noisy_tsurf() -> TSurf {
    let (nx, ny) = (20, 15);
    let origin = DVec3::new(500_000.0, 7_000_000.0, 300.0);
    let mut rng = SplitMix64::new(11);
    let mut points = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = (10.0 * i as f64, 10.0 * j as f64);
            let z = 20.0 * (-((x - 95.0).powi(2) + (y - 70.0).powi(2)) / 5000.0).exp();
            points.push(origin + DVec3::new(x, y, z + rng.normal()));
        }
    }
    let mut triangles = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let v = j * nx + i;
            triangles.push([v, v + 1, v + nx + 1]);
            triangles.push([v, v + nx + 1, v + nx]);
        }
    }
    let n = points.len();
    let mut ts = TSurf::from_triangles("bumpy", points, triangles)
        .with_crs(CoordinateSystem::new("UTM-33N"));
    let values: Vec<f64> = (0..n).map(|v| v as f64 * 0.5).collect();
    ts.add_property("porosity", 1, values).unwrap();
    ts
}

fn tri_count(o: &Object) -> usize {
    o.triangle_count()
}

fn run_ok(args: &[&str]) -> String {
    let out = common::georibbon(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{args:?} failed: {stderr}");
    stderr
}

/// Assert exit 2, no panic, every needle in stderr, and no file at `out`.
fn run_fails(args: &[&str], out: &Path, needles: &[&str]) {
    let res = common::georibbon(args);
    let stderr = String::from_utf8_lossy(&res.stderr).into_owned();
    assert_eq!(res.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert_eq!(
        stderr.trim().lines().count(),
        1,
        "not one message: {stderr}"
    );
    for n in needles {
        assert!(stderr.contains(n), "stderr lacks {n:?}: {stderr}");
    }
    assert!(!out.exists(), "{} written despite the error", out.display());
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn dsi_cli_smooths_and_keeps_everything_else() {
    let tmp = tempfile::tempdir().unwrap();
    let (inp, out) = (tmp.path().join("in.ts"), tmp.path().join("out.ts"));
    let ts = noisy_tsurf();
    let mut ts2 = ts.clone();
    ts2.header.name = "second".into();
    gocad::write_path(&inp, &[Object::TSurf(ts.clone()), Object::TSurf(ts2)]).unwrap();
    let stderr = run_ok(&["dsi", s(&inp), "-o", s(&out)]);
    assert!(
        stderr.contains("TSurf 'bumpy'") && stderr.contains("TSurf 'second'"),
        "{stderr}"
    );
    assert!(
        stderr.contains("iterations") && stderr.contains("residual"),
        "{stderr}"
    );
    let back = gocad::read_path(&out).unwrap();
    assert_eq!(back.len(), 2);
    // The writer completes the property declarations with gOcad's defaults.
    let before = Object::TSurf(ts.clone()).with_gocad_defaults();
    for o in &back {
        assert_eq!(o.vertex_count(), before.vertex_count());
        assert_eq!(tri_count(o), tri_count(&before));
        assert_eq!(
            o.properties(),
            before.properties(),
            "properties of {}",
            o.name()
        );
        assert_eq!(o.crs(), before.crs());
        let Object::TSurf(t) = o else {
            panic!("not a TSurf")
        };
        assert_eq!(t.parts, ts.parts);
        // The border stays put, the interior is smoother: the sum of squared
        // umbrella lengths in z falls.
        let rough = |p: &[DVec3]| -> f64 {
            let nx = 20;
            (1..14)
                .flat_map(|j| (1..19).map(move |i| j * nx + i))
                .map(|v| {
                    let m = (p[v - 1].z + p[v + 1].z + p[v - nx].z + p[v + nx].z) / 4.0;
                    (m - p[v].z).powi(2)
                })
                .sum()
        };
        assert_eq!(t.points[0], ts.points[0]);
        let (r0, r1) = (rough(&ts.points), rough(&t.points));
        assert!(r1 < 0.2 * r0, "roughness {r0} -> {r1}");
    }
}

#[test]
fn dsi_cli_reports_the_solver_that_ran() {
    let tmp = tempfile::tempdir().unwrap();
    let inp = tmp.path().join("in.ts");
    gocad::write_path(&inp, &[Object::TSurf(noisy_tsurf())]).unwrap();
    let mut z = Vec::new();
    for (solver, says) in [
        ("cg", "conjugate gradients"),
        ("cholesky", "cholesky, 0 iterations"),
        ("auto", "conjugate gradients"),
    ] {
        let out = tmp.path().join(format!("{solver}.ts"));
        let stderr = run_ok(&["dsi", s(&inp), "-o", s(&out), "--solver", solver]);
        assert!(stderr.contains(says), "--solver {solver}: {stderr}");
        z.push(gocad::read_path(&out).unwrap()[0].points().to_vec());
    }
    // Same answer to far below a millimetre, whichever solver ran.
    for (a, b) in z[0].iter().zip(&z[1]) {
        assert!(a.distance(*b) < 1e-6, "cg {a} vs cholesky {b}");
    }
}

#[test]
fn dsi_cli_pulls_toward_constraints_from_csv_and_vset() {
    let tmp = tempfile::tempdir().unwrap();
    let inp = tmp.path().join("in.ts");
    let ts = noisy_tsurf();
    gocad::write_path(&inp, &[Object::TSurf(ts.clone())]).unwrap();
    // A point 30 m above the middle vertex (i = 10, j = 7).
    let mid = 7 * 20 + 10;
    let target = ts.points[mid] + DVec3::new(0.0, 0.0, 30.0);
    let csv = tmp.path().join("pts.csv");
    std::fs::write(
        &csv,
        format!("x,y,z\n{},{},{}\n", target.x, target.y, target.z),
    )
    .unwrap();
    let vs = tmp.path().join("pts.vs");
    gocad::write_path(&vs, &[Object::VSet(VSet::new("pts", vec![target]))]).unwrap();
    let plain = tmp.path().join("plain.ts");
    run_ok(&["dsi", s(&inp), "-o", s(&plain)]);
    let z_plain = gocad::read_path(&plain).unwrap()[0].points()[mid].z;
    for src in [&csv, &vs] {
        let out: PathBuf = tmp.path().join(format!(
            "out-{}.ts",
            src.extension().unwrap().to_str().unwrap()
        ));
        run_ok(&[
            "dsi",
            s(&inp),
            "-o",
            s(&out),
            "--constraints",
            s(src),
            "--constraint-weight",
            "100",
        ]);
        let z = gocad::read_path(&out).unwrap()[0].points()[mid].z;
        // The anchor is the surface point nearest the target, on a triangle next to the
        // middle vertex, not the vertex itself: the vertex ends near the target, not on it.
        assert!(
            z > z_plain + 20.0 && (z - target.z).abs() < 3.0,
            "{}: middle vertex at {z}, unconstrained {z_plain}, target {}",
            src.display(),
            target.z
        );
    }
}

#[test]
fn dsi_cli_on_a_third_party_tsurf_keeps_counts_and_properties() {
    let Some(file) = common::realdata_file("gocad/opengeode_geosciencesio/ts-2props.ts") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let before = gocad::read_path(&file).unwrap();
    for fixed in ["border", "none"] {
        let out = tmp.path().join(format!("out-{fixed}.ts"));
        run_ok(&["dsi", s(&file), "-o", s(&out), "--fixed", fixed]);
        let after = gocad::read_path(&out).unwrap();
        assert_eq!(after.len(), before.len());
        for (a, b) in after.iter().zip(&before) {
            assert_eq!(a.vertex_count(), b.vertex_count(), "{fixed}");
            assert_eq!(a.triangle_count(), b.triangle_count(), "{fixed}");
            assert_eq!(a.properties(), b.properties(), "{fixed}");
            assert_eq!(a.crs(), b.crs(), "{fixed}");
            assert_eq!(a.header(), b.header(), "{fixed}");
            if fixed == "border" {
                // Every vertex of this two-triangle patch is on its border.
                assert_eq!(a.points(), b.points());
            }
        }
    }
}

#[test]
fn dsi_cli_bad_input_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out.ts");
    let missing = tmp.path().join("missing.ts");
    run_fails(&["dsi", s(&missing), "-o", s(&out)], &out, &["missing.ts"]);

    let pl = tmp.path().join("line.pl");
    let line = PLine::from_polylines("trace", &[vec![DVec3::ZERO, DVec3::X, DVec3::Y]]);
    gocad::write_path(&pl, &[Object::PLine(line)]).unwrap();
    run_fails(
        &["dsi", s(&pl), "-o", s(&out)],
        &out,
        &["line.pl", "no TSurf", "PLine 'trace'"],
    );

    let inp = tmp.path().join("in.ts");
    gocad::write_path(&inp, &[Object::TSurf(noisy_tsurf())]).unwrap();
    run_fails(
        &["dsi", s(&inp), "-o", s(&out), "--data-weight", "-1"],
        &out,
        &["--data-weight", "-1", ">= 0"],
    );
    run_fails(
        &["dsi", s(&inp), "-o", s(&out), "--data-weight", "NaN"],
        &out,
        &["--data-weight", "NaN"],
    );
    run_fails(
        &[
            "dsi",
            s(&inp),
            "-o",
            s(&out),
            "--fixed",
            "none",
            "--data-weight",
            "0",
        ],
        &out,
        &["in.ts", "TSurf 'bumpy'", "singular"],
    );
    let bad_csv = tmp.path().join("bad.csv");
    std::fs::write(&bad_csv, "x,y,z\n1,2,oops\n").unwrap();
    run_fails(
        &["dsi", s(&inp), "-o", s(&out), "--constraints", s(&bad_csv)],
        &out,
        &["bad.csv", "oops"],
    );
    run_fails(
        &["dsi", s(&inp), "-o", s(&inp)],
        &out,
        &["refusing to write over the input"],
    );
}

/// A planar (tilted) 25 x 20 grid at UTM-like coordinates, diagonals at random.
fn planar_tsurf(rng: &mut SplitMix64) -> TSurf {
    let (nx, ny) = (25, 20);
    let origin = DVec3::new(650_000.0, 7_400_000.0, 250.0);
    let mut points = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = (12.0 * i as f64, 12.0 * j as f64);
            points.push(origin + DVec3::new(x, y, 0.3 * x - 0.1 * y));
        }
    }
    let mut triangles = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let v = j * nx + i;
            if rng.uniform() < 0.5 {
                triangles.push([v, v + 1, v + nx + 1]);
                triangles.push([v, v + nx + 1, v + nx]);
            } else {
                triangles.push([v, v + 1, v + nx]);
                triangles.push([v + 1, v + nx + 1, v + nx]);
            }
        }
    }
    TSurf::from_triangles("plane", points, triangles)
}

#[test]
fn dsi_cli_property_reproduces_a_linear_field_from_scattered_controls() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let mut rng = SplitMix64::new(2015);
    let ts = planar_tsurf(&mut rng);
    let f = |p: DVec3| 3.5 + 0.012 * (p.x - 650_000.0) - 0.004 * (p.y - 7_400_000.0);
    let input = d.join("plane.ts");
    gocad::write_path(&input, &[Object::TSurf(ts.clone())]).unwrap();
    // 30 controls at random points inside random triangles, and a VSet of the same.
    let tris = ts.parts[0].triangles.clone();
    let mut csv = String::from("x,y,z,grade\n");
    let mut pts = Vec::new();
    for _ in 0..30 {
        let t = tris[(rng.uniform() * tris.len() as f64) as usize];
        let (a, b) = (rng.uniform(), rng.uniform());
        let (a, b) = if a + b > 1.0 {
            (1.0 - a, 1.0 - b)
        } else {
            (a, b)
        };
        let p = ts.points[t[0]] * (1.0 - a - b) + ts.points[t[1]] * a + ts.points[t[2]] * b;
        csv.push_str(&format!(
            "{:.17},{:.17},{:.17},{:.17}\n",
            p.x,
            p.y,
            p.z,
            f(p)
        ));
        pts.push(p);
    }
    let values_csv = d.join("grade.csv");
    std::fs::write(&values_csv, csv).unwrap();
    let mut vs = VSet::new("controls", pts.clone());
    vs.add_property("au_ppm", 1, pts.iter().map(|&p| f(p)).collect())
        .unwrap();
    let values_vs = d.join("grade.vs");
    gocad::write_path(&values_vs, &[Object::VSet(vs)]).unwrap();
    for (values, field) in [(&values_csv, None), (&values_vs, Some("au_ppm"))] {
        let out = d.join("out.ts");
        let mut args = vec![
            "dsi",
            s(&input),
            "-o",
            s(&out),
            "--property",
            "grade",
            "--values",
            s(values),
        ];
        if let Some(f) = field {
            args.extend(["--value-field", f]);
        }
        let log = run_ok(&args);
        let back = gocad::read_path(&out).unwrap();
        let Object::TSurf(got) = &back[0] else {
            panic!("a TSurf")
        };
        assert_eq!(got.points, ts.points, "the geometry is kept");
        let p = got.property("grade").expect("grade property");
        for (v, (q, val)) in got.points.iter().zip(&p.values).enumerate() {
            assert!(
                (val - f(*q)).abs() <= 1e-9,
                "{}: vertex {v} at {q}: {val} vs {}; {log}",
                values.display(),
                f(*q)
            );
        }
    }
}
