//! Property tests of the curve toolkit on random node sets, including nearly-closed and
//! nearly-collinear ones.

use georibbon::curve::{
    arc_length, arc_length_between, nearest, parameterize, sample_by_arc_length,
    sample_by_tolerance, Bezier, C1Options, C1Spline, C2Spline, CurveError, EndCondition, G2Spline,
    Nurbs, ParamCurve, Parameterization, RationalBezier, RationalC2Spline, Shape, TangentMethod,
};
use glam::{DMat3, DVec3};
use proptest::prelude::*;

fn v3() -> impl Strategy<Value = DVec3> {
    (-100.0..100.0f64, -100.0..100.0f64, -100.0..100.0f64).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// Random node sets of three shapes: a random walk, a nearly closed loop (last node
/// within 1e-4 of the first, relative), and nearly collinear nodes (1e-7 off a line).
fn nodes() -> impl Strategy<Value = Vec<DVec3>> {
    let walk = prop::collection::vec(v3(), 2..25).prop_map(|steps| {
        let mut p = DVec3::new(500_000.0, 6_500_000.0, 300.0);
        steps
            .into_iter()
            .map(|s| {
                p += s;
                p
            })
            .collect::<Vec<_>>()
    });
    let loop_ = (
        4usize..20,
        1.0..50.0f64,
        prop::collection::vec(-0.2..0.2f64, 20),
    )
        .prop_map(|(n, r, jit)| {
            let mut v: Vec<DVec3> = (0..n)
                .map(|i| {
                    let a = i as f64 / (n - 1) as f64 * std::f64::consts::TAU * (1.0 - 1e-4);
                    DVec3::new(r * (1.0 + jit[i]) * a.cos(), r * a.sin(), jit[i] * r)
                })
                .collect();
            v[n - 1] =
                v[0] + (v[n - 1] - v[0]).normalize_or_zero() * r * 1e-4 + DVec3::splat(r * 1e-5);
            v
        });
    let line = (
        prop::collection::vec(0.1..10.0f64, 2..25),
        v3(),
        prop::collection::vec(-1.0..1.0f64, 25),
    )
        .prop_map(|(steps, dir, jit)| {
            let d = dir.normalize_or(DVec3::X);
            let side = d.any_orthonormal_vector();
            let mut s = 0.0;
            steps
                .iter()
                .enumerate()
                .map(|(i, st)| {
                    s += st;
                    d * s + side * (jit[i] * 1e-7)
                })
                .collect()
        });
    prop_oneof![walk, loop_, line]
}

fn scale(p: &[DVec3]) -> f64 {
    p.iter().map(|q| q.abs().max_element()).fold(1.0, f64::max)
}

fn extent(p: &[DVec3]) -> f64 {
    p.iter()
        .map(|q| (*q - p[0]).length())
        .fold(1e-300, f64::max)
}

/// Left and right limits of the `order`-th derivative at every interior breakpoint, from
/// the Bézier pieces (de Casteljau), scaled to the parameter.
fn jumps<C: ParamCurve>(c: &C, order: usize) -> Vec<(f64, DVec3, DVec3)> {
    let br = c.breakpoints();
    let segs = c.bezier_segments();
    let mut out = Vec::new();
    for i in 1..segs.len() {
        let hl = br[i] - br[i - 1];
        let hr = br[i + 1] - br[i];
        let l = segs[i - 1].derivative(1.0, order) / hl.powi(order as i32);
        let r = segs[i].derivative(0.0, order) / hr.powi(order as i32);
        out.push((br[i], l, r));
    }
    out
}

fn check_interpolates<C: ParamCurve>(
    c: &C,
    t: &[f64],
    p: &[DVec3],
    what: &str,
) -> Result<(), TestCaseError> {
    let s = scale(p);
    for (i, q) in p.iter().enumerate() {
        let e = (c.eval(t[i]) - *q).length();
        prop_assert!(
            e <= 1e-12 * s,
            "{}: node {} off by {:e} (scale {})",
            what,
            i,
            e,
            s
        );
    }
    Ok(())
}

fn check_continuity<C: ParamCurve>(
    c: &C,
    p: &[DVec3],
    max_order: usize,
    what: &str,
) -> Result<(), TestCaseError> {
    let ext = extent(p);
    let len = {
        let (a, b) = c.domain();
        b - a
    };
    for order in 1..=max_order {
        let unit = ext / len.powi(order as i32);
        for (t, l, r) in jumps(c, order) {
            let tol = 1e-7 * (unit + l.length().max(r.length()));
            prop_assert!(
                (l - r).length() <= tol,
                "{}: order {} jump at t={}: {} vs {}",
                what,
                order,
                t,
                l,
                r
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn prop_c2_interpolates_and_is_c2(p in nodes(), which in 0usize..4, closed in any::<bool>(), par in 0usize..4) {
        let param = [Parameterization::Uniform, Parameterization::ChordLength, Parameterization::Centripetal, Parameterization::Foley][par];
        let closed = closed && p.len() >= 3;
        let t = parameterize(&p, param, closed).unwrap();
        let ends = [EndCondition::Natural, EndCondition::NotAKnot, EndCondition::Bessel, EndCondition::Clamped { start: DVec3::X, end: DVec3::Y }][which];
        let s = if closed { C2Spline::interpolate_closed(&t, &p).unwrap() } else { C2Spline::interpolate(&t, &p, ends).unwrap() };
        let what = format!("{param:?} closed={closed} {ends:?} n={}", p.len());
        check_interpolates(&s, &t, &p, &what)?;
        check_continuity(&s, &p, 2, &what)?;
        // de Boor on the exact NURBS agrees with the spline.
        let nb = s.to_nurbs();
        let (a, b) = s.domain();
        for k in 0..=40 {
            let x = a + (b - a) * k as f64 / 40.0;
            prop_assert!((nb.eval(x) - s.eval(x)).length() <= 1e-9 * scale(&p), "{}: NURBS at {}", what, x);
        }
    }

    /// The one-call fit is the two-call fit, and evaluating many parameters at once is
    /// evaluating each, bit for bit: in order, shuffled, outside the domain and NaN.
    #[test]
    fn prop_through_and_eval_many_are_bit_identical(p in nodes(), closed in any::<bool>(), par in 0usize..4, raw in prop::collection::vec(-0.2..1.2f64, 0..60), seed in any::<u64>()) {
        let param = [Parameterization::Uniform, Parameterization::ChordLength, Parameterization::Centripetal, Parameterization::Foley][par];
        let closed = closed && p.len() >= 3;
        let t = parameterize(&p, param, closed).unwrap();
        let (s, one) = if closed {
            (C2Spline::interpolate_closed(&t, &p).unwrap(), C2Spline::through_closed(&p, param).unwrap())
        } else {
            (C2Spline::interpolate(&t, &p, EndCondition::NotAKnot).unwrap(), C2Spline::through(&p, param, EndCondition::NotAKnot).unwrap())
        };
        prop_assert_eq!(&s, &one, "{:?} closed={}", param, closed);
        let (a, b) = s.domain();
        // The given parameters (scaled onto the domain, a little beyond both ends), the
        // knots themselves, then all of them sorted, then shuffled, with a NaN inside.
        let mut ts: Vec<f64> = raw.iter().map(|u| a + (b - a) * u).collect();
        ts.extend_from_slice(s.knots());
        let mut sorted = ts.clone();
        sorted.sort_by(f64::total_cmp);
        let mut shuffled = ts.clone();
        let mut x = seed | 1;
        for i in (1..shuffled.len()).rev() {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            shuffled.swap(i, (x % (i as u64 + 1)) as usize);
        }
        shuffled.insert(shuffled.len() / 2, f64::NAN);
        for (label, ts) in [("given", &ts), ("sorted", &sorted), ("shuffled", &shuffled)] {
            let many = s.eval_many(ts);
            prop_assert_eq!(many.len(), ts.len());
            for (k, (&tk, m)) in ts.iter().zip(&many).enumerate() {
                let e = s.eval(tk);
                let same = m.to_array().iter().zip(e.to_array()).all(|(u, v)| u.to_bits() == v.to_bits());
                prop_assert!(same, "{} #{} t = {}: eval_many {:?} vs eval {:?} ({:?} closed={})", label, k, tk, m, e, param, closed);
            }
        }
    }

    #[test]
    fn prop_c2_affine_invariant(p in nodes(), m in prop::array::uniform9(-2.0..2.0f64), off in v3()) {
        let a = DMat3::from_cols_array(&m);
        prop_assume!(a.determinant().abs() > 1e-3);
        let t = parameterize(&p, Parameterization::ChordLength, false).unwrap();
        let q: Vec<DVec3> = p.iter().map(|x| a * *x + off).collect();
        let s = C2Spline::interpolate(&t, &p, EndCondition::NotAKnot).unwrap();
        let sq = C2Spline::interpolate(&t, &q, EndCondition::NotAKnot).unwrap();
        let (lo, hi) = s.domain();
        let sc = scale(&q) * 8.0;
        for k in 0..=30 {
            let x = lo + (hi - lo) * k as f64 / 30.0;
            prop_assert!((a * s.eval(x) + off - sq.eval(x)).length() <= 1e-10 * sc, "t={}", x);
        }
    }

    #[test]
    fn prop_c1_interpolates_and_is_c1(p in nodes(), m in 0usize..4, tension in -1.0..1.0f64, bias in -1.0..1.0f64, closed in any::<bool>()) {
        let closed = closed && p.len() >= 3;
        let t = parameterize(&p, Parameterization::Centripetal, closed).unwrap();
        let method = [TangentMethod::Bessel, TangentMethod::CatmullRom, TangentMethod::Fmill, TangentMethod::Akima][m];
        let o = C1Options::default().with_tangents(method).with_shape(Shape::default().with_tension(tension).with_bias(bias));
        let s = if closed { C1Spline::interpolate_closed(&t, &p, &o) } else { C1Spline::interpolate(&t, &p, &o) }.unwrap();
        let what = format!("{method:?} closed={closed} n={}", p.len());
        check_interpolates(&s, &t, &p, &what)?;
        check_continuity(&s, &p, 1, &what)?;
    }

    #[test]
    fn prop_g2_zero_tension_equals_c2_and_rational_equal_weights_equals_c2(p in nodes(), w in 0.1..10.0f64) {
        let t = parameterize(&p, Parameterization::ChordLength, false).unwrap();
        let c = C2Spline::interpolate(&t, &p, EndCondition::Natural).unwrap();
        let g = G2Spline::interpolate(&t, &p, &vec![0.0; p.len()], EndCondition::Natural).unwrap();
        let r = RationalC2Spline::interpolate(&t, &p, &vec![w; p.len()], EndCondition::Natural).unwrap();
        let (a, b) = c.domain();
        for k in 0..=30 {
            let x = a + (b - a) * k as f64 / 30.0;
            prop_assert_eq!(g.eval(x), c.eval(x));
            prop_assert!((r.eval(x) - c.eval(x)).length() <= 1e-12 * scale(&p), "t={}", x);
        }
    }

    #[test]
    fn prop_g2_and_rational_c2_interpolate(p in nodes(), nu in prop::collection::vec(0.0..50.0f64, 25), w in prop::collection::vec(0.5..2.0f64, 25)) {
        let n = p.len();
        let t = parameterize(&p, Parameterization::ChordLength, false).unwrap();
        let g = G2Spline::interpolate(&t, &p, &nu[..n], EndCondition::Bessel).unwrap();
        check_interpolates(&g, &t, &p, "g2")?;
        check_continuity(&g, &p, 1, "g2")?;
        match RationalC2Spline::interpolate(&t, &p, &w[..n], EndCondition::Natural) {
            Ok(r) => check_interpolates(&r, &t, &p, "rational c2")?,
            Err(CurveError::DivergentWeights { t: tt, weight, .. }) => {
                // Legitimate only if the weight function (the C2 spline of the weights
                // with the same knots and ends) really reaches zero there.
                let wp: Vec<DVec3> = w[..n].iter().map(|&x| DVec3::new(x, 0.0, 0.0)).collect();
                let ws = C2Spline::interpolate(&t, &wp, EndCondition::Natural).unwrap();
                let at = ws.eval(tt).x;
                prop_assert!(at.abs() < 1e-9 && (at - weight).abs() < 1e-9, "reported w({})={} but the weight spline gives {}", tt, weight, at);
            }
            Err(e) => prop_assert!(false, "unexpected error {}", e),
        }
    }

    #[test]
    fn prop_bezier_basis_hull_affine(ctrl in prop::collection::vec(v3(), 2..12), ts in prop::collection::vec(0.0..=1.0f64, 10), dir in v3(), m in prop::array::uniform9(-2.0..2.0f64), off in v3()) {
        let b = Bezier::new(ctrl.clone()).unwrap();
        let a = DMat3::from_cols_array(&m);
        let bt = Bezier::new(ctrl.iter().map(|p| a * *p + off).collect()).unwrap();
        let d = dir.normalize_or(DVec3::X);
        let support = ctrl.iter().map(|p| p.dot(d)).fold(f64::NEG_INFINITY, f64::max);
        for &t in &ts {
            let basis = Bezier::basis(b.degree(), t);
            let sum: f64 = basis.iter().sum();
            prop_assert!((sum - 1.0).abs() < 1e-13 && basis.iter().all(|&x| x >= 0.0), "basis at {}: {:?}", t, basis);
            let p = b.eval(t);
            let via: DVec3 = basis.iter().zip(&ctrl).map(|(w, q)| *q * *w).sum();
            prop_assert!((p - via).length() < 1e-11, "de Casteljau vs Bernstein at {}", t);
            prop_assert!(p.dot(d) <= support + 1e-10, "outside the control hull at {}", t);
            prop_assert!((bt.eval(t) - (a * p + off)).length() < 1e-10, "affine at {}", t);
        }
    }

    #[test]
    fn prop_rational_bezier_hull_and_nurbs(ctrl in prop::collection::vec(v3(), 2..8), w in prop::collection::vec(0.05..20.0f64, 8), ts in prop::collection::vec(0.0..=1.0f64, 10), dir in v3()) {
        let n = ctrl.len();
        let r = RationalBezier::new(&ctrl, &w[..n]).unwrap();
        let nb: Nurbs = r.to_nurbs();
        let d = dir.normalize_or(DVec3::X);
        let support = ctrl.iter().map(|p| p.dot(d)).fold(f64::NEG_INFINITY, f64::max);
        for &t in &ts {
            let p = r.eval(t);
            prop_assert!(p.dot(d) <= support + 1e-9, "outside the hull at {}", t);
            prop_assert!((nb.eval(t) - p).length() < 1e-10, "de Boor vs de Casteljau at {}", t);
            let (_, basis) = nb.basis_functions(t);
            prop_assert!((basis.iter().sum::<f64>() - 1.0).abs() < 1e-13);
        }
    }

    #[test]
    fn prop_sampling_invariants(p in nodes(), q in v3()) {
        let t = parameterize(&p, Parameterization::ChordLength, false).unwrap();
        let s = C2Spline::interpolate(&t, &p, EndCondition::Natural).unwrap();
        let len = arc_length(&s, 1e-9).unwrap();
        // Chord length is a lower bound of arc length.
        prop_assert!(len >= t[t.len() - 1] * (1.0 - 1e-12), "arc {} < chords {}", len, t[t.len() - 1]);
        let n = 9;
        let smp = sample_by_arc_length(&s, n, 1e-9).unwrap();
        for w in smp.windows(2) {
            prop_assert!(w[1].t > w[0].t);
            let piece = arc_length_between(&s, w[0].t, w[1].t, 1e-10).unwrap();
            prop_assert!((piece - len / (n - 1) as f64).abs() <= 1e-8 * len.max(1.0), "piece {} vs {}", piece, len / (n - 1) as f64);
        }
        let tol = 1e-3 * len;
        let tsm = sample_by_tolerance(&s, tol).unwrap();
        for w in tsm.windows(2) {
            let (a, b) = (w[0].point, w[1].point);
            for k in 1..32 {
                let x = w[0].t + (w[1].t - w[0].t) * k as f64 / 32.0;
                let c = s.eval(x);
                let ab = b - a;
                let u = if ab.length_squared() > 0.0 { ((c - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
                let dev = (c - (a + ab * u)).length();
                prop_assert!(dev <= tol * (1.0 + 1e-9), "deviation {} > tolerance {} at t={}", dev, tol, x);
            }
        }
        // Nearest point: no sample of a dense scan is closer.
        let qq = p[0] + q;
        let near = nearest(&s, qq);
        let (a, b) = s.domain();
        let scan = (0..=4000).map(|k| (s.eval(a + (b - a) * k as f64 / 4000.0) - qq).length()).fold(f64::INFINITY, f64::min);
        prop_assert!(near.distance <= scan * (1.0 + 1e-12) + 1e-9, "nearest {} > scan {}", near.distance, scan);
    }
}
