"""FsrTare: the in-air tare of the 8 FSRs.

An FSR that reads while its foot is in the air reads its own offset (bias).
This system learns each sensor's offset as the mean of its readings while its
foot is in the air, and subtracts it:

    tared_k = reading_k − offset_k,    offset_k = mean of in-air readings of k

(0 until the foot has been in the air for ``min_samples`` ticks). A gain error
is left alone: a tare cannot see it.

When is a foot in the air:

* ``source = "plan"``: during the swing phases of that foot in the plan on
  the ``plan`` input (the live plan of the
  :class:`~cartpush_drake.systems.footstep_planner.FootstepPlanner`), leaving
  out ``swing_margin`` of each swing at both ends (lift-off and touch-down);
  the swing intervals are a cache entry of the plan (recomputed when the
  plan changes);
* ``source = "load"``: when the foot's summed reading stayed below
  ``load_threshold`` for ``guard`` ticks before *and* after the sample (a short
  ring of recent readings in the state, so the tare lags ``guard`` ticks and
  transitions are left out).

The offsets, sums and counts are discrete state, updated every ``period``;
the tared output is ``input − offset`` (direct feedthrough, no extra delay).
The sample read at a tick is the FSRs' reading of the previous tick, so the
plan's times are compared with ``t − period``.
"""

from __future__ import annotations

import bisect
import dataclasses as dc

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from cartpush_drake.gait import declare_plan_input

N_FSR = 8  # 4 per foot, left first (``nao.FSR_NAMES``)


@dc.dataclass
class FsrTareConfig:
    """In-air tare of the FSRs (default: off).

    Args:
        enabled: insert the tare between the FSRs and the estimation side
            (``KinematicCom``) of the multibody diagram.
        source: "plan" (the gait plan's swing phases) or "load" (the foot's
            summed reading below ``load_threshold``).
        swing_margin: fraction of each planned swing left out at both ends
            [-] (plan; 0.2 keeps the middle 60 %).
        load_threshold: summed reading of a foot below which it is in the
            air [N] (load; the NAO weighs 52 N).
        guard: ticks the foot must be in the air before and after a sample
            (load) [-].
        min_samples: in-air samples before a sensor's offset is applied [-].
        period: update period [s] (the NAO's 10 ms).
    """

    enabled: bool = False
    source: str = "plan"
    swing_margin: float = 0.2  # [-]
    load_threshold: float = 3.0  # [N]
    guard: int = 3  # [ticks]
    min_samples: int = 5  # [ticks]
    period: float = 0.01  # [s]

    def validate(self) -> None:
        if self.source not in ("plan", "load"):
            raise ValueError(f"tare.source must be plan|load, got {self.source!r}")
        if not 0.0 <= self.swing_margin < 0.5:
            raise ValueError("tare.swing_margin must be in [0, 0.5)")
        if self.guard < 0 or self.min_samples < 1 or self.period <= 0:
            raise ValueError("tare: guard >= 0, min_samples >= 1, period > 0 needed")


