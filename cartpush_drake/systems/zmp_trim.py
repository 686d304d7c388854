"""ZmpTrim: a step-to-step integral on the measured ZMP, per support foot, under a load."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from cartpush_drake.estimation import plan_pauses
from cartpush_drake.gait import FootstepPlan, declare_plan_input

#: A scheduled load below this is no load [kg] (the no-load steps set the baseline).
NO_LOAD_KG = 0.05

#: A step counts only if the update saw this fraction of its ticks.
MIN_STEP_COVERAGE = 0.9

#: The longest delay before a step is used [steps].
MAX_DELAY_STEPS = 4

#: The scheduled load is steady over a step if it moves less than this
#: fraction of it (the scheduler's blend is over, or a small re-target).
STEADY_FRACTION = 0.1


@dc.dataclass
class ZmpTrimConfig:
    """The measured-ZMP trim (multibody: the robot's FSR ZMP).

    Args:
        enabled: trim the ZMP reference from the measured ZMP.
        gain: the fraction of one step's error against the no-load baseline
            corrected at the end of that step [-] (the CoP follows a trim of
            the reference one to one in statics, so 1 would correct the whole
            error in one step; in a walk the CoM cannot lean a different way
            on each step in full, so less than the whole of a trim that
            alternates from foot to foot reaches the CoP).
        min_mass_kg: the trim learns only while the scheduled load is at
            least this [kg] (its error per kilogram is ill-conditioned below).
        max_trim_m: the largest trim per foot [m].
        baseline_steps: the no-load baseline of each foot is the running
            mean of its last this many no-load steps.
        delay_steps: a step is used (for the baseline or the trim) only
            after this many further steps at the same scheduled load: a load
            put on is found a step or so later, and the steps before that
            carried it with none scheduled.
        settle_steps: whole steps of a steady scheduled load before a step
            is learnt from (the CoM's transient after the scheduler's blend).
        time_constant_s: the low-pass on the trim the reference receives [s]
            (the step-to-step update is a step of the whole window).
    """

    enabled: bool = False
    gain: float = 0.5
    min_mass_kg: float = 1.0  # [kg]
    max_trim_m: float = 0.010  # [m]
    baseline_steps: int = 8
    delay_steps: int = 2
    settle_steps: int = 1
    time_constant_s: float = 0.25  # [s]

    def validate(self) -> None:
        checks = [
            (0.0 < self.gain <= 1.0, f"trim.gain must be in (0, 1], got {self.gain}"),
            (math.isfinite(self.min_mass_kg) and self.min_mass_kg > NO_LOAD_KG,
             f"trim.min_mass_kg must be > {NO_LOAD_KG} kg, got {self.min_mass_kg}"),
            (math.isfinite(self.max_trim_m) and self.max_trim_m >= 0.0,
             f"trim.max_trim_m must be >= 0 m, got {self.max_trim_m}"),
            (self.baseline_steps >= 1,
             f"trim.baseline_steps must be >= 1, got {self.baseline_steps}"),
            (0 <= self.delay_steps <= MAX_DELAY_STEPS,
             f"trim.delay_steps must be in 0..{MAX_DELAY_STEPS}, got {self.delay_steps}"),
            (self.settle_steps >= 0, f"trim.settle_steps must be >= 0, got {self.settle_steps}"),
            (math.isfinite(self.time_constant_s) and self.time_constant_s >= 0.0,
             f"trim.time_constant_s must be >= 0 s, got {self.time_constant_s}"),
        ]
        for ok, message in checks:
            if not ok:
                raise ValueError(message)


# the state vector's layout
_K, _SUM, _N, _MMIN, _MMAX = 0, 1, 2, 3, 4
_BASE, _NBASE, _GAIN, _OUT = 5, 7, 9, 11  # each (left, right)
_STEADY, _LASTM, _MTICK = 13, 14, 15  # steps at the level; the load [kg] at the
# end of the step before; the load at the last tick
_PEND = 16  # MAX_DELAY_STEPS queued steps: (mean [m], foot 0/1, load [kg]), oldest first
_SIZE = _PEND + 3 * MAX_DELAY_STEPS


class ZmpTrim(LeafSystem):
    """Closes the loop on the measured ZMP from step to step, per support foot.

    The paper's compensation is a model: the load's push (the estimated mass
    times the robot's rolling law) leans the planned CoM by the ZMP offset.
    What the model misses (a push that differs from eq. (2)'s, or differs
    from one support foot to the other, a CoM the servos do not reach) stays
    in the measured ZMP as an offset against the plan. This system measures
    it and trims it away, with the robot's own sensors only.

    Each control period it adds the local deviation ``d`` of the
    ``zmp_measured`` input (the FSR ZMP, in the robot's belief) from the
    ``zmp_plan`` input (the controller's planned physical ZMP), along the
    plan's heading, to the current step's sum. At the end of each whole
    step of the ``plan`` (:meth:`~cartpush_drake.gait.FootstepPlan.step_boundaries`)
    the step's mean ``d̄`` belongs to its support foot ``s`` (the stance at a
    quarter of the step); stops and tight turns
    (:func:`~cartpush_drake.estimation.plan_pauses`) and partly seen steps
    are skipped. A step is used only ``delay_steps`` steps later, if the
    scheduled load stayed at its level (within 10 %) through them: a load put
    on is found a step or so after it, so the steps before carried it with
    none (or the old load) scheduled, and a change of level drops them. Then

    * a step with no load scheduled updates the foot's no-load baseline
      ``b_s`` (the running mean of its last ``baseline_steps`` such steps);
    * a step with a load ``m ≥ min_mass_kg`` scheduled, steady for more than
      ``settle_steps`` steps (the CoM's transient after the scheduler's
      blend), updates the foot's trim per kilogram
      ``g_s ← g_s − gain (d̄ − b_s) / m``, clamped to ``|g_s m| ≤ max_trim_m``.

    The output is ``g_s m(t)`` for each foot with the current scheduled
    load ``m(t)``, low-passed with ``time_constant_s``: it scales with the
    load the controller acts on, so a removal takes the trim away as the
    scheduler blends the load out, and a new load gets its share at once.
    :class:`~cartpush_drake.systems.zmp_reference.ZmpReference` adds it to
    its window by the plan's left-foot weight (so the preview leans the CoM
    for each step ahead of it) and to its ``offset``, so the controller's
    planned physical ZMP does not move: the CoM leans by the trim and the
    measured ZMP follows it back to the plan. A run without a no-load
    baseline (a loaded start) never trims.

    .. pydrake_system::

        name: ZmpTrim
        input_ports:
        - zmp_measured
        - zmp_plan
        - scheduled_mass
        - plan
        output_ports:
        - side_trim

    Ports:
        zmp_measured: the measured ZMP (x, y) [m], world frame (the robot's
            belief: its support sole on the plan).
        zmp_plan: the controller's planned physical ZMP (x, y) [m], world.
        scheduled_mass: the load the controller acts on [kg]
            (``GainScheduler.scheduled_mass``).
        plan: the footstep plan (``FootstepPlanner.plan``).
        side_trim: the trim along the walk's heading while the left and
            while the right foot supports ``(t_L, t_R)`` [m] (> 0: the ZMP
            reference and the CoM move ahead).

    Args:
        config: the gain and the gates.
        period: the control period [s].
        max_step_turn: a step whose swing foot turns by more than this [rad],
            and ``turn_settle_steps`` steps after it, are not learnt from
            (the estimator's turn pauses, ``estimator.max_step_turn_deg``);
            None: turns are learnt from. Stops never are.
        turn_settle_steps: see ``max_step_turn``.
    """

    def __init__(self, config: ZmpTrimConfig, period: float,
                 max_step_turn: float | None = None, turn_settle_steps: int = 1):
        super().__init__()
        config.validate()
        self._c = config
        self._period = float(period)
        self._max_turn = max_step_turn
        self._settle_turn = int(turn_settle_steps)
        tau = config.time_constant_s
        self._alpha = 1.0 if tau <= 0.0 else self._period / (tau + self._period)
        self.zmp_measured_input = self.DeclareVectorInputPort("zmp_measured", 2)
        self.zmp_plan_input = self.DeclareVectorInputPort("zmp_plan", 2)
        self.scheduled_mass_input = self.DeclareVectorInputPort("scheduled_mass", 1)
        self.plan_input = declare_plan_input(self)
        x0 = np.zeros(_SIZE)
        x0[_K] = -1.0
        x0[_MMIN], x0[_MMAX] = math.inf, -math.inf
        x0[_PEND:] = np.nan
        self._state_index = self.DeclareDiscreteState(x0)
        self.side_trim_output = self.DeclareVectorOutputPort(
            "side_trim", 2,
            lambda ctx, out: out.SetFromVector(self.state(ctx)[_OUT:_OUT + 2]),
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)})
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=period, offset_sec=0.0,
                                                update=self._Update)

    def state(self, context) -> np.ndarray:
        """The state vector (read-only view): the step index, the step's sum,
        sample count and scheduled-load range, the feet's baselines and
        their counts, the trims per kilogram, the output, the steady-step
        count."""
        return context.get_discrete_state(self._state_index).get_value()

    def trim_per_kg(self, context) -> np.ndarray:
        """The learnt trim per kilogram ``(g_L, g_R)`` [m/kg]."""
        return self.state(context)[_GAIN:_GAIN + 2].copy()

    def baselines(self, context) -> np.ndarray:
        """The feet's no-load baselines ``(b_L, b_R)`` [m] (NaN: not seen yet)."""
        s = self.state(context)
        return np.where(s[_NBASE:_NBASE + 2] > 0, s[_BASE:_BASE + 2], np.nan)

    def _deviation(self, context, plan: FootstepPlan, t: float) -> float:
        d = self.zmp_measured_input.Eval(context) - self.zmp_plan_input.Eval(context)
        if not plan.is_route:
            return float(d[0])
        psi = plan.heading(t)
        return float(math.cos(psi) * d[0] + math.sin(psi) * d[1])

    def close_step(self, s: np.ndarray, plan: FootstepPlan, k: int) -> None:
        """Learns from the finished step ``k`` of ``plan`` (its sums in ``s``,
        updated in place): the step joins the queue, and the step queued
        ``delay_steps`` steps ago is used."""
        b = plan.step_boundaries()
        if k + 1 >= len(b):
            return
        a, c = float(b[k]), float(b[k + 1])
        mid = 0.5 * (s[_MMIN] + s[_MMAX])
        level = STEADY_FRACTION * max(s[_MMAX], NO_LOAD_KG)
        changed = s[_MMAX] - s[_MMIN] > level or abs(mid - s[_LASTM]) > level
        s[_LASTM] = s[_MTICK]  # this step's last tick
        q = s[_PEND:].reshape(MAX_DELAY_STEPS, 3)
        if changed:  # a new load level: the queued steps may have had it unscheduled
            q[:] = np.nan
            s[_STEADY] = 0.0
            return
        s[_STEADY] += 1.0
        if s[_N] < MIN_STEP_COVERAGE * (c - a) / self._period:
            return
        side, _ = plan.support_phase(a + 0.25 * (c - a))
        if side not in ("L", "R") or _overlaps(
                plan_pauses(plan, self._max_turn, self._settle_turn), a, c):
            return
        no_load = s[_MMAX] < NO_LOAD_KG
        if not no_load and (s[_MMIN] < self._c.min_mass_kg
                            or s[_STEADY] <= self._c.settle_steps):
            return
        entries = [tuple(e) for e in q if not math.isnan(e[0])]
        entries.append((s[_SUM] / s[_N], 0.0 if side == "L" else 1.0, 0.0 if no_load else mid))
        while len(entries) > self._c.delay_steps:
            self._use(s, *entries.pop(0))
        q[:] = np.nan
        for r, e in enumerate(entries):
            q[r] = e

    def _use(self, s: np.ndarray, mean: float, side: float, m: float) -> None:
        """A queued step's mean deviation ``mean`` [m] of foot ``side`` (0: left)
        with the scheduled load ``m`` [kg] (0: none): the foot's baseline, or
        its trim's update."""
        j = int(side)
        if m < NO_LOAD_KG:
            n = min(s[_NBASE + j] + 1.0, float(self._c.baseline_steps))
            s[_BASE + j] += (mean - s[_BASE + j]) / n
            s[_NBASE + j] = n
            return
        if s[_NBASE + j] <= 0:  # no baseline (a loaded start): no trim
            return
        lim = self._c.max_trim_m / m
        g = s[_GAIN + j] - self._c.gain * (mean - s[_BASE + j]) / m
        s[_GAIN + j] = min(max(g, -lim), lim)

    def _Update(self, context, discrete_state):
        t = context.get_time()
        plan: FootstepPlan = self.plan_input.Eval(context)
        s = self.state(context).copy()
        k = int(np.searchsorted(plan.step_boundaries(), t + 1e-9, side="right")) - 1
        if k != int(s[_K]):
            if s[_K] >= 0 and s[_N] > 0:
                self.close_step(s, plan, int(s[_K]))
            s[_K], s[_SUM], s[_N] = float(k), 0.0, 0.0
            s[_MMIN], s[_MMAX] = math.inf, -math.inf
        m = float(self.scheduled_mass_input.Eval(context)[0])
        s[_SUM] += self._deviation(context, plan, t)
        s[_N] += 1.0
        s[_MMIN], s[_MMAX] = min(s[_MMIN], m), max(s[_MMAX], m)
        s[_MTICK] = m
        target = s[_GAIN:_GAIN + 2] * max(m, 0.0)
        s[_OUT:_OUT + 2] += self._alpha * (target - s[_OUT:_OUT + 2])
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(s)


def _overlaps(pauses, a: float, c: float) -> bool:
    """Whether any ``[t0, t1)`` of ``pauses`` (k, 2) [s] (None: none) meets ``[a, c)``."""
    if pauses is None or len(pauses) == 0:
        return False
    p = np.asarray(pauses, dtype=float)
    return bool(np.any((p[:, 0] < c) & (p[:, 1] > a)))
