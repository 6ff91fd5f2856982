#!/usr/bin/env python3
"""The Python peers' side of bench/compare.sh.

It imports the peer benchmark scripts (../shared/bench/peers, or $PEERS_DIR) and calls
their own data generators and peer functions; nothing of them is copied here.

  peers_side.py gen DIR      write every workload's data once, from the peers' own
                             generators, as raw little-endian arrays the Rust runner
                             (examples/bench_workloads.rs) reads: both sides then work on
                             the very same numbers
  peers_side.py run W DIR [--repeats R]
                             time peer W on DIR's data (best of R in this process) and
                             print one JSON line: {"workload", "peer", "n", "seconds", "check"}

W: w1 (scipy CubicSpline not-a-knot, fit + eval at 10 N), w2 (map_coordinates order 1),
   w2_gemgis (gemgis extract_xyz on the subset; nearest cell, vertices only),
   w3 (shapely STRtree over segments + line_locate_point), w4_write (the faster of the
   %-format join and repr join writers), w4_read (numpy.loadtxt on VRTX/TRGL lines).
"""
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
PEERS = os.environ.get("PEERS_DIR", os.path.join(HERE, "..", "..", "shared", "bench", "peers"))
sys.path.insert(0, PEERS)

import numpy as np  # noqa: E402

W1_N = 100_000
W2_GRID, W2_N, W2_SUBSET = 4000, 1_000_000, 10_000
W3_K, W3_V, W3_M, W3_D = 1000, 1000, 100_000, 500.0
W4_T = 1_000_000


def gen(d):
    import w1_spline
    import w2_drape
    import w3_tie
    import w4_tsurf

    os.makedirs(d, exist_ok=True)
    w1_spline.make_points(W1_N).astype("<f8").tofile(os.path.join(d, "w1_points.f64"))
    dem = w2_drape.make_dem(W2_GRID)
    dem.astype("<f4").tofile(os.path.join(d, "w2_dem.f32"))
    x, y = w2_drape.make_walk(W2_N, W2_GRID)
    np.column_stack([x, y]).astype("<f8").tofile(os.path.join(d, "w2_walk.f64"))
    xs, ys = w2_drape.make_walk(W2_SUBSET, W2_GRID)
    np.column_stack([xs, ys]).astype("<f8").tofile(os.path.join(d, "w2_subset.f64"))
    # The GeoTIFF gemgis reads (rasterio's default layout), from the same cells.
    import rasterio
    from rasterio.transform import from_origin

    with rasterio.open(os.path.join(d, "w2_dem.tif"), "w", driver="GTiff", width=W2_GRID,
                       height=W2_GRID, count=1, dtype="float32", crs="EPSG:25832",
                       transform=from_origin(w2_drape.X0, w2_drape.Y0, w2_drape.DX,
                                             w2_drape.DX)) as dst:
        dst.write(dem, 1)
    w3_tie.make_lines(W3_K, W3_V).astype("<f8").tofile(os.path.join(d, "w3_lines.f64"))
    w3_tie.make_stations(W3_M).astype("<f8").tofile(os.path.join(d, "w3_stations.f64"))
    V, F = w4_tsurf.make_mesh(W4_T)
    V.astype("<f8").tofile(os.path.join(d, "w4_V.f64"))
    F.astype("<i8").tofile(os.path.join(d, "w4_F.i64"))
    w4_tsurf.write_savetxt(os.path.join(d, "w4_peer.ts"), V, F)
    with open(os.path.join(d, "manifest.json"), "w") as f:
        json.dump({"w1_nodes": W1_N, "w2_grid": W2_GRID, "w2_n": W2_N, "w2_subset": W2_SUBSET,
                   "w2_x0": w2_drape.X0, "w2_y0": w2_drape.Y0, "w2_dx": w2_drape.DX,
                   "w3_lines": W3_K, "w3_verts": W3_V, "w3_stations": W3_M,
                   "w3_buffer": W3_D, "w4_triangles": int(len(F))}, f)


