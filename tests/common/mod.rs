//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod syncline;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The crate root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shipped demo data set.
pub fn demo_dir() -> PathBuf {
    root().join("testdata/demo")
}

/// `../shared/realdata`, if present.
pub fn realdata() -> Option<PathBuf> {
    let p = root().join("../shared/realdata");
    p.is_dir().then_some(p)
}

/// Copy the demo inputs (not its outputs) into `dir`.
pub fn copy_demo(dir: &Path) {
    for e in std::fs::read_dir(demo_dir()).expect("demo dir") {
        let e = e.expect("entry");
        if e.file_type().expect("type").is_file() {
            std::fs::copy(e.path(), dir.join(e.file_name())).expect("copy");
        }
    }
}

/// Run the `georibbon` binary.
pub fn georibbon(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_georibbon"))
        .args(args)
        .output()
        .expect("run georibbon")
}

/// Files in `dir` (recursively), as sorted relative paths; empty if it does not exist.
pub fn files_in(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    fn walk(base: &Path, d: &Path, out: &mut Vec<String>) {
        if let Ok(rd) = std::fs::read_dir(d) {
            for e in rd.flatten() {
                let p = e.path();
                if p.is_dir() {
                    walk(base, &p, out);
                } else {
                    out.push(p.strip_prefix(base).unwrap_or(&p).display().to_string());
                }
            }
        }
    }
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// The `q` quantile (0..1) of the values, by the nearest rank.
pub fn percentile(v: &[f64], q: f64) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// Distances to the demo's true horizon `h` of the ribbon vertices whose nominal
/// down-dip offset is in `(0, max_d]`.
pub fn distances_to_horizon(
    truth: &georibbon::demo::DemoModel,
    h: usize,
    r: &georibbon::ribbon::Ribbon,
    max_d: f64,
) -> Vec<f64> {
    let mut out = Vec::new();
    for c in 0..r.columns {
        for (k, &d) in r.offsets.iter().enumerate() {
            if d > 0.0 && d <= max_d {
                let p = r.points[r.index(c, k)];
                out.push(
                    truth
                        .fold
                        .distance_to_horizon(h, p)
                        .unwrap_or(f64::INFINITY),
                );
            }
        }
    }
    out
}
