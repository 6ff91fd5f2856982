//! Measuring a skeleton's skin against an analytic syncline (shared by the straight and
//! the curved syncline tests).

use georibbon::skeleton::Skeleton;
use glam::DVec3;

/// What the measurement needs of an analytic syncline model.
pub trait SynclineModel {
    /// Exact distance from `p` to the analytic horizon, metres.
    fn distance(&self, p: DVec3) -> f64;
    /// The across-axis coordinate `x'` in `[a, b]` where the horizon crops out at
    /// along-axis coordinate `s`.
    fn outcrop(&self, s: f64, a: f64, b: f64) -> f64;
    /// The map point at across-axis `x'` and along-axis `s` (z on the ground).
    fn map(&self, xp: f64, s: f64) -> DVec3;
}

/// Distance of the skin to the horizon, coverage of the ground between the limbs, and
/// triangles facing down.
#[derive(Debug)]
pub struct Stats {
    pub median: f64,
    pub p90: f64,
    pub max: f64,
    pub coverage: f64,
    pub facing_down: usize,
}

fn point_in_triangle(p: (f64, f64), a: DVec3, b: DVec3, c: DVec3) -> bool {
    let cross = |o: DVec3, u: DVec3| (u.x - o.x) * (p.1 - o.y) - (u.y - o.y) * (p.0 - o.x);
    let (d1, d2, d3) = (cross(a, b), cross(b, c), cross(c, a));
    let neg = d1 < 0.0 || d2 < 0.0 || d3 < 0.0;
    let pos = d1 > 0.0 || d2 > 0.0 || d3 > 0.0;
    !(neg && pos)
}

/// Measure the skin: distances of its vertices to the horizon, and the fraction of a
/// 25 m grid of map points between the limbs (along-axis -1000..1000 m) under its map
/// projection.
pub fn measure<M: SynclineModel>(m: &M, sk: &Skeleton) -> Stats {
    let mut d: Vec<f64> = sk.skin.points.iter().map(|p| m.distance(*p)).collect();
    d.sort_by(f64::total_cmp);
    let n = d.len();
    let pts = &sk.skin.points;
    let facing_down = sk
        .skin
        .triangles
        .iter()
        .filter(|t| (pts[t[1]] - pts[t[0]]).cross(pts[t[2]] - pts[t[0]]).z <= 0.0)
        .count();
    let (mut inside, mut covered) = (0usize, 0usize);
    let mut s = -1000.0;
    while s <= 1000.0 {
        let (l, r) = (m.outcrop(s, -1500.0, 0.0), m.outcrop(s, 0.0, 1500.0));
        let mut xp = l + 12.5;
        while xp < r {
            inside += 1;
            let q = m.map(xp, s);
            if sk
                .skin
                .triangles
                .iter()
                .any(|t| point_in_triangle((q.x, q.y), pts[t[0]], pts[t[1]], pts[t[2]]))
            {
                covered += 1;
            }
            xp += 25.0;
        }
        s += 25.0;
    }
    Stats {
        median: d[n / 2],
        p90: d[(0.9 * n as f64) as usize],
        max: d[n - 1],
        coverage: covered as f64 / inside as f64,
        facing_down,
    }
}

/// Assert the distances below `bounds` (median, p90, max), the coverage at least
/// `min_coverage`, and no triangle facing down.
pub fn check(label: &str, s: &Stats, bounds: [f64; 3], min_coverage: f64) {
    assert!(
        s.median < bounds[0] && s.p90 < bounds[1] && s.max < bounds[2],
        "{label}: median {} p90 {} max {}, wanted below {bounds:?}",
        s.median,
        s.p90,
        s.max
    );
    assert!(
        s.coverage >= min_coverage,
        "{label}: coverage {} below {min_coverage}",
        s.coverage
    );
    assert_eq!(s.facing_down, 0, "{label}: triangles facing down");
}
