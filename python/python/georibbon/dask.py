"""georibbon on Dask: the Rust functions mapped over the partitions of a dask-geopandas
GeoDataFrame of traces. Each worker opens the DEM by path itself (once per process);
the computed result equals the single-process one, to the last bit.

>>> import dask_geopandas, georibbon.dask
>>> traces = dask_geopandas.read_file("traces.gpkg", npartitions=64).spatial_shuffle()
>>> draped = georibbon.dask.drape(traces, "dem.tif")          # a dask-geopandas frame
>>> ribbons = georibbon.dask.ribbons(traces, "stations.csv", "dem.tif",
...                                  buffer=100, width=400, trace_id_field="name")
>>> ribbons.compute()                                          # one row per ribbon

The partition functions, :func:`drape_partition` and :func:`ribbons_partition`, are
plain functions of pandas/GeoPandas frames: Spark's ``mapInPandas`` (or any other
engine) can call them the same way.
"""

from __future__ import annotations

import os
from typing import Any, List, Optional, Sequence

import numpy as np

from . import _inputs
from ._georibbon import InputError


def _dem_path(dem: Any) -> str:
    p = _inputs.dem_path_of(dem)
    return os.path.abspath(p)


def drape_partition(part, dem_path: str, options: dict):
    """Drape one partition (a GeoDataFrame): :func:`georibbon.drape_frame` with the DEM
    read by path in this process (cached)."""
    from . import drape_frame

    return drape_frame(part, _inputs.open_dem_cached(dem_path), **options)


def drape(
    traces,
    dem: Any,
    *,
    spacing: Optional[float] = None,
    outside: str = "error",
    sampling: str = "bilinear",
    z_offset: float = 0.0,
):
    """:func:`georibbon.drape_frame` over every partition of a dask-geopandas
    GeoDataFrame: a lazy dask-geopandas GeoDataFrame with the same index, attributes
    and partitions, each geometry draped (3D LineString, MultiLineString for several
    parts or pieces). ``dem`` is a path every worker can read."""
    options = dict(spacing=spacing, outside=outside, sampling=sampling, z_offset=z_offset)
    path = _dem_path(dem)
    if not hasattr(traces, "map_partitions"):
        raise InputError(
            f"traces: expected a dask-geopandas GeoDataFrame, got {type(traces).__name__} "
            "(for one in memory use georibbon.drape_frame)"
        )
    meta = traces._meta
    return traces.map_partitions(drape_partition, path, options, meta=meta)


def _bounds(part) -> Optional[tuple]:
    if len(part) == 0:
        return None
    b = part.geometry.total_bounds
    return tuple(float(x) for x in b)


def _near(part, bounds: Optional[tuple], reach: float):
    """The rows of `part` whose geometry's bounding box comes within `reach` of
    `bounds`, with their global row numbers."""
    if bounds is None or len(part) == 0:
        return part.iloc[:0]
    xmin, ymin, xmax, ymax = bounds
    b = part.geometry.bounds
    keep = (
        (b["minx"] <= xmax + reach)
        & (b["maxx"] >= xmin - reach)
        & (b["miny"] <= ymax + reach)
        & (b["maxy"] >= ymin - reach)
    )
    return part[keep.to_numpy()]


def _with_rows(part, start: int):
    p = part.copy()
    p["__georibbon_row"] = np.arange(start, start + len(part), dtype=np.int64)
    return p


