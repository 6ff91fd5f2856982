"""Drape 1e6 vertices from NumPy arrays: the cost of the Python call against the Rust
call alone, in the same build.

    MATURIN_PEP517_ARGS="--profile release" pip install ./python    # a release build
    python python/examples/bench_drape.py

The workload is the Rust bench's W2 (`benches/gis_drape_tie.rs`,
`W2_drape/drape_vertices_only/1000000`): a 1e6-point random walk (sigma 20 m per step,
folded inside the cell centres) on a 4000 x 4000 DEM of 10 m cells (f32 values held as
f64), no densification. "Rust" is the library's drape alone, timed inside the extension
with the arrays already converted; "Python" is `georibbon.drape(lines, dem)` from a
NumPy (n, 2) array to a list of (n, 3) arrays. Medians of several runs.
"""

import statistics
import time

import numpy as np

import georibbon
from georibbon import _georibbon

X0, Y0, DX, GRID = 500000.0, 6040000.0, 10.0, 4000


def make_dem():
    rng = np.random.default_rng(20240602)
    i, j = np.meshgrid(np.arange(GRID, dtype=np.float64), np.arange(GRID, dtype=np.float64), indexing="ij")
    x, y = j * DX, i * DX
    z = (500.0 + 200.0 * np.sin(x / 3000.0) * np.cos(y / 2000.0) + 50.0 * np.sin(x / 300.0 + y / 500.0)
         + rng.normal(size=x.shape))
    z = z.astype(np.float32).astype(np.float64)
    return georibbon.open_dem((z, (DX, 0.0, X0, 0.0, -DX, Y0)))


def fold(v, lo, hi):
    span = hi - lo
    w = np.mod(v - lo, 2.0 * span)
    return lo + np.where(w > span, 2.0 * span - w, w)


def make_walk(n):
    rng = np.random.default_rng(20240602 + n)
    g = float(GRID)
    lo_x, hi_x = X0 + 0.5 * DX + 1e-6, X0 + (g - 0.5) * DX - 1e-6
    lo_y, hi_y = Y0 - (g - 0.5) * DX + 1e-6, Y0 - 0.5 * DX - 1e-6
    x = X0 + g * DX / 2.0 + np.cumsum(rng.normal(size=n) * 2.0 * DX)
    y = Y0 - g * DX / 2.0 + np.cumsum(rng.normal(size=n) * 2.0 * DX)
    return np.column_stack([fold(x, lo_x, hi_x), fold(y, lo_y, hi_y)])


def main(repeats: int = 21) -> dict:
    dem = make_dem()
    walk = make_walk(1_000_000)
    spacing = 1e12  # longer than every segment: the input vertices only
    # Interleaved, so a busy machine slows both alike.
    rust, py = [], []
    for _ in range(repeats):
        rust.extend(_georibbon._time_drape_rust([walk], dem, spacing, 1))
        t0 = time.perf_counter()
        out = georibbon.drape([walk], dem, spacing=spacing)
        py.append(time.perf_counter() - t0)
    assert len(out) == 1 and out[0].shape == (1_000_000, 3)
    assert np.array_equal(out[0][:, :2], walk)
    r, p = statistics.median(rust), statistics.median(py)
    print(f"drape of 1e6 vertices: Rust {r * 1e3:.1f} ms, from Python {p * 1e3:.1f} ms, "
          f"ratio {p / r:.3f} (medians of {repeats}; minima {min(rust) * 1e3:.1f} and "
          f"{min(py) * 1e3:.1f} ms, ratio {min(py) / min(rust):.3f})")
    return {"rust_s": r, "python_s": p, "ratio": p / r}


if __name__ == "__main__":
    main()
