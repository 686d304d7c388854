"""Footstep plan, ZMP reference and swing-foot trajectories of a straight walk.

World frame: x forward, y left, z up, the soles start at x = 0, y = ±width/2.
Timeline: stand ``initial_stand`` s (≥ the preview horizon, so the controller
starts at rest), a double-support ramp of the
ZMP onto the right foot, then steps of ``step_period`` s (single support
``step_period − double_support``, then a linear double-support ramp of the ZMP
to the next stance foot), the last step closing the feet, then a final stand.
The first swing foot is the left one.
"""


import dataclasses as dc
import math

import numpy as np


@dc.dataclass
class WalkConfig:
    """Parameters of the straight walk.

    Args:
        step_period: duration of one step, single + double support [s].
        double_support: double-support duration within each step [s].
        step_length: forward advance of each footstep [m].
        foot_width: lateral distance between the ankles [m].
        n_steps: number of footsteps (0: as many as fill the simulation).
        initial_stand: standing time before the first ZMP shift [s].
        zmp_forward_offset: ZMP reference ahead of the ankle [m].
        foot_lift: swing-foot apex height [m].
    """

    step_period: float = 0.75  # [s]
    double_support: float = 0.15  # [s]
    step_length: float = 0.04  # [m]
    foot_width: float = 0.10  # [m]
    n_steps: int = 0
    initial_stand: float = 1.5  # [s]
    zmp_forward_offset: float = 0.0  # [m]
    foot_lift: float = 0.018  # [m]

    def validate(self) -> None:
        """Raise ValueError on a gait that cannot be planned."""
        if not 0 < self.double_support < self.step_period:
            raise ValueError("walk: need 0 < double_support < step_period")
        if not (self.step_length >= 0 and self.foot_width > 0 and self.initial_stand >= 0):
            raise ValueError("walk: step_length >= 0, foot_width > 0, initial_stand >= 0 needed")


@dc.dataclass(frozen=True)
class Footstep:
    """One footstep: the ``side`` foot ("L" or "R") lands at ``(x, y)`` at ``t_land``."""

    side: str
    x: float
    y: float
    t_lift: float  # [s] start of its swing
    t_land: float  # [s] end of its swing


