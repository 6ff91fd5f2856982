//! C1 cubic interpolating splines (piecewise cubic Hermite / Bézier) with estimated
//! tangents and Kochanek–Bartels shape parameters, global and per node.

use glam::DVec3;

use super::pieces::{impl_param_curve_for_pieces, pieces_curve_methods, Pieces};
use super::{check_finite, check_params, CurveError, Nurbs};

/// How the tangent at each node is estimated from its neighbours (`bessel`,
/// `catmull-rom`, `fmill` or `akima` on the command line, `--tangents`). With uniform
/// knots Bessel, Catmull–Rom and FMILL coincide; with chord-based knots they differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum TangentMethod {
    /// The slope of the parabola through the node and its two neighbours (exact for
    /// nodes on a parabola); at the ends, the end slope of that parabola.
    ///
    /// The derivative at `t_i` of the parabola through `P_{i-1}, P_i, P_{i+1}`. The
    /// default.
    #[default]
    Bessel,
    /// The mean of the two adjacent chord slopes, the cardinal-spline tangent
    /// Kochanek–Bartels build on; at the ends, the end chord slope.
    ///
    /// `((P_i - P_{i-1})/h_{i-1} + (P_{i+1} - P_i)/h_i) / 2`.
    CatmullRom,
    /// Farin's FMILL: parallel to the chord from the previous to the next node; at the
    /// ends, Bessel end tangents.
    ///
    /// `(P_{i+1} - P_{i-1}) / (t_{i+1} - t_{i-1})`.
    Fmill,
    /// Akima (1970): the adjacent chord slopes, each weighted by the change of slope on
    /// the other side of the node, so straight runs stay straight and outliers do not ring.
    ///
    /// `(|d_{i+1} - d_i| d_{i-1} + |d_{i-1} - d_{i-2}| d_i) / (|d_{i+1} - d_i| + |d_{i-1} -
    /// d_{i-2}|)` with `d_k = (P_{k+1} - P_k)/h_k`; the ends use Akima's extrapolated
    /// slopes.
    Akima,
}

/// Kochanek–Bartels shape parameters at a node, applied on top of the estimated tangent
/// `m` with the adjacent chord slopes `d⁻ = (P_i - P_{i-1})/h_{i-1}`, `d⁺ = (P_{i+1} -
/// P_i)/h_i`:
///
/// `out = scale (1 - tension) (m + ((1+b)(1+c) - 1)/2 d⁻ + ((1-b)(1-c) - 1)/2 d⁺)`,
/// `in  = scale (1 - tension) (m + ((1+b)(1-c) - 1)/2 d⁻ + ((1-b)(1+c) - 1)/2 d⁺)`,
///
/// which with the Catmull–Rom estimate is exactly the Kochanek–Bartels spline. At the
/// ends of an open curve only tension and scale apply.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Shape {
    /// Tension `τ <= 1`: positive shortens the tangents (the curve tightens towards the
    /// polygon of nodes; 1 gives zero tangents, a corner-like stop at the node),
    /// negative lengthens them (rounder, more overshoot). Default 0.
    pub tension: f64,
    /// Bias `b` in `[-1, 1]`: positive turns the tangent towards the incoming chord (the
    /// curve overshoots past the node), negative towards the outgoing chord (it
    /// anticipates the next node). Default 0.
    pub bias: f64,
    /// Continuity `c` in `[-1, 1]`: 0 keeps the curve C1 at the node; non-zero makes the
    /// incoming and outgoing tangents differ, a deliberate corner (negative: boxy
    /// corner pointing outwards, positive: inverted corner). Default 0.
    pub continuity: f64,
    /// Tangent length scale `>= 0`: multiplies both tangents (1 leaves them, 0 gives a
    /// polyline-like curve with zero speed at the nodes). Default 1.
    pub scale: f64,
}

impl Default for Shape {
    fn default() -> Self {
        Shape {
            tension: 0.0,
            bias: 0.0,
            continuity: 0.0,
            scale: 1.0,
        }
    }
}

