"""Open every file georibbon writes in independent readers and compare their counts
with the counts our own reader saw (the manifest written by tests/interop_outputs.rs).

Run (from the repository root):

    GEORIBBON_INTEROP_OUT=target/interop cargo test --test interop_outputs
    target/interop-venv/bin/python -m pytest tests/interop -q

`.ci/run` does both, in a virtual environment made from tests/interop/requirements.txt.
"""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = pathlib.Path(os.environ.get("GEORIBBON_INTEROP_OUT", ROOT / "target" / "interop"))
if not OUT.is_absolute():
    OUT = ROOT / OUT


def _manifest():
    path = OUT / "manifest.json"
    if not path.is_file():
        raise RuntimeError(
            f"{path} is missing: run `GEORIBBON_INTEROP_OUT={OUT} cargo test --test "
            "interop_outputs` first"
        )
    return json.loads(path.read_text())["files"]


FILES = _manifest()


def _ids(fmt):
    return [f for f in FILES if f["format"] == fmt]


def test_manifest_covers_every_format():
    formats = {f["format"] for f in FILES}
    assert formats >= {"gocad", "obj", "vtk", "vtp", "ply", "dxf", "glb", "shp"}, formats
    kinds = {f["kind"] for f in FILES if f["format"] == "gocad"}
    assert kinds >= {"vset", "pline", "tsurf"}, kinds
    assert any(f["depth"] for f in FILES if f["format"] == "gocad"), "a ZPOSITIVE Depth file"
    assert any(f["properties"] for f in FILES if f["format"] == "gocad"), "files with properties"
    assert any(
        not f["properties"] for f in FILES if f["format"] == "gocad"
    ), "files without properties"


# --- GOCAD in OpenGeode-GeosciencesIO -------------------------------------------------

_og = None


def opengeode():
    global _og
    if _og is None:
        import opengeode
        import opengeode_geosciencesio

        opengeode_geosciencesio.OpenGeodeGeosciencesIOMeshLibrary.initialize()
        _og = opengeode
    return _og


@pytest.mark.parametrize("f", _ids("gocad"), ids=lambda f: f["path"])
def test_gocad_opens_in_opengeode(f):
    og = opengeode()
    path = str(OUT / f["path"])
    if f["kind"] == "tsurf":
        s = og.load_triangulated_surface3D(path)
        assert (s.nb_vertices(), s.nb_polygons()) == (f["points"], f["triangles"]), f
    elif f["kind"] == "pline":
        c = og.load_edged_curve3D(path)
        assert (c.nb_vertices(), c.nb_edges()) == (f["points"], f["segments"]), f
    elif f["kind"] == "vset":
        p = og.load_point_set3D(path)
        assert p.nb_vertices() == f["points"], f
    else:
        pytest.fail(f"no OpenGeode loader for kind {f['kind']}: {f}")


def _carried():
    return [f for f in _ids("gocad") if f.get("property_checks")]


def test_manifest_has_carried_properties():
    assert _carried(), "the carried-ribbons file (tests/interop_outputs.rs carried_ribbons)"


@pytest.mark.parametrize("f", _carried(), ids=lambda f: f["path"])
def test_carried_properties_open_in_opengeode(f):
    """Carried station fields, the ESIZES 3 lineation and their no-data values, as
    OpenGeode-GeosciencesIO reads them: the right names, element sizes, and as many
    no-data vertices in the first object as our reader counted."""
    og = opengeode()
    s = og.load_triangulated_surface3D(str(OUT / f["path"]))
    m = s.vertex_attribute_manager()
    by_name = {}
    for u in m.attribute_ids():
        g = m.find_generic_attribute(u)
        by_name.setdefault(g.name(), []).append((u, g))
    for c in f["property_checks"]:
        assert c["name"] in by_name, (c, sorted(by_name))
        u, g = by_name[c["name"]][0]
        assert g.nb_items() == c["esize"], (c, g.nb_items())
        if c["esize"] == 1:
            a = m.find_read_only_attribute_double(u)
            first = [a.value(i) for i in range(f["first_points"])]
        else:
            a = m.find_read_only_attribute_arraydouble3(u)
            first = [a.value(i)[0] for i in range(f["first_points"])]
        missing = sum(1 for v in first if v == c["no_data"])
        assert missing == c["no_data_vertices"], (c, missing)
    assert f["header"], "trace fields in the header"


# --- legacy VTK and VTK XML in VTK itself, and meshio --------------------------------


