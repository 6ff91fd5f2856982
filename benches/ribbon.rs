//! Ribbons at the size of a national map: 1000 traces of 1000 vertices each (10 m
//! steps, a slowly turning heading within 60 degrees of the strike, a plane whose dip
//! and dip direction vary smoothly along each trace), 200 m down the dip at 50 m row
//! spacing (5 rows), on one core:
//!
//! * `build`: `build_ribbon` for all 1000 traces, along the dip and as depth;
//! * `trim_unfolded`: `trim_folds` on the same ribbons (they do not fold, so nothing is
//!   removed and the whole cost is finding that out: 8e6 triangles);
//! * `trim_folded`: `trim_folds` on 100 traces of 1000 vertices that double back along
//!   the strike twice (three passes lying on each other, about two thirds of the
//!   triangles removed), the ribbons cloned outside the measurement.
//!
//! Each ribbon is dropped as soon as it is built, as a streaming writer would, so the
//! build measures the builder rather than the kernel's first touch of 350 MB.
//!
//! `cargo bench --bench ribbon`

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use georibbon::demo::SplitMix64;
use georibbon::orient::Orientation;
use georibbon::ribbon::{build_ribbon, trim_folds, Extent, Ribbon, RibbonOptions, WidthMode};
use glam::DVec3;
use std::hint::black_box;
use std::time::Duration;

const TRACES: usize = 1000;
const VERTICES: usize = 1000;

struct Line {
    points: Vec<DVec3>,
    orientations: Vec<Orientation>,
}

/// One trace: turning at most 0.01 rad per 10 m (a radius above 1 km, wider than the
/// ribbon), kept within 60 degrees of the strike so that the dip sweep never doubles
/// back; dip 20..70 and dip direction +- 20 degrees varying over a few km.
fn line(rng: &mut SplitMix64, k: usize) -> Line {
    let dd0 = rng.range(0.0, 360.0);
    let dip0 = rng.range(30.0, 60.0);
    let strike = (dd0 + 270.0).to_radians();
    let mut heading = strike;
    let mut p = DVec3::new(
        400_000.0 + 1000.0 * (k % 40) as f64,
        6_000_000.0 + 12_000.0 * (k / 40) as f64,
        rng.range(100.0, 900.0),
    );
    let mut points = Vec::with_capacity(VERTICES);
    let mut orientations = Vec::with_capacity(VERTICES);
    let phase = rng.range(0.0, 6.0);
    for i in 0..VERTICES {
        let a = phase + i as f64 / 150.0;
        let dip = dip0 + 10.0 * a.sin();
        let dd = (dd0 + 20.0 * (0.7 * a).cos() + 360.0) % 360.0;
        orientations.push(Orientation::from_dip_direction_deg(dip, dd).unwrap());
        points.push(p);
        heading = (heading + rng.range(-0.01, 0.01)).clamp(strike - 1.05, strike + 1.05);
        p += DVec3::new(
            heading.sin() * 10.0,
            heading.cos() * 10.0,
            rng.range(-2.0, 2.0),
        );
    }
    Line {
        points,
        orientations,
    }
}

/// A trace running 3 km along the strike of a plane dipping 30 E, back 2.9 km 60 m
/// further down the dip, and along again: three passes within the ribbon's 200 m.
fn doubling_back(k: usize) -> Line {
    let o = Orientation::from_dip_direction_deg(30.0, 90.0).unwrap();
    let (s, d) = (o.strike_vector(), o.dip_vector());
    let origin = DVec3::new(400_000.0, 6_000_000.0 + 5000.0 * k as f64, 500.0);
    let legs = [(0.0, 0.0), (3000.0, 30.0), (100.0, 90.0), (3100.0, 120.0)];
    let per = VERTICES / 3;
    let mut points = vec![origin];
    for w in legs.windows(2) {
        for i in 1..=per {
            let t = i as f64 / per as f64;
            let (a, b) = (
                w[0].0 + (w[1].0 - w[0].0) * t,
                w[0].1 + (w[1].1 - w[0].1) * t,
            );
            points.push(origin + s * a + d * b);
        }
    }
    let orientations = vec![o; points.len()];
    Line {
        points,
        orientations,
    }
}

fn bench(c: &mut Criterion) {
    let mut rng = SplitMix64::new(0x5EED_0001);
    let lines: Vec<Line> = (0..TRACES).map(|k| line(&mut rng, k)).collect();
    let along = RibbonOptions::default()
        .with_extent(Extent::DownDip(200.0))
        .with_row_spacing(50.0);
    let depth = along.with_width_mode(WidthMode::Depth);

    let mut g = c.benchmark_group("ribbon");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(20));
    g.throughput(Throughput::Elements((TRACES * VERTICES) as u64));
    for (name, opts) in [("build_along_dip", along), ("build_depth", depth)] {
        g.bench_function(name, |b| {
            b.iter(|| {
                for l in &lines {
                    black_box(build_ribbon(&l.points, &l.orientations, &opts).unwrap());
                }
            })
        });
    }

    let mut ribbons: Vec<Ribbon> = lines
        .iter()
        .map(|l| build_ribbon(&l.points, &l.orientations, &along).unwrap())
        .collect();
    let folded: usize = ribbons.iter().map(|r| r.folded_triangles.len()).sum();
    assert_eq!(folded, 0, "the benchmark's ribbons should not fold");
    let triangles: usize = ribbons.iter().map(|r| r.triangles.len()).sum();
    g.throughput(Throughput::Elements(triangles as u64));
    g.bench_function("trim_unfolded", |b| {
        b.iter(|| {
            for r in &mut ribbons {
                let rep = trim_folds(r);
                assert_eq!(rep.triangles_removed, 0);
            }
        })
    });

    let folds: Vec<Ribbon> = (0..100)
        .map(|k| {
            let l = doubling_back(k);
            build_ribbon(&l.points, &l.orientations, &along).unwrap()
        })
        .collect();
    let triangles: usize = folds.iter().map(|r| r.triangles.len()).sum();
    g.throughput(Throughput::Elements(triangles as u64));
    g.bench_function("trim_folded", |b| {
        b.iter_batched(
            || folds.clone(),
            |mut rs| {
                let mut removed = 0;
                for r in &mut rs {
                    removed += trim_folds(r).triangles_removed;
                }
                assert!(removed > triangles / 3, "{removed} of {triangles} removed");
                rs
            },
            BatchSize::PerIteration,
        )
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
