//! `georibbon curve` end to end: outputs, and each kind of bad input as a clear error.

use std::path::{Path, PathBuf};
use std::process::Command;

use georibbon::curve::{
    parameterize, C1Options, C1Spline, C2Spline, EndCondition, Parameterization, TangentMethod,
};
use glam::DVec3;

const NODES: &str = "x,y,z,w\n0,0,0,1\n1,2,0.5,2\n3,2.5,1,1\n4,0,0,1\n6,-1,2,1\n";

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_georibbon"))
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Run and return (success, stderr).
fn run(args: &[&str]) -> (bool, String) {
    let o = bin().args(args).output().unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn read_csv(p: &Path) -> Vec<[f64; 4]> {
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x,y,z"));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

#[test]
fn curve_cli_c2_csv_matches_library() {
    let d = tempfile::tempdir().unwrap();
    let inp = write(d.path(), "n.csv", NODES);
    let out = d.path().join("o.csv");
    let (ok, err) = run(&[
        "-q",
        "curve",
        "-i",
        inp.to_str().unwrap(),
        "--kind",
        "c2",
        "--ends",
        "natural",
        "--samples",
        "11",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let rows = read_csv(&out);
    assert_eq!(rows.len(), 11);
    let pts = nodes();
    let t = parameterize(&pts, Parameterization::ChordLength, false).unwrap();
    let s = C2Spline::interpolate(&t, &pts, EndCondition::Natural).unwrap();
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows[10][0], t[4], "t is on the curve's own knot scale");
    for r in &rows {
        let p = s.eval(r[0]);
        assert_eq!(
            [r[1], r[2], r[3]],
            [p.x, p.y, p.z],
            "full precision output at t={}",
            r[0]
        );
    }
}

#[test]
fn curve_cli_every_kind_writes_pline_and_vset() {
    let d = tempfile::tempdir().unwrap();
    let inp = write(d.path(), "n.csv", NODES);
    for kind in ["bezier", "rational-bezier", "c1", "c2", "rational-c2", "g2"] {
        for closed in [false, true] {
            let out = d.path().join(format!("{kind}{closed}.pl"));
            let vs = d.path().join(format!("{kind}{closed}.vs"));
            let mut a = vec![
                "-q",
                "curve",
                "-i",
                inp.to_str().unwrap(),
                "--kind",
                kind,
                "--tolerance",
                "0.01",
                "-o",
                out.to_str().unwrap(),
                "--nodes-out",
                vs.to_str().unwrap(),
            ];
            if closed {
                a.push("--closed");
            }
            let (ok, err) = run(&a);
            assert!(ok, "{kind} closed={closed}: {err}");
            let pl = std::fs::read_to_string(&out).unwrap();
            assert!(
                pl.starts_with("GOCAD PLine 1\n") && pl.ends_with("END\n"),
                "{kind}"
            );
            let nv = pl
                .lines()
                .filter(|l| l.starts_with("VRTX") || l.starts_with("PVRTX"))
                .count();
            // The project's reader agrees, and the samples carry their parameter t.
            let objs = georibbon::gocad::read_path(&out).unwrap();
            assert_eq!(objs[0].segment_count(), if closed { nv } else { nv - 1 });
            assert!(objs[0].properties().iter().any(|p| p.name == "t"), "{kind}");
            let ns = pl.lines().filter(|l| l.starts_with("SEG")).count();
            assert_eq!(
                ns,
                if closed { nv } else { nv - 1 },
                "{kind} closed={closed}"
            );
            let v = std::fs::read_to_string(&vs).unwrap();
            let nodes = v
                .lines()
                .filter(|l| l.starts_with("PVRTX") && l.ends_with(" 0"))
                .count();
            assert_eq!(nodes, 5, "{kind}");
        }
    }
}

#[test]
fn curve_cli_bad_input_is_a_clear_error() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let out = dir.join("o.csv");
    let o = out.to_str().unwrap();
    let cases: Vec<(PathBuf, Vec<&str>, &str)> = vec![
        (
            write(dir, "one.csv", "x,y,z\n1,2,3\n"),
            vec!["--kind", "c2"],
            "at least 2 nodes, got 1",
        ),
        (
            write(dir, "two.csv", "x,y,z\n1,2,3\n2,2,3\n"),
            vec!["--kind", "c2", "--closed"],
            "at least 3 nodes, got 2",
        ),
        (
            write(dir, "nan.csv", "x,y,z\n0,0,0\n1,NaN,1\n2,0,0\n"),
            vec!["--kind", "c1"],
            "nan.csv, line 3, field \"y\": value \"NaN\" is not a finite number",
        ),
        (
            write(dir, "inf.csv", "x,y,z\n0,0,0\n1,inf,1\n"),
            vec!["--kind", "c2"],
            "inf.csv, line 3, field \"y\": value \"inf\" is not a finite number",
        ),
        (
            write(dir, "dup.csv", "x,y,z\n0,0,0\n1,1,1\n1,1,1\n2,0,0\n"),
            vec!["--kind", "c2"],
            "dup.csv: the nodes on lines 3 and 4 coincide at (1, 1, 1)",
        ),
        (
            write(dir, "abc.csv", "x,y,z\n0,0,0\n1,abc,1\n"),
            vec!["--kind", "c2"],
            "abc.csv, line 3, field \"y\": value \"abc\" is not a number",
        ),
        (
            write(dir, "noz.csv", "x,y\n0,0\n1,1\n"),
            vec!["--kind", "c2"],
            "noz.csv: no field \"z\" (the z field); the file has: x, y",
        ),
        (
            write(dir, "w0.csv", "x,y,z,w\n0,0,0,1\n1,1,0,0\n2,0,0,1\n"),
            vec!["--kind", "rational-c2"],
            "weight 1 is 0",
        ),
        (
            write(dir, "wneg.csv", "x,y,z,w\n0,0,0,1\n1,1,0,-1\n2,0,0,1\n"),
            vec!["--kind", "rational-bezier"],
            "weight 1 is -1",
        ),
        (
            write(
                dir,
                "wdiv.csv",
                "x,y,z,w\n0,0,0,1\n1,2,0.5,1000\n3,2.5,1,0.001\n4,0,0,1000\n6,-1,2,1\n",
            ),
            vec!["--kind", "rational-c2", "--ends", "natural"],
            "would diverge",
        ),
        (
            write(dir, "ok.csv", NODES),
            vec!["--kind", "c2", "--ends", "sideways"],
            "invalid value 'sideways' for '--ends",
        ),
        (
            write(dir, "ok2.csv", NODES),
            vec!["--kind", "c2", "--tangents", "akima"],
            "--tangents does not apply to a c2 curve",
        ),
        (
            write(dir, "ok3.csv", NODES),
            vec!["--kind", "c1", "--tension", "2"],
            "invalid tension 2",
        ),
        (
            write(dir, "ok4.csv", NODES),
            vec!["--kind", "c2", "--ends", "clamped"],
            "needs --start-tangent and --end-tangent",
        ),
        (
            write(dir, "ok5.csv", NODES),
            vec!["--kind", "c2", "--closed", "--ends", "natural"],
            "--ends does not apply to a closed c2 curve",
        ),
        (
            write(dir, "ok6.csv", NODES),
            vec!["--kind", "c2", "--weight-column", "q"],
            "--weight-column does not apply",
        ),
        (
            write(dir, "ok7.csv", NODES),
            vec!["--kind", "rational-c2", "--weight-column", "q"],
            "ok7.csv: no field \"q\" (the weight field)",
        ),
    ];
    for (inp, extra, want) in cases {
        let mut a = vec![
            "curve",
            "-i",
            inp.to_str().unwrap(),
            "--samples",
            "5",
            "-o",
            o,
        ];
        a.extend(extra.iter());
        let (ok, err) = run(&a);
        assert!(!ok, "{inp:?} {extra:?} should fail");
        assert!(
            err.contains(want),
            "{inp:?} {extra:?}: wanted '{want}' in: {err}"
        );
        assert!(!out.exists(), "{inp:?}: output written despite the error");
    }
    // Explicit merging turns the duplicate error into a curve through 3 nodes.
    let dup = dir.join("dup.csv");
    let (ok, err) = run(&[
        "-q",
        "curve",
        "-i",
        dup.to_str().unwrap(),
        "--kind",
        "c2",
        "--merge-duplicates",
        "0",
        "--samples",
        "3",
        "-o",
        o,
    ]);
    assert!(ok, "{err}");
}

#[test]
fn curve_cli_arc_length_sampling_is_equally_spaced() {
    let d = tempfile::tempdir().unwrap();
    // A quarter circle of radius 2 as a rational quadratic Bézier.
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let inp = write(
        d.path(),
        "arc.csv",
        &format!("x,y,z,w\n2,0,0,1\n2,2,0,{s}\n0,2,0,1\n"),
    );
    let out = d.path().join("a.csv");
    let (ok, err) = run(&[
        "-q",
        "curve",
        "-i",
        inp.to_str().unwrap(),
        "--kind",
        "rational-bezier",
        "--samples",
        "7",
        "--by-arc-length",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let rows = read_csv(&out);
    for (k, r) in rows.iter().enumerate() {
        let ang = r[2].atan2(r[1]);
        assert!(
            (ang - std::f64::consts::FRAC_PI_2 * k as f64 / 6.0).abs() < 1e-8,
            "sample {k}: {ang}"
        );
        assert!(((r[1] * r[1] + r[2] * r[2]).sqrt() - 2.0).abs() < 1e-12);
    }
}

#[test]
fn curve_cli_clamped_ends_set_the_end_tangents() {
    let d = tempfile::tempdir().unwrap();
    let inp = write(d.path(), "n.csv", NODES);
    let out = d.path().join("c.csv");
    let (ok, err) = run(&[
        "-q",
        "curve",
        "-i",
        inp.to_str().unwrap(),
        "--kind",
        "c2",
        "--ends",
        "clamped",
        "--start-tangent",
        "-1,0,0",
        "--end-tangent",
        "0,0,1",
        "--samples",
        "100001",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let rows = read_csv(&out);
    // One-sided difference quotients at both ends approximate the given tangents.
    let fd = |a: &[f64; 4], b: &[f64; 4]| {
        DVec3::new(b[1] - a[1], b[2] - a[2], b[3] - a[3]) / (b[0] - a[0])
    };
    let s = fd(&rows[0], &rows[1]);
    let e = fd(&rows[rows.len() - 2], &rows[rows.len() - 1]);
    assert!(
        (s - DVec3::new(-1.0, 0.0, 0.0)).length() < 1e-3,
        "start tangent {s}"
    );
    assert!(
        (e - DVec3::new(0.0, 0.0, 1.0)).length() < 1e-3,
        "end tangent {e}"
    );
    let (ok, err) = run(&[
        "curve",
        "-i",
        inp.to_str().unwrap(),
        "--kind",
        "c2",
        "--ends",
        "clamped",
        "--start-tangent",
        "1,0",
        "--end-tangent",
        "0,0,1",
        "--samples",
        "3",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        !ok && err.contains("--start-tangent needs three comma-separated numbers"),
        "{err}"
    );
}

/// The nodes of [`NODES`].
fn nodes() -> Vec<DVec3> {
    NODES
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            DVec3::new(v[0], v[1], v[2])
        })
        .collect()
}

#[test]
fn curve_cli_choice_names_select_the_library_variants() {
    // The command-line names of --param, --ends and --tangents are part of the
    // interface: each must keep selecting its library variant, bit for bit.
    let d = tempfile::tempdir().unwrap();
    let inp = write(d.path(), "n.csv", NODES);
    let pts = nodes();
    let chord = parameterize(&pts, Parameterization::ChordLength, false).unwrap();
    let (ts, te) = (DVec3::new(-1.0, 0.0, 0.0), DVec3::new(0.0, 0.0, 1.0));
    type Eval = Box<dyn Fn(f64) -> DVec3>;
    let c2 = |t: &[f64], e: EndCondition| -> Eval {
        let s = C2Spline::interpolate(t, &pts, e).unwrap();
        Box::new(move |u| s.eval(u))
    };
    let c1 = |m: TangentMethod| -> Eval {
        let o = C1Options::default().with_tangents(m);
        let s = C1Spline::interpolate(&chord, &pts, &o).unwrap();
        Box::new(move |u| s.eval(u))
    };
    let param = |name: &'static str, p: Parameterization| {
        let t = parameterize(&pts, p, false).unwrap();
        let end = *t.last().unwrap();
        (
            vec!["--kind", "c2", "--ends", "natural", "--param", name],
            end,
            c2(&t, EndCondition::Natural),
        )
    };
    let ends = |name: &'static str, e: EndCondition| {
        let mut a = vec!["--kind", "c2", "--ends", name];
        if name == "clamped" {
            a.extend(["--start-tangent", "-1,0,0", "--end-tangent", "0,0,1"]);
        }
        (a, chord[4], c2(&chord, e))
    };
    let tangents = |name: &'static str, m: TangentMethod| {
        (vec!["--kind", "c1", "--tangents", name], chord[4], c1(m))
    };
    let groups = [
        vec![
            param("uniform", Parameterization::Uniform),
            param("chord", Parameterization::ChordLength),
            param("centripetal", Parameterization::Centripetal),
            param("foley", Parameterization::Foley),
        ],
        vec![
            ends("bessel", EndCondition::Bessel),
            ends("natural", EndCondition::Natural),
            ends("clamped", EndCondition::Clamped { start: ts, end: te }),
            ends("not-a-knot", EndCondition::NotAKnot),
        ],
        vec![
            tangents("bessel", TangentMethod::Bessel),
            tangents("catmull-rom", TangentMethod::CatmullRom),
            tangents("fmill", TangentMethod::Fmill),
            tangents("akima", TangentMethod::Akima),
        ],
    ];
    for group in &groups {
        let mut seen: Vec<(String, Vec<[f64; 4]>)> = Vec::new();
        for (k, (extra, end, eval)) in group.iter().enumerate() {
            let out = d.path().join(format!("{k}.csv"));
            let mut a = vec!["-q", "curve", "-i", inp.to_str().unwrap()];
            a.extend(extra.iter());
            a.extend(["--samples", "9", "-o", out.to_str().unwrap()]);
            let (ok, err) = run(&a);
            assert!(ok, "{extra:?}: {err}");
            let rows = read_csv(&out);
            assert_eq!(
                rows.last().map(|r| r[0]),
                Some(*end),
                "{extra:?}: last knot"
            );
            for r in &rows {
                let p = eval(r[0]);
                assert_eq!(
                    [r[1], r[2], r[3]],
                    [p.x, p.y, p.z],
                    "{extra:?} at t={}",
                    r[0]
                );
            }
            // The choices in a group give different curves here, so a name mapped to
            // the wrong variant cannot pass the comparison above.
            for (other, o) in &seen {
                assert_ne!(&rows, o, "{extra:?} gives the same samples as {other}");
            }
            seen.push((format!("{extra:?}"), rows));
        }
    }
}
