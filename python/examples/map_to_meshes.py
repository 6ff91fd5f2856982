# %% [markdown]
# # From a geologist's map to 3D meshes, in Python
#
# The demo map of the repository (`testdata/demo`): contact and fault traces, strike/dip
# stations and a GeoTIFF DEM. Run it as a script (`python python/examples/map_to_meshes.py
# [OUT_DIR]`) or cell by cell (`# %%`) in Jupyter or VS Code.

# %%
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import geopandas as gpd
import rasterio

import georibbon

demo = Path(__file__).resolve().parents[2] / "testdata" / "demo"
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="georibbon-example-"))
out.mkdir(parents=True, exist_ok=True)

traces = gpd.read_file(demo / "traces.shp")        # LineStrings with name, horizon
stations = pd.read_csv(demo / "stations.csv")      # id, x, y, dip, dip_direction, overturned
print(traces.head(), "\n", stations.head())

# %% [markdown]
# ## Drape the traces on the DEM
# From a rasterio dataset (or a path, or `(array, transform)`): one (n, 3) array per part.

# %%
with rasterio.open(demo / "dem.tif") as dem:
    lines = georibbon.drape(traces, dem)
print(f"{len(lines)} draped lines, {sum(map(len, lines))} vertices; "
      f"z from {min(l[:, 2].min() for l in lines):.1f} to {max(l[:, 2].max() for l in lines):.1f} m")

# %% [markdown]
# ## Tie the stations to the traces (the columns of `georibbon tie`)

# %%
ties = georibbon.tie(traces, stations, buffer=100, dem=demo / "dem.tif",
                     trace_id_field="name", station_id_field="id")
print(ties[["station_id", "trace_id", "s", "distance", "side"]].head())

# %% [markdown]
# ## Structural ribbons, 400 m down dip

# %%
ribbons = georibbon.ribbons(traces, stations, demo / "dem.tif", buffer=100, width=400,
                            row_spacing=50, trace_id_field="name", station_id_field="id",
                            dip_field="dip", overturned_field="overturned",
                            horizon_field="horizon")
for m in ribbons[:3]:
    print(m)
georibbon.gocad.write(out / "ribbons.ts", ribbons)

# %% [markdown]
# ## One horizon's surface: the skeleton of top_A's syncline, smoothed by DSI

# %%
surface = georibbon.skeleton(traces, stations, demo / "dem.tif", horizon="top_A",
                             horizon_field="horizon", buffer=100, width=400, row_spacing=50,
                             trace_id_field="name", station_id_field="id", dip_field="dip",
                             overturned_field="overturned", depth_line=demo / "depth_line.csv",
                             slice_spacing=50.0)
print(surface)
georibbon.gocad.write(out / "surface.ts", surface)

# %% [markdown]
# ## A hand-shaped curve: a C2 spline through a draped trace's every 10th vertex

# %%
nodes = lines[0][::10]
c = georibbon.curve(nodes, kind="c2", param="centripetal")
t, pts = c.sample(200)
print(f"{c}: length {c.length():.2f} m, NURBS of degree {c.to_nurbs()['degree']}")

# %% [markdown]
# ## To PyVista (when installed)

# %%
try:
    import pyvista as pv
except ImportError:
    print("PyVista is not installed: pip install pyvista to see the meshes")
else:
    blocks = pv.MultiBlock([m.to_pyvista() for m in ribbons] + [surface.to_pyvista()])
    blocks.save(out / "model.vtm")
    if "--show" in sys.argv:
        blocks.plot(scalars="dip")
print(f"wrote {out}")
