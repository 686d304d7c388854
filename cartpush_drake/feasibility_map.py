"""Reading the feasibility map: the largest load the robot carries at a floor,
an incline and a step length, from a ``feasibility.json`` (written by
:func:`cartpush_drake.feasibility.run`).

Pure look-ups on the table (no simulation), so the robot's side (the gait
adapter) may use them below the sweep and study layers.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

DEFAULT_TABLE = "feasibility.json"


def load_table(path: str | Path | None = None) -> dict:
    """A ``feasibility.json`` (default: the one bundled with the package)."""
    from cartpush_drake import DIAGRAMS_DIR

    p = Path(path) if path is not None else Path(DIAGRAMS_DIR) / DEFAULT_TABLE
    return json.loads(p.read_text())


def neighbours(axis: list[float], x: float) -> list[float]:
    """The grid values of a sorted ``axis`` that enclose ``x``: ``[x]`` on a
    grid value (1e-12 tolerance), else the two around it."""
    for v in axis:
        if abs(v - x) <= 1e-12:
            return [v]
    j = int(np.searchsorted(axis, x))
    return [axis[j - 1], axis[j]]


def max_load(c_rr: float, slope_deg: float, step_length: float, table=None) -> float:
    """The largest load [kg] the map promises at a floor ``c_rr`` [-], an
    incline ``slope_deg`` [deg] and a step length ``step_length`` [m], from
    ``table`` (a ``feasibility.json`` path or its content; default: the
    bundled map).

    Conservative: the smallest ``max_load_kg`` of the grid cells at the corners
    of the grid box that encloses the point (on a grid value, that value alone
    along the axis: at a grid point, the cell's own verdict), so it never
    promises more than a measured neighbour. A capped cell counts as its
    verdict, a lower bound: the result equals the grid's top load only when
    every corner is capped, and then means "at least that".

    Raises:
        ValueError: a point outside the table's grid (one line naming the
            axis and its range), or a corner cell without a safe load.
    """
    t = table if isinstance(table, dict) else load_table(table)
    cells = {(c["c_rr"], c["slope_deg"], c["step_length_m"]): c["max_load_kg"]
             for c in t["cells"]}
    axes = [sorted({k[i] for k in cells}) for i in range(3)]
    point = (c_rr, slope_deg, step_length)
    corners = []
    for name, ax, x in zip(("c_rr", "slope_deg", "step_length"), axes, point, strict=True):
        if not (math.isfinite(x) and ax[0] - 1e-12 <= x <= ax[-1] + 1e-12):
            raise ValueError(f"{name} {x:g} is outside the table ({ax[0]:g} to {ax[-1]:g})")
        corners.append(neighbours(ax, min(max(x, ax[0]), ax[-1])))
    best = math.inf
    for a in corners[0]:
        for b in corners[1]:
            for c in corners[2]:
                if (a, b, c) not in cells:
                    raise ValueError(f"the table has no cell c_rr {a:g}, slope {b:g}°, "
                                     f"step {c:g} m")
                v = cells[(a, b, c)]
                if v is None:
                    raise ValueError(f"no safe load in the table's cell c_rr {a:g}, "
                                     f"slope {b:g}°, step {c:g} m")
                best = min(best, v)
    return float(best)
