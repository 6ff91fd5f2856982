//! Piecewise cubic polynomials in local power form, generic over the value type
//! (f64, DVec3, homogeneous DVec4). Shared by the C1, C2, rational C2 and G2 splines.

use std::ops::{Add, Mul, Neg, Sub};

use glam::{DVec3, DVec4};

/// A vector space over f64 (what the spline solvers need).
pub(crate) trait Lin:
    Copy
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<f64, Output = Self>
    + Neg<Output = Self>
{
}

impl Lin for f64 {}
impl Lin for DVec3 {}
impl Lin for DVec4 {}

/// Index `i` with `knots[i] <= t < knots[i+1]`, clamped to `0..=knots.len()-2`, found by
/// exponential search from `hint` (O(log distance)).
pub(crate) fn locate(knots: &[f64], t: f64, hint: usize) -> usize {
    let last = knots.len() - 2;
    if t < knots[1] {
        return 0;
    }
    if t >= knots[last] {
        return last;
    }
    // Now knots[1] <= t < knots[last], answer in 1..last.
    let mut i = hint.clamp(1, last - 1);
    if knots[i] <= t {
        if t < knots[i + 1] {
            return i;
        }
        // Gallop right: find hi with t < knots[hi].
        let mut step = 1;
        let mut lo = i + 1;
        let mut hi = (i + 1 + step).min(last);
        while knots[hi] <= t {
            lo = hi;
            step *= 2;
            hi = (hi + step).min(last);
        }
        // knots[lo] <= t < knots[hi]
        i = lo + knots[lo..hi].partition_point(|&k| k <= t) - 1;
        i
    } else {
        // Gallop left: find lo with knots[lo] <= t.
        let mut step = 1;
        let mut hi = i;
        let mut lo = i.saturating_sub(step).max(1);
        while knots[lo] > t {
            hi = lo;
            step *= 2;
            lo = lo.saturating_sub(step).max(1);
        }
        lo + knots[lo..hi].partition_point(|&k| k <= t) - 1
    }
}

/// Piecewise cubic: on span `i`, with `s = t - knots[i]`,
/// `p(t) = c[0] + c[1] s + c[2] s² + c[3] s³`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Pieces<V> {
    pub knots: Vec<f64>,
    pub coef: Vec<[V; 4]>,
    /// Parameters outside the domain wrap around (closed curves); otherwise the end
    /// pieces extrapolate.
    pub periodic: bool,
}

impl<V: Lin> Pieces<V> {
    /// Build from Hermite data: node values, outgoing tangent at the start of each span
    /// and incoming tangent at its end.
    pub fn from_hermite(
        knots: Vec<f64>,
        values: &[V],
        out_tan: &[V],
        in_tan: &[V],
        periodic: bool,
    ) -> Self {
        let n = knots.len() - 1;
        let mut coef = Vec::with_capacity(n);
        for i in 0..n {
            let h = knots[i + 1] - knots[i];
            let p0 = values[i];
            let p1 = values[(i + 1) % values.len()];
            let m0 = out_tan[i];
            let m1 = in_tan[i + 1];
            let d = (p1 - p0) * (1.0 / h);
            let c2 = (d * 3.0 - m0 * 2.0 - m1) * (1.0 / h);
            let c3 = (m0 + m1 - d * 2.0) * (1.0 / (h * h));
            coef.push([p0, m0, c2, c3]);
        }
        Pieces {
            knots,
            coef,
            periodic,
        }
    }

    pub fn domain(&self) -> (f64, f64) {
        (self.knots[0], self.knots[self.knots.len() - 1])
    }

    pub fn wrap(&self, t: f64) -> f64 {
        if self.periodic {
            let (a, b) = self.domain();
            if t < a || t >= b {
                return a + (t - a).rem_euclid(b - a);
            }
        }
        t
    }

    /// Uniform-position guess of the span, refined by exponential search.
    pub fn span(&self, t: f64) -> usize {
        let (a, b) = self.domain();
        let n = self.coef.len();
        let g = ((t - a) / (b - a) * n as f64).max(0.0);
        let hint = if g.is_finite() {
            (g as usize).min(n - 1)
        } else {
            0
        };
        if n == 1 {
            return 0;
        }
        locate(&self.knots, t, hint)
    }