impl Shape {
    /// With this tension.
    pub fn with_tension(mut self, v: f64) -> Self {
        self.tension = v;
        self
    }
    /// With this bias.
    pub fn with_bias(mut self, v: f64) -> Self {
        self.bias = v;
        self
    }
    /// With this continuity.
    pub fn with_continuity(mut self, v: f64) -> Self {
        self.continuity = v;
        self
    }
    /// With this tangent length scale.
    pub fn with_scale(mut self, v: f64) -> Self {
        self.scale = v;
        self
    }

    fn check(&self) -> Result<(), CurveError> {
        let bad = |option, v: f64, reason| {
            Err(CurveError::InvalidOption {
                option,
                value: v.to_string(),
                reason,
            })
        };
        if !(self.tension.is_finite() && self.tension <= 1.0) {
            return bad(
                "tension",
                self.tension,
                "must be finite and <= 1 (above 1 the tangents flip)",
            );
        }
        if self.bias.is_nan() || self.bias.abs() > 1.0 {
            return bad("bias", self.bias, "must be within [-1, 1]");
        }
        if self.continuity.is_nan() || self.continuity.abs() > 1.0 {
            return bad("continuity", self.continuity, "must be within [-1, 1]");
        }
        if !(self.scale.is_finite() && self.scale >= 0.0) {
            return bad("tangent scale", self.scale, "must be finite and >= 0");
        }
        Ok(())
    }
}

/// Options of a [`C1Spline`].
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub struct C1Options {
    /// The tangent estimate.
    pub tangents: TangentMethod,
    /// The shape parameters of every node without its own.
    pub shape: Shape,
    /// Per-node shape parameters overriding [`C1Options::shape`]; empty, or one entry
    /// per node.
    pub per_node: Vec<Option<Shape>>,
}

impl C1Options {
    /// With this tangent estimate.
    pub fn with_tangents(mut self, m: TangentMethod) -> Self {
        self.tangents = m;
        self
    }
    /// With these global shape parameters.
    pub fn with_shape(mut self, s: Shape) -> Self {
        self.shape = s;
        self
    }
    /// With these per-node shape parameters (one per node, `None` for the global one).
    pub fn with_per_node(mut self, s: Vec<Option<Shape>>) -> Self {
        self.per_node = s;
        self
    }
}

/// A C1 cubic interpolating spline: cubic Hermite pieces through the nodes with
/// estimated tangents shaped by [`Shape`]. C1 wherever the continuity parameter is 0.
/// Outside the domain an open curve extrapolates its end cubics; a closed one wraps.
#[derive(Debug, Clone, PartialEq)]
pub struct C1Spline {
    pieces: Pieces<DVec3>,
    nodes: Vec<DVec3>,
    in_tan: Vec<DVec3>,
    out_tan: Vec<DVec3>,
    closed: bool,
}

impl C1Spline {
    /// Interpolate an open curve through `points` at `params` (one per node).
    ///
    /// # Errors
    /// [`CurveError::TooFewNodes`] (< 2), [`CurveError::NonFiniteNode`], bad `params`,
    /// [`CurveError::InvalidOption`] for shape parameters out of range,
    /// [`CurveError::LengthMismatch`] when `per_node` is neither empty nor one per node.
    pub fn interpolate(
        params: &[f64],
        points: &[DVec3],
        opts: &C1Options,
    ) -> Result<C1Spline, CurveError> {
        Self::build(params, points, opts, false)
    }

    /// Interpolate a closed curve: `params` has `points.len() + 1` values (see
    /// [`super::parameterize`] with `closed = true`).
    ///
    /// # Errors
    /// As [`C1Spline::interpolate`], with at least 3 nodes.
    pub fn interpolate_closed(
        params: &[f64],
        points: &[DVec3],
        opts: &C1Options,
    ) -> Result<C1Spline, CurveError> {
        Self::build(params, points, opts, true)
    }

