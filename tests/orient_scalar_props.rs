//! Property tests of the carried-field interpolation (`orient::interpolate_scalar`) on
//! random, unevenly spaced stations: every method is exact at the stations and never
//! leaves the range of the two stations around a position; PCHIP and linear reproduce
//! linear data; the reach leaves exactly the positions farther than it without a value.

use georibbon::orient::{interpolate_scalar, ScalarInterpolation, ScalarOptions, ScalarSample};
use proptest::prelude::*;

/// Stations at distinct, unevenly spaced positions (gaps 0.01 m to 2 km) with values
/// over several orders of magnitude.
fn stations() -> impl Strategy<Value = Vec<ScalarSample>> {
    prop::collection::vec((-2.0..3.3f64, -1e4..1e4f64), 2..20).prop_map(|steps| {
        let mut s = 0.0;
        steps
            .into_iter()
            .map(|(gap, value)| {
                s += 10f64.powf(gap);
                ScalarSample { s, value }
            })
            .collect()
    })
}

fn method() -> impl Strategy<Value = ScalarInterpolation> {
    prop_oneof![
        Just(ScalarInterpolation::Pchip),
        Just(ScalarInterpolation::Linear),
        Just(ScalarInterpolation::Nearest),
    ]
}

proptest! {
    #[test]
    fn scalar_bounded_and_exact(st in stations(), m in method(), fr in prop::collection::vec(0.0..1.0f64, 1..30)) {
        let opts = ScalarOptions::default().with_interpolation(m);
        let at: Vec<f64> = st.iter().map(|c| c.s).collect();
        let got = interpolate_scalar(&at, &st, &opts).unwrap();
        for (c, g) in st.iter().zip(&got) {
            prop_assert_eq!(g.unwrap(), c.value, "station at {}", c.s);
        }
        for w in st.windows(2) {
            let at: Vec<f64> = fr.iter().map(|f| w[0].s + f * (w[1].s - w[0].s)).collect();
            let got = interpolate_scalar(&at, &st, &opts).unwrap();
            let (lo, hi) = (w[0].value.min(w[1].value), w[0].value.max(w[1].value));
            let tol = 4.0 * f64::EPSILON * lo.abs().max(hi.abs());
            for (s, g) in at.iter().zip(&got) {
                let g = g.unwrap();
                prop_assert!(g >= lo - tol && g <= hi + tol,
                    "{:?} at {}: {} outside [{}, {}] of the stations at {} and {}", m, s, g, lo, hi, w[0].s, w[1].s);
            }
        }
    }

    #[test]
    fn scalar_linear_data_reproduced(st in stations(), a in -1e3..1e3f64, b in -10.0..10.0f64, fr in prop::collection::vec(0.0..1.0f64, 1..30)) {
        let st: Vec<ScalarSample> = st.iter().map(|c| ScalarSample { s: c.s, value: a + b * c.s }).collect();
        let (s0, s1) = (st[0].s, st[st.len() - 1].s);
        let at: Vec<f64> = fr.iter().map(|f| s0 + f * (s1 - s0)).collect();
        let ymax = st.iter().map(|c| c.value.abs()).fold(1.0, f64::max);
        let gaps: Vec<f64> = st.windows(2).map(|w| w[1].s - w[0].s).collect();
        let ratio = gaps.iter().copied().fold(0.0, f64::max) / gaps.iter().copied().fold(f64::INFINITY, f64::min);
        for m in [ScalarInterpolation::Pchip, ScalarInterpolation::Linear] {
            let got = interpolate_scalar(&at, &st, &ScalarOptions::default().with_interpolation(m)).unwrap();
            for (s, g) in at.iter().zip(&got) {
                let want = a + b * s;
                // The stations' values a + b s are themselves rounded (to ε |y|); a slope
                // taken over a span h carries that error divided by h, and the cubic
                // carries a slope error over the longest span: the bound grows with the
                // ratio of the longest span to the shortest (1 cm next to 2 km, as
                // generated, is 2e5). Exact data would give exact results.
                let tol = 8.0 * f64::EPSILON * ymax * (1.0 + ratio);
                prop_assert!((g.unwrap() - want).abs() <= tol, "{:?} at {}: {:?} vs {}", m, s, g, want);
            }
        }
    }

    #[test]
    fn scalar_reach_is_the_distance_to_the_nearest_station(st in stations(), reach in 0.0..500.0f64, fr in prop::collection::vec(-0.2..1.2f64, 1..30)) {
        let (s0, s1) = (st[0].s, st[st.len() - 1].s);
        let at: Vec<f64> = fr.iter().map(|f| s0 + f * (s1 - s0)).collect();
        let with = interpolate_scalar(&at, &st, &ScalarOptions::default().with_reach(reach)).unwrap();
        let without = interpolate_scalar(&at, &st, &ScalarOptions::default()).unwrap();
        for ((s, w), f) in at.iter().zip(&with).zip(&without) {
            let d = st.iter().map(|c| (c.s - s).abs()).fold(f64::INFINITY, f64::min);
            if d > reach {
                prop_assert_eq!(*w, None, "at {} ({} m from a station, reach {})", s, d, reach);
            } else {
                prop_assert_eq!(*w, *f, "at {} ({} m from a station, reach {})", s, d, reach);
            }
        }
    }
}
