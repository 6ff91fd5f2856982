//! C2 spline fit + evaluation, the workload of SciPy's `CubicSpline` comparison
//! (`benches/compare_scipy.py` runs both side by side): a 3D random walk with
//! chord-length knots, not-a-knot ends, fit through N nodes and evaluation at 10 N
//! uniformly spaced parameters.
//!
//! `cargo bench --bench curve_c2`
// criterion's macros generate undocumented items.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use georibbon::curve::{parameterize, C2Spline, EndCondition, Parameterization};
use glam::DVec3;
use std::hint::black_box;

/// Deterministic 3D random walk (xorshift; steps uniform in [-1, 1]³ metres).
pub fn walk(n: usize) -> Vec<DVec3> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut p = DVec3::new(500_000.0, 6_500_000.0, 300.0);
    (0..n)
        .map(|_| {
            p += DVec3::new(next(), next(), next());
            p
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("c2_fit_eval");
    g.sample_size(20);
    for &n in &[1_000usize, 10_000, 100_000] {
        let pts = walk(n);
        let m = 10 * n;
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("fit_two_step", n), &pts, |b, pts| {
            b.iter(|| {
                let t = parameterize(pts, Parameterization::ChordLength, false).unwrap();
                black_box(C2Spline::interpolate(&t, pts, EndCondition::NotAKnot).unwrap())
            })
        });
        g.bench_with_input(BenchmarkId::new("fit", n), &pts, |b, pts| {
            b.iter(|| {
                black_box(
                    C2Spline::through(pts, Parameterization::ChordLength, EndCondition::NotAKnot)
                        .unwrap(),
                )
            })
        });
        let t = parameterize(&pts, Parameterization::ChordLength, false).unwrap();
        let s = C2Spline::interpolate(&t, &pts, EndCondition::NotAKnot).unwrap();
        let (a, z) = s.domain();
        let step = (z - a) / (m - 1) as f64;
        let ts: Vec<f64> = (0..m).map(|k| a + step * k as f64).collect();
        g.bench_with_input(BenchmarkId::new("eval_many_sorted", m), &ts, |b, ts| {
            b.iter(|| black_box(s.eval_many(ts)))
        });
        g.bench_with_input(BenchmarkId::new("eval_each", m), &ts, |b, ts| {
            b.iter(|| black_box(ts.iter().map(|&x| s.eval(x)).collect::<Vec<_>>()))
        });
        g.bench_with_input(BenchmarkId::new("fit_plus_eval", n), &pts, |b, pts| {
            b.iter(|| {
                let s =
                    C2Spline::through(pts, Parameterization::ChordLength, EndCondition::NotAKnot)
                        .unwrap();
                let (a, z) = s.domain();
                let step = (z - a) / (m - 1) as f64;
                let ts: Vec<f64> = (0..m).map(|k| a + step * k as f64).collect();
                black_box(s.eval_many(&ts))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
