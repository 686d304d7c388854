"""The support polygon of the measured soles and the ZMP's margin inside it."""

import numpy as np

from cartpush_drake.gait import FootstepPlan
from cartpush_drake.robots.nao import sole_corners

#: The support-polygon margin ignores the first second (the settle) [s] and
#: averages the measured ZMP over this many control ticks (sensor noise).
MARGIN_SETTLE_S = 1.0
MARGIN_SMOOTH_TICKS = 5


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (monotone chain) of 2-D points (n, 2), counter-clockwise."""
    pts = sorted(map(tuple, points))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def polygon_margin(point, polygon: np.ndarray) -> float:
    """Signed distance of ``point`` (x, y) inside the convex, counter-clockwise
    ``polygon`` (n, 2) to its nearest edge line [m]: positive inside, negative
    outside (outside, a lower bound of the distance's magnitude)."""
    a = polygon
    b = np.roll(polygon, -1, axis=0)
    e = b - a
    n = np.stack([-e[:, 1], e[:, 0]], axis=1) / np.linalg.norm(e, axis=1)[:, None]
    return float(np.min(np.sum((np.asarray(point)[None, :] - a) * n, axis=1)))


def support_margin(t, zmp, feet, plan: FootstepPlan, t_end: float | None = None
                   ) -> tuple[float | None, float | None]:
    """The smallest margin of the measured ZMP inside the support polygon.

    The polygon is the stance sole in single support and the convex hull of
    both soles in double support (phases from the plan), at the soles' true
    positions ``feet`` (6, K: left then right sole origin, x y z) [m]; the ZMP
    (2, K) [m] is averaged over :data:`MARGIN_SMOOTH_TICKS` ticks, the first
    :data:`MARGIN_SETTLE_S` are skipped, and so is everything after
    ``t_end`` (a fall).

    Returns:
        ``(margin [m], time [s])`` of the minimum, or ``(None, None)``.
    """
    k = MARGIN_SMOOTH_TICKS
    kernel = np.ones(k) / k
    zx = np.convolve(zmp[0], kernel, mode="same")
    zy = np.convolve(zmp[1], kernel, mode="same")
    best, when = None, None
    for i in range(k, len(t) - k):
        ti = float(t[i])
        if ti < MARGIN_SETTLE_S or (t_end is not None and ti > t_end):
            continue
        phase, _ = plan.support_phase(ti)
        soles = [sole_corners(feet[0:3, i], "L")] if phase == "L" else \
            [sole_corners(feet[3:6, i], "R")] if phase == "R" else \
            [sole_corners(feet[0:3, i], "L"), sole_corners(feet[3:6, i], "R")]
        poly = convex_hull(np.concatenate(soles))
        m = polygon_margin((zx[i], zy[i]), poly)
        if best is None or m < best:
            best, when = m, ti
    return best, when
