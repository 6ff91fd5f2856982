"""georibbon.tie equals `georibbon tie`'s CSV, cell for cell (numbers to the last bit)."""

import numpy as np
import pandas as pd
import pytest

import georibbon

COLUMNS = ["station_id", "trace_id", "part", "piece", "s", "distance", "side", "angle",
           "x", "y", "foot_x", "foot_y", "foot_z"]


def cli_tie(cli, tmp_path, *args):
    out = tmp_path / "ties.csv"
    cli("tie", *args, "-o", out, "--quiet")
    return pd.read_csv(out, dtype={"station_id": str, "trace_id": str, "side": str},
                       keep_default_na=False, na_values={"angle": [""], "foot_z": [""]},
                       float_precision="round_trip")


def assert_same_table(got, want, what):
    assert list(got.columns) == COLUMNS, f"{what}: columns {list(got.columns)}"
    assert len(got) == len(want), f"{what}: {len(got)} ties, the CLI {len(want)}"
    for c in COLUMNS:
        g, w = got[c].to_numpy(), want[c].to_numpy()
        if got[c].dtype.kind == "f":
            same = (g == w) | (np.isnan(g) & np.isnan(w.astype(float)))
        else:
            same = g.astype(str) == w.astype(str)
        bad = np.flatnonzero(~same)
        assert bad.size == 0, f"{what}, column {c}, row {bad[0] + 1}: {g[bad[0]]!r} vs CLI {w[bad[0]]!r}"


@pytest.mark.parametrize("with_dem", [False, True])
def test_demo_equals_cli(cli, demo, tmp_path, with_dem):
    args = ["--traces", demo / "traces.shp", "--stations", demo / "stations.csv", "--buffer", "100",
            "--trace-id-field", "name", "--station-id-field", "id"]
    kw = dict(buffer=100, trace_id_field="name", station_id_field="id")
    if with_dem:
        args += ["--dem", demo / "dem.tif"]
        kw["dem"] = demo / "dem.tif"
    want = cli_tie(cli, tmp_path, *args)
    got = georibbon.tie(demo / "traces.shp", demo / "stations.csv", **kw)
    assert len(got) > 10, got
    assert_same_table(got, want, f"demo tie, dem={with_dem}")


def test_demo_all_and_max_angle_from_frames_equal_cli(cli, demo, tmp_path):
    gpd = pytest.importorskip("geopandas")
    want = cli_tie(cli, tmp_path, "--traces", demo / "traces.shp", "--stations", demo / "stations.shp",
                   "--buffer", "250", "--all", "--max-angle", "30", "--dem", demo / "dem.tif")
    traces = gpd.read_file(demo / "traces.shp")
    stations = gpd.read_file(demo / "stations.shp")
    got = georibbon.tie(traces, stations, buffer=250, all=True, max_angle=30, dem=demo / "dem.tif")
    assert_same_table(got, want, "demo tie --all --max-angle 30 from GeoDataFrames")
    # A CSV read by pandas, given as a DataFrame: the same ties.
    csv = pd.read_csv(demo / "stations.csv")
    want_csv = cli_tie(cli, tmp_path, "--traces", demo / "traces.shp", "--stations", demo / "stations.csv",
                       "--buffer", "250")
    assert_same_table(georibbon.tie(traces, csv, buffer=250), want_csv, "stations DataFrame")


def test_real_gemgis_equals_cli(cli, real, tmp_path):
    m = real / "map" / "gemgis_example01_local"
    args = ["--traces", m / "interfaces1_lines.shp", "--stations", m / "orientations1.shp",
            "--buffer", "300", "--dip-direction-field", "azimuth", "--all", "--no-crs-check"]
    want = cli_tie(cli, tmp_path, *args)
    got = georibbon.tie(m / "interfaces1_lines.shp", m / "orientations1.shp", buffer=300,
                        dip_direction_field="azimuth", all=True, crs_check=False)
    assert len(got) > 0
    assert_same_table(got, want, "gemgis tie")
