//! Compatible NURBS: degree elevation, knot refinement, reparameterisation onto a common
//! domain, and bringing a set of curves to one degree and one knot vector (the first
//! step of skinning). Every operation keeps the curve's points: the new curve at a
//! (linearly mapped) parameter is the old curve's point there.
//!
//! Also the B-spline basis helpers the surface module shares: the knot span, the basis
//! functions with their derivatives (Piegl & Tiller's A2.1/A2.3), and a banded
//! solver for the collocation systems of interpolation.

use glam::{DVec3, DVec4};

use super::{parameterize, CurveError, Nurbs, Parameterization};

/// The knot span `k` (`knots[k] <= t < knots[k + 1]`, `degree <= k < n`, `n` the number
/// of control points `knots.len() - degree - 1`) containing `t`; parameters outside the
/// domain use the first or last non-empty span.
pub fn find_span(knots: &[f64], degree: usize, t: f64) -> usize {
    let p = degree;
    let n = knots.len() - p - 1;
    if t >= knots[n] {
        let mut k = n - 1;
        while k > p && knots[k] == knots[k + 1] {
            k -= 1;
        }
        return k;
    }
    if t <= knots[p] {
        let mut k = p;
        while k + 1 < n && knots[k] == knots[k + 1] {
            k += 1;
        }
        return k;
    }
    let k = knots[p..=n].partition_point(|&u| u <= t) + p - 1;
    k.clamp(p, n - 1)
}