def ribbons_partition(part, halo: Sequence, stations: Any, dem_path: str, options: dict):
    """The ribbons of one partition's traces, as a pandas DataFrame (one row per ribbon:
    ``row``, the trace's global row number, ``part``, ``name``, ``vertices``,
    ``triangles``, ``properties``).

    `part` and each frame of `halo` carry a ``__georibbon_row`` column (the global row
    number). The halo holds the other partitions' traces within twice the buffer of
    this partition's: every trace a station tied to one of this partition's traces
    could be tied to instead. The model is built on the partition and its halo in global
    row order, so every tie, and so every ribbon of this partition's traces, is the one
    of the whole map."""
    import pandas as pd
    import geopandas as gpd

    from . import ribbons as _ribbons

    frames = [part] + [h for h in halo if len(h)]
    both = gpd.GeoDataFrame(pd.concat(frames), crs=part.crs) if len(frames) > 1 else part
    both = both.sort_values("__georibbon_row", kind="stable")
    both = both[~both["__georibbon_row"].duplicated()]
    rows = both["__georibbon_row"].to_numpy()
    mine = set(part["__georibbon_row"].tolist())
    staged = both.drop(columns="__georibbon_row").reset_index(drop=True)
    out = {"row": [], "part": [], "name": [], "vertices": [], "triangles": [], "properties": []}
    if len(part):
        model = _ribbons(staged, stations, dem_path, return_model=True, **options)
        for mesh, (feature, p) in zip(model["ribbons"], model["ribbon_traces"]):
            g = int(rows[feature])
            if g not in mine:
                continue
            out["row"].append(g)
            out["part"].append(int(p))
            out["name"].append(mesh.name)
            out["vertices"].append(mesh.vertices)
            out["triangles"].append(mesh.triangles)
            out["properties"].append(mesh.properties)
    df = pd.DataFrame(out)
    df["row"] = df["row"].astype("int64")
    df["part"] = df["part"].astype("int64")
    return df


def _meta():
    import pandas as pd

    return pd.DataFrame(
        {
            "row": pd.Series([], dtype="int64"),
            "part": pd.Series([], dtype="int64"),
            "name": pd.Series([], dtype=object),
            "vertices": pd.Series([], dtype=object),
            "triangles": pd.Series([], dtype=object),
            "properties": pd.Series([], dtype=object),
        }
    )


def ribbons(
    traces,
    stations: Any,
    dem: Any,
    *,
    buffer: Optional[float] = None,
    width: Optional[float] = None,
    **options: Any,
):
    """:func:`georibbon.ribbons` over the partitions of a dask-geopandas GeoDataFrame of
    traces: a lazy dask DataFrame with one row per ribbon (``row``: the trace's global
    row number, ``part``, ``name``, ``vertices`` (n, 3), ``triangles`` (m, 3),
    ``properties``), in trace order.

    ``stations``: a path every worker reads, or a (Geo)DataFrame sent to every worker;
    ``dem``: a path every worker reads. Each partition is built with a halo of the
    other partitions' traces within ``2 * buffer`` (see :func:`ribbons_partition`), so
    the result equals ``georibbon.ribbons`` on the whole map. Give ``trace_id_field``
    with unique ids (the ribbons' names); ``align_neighbours`` (which compares ribbons
    across the whole map) is not supported here.
    """
    import dask
    import dask.dataframe as dd

    if not hasattr(traces, "to_delayed"):
        raise InputError(
            f"traces: expected a dask-geopandas GeoDataFrame, got {type(traces).__name__}"
        )
    if options.get("align_neighbours"):
        raise InputError(
            "align_neighbours compares ribbons across the whole map: run georibbon.ribbons "
            "on one machine for it"
        )
    path = _dem_path(dem)
    if isinstance(stations, (str, os.PathLike)):
        stations = os.path.abspath(os.fspath(stations))
    opts = dict(options, buffer=buffer, width=width)
    reach = 2.0 * (buffer or 0.0)
    parts = traces.to_delayed()
    lengths = dask.compute(*[dask.delayed(len)(p) for p in parts])
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(int)
    numbered = [dask.delayed(_with_rows)(p, int(s)) for p, s in zip(parts, starts)]
    bounds = [dask.delayed(_bounds)(p) for p in parts]
    results = []
    for i, p in enumerate(numbered):
        halo = [dask.delayed(_near)(q, bounds[i], reach) for j, q in enumerate(numbered) if j != i]
        results.append(dask.delayed(ribbons_partition)(p, halo, stations, path, opts))
    # The columns hold arrays and dicts: keep them objects (dask would otherwise turn
    # object columns into pyarrow strings).
    with dask.config.set({"dataframe.convert-string": False}):
        return dd.from_delayed(results, meta=_meta(), verify_meta=False)