    #[inline]
    pub fn eval_in(&self, i: usize, t: f64) -> V {
        let s = t - self.knots[i];
        let c = &self.coef[i];
        c[0] + (c[1] + (c[2] + c[3] * s) * s) * s
    }

    #[inline]
    pub fn deriv_in(&self, i: usize, t: f64, order: usize) -> V {
        let s = t - self.knots[i];
        let c = &self.coef[i];
        match order {
            0 => c[0] + (c[1] + (c[2] + c[3] * s) * s) * s,
            1 => c[1] + (c[2] * 2.0 + c[3] * (3.0 * s)) * s,
            2 => c[2] * 2.0 + c[3] * (6.0 * s),
            3 => c[3] * 6.0,
            _ => V::default(),
        }
    }

    pub fn eval(&self, t: f64) -> V {
        let t = self.wrap(t);
        self.eval_in(self.span(t), t)
    }

    pub fn derivative(&self, t: f64, order: usize) -> V {
        let t = self.wrap(t);
        self.deriv_in(self.span(t), t, order)
    }

    /// Evaluate many parameters, walking a cursor from one to the next: O(1) per value
    /// for sorted input, O(log n) for arbitrary order.
    pub fn eval_many(&self, ts: &[f64]) -> Vec<V> {
        let mut out = Vec::with_capacity(ts.len());
        let n = self.coef.len();
        let mut i = 0usize;
        for &t in ts {
            let t = self.wrap(t);
            // Fast path: same or next span.
            if !(i < n && self.knots[i] <= t && (t < self.knots[i + 1] || i == n - 1)) {
                if i + 1 < n && self.knots[i + 1] <= t && (i + 1 == n - 1 || t < self.knots[i + 2])
                {
                    i += 1;
                } else if n == 1 {
                    i = 0;
                } else {
                    i = locate(&self.knots, t, i);
                }
            }
            out.push(self.eval_in(i, t));
        }
        out
    }

    /// The Bézier control points of span `i` (on its own [0, 1]).
    pub fn bezier(&self, i: usize) -> [V; 4] {
        let h = self.knots[i + 1] - self.knots[i];
        let c = &self.coef[i];
        let a1 = c[1] * h;
        let a2 = c[2] * (h * h);
        let a3 = c[3] * (h * h * h);
        [
            c[0],
            c[0] + a1 * (1.0 / 3.0),
            c[0] + a1 * (2.0 / 3.0) + a2 * (1.0 / 3.0),
            c[0] + a1 + a2 + a3,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_matches_linear_scan() {
        let knots: Vec<f64> = (0..50).map(|i| (i as f64).powf(1.7)).collect();
        let last = knots.len() - 2;
        for k in 0..2000 {
            let t = -5.0 + k as f64 * 0.4;
            let want = if t < knots[1] {
                0
            } else {
                (0..=last).rev().find(|&i| knots[i] <= t).unwrap()
            };
            for hint in [0, 1, 7, 25, 48, 100] {
                assert_eq!(locate(&knots, t, hint), want, "t={t} hint={hint}");
            }
        }
    }

    #[test]
    fn pieces_eval_many_matches_eval() {
        let knots: Vec<f64> = (0..20).map(|i| (i as f64).sqrt() * 3.0).collect();
        let vals: Vec<f64> = knots.iter().map(|t| t.sin()).collect();
        let tans: Vec<f64> = knots.iter().map(|t| t.cos()).collect();
        let p = Pieces::from_hermite(knots.clone(), &vals, &tans, &tans, false);
        let mut ts: Vec<f64> = (0..500).map(|k| -1.0 + k as f64 * 0.03).collect();
        let sorted = p.eval_many(&ts);
        ts.reverse();
        let rev = p.eval_many(&ts);
        ts.reverse();
        for (k, &t) in ts.iter().enumerate() {
            assert_eq!(sorted[k], p.eval(t), "t={t}");
            assert_eq!(rev[ts.len() - 1 - k], p.eval(t), "t={t}");
        }
    }
}
