"""Bad input raises a georibbon.Error subclass with the command line's message."""

import numpy as np
import pandas as pd
import pytest

import georibbon
from conftest import cli_error


def test_geodataframe_without_geometry(demo):
    gpd = pytest.importorskip("geopandas")
    gdf = gpd.read_file(demo / "traces.shp")
    plain = pd.DataFrame(gdf.drop(columns="geometry"))
    with pytest.raises(georibbon.InputError, match="without geometry"):
        georibbon.drape(plain, demo / "dem.tif")
    no_geom = gpd.GeoDataFrame(gdf.drop(columns="geometry"))
    with pytest.raises(georibbon.Error, match="no geometry column"):
        georibbon.drape(no_geom, demo / "dem.tif")
    with pytest.raises(georibbon.Error, match="Point is not a LineString"):
        georibbon.drape(gpd.read_file(demo / "stations.shp"), demo / "dem.tif")


def test_dem_array_without_transform(demo):
    with pytest.raises(georibbon.InputError, match=r"pass \(array, affine_transform\)"):
        georibbon.drape([np.zeros((2, 2))], np.zeros((10, 10)))
    with pytest.raises(georibbon.InputError, match="rotated or sheared"):
        georibbon.drape([np.zeros((2, 2))], (np.zeros((10, 10)), (10.0, 1.0, 0.0, 0.0, -10.0, 100.0)))
    # A transform that is not north-up: the library's own message.
    with pytest.raises(georibbon.InputError, match="north-up"):
        georibbon.drape([np.zeros((2, 2))], (np.zeros((10, 10)), (10.0, 0.0, 0.0, 0.0, 10.0, 100.0)))


def test_wrong_field_name_has_cli_message(cli, demo):
    r = cli("ribbon", "--traces", demo / "traces.shp", "--stations", demo / "stations.csv",
            "--dem", demo / "dem.tif", "--buffer", "100", "--width", "400", "--dip-field", "dipp",
            "-o", "/tmp/never-written.ts", check=False)
    want = cli_error(r)
    with pytest.raises(georibbon.Error) as e:
        georibbon.ribbons(demo / "traces.shp", demo / "stations.csv", demo / "dem.tif",
                          buffer=100, width=400, dip_field="dipp")
    assert str(e.value) == want
    assert "dipp" in want


def test_missing_dem_and_off_dem_have_cli_messages(cli, demo, tmp_path):
    r = cli("drape", "--traces", demo / "traces.shp", "--dem", tmp_path / "nope.tif",
            "-o", tmp_path / "x.pl", check=False)
    with pytest.raises(georibbon.GisError) as e:
        georibbon.drape(demo / "traces.shp", tmp_path / "nope.tif")
    assert str(e.value) == cli_error(r)
    # A trace off the DEM: the same message, naming the trace, feature and vertex.
    gpd = pytest.importorskip("geopandas")
    shapely = pytest.importorskip("shapely")
    off = gpd.GeoDataFrame({"name": ["far"]}, geometry=[shapely.LineString([(0, 0), (10, 10)])],
                           crs=gpd.read_file(demo / "traces.shp").crs)
    shp = tmp_path / "far.shp"
    off.to_file(shp)
    r = cli("drape", "--traces", shp, "--dem", demo / "dem.tif", "-o", tmp_path / "x.pl", check=False)
    with pytest.raises(georibbon.GisError) as e:
        georibbon.drape(shp, demo / "dem.tif")
    assert str(e.value) == cli_error(r)
    # From a GeoDataFrame the trace is named by its row.
    with pytest.raises(georibbon.GisError, match=r"draping traces row 1 part 1 on the DEM .*dem.tif: .*vertex"):
        georibbon.drape(off, demo / "dem.tif")


def test_bad_options_name_the_keyword(demo):
    with pytest.raises(georibbon.InputError, match=r"buffer=0: must be a distance > 0 metres"):
        georibbon.ribbons(demo / "traces.shp", demo / "stations.csv", demo / "dem.tif", buffer=0, width=400)
    with pytest.raises(georibbon.InputError, match="outside='off'"):
        georibbon.drape(demo / "traces.shp", demo / "dem.tif", outside="off")
    with pytest.raises(georibbon.InputError, match="unknown option"):
        georibbon.ribbons(demo / "traces.shp", demo / "stations.csv", demo / "dem.tif", buffer=10,
                          width=400, widht=3)
    with pytest.raises(georibbon.Error, match="--buffer -1: must be a distance > 0 metres"):
        georibbon.tie(demo / "traces.shp", demo / "stations.csv", buffer=-1)


def test_gocad_and_curve_errors_have_cli_messages(cli, tmp_path):
    bad = tmp_path / "bad.ts"
    bad.write_text("GOCAD TSurf 1\nHEADER {\nname:x\n}\nVRTX 1 0 0 zero\nEND\n")
    r = cli("info", bad, check=False)
    with pytest.raises(georibbon.GocadError) as e:
        georibbon.gocad.read(bad)
    assert str(e.value) in cli_error(r)
    with pytest.raises(georibbon.CurveError, match="node"):
        georibbon.curve([[0, 0, 0], [0, 0, 0], [1, 1, 1]], "c2")
