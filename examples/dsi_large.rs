//! DSI on a 1000 x 1000 (1e6-vertex) noisy wavy grid: prints, per solver, the time,
//! iterations, residual and the process's peak resident memory (VmHWM).
//!
//! `cargo run --release --example dsi_large -- [cg|cholesky|auto] [N]` (default
//! `auto 1000`); run one solver per process so each peak is its own.

use std::time::Instant;

use georibbon::demo::SplitMix64;
use georibbon::surface::{dsi, DsiOptions, Solver, TriMesh};
use glam::DVec3;

fn vm_hwm() -> String {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .map(|l| l["VmHWM:".len()..].trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let solver = match args.next().as_deref() {
        None | Some("auto") => Solver::Auto,
        Some("cg") => Solver::ConjugateGradient,
        Some("cholesky") => Solver::Cholesky,
        Some(other) => return Err(format!("unknown solver {other:?} (cg, cholesky, auto)").into()),
    };
    let n: usize = match args.next() {
        Some(s) => s.parse()?,
        None => 1000,
    };
    let k = std::f64::consts::TAU / 400.0;
    let mut rng = SplitMix64::new(1989);
    let origin = DVec3::new(500_000.0, 7_000_000.0, 500.0);
    let t = Instant::now();
    let mesh = TriMesh::grid(n, n, origin, 10.0, |x, y| {
        50.0 * (k * x).sin() * (k * y).cos() + 3.0 * rng.normal()
    })?;
    println!(
        "mesh: {} vertices, {} triangles in {:.2} s; VmHWM {}",
        mesh.points.len(),
        mesh.triangles.len(),
        t.elapsed().as_secs_f64(),
        vm_hwm()
    );
    let t = Instant::now();
    let (_, rep) = dsi(&mesh, &DsiOptions::default().with_solver(solver))?;
    println!(
        "dsi ({solver:?} asked): {:?} ran, {} iterations, relative residual {:.2e}, {} fixed, {:.2} s; VmHWM {}",
        rep.solver,
        rep.iterations,
        rep.residual,
        rep.fixed,
        t.elapsed().as_secs_f64(),
        vm_hwm()
    );
    Ok(())
}