/// The non-zero basis functions `N_{span-p..=span, p}` at `t` and their derivatives up
/// to `order`: `ders[k][j]` is the `k`-th derivative of `N_{span-p+j}` (rows above the
/// degree are zero).
pub fn basis_derivatives(
    knots: &[f64],
    degree: usize,
    span: usize,
    t: f64,
    order: usize,
) -> Vec<Vec<f64>> {
    let p = degree;
    let mut ndu = vec![vec![0.0; p + 1]; p + 1];
    let mut left = vec![0.0; p + 1];
    let mut right = vec![0.0; p + 1];
    ndu[0][0] = 1.0;
    for j in 1..=p {
        left[j] = t - knots[span + 1 - j];
        right[j] = knots[span + j] - t;
        let mut saved = 0.0;
        for r in 0..j {
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = ndu[r][j - 1] / ndu[j][r];
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    let mut ders = vec![vec![0.0; p + 1]; order + 1];
    for j in 0..=p {
        ders[0][j] = ndu[j][p];
    }
    let nd = order.min(p);
    let mut a = [vec![0.0; p + 1], vec![0.0; p + 1]];
    for r in 0..=p {
        let (mut s1, mut s2) = (0usize, 1usize);
        a[0][0] = 1.0;
        for k in 1..=nd {
            let mut d = 0.0;
            let rk = r as isize - k as isize;
            let pk = p - k;
            if rk >= 0 {
                a[s2][0] = a[s1][0] / ndu[pk + 1][rk as usize];
                d = a[s2][0] * ndu[rk as usize][pk];
            }
            let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
            let j2 = if r as isize - 1 <= pk as isize {
                k - 1
            } else {
                p - r
            };
            for j in j1..=j2 {
                let idx = (rk + j as isize) as usize;
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][idx];
                d += a[s2][j] * ndu[idx][pk];
            }
            if r <= pk {
                a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                d += a[s2][k] * ndu[r][pk];
            }
            ders[k][r] = d;
            std::mem::swap(&mut s1, &mut s2);
        }
    }
    let mut f = p as f64;
    for k in 1..=nd {
        for j in 0..=p {
            ders[k][j] *= f;
        }
        f *= (p - k) as f64;
    }
    ders
}

/// An LU factorisation of a banded matrix without pivoting, for B-spline collocation
/// matrices at Schoenberg–Whitney parameters (totally positive, so elimination without
/// pivoting is stable, de Boor 1976).
#[derive(Debug, Clone)]
pub(crate) struct BandLu {
    n: usize,
    lower: usize,
    upper: usize,
    a: Vec<f64>,
}

impl BandLu {
    /// Factor the collocation matrix of the degree-`q` B-spline basis on `knots` at
    /// `params` (row i: the basis functions at `params[i]`); `None` when singular.
    pub(crate) fn collocation(knots: &[f64], q: usize, params: &[f64]) -> Option<BandLu> {
        let rows: Vec<(usize, Vec<f64>)> = params
            .iter()
            .map(|&t| {
                let s = find_span(knots, q, t);
                (s - q, basis_derivatives(knots, q, s, t, 0).swap_remove(0))
            })
            .collect();
        BandLu::factor(&rows)
    }

    /// Factor the `n x n` matrix given by its rows: `rows[i] = (first column, values)`.
    /// `None` when a pivot vanishes (the parameters do not satisfy Schoenberg–Whitney).
    pub(crate) fn factor(rows: &[(usize, Vec<f64>)]) -> Option<BandLu> {
        let n = rows.len();
        let mut a = vec![0.0; n * n];
        let (mut lower, mut upper) = (0, 0);
        for (i, (c0, vals)) in rows.iter().enumerate() {
            for (k, v) in vals.iter().enumerate() {
                let c = c0 + k;
                if c >= n {
                    return None;
                }
                if *v != 0.0 {
                    lower = lower.max(i.saturating_sub(c));
                    upper = upper.max(c.saturating_sub(i));
                }
                a[i * n + c] = *v;
            }
        }
        for k in 0..n {
            let piv = a[k * n + k];
            if piv.abs() < 1e-300 || !piv.is_finite() {
                return None;
            }
            for i in k + 1..(k + lower + 1).min(n) {
                let f = a[i * n + k] / piv;
                if f == 0.0 {
                    continue;
                }
                a[i * n + k] = f;
                for j in k + 1..(k + upper + 1).min(n) {
                    a[i * n + j] -= f * a[k * n + j];
                }
            }
        }
        Some(BandLu { n, lower, upper, a })
    }

    /// Solve in place for one right-hand side per row.
    pub(crate) fn solve(&self, b: &mut [DVec4]) {
        let n = self.n;
        for i in 0..n {
            let mut s = b[i];
            for k in i.saturating_sub(self.lower)..i {
                s -= b[k] * self.a[i * n + k];
            }
            b[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..(i + self.upper + 1).min(n) {
                s -= b[k] * self.a[i * n + k];
            }
            b[i] = s / self.a[i * n + i];
        }
    }
}

/// Greville abscissae of a knot vector of degree `p`: the averages of `p` consecutive
/// interior knots, one per control point.
pub fn greville(knots: &[f64], p: usize) -> Vec<f64> {
    let n = knots.len() - p - 1;
    (0..n)
        .map(|i| knots[i + 1..=i + p].iter().sum::<f64>() / p as f64)
        .collect()
}

/// The distinct knot values with their multiplicities.
fn runs(knots: &[f64]) -> Vec<(f64, usize)> {
    let mut out: Vec<(f64, usize)> = Vec::new();
    for &k in knots {
        match out.last_mut() {
            Some((v, m)) if *v == k => *m += 1,
            _ => out.push((k, 1)),
        }
    }
    out
}

impl Nurbs {
    /// A degree-1 NURBS through the vertices of a polyline, with chord-length knots (so
    /// the parameter is arc length from the first vertex): the polyline exactly.
    ///
    /// # Errors
    /// As [`parameterize`] (fewer than 2 vertices, non-finite or duplicate consecutive
    /// vertices).
    pub fn from_polyline(points: &[DVec3]) -> Result<Nurbs, CurveError> {
        let t = parameterize(points, Parameterization::ChordLength, false)?;
        let mut knots = Vec::with_capacity(t.len() + 2);
        knots.push(t[0]);
        knots.extend_from_slice(&t);
        knots.push(t[t.len() - 1]);
        Nurbs::from_points(1, knots, points, &vec![1.0; points.len()])
    }

    /// The same curve on the domain `[a, b]`: the knots mapped linearly, so the new
    /// curve at `a + (t - t0) (b - a) / (t1 - t0)` is the old one at `t`.
    ///
    /// # Errors
    /// [`CurveError::InvalidOption`] unless `a < b`, both finite.
    pub fn reparameterized(&self, a: f64, b: f64) -> Result<Nurbs, CurveError> {
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Err(CurveError::InvalidOption {
                option: "domain",
                value: format!("[{a}, {b}]"),
                reason: "must be finite with start < end",
            });
        }
        let (t0, t1) = self.domain();
        let s = (b - a) / (t1 - t0);
        let p = self.degree();
        let m = self.knots().len();
        let knots = self
            .knots()
            .iter()
            .enumerate()
            .map(|(i, &k)| {
                // The ends exactly, interior knots mapped.
                if i <= p {
                    a
                } else if i >= m - p - 1 {
                    b
                } else {
                    (a + (k - t0) * s).clamp(a, b)
                }
            })
            .collect();
        Ok(Nurbs::from_parts_unchecked(
            p,
            knots,
            self.homogeneous().to_vec(),
        ))
    }

    /// Insert every knot of `knots` (sorted or not; repeats allowed) in one pass
    /// (knot refinement, Piegl & Tiller's A5.4: Boehm's insertion for all knots at
    /// once). The curve is unchanged.
    ///
    /// # Errors
    /// [`CurveError::InvalidOption`] for a knot outside the open domain or one whose
    /// multiplicity would exceed the degree.
    pub fn refined(&self, knots: &[f64]) -> Result<Nurbs, CurveError> {
        if knots.is_empty() {
            return Ok(self.clone());
        }
        let mut x = knots.to_vec();
        x.sort_by(f64::total_cmp);
        let (lo, hi) = self.domain();
        let p = self.degree();
        let u = self.knots();
        for (v, m) in runs(&x) {
            let have = u.iter().filter(|&&k| k == v).count();
            if !(v > lo && v < hi) || have + m > p {
                return Err(CurveError::InvalidOption {
                    option: "knot to insert",
                    value: v.to_string(),
                    reason: "must lie inside the domain and have multiplicity below the degree",
                });
            }
        }
        let pw = self.homogeneous();
        let n = pw.len() - 1;
        let m = n + p + 1;
        let r = x.len() - 1;
        let a = find_span(u, p, x[0]);
        let b = find_span(u, p, x[r]) + 1;
        let mut q = vec![DVec4::ZERO; n + r + 2];
        let mut ub = vec![0.0; m + r + 2];
        q[..=a - p].copy_from_slice(&pw[..=a - p]);
        for j in b - 1..=n {
            q[j + r + 1] = pw[j];
        }
        ub[..=a].copy_from_slice(&u[..=a]);
        for j in b + p..=m {
            ub[j + r + 1] = u[j];
        }
        let mut i = b + p - 1;
        let mut k = b + p + r;
        for j in (0..=r).rev() {
            while x[j] <= u[i] && i > a {
                q[k - p - 1] = pw[i - p - 1];
                ub[k] = u[i];
                k -= 1;
                i -= 1;
            }
            q[k - p - 1] = q[k - p];
            for l in 1..=p {
                let ind = k - p + l;
                let alfa = ub[k + l] - x[j];
                if alfa == 0.0 {
                    q[ind - 1] = q[ind];
                } else {
                    let alfa = alfa / (ub[k + l] - u[i + l - p]);
                    q[ind - 1] = q[ind - 1] * alfa + q[ind] * (1.0 - alfa);
                }
            }
            ub[k] = x[j];
            k -= 1;
        }
        Ok(Nurbs::from_parts_unchecked(p, ub, q))
    }

    /// Raise the degree by `times`: the same curve as a NURBS of degree
    /// `degree + times`, each knot's multiplicity raised by `times` (so the continuity
    /// at every knot is kept). The homogeneous curve is represented exactly in the
    /// higher-degree spline space; its control points are found by collocation at the
    /// Greville abscissae of the new knots (a totally positive banded system).
    ///
    /// # Errors
    /// [`CurveError::InvalidNurbs`] if the collocation system is singular (it is not
    /// for a valid knot vector).
    pub fn elevated(&self, times: usize) -> Result<Nurbs, CurveError> {
        if times == 0 {
            return Ok(self.clone());
        }
        let p = self.degree();
        let q = p + times;
        let mut knots = Vec::new();
        for (v, m) in runs(self.knots()) {
            knots.extend(std::iter::repeat_n(v, m + times));
        }
        let g = greville(&knots, q);
        let n = g.len();
        let lu = BandLu::collocation(&knots, q, &g).ok_or_else(|| {
            CurveError::InvalidNurbs("degree elevation: singular collocation system".into())
        })?;
        let mut rhs: Vec<DVec4> = g.iter().map(|&t| self.eval_homogeneous(t)).collect();
        lu.solve(&mut rhs);
        // A polynomial curve (all weights equal) keeps its weights exactly.
        let w0 = self.homogeneous()[0].w;
        if self.homogeneous().iter().all(|h| h.w == w0) {
            for h in &mut rhs {
                h.w = w0;
            }
        }
        // The end control points are the curve's ends, exactly.
        rhs[0] = self.homogeneous()[0];
        rhs[n - 1] = self.homogeneous()[self.homogeneous().len() - 1];
        Nurbs::try_new(q, knots, rhs)
    }
}

/// Bring curves to one degree and one knot vector: each is reparameterised to `[0, 1]`,
/// raised to the highest degree among them, and refined with the union of all their
/// interior knots (each at its highest multiplicity; knots closer than `1e-12` of the
/// domain are taken as one). The curves keep their points (at the linearly mapped
/// parameter).
///
/// # Errors
/// [`CurveError::TooFewNodes`] for an empty set, and the errors of the steps.
pub fn make_compatible(curves: &[Nurbs]) -> Result<Vec<Nurbs>, CurveError> {
    if curves.is_empty() {
        return Err(CurveError::TooFewNodes {
            kind: "set of compatible curves",
            needed: 1,
            got: 0,
        });
    }
    let q = curves.iter().map(Nurbs::degree).max().unwrap_or(1);
    let mut out = Vec::with_capacity(curves.len());
    for c in curves {
        out.push(c.reparameterized(0.0, 1.0)?.elevated(q - c.degree())?);
    }
    // Union of interior knots with their highest multiplicity.
    let mut values: Vec<f64> = Vec::new();
    for c in &out {
        for (v, _) in runs(c.knots()) {
            if v > 0.0 && v < 1.0 {
                values.push(v);
            }
        }
    }
    values.sort_by(f64::total_cmp);
    let mut reps: Vec<f64> = Vec::new();
    for v in values {
        if reps.last().is_none_or(|r| v - r > 1e-12) {
            reps.push(v);
        }
    }
    let snap = |v: f64| {
        let i = reps.partition_point(|r| *r < v - 1e-12);
        reps.get(i).copied().filter(|r| (r - v).abs() <= 1e-12)
    };
    // Snap each curve's knots to the representatives.
    for c in &mut out {
        let knots: Vec<f64> = c
            .knots()
            .iter()
            .map(|&k| {
                if k > 0.0 && k < 1.0 {
                    snap(k).unwrap_or(k)
                } else {
                    k
                }
            })
            .collect();
        *c = Nurbs::from_parts_unchecked(c.degree(), knots, c.homogeneous().to_vec());
    }
    let mut target: Vec<(f64, usize)> = reps.iter().map(|&r| (r, 0)).collect();
    for c in &out {
        for (v, m) in runs(c.knots()) {
            if let Some(t) = target.iter_mut().find(|t| t.0 == v) {
                t.1 = t.1.max(m);
            }
        }
    }
    for c in &mut out {
        let have = runs(c.knots());
        let mut add = Vec::new();
        for &(v, m) in &target {
            let h = have.iter().find(|x| x.0 == v).map_or(0, |x| x.1);
            add.extend(std::iter::repeat_n(v, m.saturating_sub(h)));
        }
        if !add.is_empty() {
            *c = c.refined(&add)?;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::nurbs::tests::sample;

    fn max_diff(a: &Nurbs, b: &Nurbs, map: impl Fn(f64) -> f64) -> f64 {
        let (t0, t1) = a.domain();
        (0..=2000)
            .map(|k| {
                let t = t0 + (t1 - t0) * k as f64 / 2000.0;
                (a.eval(t) - b.eval(map(t))).length()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn compat_basis_derivatives_match_nurbs_basis_and_finite_differences() {
        let c = sample();
        let (k, u, p) = (c.knots(), 1.7, 3);
        let s = find_span(k, p, u);
        assert_eq!(s, c.find_span(u));
        let d = basis_derivatives(k, p, s, u, 2);
        let (_, n) = c.basis_functions(u);
        for j in 0..=p {
            assert!((d[0][j] - n[j]).abs() < 1e-15, "N{j}");
            let h = 1e-6;
            let f = |t: f64| basis_derivatives(k, p, s, t, 0)[0][j];
            let fd = (f(u + h) - f(u - h)) / (2.0 * h);
            assert!((d[1][j] - fd).abs() < 1e-7, "N'{j}: {} vs {fd}", d[1][j]);
            let fd2 = (f(u + h) - 2.0 * f(u) + f(u - h)) / (h * h);
            assert!((d[2][j] - fd2).abs() < 1e-3, "N''{j}: {} vs {fd2}", d[2][j]);
        }
    }

    #[test]
    fn compat_degree_elevation_keeps_points_to_1e12() {
        let c = sample();
        for times in 1..=3 {
            let e = c.elevated(times).unwrap();
            assert_eq!(e.degree(), 3 + times);
            // Each knot's multiplicity raised by `times`.
            assert_eq!(e.knots().len(), c.knots().len() + 4 * times);
            let d = max_diff(&c, &e, |t| t);
            assert!(d < 1e-12, "elevated by {times}: moved {d:e}");
            assert!(e.weights().iter().all(|w| *w > 0.0));
        }
        // A polyline elevated to a cubic keeps its corners (C0 knots stay C0).
        let pl = Nurbs::from_polyline(&[
            DVec3::ZERO,
            DVec3::new(3.0, 4.0, 0.0),
            DVec3::new(3.0, 4.0, 12.0),
        ])
        .unwrap();
        assert_eq!(pl.domain(), (0.0, 17.0));
        let e = pl.elevated(2).unwrap();
        let d = max_diff(&pl, &e, |t| t);
        assert!(d < 1e-12, "polyline elevated: moved {d:e}");
        assert!((e.eval(5.0) - DVec3::new(3.0, 4.0, 0.0)).length() < 1e-12);
    }

    #[test]
    fn compat_knot_refinement_and_reparameterisation_keep_points_to_1e12() {
        let c = sample();
        let r = c.refined(&[0.3, 0.3, 1.0, 3.9, 2.0, 2.0, 2.0]).unwrap();
        assert_eq!(r.knots().len(), c.knots().len() + 7);
        let d = max_diff(&c, &r, |t| t);
        assert!(d < 1e-12, "refined: moved {d:e}");
        assert!(c.refined(&[4.5]).is_err());
        assert!(
            c.refined(&[1.0, 1.0, 1.0]).is_err(),
            "multiplicity 4 > degree 3"
        );
        // The same as inserting them one by one.
        let mut one = c.clone();
        for t in [0.3, 0.3, 1.0, 2.0, 2.0, 2.0, 3.9] {
            one = one.insert_knot(t).unwrap();
        }
        assert_eq!(one.knots(), r.knots());
        for (a, b) in one.homogeneous().iter().zip(r.homogeneous()) {
            assert!((*a - *b).length() < 1e-12, "{a} vs {b}");
        }
        let m = c.reparameterized(10.0, 12.0).unwrap();
        assert_eq!(m.domain(), (10.0, 12.0));
        let d = max_diff(&c, &m, |t| 10.0 + t * 0.5);
        assert!(d < 1e-12, "reparameterised: moved {d:e}");
    }

    #[test]
    fn compat_set_gets_one_degree_and_one_knot_vector() {
        let a = sample();
        let b = Nurbs::from_polyline(&[
            DVec3::new(0.0, 5.0, 0.0),
            DVec3::new(2.0, 5.0, 1.0),
            DVec3::new(3.0, 6.0, 1.0),
            DVec3::new(6.0, 5.0, 0.0),
        ])
        .unwrap();
        let c = crate::curve::Bezier::new(vec![
            DVec3::new(0.0, 9.0, 0.0),
            DVec3::new(3.0, 12.0, 2.0),
            DVec3::new(6.0, 9.0, 0.0),
        ])
        .unwrap()
        .to_nurbs();
        let out = make_compatible(&[a.clone(), b.clone(), c.clone()]).unwrap();
        for o in &out {
            assert_eq!(o.degree(), 3);
            assert_eq!(o.knots(), out[0].knots());
            assert_eq!(o.domain(), (0.0, 1.0));
        }
        for (orig, new) in [a, b, c].iter().zip(&out) {
            let (t0, t1) = orig.domain();
            let d = max_diff(orig, new, |t| (t - t0) / (t1 - t0));
            assert!(d < 1e-12, "compatible curve moved {d:e}");
        }
    }
}