def _vtk_counts(data):
    """points, vertex ids in VERTS, segments in LINES, POLYS (all triangles)."""
    verts = data.GetVerts()
    lines = data.GetLines()
    polys = data.GetPolys()

    def cell_sizes(cells):
        offsets = [cells.GetOffsetsArray().GetValue(i) for i in range(cells.GetNumberOfOffsets())]
        return [b - a for a, b in zip(offsets, offsets[1:])]

    vert_ids = sum(cell_sizes(verts))
    segments = sum(n - 1 for n in cell_sizes(lines))
    tri_sizes = cell_sizes(polys)
    assert all(n == 3 for n in tri_sizes), "every polygon a triangle"
    return data.GetNumberOfPoints(), vert_ids, segments, len(tri_sizes)


def _expected_vtk(f):
    return f["points"], f["vset_points"], f["segments"], f["triangles"]


@pytest.mark.parametrize("f", _ids("vtk"), ids=lambda f: f["path"])
def test_vtk_legacy_opens_in_vtk(f):
    import vtk

    r = vtk.vtkPolyDataReader()
    r.SetFileName(str(OUT / f["path"]))
    r.ReadAllScalarsOn()
    r.ReadAllVectorsOn()
    r.ReadAllFieldsOn()
    r.Update()
    assert r.GetErrorCode() == 0, f
    assert _vtk_counts(r.GetOutput()) == _expected_vtk(f), f
    data = r.GetOutput().GetPointData()
    names = {data.GetArrayName(i) for i in range(data.GetNumberOfArrays())}
    for name in f["shared_properties"]:
        array = data.GetArray(name.strip().replace(" ", "_"))
        assert array is not None, (name, names, f)
        assert array.GetNumberOfTuples() == f["points"], (name, f)


@pytest.mark.parametrize("f", _ids("vtp"), ids=lambda f: f["path"])
def test_vtp_opens_in_vtk(f):
    import vtk

    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(OUT / f["path"]))
    r.Update()
    assert r.GetErrorCode() == 0, f
    assert _vtk_counts(r.GetOutput()) == _expected_vtk(f), f
    data = r.GetOutput().GetPointData()
    names = {data.GetArrayName(i) for i in range(data.GetNumberOfArrays())}
    assert set(f["properties"]) <= names, (names, f)


# meshio reads OBJ and PLY meshes; it reads neither legacy-VTK POLYDATA nor .vtp, and
# refuses PLY `edge` elements (its own limits), so it checks the files it can read.
@pytest.mark.parametrize(
    "f",
    _ids("obj")
    + [f for f in _ids("ply") if f["triangles"] and not f["segments"]],
    ids=lambda f: f["path"],
)
def test_meshes_open_in_meshio(f):
    import meshio

    m = meshio.read(str(OUT / f["path"]))
    cells = {}
    for block in m.cells:
        cells[block.type] = cells.get(block.type, 0) + len(block.data)
    assert len(m.points) == f["points"], f
    assert cells.get("triangle", 0) == f["triangles"], (cells, f)


# --- OBJ in trimesh and meshio --------------------------------------------------------


@pytest.mark.parametrize("f", _ids("obj"), ids=lambda f: f["path"])
def test_obj_opens_in_trimesh(f):
    import trimesh

    path = str(OUT / f["path"])
    if f["triangles"] == 0:
        # Without faces trimesh loads an OBJ's vertices as a point cloud.
        cloud = trimesh.load(path, process=False)
        assert len(cloud.vertices) == f["points"], f
        return
    mesh = trimesh.load(path, force="mesh", process=False)
    assert len(mesh.faces) == f["triangles"], f
    assert len(mesh.vertices) <= f["points"], f


# --- PLY in plyfile and trimesh -------------------------------------------------------


@pytest.mark.parametrize("f", _ids("ply"), ids=lambda f: f["path"])
def test_ply_opens_in_plyfile(f):
    from plyfile import PlyData

    ply = PlyData.read(str(OUT / f["path"]))
    elements = {e.name: e.count for e in ply.elements}
    assert elements.get("vertex", 0) == f["points"], (elements, f)
    assert elements.get("face", 0) == f["triangles"], (elements, f)
    assert elements.get("edge", 0) == f["segments"], (elements, f)
    if f["triangles"]:
        faces = ply["face"].data
        name = faces.dtype.names[0]
        assert all(len(c) == 3 for c in faces[name]), f


@pytest.mark.parametrize(
    "f", [f for f in _ids("ply") if f["triangles"]], ids=lambda f: f["path"]
)
def test_ply_opens_in_trimesh(f):
    import trimesh

    mesh = trimesh.load(str(OUT / f["path"]), process=False)
    assert len(mesh.faces) == f["triangles"], f
    assert len(mesh.vertices) == f["points"], f


# --- DXF in ezdxf ---------------------------------------------------------------------


