#!/usr/bin/env python3
"""Reference data for tests/gis_crs.rs, computed with pyproj (PROJ).

Writes, beside this script:
  prj/<code>.<flavour>.prj  the CRS of each EPSG code as PROJ writes it in ESRI WKT
                            (WKT1_ESRI), OGC WKT1 (WKT1_GDAL) and WKT2 (WKT2_2019);
  reference.csv             points transformed between CRS pairs (x = east/longitude,
                            y = north/latitude, always_xy), the oracle for proj4rs.

Regenerate (the header of reference.csv records the versions used):
  python3 -m venv /tmp/venv && /tmp/venv/bin/pip install pyproj
  /tmp/venv/bin/python tests/data/crs/make_reference.py
"""
import os

import pyproj
from pyproj import CRS, Transformer

HERE = os.path.dirname(os.path.abspath(__file__))

CODES = [
    28350,  # GDA94 / MGA zone 50
    28351,  # GDA94 / MGA zone 51
    7850,  # GDA2020 / MGA zone 50
    32750,  # WGS 84 / UTM zone 50S
    32633,  # WGS 84 / UTM zone 33N
    25832,  # ETRS89 / UTM zone 32N
    2193,  # NZGD2000 / New Zealand Transverse Mercator 2000
    27700,  # OSGB 1936 / British National Grid (TOWGS84 in its definition)
    2229,  # NAD83 / California zone 5 (ftUS)
    26986,  # NAD83 / Massachusetts Mainland (metres, Lambert conformal conic)
    4326,  # WGS 84
    4283,  # GDA94
    3857,  # WGS 84 / Pseudo-Mercator
]

# (from, to, points) with x = east / longitude, y = north / latitude.
PAIRS = [
    (4326, 28350, [(118.7, -23.1), (117.0, -31.95), (115.86, -31.95), (119.5, -20.3)]),
    (4283, 28350, [(118.7, -23.1), (116.2, -33.4)]),
    (28350, 28351, [(400000.0, 7445000.0), (610000.0, 7400000.0), (735000.0, 6460000.0)]),
    (28351, 28350, [(190000.0, 7420000.0), (300000.0, 7500000.0)]),
    (4326, 32750, [(118.7, -23.1), (114.1, -28.8)]),
    (4326, 32633, [(15.0, 52.0), (13.4, 47.2)]),
    (4326, 25832, [(9.0, 50.0), (7.6, 53.1)]),
    (4326, 2193, [(174.76, -36.85), (172.6, -43.5)]),
    (4326, 27700, [(-0.1276, 51.5072), (-3.19, 55.95)]),
    (4326, 2229, [(-118.24, 34.05), (-119.7, 34.4)]),
    (4326, 26986, [(-71.06, 42.36), (-72.5, 42.1)]),
    (4326, 3857, [(118.7, -23.1), (-0.1276, 51.5072)]),
    (28350, 4326, [(400000.0, 7445000.0), (500000.0, 6460000.0)]),
]


def strip_ids(text):
    """The WKT without AUTHORITY[...] / ID[...] nodes (to test identification by
    parameters, not by a stated code)."""
    out, i = [], 0
    while i < len(text):
        for kw in ("AUTHORITY[", "ID["):
            if text.startswith(kw, i) and (i == 0 or text[i - 1] in ",["):
                depth, j = 0, i
                while True:
                    if text[j] == "[":
                        depth += 1
                    elif text[j] == "]":
                        depth -= 1
                        if depth == 0:
                            break
                    j += 1
                i = j + 1
                if out and out[-1] == ",":
                    out.pop()
                break
        else:
            out.append(text[i])
            i += 1
    return "".join(out)


def main():
    prj = os.path.join(HERE, "prj")
    os.makedirs(prj, exist_ok=True)
    for code in CODES:
        crs = CRS.from_epsg(code)
        texts = {
            "esri": crs.to_wkt("WKT1_ESRI"),
            "wkt1": strip_ids(crs.to_wkt("WKT1_GDAL")),
            "wkt2": strip_ids(crs.to_wkt("WKT2_2019")),
        }
        for flavour, text in texts.items():
            with open(os.path.join(prj, f"{code}.{flavour}.prj"), "w") as f:
                f.write(text + "\n")
    with open(os.path.join(HERE, "reference.csv"), "w") as f:
        f.write(
            f"# pyproj {pyproj.__version__}, PROJ {pyproj.proj_version_str}; "
            "regenerate: /tmp/venv/bin/python tests/data/crs/make_reference.py\n"
        )
        f.write("from,to,x,y,ox,oy\n")
        for a, b, pts in PAIRS:
            t = Transformer.from_crs(a, b, always_xy=True)
            for x, y in pts:
                ox, oy = t.transform(x, y)
                f.write(f"{a},{b},{x!r},{y!r},{ox!r},{oy!r}\n")


if __name__ == "__main__":
    main()
