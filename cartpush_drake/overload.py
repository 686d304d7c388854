"""Overload: a load the robot cannot push, told from the cart's own motion."""

from __future__ import annotations

import numpy as np

from cartpush_drake.gait import FootstepPlan

#: The cart "does not move" when, after the load, it rolls less than this
#: share of the distance the plan walks over the same time ...
STALL_SHARE = 0.5
#: ... judged over at least this long a time [s], from this long after the
#: load on (the load's own arrival jolts the cart) [s].
STALL_MIN_WINDOW_S = 1.0
STALL_SETTLE_S = 0.5


def cart_progress(t: np.ndarray, cart_x: np.ndarray, plan: FootstepPlan,
                  t_from: float) -> dict:
    """How far the cart rolled from ``t_from`` + :data:`STALL_SETTLE_S` to the
    end of the run (or the fall) against how far the plan walks in that time (the mean of the two
    planned feet's x) [m], and whether it stalled (``cart_stalled``: it rolled
    less than :data:`STALL_SHARE` of the plan over at least
    :data:`STALL_MIN_WINDOW_S`; None when the window is shorter).

    ``cart_x`` is the cart's true position (ground truth, for evaluation only).
    """
    t = np.asarray(t, float)
    t_from = t_from + STALL_SETTLE_S
    sel = t >= t_from
    if not np.any(sel) or t[-1] - t_from < STALL_MIN_WINDOW_S:
        return {"cart_distance_after_load_m": None, "planned_distance_after_load_m": None,
                "cart_stalled": None}
    i0 = int(np.argmax(sel))

    def walk(ti):
        f = plan.feet_positions(float(ti))
        return 0.5 * (f["L"][0] + f["R"][0])

    cart = float(cart_x[-1] - cart_x[i0])
    planned = float(walk(t[-1]) - walk(t[i0]))
    stalled = bool(planned > 0.0 and cart < STALL_SHARE * planned)
    return {"cart_distance_after_load_m": cart, "planned_distance_after_load_m": planned,
            "cart_stalled": stalled}