    fn build(
        params: &[f64],
        points: &[DVec3],
        opts: &C1Options,
        closed: bool,
    ) -> Result<C1Spline, CurveError> {
        let needed = if closed { 3 } else { 2 };
        let n = points.len();
        if n < needed {
            return Err(CurveError::TooFewNodes {
                kind: if closed {
                    "closed C1 spline"
                } else {
                    "C1 spline"
                },
                needed,
                got: n,
            });
        }
        check_finite(points)?;
        let np = if closed { n + 1 } else { n };
        check_params(
            params,
            np,
            "parameters, one per node (plus the closing one when closed)",
        )?;
        opts.shape.check()?;
        if !opts.per_node.is_empty() && opts.per_node.len() != n {
            return Err(CurveError::LengthMismatch {
                what: "per-node shape parameters",
                expected: n,
                got: opts.per_node.len(),
            });
        }
        for s in opts.per_node.iter().flatten() {
            s.check()?;
        }
        let spans = if closed { n } else { n - 1 };
        let h: Vec<f64> = params.windows(2).map(|w| w[1] - w[0]).collect();
        let d: Vec<DVec3> = (0..spans)
            .map(|i| (points[(i + 1) % n] - points[i]) / h[i])
            .collect();
        let base = tangents(opts.tangents, points, &h, &d, closed);
        let mut in_tan = Vec::with_capacity(np);
        let mut out_tan = Vec::with_capacity(np);
        for i in 0..n {
            let s = opts
                .per_node
                .get(i)
                .copied()
                .flatten()
                .unwrap_or(opts.shape);
            let dm = if i > 0 {
                Some(d[i - 1])
            } else if closed {
                Some(d[spans - 1])
            } else {
                None
            };
            let dp = if i < spans { Some(d[i]) } else { None };
            let k = s.scale * (1.0 - s.tension);
            let m = base[i];
            let (tin, tout) = match (dm, dp) {
                (Some(dm), Some(dp)) => {
                    let (b, c) = (s.bias, s.continuity);
                    let out = m
                        + dm * (((1.0 + b) * (1.0 + c) - 1.0) / 2.0)
                        + dp * (((1.0 - b) * (1.0 - c) - 1.0) / 2.0);
                    let inn = m
                        + dm * (((1.0 + b) * (1.0 - c) - 1.0) / 2.0)
                        + dp * (((1.0 - b) * (1.0 + c) - 1.0) / 2.0);
                    (inn * k, out * k)
                }
                _ => (m * k, m * k),
            };
            in_tan.push(tin);
            out_tan.push(tout);
        }
        if closed {
            in_tan.push(in_tan[0]);
            out_tan.push(out_tan[0]);
        }
        Ok(C1Spline {
            pieces: Pieces::from_hermite(
                params.to_vec(),
                points.to_vec(),
                out_tan.clone(),
                Some(in_tan.clone()),
                closed,
            ),
            nodes: points.to_vec(),
            in_tan,
            out_tan,
            closed,
        })
    }

    pieces_curve_methods!(pieces);

    /// The nodes.
    pub fn nodes(&self) -> &[DVec3] {
        &self.nodes
    }
    /// Incoming tangents (dP/dt arriving at each node; one per knot).
    pub fn in_tangents(&self) -> &[DVec3] {
        &self.in_tan
    }
    /// Outgoing tangents (dP/dt leaving each node; one per knot).
    pub fn out_tangents(&self) -> &[DVec3] {
        &self.out_tan
    }
    /// The exact NURBS: degree 3, double interior knots where the curve is C1, triple
    /// ones at corners (continuity != 0).
    pub fn to_nurbs(&self) -> Nurbs {
        cubic_c1_to_nurbs(&self.pieces.knots, &self.bezier_points(), |i| {
            self.in_tan[i] != self.out_tan[i]
        })
    }
}

