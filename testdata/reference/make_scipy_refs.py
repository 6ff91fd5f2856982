#!/usr/bin/env python3
"""Generate the SciPy reference numbers for georibbon's C2 spline tests.

Writes scipy_c2_refs.json next to this script. Each case is a 3D node set (fixed seeds),
its chord-length knots t (t0 = 0, t_{i+1} - t_i = |P_{i+1} - P_i|), and, for each
boundary condition (not-a-knot, natural, clamped with given end tangents; periodic
for closed cases), the values and first/second derivatives at a set of evaluation
parameters (inside the domain and slightly outside it, where CubicSpline extrapolates)
from scipy.interpolate.CubicSpline, plus make_interp_spline values (same spline).

Regenerate (needs numpy + scipy):  python3 testdata/reference/make_scipy_refs.py
"""
import json
import os

import numpy as np
import scipy
from scipy.interpolate import CubicSpline, make_interp_spline


def chord_knots(p):
    d = np.linalg.norm(np.diff(p, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(d)])


def walk(rng, n, step, scale):
    return np.cumsum(rng.normal(0.0, step, size=(n, 3)), axis=0) * scale


def cases():
    out = []
    rng = np.random.default_rng(20261213)
    specs = [
        ("two_nodes", 2, 1.0, 1.0),
        ("three_nodes", 3, 1.0, 1.0),
        ("four_nodes", 4, 1.0, 1.0),
        ("five_nodes", 5, 2.0, 1.0),
        ("walk_12", 12, 1.0, 10.0),
        ("walk_40_utm", 40, 1.0, 50.0),
        ("walk_200", 200, 1.0, 1.0),
    ]
    for name, n, step, scale in specs:
        p = walk(rng, n, step, scale)
        if name == "walk_40_utm":
            p += np.array([512345.0, 6543210.0, 300.0])  # UTM-sized coordinates
        out.append((name, p, False))
    # Uneven spacing: clustered nodes and long gaps.
    p = np.array([[0, 0, 0], [0.1, 0.05, 0], [0.2, 0.0, 0.02], [5, 1, 0.5], [5.3, 1.2, 0.4], [12, -3, 2], [12.5, -3.1, 2.2]], float)
    out.append(("uneven", p, False))
    # Closed curves (periodic): nodes on a wobbly loop; the last node is not repeated here.
    for name, n in [("closed_5", 5), ("closed_17", 17)]:
        a = np.linspace(0, 2 * np.pi, n, endpoint=False) + rng.uniform(-0.1, 0.1, n)
        r = 10 + rng.uniform(-2, 2, n)
        p = np.stack([r * np.cos(a), r * np.sin(a), rng.uniform(-1, 1, n)], axis=1)
        out.append((name, p, True))
    return out


def main():
    refs = {"scipy_version": scipy.__version__, "numpy_version": np.__version__, "cases": []}
    for name, p, closed in cases():
        pts = np.vstack([p, p[:1]]) if closed else p
        t = chord_knots(pts)
        a, b = t[0], t[-1]
        ev = np.concatenate([np.linspace(a, b, 37), t, [a - 0.05 * (b - a), b + 0.05 * (b - a)]])
        case = {"name": name, "closed": closed, "points": p.tolist(), "t": t.tolist(), "eval_t": ev.tolist(), "bc": {}}
        bcs = ["periodic"] if closed else ["not-a-knot", "natural", "clamped"]
        # Clamped end tangents (dP/dt): fixed, non-trivial vectors.
        clamp = (np.array([0.6, -0.8, 0.1]), np.array([-0.3, 0.2, 0.9]))
        for bc in bcs:
            if bc == "clamped":
                cs = CubicSpline(t, pts, bc_type=((1, clamp[0]), (1, clamp[1])))
            else:
                cs = CubicSpline(t, pts, bc_type=bc)
            entry = {
                "value": cs(ev).tolist(),
                "d1": cs(ev, 1).tolist(),
                "d2": cs(ev, 2).tolist(),
            }
            if bc == "clamped":
                entry["start_tangent"] = clamp[0].tolist()
                entry["end_tangent"] = clamp[1].tolist()
            ins = ev[(ev >= a) & (ev <= b)]
            if bc != "clamped" and (len(t) >= 4 or bc == "natural" or len(t) == 2):
                try:
                    spl = make_interp_spline(t, pts, k=3, bc_type=None if bc == "not-a-knot" else bc)
                    entry["make_interp_spline_t"] = ins.tolist()
                    entry["make_interp_spline_value"] = spl(ins).tolist()
                except ValueError:
                    pass
            case["bc"][bc] = entry
        refs["cases"].append(case)
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scipy_c2_refs.json")
    with open(path, "w") as f:
        json.dump(refs, f, indent=1)
        f.write("\n")
    print(f"wrote {path}: {len(refs['cases'])} cases")


if __name__ == "__main__":
    main()
