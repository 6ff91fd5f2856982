"""georibbon.curve equals `georibbon curve`; georibbon.gocad reads what the CLI reads and
writes what it writes."""

import numpy as np
import pandas as pd
import pytest

import georibbon

NODES = np.array([[0.0, 0.0, 0.0], [10.0, 4.0, 1.0], [20.0, 3.0, 5.0], [27.0, 12.0, 2.0],
                  [35.0, 15.0, -1.0], [50.0, 11.0, 0.5]])


@pytest.mark.parametrize("kind,flags,kw", [
    ("c2", [], {}),
    ("c2", ["--param", "centripetal", "--ends", "natural"], dict(param="centripetal", ends="natural")),
    ("bezier", [], {}),
    ("g2", ["--tension", "2.5"], dict(tension=2.5)),
    ("c1", ["--tangents", "catmull-rom", "--bias", "0.3"], dict(tangents="catmull-rom", bias=0.3)),
])
@pytest.mark.parametrize("by_arc_length", [False, True])
def test_samples_equal_cli(cli, tmp_path, kind, flags, kw, by_arc_length):
    nodes = tmp_path / "nodes.csv"
    pd.DataFrame(NODES, columns=["x", "y", "z"]).to_csv(nodes, index=False)
    out = tmp_path / "s.csv"
    extra = ["--by-arc-length"] if by_arc_length else []
    cli("curve", "-i", nodes, "--kind", kind, *flags, "--samples", "37", *extra, "-o", out, "--quiet")
    want = pd.read_csv(out, float_precision="round_trip")
    c = georibbon.curve(NODES, kind, **kw)
    t, pts = c.sample(37, by_arc_length=by_arc_length)
    assert np.array_equal(t, want["t"].to_numpy()), (kind, flags)
    assert np.array_equal(pts, want[["x", "y", "z"]].to_numpy()), (kind, flags)
    # eval at the sample parameters gives the same points.
    assert np.array_equal(c.eval(t), pts)


def test_interpolating_curve_passes_nodes_and_nurbs_agrees():
    c = georibbon.curve(NODES, "c2")
    t0, t1 = c.domain
    # chord parameterization: the knots are the cumulative chord lengths.
    chords = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(NODES, axis=0), axis=1))])
    assert t1 - t0 == pytest.approx(chords[-1], rel=1e-12)
    for tk, p in zip(chords + t0, NODES):
        assert np.linalg.norm(c.eval(tk) - p) < 1e-9, (tk, p)
    n = c.to_nurbs()
    assert n["degree"] == 3 and len(n["knots"]) == len(n["control_points"]) + 4
    # Arc length: at least the chord polygon, at most the control polygon.
    L = c.length()
    ctrl = n["control_points"]
    assert chords[-1] <= L <= np.linalg.norm(np.diff(ctrl, axis=0), axis=1).sum() + 1e-9


def test_gocad_read_write_roundtrip_real(real, tmp_path):
    g = real / "gocad" / "opengeode_geosciencesio"
    for name in ["ts-2props.ts", "closed_lines.pl", "points.vs"]:
        objs = georibbon.gocad.read(g / name)
        assert objs, name
        out = tmp_path / name
        georibbon.gocad.write(out, objs)
        again = georibbon.gocad.read(out)
        assert len(again) == len(objs)
        for a, b in zip(objs, again):
            assert a.kind == b.kind and a.name == b.name
            assert np.array_equal(a.vertices, b.vertices), name
            for k in a.properties:
                assert np.array_equal(a.properties[k], b.properties[k]), (name, k)
    (ts,) = georibbon.gocad.read(g / "ts-2props.ts")
    assert ts.kind == "TSurf" and ts.vertices.shape == (4, 3) and ts.triangles.shape == (2, 3)
    (vs,) = georibbon.gocad.read(g / "points.vs")
    assert vs.properties["normal"].shape == (6, 3)
    (pl,) = georibbon.gocad.read(g / "closed_lines.pl")
    assert pl.kind == "PLine" and len(pl.vertices) > 1000 and len(pl.segments) > 1000


def test_mesh_to_pyvista():
    pv = pytest.importorskip("pyvista")
    m = georibbon.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 1]], [[0, 1, 2]], {"z": [0.0, 0.0, 1.0]}, "t")
    poly = m.to_pyvista()
    assert poly.n_points == 3 and poly.n_cells == 1
    assert np.array_equal(poly.point_data["z"], [0.0, 0.0, 1.0])
