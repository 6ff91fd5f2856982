"""georibbon.drape equals `georibbon drape`, to the last bit, on the demo and on real
data, from paths, GeoDataFrames, arrays, rasterio datasets and (array, transform)."""

import numpy as np
import pytest

import georibbon
from conftest import pline_parts


def cli_drape(cli, tmp_path, traces, dem, *flags):
    out = tmp_path / "draped.pl"
    cli("drape", "--traces", traces, "--dem", dem, "-o", out, "--quiet", *flags)
    (pl,) = georibbon.gocad.read(out)
    return pline_parts(pl)


def assert_same_lines(got, want, what):
    assert len(got) == len(want), f"{what}: {len(got)} lines, the CLI {len(want)}"
    for k, (g, w) in enumerate(zip(got, want)):
        assert g.shape == w.shape, f"{what}, line {k + 1}: shape {g.shape} vs CLI {w.shape}"
        bad = np.flatnonzero((g != w).any(axis=1))
        assert bad.size == 0, f"{what}, line {k + 1}: vertex {bad[0]} {g[bad[0]]} vs CLI {w[bad[0]]}"


@pytest.mark.parametrize("flags", [(), ("--spacing", "7.5", "--sampling", "bicubic", "--z-offset", "2.5")])
def test_demo_paths_equal_cli(cli, demo, tmp_path, flags):
    want = cli_drape(cli, tmp_path, demo / "traces.shp", demo / "dem.tif", *flags)
    kw = {}
    if flags:
        kw = dict(spacing=7.5, sampling="bicubic", z_offset=2.5)
    got = georibbon.drape(demo / "traces.shp", demo / "dem.tif", **kw)
    assert_same_lines(got, want, f"demo {flags}")


def test_demo_geodataframe_rasterio_and_arrays_equal_cli(cli, demo, tmp_path):
    gpd = pytest.importorskip("geopandas")
    rasterio = pytest.importorskip("rasterio")
    want = cli_drape(cli, tmp_path, demo / "traces.shp", demo / "dem.tif")
    gdf = gpd.read_file(demo / "traces.shp")
    assert_same_lines(georibbon.drape(gdf, demo / "dem.tif"), want, "GeoDataFrame + path")
    assert_same_lines(georibbon.drape(gdf.geometry, demo / "dem.tif"), want, "GeoSeries + path")
    with rasterio.open(demo / "dem.tif") as ds:
        assert_same_lines(georibbon.drape(gdf, ds), want, "GeoDataFrame + rasterio dataset")
        arr, transform = ds.read(1).astype(np.float64), ds.transform
    arrays = [np.asarray(g.coords)[:, :2] for g in gdf.geometry]
    assert_same_lines(georibbon.drape(arrays, (arr, transform)), want, "arrays + (array, transform)")
    # The DEM held once, draped many times.
    dem = georibbon.open_dem(demo / "dem.tif")
    assert_same_lines(georibbon.drape(arrays, dem), want, "arrays + Dem")


@pytest.mark.parametrize("outside", ["split", "nearest"])
def test_real_dem_with_nodata_equals_cli(cli, real, tmp_path, outside):
    """The landlab grid: 2,739 of 3,827 cells nodata, so lines cross holes."""
    gpd = pytest.importorskip("geopandas")
    shapely = pytest.importorskip("shapely")
    dem = real / "map" / "dem_ascii_grid" / "west_bijou_gully.asc"
    d = georibbon.open_dem(dem)
    x0, y0, dx, dy = d.transform
    ncols, nrows = d.shape
    rng = np.random.default_rng(7)
    lines = []
    for _ in range(40):
        p = np.column_stack([
            rng.uniform(x0 + dx, x0 + (ncols - 1) * dx, 4),
            rng.uniform(y0 + (nrows - 1) * dy, y0 + dy, 4),
        ])
        lines.append(p)
    gdf = gpd.GeoDataFrame({"name": [f"l{i}" for i in range(len(lines))]},
                           geometry=[shapely.LineString(p) for p in lines])
    shp = tmp_path / "lines.shp"
    gdf.to_file(shp)
    want = cli_drape(cli, tmp_path, shp, dem, "--outside", outside)
    got = georibbon.drape(lines, dem, outside=outside)
    assert_same_lines(got, want, f"west_bijou_gully --outside {outside}")
    assert_same_lines(georibbon.drape(shp, dem, outside=outside), want, f"path, {outside}")


def test_real_gemgis_traces_equal_cli(cli, real, tmp_path):
    """gemgis: a float32 tiled GeoTIFF with a -3.4e38 nodata, local metres."""
    gpd = pytest.importorskip("geopandas")
    m = real / "map" / "gemgis_example01_local"
    want = cli_drape(cli, tmp_path, m / "interfaces1_lines.shp", m / "raster1.tif", "--outside", "nearest",
                     "--no-crs-check")
    got = georibbon.drape(m / "interfaces1_lines.shp", m / "raster1.tif", outside="nearest", crs_check=False)
    assert_same_lines(got, want, "gemgis path")
    gdf = gpd.read_file(m / "interfaces1_lines.shp")
    got = georibbon.drape(gdf, m / "raster1.tif", outside="nearest")
    assert_same_lines(got, want, "gemgis GeoDataFrame")


def test_drape_frame_keeps_attributes_and_index(demo):
    gpd = pytest.importorskip("geopandas")
    gdf = gpd.read_file(demo / "traces.shp")
    gdf.index = gdf.index + 100
    out = georibbon.drape_frame(gdf, demo / "dem.tif")
    assert list(out.index) == list(gdf.index)
    assert (out.drop(columns="geometry") == gdf.drop(columns="geometry")).all().all()
    assert out.geometry.has_z.all()
    lines = georibbon.drape(gdf, demo / "dem.tif")
    for g, l in zip(out.geometry, lines):
        assert np.array_equal(np.asarray(g.coords), l)
