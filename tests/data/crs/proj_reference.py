"""Reference coordinates for tests/gis_proj.rs (the `proj` cargo feature), from pyproj.

Writes tests/data/crs/proj_reference.csv beside this script:
    /tmp/venv/bin/python tests/data/crs/proj_reference.py

Each row: source CRS, target CRS, input x y, output x y, and the PROJ operation pyproj
used for that point. Coordinates are (east, north) / (longitude, latitude in degrees)
whatever the CRS's official axis order (always_xy=True, as the Rust side does). Network
grid downloads are off, so only operations with no grid (or grids shipped in pyproj's
data directory) are chosen.
"""

import os
import sys

import pyproj
from pyproj import Transformer

# (source, target, points in the source CRS)
CASES = [
    ("EPSG:4326", "EPSG:28350",
     [(115.8575, -31.9505), (117.0, -30.0), (114.5, -28.8), (119.9, -20.3)]),
    ("EPSG:4283", "EPSG:28350",
     [(115.8575, -31.9505), (117.0, -30.0), (114.5, -28.8), (119.9, -20.3)]),
    ("EPSG:28350", "EPSG:28351",
     [(391000.0, 6466000.0), (780000.0, 7450000.0), (500000.0, 7000000.0)]),
    ("EPSG:4326", "EPSG:32611",
     [(-117.5, 34.0), (-115.2, 36.1), (-119.9, 40.0)]),
    ("EPSG:32611", "EPSG:4326",
     [(500000.0, 3762155.0), (320000.0, 4100000.0), (700000.0, 4500000.0)]),
    ("EPSG:4326", "EPSG:3857",
     [(0.0, 0.0), (151.2093, -33.8688), (-74.006, 40.7128), (116.0, -32.0)]),
    ("EPSG:27700", "EPSG:4326",
     [(530000.0, 180000.0), (326000.0, 673000.0), (400000.0, 100000.0)]),
    ("EPSG:4326", "EPSG:27700",
     [(-0.1276, 51.5072), (-3.1883, 55.9533), (-1.5, 53.0)]),
    ("EPSG:2193", "EPSG:4326",
     [(1748000.0, 5428000.0), (1570000.0, 5180000.0), (1760000.0, 5920000.0)]),
    ("EPSG:7850", "EPSG:4326",
     [(391000.0, 6466000.0), (500000.0, 7000000.0), (250000.0, 7700000.0)]),
]


def main():
    pyproj.network.set_network_enabled(False)
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "proj_reference.csv")
    lines = [
        f"# pyproj {pyproj.__version__}, PROJ {pyproj.proj_version_str}, "
        f"EPSG database {pyproj.database.get_database_metadata('EPSG.VERSION')}",
        "# regenerate: /tmp/venv/bin/python tests/data/crs/proj_reference.py",
        "from,to,x,y,x_out,y_out,operation",
    ]
    for src, dst, pts in CASES:
        t = Transformer.from_crs(src, dst, always_xy=True)
        for x, y in pts:
            u, v = t.transform(x, y, errcheck=True)
            op = t.get_last_used_operation().description.replace(",", ";")
            lines.append(f"{src},{dst},{x!r},{y!r},{u!r},{v!r},{op}")
    with open(out, "w", newline="\n") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {len(lines) - 3} rows to {out}", file=sys.stderr)


if __name__ == "__main__":
    main()