/// The exact NURBS of a C1 piecewise cubic from its Bézier points: degree 3, double
/// interior knots, triple ones (the junction point becomes a control point too) at the
/// nodes `i` where `corner(i)` says the tangent jumps.
pub(crate) fn cubic_c1_to_nurbs(
    k: &[f64],
    bez: &[[DVec3; 4]],
    corner: impl Fn(usize) -> bool,
) -> Nurbs {
    let mut knots = vec![k[0]; 4];
    let mut ctrl = vec![
        bez[0][0].extend(1.0),
        bez[0][1].extend(1.0),
        bez[0][2].extend(1.0),
    ];
    for i in 1..bez.len() {
        let smooth = !corner(i);
        knots.extend(std::iter::repeat_n(k[i], if smooth { 2 } else { 3 }));
        if !smooth {
            ctrl.push(bez[i][0].extend(1.0));
        }
        ctrl.push(bez[i][1].extend(1.0));
        ctrl.push(bez[i][2].extend(1.0));
    }
    ctrl.push(bez[bez.len() - 1][3].extend(1.0));
    knots.extend(std::iter::repeat_n(k[k.len() - 1], 4));
    Nurbs::from_parts_unchecked(3, knots, ctrl)
}

/// Base tangent estimates at every node (n values).
fn tangents(
    method: TangentMethod,
    p: &[DVec3],
    h: &[f64],
    d: &[DVec3],
    closed: bool,
) -> Vec<DVec3> {
    let n = p.len();
    let m = d.len(); // spans
    if !closed && m == 1 {
        return vec![d[0]; 2];
    }
    // Slope index helpers with wrap-around for closed curves.
    let dk = |k: isize| -> DVec3 {
        if closed {
            d[k.rem_euclid(m as isize) as usize]
        } else if k < 0 {
            // Akima's extrapolation of slopes beyond the ends.
            let d0 = d[0];
            let d1 = d[1];
            let e1 = d0 * 2.0 - d1;
            if k == -1 {
                e1
            } else {
                e1 * 2.0 - d0
            }
        } else if k as usize >= m {
            let a = d[m - 1];
            let b = d[m - 2];
            let e1 = a * 2.0 - b;
            if k as usize == m {
                e1
            } else {
                e1 * 2.0 - a
            }
        } else {
            d[k as usize]
        }
    };
    let hk = |k: isize| h[k.rem_euclid(h.len() as isize) as usize];
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let ii = i as isize;
        let interior = closed || (i > 0 && i < n - 1);
        let v = match method {
            TangentMethod::Akima => {
                let (a, b, c, e) = (dk(ii - 2), dk(ii - 1), dk(ii), dk(ii + 1));
                let w1 = (e - c).length();
                let w2 = (b - a).length();
                let s = w1 + w2;
                if s <= 1e-14 * (b.length() + c.length()) {
                    (b + c) * 0.5
                } else {
                    (b * w1 + c * w2) / s
                }
            }
            _ if !interior => {
                let bessel_end = |first: bool| -> DVec3 {
                    if first {
                        (d[0] * (2.0 * h[0] + h[1]) - d[1] * h[0]) / (h[0] + h[1])
                    } else {
                        (d[m - 1] * (2.0 * h[m - 1] + h[m - 2]) - d[m - 2] * h[m - 1])
                            / (h[m - 2] + h[m - 1])
                    }
                };
                match method {
                    TangentMethod::CatmullRom => {
                        if i == 0 {
                            d[0]
                        } else {
                            d[m - 1]
                        }
                    }
                    _ => bessel_end(i == 0),
                }
            }
            TangentMethod::Bessel => {
                let (hm, hp) = (hk(ii - 1), hk(ii));
                (dk(ii - 1) * hp + dk(ii) * hm) / (hm + hp)
            }
            TangentMethod::CatmullRom => (dk(ii - 1) + dk(ii)) * 0.5,
            TangentMethod::Fmill => {
                let prev = p[(i + n - 1) % n];
                let next = p[(i + 1) % n];
                let span = hk(ii - 1) + hk(ii);
                (next - prev) / span
            }
        };
        out.push(v);
    }
    out
}

