"""Turning what a Python geomodeller holds (GeoDataFrames, GeoSeries, NumPy arrays,
rasterio datasets, paths) into what the Rust core takes, with clear errors."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from . import _georibbon as _core
from ._georibbon import InputError

PathLike = (str, os.PathLike)


def _is_path(x: Any) -> bool:
    return isinstance(x, PathLike)


# --- traces as arrays -------------------------------------------------------------------


def lines_of(traces: Any, role: str = "traces") -> Tuple[List[np.ndarray], List[str], List[Tuple[int, int]]]:
    """The (n, 2) coordinate arrays of `traces`, a label for each (for messages) and its
    (row, part) (0-based).

    `traces`: a GeoDataFrame or GeoSeries of LineStrings and MultiLineStrings (each part
    one line, as the command line reads a Shapefile's parts), or a sequence of (n, 2) /
    (n, 3) arrays (z is ignored)."""
    geoms = _geometry_of(traces, role)
    if geoms is None:
        arrays: List[np.ndarray] = []
        labels: List[str] = []
        where: List[Tuple[int, int]] = []
        if isinstance(traces, np.ndarray) and traces.ndim == 2:
            traces = [traces]
        try:
            items = list(traces)
        except TypeError:
            raise InputError(
                f"{role}: expected a GeoDataFrame, a GeoSeries or a list of (n, 2) arrays, "
                f"got {type(traces).__name__}"
            ) from None
        for k, a in enumerate(items):
            arr = np.asarray(a, dtype=np.float64)
            if arr.ndim != 2 or arr.shape[1] < 2:
                raise InputError(
                    f"{role}, line {k + 1}: an (n, 2) array of x, y is needed, got shape "
                    f"{tuple(arr.shape)}"
                )
            arrays.append(np.ascontiguousarray(arr[:, :2]))
            labels.append(f"line {k + 1}")
            where.append((k, 0))
        return arrays, labels, where
    import shapely

    arrays, labels, where = [], [], []
    ids = None
    for row, g in enumerate(geoms):
        if g is None or g.is_empty:
            raise InputError(f"{role}, row {row + 1}: empty geometry (a trace needs a line)")
        t = g.geom_type
        if t == "LineString":
            parts = [g]
        elif t == "MultiLineString":
            parts = list(g.geoms)
        else:
            raise InputError(
                f"{role}, row {row + 1}: geometry {t} is not a LineString or MultiLineString"
            )
        for p, part in enumerate(parts):
            c = shapely.get_coordinates(part)
            arrays.append(np.ascontiguousarray(c, dtype=np.float64))
            labels.append(f"{role} row {row + 1} part {p + 1}")
            where.append((row, p))
    del ids
    return arrays, labels, where


def _geometry_of(obj: Any, role: str):
    """The GeoSeries of a GeoDataFrame/GeoSeries, or None for anything else."""
    try:
        import geopandas as gpd
        import pandas as pd
    except ImportError:  # pragma: no cover - arrays only
        return None
    if isinstance(obj, gpd.GeoSeries):
        return obj
    if isinstance(obj, gpd.GeoDataFrame):
        try:
            return obj.geometry
        except AttributeError:
            raise InputError(
                f"{role}: the GeoDataFrame has no geometry column (columns: "
                f"{', '.join(map(str, obj.columns))}); set one with set_geometry"
            ) from None
    if isinstance(obj, pd.DataFrame):
        raise InputError(
            f"{role}: a DataFrame without geometry (columns: {', '.join(map(str, obj.columns))}); "
            "give a GeoDataFrame (geopandas) with LineString geometries"
        )
    return None


def crs_epsg(obj: Any) -> Optional[int]:
    crs = getattr(obj, "crs", None)
    if crs is None:
        return None
    try:
        return crs.to_epsg()
    except Exception:  # pragma: no cover
        return None


# --- DEMs -------------------------------------------------------------------------------

_DEM_CACHE: dict = {}


def open_dem_cached(path: str) -> "_core.Dem":
    """The DEM at `path`, opened once per process (and again when the file changes); a
    tiled GeoTIFF is decoded tile by tile as the traces touch it, so a worker decodes
    only the tiles of its partition."""
    p = os.path.abspath(os.fspath(path))
    try:
        st = os.stat(p)
        key = (p, st.st_mtime_ns, st.st_size)
    except OSError:
        key = (p, None, None)
    d = _DEM_CACHE.get(key)
    if d is None:
        d = _core.Dem.open(os.fspath(path))
        if len(_DEM_CACHE) > 8:
            _DEM_CACHE.clear()
        _DEM_CACHE[key] = d
    return d


def _affine(t: Any) -> Tuple[float, float, float, float, float, float]:
    if all(hasattr(t, k) for k in "abcdef"):
        return (t.a, t.b, t.c, t.d, t.e, t.f)
    try:
        v = tuple(float(x) for x in t)
    except TypeError:
        raise InputError(
            f"dem: the transform must be an affine.Affine (rasterio's) or 6 numbers "
            f"(a, b, c, d, e, f), got {type(t).__name__}"
        ) from None
    if len(v) < 6:
        raise InputError(f"dem: the transform has {len(v)} numbers; 6 are needed (a, b, c, d, e, f)")
    return v[:6]  # type: ignore[return-value]


def from_array(array: Any, transform: Any, nodata: Optional[float] = None, crs: Any = None) -> "_core.Dem":
    a = np.asarray(array)
    if a.ndim == 3 and a.shape[0] == 1:
        a = a[0]
    if a.ndim != 2:
        raise InputError(f"dem: a 2D elevation array is needed, got shape {tuple(a.shape)}")
    if np.ma.isMaskedArray(array):
        m = np.ma.getmaskarray(array)
        if m.ndim == 3:
            m = m[0]
        a = np.where(m, np.nan, np.ma.getdata(a)).astype(np.float64)
    a = np.ascontiguousarray(a, dtype=np.float64)
    aa, b, c, d, e, f = _affine(transform)
    if b != 0.0 or d != 0.0:
        raise InputError(
            f"dem: the transform is rotated or sheared (b = {b}, d = {d}); georibbon needs a "
            "north-up grid (b = d = 0): warp it first (rasterio.warp.reproject)"
        )
    epsg = None
    wkt = None
    if crs is not None:
        try:
            epsg = crs.to_epsg()
        except Exception:
            epsg = None
        try:
            wkt = crs.to_wkt()
        except Exception:
            wkt = None
    return _core.Dem.from_array(a, c, f, aa, e, nodata, wkt, epsg)


def dem_of(dem: Any) -> "_core.Dem":
    """A Dem from a path, a georibbon Dem, a rasterio dataset or (array, transform)."""
    if isinstance(dem, _core.Dem):
        return dem
    if _is_path(dem):
        return open_dem_cached(os.fspath(dem))
    if isinstance(dem, np.ndarray):
        raise InputError(
            "dem: an array alone has no place on the map: pass (array, affine_transform), "
            "e.g. (ds.read(1), ds.transform) from rasterio, or a DEM path"
        )
    if isinstance(dem, tuple):
        if len(dem) == 2:
            return from_array(dem[0], dem[1])
        if len(dem) == 3:
            return from_array(dem[0], dem[1], dem[2])
        raise InputError(
            f"dem: a tuple of {len(dem)} items; give (array, affine_transform) or "
            "(array, affine_transform, nodata)"
        )
    # A rasterio dataset: its file, read with the CLI's reader when georibbon reads that
    # format (the same values to the last bit), else its first band.
    if hasattr(dem, "read") and hasattr(dem, "transform"):
        name = getattr(dem, "name", None)
        if (
            isinstance(name, str)
            and os.path.isfile(name)
            and name.lower().endswith((".tif", ".tiff", ".asc"))
        ):
            return open_dem_cached(name)
        band = dem.read(1, masked=True)
        return from_array(band, dem.transform, dem.nodata, getattr(dem, "crs", None))
    raise InputError(
        f"dem: expected a path, a rasterio dataset, (array, affine_transform) or a "
        f"georibbon.Dem, got {type(dem).__name__}"
    )


def dem_path_of(dem: Any) -> str:
    """A path for the functions that read the DEM themselves (tie, ribbons, dask)."""
    if _is_path(dem):
        return os.fspath(dem)
    if isinstance(dem, _core.Dem) and dem.path is not None:
        return dem.path
    name = getattr(dem, "name", None)
    if hasattr(dem, "read") and isinstance(name, str) and os.path.isfile(name):
        return name
    raise InputError(
        "dem: this function reads the DEM by path (each worker opens it itself); give the "
        "file's path or a rasterio dataset opened from a file"
    )


# --- vector inputs as files --------------------------------------------------------------


class Staging:
    """A temporary folder for GeoDataFrames handed to the path-based library functions,
    and the renaming of its paths in messages."""

    def __init__(self) -> None:
        self.dir: Optional[str] = None
        self.names: dict = {}

    def path_of(self, obj: Any, role: str) -> Optional[str]:
        if obj is None:
            return None
        if _is_path(obj):
            return os.fspath(obj)
        import pandas as pd

        if self.dir is None:
            self.dir = tempfile.mkdtemp(prefix="georibbon-")
        try:
            import geopandas as gpd
        except ImportError:  # pragma: no cover
            gpd = None
        if gpd is not None and isinstance(obj, (gpd.GeoDataFrame, gpd.GeoSeries)):
            if isinstance(obj, gpd.GeoSeries):
                obj = gpd.GeoDataFrame(geometry=obj)
            _geometry_of(obj, role)
            if obj.geometry.isna().any() or obj.geometry.is_empty.any():
                row = int(np.flatnonzero(obj.geometry.isna() | obj.geometry.is_empty)[0])
                raise InputError(f"{role}, row {row + 1}: empty geometry")
            p = os.path.join(self.dir, f"{role}.shp")
            frame = obj.reset_index(drop=True)
            frame.to_file(p, driver="ESRI Shapefile")
            self.names[p] = f"the {role} GeoDataFrame"
            return p
        if isinstance(obj, pd.DataFrame):
            if role != "stations":
                _geometry_of(obj, role)
            p = os.path.join(self.dir, f"{role}.csv")
            obj.to_csv(p, index=False)
            self.names[p] = f"the {role} DataFrame"
            return p
        raise InputError(
            f"{role}: expected a path, a GeoDataFrame or a DataFrame, got {type(obj).__name__}"
        )

    def clean_message(self, text: str) -> str:
        for p, name in self.names.items():
            text = text.replace(p, name)
            stem = os.path.splitext(p)[0]
            for ext in (".dbf", ".shx", ".prj", ".cpg"):
                text = text.replace(stem + ext, name)
        if self.dir:
            text = text.replace(self.dir + os.sep, "")
        return text

    def close(self) -> None:
        if self.dir:
            shutil.rmtree(self.dir, ignore_errors=True)
            self.dir = None


@contextlib.contextmanager
def staging() -> Iterator[Staging]:
    s = Staging()
    try:
        yield s
    except _core.Error as e:
        msg = s.clean_message(str(e))
        raise type(e)(msg) from None
    finally:
        s.close()


# --- TOML ------------------------------------------------------------------------------


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if f != f:
            return "nan"
        if f in (float("inf"), float("-inf")):
            return "inf" if f > 0 else "-inf"
        return repr(f)
    if isinstance(v, os.PathLike):
        v = os.fspath(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise InputError(f"option value {v!r} ({type(v).__name__}) is not a string, number or bool")


def to_toml(tables: dict) -> str:
    """A pipeline file's text from {table: {key: value}} (None values left out)."""
    out = []
    top = {k: v for k, v in tables.items() if not isinstance(v, dict)}
    for k, v in top.items():
        if v is not None:
            out.append(f"{k} = {_toml_value(v)}")
    for name, keys in tables.items():
        if not isinstance(keys, dict):
            continue
        body = [f"{k} = {_toml_value(v)}" for k, v in keys.items() if v is not None]
        if body or name in ("ribbon", "inputs"):
            out.append(f"\n[{name}]")
            out.extend(body)
    return "\n".join(out) + "\n"


def as_list(x: Any) -> Sequence:
    return x if isinstance(x, (list, tuple)) else [x]