class FsrTare(LeafSystem):
    """Subtracts each FSR's in-air reading (see the module doc).

    .. pydrake_system::

        name: FsrTare
        input_ports:
        - fsr_forces
        - plan
        output_ports:
        - fsr_forces_tared
        - offsets

    Ports:
        fsr_forces: the 8 FSR readings [N] (``FsrSensors.fsr_forces``).
        plan: the footstep plan (``FootstepPlanner.plan``; read with
            ``source = "plan"`` only, and then required).
        fsr_forces_tared: the readings minus their offsets [N].
        offsets: the offsets in use [N] (0 for a sensor not yet tared).

    Args:
        config: the tare settings.
    """

    def __init__(self, config: FsrTareConfig | None = None):
        super().__init__()
        self._config = config = config or FsrTareConfig()
        config.validate()
        ring = 2 * config.guard + 1
        self._ring_len = ring
        self.fsr_forces_input = self.DeclareVectorInputPort("fsr_forces", N_FSR)
        self.plan_input = declare_plan_input(self)
        # the plan's swings per foot, margins applied (source "plan")
        self._intervals = self.DeclareCacheEntry(
            description="the plan's swing intervals (margins applied)",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make({}),
                calc=lambda ctx, value: value.set_value(
                    self._intervals_of(self.plan_input.Eval(ctx)))),
            prerequisites_of_calc={self.plan_input.ticket()})
        # per sensor: in-air sum and count; the offsets in use
        self._sum_index = self.DeclareDiscreteState(N_FSR)
        self._count_index = self.DeclareDiscreteState(N_FSR)
        self._offset_index = self.DeclareDiscreteState(N_FSR)
        # load source: ring of the last readings (ring × 8) and ticks filled
        self._ring_index = self.DeclareDiscreteState(ring * N_FSR + 1)
        self.fsr_forces_tared_output = self.DeclareVectorOutputPort(
            "fsr_forces_tared", BasicVector(N_FSR), self._CalcTared)
        self.offsets_output = self.DeclareStateOutputPort("offsets", self._offset_index)
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=config.period, offset_sec=0.0, update=self._Update)

    def intervals(self, plan) -> dict[str, np.ndarray]:
        """The ``plan``'s swings per foot ("L", "R": (k, 2) [s]), each
        shortened by ``swing_margin`` of its duration at both ends."""
        return {side: plan.swing_intervals(side, self._config.swing_margin) for side in "LR"}

    def in_air_by_plan(self, context, t: float) -> tuple[bool, bool]:
        """(left, right) in the air at ``t`` [s] by the swings of the plan on
        the ``plan`` input in ``context`` (margins applied)."""
        intervals = self._intervals.Eval(context)
        out = []
        for side in "LR":
            iv = intervals[side]
            starts, ends = intervals[side + "_sorted"]
            if starts is not None:  # t in a swing: the last one lifted before t
                i = bisect.bisect_right(starts, t)
                out.append(i > 0 and t <= ends[i - 1])
            else:
                out.append(bool(np.any((iv[:, 0] <= t) & (t <= iv[:, 1]))))
        return out[0], out[1]

    def _intervals_of(self, plan) -> dict:
        """:meth:`intervals`, and per foot (``"L_sorted"``, ``"R_sorted"``) its
        starts and ends as lists when both are in time order (then the swings
        holding t are found by bisection; (None, None) otherwise)."""
        out = self.intervals(plan)
        for side in "LR":
            def lists(iv=out[side]):
                starts, ends = iv[:, 0].tolist(), iv[:, 1].tolist()
                ordered = (all(a <= b for a, b in zip(starts, starts[1:], strict=False))
                           and all(a <= b for a, b in zip(ends, ends[1:], strict=False)))
                return (starts, ends) if ordered else (None, None)
            out[side + "_sorted"] = plan.memo(
                ("fsr_tare_sorted", side, float(self._config.swing_margin)), lists)
        return out

    def _CalcTared(self, context, output):
        f = self.fsr_forces_input.Eval(context)
        off = context.get_discrete_state(self._offset_index).get_value()
        output.SetFromVector(f - off)

    def _Update(self, context, discrete_state):
        cfg = self._config
        f = np.asarray(self.fsr_forces_input.Eval(context), dtype=float)
        if cfg.source == "plan":
            sample = f
            air = self.in_air_by_plan(context, context.get_time() - cfg.period)
            if not (air[0] or air[1]):
                return  # nothing sampled: sums, counts and offsets stay
        else:
            state = context.get_discrete_state(self._ring_index).get_value().copy()
            ring = state[:-1].reshape(self._ring_len, N_FSR)
            filled = int(state[-1])
            ring = np.roll(ring, -1, axis=0)
            ring[-1] = f
            filled = min(filled + 1, self._ring_len)
            discrete_state.set_value(self._ring_index,
                                     np.concatenate([ring.ravel(), [filled]]))
            sample = ring[cfg.guard]  # the middle of the ring
            if filled < self._ring_len:
                air = (False, False)
            else:
                air = tuple(bool(np.all(ring[:, 4 * j:4 * j + 4].sum(axis=1)
                                        < cfg.load_threshold)) for j in range(2))
        sums = context.get_discrete_state(self._sum_index).get_value().copy()
        counts = context.get_discrete_state(self._count_index).get_value().copy()
        for j in range(2):
            if air[j]:
                sums[4 * j:4 * j + 4] += sample[4 * j:4 * j + 4]
                counts[4 * j:4 * j + 4] += 1
        ok = counts >= cfg.min_samples
        offsets = np.where(ok, sums / np.maximum(counts, 1.0), 0.0)
        discrete_state.set_value(self._sum_index, sums)
        discrete_state.set_value(self._count_index, counts)
        discrete_state.set_value(self._offset_index, offsets)
