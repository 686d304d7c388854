"""LoadChangeEstimator: loads that come and go at any time, detected and estimated step by step."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import LeafSystem

from cartpush_drake.gait import step_index

if TYPE_CHECKING:  # the config is the mass estimator's; no import at run time
    from cartpush_drake.systems.mass_estimator import MassEstimatorConfig

# Layout of the segment state: the whole steps since the last change.
_N, _SUM_F, _FIRST_F, _TENTATIVE, _SIGN, _AGE = range(6)
# Layout of the reference state: the empty-cart level and the level before the change.
_F0, _KNOWN, _PREV_F = range(3)
# Layout of the output state.
_MASS, _COUNT, _CHANGES, _CHANGE_TIME = range(4)


class LoadChangeEstimator(LeafSystem):
    """Eq. (3) on a piecewise-constant load, with a change detector on the push.

    The observer's push is averaged over each whole step of the plan (the
    step's mean cancels the gait's own ripple); the steps since the last change
    form the current *segment*, whose mean is the current level. A finished
    step is then one of (``h = change_threshold_kg · mu g``):

    * **a change**: its mean differs from the level by more than ``h``. The
      old level is kept as the reference of the change, a new segment starts
      with this step, and the change counter counts it. Without a calibration
      the level before the first change is the empty cart's ``F̄₀``.
    * **a continuation of the change**: the new segment still has only its
      first step, and this step lies beyond it, in the change's direction, by
      more than ``h/2``: the first step held the change only in part (a load
      put on mid-step, or ramped). The segment restarts with this step; it is
      not a new change.
    * **more of the same level**: it joins the segment.

    A step during which the controller was blending a new mass in (the
    ``compensating`` input was 1 at one of its ticks) is *disturbed*: the
    robot's own compensation moves the cart and so the push. It is left out
    (neither a change nor part of the level), unless it is the step right
    after a change and a continuation of it (the compensation has only just
    begun then).

    After every change, continuation and the first ``window_steps`` steps of a
    segment the estimate

        m̂ = (F̄_seg − F̄₀) / (mu g cos θ + g sin θ)

    is published (the count increments; the gain scheduler acts on new
    counts). Eq. (3)'s ``ẍ`` is left out: over whole steps of a steady walk
    its true mean vanishes, while the measured one carries the accelerometer
    and tilt biases and, in the first step, the start from rest. With a
    calibration (``baseline``) ``F̄₀`` is known from the start and the first
    segment gives the absolute load (a cart that starts loaded); a first
    segment that differs from the calibrated empty cart by more than ``h``
    counts as a change.

    .. pydrake_system::

        name: LoadChangeEstimator
        input_ports:
        - force_estimate
        - compensating
        output_ports:
        - mass_estimate
        - estimate_count
        - change_count
        - change_time
        - baseline_known

    Ports:
        force_estimate: the push (F_x, F_y) [N]; only x is used.
        compensating: 1 while the gain scheduler blends a new mass in (its
            ``ramping`` output), else 0.
        mass_estimate: the latest load estimate [kg] (0 until the first).
        estimate_count: how many estimates were published so far.
        change_count: how many changes were detected so far.
        change_time: the time of the last detected change [s] (NaN before).
        baseline_known: 1 once the empty-cart level is known, else 0.

    Args:
        config: the estimator parameters (``mode: changes``).
        step_times: start time of every step, and the end of the last [s].
        period: update period [s].
        baseline: the empty-cart ``(F̄₀ [N], ā₀ [m/s²])`` of a calibration
            (ā₀ is not used).
    """

    def __init__(self, config: MassEstimatorConfig, step_times, period: float = 0.01,
                 baseline: tuple[float, float] | None = None):
        super().__init__()
        config.validate()
        self._c = config
        self._steps = np.asarray(step_times, dtype=float)
        th = math.radians(config.slope_deg)
        g = config.gravity
        self._mu_g = config.friction_coefficient * g * math.cos(th) + g * math.sin(th)
        self._h = config.change_threshold_kg * config.friction_coefficient * g
        self.force_estimate_input = self.DeclareVectorInputPort("force_estimate", 2)
        self.compensating_input = self.DeclareVectorInputPort("compensating", 1)
        # the running step: [step index, sum F, count, disturbed]
        self._acc_index = self.DeclareDiscreteState(np.array([-1.0, 0.0, 0.0, 0.0]))
        self._seg_index = self.DeclareDiscreteState(np.zeros(6))
        f0 = baseline[0] if baseline is not None else np.nan
        self._ref_index = self.DeclareDiscreteState(
            np.array([f0, 0.0 if baseline is None else 1.0, np.nan]))
        self._out_index = self.DeclareDiscreteState(np.array([0.0, 0.0, 0.0, np.nan]))
        ticket = {self.discrete_state_ticket(self._out_index)}
        for name, k in (("mass_estimate", _MASS), ("estimate_count", _COUNT),
                        ("change_count", _CHANGES), ("change_time", _CHANGE_TIME)):
            port = self.DeclareVectorOutputPort(
                name, 1, lambda ctx, out, k=k: out.SetFromVector([self._out(ctx)[k]]),
                prerequisites_of_calc=ticket)
            setattr(self, f"{name}_output", port)
        self.baseline_known_output = self.DeclareVectorOutputPort(
            "baseline_known", 1,
            lambda ctx, out: out.SetFromVector(
                [ctx.get_discrete_state(self._ref_index).get_value()[_KNOWN]]),
            prerequisites_of_calc={self.discrete_state_ticket(self._ref_index)})
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=period, offset_sec=0.0, update=self._Update)

    def _out(self, context) -> np.ndarray:
        return context.get_discrete_state(self._out_index).get_value()

    def _estimate(self, seg, ref) -> float:
        m = (seg[_SUM_F] / seg[_N] - ref[_F0]) / self._mu_g
        return min(max(m, self._c.min_mass_kg), self._c.max_mass_kg)

    def close_step(self, f: float, t: float, seg, ref, out, disturbed: bool = False) -> None:
        """Classifies one finished whole step of mean push ``f`` [N] at time
        ``t`` [s] (``disturbed``: the compensation was blending in during it);
        updates the segment, reference and output state vectors in place (see
        the class doc)."""
        publish = False
        continuation = (seg[_N] > 0 and seg[_TENTATIVE]
                        and seg[_SIGN] * (f - seg[_FIRST_F]) > 0.5 * self._h)
        seg[_AGE] += 1
        if disturbed and not (continuation and seg[_AGE] == 1):
            return
        if seg[_N] == 0:
            publish = bool(ref[_KNOWN])
            changed = publish and abs(f - ref[_F0]) > self._h  # calibrated, loaded
            seg[:] = [1, f, f, float(changed), math.copysign(1.0, f - ref[_F0])
                      if changed else 0.0, 0.0]
            if changed:
                ref[_PREV_F] = ref[_F0]
                out[_CHANGES] += 1
                out[_CHANGE_TIME] = t
        else:
            level = seg[_SUM_F] / seg[_N]
            sign = seg[_SIGN]
            if continuation:
                seg[:] = [1, f, f, 1.0, sign, 0.0]  # the first step held part of the change
                publish = True
            elif abs(f - level) > self._h:
                if not ref[_KNOWN]:  # the level before the first change: the empty cart
                    ref[_F0], ref[_KNOWN] = level, 1.0
                ref[_PREV_F] = level
                seg[:] = [1, f, f, 1.0, math.copysign(1.0, f - level), 0.0]
                out[_CHANGES] += 1
                out[_CHANGE_TIME] = t
                publish = True
            else:
                seg[_N] += 1
                seg[_SUM_F] += f
                seg[_TENTATIVE] = 0.0
                publish = bool(ref[_KNOWN]) and seg[_N] <= self._c.window_steps
        if ref[_KNOWN]:
            out[_MASS] = self._estimate(seg, ref)
            if publish:
                out[_COUNT] += 1

    def _Update(self, context, discrete_state):
        t = context.get_time()
        acc = context.get_discrete_state(self._acc_index).get_value().copy()
        seg = context.get_discrete_state(self._seg_index).get_value().copy()
        ref = context.get_discrete_state(self._ref_index).get_value().copy()
        out = self._out(context).copy()
        k = step_index(self._steps, t)
        if k != int(acc[0]):
            done = int(acc[0])
            if (0 <= done < len(self._steps) - 1 and acc[2] > 0
                    and done >= self._c.skip_steps):
                self.close_step(acc[1] / acc[2], t, seg, ref, out, disturbed=acc[3] > 0)
            acc[:] = [k, 0.0, 0.0, 0.0]
        if 0 <= k < len(self._steps) - 1:
            acc[1] += float(self.force_estimate_input.Eval(context)[0])
            acc[2] += 1
            if self.compensating_input.Eval(context)[0] > 0.5:
                acc[3] = 1.0
        discrete_state.set_value(self._acc_index, acc)
        discrete_state.set_value(self._seg_index, seg)
        discrete_state.set_value(self._ref_index, ref)
        discrete_state.set_value(self._out_index, out)
