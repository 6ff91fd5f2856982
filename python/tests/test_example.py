"""The notebook-style example runs from start to end and writes its GOCAD files."""

import subprocess
import sys
from pathlib import Path

import georibbon

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "map_to_meshes.py"


def test_example_script_runs(tmp_path):
    r = subprocess.run([sys.executable, str(EXAMPLE), str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    ribbons = georibbon.gocad.read(tmp_path / "ribbons.ts")
    (surface,) = georibbon.gocad.read(tmp_path / "surface.ts")
    assert len(ribbons) >= 3 and all(len(m.triangles) > 0 for m in ribbons)
    assert surface.kind == "TSurf" and len(surface.triangles) > 100
