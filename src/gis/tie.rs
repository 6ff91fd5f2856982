//! Tying stations to draped traces (spatial buffering) with an R-tree over segments.

use glam::{DVec2, DVec3};
use rstar::{PointDistance, RTree, RTreeObject, AABB};

/// Options for [`tie`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct TieOptions {
    /// The buffer distance (map units): a station farther than this from every trace
    /// (2D map distance) is not tied. Default 100.
    pub buffer: f64,
}

impl Default for TieOptions {
    fn default() -> Self {
        TieOptions { buffer: 100.0 }
    }
}

impl TieOptions {
    /// Options with the given buffer distance.
    pub fn new(buffer: f64) -> Self {
        TieOptions { buffer }
    }
    /// Set the buffer distance.
    pub fn with_buffer(mut self, buffer: f64) -> Self {
        self.buffer = buffer;
        self
    }
}

/// Where a station is tied to a trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tie {
    /// Index of the trace in the input slice.
    pub trace: usize,
    /// Arc length along the 3D draped trace from its first vertex to the foot point.
    pub s: f64,
    /// 2D map distance from the station to the foot point.
    pub offset: f64,
    /// The foot point: the nearest point of the trace in map view, on the 3D trace
    /// (z interpolated linearly along the segment).
    pub foot: DVec3,
    /// Index of the segment (`vertex segment .. segment + 1`) holding the foot point.
    pub segment: usize,
}

/// One trace segment in the R-tree.
struct Seg {
    a: [f64; 2],
    b: [f64; 2],
    trace: usize,
    segment: usize,
}

/// The parameter in [0, 1] of the point of segment `a b` nearest to `p` (map view).
#[inline]
fn foot_param(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    let d = b - a;
    let l2 = d.length_squared();
    if l2 == 0.0 {
        0.0
    } else {
        ((p - a).dot(d) / l2).clamp(0.0, 1.0)
    }
}

#[inline]
fn seg_distance_2(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    let t = foot_param(a, b, p);
    (a + (b - a) * t - p).length_squared()
}

impl RTreeObject for Seg {
    type Envelope = AABB<[f64; 2]>;
    fn envelope(&self) -> Self::Envelope {
        AABB::from_corners(self.a, self.b)
    }
}

impl PointDistance for Seg {
    fn distance_2(&self, p: &[f64; 2]) -> f64 {
        seg_distance_2(self.a.into(), self.b.into(), (*p).into())
    }
}

/// Build the tie for a station at `p` on a given segment (shared with the oracle in tests).
fn make_tie(lines: &[Vec<DVec3>], cum: &[Vec<f64>], trace: usize, segment: usize, p: DVec2) -> Tie {
    let (a, b) = (lines[trace][segment], lines[trace][segment + 1]);
    let t = foot_param(a.truncate(), b.truncate(), p);
    let foot = a + (b - a) * t;
    Tie {
        trace,
        s: cum[trace][segment] + (b - a).length() * t,
        offset: seg_distance_2(a.truncate(), b.truncate(), p).sqrt(),
        foot,
        segment,
    }
}

fn cumulative(lines: &[Vec<DVec3>]) -> Vec<Vec<f64>> {
    lines
        .iter()
        .map(|l| {
            let mut c = Vec::with_capacity(l.len());
            let mut s = 0.0;
            c.push(0.0);
            for w in l.windows(2) {
                s += (w[1] - w[0]).length();
                c.push(s);
            }
            c
        })
        .collect()
}

