//! `georibbon patch coons` end to end: four boundary PLines written by the test, the
//! patch's tessellation and exact outputs read back, and bad input refused.

mod common;

use std::path::{Path, PathBuf};

use georibbon::gocad::{self, Object, PLine};
use glam::DVec3;

fn write_line(dir: &Path, name: &str, pts: &[DVec3]) -> PathBuf {
    let p = dir.join(name);
    let pl = PLine::from_polylines(name, &[pts.to_vec()]);
    gocad::write_path(&p, &[Object::PLine(pl)]).expect("write PLine");
    p
}

fn run(args: &[&str]) -> (i32, String) {
    let r = common::georibbon(args);
    (
        r.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&r.stderr).into_owned(),
    )
}

/// Corners at UTM coordinates and four curved edges (two "traces", two "ribs").
fn boundary(dir: &Path) -> (Vec<PathBuf>, [DVec3; 4]) {
    let c = [
        DVec3::new(500_000.0, 4_100_000.0, 300.0),
        DVec3::new(500_800.0, 4_100_050.0, 320.0),
        DVec3::new(500_850.0, 4_100_700.0, 250.0),
        DVec3::new(499_980.0, 4_100_650.0, 280.0),
    ];
    let bend = |a: DVec3, b: DVec3, h: f64| -> Vec<DVec3> {
        (0..=8)
            .map(|i| {
                let t = i as f64 / 8.0;
                a.lerp(b, t) + DVec3::new(0.0, 0.0, h * (std::f64::consts::PI * t).sin())
            })
            .collect()
    };
    let files = vec![
        write_line(dir, "a.pl", &bend(c[0], c[1], 40.0)),
        // Given backwards (corner 3 to corner 2): the patch turns it.
        write_line(dir, "b.pl", &bend(c[2], c[1], -25.0)),
        write_line(dir, "c.pl", &bend(c[2], c[3], 30.0)),
        write_line(dir, "d.pl", &bend(c[3], c[0], -10.0)),
    ];
    (files, c)
}

#[test]
fn patch_coons_reproduces_its_boundary_polylines() {
    let dir = tempfile::tempdir().expect("tmp");
    let (files, corners) = boundary(dir.path());
    let out = dir.path().join("patch.ts");
    let igs = dir.path().join("patch.igs");
    let f: Vec<&str> = files.iter().map(|p| p.to_str().unwrap()).collect();
    let (code, stderr) = run(&[
        "patch",
        "coons",
        "--curves",
        f[0],
        f[1],
        f[2],
        f[3],
        "--tolerance",
        "0.1",
        "-o",
        out.to_str().unwrap(),
        "--iges-out",
        igs.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let objs = gocad::read_path(&out).expect("read");
    let Object::TSurf(ts) = &objs[0] else {
        panic!("not a TSurf")
    };
    // Every vertex of every boundary polyline is a vertex of the tessellation (a
    // degree-1 Coons patch has its polylines' vertices on its grid lines), to rounding.
    for file in &files {
        let pl = gocad::read_path(file).expect("line");
        for q in pl[0].points() {
            let d = ts
                .points
                .iter()
                .map(|p| (*p - *q).length())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < 1e-6,
                "{}: vertex {q} is {d} m from the patch",
                file.display()
            );
        }
    }
    for c in corners {
        assert!(
            ts.points.iter().any(|p| (*p - c).length() < 1e-6),
            "corner {c}"
        );
    }
    assert!(std::fs::read_to_string(&igs)
        .expect("igs")
        .lines()
        .all(|l| l.len() == 80));
}

#[test]
fn patch_coons_bad_input_is_named_and_nothing_is_written() {
    let dir = tempfile::tempdir().expect("tmp");
    let (files, _) = boundary(dir.path());
    let f: Vec<&str> = files.iter().map(|p| p.to_str().unwrap()).collect();
    let out = dir.path().join("patch.ts");
    let o = out.to_str().unwrap();
    let fails = |args: &[&str], wants: &[&str]| {
        let before = common::files_in(dir.path());
        let (code, stderr) = run(args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        for w in wants {
            assert!(stderr.contains(w), "missing {w:?} in: {stderr}");
        }
        assert_eq!(
            common::files_in(dir.path()),
            before,
            "{args:?} wrote something"
        );
    };
    fails(
        &["patch", "coons", "--curves", f[0], f[1], f[2], "-o", o],
        &["exactly 4 boundary curves", "got 3"],
    );
    // Curve 3 moved 12 m up at its start: corner 2-3 misses, the others meet.
    let moved = write_line(
        dir.path(),
        "c_moved.pl",
        &[
            DVec3::new(500_850.0, 4_100_700.0, 262.0),
            DVec3::new(499_980.0, 4_100_650.0, 280.0),
        ],
    );
    let before = common::files_in(dir.path());
    let (code, stderr) = run(&[
        "patch",
        "coons",
        "--curves",
        f[0],
        f[1],
        moved.to_str().unwrap(),
        f[3],
        "-o",
        o,
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("curve 2 ends at (500850, 4100700, 250) but curve 3 starts at (500850, 4100700, 262), 12 m apart")
            && stderr.contains("3 = ")
            && !stderr.contains("curve 3 ends"),
        "{stderr}"
    );
    assert_eq!(common::files_in(dir.path()), before);
    fails(
        &[
            "patch",
            "coons",
            "--curves",
            f[0],
            f[1],
            f[2],
            f[3],
            "-o",
            dir.path().join("p.pl").to_str().unwrap(),
        ],
        &["p.pl", "name it .ts"],
    );
    fails(
        &[
            "patch",
            "coons",
            "--curves",
            f[0],
            f[1],
            f[2],
            f[3],
            "-o",
            o,
            "--iges-out",
            dir.path().join("p.step").to_str().unwrap(),
        ],
        &["p.step", ".igs, .iges"],
    );
    // A curve with a repeated vertex (vertices 2 and 3, 1-based).
    let dup = write_line(
        dir.path(),
        "dup.pl",
        &[
            DVec3::new(500_000.0, 4_100_000.0, 300.0),
            DVec3::new(500_400.0, 4_100_020.0, 310.0),
            DVec3::new(500_400.0, 4_100_020.0, 310.0),
            DVec3::new(500_800.0, 4_100_050.0, 320.0),
        ],
    );
    fails(
        &[
            "patch",
            "coons",
            "--curves",
            dup.to_str().unwrap(),
            f[1],
            f[2],
            f[3],
            "-o",
            o,
        ],
        &["dup.pl: vertices 2 and 3 coincide at (500400, 4100020, 310)"],
    );
}
