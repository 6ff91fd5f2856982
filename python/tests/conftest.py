"""Shared fixtures: the repository, the demo and real data, and the georibbon CLI
binary the results are compared with."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "testdata" / "demo"
REAL = (ROOT / ".." / "shared" / "realdata").resolve()
if not REAL.is_dir():
    REAL = Path("/work/shared/realdata")


def _cli() -> Path:
    exe = os.environ.get("GEORIBBON_CLI")
    if exe:
        return Path(exe)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    p = target / "debug" / "georibbon"
    if not p.exists():
        subprocess.run(["cargo", "build", "--bin", "georibbon"], cwd=ROOT, check=True)
    return p


@pytest.fixture(scope="session")
def cli():
    """Run the georibbon binary; returns the CompletedProcess (never raises)."""
    exe = _cli()

    def run(*args, check=True):
        r = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, cwd=ROOT)
        if check and r.returncode != 0:
            raise AssertionError(f"georibbon {' '.join(map(str, args))} failed: {r.stderr}")
        return r

    return run


def cli_error(r) -> str:
    """The message of a failed CLI run (its stderr line after 'error: ')."""
    assert r.returncode == 2, f"exit {r.returncode}: {r.stderr}"
    lines = [l for l in r.stderr.splitlines() if l.startswith("error: ")]
    assert len(lines) == 1, r.stderr
    return lines[0][len("error: "):]


@pytest.fixture(scope="session")
def demo():
    return DEMO


@pytest.fixture(scope="session")
def real():
    assert REAL.is_dir(), f"the real data folder {REAL} is missing (../shared/realdata)"
    return REAL


def pline_parts(mesh):
    """The vertex arrays of a PLine read back, one per ILINE part (parts are runs of
    vertices joined by consecutive segments)."""
    import numpy as np

    v = mesh.vertices
    seg = set(map(tuple, mesh.segments.tolist()))
    parts, start = [], 0
    for i in range(len(v) - 1):
        if (i, i + 1) not in seg:
            parts.append(v[start : i + 1])
            start = i + 1
    parts.append(v[start:])
    return parts