impl_param_curve_for_pieces!(C1Spline, pieces);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::{parameterize, Parameterization};

    fn nodes() -> Vec<DVec3> {
        crate::curve::test_nodes()
    }

    #[test]
    fn c1_interpolates_and_is_c1_for_every_method() {
        let p = nodes();
        for closed in [false, true] {
            let t = parameterize(&p, Parameterization::Centripetal, closed).unwrap();
            for m in [
                TangentMethod::Bessel,
                TangentMethod::CatmullRom,
                TangentMethod::Fmill,
                TangentMethod::Akima,
            ] {
                let o = C1Options::default()
                    .with_tangents(m)
                    .with_shape(Shape::default().with_tension(0.3).with_bias(-0.4));
                let s = if closed {
                    C1Spline::interpolate_closed(&t, &p, &o)
                } else {
                    C1Spline::interpolate(&t, &p, &o)
                }
                .unwrap();
                for (i, q) in p.iter().enumerate() {
                    assert!(
                        (s.eval(t[i]) - *q).length() < 1e-12,
                        "{m:?} closed={closed} node {i}"
                    );
                }
                let last = t.len() - 1;
                for i in 1..last {
                    let l = s.pieces.deriv_in(i - 1, t[i], 1);
                    let r = s.pieces.deriv_in(i, t[i], 1);
                    assert!(
                        (l - r).length() < 1e-10 * (1.0 + l.length()),
                        "{m:?} closed={closed} C1 jump at {i}: {l} {r}"
                    );
                }
                if closed {
                    assert!(
                        (s.pieces.deriv_in(last - 1, t[last], 1) - s.derivative(t[0], 1)).length()
                            < 1e-10
                    );
                }
                let nb = s.to_nurbs();
                for k in 0..=100 {
                    let x = t[0] + (t[last] - t[0]) * k as f64 / 100.0;
                    assert!(
                        (nb.eval(x) - s.eval(x)).length() < 1e-12,
                        "{m:?} NURBS at {x}"
                    );
                }
            }
        }
    }

    #[test]
    fn c1_tangents_closed_forms() {
        // Nodes on a parabola in t: Bessel tangents are its exact derivative, so the
        // curve is the parabola; FMILL tangents are parallel to P_{i+1} - P_{i-1}.
        let f = |t: f64| DVec3::new(t, 2.0 * t * t - t, 0.5 * t * t);
        let t = [0.0, 0.4, 1.5, 2.0, 3.7];
        let p: Vec<DVec3> = t.iter().map(|&x| f(x)).collect();
        let s = C1Spline::interpolate(&t, &p, &C1Options::default()).unwrap();
        for k in 0..=37 {
            let x = k as f64 * 0.1;
            assert!(
                (s.eval(x) - f(x)).length() < 1e-12,
                "Bessel parabola at {x}"
            );
        }
        let fm = C1Spline::interpolate(
            &t,
            &p,
            &C1Options::default().with_tangents(TangentMethod::Fmill),
        )
        .unwrap();
        for i in 1..4 {
            let want = (p[i + 1] - p[i - 1]) / (t[i + 1] - t[i - 1]);
            assert!((fm.out_tangents()[i] - want).length() < 1e-14);
        }
        // Akima keeps collinear runs straight: nodes 0..3 on a line stay on it.
        let q = [
            DVec3::ZERO,
            DVec3::X,
            DVec3::X * 2.0,
            DVec3::X * 3.0,
            DVec3::new(4.0, 3.0, 0.0),
            DVec3::new(5.0, 3.0, 1.0),
        ];
        let tq = parameterize(&q, Parameterization::ChordLength, false).unwrap();
        let a = C1Spline::interpolate(
            &tq,
            &q,
            &C1Options::default().with_tangents(TangentMethod::Akima),
        )
        .unwrap();
        for k in 0..=20 {
            let x = tq[2] * k as f64 / 20.0;
            let v = a.eval(x);
            assert!(
                v.y.abs() < 1e-12 && v.z.abs() < 1e-12,
                "Akima left the line at {x}: {v}"
            );
        }
    }

    #[test]
    fn c1_kochanek_bartels_matches_classic_formula() {
        // Uniform knots, Catmull-Rom base: the classic KB tangents.
        let p = nodes();
        let t: Vec<f64> = (0..p.len()).map(|i| i as f64).collect();
        let (tn, b, c) = (0.25, 0.5, -0.3);
        let o = C1Options::default()
            .with_tangents(TangentMethod::CatmullRom)
            .with_shape(
                Shape::default()
                    .with_tension(tn)
                    .with_bias(b)
                    .with_continuity(c),
            );
        let s = C1Spline::interpolate(&t, &p, &o).unwrap();
        for i in 1..p.len() - 1 {
            let (a0, a1) = (p[i] - p[i - 1], p[i + 1] - p[i]);
            let out = a0 * ((1.0 - tn) * (1.0 + b) * (1.0 + c) / 2.0)
                + a1 * ((1.0 - tn) * (1.0 - b) * (1.0 - c) / 2.0);
            let inn = a0 * ((1.0 - tn) * (1.0 + b) * (1.0 - c) / 2.0)
                + a1 * ((1.0 - tn) * (1.0 - b) * (1.0 + c) / 2.0);
            assert!((s.out_tangents()[i] - out).length() < 1e-14, "out {i}");
            assert!((s.in_tangents()[i] - inn).length() < 1e-14, "in {i}");
            assert!((s.pieces.deriv_in(i - 1, t[i], 1) - inn).length() < 1e-12);
            assert!((s.derivative(t[i], 1) - out).length() < 1e-12);
        }
        // Tension 1 and scale 0 give zero tangents; per-node override applies to one node.
        let mut per = vec![None; p.len()];
        per[2] = Some(Shape::default().with_tension(1.0));
        let z = C1Spline::interpolate(&t, &p, &C1Options::default().with_per_node(per)).unwrap();
        assert_eq!(z.out_tangents()[2], DVec3::ZERO);
        assert!(z.out_tangents()[3].length() > 0.1);
        let z0 = C1Spline::interpolate(
            &t,
            &p,
            &C1Options::default().with_shape(Shape::default().with_scale(0.0)),
        )
        .unwrap();
        assert!(z0.out_tangents().iter().all(|v| *v == DVec3::ZERO));
    }

    #[test]
    fn c1_rejects_bad_shape() {
        let p = nodes();
        let t: Vec<f64> = (0..p.len()).map(|i| i as f64).collect();
        for sh in [
            Shape::default().with_tension(1.5),
            Shape::default().with_bias(f64::NAN),
            Shape::default().with_continuity(-2.0),
            Shape::default().with_scale(-1.0),
        ] {
            let r = C1Spline::interpolate(&t, &p, &C1Options::default().with_shape(sh));
            assert!(
                matches!(r, Err(CurveError::InvalidOption { .. })),
                "{sh:?}: {r:?}"
            );
        }
        let r = C1Spline::interpolate(&t, &p, &C1Options::default().with_per_node(vec![None; 2]));
        assert!(matches!(r, Err(CurveError::LengthMismatch { .. })));
    }

    #[test]
    fn tangent_method_names_agree_in_files_and_on_the_command_line() {
        let names = [
            (TangentMethod::Bessel, "bessel"),
            (TangentMethod::CatmullRom, "catmull-rom"),
            (TangentMethod::Fmill, "fmill"),
            (TangentMethod::Akima, "akima"),
        ];
        for (m, name) in names {
            let de: Result<TangentMethod, _> = serde_json::from_str(&format!("{name:?}"));
            assert_eq!(de.ok(), Some(m), "serde name {name:?}");
            #[cfg(feature = "cli")]
            {
                let v = clap::ValueEnum::to_possible_value(&m);
                let got = v.map(|v| v.get_name().to_string());
                assert_eq!(got.as_deref(), Some(name), "command-line name of {m:?}");
            }
        }
        #[cfg(feature = "cli")]
        assert_eq!(
            <TangentMethod as clap::ValueEnum>::value_variants().len(),
            names.len()
        );
    }
}
