"""What the estimation side's systems share: whole-step means, the sample
weight, and the sensor-fault vocabulary.

The systems of :mod:`cartpush_drake.systems` do not import one another; what
several of them need lives here, below them:

* :class:`WholeStepMeans`: the weighted means of two signals over each whole
  step of the footstep plan, kept in a discrete-state vector (the mass
  estimators' step means, paper eq. 3 over whole steps);
* :func:`sample_weight`: a tick's weight from an optional ``sample_weight``
  input port (the rolling gate, the sensor-health monitor);
* :func:`along_heading`: a world (x, y) vector's component along the plan's
  heading (the estimators' push and acceleration on a turning walk);
* :data:`FAULT_SENSORS`, :data:`FAULT_KINDS` and :class:`SensorFault`: the
  scenario's ``sensors.faults`` entries, injected by the sensor systems
  (:mod:`~cartpush_drake.systems.fsr_sensors`,
  :mod:`~cartpush_drake.systems.imu`) and found by the detectors.
"""

from __future__ import annotations

import dataclasses as dc
import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from cartpush_drake.gait import in_pause, merge_intervals, step_index
from cartpush_drake.robots import nao as nao_model

#: What a sensor fault can name: an FSR, the gyrometer, or every sensor (dropout).
FAULT_SENSORS = (*nao_model.FSR_NAMES, "imu_gyro", "all")
#: The fault kinds (see :class:`SensorFault`).
FAULT_KINDS = ("dead", "stuck", "drift", "dropout")


@dc.dataclass
class SensorFault:
    """One entry of the scenario's ``sensors.faults`` (multibody): a fault
    injected in the simulated sensor after its sensor model and before latency
    and tare (:mod:`~cartpush_drake.systems.fsr_sensors`,
    :mod:`~cartpush_drake.systems.imu`), which the FSR fault detector and the
    sensor-health monitor are to find.

    Args:
        sensor: an FSR (``l_fsr_front_left`` … ``r_fsr_rear_right``, the
            order of ``nao.FSR_NAMES``), ``imu_gyro`` (the angular velocity)
            or ``all`` (every FSR and the whole IMU; dropout only).
        kind: ``dead`` (reads 0 from ``start``), ``stuck`` (holds ``size``, or
            without it the reading of the last tick before ``start``),
            ``drift`` (a bias growing at ``size`` from ``start``), ``dropout``
            (the readings are not updated, held, from ``start`` for ``size``
            seconds).
        start: when the fault begins [s].
        size: stuck: the value held [N; gyro rad/s]; drift: the rate [N/s;
            gyro rad/s per s, each axis]; dropout: the duration [s]; dead:
            unused (leave it out).
    """

    sensor: str = ""
    kind: str = "dead"
    start: float = 0.0  # [s]
    size: float | None = None  # [N] | [N/s] | [s] (see kind)

    def validate(self, where: str = "fault") -> None:
        """Raise ValueError (one line, naming ``where``) on an entry that
        cannot be injected."""
        s, k, size = self.sensor, self.kind, self.size
        checks = (
            (s in FAULT_SENSORS, f".sensor: unknown sensor {s!r} (one of: "
                                 f"{', '.join(FAULT_SENSORS)})"),
            (k in FAULT_KINDS, f".kind must be {'|'.join(FAULT_KINDS)}, got {k!r}"),
            (s != "all" or k == "dropout", ": sensor 'all' needs kind: dropout"),
            (0.0 <= self.start < math.inf, f".start must be >= 0 s, got {self.start}"),
            (size is None or math.isfinite(size), ".size must be finite"),
            (k != "dead" or size is None, ": a dead sensor takes no size"),
            (k != "stuck" or size is None or size >= 0 or s == "imu_gyro",
             ".size: a stuck FSR value must be >= 0 N"),
            (k != "drift" or size is not None,
             ": drift needs size, the rate [N/s] (gyro: rad/s per s)"),
            (k != "dropout" or (size is not None and size > 0),
             ": dropout needs size > 0, its duration [s]"))
        for ok, message in checks:
            if not ok:
                raise ValueError(where + message)


