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

/// The environment variable that lets the real-data tests pass without the data.
pub const SKIP_REALDATA: &str = "GEORIBBON_SKIP_REALDATA";

/// The shared real-data folder (see its README), found one way: `GEORIBBON_REALDATA`
/// when set, else `../shared/realdata` from the crate root (`../../shared/realdata`
/// from a worktree one level deeper). When it is missing the test FAILS, unless
/// `GEORIBBON_SKIP_REALDATA=1` says to skip: then it prints SKIPPED and gives `None`
/// (the caller returns, passing).
pub fn realdata() -> Option<PathBuf> {
    let found = match std::env::var_os("GEORIBBON_REALDATA") {
        Some(p) => Some(PathBuf::from(p)).filter(|p| p.is_dir()),
        None => [
            root().join("../shared/realdata"),
            root().join("../../shared/realdata"),
        ]
        .into_iter()
        .find(|p| p.is_dir()),
    };
    match found {
        Some(p) => Some(p),
        None if std::env::var(SKIP_REALDATA).is_ok_and(|v| v == "1") => {
            println!("SKIPPED: no real data ({SKIP_REALDATA}=1)");
            None
        }
        None => panic!(
            "the real data are missing: set GEORIBBON_REALDATA or put them at {}; \
             set {SKIP_REALDATA}=1 to skip the tests that need them",
            root().join("../shared/realdata").display()
        ),
    }
}

/// A file of the real data (`rel` under the folder [`realdata`] finds); a missing file
/// fails the test whatever the environment says.
pub fn realdata_file(rel: &str) -> Option<PathBuf> {
    let p = realdata()?.join(rel);
    assert!(p.exists(), "real data file missing: {}", p.display());
    Some(p)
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