def _smoothstep5(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


class FootstepPlan:
    """A straight walk: footsteps, ZMP reference and feet trajectories.

    Args:
        walk: the gait parameters.
        duration: the simulated time to cover [s]; with ``walk.n_steps = 0``
            the plan walks until at least ``duration`` + 2 s (so that the
            last measurement windows are during walking, not standing).
    """

    def __init__(self, walk: WalkConfig, duration: float):
        if walk.step_period <= walk.double_support or walk.double_support <= 0:
            raise ValueError("need 0 < double_support < step_period")
        self.walk = walk
        w = walk
        self.t_walk = w.initial_stand  # first ZMP ramp starts here
        self.t_first_step = self.t_walk + w.double_support  # first SS starts
        n = w.n_steps
        if n <= 0:
            n = max(2, int(math.ceil((duration + 2.0 - self.t_first_step) / w.step_period)))
        self.n_steps = n
        ss = w.step_period - w.double_support
        half = w.foot_width / 2.0
        feet = {"L": [0.0, half], "R": [0.0, -half]}
        self.footsteps: list[Footstep] = []
        # stance sequence: knots (t, stance side) for the ZMP reference
        for i in range(n):
            side = "L" if i % 2 == 0 else "R"
            other = "R" if side == "L" else "L"
            t0 = self.t_first_step + i * w.step_period
            last = i == n - 1
            # each footstep lands one step length ahead of the stance foot;
            # the last one closes the feet
            x_new = feet[other][0] + (0.0 if last else w.step_length)
            feet[side] = [x_new, feet[side][1]]
            self.footsteps.append(Footstep(side, x_new, feet[side][1], t0, t0 + ss))
        self.t_end_walk = self.t_first_step + n * w.step_period  # feet together
        self._build_zmp_knots()

    def _build_zmp_knots(self):
        w = self.walk
        off = w.zmp_forward_offset
        half = w.foot_width / 2.0
        ss = w.step_period - w.double_support
        t = [0.0, self.t_walk]
        x = [off, off]
        y = [0.0, 0.0]
        stance = ("R", 0.0, -half)  # first stance foot
        t.append(self.t_first_step)
        x.append(stance[1] + off)
        y.append(stance[2])
        for fs in self.footsteps:
            t_ss_end = fs.t_lift + ss
            t.append(t_ss_end)
            x.append(stance[1] + off)
            y.append(stance[2])
            stance = (fs.side, fs.x, fs.y)
            t_ds_end = t_ss_end + w.double_support
            last = fs is self.footsteps[-1]
            t.append(t_ds_end)
            if last:
                x.append(fs.x + off)
                y.append(0.0)
            else:
                x.append(fs.x + off)
                y.append(fs.y)
        self._zt = np.asarray(t)
        self._zx = np.asarray(x)
        self._zy = np.asarray(y)

    # ---- queries ------------------------------------------------------------
    def zmp_reference(self, t) -> np.ndarray:
        """ZMP reference at time(s) ``t`` [m], shape (..., 2); held after the end."""
        t = np.asarray(t, dtype=float)
        return np.stack(
            [np.interp(t, self._zt, self._zx), np.interp(t, self._zt, self._zy)], axis=-1
        )

    def sampled_reference(self, period: float, t_end: float) -> np.ndarray:
        """The reference sampled at ``k·period`` for ``0 ≤ k·period ≤ t_end`` (K, 2)."""
        k = np.arange(int(math.floor(t_end / period + 1e-9)) + 1)
        return self.zmp_reference(k * period)

    def step_boundaries(self) -> np.ndarray:
        """Times at which each step (single + double support) starts [s]."""
        return np.array([fs.t_lift for fs in self.footsteps] + [self.t_end_walk])

    def feet_positions(self, t: float) -> dict[str, np.ndarray]:
        """Sole positions (x, y, z) [m] of both feet at time ``t``, swing included."""
        w = self.walk
        half = w.foot_width / 2.0
        pos = {"L": np.array([0.0, half, 0.0]), "R": np.array([0.0, -half, 0.0])}
        for fs in self.footsteps:
            if t >= fs.t_land:
                pos[fs.side] = np.array([fs.x, fs.y, 0.0])
            elif t > fs.t_lift:
                s = (t - fs.t_lift) / (fs.t_land - fs.t_lift)
                x0 = pos[fs.side][0]
                x = x0 + (fs.x - x0) * _smoothstep5((s - 0.1) / 0.8)
                z = w.foot_lift * 0.5 * (1.0 - math.cos(2.0 * math.pi * s))
                pos[fs.side] = np.array([x, fs.y, z])
                break
            else:
                break
        return pos

    def support_phase(self, t: float) -> tuple[str, float]:
        """The support at ``t``: ("L" | "R" | "D", w_L) with w_L the left-foot weight.

        ``w_L`` follows the plan's own ZMP: ``(y_ref − y_R)/(y_L − y_R)``.
        """
        feet = self.feet_positions(t)
        yl, yr = feet["L"][1], feet["R"][1]
        y = float(self.zmp_reference(t)[1])
        wl = min(max((y - yr) / (yl - yr), 0.0), 1.0)
        for fs in self.footsteps:
            if fs.t_lift < t < fs.t_land:
                return ("R" if fs.side == "L" else "L"), wl
        return "D", wl

    def support_point(self, t: float) -> np.ndarray:
        """The plan's support point S = w_L p_L + (1 − w_L) p_R (x, y) [m].

        In single support this is the stance ankle; in double support it moves
        with the ZMP ramp. The local ZMP of the paper is ZMP − S.
        """
        feet = self.feet_positions(t)
        _, wl = self.support_phase(t)
        return wl * feet["L"][:2] + (1.0 - wl) * feet["R"][:2]


def step_index(step_times, t: float) -> int:
    """Index of the step running at ``t`` [s] among the boundaries
    ``step_times`` (:meth:`FootstepPlan.step_boundaries`): −1 before the walk,
    ``len(step_times) - 1`` after it."""
    return int(np.searchsorted(step_times, t + 1e-9, side="right")) - 1
