"""georibbon.dask on a two-worker LocalCluster equals the serial result exactly, on the
demo and on a generated map of 10,000 traces."""

import numpy as np
import pytest

import georibbon
import georibbon.dask

gpd = pytest.importorskip("geopandas")
dask_geopandas = pytest.importorskip("dask_geopandas")
distributed = pytest.importorskip("dask.distributed")
shapely = pytest.importorskip("shapely")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, host="127.0.0.1")
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def spatially_sorted(gdf):
    """Rows ordered west to east, so from_geopandas' partitions are spatial strips."""
    x = gdf.geometry.bounds["minx"].to_numpy()
    return gdf.iloc[np.argsort(x, kind="stable")].reset_index(drop=True)


def generated_map(tmp_path, n_traces=10_000, seed=20261221):
    """A smooth analytic DEM (ESRI ASCII grid, 10 m cells, 2 x 2 km) and n short
    traces of 3 vertices, each with a dip and dip direction attribute, and stations on
    a tenth of them. Fixed seed."""
    rng = np.random.default_rng(seed)
    ncols = nrows = 200
    x0, y0, cell = 500_000.0, 4_100_000.0, 10.0
    xs = x0 + (np.arange(ncols) + 0.5) * cell
    ys = y0 + nrows * cell - (np.arange(nrows) + 0.5) * cell
    X, Y = np.meshgrid(xs, ys)
    Z = 800.0 + 60.0 * np.sin((X - x0) / 300.0) + 40.0 * np.cos((Y - y0) / 450.0)
    dem = tmp_path / "dem.asc"
    with open(dem, "w") as f:
        f.write(f"ncols {ncols}\nnrows {nrows}\nxllcorner {x0!r}\nyllcorner {y0!r}\ncellsize {cell!r}\n")
        f.write("NODATA_value -9999\n")
        for row in Z:
            f.write(" ".join(repr(float(v)) for v in row) + "\n")
    start = np.column_stack([rng.uniform(x0 + 60, x0 + ncols * cell - 60, n_traces),
                             rng.uniform(y0 + 60, y0 + nrows * cell - 60, n_traces)])
    ang = rng.uniform(0, 2 * np.pi, n_traces)
    step = np.column_stack([np.cos(ang), np.sin(ang)]) * 20.0
    bend = rng.normal(0, 5.0, (n_traces, 2))
    lines = [shapely.LineString([s, s + d + b, s + 2 * d]) for s, d, b in zip(start, step, bend)]
    traces = gpd.GeoDataFrame({
        "name": [f"t{i:05d}" for i in range(n_traces)],
        "dip": rng.uniform(5, 80, n_traces).round(1),
        "dipdir": rng.uniform(0, 360, n_traces).round(1),
    }, geometry=lines)
    pick = rng.choice(n_traces, n_traces // 10, replace=False)
    pts = start[pick] + step[pick] * 0.7
    stations = gpd.GeoDataFrame({
        "id": [f"s{i:05d}" for i in range(len(pick))],
        "dip": rng.uniform(10, 70, len(pick)).round(1),
        "dip_dir": rng.uniform(0, 360, len(pick)).round(1),
    }, geometry=gpd.points_from_xy(pts[:, 0], pts[:, 1]))
    return spatially_sorted(traces), stations, dem


def assert_same_draped(got, want, what):
    assert list(got.index) == list(want.index), what
    assert (got.drop(columns="geometry").values == want.drop(columns="geometry").values).all(), what
    for k, (g, w) in enumerate(zip(got.geometry, want.geometry)):
        assert np.array_equal(shapely.get_coordinates(g, include_z=True),
                              shapely.get_coordinates(w, include_z=True)), f"{what}, row {k}"


def assert_same_ribbons(got, serial, what):
    """Dask rows (row, name, vertices, triangles, properties) against the serial
    model's ribbons."""
    got = got.sort_values("row", kind="stable").reset_index(drop=True)
    assert len(got) == len(serial["ribbons"]), f"{what}: {len(got)} ribbons, serial {len(serial['ribbons'])}"
    for k, (mesh, (feature, _part)) in enumerate(zip(serial["ribbons"], serial["ribbon_traces"])):
        r = got.iloc[k]
        assert r["row"] == feature and r["name"] == mesh.name, f"{what}, ribbon {k}: {r['name']} vs {mesh.name}"
        assert np.array_equal(r["vertices"], mesh.vertices), f"{what}, {mesh.name}: vertices"
        assert np.array_equal(r["triangles"], mesh.triangles), f"{what}, {mesh.name}: triangles"
        for p, v in mesh.properties.items():
            assert np.array_equal(r["properties"][p], v, equal_nan=True), f"{what}, {mesh.name}: {p}"


def test_demo_drape_and_ribbons(client, demo):
    traces = spatially_sorted(gpd.read_file(demo / "traces.shp"))
    ddf = dask_geopandas.from_geopandas(traces, npartitions=2)
    got = georibbon.dask.drape(ddf, demo / "dem.tif").compute()
    assert_same_draped(got, georibbon.drape_frame(traces, demo / "dem.tif"), "demo drape")
    kw = dict(buffer=100, width=400, row_spacing=50, trace_id_field="name", station_id_field="id",
              dip_field="dip", overturned_field="overturned")
    serial = georibbon.ribbons(traces, demo / "stations.csv", demo / "dem.tif", return_model=True, **kw)
    got = georibbon.dask.ribbons(ddf, demo / "stations.csv", demo / "dem.tif", **kw).compute()
    assert len(got) >= 3
    assert_same_ribbons(got, serial, "demo ribbons")


def test_generated_map_of_10000_traces(client, tmp_path):
    traces, stations, dem = generated_map(tmp_path)
    assert len(traces) >= 10_000
    ddf = dask_geopandas.from_geopandas(traces, npartitions=4)
    got = georibbon.dask.drape(ddf, dem).compute()
    assert_same_draped(got, georibbon.drape_frame(traces, dem), "generated map drape")
    kw = dict(buffer=30, width=60, row_spacing=30, trace_id_field="name", station_id_field="id",
              dip_field="dip", dip_direction_field="dip_dir", trace_dip_field="dip",
              trace_dip_direction_field="dipdir", spacing=20.0)
    serial = georibbon.ribbons(traces, stations, dem, return_model=True, **kw)
    got = georibbon.dask.ribbons(ddf, stations, dem, **kw).compute()
    assert len(got) == len(traces), "every trace has an orientation (stations or attributes)"
    assert_same_ribbons(got, serial, "generated map ribbons")


def test_workers_decode_only_the_tiles_their_traces_touch(client, tmp_path):
    # A tiled GeoTIFF opened by path is decoded tile by tile as traces touch it (as
    # `georibbon run` opens its DEM), so a worker whose partition covers one corner of
    # the map decodes that corner's tiles only; the values are those of the DEM held
    # whole, to the last bit.
    rasterio = pytest.importorskip("rasterio")
    from rasterio.transform import from_origin

    n, cell, x0, y0 = 1024, 10.0, 500_000.0, 4_110_240.0
    rows, cols = np.mgrid[0:n, 0:n]
    z = (800.0 + 0.05 * cols - 0.03 * rows + 20.0 * np.sin(cols / 37.0)).astype("float32")
    transform = from_origin(x0, y0, cell, cell)
    path = tmp_path / "tiled.tif"
    with rasterio.open(path, "w", driver="GTiff", width=n, height=n, count=1, dtype="float32",
                       crs="EPSG:32613", transform=transform, tiled=True, blockxsize=128,
                       blockysize=128, compress="deflate") as ds:
        ds.write(z, 1)
    rng = np.random.default_rng(7)
    # 200 short traces in the south-west 1.5 km x 1.5 km (of 10 km x 10 km).
    start = np.column_stack([rng.uniform(x0 + 50, x0 + 1500, 200),
                             rng.uniform(y0 - n * cell + 50, y0 - n * cell + 1500, 200)])
    lines = [shapely.LineString([s, s + [40.0, 25.0], s + [80.0, 10.0]]) for s in start]
    traces = spatially_sorted(gpd.GeoDataFrame({"name": [f"t{i}" for i in range(200)]},
                                               geometry=lines))
    dem = georibbon.open_dem(path)
    total, decoded, _ = dem.tiles
    assert (total, decoded) == (64, 0), dem.tiles
    serial = georibbon.drape_frame(traces, dem)
    _, decoded, peak = dem.tiles
    assert 0 < decoded <= 9 and peak <= 9, f"{dem.tiles}: the corner's tiles only"
    whole = georibbon.drape_frame(traces, (z, transform))
    assert_same_draped(serial, whole, "tiled DEM vs the DEM held whole")
    ddf = dask_geopandas.from_geopandas(traces, npartitions=2)
    got = georibbon.dask.drape(ddf, path).compute()
    assert_same_draped(got, whole, "dask drape on the tiled DEM")