/// Tie each station (map position) to the nearest draped trace within the buffer.
///
/// Distances are 2D map distances to the traces' segments; the tie is on the segment
/// with the smallest distance, ties broken by the lowest trace index and then the lowest
/// segment index, so the result is deterministic. `s` is the 3D arc length along the
/// draped trace to the foot point. Stations with a non-finite position, or farther than
/// `opts.buffer` from every trace, get `None`. Traces with fewer than 2 vertices are
/// ignored. Uses an R-tree (`rstar`) over all segments: O((n + m) log n).
pub fn tie(lines: &[Vec<DVec3>], points: &[(f64, f64)], opts: &TieOptions) -> Vec<Option<Tie>> {
    let cum = cumulative(lines);
    let segs: Vec<Seg> = lines
        .iter()
        .enumerate()
        .flat_map(|(trace, l)| {
            l.windows(2).enumerate().map(move |(segment, w)| Seg {
                a: [w[0].x, w[0].y],
                b: [w[1].x, w[1].y],
                trace,
                segment,
            })
        })
        .collect();
    let tree = RTree::bulk_load(segs);
    let buffer = opts.buffer;
    let max_d2 = if buffer >= 0.0 { buffer * buffer } else { -1.0 };
    points
        .iter()
        .map(|&(x, y)| {
            if !(x.is_finite() && y.is_finite()) || max_d2 < 0.0 {
                return None;
            }
            let p = [x, y];
            let mut best: Option<(f64, usize, usize)> = None;
            for (seg, d2) in tree.nearest_neighbor_iter_with_distance_2(&p) {
                if d2 > max_d2 {
                    break;
                }
                match best {
                    None => best = Some((d2, seg.trace, seg.segment)),
                    Some((bd2, bt, bs)) => {
                        if d2 > bd2 {
                            break;
                        }
                        if (seg.trace, seg.segment) < (bt, bs) {
                            best = Some((bd2, seg.trace, seg.segment));
                        }
                    }
                }
            }
            best.map(|(_, t, s)| make_tie(lines, &cum, t, s, DVec2::new(x, y)))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (SplitMix64) for test data.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn brute(lines: &[Vec<DVec3>], points: &[(f64, f64)], buffer: f64) -> Vec<Option<Tie>> {
        let cum = cumulative(lines);
        points
            .iter()
            .map(|&(x, y)| {
                let p = DVec2::new(x, y);
                let mut best: Option<(f64, usize, usize)> = None;
                for (t, l) in lines.iter().enumerate() {
                    for s in 0..l.len().saturating_sub(1) {
                        let d2 = seg_distance_2(l[s].truncate(), l[s + 1].truncate(), p);
                        if d2 <= buffer * buffer && best.is_none_or(|(b, _, _)| d2 < b) {
                            best = Some((d2, t, s));
                        }
                    }
                }
                best.map(|(_, t, s)| make_tie(lines, &cum, t, s, p))
            })
            .collect()
    }

    #[test]
    fn tie_matches_brute_force_oracle_fixed_seeds() {
        for seed in [1u64, 7, 42, 2024] {
            let mut r = Rng(seed);
            let lines: Vec<Vec<DVec3>> = (0..20)
                .map(|_| {
                    let mut p = DVec3::new(r.next() * 1000.0, r.next() * 1000.0, r.next() * 100.0);
                    let n = 2 + (r.next() * 30.0) as usize;
                    (0..n)
                        .map(|_| {
                            let q = p;
                            p += DVec3::new(
                                r.next() * 60.0 - 30.0,
                                r.next() * 60.0 - 30.0,
                                r.next() * 10.0 - 5.0,
                            );
                            q
                        })
                        .collect()
                })
                .collect();
            let pts: Vec<(f64, f64)> = (0..500)
                .map(|_| (r.next() * 1100.0 - 50.0, r.next() * 1100.0 - 50.0))
                .collect();
            for buffer in [5.0, 40.0, 300.0] {
                let got = tie(&lines, &pts, &TieOptions::new(buffer));
                let want = brute(&lines, &pts, buffer);
                for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                    assert_eq!(
                        g, w,
                        "seed {seed} buffer {buffer} station {i} at {:?}",
                        pts[i]
                    );
                }
                assert!(
                    got.iter().any(|t| t.is_some()),
                    "seed {seed} buffer {buffer}: nothing tied"
                );
            }
        }
    }

    #[test]
    fn tie_closed_form_on_a_sloping_line() {
        // A straight trace from (0,0,0) to (100,0,100): 3D length 100*sqrt(2).
        let lines = vec![vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(50.0, 0.0, 50.0),
            DVec3::new(100.0, 0.0, 100.0),
        ]];
        let t = tie(
            &lines,
            &[(75.0, 3.0), (-4.0, 0.0), (75.0, 30.0)],
            &TieOptions::new(10.0),
        );
        let a = t[0].unwrap();
        assert_eq!((a.trace, a.segment), (0, 1));
        assert!((a.s - 75.0 * 2f64.sqrt()).abs() < 1e-12, "s {}", a.s);
        assert!(
            (a.offset - 3.0).abs() < 1e-12
                && (a.foot - DVec3::new(75.0, 0.0, 75.0)).length() < 1e-12,
            "{a:?}"
        );
        let b = t[1].unwrap();
        assert_eq!(
            (b.s, b.offset, b.segment),
            (0.0, 4.0, 0),
            "beyond the start, the foot is the first vertex"
        );
        assert!(t[2].is_none(), "30 m away with a 10 m buffer");
    }

    #[test]
    fn tie_equal_distance_goes_to_lowest_trace() {
        let l = |y: f64| vec![DVec3::new(0.0, y, 0.0), DVec3::new(10.0, y, 0.0)];
        let lines = vec![l(2.0), l(-2.0), l(2.0)];
        let t = tie(&lines, &[(5.0, 0.0)], &TieOptions::new(5.0))[0].unwrap();
        assert_eq!(t.trace, 0, "{t:?}");
        let lines = vec![l(3.0), l(-2.0), l(2.0)];
        assert_eq!(
            tie(&lines, &[(5.0, 0.0)], &TieOptions::new(5.0))[0]
                .unwrap()
                .trace,
            1
        );
        assert!(tie(&lines, &[(f64::NAN, 0.0)], &TieOptions::new(5.0))[0].is_none());
    }
}
