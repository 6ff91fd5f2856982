"""georibbon: a field geologist's 2D map (traces, strike/dip stations, a DEM) to 3D
structural objects, from Python.

The same Rust library as the ``georibbon`` command line, called in process: the same
inputs give the same numbers, to the last bit, and the same error messages.

>>> import georibbon
>>> lines = georibbon.drape(gdf_traces, "dem.tif")            # list of (n, 3) arrays
>>> ties = georibbon.tie(gdf_traces, gdf_stations, buffer=100)  # pandas DataFrame
>>> meshes = georibbon.ribbons(gdf_traces, gdf_stations, "dem.tif", buffer=100, width=400)
>>> meshes[0].to_pyvista().plot()
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _georibbon
from ._georibbon import (
    CurveError,
    Dem,
    Error,
    GisError,
    GocadError,
    InputError,
    PipelineError,
    SurfaceError,
)
from . import _inputs
from ._mesh import Mesh
from ._curve import Curve, curve
from . import gocad

__version__ = _georibbon.version()

__all__ = [
    "drape",
    "drape_frame",
    "tie",
    "ribbons",
    "skeleton",
    "dsi",
    "curve",
    "run",
    "build",
    "Mesh",
    "Curve",
    "Dem",
    "open_dem",
    "gocad",
    "Error",
    "InputError",
    "GisError",
    "GocadError",
    "CurveError",
    "PipelineError",
    "SurfaceError",
]


def open_dem(dem: Any) -> Dem:
    """A DEM held in memory, to drape many times: from a path (``.asc``, ``.tif``, read
    by the command line's reader), a rasterio dataset, or ``(array, affine_transform)``
    (row 0 = north, a north-up transform as rasterio's ``ds.transform``)."""
    return _inputs.dem_of(dem)


def _check_outside(outside: str) -> None:
    if outside not in ("error", "split", "nearest"):
        raise InputError(
            f"outside={outside!r}: expected one of 'error', 'split', 'nearest' (--outside)"
        )


def drape(
    traces: Any,
    dem: Any,
    *,
    spacing: Optional[float] = None,
    outside: str = "error",
    sampling: str = "bilinear",
    z_offset: float = 0.0,
    **crs: Any,
) -> List[np.ndarray]:
    """Drape map traces on a DEM (``georibbon drape``).

    Parameters
    ----------
    traces
        A GeoDataFrame or GeoSeries of (Multi)LineStrings (each part is one trace part,
        as the command line reads a Shapefile), or a list of (n, 2) arrays: these must
        be in the DEM's CRS (reproject with ``gdf.to_crs(...)``). Or the path of a
        traces file, read, checked and reprojected as ``georibbon drape`` does (then
        ``dem`` must be a path too).
    dem
        A path, a rasterio dataset, ``(array, affine_transform)`` or a :class:`Dem`.
    spacing
        Densify to this spacing in metres (default: the DEM cell size), ``--spacing``.
    outside
        Where the DEM has no value: ``"error"``, ``"split"`` (the pieces on valid
        cells, each its own array) or ``"nearest"``, ``--outside``.
    sampling
        ``"bilinear"`` or ``"bicubic"``, ``--sampling``.
    z_offset
        Metres added to every elevation, ``--z-offset``.
    traces_crs, dem_crs, model_crs, crs_check
        With a traces file: ``--traces-crs``, ``--dem-crs``, ``--model-crs``,
        ``crs_check=False`` for ``--no-crs-check``.

    Returns
    -------
    list of (n, 3) float64 arrays, one per trace part (per piece with ``"split"``).
    """
    return drape_with_index(
        traces, dem, spacing=spacing, outside=outside, sampling=sampling, z_offset=z_offset, **crs
    )[0]


def drape_with_index(
    traces: Any,
    dem: Any,
    *,
    spacing: Optional[float] = None,
    outside: str = "error",
    sampling: str = "bilinear",
    z_offset: float = 0.0,
    **crs: Any,
):
    """:func:`drape`, with the (row, part) of each returned line."""
    _check_outside(outside)
    unknown = sorted(set(crs) - {"traces_crs", "dem_crs", "model_crs", "crs_check"})
    if unknown:
        raise InputError(f"drape: unknown option(s) {', '.join(unknown)}")
    if _inputs._is_path(traces):
        # A file: the command line's own route (CRS check and reprojection included).
        opts = {"outside": outside, "sampling": sampling, "z_offset": repr(float(z_offset))}
        for k in ("traces_crs", "dem_crs", "model_crs"):
            if crs.get(k) is not None:
                opts[k] = str(crs[k])
        if crs.get("crs_check") is False:
            opts["no_crs_check"] = "true"
        if spacing is not None:
            opts["spacing"] = repr(float(spacing))
        pieces, at, _ids, _warnings = _georibbon.drape_file(
            os.fspath(traces), _inputs.dem_path_of(dem), opts
        )
        return pieces, [(f, p) for f, p, _piece in at]
    arrays, labels, where = _inputs.lines_of(traces)
    d = _inputs.dem_of(dem)
    epsg = _inputs.crs_epsg(traces)
    if epsg is not None and d.epsg is not None and epsg != d.epsg:
        raise InputError(
            f"the traces are in EPSG:{epsg} and the DEM {d.label} in EPSG:{d.epsg}: "
            f"reproject the traces first (traces.to_crs(epsg={d.epsg}))"
        )
    if crs:
        raise InputError(
            "drape: the CRS options are for a traces file; reproject a GeoDataFrame with to_crs"
        )
    pieces, line_of, _dropped = _georibbon.drape_lines(
        arrays, d, labels, spacing, outside, sampling, z_offset
    )
    return pieces, [where[k] for k in line_of]


def drape_frame(
    traces: Any,
    dem: Any,
    *,
    spacing: Optional[float] = None,
    outside: str = "error",
    sampling: str = "bilinear",
    z_offset: float = 0.0,
):
    """The traces GeoDataFrame with its geometries draped: each row's geometry becomes a
    3D LineString (a MultiLineString for several parts or pieces; None when
    ``outside="split"`` left no piece). Attributes and index are kept. This is the
    function :mod:`georibbon.dask` maps over partitions."""
    import geopandas as gpd
    import shapely

    frame = traces if isinstance(traces, gpd.GeoDataFrame) else gpd.GeoDataFrame(geometry=traces)
    pieces, where = drape_with_index(
        frame, dem, spacing=spacing, outside=outside, sampling=sampling, z_offset=z_offset
    )
    per_row: List[List[np.ndarray]] = [[] for _ in range(len(frame))]
    for arr, (row, _part) in zip(pieces, where):
        per_row[row].append(arr)
    geoms = []
    for parts in per_row:
        if not parts:
            geoms.append(None)
        elif len(parts) == 1:
            geoms.append(shapely.linestrings(parts[0]))
        else:
            geoms.append(shapely.multilinestrings([shapely.linestrings(p) for p in parts]))
    out = frame.copy()
    out = out.set_geometry(gpd.GeoSeries(geoms, index=frame.index, crs=frame.crs))
    return out


# Python keyword -> the command line's flag, for the messages of option checks.
_FLAG_OF = {
    "tie.buffer": "buffer",
    "ribbon.width": "width",
    "ribbon.up_width": "up_width",
    "ribbon.row_spacing": "row_spacing",
    "ribbon.thickness": "thickness",
    "drape.spacing": "spacing",
    "drape.z_offset": "z_offset",
    "orient.window": "window",
    "orient.decay_distance": "decay_distance",
    "neighbours.distance": "neighbour_distance",
    "skeleton.slice_spacing": "slice_spacing",
}


def tie(
    traces: Any,
    stations: Any,
    *,
    buffer: float,
    max_angle: Optional[float] = None,
    all: bool = False,
    dem: Any = None,
    spacing: Optional[float] = None,
    outside: str = "error",
    sampling: str = "bilinear",
    z_offset: float = 0.0,
    dip_field: Optional[str] = None,
    dip_direction_field: Optional[str] = None,
    strike_field: Optional[str] = None,
    overturned_field: Optional[str] = None,
    station_id_field: Optional[str] = None,
    orientation_field: Optional[str] = None,
    notation: Optional[str] = None,
    trace_id_field: Optional[str] = None,
    invalid: str = "error",
    traces_crs: Optional[str] = None,
    stations_crs: Optional[str] = None,
    dem_crs: Optional[str] = None,
    model_crs: Optional[str] = None,
    crs_check: bool = True,
):
    """Tie strike/dip stations to the traces within ``buffer`` metres (``georibbon tie``).

    ``traces`` and ``stations`` are paths (Shapefile; CSV for stations), GeoDataFrames
    (stations: points with dip and dip-direction columns) or, for stations, a
    DataFrame with ``x``, ``y`` columns. With ``dem`` the traces are draped and ``s``
    is the arc length along the draped line.

    Returns a pandas DataFrame with the columns of ``georibbon tie``'s CSV:
    station_id, trace_id, part, piece, s, distance, side, angle, x, y, foot_x, foot_y,
    foot_z (``angle`` NaN for a station without strike; ``foot_z`` NaN without a DEM).
    Its ``attrs["warnings"]`` holds the warnings the command line prints.
    """
    import pandas as pd

    opts: Dict[str, str] = {}
    for k, v in dict(
        spacing=spacing,
        outside=outside,
        sampling=sampling,
        z_offset=z_offset,
        dip_field=dip_field,
        dip_direction_field=dip_direction_field,
        strike_field=strike_field,
        overturned_field=overturned_field,
        station_id_field=station_id_field,
        orientation_field=orientation_field,
        notation=notation,
        trace_id_field=trace_id_field,
        invalid=invalid,
        traces_crs=traces_crs,
        stations_crs=stations_crs,
        dem_crs=dem_crs,
        model_crs=model_crs,
    ).items():
        if v is not None:
            opts[k] = repr(float(v)) if isinstance(v, (int, float)) else str(v)
    if not crs_check:
        opts["no_crs_check"] = "true"
    with _inputs.staging() as st:
        tp = st.path_of(traces, "traces")
        sp = st.path_of(stations, "stations")
        dp = None if dem is None else _inputs.dem_path_of(dem)
        cols = _georibbon.tie_table(tp, sp, float(buffer), dp, max_angle, all, opts)
        warnings = [st.clean_message(w) for w in cols.pop("warnings")]
    df = pd.DataFrame(cols)
    df["part"] = df["part"].astype("int64")
    df["piece"] = df["piece"].astype("int64")
    df.attrs["warnings"] = warnings
    return df


def _config_tables(
    traces: Any,
    stations: Any,
    dem: Any,
    st: "_inputs.Staging",
    buffer: Optional[float],
    width: Optional[float],
    kw: Dict[str, Any],
) -> dict:
    known = {
        # [inputs]
        "traces_layer", "stations_layer", "traces_crs", "stations_crs", "dem_crs", "model_crs",
        "crs_check",
        # [traces]
        "trace_id_field", "trace_dip_field", "trace_dip_direction_field", "trace_strike_field",
        "width_field", "horizon_field",
        # [stations]
        "dip_field", "dip_direction_field", "strike_field", "overturned_field",
        "station_id_field", "orientation_field", "notation", "invalid",
        # [drape]
        "spacing", "outside", "sampling", "z_offset",
        # [tie]
        "station_field", "trace_field",
        # [orient]
        "knots", "interpolation", "extrapolation", "decay_distance", "orientation",
        "from_geometry", "window",
        # [ribbon]
        "up_width", "row_spacing", "sweep", "width_mode", "trim_folds", "thickness",
        "carry", "carry_interpolation", "carry_reach", "carry_lineation", "carry_trace_fields",
        # [neighbours]
        "neighbour_distance", "align_neighbours",
        # the model's name
        "name",
    }
    unknown = sorted(set(kw) - known)
    if unknown:
        raise InputError(
            f"unknown option(s) {', '.join(unknown)}; the options are: {', '.join(sorted(known))}"
        )
    g = kw.get
    if stations is not None and buffer is None:
        raise InputError("stations need buffer=METRES (--buffer): stations farther from every trace are not used")
    tables: Dict[str, Any] = {
        "name": g("name", "georibbon"),
        "inputs": {
            "traces": st.path_of(traces, "traces"),
            "traces_layer": g("traces_layer"),
            "stations": st.path_of(stations, "stations"),
            "stations_layer": g("stations_layer"),
            "dem": _inputs.dem_path_of(dem),
            "crs_check": g("crs_check"),
            "traces_crs": g("traces_crs"),
            "stations_crs": g("stations_crs"),
            "dem_crs": g("dem_crs"),
            "model_crs": g("model_crs"),
        },
        "traces": {
            "id_field": g("trace_id_field"),
            "dip_field": g("trace_dip_field"),
            "dip_direction_field": g("trace_dip_direction_field"),
            "strike_field": g("trace_strike_field"),
            "width_field": g("width_field"),
            "horizon_field": g("horizon_field"),
        },
        "stations": {
            "id_field": g("station_id_field"),
            "dip_field": g("dip_field"),
            "dip_direction_field": g("dip_direction_field"),
            "strike_field": g("strike_field"),
            "overturned_field": g("overturned_field"),
            "orientation_field": g("orientation_field"),
            "notation": g("notation"),
            "invalid": g("invalid"),
        },
        "drape": {
            "spacing": g("spacing"),
            "outside": g("outside"),
            "sampling": g("sampling"),
            "z_offset": g("z_offset"),
        },
        "orient": {
            "knots": g("knots"),
            "interpolation": g("interpolation"),
            "extrapolation": g("extrapolation"),
            "decay_distance": g("decay_distance"),
            "prefer": g("orientation"),
            "from_geometry": g("from_geometry"),
            "window": g("window"),
        },
        "ribbon": {
            "width": 0.0 if width is None else width,
            "up_width": g("up_width"),
            "row_spacing": g("row_spacing"),
            "sweep": g("sweep"),
            "width_mode": g("width_mode"),
            "trim_folds": g("trim_folds"),
            "thickness": g("thickness"),
            "carry": _carried(g("carry")),
            "carry_interpolation": g("carry_interpolation"),
            "carry_reach": g("carry_reach"),
            "carry_lineation": None if g("carry_lineation") is None else list(g("carry_lineation")),
            "carry_trace_fields": g("carry_trace_fields"),
        },
        "neighbours": {
            "distance": g("neighbour_distance"),
            "align": g("align_neighbours"),
        },
    }
    if stations is not None:
        tables["tie"] = {
            "buffer": buffer,
            "station_field": g("station_field"),
            "trace_field": g("trace_field"),
        }
    return tables


def _carried(fields: Any) -> Optional[List[str]]:
    """``carry=`` as the pipeline's list of station fields (one name or several)."""
    if fields is None:
        return None
    if isinstance(fields, str):
        return [fields]
    return [str(f) for f in fields]


def _check_widths(width, kw, stations):
    """The command line's checks of the ribbon's extent and orientation source, in
    keyword terms (``src/cli/run.rs`` ``check_widths``)."""
    w = 0.0 if width is None else width
    up = kw.get("up_width", 0.0) or 0.0
    for flag, v in (("width", w), ("up_width", up)):
        if not (np.isfinite(v) and v >= 0.0):
            raise InputError(f"{flag}={v}: must be a distance >= 0 metres")
    if stations is None and kw.get("trace_dip_field") is None and not kw.get("from_geometry"):
        raise InputError(
            "no orientation source: give stations with buffer=M, trace_dip_field=NAME with "
            "trace_dip_direction_field=NAME (or trace_strike_field=NAME), or from_geometry=True"
        )
    if kw.get("width_field") is None and w + up <= 0.0:
        raise InputError(
            f"width={w}: the ribbon must have a width: give width > 0 metres (or up_width > 0 "
            "for a ribbon reaching only up-dip, or width_field=NAME)"
        )


def _in_keyword_terms(e: Error) -> Error:
    msg = str(e)
    for prefix in ("invalid options: ", "pipeline file (options): "):
        if msg.startswith(prefix):
            rest = msg[len(prefix):]
            for key, kw in _FLAG_OF.items():
                if rest.startswith(key + " = "):
                    return type(e)(f"{kw}={rest[len(key) + 3:]}")
    return e


def build(pipeline_toml: str, base_dir: Union[str, os.PathLike, None] = None, name: str = "(options)") -> dict:
    """Build a pipeline configuration (TOML text) in memory, writing nothing: a dict with
    ``ribbons``, ``solids`` (lists of :class:`Mesh`), ``traces``, ``stations``,
    ``skeleton`` (list of Mesh: surface, ribs, rib nodes, depth line; or None),
    ``ribbon_traces`` (each ribbon's trace as 0-based (feature, part)) and
    ``report`` (dict, formats/report.md)."""
    base = os.fspath(base_dir) if base_dir is not None else os.getcwd()
    m = _georibbon.build_model(pipeline_toml, base, name)
    out = {
        "ribbons": [Mesh._from_dict(o) for o in m["ribbons"]],
        "ribbon_traces": [tuple(t) for t in m["ribbon_traces"]],
        "solids": [Mesh._from_dict(o) for o in m["solids"]],
        "traces": Mesh._from_dict(m["traces"]),
        "stations": Mesh._from_dict(m["stations"]),
        "skeleton": None if m["skeleton"] is None else [Mesh._from_dict(o) for o in m["skeleton"]],
        "report": json.loads(m["report"]),
    }
    return out


def ribbons(
    traces: Any,
    stations: Any,
    dem: Any,
    *,
    buffer: Optional[float] = None,
    width: Optional[float] = None,
    dip_field: Optional[str] = None,
    dip_direction_field: Optional[str] = None,
    strike_field: Optional[str] = None,
    return_model: bool = False,
    **options: Any,
) -> List[Mesh]:
    """Structural ribbons (``georibbon ribbon``): one :class:`Mesh` (a TSurf) per trace
    with an orientation, wound to face the way-up side.

    ``traces``: a path or a GeoDataFrame of LineStrings; ``stations``: a path, a point
    GeoDataFrame, a DataFrame with x, y columns, or None (orientations from trace
    attributes or ``from_geometry=True``); ``dem``: a path or a rasterio dataset opened
    from a file. ``buffer`` and ``width`` in metres. The other keywords mirror the
    command line's options with underscores: ``up_width``, ``row_spacing``,
    ``width_mode``, ``width_field``, ``trace_id_field``, ``trace_dip_field``,
    ``trace_dip_direction_field``, ``trace_strike_field``, ``orientation``,
    ``from_geometry``, ``window``, ``interpolation``, ``extrapolation``,
    ``decay_distance``, ``trim_folds``, ``horizon_field``, ``neighbour_distance``,
    ``align_neighbours``, ``thickness``, ``knots``, ``sweep``, ``spacing``,
    ``outside``, ``sampling``, ``z_offset``, ``overturned_field``, ``station_id_field``,
    ``orientation_field``, ``notation``, ``invalid``, the CRS options; and the carried
    measurements (``georibbon ribbon --carry-field``): ``carry`` (a station field name
    or a list of them, written as ``attr_NAME`` vertex properties), ``carry_interpolation``
    (``"pchip"``, ``"linear"``, ``"nearest"``), ``carry_reach`` (metres),
    ``carry_lineation`` (``(PLUNGE_FIELD, TREND_FIELD)``), ``carry_trace_fields``.

    With ``return_model=True`` the whole model of :func:`build` is returned instead.
    """
    kw = dict(options)
    for k, v in (("dip_field", dip_field), ("dip_direction_field", dip_direction_field), ("strike_field", strike_field)):
        if v is not None:
            kw[k] = v
    _check_widths(width, kw, stations)
    if buffer is not None and stations is None:
        raise InputError("buffer is for stations: give stations too (--buffer requires --stations)")
    with _inputs.staging() as st:
        tables = _config_tables(traces, stations, dem, st, buffer, width, kw)
        try:
            model = build(_inputs.to_toml(tables), name="(options)")
        except Error as e:
            raise _in_keyword_terms(e) from None
    return model if return_model else model["ribbons"]


def skeleton(
    traces: Any,
    stations: Any,
    dem: Any,
    *,
    horizon: str,
    horizon_field: str,
    buffer: Optional[float] = None,
    width: float = 400.0,
    axis: Optional[str] = None,
    depth_line: Any = None,
    slice_spacing: Optional[float] = None,
    slices: Optional[int] = None,
    rib: Optional[str] = None,
    dsi: bool = True,
    return_all: bool = False,
    **options: Any,
) -> Union[Mesh, List[Mesh]]:
    """One horizon's 3D surface (``georibbon skeleton``): slicing planes along the axis,
    ribs through the depth line, skinned and smoothed by DSI. Returns the surface
    :class:`Mesh`; with ``return_all=True``, [surface, ribs, rib nodes, depth line].

    ``horizon_field`` names the traces' horizon field and ``horizon`` its value;
    ``axis`` is ``"auto"`` (default) or ``"TREND/PLUNGE"``; ``depth_line`` a CSV path
    with x, y, z. The other keywords are those of :func:`ribbons`."""
    kw = dict(options)
    kw["horizon_field"] = horizon_field
    _check_widths(width, kw, stations)
    with _inputs.staging() as st:
        tables = _config_tables(traces, stations, dem, st, buffer, width, kw)
        tables["skeleton"] = {
            "horizon": horizon,
            "axis": axis,
            "depth_line": None if depth_line is None else os.path.abspath(os.fspath(depth_line)),
            "slice_spacing": slice_spacing,
            "slices": slices,
            "rib": rib,
        }
        tables["dsi"] = {"enabled": bool(dsi)}
        try:
            model = build(_inputs.to_toml(tables), name="(options)")
        except Error as e:
            raise _in_keyword_terms(e) from None
    sk = model["skeleton"]
    if sk is None:  # pragma: no cover - the pipeline always builds it with [skeleton]
        raise PipelineError("no skeleton was built")
    return sk if return_all else sk[0]


def dsi(mesh: Mesh, *, data_weight: Optional[float] = None, fixed: str = "border") -> Mesh:
    """Smooth a triangle mesh by Discrete Smooth Interpolation (``georibbon dsi``): the
    same vertices, triangles and properties, new positions; ``fixed="border"`` keeps the
    boundary vertices bit for bit, ``"none"`` holds them by their data weight only."""
    if fixed not in ("border", "none"):
        raise InputError(f"fixed={fixed!r}: expected 'border' or 'none' (--fixed)")
    if mesh.triangles is None:
        raise InputError(f"dsi: {mesh.name!r} has no triangles (a {mesh.kind}); DSI smooths a TSurf")
    opts = {"fixed": 1.0 if fixed == "border" else 0.0}
    if data_weight is not None:
        opts["data_weight"] = float(data_weight)
    pts = _georibbon.dsi(mesh._to_dict(), opts)
    return Mesh(pts, mesh.triangles, dict(mesh.properties), mesh.name, kind="TSurf")


def run(pipeline_toml: Union[str, os.PathLike], *, out_dir: Union[str, os.PathLike, None] = None) -> dict:
    """Run a pipeline (``georibbon run FILE [--out-dir DIR]``): ``pipeline_toml`` is the
    file's path, or the TOML text itself (paths relative to the current folder). Writes
    the outputs; returns the run's report (formats/report.md) as a dict."""
    od = None if out_dir is None else os.fspath(out_dir)
    text = os.fspath(pipeline_toml) if isinstance(pipeline_toml, os.PathLike) else pipeline_toml
    is_text = isinstance(pipeline_toml, str) and ("\n" in text or "=" in text) and not os.path.exists(text)
    if is_text:
        rep = _georibbon.run_pipeline(None, text, os.getcwd(), od)
    else:
        rep = _georibbon.run_pipeline(text, None, None, od)
    return json.loads(rep)