def calibrated_mass(m: float, points) -> float:
    """The estimate ``m`` [kg] mapped through a calibration's ``points``,
    pairs ``(estimate, true load)`` [kg] with increasing estimates:
    piecewise linear through (0, 0) and the points, proportional to the last
    point beyond it (``m · true / estimate``) and to the first below 0; no
    points: ``m`` itself."""
    if not points:
        return m
    x = [0.0] + [float(p[0]) for p in points]
    y = [0.0] + [float(p[1]) for p in points]
    if m >= x[-1]:
        return m * y[-1] / x[-1]
    if m <= 0.0:
        return m * y[1] / x[1]
    return float(np.interp(m, x, y))


def validate_calibration(points, where: str) -> None:
    """Raise ValueError unless ``points`` (at ``where``) are pairs of
    positive numbers [kg] with strictly increasing estimates and true loads."""
    ok = all(len(p) == 2 and all(math.isfinite(float(v)) and float(v) > 0.0 for v in p)
             for p in points)
    if ok:
        xs, ys = [float(p[0]) for p in points], [float(p[1]) for p in points]
        ok = bool(np.all(np.diff(xs) > 0.0) and np.all(np.diff(ys) > 0.0))
    if not ok:
        raise ValueError(f"{where} must be pairs [estimate, true load] of positive kg, "
                         f"both increasing, got {points!r}")


def sample_weight(port, context) -> float:
    """The weight of this tick's samples from the optional ``sample_weight``
    input ``port``: 1.0 when it is not connected (or NaN), else its value
    clipped to [0, 1] (a weight of 1 leaves a sum bit-identical to the unweighted one)."""
    if not port.HasValue(context):
        return 1.0
    w = float(port.Eval(context)[0])
    return 1.0 if math.isnan(w) else min(max(w, 0.0), 1.0)


def along_heading(x: float, y: float, psi: float) -> float:
    """The component of the world vector (``x``, ``y``) along the heading
    ``psi`` [rad] (:meth:`cartpush_drake.gait.FootstepPlan.heading`):
    ``x cos ψ + y sin ψ``; ``x`` itself when ``psi`` is exactly 0 (the straight
    walk's values unchanged, bit for bit)."""
    if psi == 0.0:
        return x
    return x * math.cos(psi) + y * math.sin(psi)


class WholeStep(NamedTuple):
    """A finished whole step of :class:`WholeStepMeans`.

    Args:
        index: the step's index in the plan.
        mean_f: the weighted mean of the first signal, ``Σ w f / Σ w``.
        mean_a: the weighted mean of the second signal, ``Σ w a / Σ w``.
        flagged: a tick of the step raised the flag.
    """

    index: int
    mean_f: float
    mean_a: float
    flagged: bool


def plan_pauses(plan, max_turn: float | None = None, settle_steps: int = 1):
    """The intervals of ``plan`` that belong to no step of the estimators: its
    stops (:meth:`cartpush_drake.gait.FootstepPlan.stand_pauses`) and, with
    ``max_turn`` [rad], its tight turns with ``settle_steps`` steps after each
    (:meth:`~cartpush_drake.gait.FootstepPlan.turn_pauses`), merged into
    disjoint ``[t0, t1)`` intervals (k, 2) [s] in time order; None for a
    plan-like object without stops (only step boundaries).

    Eq. (3)'s rolling law F = mu N + m a along the heading is a straight (or
    gently curved) walk's: in a tight turn the fixed axle's inner wheel
    nearly stands, the casters swing round and the cart slows and speeds up
    from step to step, so a turning step's push measures no load."""
    pauses = getattr(plan, "stand_pauses", None)
    if pauses is None:
        return None
    stops = pauses()
    if max_turn is None:
        return stops
    turns = plan.turn_pauses(max_turn, settle_steps)
    if len(turns) == 0:
        return stops
    if len(stops) == 0:
        return turns
    return plan.memo(("estimator_pauses", float(max_turn), int(settle_steps)),
                     lambda: merge_intervals(np.vstack([stops, turns])))


def step_is_right(plan, index: int) -> bool | None:
    """Whether step ``index`` of ``plan`` swings the right foot (None: a
    plan-like object without footsteps)."""
    steps = getattr(plan, "footsteps", None)
    return None if steps is None or not 0 <= index < len(steps) else steps[index].side == "R"


