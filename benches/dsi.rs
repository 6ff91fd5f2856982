//! DSI smoothing of a noisy wavy grid (z = 50 sin(kx) cos(ky) m, 3 m noise, 10 m
//! spacing, fixed border, default data weight), by both solvers: a regional map's
//! surface of 1e4 vertices and a detailed one of 1e5.
//!
//! `cargo bench --bench dsi`; the 1e6-vertex case with its peak memory is
//! `cargo run --release --example dsi_large`.
// criterion's macros generate undocumented items.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use georibbon::demo::SplitMix64;
use georibbon::surface::{dsi, DsiOptions, Solver, TriMesh};
use glam::DVec3;
use std::hint::black_box;

/// An `n` x `n` noisy wavy grid at UTM-like coordinates.
pub fn wavy(n: usize) -> TriMesh {
    let k = std::f64::consts::TAU / 400.0;
    let mut rng = SplitMix64::new(1989);
    let origin = DVec3::new(500_000.0, 7_000_000.0, 500.0);
    TriMesh::grid(n, n, origin, 10.0, |x, y| {
        50.0 * (k * x).sin() * (k * y).cos() + 3.0 * rng.normal()
    })
    .expect("finite grid")
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("dsi");
    g.sample_size(10);
    for &n in &[100usize, 317] {
        let mesh = wavy(n);
        let v = mesh.points.len();
        g.throughput(Throughput::Elements(v as u64));
        for (name, solver) in [
            ("cg", Solver::ConjugateGradient),
            ("cholesky", Solver::Cholesky),
        ] {
            let opts = DsiOptions::default().with_solver(solver);
            g.bench_with_input(BenchmarkId::new(name, v), &mesh, |b, m| {
                b.iter(|| dsi(black_box(m), &opts).expect("dsi"))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
