"""Curves: Bézier, rational Bézier, C1, C2, rational C2 and G2 splines through nodes."""

from __future__ import annotations

from typing import Optional, Sequence, Tuple

import numpy as np

from . import _georibbon
from ._georibbon import InputError


class Curve:
    """A fitted curve (see :func:`georibbon.curve`)."""

    __slots__ = ("_c", "kind")

    def __init__(self, core, kind: str) -> None:
        self._c = core
        self.kind = kind

    @property
    def domain(self) -> Tuple[float, float]:
        """The parameter range ``(t0, t1)`` (a spline's are its knots, rarely [0, 1])."""
        return self._c.domain()

    @property
    def closed(self) -> bool:
        """Whether the curve is closed."""
        return self._c.is_closed()

    def eval(self, t):
        """The point at parameter ``t`` (a (3,) array), or at each of an array of
        parameters (an (n, 3) array)."""
        a = np.asarray(t, dtype=np.float64)
        pts = self._c.eval_many(np.ascontiguousarray(a.ravel()))
        return pts[0] if a.ndim == 0 else pts.reshape(a.shape + (3,))

    __call__ = eval

    def derivative(self, t, order: int = 1):
        """The ``order``-th derivative at ``t`` (scalar or array)."""
        a = np.asarray(t, dtype=np.float64)
        d = self._c.derivative_many(np.ascontiguousarray(a.ravel()), int(order))
        return d[0] if a.ndim == 0 else d.reshape(a.shape + (3,))

    def sample(self, n: Optional[int] = None, *, by_arc_length: bool = False, tolerance: Optional[float] = None):
        """Samples as ``georibbon curve --samples n [--by-arc-length]`` or
        ``--tolerance T`` take them: ``(t, points)``, a (k,) and a (k, 3) array."""
        t, pts = self._c.sample(n, by_arc_length, tolerance)
        return np.asarray(t), pts

    def length(self, accuracy: float = 1e-9) -> float:
        """The arc length over the whole domain, to ``accuracy``."""
        return self._c.length(accuracy)

    def intermediate_nodes(self) -> np.ndarray:
        """The intermediate (phantom) Bézier nodes, (m, 3)."""
        return self._c.intermediate_nodes()

    def to_nurbs(self) -> dict:
        """The exact NURBS: ``degree``, ``knots``, ``control_points`` (m, 3),
        ``weights`` (m,)."""
        degree, knots, ctrl, weights = self._c.to_nurbs()
        return {"degree": degree, "knots": np.asarray(knots), "control_points": ctrl, "weights": np.asarray(weights)}

    def __repr__(self) -> str:
        return f"<georibbon.Curve {self.kind} domain={self.domain}{' closed' if self.closed else ''}>"


def curve(
    nodes,
    kind: str = "c2",
    param: str = "chord",
    ends: str = "not-a-knot",
    *,
    closed: bool = False,
    weights=None,
    tension=None,
    bias=None,
    continuity=None,
    tangents: Optional[str] = None,
    tangent_scale: Optional[float] = None,
    start_tangent: Optional[Sequence[float]] = None,
    end_tangent: Optional[Sequence[float]] = None,
    merge_duplicates: Optional[float] = None,
) -> Curve:
    """Fit a curve through ``nodes`` ((n, 3), or (n, 2) with z = 0), as
    ``georibbon curve`` does.

    kind: ``"bezier"``, ``"rational-bezier"``, ``"c1"``, ``"c2"``, ``"rational-c2"``,
    ``"g2"``; param: ``"uniform"``, ``"chord"``, ``"centripetal"``, ``"foley"``; ends
    (c2, rational-c2, g2, open curves): ``"not-a-knot"``, ``"natural"``, ``"bessel"``,
    ``"clamped"`` (with ``start_tangent``, ``end_tangent``). ``weights`` (rational
    kinds), ``tension`` (c1: Kochanek–Bartels, g2: ν; a number or one per node),
    ``bias``, ``continuity``, ``tangents``, ``tangent_scale`` (c1).
    """
    pts = np.asarray(nodes, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise InputError(f"nodes: an (n, 3) array of x, y, z is needed, got shape {tuple(pts.shape)}")
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    opts = {"param": param}
    if kind in ("c2", "rational-c2", "g2") and not closed:
        opts["ends"] = ends
    elif ends != "not-a-knot":
        raise InputError(f"ends does not apply to a{' closed' if closed else ''} {kind} curve (--ends)")
    if tangents is not None:
        opts["tangents"] = tangents
    if tangent_scale is not None:
        opts["tangent_scale"] = repr(float(tangent_scale))
    if merge_duplicates is not None:
        opts["merge_duplicates"] = repr(float(merge_duplicates))

    def per_node(v, what):
        if v is None:
            return None
        a = np.asarray(v, dtype=np.float64)
        if a.ndim == 0:
            opts[what] = repr(float(a))
            return None
        return np.ascontiguousarray(a.ravel())

    t = per_node(tension, "tension")
    b = per_node(bias, "bias")
    c = per_node(continuity, "continuity")
    w = None if weights is None else np.ascontiguousarray(np.asarray(weights, dtype=np.float64).ravel())
    st = None if start_tangent is None else [float(x) for x in start_tangent]
    et = None if end_tangent is None else [float(x) for x in end_tangent]
    core = _georibbon.Curve(np.ascontiguousarray(pts), kind, closed, opts, w, t, b, c, st, et)
    return Curve(core, kind)
