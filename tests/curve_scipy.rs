//! Agreement with SciPy: chord-length knots, not-a-knot / natural / clamped / periodic C2
//! splines
//! against `scipy.interpolate.CubicSpline` and `make_interp_spline`, from the committed
//! numbers in `testdata/reference/scipy_c2_refs.json` (regenerate with
//! `python3 testdata/reference/make_scipy_refs.py`).

use georibbon::curve::{parameterize, C2Spline, EndCondition, Parameterization};
use glam::DVec3;
use serde_json::Value;

const REL: f64 = 1e-9;

fn vecs(v: &Value) -> Vec<DVec3> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|p| {
            let a = p.as_array().expect("point");
            DVec3::new(
                a[0].as_f64().unwrap(),
                a[1].as_f64().unwrap(),
                a[2].as_f64().unwrap(),
            )
        })
        .collect()
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Compare vectors to REL relative to each reference vector's length, floored at 1e-6 of
/// the largest in the set and at `floor` (the size of this derivative for the case's
/// extent and domain: data extent / domain length^order), so values that are zero up to
/// rounding are compared absolutely at that scale.
fn compare(case: &str, what: &str, ts: &[f64], got: &[DVec3], want: &[DVec3], floor: f64) -> f64 {
    assert_eq!(got.len(), want.len());
    let big = want.iter().map(|v| v.length()).fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for i in 0..got.len() {
        let scale = want[i].length().max(1e-6 * big).max(floor);
        let rel = (got[i] - want[i]).length() / scale;
        worst = worst.max(rel);
        assert!(
            rel <= REL,
            "{case} {what} at t={}: got {} want {} (rel {rel:e})",
            ts[i],
            got[i],
            want[i]
        );
    }
    worst
}

#[test]
fn c2_matches_scipy_cubicspline_and_make_interp_spline() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/testdata/reference/scipy_c2_refs.json"
    ))
    .expect("reference file");
    let refs: Value = serde_json::from_str(&text).expect("json");
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for case in refs["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let closed = case["closed"].as_bool().unwrap();
        let pts = vecs(&case["points"]);
        let t_ref = nums(&case["t"]);
        let t = parameterize(&pts, Parameterization::ChordLength, closed).unwrap();
        assert_eq!(t.len(), t_ref.len(), "{name}");
        for (a, b) in t.iter().zip(&t_ref) {
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                "{name}: knot {a} vs scipy-side {b}"
            );
        }
        let ev = nums(&case["eval_t"]);
        let extent = pts
            .iter()
            .fold(0.0f64, |m, p| m.max((*p - pts[0]).length()));
        let len = t_ref[t_ref.len() - 1] - t_ref[0];
        let floor = |order: i32| extent / len.powi(order);
        for (bc, entry) in case["bc"].as_object().unwrap() {
            let s = match bc.as_str() {
                "not-a-knot" => {
                    C2Spline::interpolate(&t_ref, &pts, EndCondition::NotAKnot).unwrap()
                }
                "natural" => C2Spline::interpolate(&t_ref, &pts, EndCondition::Natural).unwrap(),
                "periodic" => C2Spline::interpolate_closed(&t_ref, &pts).unwrap(),
                "clamped" => {
                    let st = vecs(&Value::Array(vec![entry["start_tangent"].clone()]))[0];
                    let en = vecs(&Value::Array(vec![entry["end_tangent"].clone()]))[0];
                    C2Spline::interpolate(
                        &t_ref,
                        &pts,
                        EndCondition::Clamped { start: st, end: en },
                    )
                    .unwrap()
                }
                other => panic!("unknown bc {other}"),
            };
            let label = format!("{name}/{bc}");
            let v: Vec<DVec3> = ev.iter().map(|&x| s.eval(x)).collect();
            worst = worst.max(compare(
                &label,
                "value",
                &ev,
                &v,
                &vecs(&entry["value"]),
                floor(0),
            ));
            let many = s.eval_many(&ev);
            assert_eq!(many, v, "{label}: eval_many differs from eval");
            let d1: Vec<DVec3> = ev.iter().map(|&x| s.derivative(x, 1)).collect();
            worst = worst.max(compare(
                &label,
                "d1",
                &ev,
                &d1,
                &vecs(&entry["d1"]),
                floor(1),
            ));
            let d2: Vec<DVec3> = ev.iter().map(|&x| s.derivative(x, 2)).collect();
            worst = worst.max(compare(
                &label,
                "d2",
                &ev,
                &d2,
                &vecs(&entry["d2"]),
                floor(2),
            ));
            if let Some(mt) = entry.get("make_interp_spline_t") {
                let mt = nums(mt);
                let mv: Vec<DVec3> = mt.iter().map(|&x| s.eval(x)).collect();
                worst = worst.max(compare(
                    &label,
                    "make_interp_spline",
                    &mt,
                    &mv,
                    &vecs(&entry["make_interp_spline_value"]),
                    floor(0),
                ));
            }
            compared += 1;
        }
    }
    assert!(compared >= 26, "only {compared} reference splines compared");
    eprintln!("worst relative deviation from SciPy: {worst:e}");
}