@pytest.mark.parametrize("f", _ids("dxf"), ids=lambda f: f["path"])
def test_dxf_opens_in_ezdxf(f):
    import ezdxf

    doc = ezdxf.readfile(str(OUT / f["path"]))
    auditor = doc.audit()
    assert len(auditor.errors) == 0, [str(e) for e in auditor.errors]
    msp = doc.modelspace()
    faces = len(msp.query("3DFACE"))
    points = len(msp.query("POINT"))
    segments = 0
    line_points = 0
    for pl in msp.query("POLYLINE"):
        n = len(pl.vertices)
        line_points += n
        segments += n if pl.is_closed else n - 1
    assert faces == f["triangles"], f
    assert points == f["vset_points"], f
    assert segments == f["segments"], f


# --- Shapefiles in pyshp --------------------------------------------------------------


@pytest.mark.parametrize("f", _ids("shp"), ids=lambda f: f["path"])
def test_shapefile_opens_in_pyshp(f):
    import shapefile

    with shapefile.Reader(str(OUT / f["path"])) as r:
        assert len(r) == f["records"], f
        shapes = r.shapes()
        assert sum(len(s.points) for s in shapes) == f["points"], f
        assert len(r.records()) == f["records"], f
        if f["kind"] == "polylinez":
            assert r.shapeType == shapefile.POLYLINEZ, r.shapeTypeName
        elif f["kind"] == "pointz":
            assert r.shapeType == shapefile.POINTZ, r.shapeTypeName
        if f["kind"].endswith("z"):
            assert all(len(s.z) == len(s.points) for s in shapes), "z for every vertex"


# --- glTF in trimesh and the Khronos glTF validator -----------------------------------


@pytest.mark.parametrize("f", _ids("glb"), ids=lambda f: f["path"])
def test_glb_opens_in_trimesh(f):
    import numpy as np
    import trimesh

    scene = trimesh.load(str(OUT / f["path"]))
    vertices = faces = 0
    for name, geom in scene.geometry.items():
        vertices += len(geom.vertices)
        if hasattr(geom, "faces"):
            faces += len(geom.faces)
    assert vertices == f["points"], f
    assert faces == f["triangles"], f
    # Positions: float32 about the origin, in glTF's y-up axes; back in east, north, up
    # they match the manifest's extent to float32 resolution.
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for node in scene.graph.nodes_geometry:
        transform, gname = scene.graph[node]
        pts = trimesh.transform_points(scene.geometry[gname].vertices, transform)
        enu = np.column_stack([pts[:, 0], -pts[:, 2], pts[:, 1]])
        lo = np.minimum(lo, enu.min(axis=0))
        hi = np.maximum(hi, enu.max(axis=0))
    span = max(np.max(np.abs(np.array(f["extent"][1]) - np.array(f["extent"][0]))), 1.0)
    tol = span * 2.0**-22 + 1e-6
    assert np.allclose(lo, f["extent"][0], atol=tol, rtol=0), (lo, f["extent"], tol)
    assert np.allclose(hi, f["extent"][1], atol=tol, rtol=0), (hi, f["extent"], tol)


NODE_VALIDATOR = pathlib.Path(
    os.environ.get("GEORIBBON_GLTF_VALIDATOR", ROOT / "target" / "interop-node")
)


@pytest.mark.parametrize("f", _ids("glb"), ids=lambda f: f["path"])
def test_glb_passes_the_khronos_validator(f):
    script = pathlib.Path(__file__).with_name("validate_gltf.js")
    env = dict(os.environ, NODE_PATH=str(NODE_VALIDATOR / "node_modules"))
    r = subprocess.run(
        ["node", str(script), str(OUT / f["path"])],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    report = json.loads(r.stdout)
    assert report["errors"] == 0 and report["warnings"] == 0, report


# --- IGES entity 128 in pyiges --------------------------------------------------------


@pytest.mark.parametrize("f", _ids("iges"), ids=lambda f: f["path"])
def test_iges_surface_in_pyiges(f):
    import numpy as np
    import pyiges

    iges = pyiges.read(str(OUT / f["path"]))
    surfaces = iges.bspline_surfaces()
    assert len(surfaces) == 1, f"{f['path']}: {len(surfaces)} surfaces"
    s = surfaces[0]
    assert (s.k1 + 1, s.k2 + 1) == (f["count_u"], f["count_v"])
    assert (s.m1, s.m2) == (f["degree_u"], f["degree_v"])
    # PROP3: 1 polynomial, 0 rational.
    assert s.flag3 == (not f["rational"])
    # The same numbers, exactly: IGES reals are written as shortest round-trip decimals.
    assert np.array_equal(s.knot1, np.array(f["knots_u"])), (s.knot1, f["knots_u"])
    assert np.array_equal(s.knot2, np.array(f["knots_v"])), (s.knot2, f["knots_v"])
    assert np.array_equal(s.weights, np.array(f["weights"]))
    assert np.array_equal(s.control_points(), np.array(f["control_points"]))
