#!/usr/bin/env python3
"""Side-by-side timing: scipy.interpolate.CubicSpline vs georibbon's C2Spline.

Same data (a 3D random walk at UTM-sized coordinates, written to a temporary file),
same work: chord-length knots, not-a-knot ends, fit through N nodes, evaluate at M
uniformly spaced parameters. SciPy pinned to one thread. K rounds alternate between the
sides, R runs each per round, and each side reports its best run: the minimum over many
runs, taken in the same stretches of time on both sides, is what filters out a shared
machine's noise (the memory-bound Rust side varies most).

    python3 benches/compare_scipy.py [N] [M] [R] [K] [--baseline EXE]
                                            (defaults 100000 1000000 10 5)

Both sides time the same steps: "fit" is the chord-length knots plus the spline fit,
"eval" creates the M parameters and evaluates into a fresh output array.
`--baseline EXE` also runs another build of `curve_bench_c2` (e.g. one saved from an
earlier commit) on the same data right after, for before/after ratios in one run.

Needs numpy + scipy, and builds `examples/curve_bench_c2.rs` in release mode.
"""
import os
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy.interpolate import CubicSpline  # noqa: E402


def scipy_round(p, m, reps, best):
    """`reps` SciPy runs; lowers `best` (fit, eval, total) in place, returns the point at M/3."""
    check = None
    for _ in range(reps):
        t0 = time.perf_counter()
        t = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        cs = CubicSpline(t, p, bc_type="not-a-knot")
        t1 = time.perf_counter()
        ev = np.linspace(t[0], t[-1], m)
        out = cs(ev)
        t2 = time.perf_counter()
        check = out[m // 3]
        for k, v in enumerate((t1 - t0, t2 - t1, t2 - t0)):
            best[k] = min(best[k], v)
    return check


def rust_round(exe, path, m, reps, best):
    """One run of a `curve_bench_c2` build (`reps` repeats inside); lowers `best` (fit,
    eval, total, eval alone, two-call fit) in place, returns the point at M/3."""
    line = subprocess.run([exe, path, str(m), str(reps)], check=True, capture_output=True, text=True).stdout.split()
    vals = [float(x) for x in line[1:]]
    for k, v in enumerate(vals[:3] + vals[6:]):
        best[k] = min(best[k], v)
    return np.array(vals[3:6])


def main():
    argv = sys.argv[1:]
    baseline = None
    if "--baseline" in argv:
        k = argv.index("--baseline")
        baseline = argv[k + 1]
        del argv[k : k + 2]
    n = int(argv[0]) if len(argv) > 0 else 100_000
    m = int(argv[1]) if len(argv) > 1 else 1_000_000
    reps = int(argv[2]) if len(argv) > 2 else 10
    rounds = int(argv[3]) if len(argv) > 3 else 5
    rng = np.random.default_rng(7)
    p = np.cumsum(rng.uniform(-1, 1, size=(n, 3)), axis=0) + np.array([500000.0, 6500000.0, 300.0])
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    subprocess.run(["cargo", "build", "--release", "--quiet", "--example", "curve_bench_c2"], cwd=root, check=True)
    exe = os.path.join(root, "target", "release", "examples", "curve_bench_c2")
    best = [float("inf")] * 3
    g = [float("inf")] * 5
    b = [float("inf")] * 5
    with tempfile.NamedTemporaryFile(suffix=".f64", delete=False) as f:
        f.write(p.astype("<f8").tobytes())
        path = f.name
    try:
        # Rounds alternate between the two sides, so that a noisy stretch of a shared
        # machine falls on both rather than on whichever ran during it.
        for _ in range(rounds):
            check = scipy_round(p, m, reps, best)
            gcheck = rust_round(exe, path, m, reps, g)
            if baseline:
                rust_round(baseline, path, m, reps, b)
    finally:
        os.unlink(path)
    print(
        f"N={n} nodes, M={m} evaluations, best of {rounds} rounds x {reps} runs, alternating; "
        f"scipy {scipy.__version__}, numpy {np.__version__}"
    )
    print(f"{'':12s} {'fit s':>10s} {'eval s':>10s} {'total s':>10s}")
    print(f"{'scipy':12s} {best[0]:10.6f} {best[1]:10.6f} {best[2]:10.6f}")
    print(f"{'georibbon':12s} {g[0]:10.6f} {g[1]:10.6f} {g[2]:10.6f}")
    if baseline:
        print(f"{'baseline':12s} {b[0]:10.6f} {b[1]:10.6f} {b[2]:10.6f}   ({baseline})")
        print(f"ratio scipy/baseline:  fit {best[0] / b[0]:.1f}x, eval {best[1] / b[1]:.1f}x, total {best[2] / b[2]:.1f}x")
    print(f"ratio scipy/georibbon: fit {best[0] / g[0]:.1f}x, eval {best[1] / g[1]:.1f}x, total {best[2] / g[2]:.1f}x")
    print(f"georibbon eval alone (parameters given, output buffer reused): {g[3]:.6f} s")
    print(f"georibbon fit in two calls (parameterize + C2Spline::interpolate, same curve): {g[4]:.6f} s = {best[0] / g[4]:.1f}x scipy")
    print(f"same point at M/3: max |diff| = {np.abs(gcheck - check).max():.3e} m")


if __name__ == "__main__":
    main()
