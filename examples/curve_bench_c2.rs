//! Time a C2 spline fit through N 3D nodes plus evaluation at M sorted parameters,
//! best of R runs, on one core; prints one line
//! `georibbon fit_s eval_s total_s x y z eval_into_s fit_two_step_s`: the point at M/3,
//! the evaluation alone (parameters built, output buffer reused), and the fit as `parameterize` then
//! `C2Spline::interpolate` (the same curve in two calls) instead of `C2Spline::through`.
//! Used by `benches/compare_scipy.py` to compare with SciPy on the same data.
//!
//! `cargo run --release --example curve_bench_c2 -- NODES.f64 M [R]` where NODES.f64 is
//! raw little-endian f64 x,y,z triples.

use std::time::Instant;

use georibbon::curve::{parameterize, C2Spline, EndCondition, Parameterization};
use glam::DVec3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        return Err("usage: curve_bench_c2 NODES.f64 M [REPEATS]".into());
    }
    let bytes = std::fs::read(&args[1])?;
    let vals: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
        .collect();
    let pts: Vec<DVec3> = vals
        .chunks_exact(3)
        .map(|c| DVec3::new(c[0], c[1], c[2]))
        .collect();
    let m: usize = args[2].parse()?;
    let reps: usize = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(5);
    let (mut best_fit, mut best_eval, mut best_total) =
        (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut check = DVec3::ZERO;
    let mut best_into = f64::INFINITY;
    let mut best_two_step = f64::INFINITY;
    let mut buf = Vec::new();
    let check_fit = C2Spline::through(&pts, Parameterization::ChordLength, EndCondition::NotAKnot)?;
    for _ in 0..reps {
        let t0 = Instant::now();
        let s = C2Spline::through(&pts, Parameterization::ChordLength, EndCondition::NotAKnot)?;
        let t1 = Instant::now();
        let (a, b) = s.domain();
        let step = (b - a) / (m - 1) as f64;
        let ts: Vec<f64> = (0..m).map(|k| a + step * k as f64).collect();
        let out = s.eval_many(&ts);
        let t2 = Instant::now();
        check = out[m / 3];
        let t3 = Instant::now();
        s.eval_many_into(&ts, &mut buf);
        best_into = best_into.min(t3.elapsed().as_secs_f64());
        assert_eq!(buf[m / 3], check);
        best_fit = best_fit.min((t1 - t0).as_secs_f64());
        best_eval = best_eval.min((t2 - t1).as_secs_f64());
        best_total = best_total.min((t2 - t0).as_secs_f64());
    }
    // The two-call fit in a loop of its own, so that its allocations do not change
    // what the main loop's evaluation finds in the allocator.
    for _ in 0..reps {
        let t4 = Instant::now();
        let t = parameterize(&pts, Parameterization::ChordLength, false)?;
        let two = C2Spline::interpolate(&t, &pts, EndCondition::NotAKnot)?;
        best_two_step = best_two_step.min(t4.elapsed().as_secs_f64());
        assert_eq!(two.eval(1.0), check_fit.eval(1.0));
    }
    println!(
        "georibbon {best_fit:.6} {best_eval:.6} {best_total:.6} {} {} {} {best_into:.6} {best_two_step:.6}",
        check.x, check.y, check.z
    );
    Ok(())
}