#: The step index of a tick in a stop of the walk (no step).
_PAUSED = -2


class WholeStepMeans:
    """Weighted means of two signals ``f`` and ``a`` over each whole step of a
    footstep plan, accumulated tick by tick in a discrete-state vector.

    A step runs from one step boundary of the plan to the next; a tick belongs
    to the step :func:`cartpush_drake.gait.step_index` gives for its time among
    the boundaries passed at that tick (the live plan's, read from its port
    by the estimator at every tick, so a step closes on the plan in force at
    its end), but a step ends where a stop of the walk begins (a stand between
    two bouts of steps, :meth:`cartpush_drake.gait.FootstepPlan.stand_pauses`):
    the ticks of a stop belong to no step. The
    state vector (:meth:`initial`, layout ``[step index, Σ w f, Σ w a, Σ w,
    flag, ticks]``) holds the running step. At the first tick of a new step
    the finished one is returned by :meth:`update` when it is a whole step of
    the walk: not before the first boundary or after the last, not among the
    first ``skip_steps``, with ``Σ w > 0`` and ``Σ w`` at least
    ``min_step_weight`` times its number of ticks.

    Args:
        skip_steps: steps after the walk starts that are not returned.
        min_step_weight: the smallest mean weight of a returned step [-].
    """

    #: The state vector's size.
    SIZE = 6
    _STEP, _SUM_F, _SUM_A, _SUM_W, _FLAG, _TICKS = range(6)

    def __init__(self, skip_steps: int = 0, min_step_weight: float = 0.0):
        self._skip = int(skip_steps)
        self._min_w = float(min_step_weight)

    @staticmethod
    def initial() -> np.ndarray:
        """The state vector before the first tick (no running step)."""
        return np.array([-1.0, 0.0, 0.0, 0.0, 0.0, 0.0])

    @staticmethod
    def tick_step(t: float, step_times, pauses=None) -> int:
        """The step a tick at ``t`` [s] belongs to (see :meth:`update`): its
        index among ``step_times``, or a negative number in a stop of the walk."""
        return _PAUSED if pauses is not None and in_pause(pauses, t) else step_index(step_times, t)

    def update(self, acc: np.ndarray, t: float, step_times,
               sample: Callable[[], tuple[float, float, float, bool]],
               pauses=None) -> WholeStep | None:
        """One tick at time ``t`` [s] on the state vector ``acc`` (in place).

        Args:
            acc: the state vector (see the class doc).
            t: the tick's time [s].
            step_times: start time of every step, and the end of the last [s]
                (:meth:`cartpush_drake.gait.FootstepPlan.step_boundaries` of
                the plan in force at ``t``).
            sample: called only for a tick inside the walk: ``(w, f, a,
                flag)``, the tick's weight in [0, 1], its two samples and
                whether it raises the step's flag.
            pauses: the walk's stops, (k, 2) intervals ``[t0, t1)`` [s]
                (:meth:`cartpush_drake.gait.FootstepPlan.stand_pauses`; None:
                none). A tick in a stop belongs to no step: the running step
                (a bout's closing step) finishes at the stop's first tick, and
                the feet standing there are never sampled (a cart at rest has
                no rolling drag).

        Returns:
            The step that ``t`` finished, when it is a whole step of the walk
            (see the class doc), else None.
        """
        n = len(step_times) - 1
        k = self.tick_step(t, step_times, pauses)
        finished = None
        if k != int(acc[self._STEP]):
            done = int(acc[self._STEP])
            w = acc[self._SUM_W]
            if (0 <= done < n and w > 0 and done >= self._skip
                    and w >= self._min_w * acc[self._TICKS]):
                finished = WholeStep(done, acc[self._SUM_F] / w, acc[self._SUM_A] / w,
                                     bool(acc[self._FLAG] > 0))
            acc[:] = [k, 0.0, 0.0, 0.0, 0.0, 0.0]
        if 0 <= k < n:
            w, f, a, flag = sample()
            acc[self._SUM_F] += w * f
            acc[self._SUM_A] += w * a
            acc[self._SUM_W] += w
            acc[self._TICKS] += 1
            if flag:
                acc[self._FLAG] = 1.0
        return finished
