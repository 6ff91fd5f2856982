"""Mesh: a GOCAD-like object (TSurf, PLine or VSet) as NumPy arrays."""

from __future__ import annotations

from typing import Dict, Optional

import numpy as np


class Mesh:
    """A triangulated surface (``kind="TSurf"``), a line set (``"PLine"``, with
    ``segments``) or a point set (``"VSet"``).

    Attributes
    ----------
    vertices : (n, 3) float64 array, x = east, y = north, z = up.
    triangles : (m, 3) int64 array of vertex indices (TSurf), else None.
    segments : (m, 2) int64 array of vertex indices (PLine), else None.
    properties : dict of name -> (n,) or (n, k) float64 array, one row per vertex.
    name : the object's name (GOCAD ``HEADER name``).
    kind : ``"TSurf"``, ``"PLine"`` or ``"VSet"``.
    """

    __slots__ = ("vertices", "triangles", "segments", "properties", "name", "kind")

    def __init__(
        self,
        vertices,
        triangles=None,
        properties: Optional[Dict[str, np.ndarray]] = None,
        name: str = "mesh",
        *,
        kind: Optional[str] = None,
        segments=None,
    ) -> None:
        self.vertices = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        self.triangles = None if triangles is None else np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
        self.segments = None if segments is None else np.asarray(segments, dtype=np.int64).reshape(-1, 2)
        self.properties = {k: np.asarray(v, dtype=np.float64) for k, v in (properties or {}).items()}
        self.name = str(name)
        if kind is None:
            kind = "TSurf" if self.triangles is not None else ("PLine" if self.segments is not None else "VSet")
        self.kind = kind

    @classmethod
    def _from_dict(cls, d: dict) -> "Mesh":
        props = {}
        for k, v in d["properties"].items():
            props[k] = v[:, 0] if v.ndim == 2 and v.shape[1] == 1 else v
        return cls(
            d["vertices"],
            d.get("triangles"),
            props,
            d["name"],
            kind=d["kind"],
            segments=d.get("segments"),
        )

    def _to_dict(self) -> dict:
        elements = self.triangles if self.kind == "TSurf" else (self.segments if self.kind == "PLine" else None)
        props = []
        for k, v in self.properties.items():
            a = np.asarray(v, dtype=np.float64)
            props.append((k, np.ascontiguousarray(a.reshape(len(a), -1))))
        return {
            "kind": self.kind,
            "name": self.name,
            "vertices": np.ascontiguousarray(self.vertices, dtype=np.float64),
            "elements": None if elements is None else np.ascontiguousarray(elements, dtype=np.int64),
            "properties": props,
        }

    def __repr__(self) -> str:
        extra = ""
        if self.triangles is not None:
            extra = f", {len(self.triangles)} triangles"
        elif self.segments is not None:
            extra = f", {len(self.segments)} segments"
        props = f", properties {sorted(self.properties)}" if self.properties else ""
        return f"<georibbon.Mesh {self.kind} {self.name!r}: {len(self.vertices)} vertices{extra}{props}>"

    def to_pyvista(self):
        """The object as a ``pyvista.PolyData`` (faces or lines), with every property as
        point data. Needs PyVista (``pip install pyvista``)."""
        try:
            import pyvista as pv
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Mesh.to_pyvista needs PyVista: pip install pyvista") from e
        if self.triangles is not None:
            faces = np.hstack([np.full((len(self.triangles), 1), 3, dtype=np.int64), self.triangles]).ravel()
            poly = pv.PolyData(self.vertices, faces=faces)
        elif self.segments is not None:
            lines = np.hstack([np.full((len(self.segments), 1), 2, dtype=np.int64), self.segments]).ravel()
            poly = pv.PolyData(self.vertices, lines=lines)
        else:
            poly = pv.PolyData(self.vertices)
        for k, v in self.properties.items():
            poly.point_data[k] = v
        return poly

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Mesh):
            return NotImplemented
        def same(a, b):
            return (a is None and b is None) or (a is not None and b is not None and np.array_equal(a, b))
        return (
            self.kind == other.kind
            and self.name == other.name
            and same(self.vertices, other.vertices)
            and same(self.triangles, other.triangles)
            and same(self.segments, other.segments)
            and self.properties.keys() == other.properties.keys()
            and all(np.array_equal(self.properties[k], other.properties[k], equal_nan=True) for k in self.properties)
        )

    __hash__ = None  # type: ignore[assignment]
