//! Draping and tying at the sizes of the peer workloads W2 and W3
//! (/work/shared/bench/peers/RESULTS.md, scripts w2_drape.py and w3_tie.py):
//!
//! * W2: 1e6 random-walk points (sigma 20 m per step, folded inside the cell centres)
//!   draped bilinearly on a 4000 x 4000 DEM of 10 m cells (f32 values, held as f64);
//! * W3: 1e5 uniform stations tied to 1000 lines x 1000 vertices (10 m steps, slowly
//!   turning heading, 100 km box) with a 500 m buffer, R-tree build included.
//!
//! Data are made with the same formulas as the peer scripts, but with a different
//! random generator (SplitMix64 + Box-Muller), so the point sets are statistically, not
//! bitwise, the same.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use georibbon::gis::{drape, tie, Dem, DrapeOptions, GeoTransform, Spacing, TieOptions};
use glam::DVec3;

struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let u = self.uniform().max(1e-300);
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

const X0: f64 = 500000.0;
const Y0: f64 = 6040000.0;
const DX: f64 = 10.0;

fn make_dem(n: usize) -> Dem {
    let mut r = Rng(20240602);
    let mut data = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (j as f64 * DX, i as f64 * DX);
            let z = 500.0
                + 200.0 * (x / 3000.0).sin() * (y / 2000.0).cos()
                + 50.0 * (x / 300.0 + y / 500.0).sin()
                + r.normal();
            data.push(f64::from(z as f32));
        }
    }
    Dem::new(
        n,
        n,
        GeoTransform {
            x0: X0,
            y0: Y0,
            dx: DX,
            dy: -DX,
        },
        data,
    )
    .unwrap()
}

fn fold(v: f64, lo: f64, hi: f64) -> f64 {
    let span = hi - lo;
    let w = (v - lo).rem_euclid(2.0 * span);
    lo + if w > span { 2.0 * span - w } else { w }
}

fn make_walk(n: usize, grid: usize) -> Vec<(f64, f64)> {
    let mut r = Rng(20240602 + n as u64);
    let g = grid as f64;
    let (lo_x, hi_x) = (X0 + 0.5 * DX + 1e-6, X0 + (g - 0.5) * DX - 1e-6);
    let (lo_y, hi_y) = (Y0 - (g - 0.5) * DX + 1e-6, Y0 - 0.5 * DX - 1e-6);
    let (mut x, mut y) = (X0 + g * DX / 2.0, Y0 - g * DX / 2.0);
    (0..n)
        .map(|_| {
            x += r.normal() * 2.0 * DX;
            y += r.normal() * 2.0 * DX;
            (fold(x, lo_x, hi_x), fold(y, lo_y, hi_y))
        })
        .collect()
}

fn bench_drape(c: &mut Criterion) {
    let grid = 4000;
    let dem = make_dem(grid);
    let mut g = c.benchmark_group("W2_drape");
    g.sample_size(10);
    for n in [100_000usize, 1_000_000] {
        let walk = make_walk(n, grid);
        g.bench_with_input(BenchmarkId::new("sample_bilinear", n), &walk, |b, w| {
            b.iter(|| {
                w.iter()
                    .map(|&(x, y)| dem.sample_bilinear(x, y).unwrap_or(0.0))
                    .sum::<f64>()
            })
        });
        let line = geo::LineString::from(walk.clone());
        let opts = DrapeOptions::new().with_spacing(Spacing::None);
        g.bench_with_input(BenchmarkId::new("drape_vertices_only", n), &line, |b, l| {
            b.iter(|| drape(&dem, l, &opts).unwrap().len())
        });
    }
    // Densified to the cell size: a 1e5-vertex walk becomes ~3e5 points.
    let line = geo::LineString::from(make_walk(100_000, grid));
    g.bench_function("drape_densified_cellsize/100000", |b| {
        b.iter(|| drape(&dem, &line, &DrapeOptions::new()).unwrap().len())
    });
    g.finish();
}

fn make_lines(k: usize, verts: usize) -> Vec<Vec<DVec3>> {
    let mut r = Rng(20240603);
    let (ox, oy, bx) = (500000.0, 6000000.0, 100_000.0);
    (0..k)
        .map(|_| {
            let mut p = DVec3::new(ox + r.uniform() * bx, oy + r.uniform() * bx, 0.0);
            let mut h = r.uniform() * std::f64::consts::TAU;
            let mut l = Vec::with_capacity(verts);
            l.push(p);
            for _ in 1..verts {
                h += r.normal() * 0.03;
                let step = 8.0 + 4.0 * r.uniform();
                p += DVec3::new(step * h.cos(), step * h.sin(), 0.0);
                l.push(p);
            }
            l
        })
        .collect()
}

fn bench_tie(c: &mut Criterion) {
    let lines = make_lines(1000, 1000);
    let mut r = Rng(20240604);
    let pts: Vec<(f64, f64)> = (0..100_000)
        .map(|_| (500000.0 + r.uniform() * 1e5, 6000000.0 + r.uniform() * 1e5))
        .collect();
    let opts = TieOptions::new(500.0);
    let matched = tie(&lines, &pts, &opts)
        .iter()
        .filter(|t| t.is_some())
        .count();
    eprintln!(
        "W3: {matched} of {} stations tied (peer: 64,329 with its own generator)",
        pts.len()
    );
    let mut g = c.benchmark_group("W3_tie");
    g.sample_size(10);
    g.bench_function("rtree_segments/100000", |b| {
        b.iter(|| tie(&lines, &pts, &opts).len())
    });
    g.finish();
}

criterion_group!(benches, bench_drape, bench_tie);
criterion_main!(benches);
