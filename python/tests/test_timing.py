"""The cost of calling from Python: the drape of 1e6 vertices from NumPy within 1.2x the
Rust call alone. Meaningful on a release build only, so marked slow:

    MATURIN_PEP517_ARGS="--profile release" pip install ./python
    pytest python/tests -m slow -s
"""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))


@pytest.mark.slow
def test_drape_1e6_from_numpy_within_1_2x_rust():
    import bench_drape

    r = bench_drape.main(repeats=7)
    assert r["ratio"] <= 1.2, f"Python {r['python_s']:.4f} s vs Rust {r['rust_s']:.4f} s: ratio {r['ratio']:.3f}"
