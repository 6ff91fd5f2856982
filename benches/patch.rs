//! Skinning 200 ribs of 100 control points each (cubic B-splines on one knot vector,
//! profiles of a plunging syncline 1.4 km wide, ribs 20 m apart at UTM coordinates)
//! into a NURBS surface, and tessellating it to a 1 m chordal tolerance; each step
//! alone and both together.
//!
//! `cargo bench --bench patch` (release).
// criterion's macros generate undocumented items.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use georibbon::curve::Nurbs;
use georibbon::patch::{skin, tessellate, SkinOptions};
use glam::DVec4;
use std::hint::black_box;

/// `count` ribs of `n` control points: z = 600 - 0.17 y + 400 (1 - cos(k x)) sampled on
/// x in [-700, 700] m, with the trough wandering a little from rib to rib.
pub fn ribs(count: usize, n: usize) -> Vec<Nurbs> {
    let p = 3;
    let mut knots = vec![0.0; p + 1];
    for i in 1..n - p {
        knots.push(i as f64 / (n - p) as f64);
    }
    knots.extend([1.0; 4]);
    let k = std::f64::consts::TAU / 3000.0;
    (0..count)
        .map(|r| {
            let y = 20.0 * r as f64;
            let shift = 30.0 * (y / 700.0).sin();
            let ctrl = (0..n)
                .map(|i| {
                    let x = -700.0 + 1400.0 * i as f64 / (n - 1) as f64;
                    let z = 600.0 - 0.17 * y + 400.0 * (1.0 - (k * (x - shift)).cos());
                    DVec4::new(500_000.0 + x, 4_100_000.0 + y, z, 1.0)
                })
                .collect();
            Nurbs::try_new(p, knots.clone(), ctrl).expect("rib")
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let ribs = ribs(200, 100);
    let opts = SkinOptions::default();
    let s = skin(&ribs, &opts).expect("skin").surface;
    let t = tessellate(&s, 1.0, false).expect("tessellate");
    eprintln!(
        "200 ribs x 100 control points: surface {} x {} control points; tessellation at 1 m: \
         {} vertices, {} triangles, bound {:.3} m",
        s.count_u(),
        s.count_v(),
        t.points.len(),
        t.triangles.len(),
        t.bound
    );
    let mut g = c.benchmark_group("patch");
    g.sample_size(10);
    g.bench_function("skin_200x100", |b| {
        b.iter(|| skin(black_box(&ribs), &opts).expect("skin"))
    });
    g.bench_function("tessellate_1m", |b| {
        b.iter(|| tessellate(black_box(&s), 1.0, false).expect("tessellate"))
    });
    g.bench_function("skin_and_tessellate_1m", |b| {
        b.iter(|| {
            let s = skin(black_box(&ribs), &opts).expect("skin").surface;
            tessellate(&s, 1.0, false).expect("tessellate")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