def best_of(fn, repeats):
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def run(w, d, repeats):
    f64 = lambda name: np.fromfile(os.path.join(d, name), dtype="<f8")  # noqa: E731
    if w == "w1":
        import w1_spline

        p = f64("w1_points.f64").reshape(-1, 3)
        sec, (_, out) = best_of(lambda: w1_spline.run_cubic(p, 10 * len(p), "not-a-knot"),
                                repeats)
        c = out[len(out) // 3]
        return "scipy.CubicSpline (not-a-knot)", len(p), sec, "%.6f %.6f %.6f" % tuple(c)
    if w in ("w2", "w2_gemgis"):
        import w2_drape

        if w == "w2":
            dem = np.fromfile(os.path.join(d, "w2_dem.f32"), dtype="<f4").reshape(W2_GRID,
                                                                                 W2_GRID)
            xy = f64("w2_walk.f64").reshape(-1, 2)
            x, y = xy[:, 0].copy(), xy[:, 1].copy()
            sec, z = best_of(lambda: w2_drape.drape_map_coordinates(dem, x, y), repeats)
            return ("scipy.ndimage.map_coordinates(order=1)", len(x), sec,
                    "%.3f" % float(np.mean(z.astype(np.float64))))
        import rasterio

        xy = f64("w2_subset.f64").reshape(-1, 2)
        x, y = xy[:, 0].copy(), xy[:, 1].copy()
        with rasterio.open(os.path.join(d, "w2_dem.tif")) as ds:
            sec, z = best_of(lambda: w2_drape.drape_gemgis(ds, x, y), repeats)
        return ("gemgis.vector.extract_xyz (nearest)", len(x), sec,
                "%.3f" % float(np.mean(np.asarray(z, dtype=np.float64))))
    if w == "w3":
        import w3_tie

        xy = f64("w3_lines.f64").reshape(W3_K, W3_V, 2)
        st = f64("w3_stations.f64").reshape(-1, 2)

        def one():
            phases, res = w3_tie.tie_segment_tree(xy, st, W3_D)
            return res

        sec, res = best_of(one, repeats)
        return ("shapely.STRtree(segments)+line_locate_point", len(st), sec,
                "matched %d" % len(res[0]))
    if w == "w4_write":
        import w4_tsurf

        V = f64("w4_V.f64").reshape(-1, 3)
        F = np.fromfile(os.path.join(d, "w4_F.i64"), dtype="<i8").reshape(-1, 3)
        out = os.path.join(d, "peer_w4_write.ts")
        s1, _ = best_of(lambda: w4_tsurf.write_format_join(out, V, F), repeats)
        s2, _ = best_of(lambda: w4_tsurf.write_repr_join(out, V, F), repeats)
        peer = "python %-format join" if s1 <= s2 else "python repr join"
        return peer, len(F), min(s1, s2), "%d bytes" % os.path.getsize(out)
    if w == "w4_read":
        import w4_tsurf

        p = os.path.join(d, "w4_peer.ts")
        sec, (ids, v, t) = best_of(lambda: w4_tsurf.read_loadtxt(p), repeats)
        return "numpy.loadtxt (VRTX/TRGL lines)", len(t), sec, "%d triangles" % len(t)
    if w == "check_tiled":
        # GDAL (through rasterio) reads georibbon's tiled deflate GeoTIFF as the cells.
        import rasterio

        dem = np.fromfile(os.path.join(d, "w2_dem.f32"), dtype="<f4").reshape(W2_GRID, W2_GRID)
        with rasterio.open(os.path.join(d, "w2_tiled.tif")) as ds:
            t0 = time.perf_counter()
            arr = ds.read(1)
            sec = time.perf_counter() - t0
            info = "tiled %s, blocks %s, compress %s, equal cells %s" % (
                ds.profile.get("tiled"), ds.block_shapes[0], ds.compression,
                bool(np.array_equal(arr, dem)))
        return "rasterio read(1) of georibbon's tiled GeoTIFF", dem.size, sec, info
    raise SystemExit("unknown workload %r" % w)


def main():
    a = sys.argv[1:]
    if len(a) >= 2 and a[0] == "gen":
        gen(a[1])
        return
    if len(a) >= 3 and a[0] == "run":
        repeats = int(a[a.index("--repeats") + 1]) if "--repeats" in a else 3
        peer, n, sec, check = run(a[1], a[2], repeats)
        print(json.dumps({"workload": a[1], "peer": peer, "n": n, "seconds": sec,
                          "check": check}), flush=True)
        return
    raise SystemExit(__doc__)


if __name__ == "__main__":
    main()
