//! TEMPORARY shim until the curve toolkit lands (replaced at merge).
#![allow(missing_docs)]
use glam::DVec3;

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CurveError {
    #[error("curve: {0}")]
    Invalid(String),
}

#[derive(Debug, Clone, Copy)]
pub enum EndCondition {
    Natural,
}

#[derive(Debug, Clone)]
pub struct C2Spline {
    t: Vec<f64>,
    p: Vec<DVec3>,
    m: Vec<DVec3>,
}

impl C2Spline {
    pub fn interpolate(t: &[f64], p: &[DVec3], _e: EndCondition) -> Result<Self, CurveError> {
        let n = t.len();
        if n < 2 || n != p.len() {
            return Err(CurveError::Invalid("need 2 points".into()));
        }
        // natural spline second derivatives
        let mut m = vec![DVec3::ZERO; n];
        if n > 2 {
            let mut c = vec![0.0; n];
            let mut d = vec![DVec3::ZERO; n];
            for i in 1..n - 1 {
                let h0 = t[i] - t[i - 1];
                let h1 = t[i + 1] - t[i];
                let a = h0 / 6.0;
                let b = (h0 + h1) / 3.0;
                let cc = h1 / 6.0;
                let r = (p[i + 1] - p[i]) / h1 - (p[i] - p[i - 1]) / h0;
                let denom = b - a * c[i - 1];
                c[i] = cc / denom;
                d[i] = (r - d[i - 1] * a) / denom;
            }
            for i in (1..n - 1).rev() {
                m[i] = d[i] - m[i + 1] * c[i];
            }
        }
        Ok(Self { t: t.to_vec(), p: p.to_vec(), m })
    }
    pub fn eval(&self, x: f64) -> DVec3 {
        let n = self.t.len();
        let j = self.t.partition_point(|&k| k <= x).clamp(1, n - 1);
        let (t0, t1) = (self.t[j - 1], self.t[j]);
        let h = t1 - t0;
        let a = (t1 - x) / h;
        let b = (x - t0) / h;
        self.p[j - 1] * a
            + self.p[j] * b
            + (self.m[j - 1] * (a * a * a - a) + self.m[j] * (b * b * b - b)) * (h * h / 6.0)
    }
}
