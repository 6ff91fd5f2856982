//! GOCAD ASCII write/read throughput on the W4 grid TSurf (the Python peers' workload:
//! 1000 x ny cells, 2 triangles per cell, x = 500000 + 10 i, y = 6000000 + 10 j,
//! z = -1000 + 50 sin(x/700) cos(y/900) + 0.001 (x - 500000)), shortest-round-trip
//! floats. Sizes: a map sheet (1e4 triangles) and the peers' 1e6. The `*_props` cases
//! add two per-vertex properties (`dip`, `azimuth`: the full declaration set and class
//! headers, and two values on every `PVRTX` line).
//!
//! `cargo bench --bench gocad_io` ; set `GOCAD_BENCH_DIR` (default /tmp) for the
//! file-based cases.

// criterion_group! generates an undocumented function.
#![allow(missing_docs)]

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{criterion_group, BenchmarkId, Criterion, Throughput};
use georibbon::gocad::{self, Object, ReadOptions, TSurf};
use glam::DVec3;

fn grid(t: usize) -> TSurf {
    let nx = 1000usize;
    let ny = (t / (2 * nx)).max(1);
    let mut pts = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        for i in 0..=nx {
            let x = 500000.0 + 10.0 * i as f64;
            let y = 6000000.0 + 10.0 * j as f64;
            let z = -1000.0 + 50.0 * (x / 700.0).sin() * (y / 900.0).cos() + 0.001 * (x - 500000.0);
            pts.push(DVec3::new(x, y, z));
        }
    }
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    let mut tris = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1));
            tris.push([a, b, d]);
            tris.push([a, d, c]);
        }
    }
    TSurf::from_triangles("x", pts, tris)
}

/// The grid with two properties, `dip` (0.01 degree steps) and `azimuth` (0.1 degree
/// steps), as measured values read from text are: the doubles nearest to those decimals
/// (`k / 100.0`, not `k * 0.01`, which gives `0.07 * 3 = 0.21000000000000002`).
fn grid_props(t: usize) -> TSurf {
    let mut g = grid(t);
    let n = g.points.len();
    let dip: Vec<f64> = (0..n).map(|i| (i % 9001) as f64 / 100.0).collect();
    let az: Vec<f64> = (0..n).map(|i| (i * 7 % 3600) as f64 / 10.0).collect();
    g.add_property("dip", 1, dip).unwrap();
    g.add_property("azimuth", 1, az).unwrap();
    g.properties[0].unit = Some("deg".into());
    g.properties[1].unit = Some("deg".into());
    g
}

fn bench(c: &mut Criterion) {
    let dir = PathBuf::from(std::env::var("GOCAD_BENCH_DIR").unwrap_or_else(|_| "/tmp".into()));
    let mut g = c.benchmark_group("gocad_tsurf");
    g.sample_size(10);
    for &t in &[10_000usize, 1_000_000] {
        let objs = vec![Object::TSurf(grid(t))];
        let mut bytes = Vec::new();
        gocad::write(&mut bytes, &objs).unwrap();
        g.throughput(Throughput::Bytes(bytes.len() as u64));
        g.bench_with_input(BenchmarkId::new("write_mem", t), &objs, |b, o| {
            let mut buf = Vec::with_capacity(bytes.len());
            b.iter(|| {
                buf.clear();
                gocad::write(&mut buf, black_box(o)).unwrap();
            })
        });
        let path = dir.join(format!("georibbon_bench_{t}.ts"));
        g.bench_with_input(BenchmarkId::new("write_path", t), &objs, |b, o| {
            b.iter(|| gocad::write_path(&path, black_box(o)).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("read_mem", t), &bytes, |b, s| {
            b.iter(|| gocad::read(black_box(&s[..]), &ReadOptions::default()).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("read_path", t), &path, |b, p| {
            b.iter(|| gocad::read_path(black_box(p)).unwrap())
        });
        let _ = std::fs::remove_file(&path);
        let objs = vec![Object::TSurf(grid_props(t))];
        let mut bytes = Vec::new();
        gocad::write(&mut bytes, &objs).unwrap();
        g.throughput(Throughput::Bytes(bytes.len() as u64));
        g.bench_with_input(BenchmarkId::new("write_mem_props", t), &objs, |b, o| {
            let mut buf = Vec::with_capacity(bytes.len());
            b.iter(|| {
                buf.clear();
                gocad::write(&mut buf, black_box(o)).unwrap();
            })
        });
        g.bench_with_input(BenchmarkId::new("read_mem_props", t), &bytes, |b, s| {
            b.iter(|| gocad::read(black_box(&s[..]), &ReadOptions::default()).unwrap())
        });
    }
    g.finish();
}

/// `GOCAD_IO_SIMPLE=1 cargo bench --bench gocad_io`: best-of-5 wall-clock timings on
/// the 1e6-triangle grid, in the same MB/s (1e6 bytes) units as the Python peers'
/// RESULTS.md, for a side-by-side run.
fn simple() {
    let dir = PathBuf::from(std::env::var("GOCAD_BENCH_DIR").unwrap_or_else(|_| "/tmp".into()));
    let t: usize = std::env::var("GOCAD_IO_TRIANGLES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let objs = vec![Object::TSurf(grid(t))];
    let mut bytes = Vec::new();
    gocad::write(&mut bytes, &objs).unwrap();
    let size = bytes.len() as f64;
    let path = dir.join(format!("georibbon_simple_{t}.ts"));
    let best = |f: &mut dyn FnMut()| {
        (0..5)
            .map(|_| {
                let t0 = std::time::Instant::now();
                f();
                t0.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let mut buf = Vec::with_capacity(bytes.len());
    let w_mem = best(&mut || {
        buf.clear();
        gocad::write(&mut buf, &objs).unwrap();
    });
    let w_path = best(&mut || gocad::write_path(&path, &objs).unwrap());
    let r_mem = best(&mut || {
        black_box(gocad::read(&bytes[..], &ReadOptions::default()).unwrap());
    });
    let r_path = best(&mut || {
        black_box(gocad::read_path(&path).unwrap());
    });
    let back = gocad::read_path(&path).unwrap();
    assert_eq!(back, objs, "round trip");
    let objs_p = vec![Object::TSurf(grid_props(t))];
    let mut bytes_p = Vec::new();
    gocad::write(&mut bytes_p, &objs_p).unwrap();
    let mut buf_p = Vec::with_capacity(bytes_p.len());
    let w_props = best(&mut || {
        buf_p.clear();
        gocad::write(&mut buf_p, &objs_p).unwrap();
    });
    let r_props = best(&mut || {
        black_box(gocad::read(&bytes_p[..], &ReadOptions::default()).unwrap());
    });
    println!(
        "file {} bytes, {} vertices, {t} triangles, dir {}",
        bytes.len(),
        objs[0].vertex_count(),
        dir.display()
    );
    for (what, s, size) in [
        ("write_mem", w_mem, size),
        ("write_path", w_path, size),
        ("read_mem", r_mem, size),
        ("read_path", r_path, size),
        ("write_mem_props", w_props, bytes_p.len() as f64),
        ("read_mem_props", r_props, bytes_p.len() as f64),
    ] {
        println!("{what:15} {:8.4} s {:8.1} MB/s", s, size / s / 1e6);
    }
    let _ = std::fs::remove_file(&path);
}

criterion_group!(benches, bench);

fn main() {
    if std::env::var_os("GOCAD_IO_SIMPLE").is_some() {
        simple();
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
