"""georibbon.ribbons, skeleton and run equal `georibbon ribbon`, `skeleton` and `run`:
the same GOCAD objects, vertices and properties to the last bit."""

import filecmp

import numpy as np
import pytest

import georibbon


def assert_same_meshes(got, want, what):
    assert [m.name for m in got] == [m.name for m in want], what
    for g, w in zip(got, want):
        assert g.vertices.shape == w.vertices.shape, f"{what}, {g.name}: {g.vertices.shape} vs {w.vertices.shape}"
        bad = np.flatnonzero((g.vertices != w.vertices).any(axis=1))
        assert bad.size == 0, f"{what}, {g.name}: vertex {bad[0]} {g.vertices[bad[0]]} vs CLI {w.vertices[bad[0]]}"
        assert np.array_equal(g.triangles, w.triangles), f"{what}, {g.name}: triangles differ"
        assert sorted(g.properties) == sorted(w.properties), f"{what}, {g.name}"
        for k in g.properties:
            assert np.array_equal(g.properties[k], w.properties[k], equal_nan=True), f"{what}, {g.name}, {k}"


DEMO_FLAGS = ["--buffer", "100", "--width", "400", "--row-spacing", "50", "--trace-id-field", "name",
              "--station-id-field", "id", "--dip-field", "dip", "--overturned-field", "overturned",
              "--horizon-field", "horizon"]
DEMO_KW = dict(buffer=100, width=400, row_spacing=50, trace_id_field="name", station_id_field="id",
               dip_field="dip", overturned_field="overturned", horizon_field="horizon")


def test_demo_ribbons_equal_cli(cli, demo, tmp_path):
    out = tmp_path / "ribbons.ts"
    cli("ribbon", "--traces", demo / "traces.shp", "--stations", demo / "stations.csv",
        "--dem", demo / "dem.tif", *DEMO_FLAGS, "-o", out, "--quiet")
    want = georibbon.gocad.read(out)
    got = georibbon.ribbons(demo / "traces.shp", demo / "stations.csv", demo / "dem.tif", **DEMO_KW)
    assert len(got) >= 3, got
    assert all(m.kind == "TSurf" and len(m.triangles) > 0 for m in got)
    assert_same_meshes(got, want, "demo ribbons (paths)")
    # The same inputs as GeoDataFrame / DataFrame.
    gpd = pytest.importorskip("geopandas")
    import pandas as pd

    got = georibbon.ribbons(gpd.read_file(demo / "traces.shp"), pd.read_csv(demo / "stations.csv"),
                            demo / "dem.tif", **DEMO_KW)
    assert_same_meshes(got, want, "demo ribbons (GeoDataFrame, DataFrame)")


def test_real_gemgis_ribbons_equal_cli(cli, real, tmp_path):
    m = real / "map" / "gemgis_example01_local"
    out = tmp_path / "r.ts"
    flags = ["--buffer", "400", "--width", "150", "--dip-direction-field", "azimuth",
             "--trace-id-field", "formation", "--no-crs-check", "--outside", "nearest"]
    cli("ribbon", "--traces", m / "interfaces1_lines.shp", "--stations", m / "orientations1.shp",
        "--dem", m / "raster1.tif", *flags, "-o", out, "--quiet")
    want = georibbon.gocad.read(out)
    got = georibbon.ribbons(m / "interfaces1_lines.shp", m / "orientations1.shp", m / "raster1.tif",
                            buffer=400, width=150, dip_direction_field="azimuth",
                            trace_id_field="formation", crs_check=False, outside="nearest")
    assert len(got) > 0
    assert_same_meshes(got, want, "gemgis ribbons")


def test_run_equals_cli_byte_for_byte(cli, demo, tmp_path):
    a, b = tmp_path / "cli", tmp_path / "py"
    cli("run", demo / "pipeline.toml", "--out-dir", a, "--quiet")
    report = georibbon.run(demo / "pipeline.toml", out_dir=b)
    assert report["command"] == "run" and report["counts"]["ribbons"] > 0, report
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(p.name for p in b.iterdir())
    for n in names:
        assert filecmp.cmp(a / n, b / n, shallow=False), f"{n} differs"


def test_skeleton_equals_pipeline_surface(cli, demo, tmp_path):
    """The demo pipeline's [skeleton] (top_A's syncline, depth line, DSI) from keywords
    equals the surface `georibbon run` writes."""
    a = tmp_path / "cli"
    cli("run", demo / "pipeline.toml", "--out-dir", a, "--quiet")
    (want,) = georibbon.gocad.read(a / "surface.ts")
    got = georibbon.skeleton(demo / "traces.shp", demo / "stations.csv", demo / "dem.tif",
                             horizon="top_A", horizon_field="horizon", buffer=100, width=400,
                             row_spacing=50, trace_id_field="name", station_id_field="id",
                             dip_field="dip", overturned_field="overturned", knots="arc-length",
                             axis="auto", depth_line=demo / "depth_line.csv", slice_spacing=50.0,
                             name="demo")
    assert got.kind == "TSurf" and len(got.triangles) > 100
    assert_same_meshes([got], [want], "demo skeleton surface")


def test_dsi_equals_cli(cli, demo, tmp_path):
    a = tmp_path / "cli"
    cli("run", demo / "pipeline.toml", "--out-dir", a, "--quiet")
    src = a / "ribbons.ts"
    out = tmp_path / "smoothed.ts"
    cli("dsi", src, "-o", out, "--quiet")
    want = georibbon.gocad.read(out)
    got = [georibbon.dsi(m) for m in georibbon.gocad.read(src)]
    assert_same_meshes(got, want, "dsi of the demo ribbons")
    # DSI with the border fixed keeps the border vertices bit for bit and moves others.
    moved = sum(int((g.vertices != m.vertices).any()) for g, m in zip(got, georibbon.gocad.read(src)))
    assert moved > 0


def test_carried_fields_equal_cli(cli, demo, tmp_path):
    # Issue 15 from Python: a station field carried along the ribbons (PCHIP over arc
    # length, no value beyond the reach) equals `georibbon ribbon --carry-field`.
    out = tmp_path / "carried.ts"
    cli("ribbon", "--traces", demo / "traces.shp", "--stations", demo / "stations.csv",
        "--dem", demo / "dem.tif", *DEMO_FLAGS, "--carry-field", "dip_direction",
        "--carry-reach", "300", "--carry-interpolation", "linear", "-o", out, "--quiet")
    want = georibbon.gocad.read(out)
    got = georibbon.ribbons(demo / "traces.shp", demo / "stations.csv", demo / "dem.tif",
                            carry="dip_direction", carry_reach=300, carry_interpolation="linear",
                            **DEMO_KW)
    assert all("attr_dip_direction" in m.properties for m in want), [sorted(m.properties) for m in want]
    assert_same_meshes(got, want, "demo ribbons carrying dip_direction")
