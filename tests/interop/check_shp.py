#!/usr/bin/env python3
"""Read georibbon's Shapefile outputs with pyshp (an independent reader) and check them
against the GOCAD files and the stations table of the same run.

    python check_shp.py OUT_DIR DEM.prj [TRACES_SHP] [STATIONS_SHP]

OUT_DIR holds traces.pl, stations.vs, stations_tied.csv and the Shapefiles written with
`[output] traces_shp = "draped.shp"` and `stations_shp = "stations.shp"` (the defaults
of the last two arguments). Exits non-zero naming the first difference.
"""
import csv
import os
import sys

import shapefile  # pyshp


def gocad_vertices(path):
    """(points, parts, property names, per-vertex property values) of a PLine or VSet."""
    pts, props, parts, names = [], [], [], []
    for line in open(path, encoding="utf-8"):
        t = line.split()
        if not t:
            continue
        if t[0] == "PROPERTIES":
            names = t[1:]
        elif t[0] == "ILINE":
            parts.append([])
        elif t[0] in ("VRTX", "PVRTX"):
            pts.append(tuple(float(v) for v in t[2:5]))
            props.append([float(v) for v in t[5:]])
            if parts:
                parts[-1].append(len(pts) - 1)
    return pts, parts, names, props


def fail(msg):
    sys.exit("check_shp: " + msg)


def main():
    out, prj = sys.argv[1], sys.argv[2]
    traces_shp = os.path.join(out, sys.argv[3] if len(sys.argv) > 3 else "draped.shp")
    stations_shp = os.path.join(out, sys.argv[4] if len(sys.argv) > 4 else "stations.shp")
    want_prj = open(prj, encoding="utf-8").read().strip()
    for shp in (traces_shp, stations_shp):
        got = open(shp[:-4] + ".prj", encoding="utf-8").read()
        if got != want_prj:
            fail(f"{shp}: .prj differs from {prj}")

    # Traces: PolylineZ, one feature per ILINE, vertices and z exactly those of traces.pl.
    pts, parts, _, _ = gocad_vertices(os.path.join(out, "traces.pl"))
    r = shapefile.Reader(traces_shp)
    if r.shapeType != shapefile.POLYLINEZ:
        fail(f"{traces_shp}: shape type {r.shapeTypeName}, want POLYLINEZ")
    if len(r) != len(parts):
        fail(f"{traces_shp}: {len(r)} features, traces.pl has {len(parts)} ILINEs")
    for i, (sr, part) in enumerate(zip(r.iterShapeRecords(), parts)):
        got = [(x, y, z) for (x, y), z in zip(sr.shape.points, sr.shape.z)]
        want = [pts[k] for k in part]
        if got != want:
            fail(f"{traces_shp}: feature {i} vertices differ from ILINE {i}")
        if sr.record["trace_idx"] != i:
            fail(f"{traces_shp}: feature {i} trace_idx {sr.record['trace_idx']}")

    # Stations: PointZ at the VSet's vertices; ids and input fields as in the table.
    pts, _, names, props = gocad_vertices(os.path.join(out, "stations.vs"))
    table = list(csv.DictReader(open(os.path.join(out, "stations_tied.csv"), encoding="utf-8")))
    r = shapefile.Reader(stations_shp)
    if r.shapeType != shapefile.POINTZ:
        fail(f"{stations_shp}: shape type {r.shapeTypeName}, want POINTZ")
    if len(r) != len(pts) or len(table) != len(pts):
        fail(f"{stations_shp}: {len(r)} points, stations.vs {len(pts)}, table {len(table)}")
    col = {n: i for i, n in enumerate(names)}
    for k, sr in enumerate(r.iterShapeRecords()):
        (x, y), z = sr.shape.points[0], sr.shape.z[0]
        if (x, y, z) != pts[k]:
            fail(f"{stations_shp}: point {k} at {(x, y, z)}, VSet vertex at {pts[k]}")
        rec, row = sr.record.as_dict(), table[k]
        if rec["id"] != row["station_id"] or rec["trace_id"] != row["trace_id"]:
            fail(f"{stations_shp}: point {k} ids {rec['id']}/{rec['trace_id']} vs table {row}")
        if rec["st_index"] != int(row["station_index"]):
            fail(f"{stations_shp}: point {k} st_index {rec['st_index']}")
        if rec["dip"] != props[k][col["given_dip"]] or rec["dip_dir"] != props[k][col["given_dip_azimuth"]]:
            fail(f"{stations_shp}: point {k} dip {rec['dip']}/{rec['dip_dir']} vs the VSet's given values")
        for name, value in row.items():
            short = name[:10]
            if short in rec and name not in ("id", "station_id", "trace_id", "trace_index", "station_index"):
                got = rec[short]
                same = str(got) == value or (value != "" and isinstance(got, (int, float)) and float(value) == got)
                if not same and not (value == "" and got is None):
                    fail(f"{stations_shp}: point {k} field {short} = {got!r}, table {value!r}")
    print(f"check_shp: OK ({len(parts)} traces, {len(pts)} stations)")


if __name__ == "__main__":
    main()
