//! Every curve kind converts exactly to a NURBS: de Boor on the NURBS, de Casteljau on
//! the curve's Bézier pieces, and the curve's own evaluation agree; the intermediate
//! (phantom) nodes are the inner Bézier points.

use georibbon::curve::{
    parameterize, Bezier, C1Options, C1Spline, C2Spline, EndCondition, G2Spline, ParamCurve,
    Parameterization, RationalBezier, RationalC2Spline, Shape, TangentMethod,
};
use glam::DVec3;

fn nodes() -> Vec<DVec3> {
    vec![
        DVec3::new(512_000.0, 6_540_000.0, 300.0),
        DVec3::new(512_020.0, 6_540_030.0, 310.0),
        DVec3::new(512_050.0, 6_540_032.0, 305.0),
        DVec3::new(512_060.0, 6_540_005.0, 290.0),
        DVec3::new(512_085.0, 6_539_995.0, 280.0),
        DVec3::new(512_100.0, 6_540_025.0, 295.0),
    ]
}

fn curves() -> Vec<(String, Box<dyn ParamCurve>)> {
    let p = nodes();
    let t = parameterize(&p, Parameterization::ChordLength, false).unwrap();
    let tc = parameterize(&p, Parameterization::Centripetal, true).unwrap();
    let w = [1.0, 2.0, 0.5, 1.0, 3.0, 1.0];
    let kb = C1Options::default()
        .with_tangents(TangentMethod::CatmullRom)
        .with_shape(Shape::default().with_continuity(-0.5).with_bias(0.3));
    let v: Vec<(String, Box<dyn ParamCurve>)> = vec![
        ("bezier".into(), Box::new(Bezier::new(p.clone()).unwrap())),
        (
            "rational bezier".into(),
            Box::new(RationalBezier::new(&p, &w).unwrap()),
        ),
        (
            "c1".into(),
            Box::new(C1Spline::interpolate(&t, &p, &C1Options::default()).unwrap()),
        ),
        (
            "c1 corners".into(),
            Box::new(C1Spline::interpolate(&t, &p, &kb).unwrap()),
        ),
        (
            "c1 closed".into(),
            Box::new(C1Spline::interpolate_closed(&tc, &p, &kb).unwrap()),
        ),
        (
            "c2".into(),
            Box::new(C2Spline::interpolate(&t, &p, EndCondition::NotAKnot).unwrap()),
        ),
        (
            "c2 closed".into(),
            Box::new(C2Spline::interpolate_closed(&tc, &p).unwrap()),
        ),
        (
            "rational c2".into(),
            Box::new(RationalC2Spline::interpolate(&t, &p, &w, EndCondition::Natural).unwrap()),
        ),
        (
            "rational c2 closed".into(),
            Box::new(RationalC2Spline::interpolate_closed(&tc, &p, &w).unwrap()),
        ),
        (
            "g2".into(),
            Box::new(
                G2Spline::interpolate(
                    &t,
                    &p,
                    &[0.0, 3.0, 0.0, 8.0, 1.0, 0.0],
                    EndCondition::Bessel,
                )
                .unwrap(),
            ),
        ),
        (
            "g2 closed".into(),
            Box::new(G2Spline::interpolate_closed(&tc, &p, &[2.0; 6]).unwrap()),
        ),
    ];
    v
}

#[test]
fn every_curve_converts_exactly_to_nurbs() {
    for (name, c) in curves() {
        let nb = c.to_nurbs();
        let br = c.breakpoints();
        let segs = c.bezier_segments();
        assert_eq!(segs.len(), br.len() - 1, "{name}");
        assert_eq!(nb.breakpoints(), br, "{name}: NURBS breakpoints");
        nb.check_weights().unwrap();
        for (i, s) in segs.iter().enumerate() {
            let h = br[i + 1] - br[i];
            for k in 0..=16 {
                let u = k as f64 / 16.0;
                let t = br[i] + u * h;
                let a = c.eval(t);
                let b = s.eval(u);
                let d = nb.eval(t);
                // Coordinates near 6.5e6 m: 1e-14 relative is 6.5e-8 m (a few ulps; the
                // homogeneous forms multiply coordinates by weights before dividing).
                let tol = 1e-14 * a.abs().max_element();
                assert!(
                    (a - b).length() < tol,
                    "{name}: de Casteljau vs curve at t={t}: {a} vs {b}"
                );
                assert!(
                    (a - d).length() < tol,
                    "{name}: de Boor vs curve at t={t}: {a} vs {d}"
                );
                if k < 16 {
                    let da = c.derivative(t, 1);
                    let dd = nb.derivative(t, 1);
                    assert!(
                        (da - dd).length() < 1e-7 * da.length().max(1.0),
                        "{name}: derivative at t={t}"
                    );
                }
            }
        }
        let inter = c.intermediate_nodes();
        let deg = segs[0].degree();
        assert_eq!(
            inter.len(),
            segs.len() * (deg - 1),
            "{name}: intermediate node count"
        );
        if deg == 3 && !name.starts_with("rational") {
            // Inner Bézier points sit a third of the parameter span along the end tangents.
            for i in 0..segs.len() {
                let h = br[i + 1] - br[i];
                let want = c.eval(br[i]) + c.derivative(br[i], 1) * (h / 3.0);
                assert!(
                    (inter[2 * i] - want).length() < 1e-8,
                    "{name}: phantom node {} at span {i}",
                    2 * i
                );
            }
        }
    }
}

#[test]
fn closed_curves_close() {
    for (name, c) in curves() {
        if !name.contains("closed") {
            continue;
        }
        assert!(c.is_closed(), "{name}");
        let (a, b) = c.domain();
        assert!((c.eval(a) - c.eval(b)).length() < 1e-8, "{name}");
        assert!(
            (c.derivative(a, 1) - c.derivative(b, 1)).length() < 1e-8,
            "{name}: tangent at the seam"
        );
    }
}
