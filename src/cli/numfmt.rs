//! Numbers as a person reads them in summaries (`info`, reports): rounded to a stated
//! number of decimals with trailing zeros dropped, and in the shortest exponent form
//! when very large or very small. Files keep full precision; this is only for text.

/// `v` rounded to `decimals` decimals, trailing zeros (and a trailing point) dropped,
/// `-0` as `0`; the shortest round-trip exponent form (`-3.4028235e38`) when
/// `|v| >= 1e12`, or when `1e-9 <= |v|` and it would round to zero (the float32 form
/// when `v` is a float32 value, as a float32 raster's nodata is).
pub fn num(v: f64, decimals: usize) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    // Below 1e-9 a value is rounding noise (a grid origin of -4.4e-16): shown as 0.
    let tiny = v.abs() >= 1e-9 && v.abs() < 0.5 * 10f64.powi(-(decimals as i32));
    if v.abs() >= 1e12 || tiny {
        // A float32 raster's value reads as its float32 shortest form.
        let single = v as f32;
        if single as f64 == v {
            return format!("{single:e}");
        }
        return format!("{v:e}");
    }
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn summaries_round_and_trim() {
        assert_eq!(num(971.002897605575, 3), "971.003");
        assert_eq!(num(500010.0, 3), "500010");
        assert_eq!(num(-0.0000000000000004440892098500626, 3), "0");
        assert_eq!(num(3.8840115904223, 6), "3.884012");
        assert_eq!(
            num(-3.4028230607370965e38, 3),
            "-3.402823e38",
            "float32 value"
        );
        assert_eq!(num(f64::MIN, 3), "-1.7976931348623157e308");
        assert_eq!(num(-99999.0, 3), "-99999");
        assert_eq!(num(0.0001234, 3), "1.234e-4");
        assert_eq!(num(f64::NAN, 3), "NaN");
    }
}
