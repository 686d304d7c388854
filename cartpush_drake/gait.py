"""Footstep plan, ZMP reference and swing-foot trajectories of the walk.

World frame: x forward, y left, z up, the soles start at x = 0, y = ±width/2.
Timeline: stand ``initial_stand`` s (≥ the preview horizon, so the controller
starts at rest), a double-support ramp of the
ZMP onto the right foot, then steps of ``step_period`` s (single support
``step_period − double_support``, then a linear double-support ramp of the ZMP
to the next stance foot), the last step closing the feet, then a final stand.
The first swing foot is the left one.

A :class:`FootstepPlan` is an immutable snapshot: the
:class:`~cartpush_drake.systems.footstep_planner.FootstepPlanner` holds the
live one in its Context and publishes it on its ``plan`` port, and a change
of the walk (:meth:`FootstepPlan.replan`) makes a new snapshot in which the
footsteps already lifted are kept exactly and the later ones are planned
anew. ``FootstepPlan(walk, duration)`` is the straight walk from rest;
:meth:`FootstepPlan.from_footsteps` is a walk along a route (footsteps with
yaw, e.g. :func:`cartpush_drake.routes.footsteps_along`).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.common.value import AbstractValue

from cartpush_drake.robots.floor import c_rr_at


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
    """One footstep: the ``side`` foot ("L" or "R") lands at ``(x, y)`` [m]
    (world) with heading ``yaw`` [rad] (about world z; 0: straight ahead, the
    straight walk's; a route's footsteps turn) at ``t_land`` [s], its swing starting at
    ``t_lift`` [s]."""

    side: str
    x: float
    y: float
    t_lift: float  # [s] start of its swing
    t_land: float  # [s] end of its swing
    yaw: float = 0.0  # [rad] heading about world z


def _smoothstep5(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


class FootstepPlan:
    """A walk: footsteps, ZMP reference and feet trajectories (immutable).

    ``FootstepPlan(walk, duration)`` is the straight walk from rest; a walk
    changed on the way is :meth:`replan` of the plan before. The snapshot
    cannot be modified (attributes and arrays are read-only), so a copy is
    the snapshot itself (``copy.copy``/``copy.deepcopy`` return ``self``:
    Drake's ``Value[object]`` copies of the planner's state and port cost
    nothing).

    Args:
        walk: the gait parameters.
        duration: the simulated time to cover [s]; with ``walk.n_steps = 0``
            the plan walks until at least ``duration`` + 2 s (so that the
            last measurement windows are during walking, not standing).
    """

    def __init__(self, walk: WalkConfig, duration: float):
        if walk.step_period <= walk.double_support or walk.double_support <= 0:
            raise ValueError("need 0 < double_support < step_period")
        w = walk
        t_first_step = w.initial_stand + w.double_support  # first SS starts
        n = w.n_steps
        if n <= 0:
            n = max(2, int(math.ceil((duration + 2.0 - t_first_step) / w.step_period)))
        self._build(walk, n, ())

    def _build(self, walk: WalkConfig, n: int, kept: tuple[Footstep, ...]) -> None:
        """Fills the snapshot: the ``kept`` footsteps (a prefix of the walk,
        unchanged), then footsteps ``len(kept) … n − 1`` planned with ``walk``."""
        self.walk = dc.replace(walk)  # a private copy: the caller's may change
        w = self.walk
        self.t_walk = w.initial_stand  # first ZMP ramp starts here
        self.t_first_step = self.t_walk + w.double_support  # first SS starts
        self.n_steps = n
        ss = w.step_period - w.double_support
        half = w.foot_width / 2.0
        feet = {"L": [0.0, half], "R": [0.0, -half]}
        footsteps: list[Footstep] = list(kept)
        for fs in kept:
            feet[fs.side] = [fs.x, fs.y]
        # stance sequence: knots (t, stance side) for the ZMP reference
        for i in range(len(kept), n):
            side = "L" if i % 2 == 0 else "R"
            other = "R" if side == "L" else "L"
            t0 = self.t_first_step + i * w.step_period
            last = i == n - 1
            # each footstep lands one step length ahead of the stance foot;
            # the last one closes the feet
            x_new = feet[other][0] + (0.0 if last else w.step_length)
            feet[side] = [x_new, feet[side][1]]
            footsteps.append(Footstep(side, x_new, feet[side][1], t0, t0 + ss))
        self.footsteps: tuple[Footstep, ...] = tuple(footsteps)
        self.t_end_walk = self.t_first_step + n * w.step_period  # feet together
        self._build_zmp_knots()
        bounds = np.array([fs.t_lift for fs in self.footsteps] + [self.t_end_walk])
        bounds.flags.writeable = False
        self._bounds = bounds
        self._frozen = True

    @classmethod
    def from_footsteps(cls, walk: WalkConfig, footsteps, stands, initial_feet: dict,
                       t_end_walk: float, drag_ratio=None) -> FootstepPlan:
        """A walk along given footsteps with yaw (a route's:
        :class:`cartpush_drake.routes.RoutePlan`'s ``footsteps``, ``stands``,
        ``initial_feet`` and ``t_end_walk``).

        The ZMP reference: during a stand the mid-point of the two ankles,
        ``zmp_forward_offset`` ahead along the mean of the feet yaws; a bout of
        steps starts (``double_support`` before its first lift) with a linear
        ramp onto the stance foot; each stance foot's knots are its ankle plus
        ``zmp_forward_offset`` along its own yaw, held over its single support
        and ramped to the landing foot over the double support; the closing
        step of a bout (the one before a stand, and the last) ramps to the
        mid-point of the feet instead. The swing foot's x, y and yaw follow the
        same smoothstep (:meth:`feet_poses`). A straight route of whole steps
        gives the knots of ``FootstepPlan(walk, duration)`` exactly.

        Args:
            walk: the gait (its timing, ``zmp_forward_offset``, ``foot_lift``).
            footsteps: items with ``side``, ``x``, ``y``, ``yaw``, ``t_lift``,
                ``t_land`` [m, rad, s], in time order, the first swing left
                after each stand.
            stands: intervals ``(t0, t1, s)`` [s] where the feet stand together;
                each finite ``t1`` is the first lift of a bout.
            initial_feet: the ankle poses ``{"L": (x, y, yaw), "R": ...}`` before
                the first step [m, m, rad].
            t_end_walk: the time the feet are together after the last step [s].
            drag_ratio: optional ``(times, ratios)``: the cart's rolling drag
                along the heading over its straight drag [-], piecewise
                constant from each time [s] on (:meth:`drag_ratios`; e.g.
                :func:`cartpush_drake.routes.turning_drag_ratio` of the path);
                None: 1 throughout.
        """
        walk.validate()
        plan = object.__new__(cls)
        plan.walk = dc.replace(walk)
        plan.t_walk = walk.initial_stand
        plan.t_first_step = plan.t_walk + walk.double_support
        plan.n_steps = len(footsteps)
        plan.footsteps = tuple(
            Footstep(fs.side, float(fs.x), float(fs.y), float(fs.t_lift), float(fs.t_land),
                     float(fs.yaw)) for fs in footsteps)
        plan.t_end_walk = float(t_end_walk)
        plan._route_feet = {s: tuple(float(v) for v in initial_feet[s]) for s in "LR"}
        plan._bout_starts = frozenset(float(t1) for _, t1, _ in stands if math.isfinite(t1))
        plan._build_route_knots()
        bounds = np.array([fs.t_lift for fs in plan.footsteps] + [plan.t_end_walk])
        bounds.flags.writeable = False
        plan._bounds = bounds
        ds = walk.double_support
        pauses = np.array([(fs.t_land + ds, nxt.t_lift)
                           for fs, nxt in zip(plan.footsteps[:-1], plan.footsteps[1:], strict=True)
                           if nxt.t_lift in plan._bout_starts], dtype=float).reshape(-1, 2)
        pauses.flags.writeable = False
        plan._pauses = pauses
        if drag_ratio is not None:
            kt, kr = (np.array(a, dtype=float) for a in drag_ratio)
            if kt.ndim != 1 or kt.shape != kr.shape or len(kt) == 0 or np.any(np.diff(kt) < 0):
                raise ValueError("from_footsteps: drag_ratio must be (times, ratios), "
                                 "equal 1-D lengths, times increasing")
            kt.flags.writeable = kr.flags.writeable = False
            plan._drag = (kt, kr)
        plan._frozen = True
        return plan

    @property
    def is_route(self) -> bool:
        """True for a plan built by :meth:`from_footsteps` (footsteps with yaw)."""
        return getattr(self, "_route_feet", None) is not None

    def _build_route_knots(self):
        w = self.walk
        off, ds = w.zmp_forward_offset, w.double_support

        def ahead(p):  # the ankle (x, y, yaw) plus the offset along its yaw
            return (p[0] + off * math.cos(p[2]), p[1] + off * math.sin(p[2]))

        def mid(a, b):
            return ahead((0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])))

        feet = dict(self._route_feet)
        t, xy = [0.0], [mid(feet["L"], feet["R"])]
        steps = self.footsteps
        for k, fs in enumerate(steps):
            other = "R" if fs.side == "L" else "L"
            if k == 0 or fs.t_lift in self._bout_starts:
                t_ramp = self.t_walk if fs.t_lift == self.t_first_step else fs.t_lift - ds
                t += [t_ramp, fs.t_lift]
                xy += [mid(feet["L"], feet["R"]), ahead(feet[other])]
            t.append(fs.t_land)
            xy.append(ahead(feet[other]))
            feet[fs.side] = (fs.x, fs.y, fs.yaw)
            closing = k == len(steps) - 1 or steps[k + 1].t_lift in self._bout_starts
            t.append(fs.t_land + ds)
            xy.append(mid(feet["L"], feet["R"]) if closing else ahead(feet[fs.side]))
        self._zt = np.asarray(t, dtype=float)
        self._zx = np.asarray([p[0] for p in xy], dtype=float)
        self._zy = np.asarray([p[1] for p in xy], dtype=float)
        for a in (self._zt, self._zx, self._zy):
            a.flags.writeable = False

    def replan(self, t: float, *, step_length: float | None = None) -> FootstepPlan:
        """The plan with the walk changed from the first footstep not yet
        lifted at ``t`` [s] (``t_lift > t``): the footsteps lifted at or
        before ``t`` (in the air or landed) are kept exactly, every later one
        is planned anew from them with the changed walk, the ZMP knots
        rebuilt; the timing and the number of steps stay.

        Args:
            t: the time of the change [s].
            step_length: the new forward advance of each footstep [m]
                (None: unchanged); the last footstep still closes the feet.

        Returns:
            A new snapshot (this one is unchanged).
        """
        if self.is_route:
            raise ValueError("replan: a route's plan is not replanned by step length")
        walk = self.walk
        if step_length is not None:
            if not step_length >= 0.0:
                raise ValueError(f"replan: step_length must be >= 0 m, got {step_length}")
            walk = dc.replace(walk, step_length=float(step_length))
        kept = tuple(fs for fs in self.footsteps if fs.t_lift <= t)
        plan = object.__new__(type(self))
        plan._build(walk, self.n_steps, kept)
        return plan

    def __setattr__(self, name, value):
        if getattr(self, "_frozen", False):
            raise AttributeError(f"a FootstepPlan is immutable (cannot set {name!r})")
        object.__setattr__(self, name, value)

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self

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
        self._zt, self._zx, self._zy = (np.asarray(a) for a in (t, x, y))
        for a in (self._zt, self._zx, self._zy):
            a.flags.writeable = False

    # ---- queries ------------------------------------------------------------
    def zmp_reference(self, t) -> np.ndarray:
        """ZMP reference at time(s) ``t`` [m], shape (..., 2); held after the end."""
        t = np.asarray(t, dtype=float)
        return np.stack(
            [np.interp(t, self._zt, self._zx), np.interp(t, self._zt, self._zy)], axis=-1
        )

    def memo(self, key, compute):
        """``compute()`` once per plan and ``key``: a memo of a pure function of
        this immutable plan (e.g. the sampled ZMP reference of a consumer).
        Drake re-evaluates a consumer's plan-dependent cache entries whenever
        the planner's state is touched (every unrestricted update), so the
        consumers memoise on the plan itself; a re-planned plan is a new
        object with an empty memo. The value must not be modified."""
        memo = self.__dict__.setdefault("_memo", {})
        if key not in memo:
            memo[key] = compute()
        return memo[key]

    def sampled_reference(self, period: float, t_end: float) -> np.ndarray:
        """The reference sampled at ``k·period`` for ``0 ≤ k·period ≤ t_end`` (K, 2)."""
        k = np.arange(int(math.floor(t_end / period + 1e-9)) + 1)
        return self.zmp_reference(k * period)

    def step_boundaries(self) -> np.ndarray:
        """Times at which each step (single + double support) starts, and the
        end of the last [s] (read-only)."""
        return self._bounds

    def stand_pauses(self) -> np.ndarray:
        """The stops within the walk, (k, 2) intervals ``[t0, t1)`` [s]: from the
        end of a bout's closing step (its landing plus the double support) to
        the next bout's first lift. No step runs there, although
        :meth:`step_boundaries` runs the closing step on to that lift; empty for
        a walk without stops (read-only)."""
        pauses = getattr(self, "_pauses", None)
        return _NO_PAUSES if pauses is None else pauses

    def turn_pauses(self, max_turn: float, settle_steps: int = 1) -> np.ndarray:
        """The turns of a route's walk, (k, 2) intervals ``[t0, t1)`` [s]: every
        step whose swing foot turns by more than ``max_turn`` [rad] (its yaw
        against its own previous footstep's), with the ``settle_steps`` steps
        after it, from step boundary to step boundary (:meth:`step_boundaries`),
        overlapping ones merged; empty for a plan without yaw (read-only,
        memoised on the plan)."""

        def compute():
            if not self.is_route:
                return _NO_PAUSES
            bounds, n = self._bounds, len(self.footsteps)
            last = {s: p[2] for s, p in self._route_feet.items()}
            turns = []
            for i, fs in enumerate(self.footsteps):
                if abs(fs.yaw - last[fs.side]) > max_turn:
                    turns.append((float(bounds[i]), float(bounds[min(i + 1 + settle_steps, n)])))
                last[fs.side] = fs.yaw
            return merge_intervals(turns)

        return self.memo(("turn_pauses", float(max_turn), int(settle_steps)), compute)

    def swing_intervals(self, side: str, margin: float = 0.0) -> np.ndarray:
        """The ``side`` foot's swings ``[t_lift, t_land]`` (k, 2) [s], each
        shortened by ``margin`` times its duration at both ends (a negative
        ``margin`` widens it; read-only, memoised on the plan)."""

        def compute():
            iv = [(fs.t_lift + margin * (fs.t_land - fs.t_lift),
                   fs.t_land - margin * (fs.t_land - fs.t_lift))
                  for fs in self.footsteps if fs.side == side]
            out = np.asarray(iv, dtype=float).reshape(-1, 2)
            out.flags.writeable = False
            return out

        return self.memo(("swing_intervals", side, float(margin)), compute)

    def feet_positions(self, t: float) -> dict[str, np.ndarray]:
        """Sole positions (x, y, z) [m] of both feet at time ``t``, swing included."""
        if self.is_route:
            return {s: p[:3].copy() for s, p in self.feet_poses(t).items()}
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

    def feet_poses(self, t: float) -> dict[str, np.ndarray]:
        """Sole poses (x, y, z, yaw) [m, m, m, rad] of both feet at time ``t``:
        the swing foot's x, y and yaw blended from its last pose with the
        smoothstep of x in :meth:`feet_positions`, its z the same lift."""
        w = self.walk
        if not self.is_route:
            return {s: np.append(p, 0.0) for s, p in self.feet_positions(t).items()}
        pose = {s: np.array([p[0], p[1], 0.0, p[2]]) for s, p in self._route_feet.items()}
        for fs in self.footsteps:
            if t >= fs.t_land:
                pose[fs.side] = np.array([fs.x, fs.y, 0.0, fs.yaw])
            elif t > fs.t_lift:
                s = (t - fs.t_lift) / (fs.t_land - fs.t_lift)
                b = _smoothstep5((s - 0.1) / 0.8)
                p0 = pose[fs.side]
                z = w.foot_lift * 0.5 * (1.0 - math.cos(2.0 * math.pi * s))
                pose[fs.side] = np.array([p0[0] + (fs.x - p0[0]) * b,
                                          p0[1] + (fs.y - p0[1]) * b, z,
                                          p0[3] + (fs.yaw - p0[3]) * b])
                break
            else:
                break
        return pose

    def heading(self, t: float) -> float:
        """The plan's heading at ``t`` [rad]: the mean of the two feet yaws
        (:meth:`feet_poses`; 0 for the straight walk)."""
        if not self.is_route:
            return 0.0
        p = self.feet_poses(t)
        return 0.5 * float(p["L"][3] + p["R"][3])

    def headings(self, t) -> np.ndarray:
        """:meth:`heading` at the times ``t`` [s] (an array), vectorised [rad]."""
        t = np.asarray(t, dtype=float)
        if not self.is_route:
            return np.zeros_like(t)
        total = np.zeros_like(t)
        for side in "LR":
            steps = [fs for fs in self.footsteps if fs.side == side]
            yaw0 = self._route_feet[side][2]
            if not steps:
                total = total + yaw0
                continue
            lift = np.array([fs.t_lift for fs in steps])
            land = np.array([fs.t_land for fs in steps])
            yaw = np.array([fs.yaw for fs in steps])
            prev = np.concatenate([[yaw0], yaw[:-1]])
            i = np.searchsorted(lift, t, side="left") - 1  # the last lifted before t
            j = np.maximum(i, 0)
            s = (t - lift[j]) / (land[j] - lift[j])
            u = np.clip((s - 0.1) / 0.8, 0.0, 1.0)
            b = u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
            y = np.where(t >= land[j], yaw[j], prev[j] + (yaw[j] - prev[j]) * b)
            total = total + np.where(i < 0, yaw0, y)
        return 0.5 * total

    def drag_ratios(self, t) -> np.ndarray:
        """The cart's planned rolling drag along the heading over its drag on a
        straight at the times ``t`` [s] (an array) [-]: 1 on a straight walk
        and wherever the plan was given none (see :meth:`from_footsteps`)."""
        t = np.asarray(t, dtype=float)
        drag = getattr(self, "_drag", None)
        if drag is None:
            return np.ones_like(t)
        kt, kr = drag
        i = np.searchsorted(kt, t, side="right") - 1
        return np.where(i < 0, 1.0, kr[np.maximum(i, 0)])

    def support_phase(self, t: float) -> tuple[str, float]:
        """The support at ``t``: ("L" | "R" | "D", w_L) with w_L the left-foot weight.

        ``w_L`` follows the plan's own ZMP: ``(y_ref − y_R)/(y_L − y_R)``
        (a route's plan: the same across the plan's :meth:`heading` ψ, the
        coordinates along ``(−sin ψ, cos ψ)``).
        """
        feet = self.feet_positions(t)
        psi = self.heading(t)
        if psi != 0.0:  # a route's plan: across the plan's heading psi
            n = np.array([-math.sin(psi), math.cos(psi)])
            d = float((feet["L"][:2] - feet["R"][:2]) @ n)
            r = float((self.zmp_reference(t) - feet["R"][:2]) @ n)
            wl = min(max(r / d, 0.0), 1.0)
        else:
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


#: The stand pauses of a walk without stops (:meth:`FootstepPlan.stand_pauses`).
_NO_PAUSES = np.zeros((0, 2))
_NO_PAUSES.flags.writeable = False


def merge_intervals(intervals) -> np.ndarray:
    """Intervals ``[t0, t1)`` [s] (pairs, any order) as disjoint ones in time
    order, (k, 2): overlapping or touching intervals merged (read-only)."""
    out: list[list[float]] = []
    for t0, t1 in sorted((float(a), float(b)) for a, b in intervals):
        if out and t0 <= out[-1][1]:
            out[-1][1] = max(out[-1][1], t1)
        else:
            out.append([t0, t1])
    iv = np.asarray(out, dtype=float).reshape(-1, 2)
    iv.flags.writeable = False
    return iv


def in_pause(pauses, t: float) -> bool:
    """Whether ``t`` [s] lies in one of the intervals ``[t0, t1)`` of ``pauses``
    (:meth:`FootstepPlan.stand_pauses`)."""
    if len(pauses) == 0:
        return False
    k = int(np.searchsorted(pauses[:, 0], t + 1e-9, side="right")) - 1
    return k >= 0 and t + 1e-9 < pauses[k, 1]


def step_index(step_times, t: float) -> int:
    """Index of the step running at ``t`` [s] among the boundaries
    ``step_times`` (:meth:`FootstepPlan.step_boundaries`): −1 before the walk,
    ``len(step_times) - 1`` after it."""
    return int(np.searchsorted(step_times, t + 1e-9, side="right")) - 1


def declare_plan_input(system):
    """Declares the abstract input port ``plan`` of a ``system`` (a LeafSystem)
    that follows the walk, for the ``plan`` output of the
    :class:`~cartpush_drake.systems.footstep_planner.FootstepPlanner` (a
    :class:`FootstepPlan`; required: evaluating it unconnected raises), and
    returns it."""
    return system.DeclareAbstractInputPort("plan", AbstractValue.Make(None))


@dc.dataclass(frozen=True)
class FloorBelief:
    """The rolling coefficient the robot believes under its cart's wheels
    along a plan, from a map of floor patches (a user's map of the floor).

    The cart frame C is ``cart_offset`` [m] ahead of the plan's mid-feet point
    along its heading (the hands hold the cart at a fixed distance); its four
    wheels sit at (±wheelbase/2, ±track/2) in C. At each time the believed
    coefficient is the drag over the weight, sum(C_rr,k N_k) / sum(N_k), of
    the wheels' coefficients (:func:`~cartpush_drake.robots.floor.c_rr_at`
    of ``patches``, ``mu`` off every patch), with the weight shared equally
    between the sides and, between the axles, by the push's pitch moment:
    the drag mu_eff W acts at the floor and the hands push at the handle,
    ``pitch_ratio`` = handle height / wheelbase above it, so the front axle
    carries the share s = 1/2 + pitch_ratio mu_eff (the load over the wheels'
    centre; a static balance of the cart, no acceleration). With the front
    and rear axles' mean coefficients c_f and c_r, mu_eff = c_r + s (c_f −
    c_r) solves to

        mu_eff = (c_r + (c_f − c_r) / 2) / (1 − pitch_ratio (c_f − c_r)),

    the plain mean of the four when ``pitch_ratio`` is 0 or both axles stand
    on the same floor (where it matters: as the front wheels roll onto a
    carpet they carry more than half the weight, so the drag rises more than
    the mean says).

    Args:
        mu: the coefficient off the patches [-] (``robot.mu``).
        patches: the map's :class:`~cartpush_drake.robots.floor.FloorPatch`
            rectangles (world frame) [m].
        cart_offset: C's distance ahead of the mid-feet point [m].
        wheelbase, track: the cart's wheel spacing along and across C [m].
        pitch_ratio: the handle's height above the floor over the wheelbase
            [-] (0: the weight shared equally by the axles).
    """

    mu: float
    patches: tuple = ()
    cart_offset: float = 0.0
    wheelbase: float = 0.24
    track: float = 0.20
    pitch_ratio: float = 0.0

    def at(self, x: float, y: float, yaw: float) -> float:
        """The believed coefficient (drag over weight, the class doc) of the
        four wheels of a cart frame at world (x, y) [m] with heading ``yaw``
        [rad] [-]."""
        c, s = math.cos(yaw), math.sin(yaw)
        axle = []
        for dx in (0.5 * self.wheelbase, -0.5 * self.wheelbase):  # front, rear
            axle.append(0.5 * sum(c_rr_at(self.patches, self.mu, x + c * dx - s * dy,
                                          y + s * dx + c * dy)
                                  for dy in (-0.5 * self.track, 0.5 * self.track)))
        d = axle[0] - axle[1]
        return (axle[1] + 0.5 * d) / (1.0 - self.pitch_ratio * d)

    def cart_poses(self, plan: FootstepPlan, t) -> np.ndarray:
        """The planned cart frame's (x, y, yaw) [m, m, rad] at the times ``t``
        [s] (an array), (len(t), 3): linear between the plan's footstep lifts
        and landings (where the mid-feet point is exact)."""
        knots = sorted({0.0, plan.t_end_walk}
                       | {fs.t_lift for fs in plan.footsteps}
                       | {fs.t_land for fs in plan.footsteps})
        poses = []
        for tk in knots:
            p = plan.feet_poses(tk)
            yaw = 0.5 * float(p["L"][3] + p["R"][3])
            mx, my = 0.5 * float(p["L"][0] + p["R"][0]), 0.5 * float(p["L"][1] + p["R"][1])
            poses.append((mx + self.cart_offset * math.cos(yaw),
                          my + self.cart_offset * math.sin(yaw), yaw))
        poses = np.array(poses)
        t = np.asarray(t, dtype=float)
        return np.stack([np.interp(t, knots, poses[:, k]) for k in range(3)], axis=-1)

    def ratios(self, plan: FootstepPlan, t) -> np.ndarray:
        """The believed coefficient under the planned cart over ``mu`` at the
        times ``t`` [s] (an array) [-]: 1 off every patch (and with ``mu``
        0)."""
        t = np.asarray(t, dtype=float)
        if not self.patches or self.mu <= 0.0:
            return np.ones_like(t)
        poses = self.cart_poses(plan, t)
        return np.array([self.at(*p) for p in poses]) / self.mu
