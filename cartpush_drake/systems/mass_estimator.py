"""MassEstimator: the load from the push over whole-step windows (paper eq. 3)."""


import dataclasses as dc
import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from cartpush_drake.dynamics import GRAVITY
from cartpush_drake.estimation import (
    WholeStepMeans,
    along_heading,
    calibrated_mass,
    plan_pauses,
    sample_weight,
    validate_calibration,
)
from cartpush_drake.gait import declare_plan_input


@dc.dataclass
class MassEstimatorConfig:
    """Parameters of the mass estimator.

    Args:
        mode: ``"windows"`` (:class:`MassEstimator`: the paper's whole-step
            windows against the empty-cart baseline, the first window) or
            ``"changes"`` (``LoadChangeEstimator``:
            loads that come and go at any time, detected step by step).
        window_steps: steps per averaging window (the paper: 4 steps ≈ 3 s);
            ``changes``: the steps after a change whose estimates are published.
        skip_steps: steps after the walk starts that are not used (start-up).
        friction_coefficient: mu of eq. 3 [-].
        slope_deg: floor slope, uphill in the walking direction [deg].
        min_mass_kg, max_mass_kg: the estimate is clamped to this range
            (the gain table's) [kg].
        change_threshold_kg: ``changes``: a whole step whose mean push differs
            from the current level by more than this load's friction
            (``change_threshold_kg · mu g``) is a change [kg].
        change_sigma_factor: ``changes``: the threshold grows to this many
            standard deviations of the current level's whole-step values once
            it has 3 steps, when that is larger (a noisy walk) [-]; 0: fixed.
        change_per_side: ``changes``: the step scatter is taken about each
            side's (left, right) own mean, and until the walk's left-right
            offset is known (the first level has steps of both sides) a step
            of a side the level has no step of yet joins the level untested
            (a lopsided walk's offset is neither noise nor a change).
        calibration_file: a file of ``cartpush-drake calibrate`` (the
            empty-cart push and acceleration): the estimator knows the baseline
            from the start and estimates the absolute load from its first steps
            (a cart that starts loaded). Empty: the first window (``windows``)
            or the level before the first change (``changes``) is the empty cart.
            A relative path is relative to the scenario file.
        gravity: g [m/s²].
        rolling_gate: weight each sample by "the cart rolls", from leg
            odometry (:class:`~cartpush_drake.systems.rolling_gate.RollingGate`,
            multibody only): a cart at rest has no rolling drag, so eq. (3)
            holds only while it rolls. Off: every sample weighs 1 (the paper).
        rolling_speed_low_mps, rolling_speed_high_mps: the gate's weight ramp,
            0 below the low and 1 above the high hand speed [m/s].
        first_step_provisional: ``changes``: the walk's first step (after
            ``skip_steps``) counts in the first level only until a step of
            its own side that was tested against the level joins it (the
            start-up pushes unlike the walk; a load put on before that step
            has company still finds the empty cart's level there).
        provisional_steps: ``changes``, with ``first_step_provisional``: 1
            (the walk's first step is provisional) or 2 (its first step of
            each side: the cart is still leaving rest in the second).
        change_pair_sigma_factor: ``changes``: two successive tested steps
            that both lie beyond the threshold or this many standard
            deviations of the step scatter (the one the first was tested
            with), whichever is larger, on the same side of the level are a
            change at the first of them, when neither alone passes the
            single-step test (a load too small for ``change_sigma_factor``
            against a scatter the start-up inflated, which would otherwise
            join the level step by step and raise its scatter further) [-];
            0: off.
        blend_step_provisional: ``changes``: a continuation found on a step
            the compensation disturbed (the step right after a change, the
            blend just begun) counts in the new level only until a step of
            its own side joins it: the robot's own compensation moves the
            cart during that step, so its push is not the load's, and a
            level of that side made of it alone makes the first whole step
            of the side a change.
        publish_confirmed: ``changes``: a change is published by the step
            after it (a continuation, or a step that joins its level), not by
            the step that held it: that step may have held the change only
            in part (a load put on mid-step carries its push for part of the
            step's mean), so its value is not the load's. The scheduler then
            acts one step later, on a whole step; a change the next step
            undoes (an outlier step) is never published. With a calibration
            the first level is published from its second step.
        min_step_weight: a step whose total sample weight is below this
            fraction of its samples is skipped (too little of it rolled) [-];
            with every weight 1 no step is skipped.
        max_step_turn_deg: a step of a route whose swing foot turns by more
            than this, and the ``turn_settle_steps`` steps after it, belong to
            no step, like a stop (:func:`cartpush_drake.estimation.plan_pauses`:
            in a tight turn the rolling law does not hold); each foot swings
            every other step, so at 4 cm steps 6° is a turn of radius 0.76 m;
            ``.inf`` keeps every step [deg].
        turn_settle_steps: the steps after a turn that are left out with it
            (the cart coming back to its straight speed, the observer's lag).
        mass_calibration: the robot's own calibration with known loads on
            its floor, pairs ``[estimate, true load]`` [kg] (increasing): the
            published ``mass_estimate`` is the estimate mapped through them
            (:func:`~cartpush_drake.estimation.calibrated_mass`: piecewise
            linear through the origin, proportional beyond the last pair);
            the change detection itself works on the unmapped estimate.
            Empty (the default): published as estimated.
    """

    mode: str = "windows"
    window_steps: int = 4
    skip_steps: int = 1
    friction_coefficient: float = 0.07  # [-]
    slope_deg: float = 0.0  # [deg]
    min_mass_kg: float = 0.0  # [kg]
    max_mass_kg: float = 8.0  # [kg]
    change_threshold_kg: float = 0.4  # [kg]
    change_sigma_factor: float = 0.0  # [-]
    change_per_side: bool = False
    calibration_file: str = ""
    gravity: float = GRAVITY  # [m/s²]
    rolling_gate: bool = False
    rolling_speed_low_mps: float = 0.002  # [m/s]
    rolling_speed_high_mps: float = 0.008  # [m/s]
    min_step_weight: float = 0.25  # [-]
    first_step_provisional: bool = False
    provisional_steps: int = 1
    change_pair_sigma_factor: float = 0.0  # [-]
    blend_step_provisional: bool = False
    publish_confirmed: bool = False
    max_step_turn_deg: float = 6.0  # [deg]
    turn_settle_steps: int = 1
    mass_calibration: list[list[float]] = dc.field(default_factory=list)  # [kg]

    @property
    def max_step_turn(self) -> float:
        """``max_step_turn_deg`` in radians."""
        return math.radians(self.max_step_turn_deg)

    def validate(self) -> None:
        if self.mode not in ("windows", "changes"):
            raise ValueError(f"estimator.mode must be windows|changes, got {self.mode!r}")
        if not self.change_threshold_kg > 0:
            raise ValueError("estimator.change_threshold_kg must be > 0 kg")
        if not 0.0 <= self.change_sigma_factor <= 10.0:
            raise ValueError("estimator.change_sigma_factor must be in [0, 10]")
        if self.provisional_steps not in (1, 2):
            raise ValueError("estimator.provisional_steps must be 1 or 2, got "
                             f"{self.provisional_steps}")
        if not 0.0 <= self.change_pair_sigma_factor <= 10.0:
            raise ValueError("estimator.change_pair_sigma_factor must be in [0, 10], got "
                             f"{self.change_pair_sigma_factor}")
        if self.window_steps < 1 or self.skip_steps < 0:
            raise ValueError("estimator.window_steps >= 1 and skip_steps >= 0 needed")
        if self.friction_coefficient <= 0:
            raise ValueError("estimator.friction_coefficient must be > 0")
        if self.max_mass_kg < self.min_mass_kg:
            raise ValueError("estimator.max_mass_kg must be >= min_mass_kg")
        validate_calibration(self.mass_calibration, "estimator.mass_calibration")
        if not 0.0 <= self.rolling_speed_low_mps <= self.rolling_speed_high_mps:
            raise ValueError("estimator.rolling_speed_low_mps must be in "
                             "[0, rolling_speed_high_mps]")
        if not 0.0 < self.min_step_weight <= 1.0:
            raise ValueError("estimator.min_step_weight must be in (0, 1]")
        if not self.max_step_turn_deg > 0.0:  # NaN too
            raise ValueError("estimator.max_step_turn_deg must be > 0 deg (.inf: keep "
                             f"every step), got {self.max_step_turn_deg}")
        if self.turn_settle_steps < 0:
            raise ValueError("estimator.turn_settle_steps must be >= 0, got "
                             f"{self.turn_settle_steps}")


class MassEstimator(LeafSystem):
    """Eq. (3) over whole-step windows, against the empty-cart baseline.

    The samples of each step (from one step boundary of the plan to the next)
    are averaged; after every step the window of the last ``window_steps``
    steps gives ``F̄`` and ``ā``. The first complete window (after
    ``skip_steps``) is the empty-cart baseline ``F̄₀`` (cart friction, sensor
    bias); every later window gives

        m̂ = (F̄ − F̄₀) / (mu g cos θ + g sin θ + ā − ā₀),

    clamped to ``[min_mass_kg, max_mass_kg]``. The mean acceleration enters
    against the baseline's, ``ā − ā₀``: a measured ā carries the
    accelerometer and tilt biases, which the difference cancels.

    .. pydrake_system::

        name: MassEstimator
        input_ports:
        - force_estimate
        - com_acc_measured
        - sample_weight
        - plan
        output_ports:
        - mass_estimate
        - estimate_count
        - window_force

    Ports:
        force_estimate: the push (F_x, F_y) [N]; only x is used.
        com_acc_measured: CoM acceleration (x, y, z) [m/s²]; its component
            along the plan's heading is used (x on the straight walk).
        sample_weight: the weight w in [0, 1] of this tick's samples [-]
            (optional: unconnected, every sample weighs 1). A step's means are
            weighted, ``Σ w F / Σ w``; a step with ``Σ w`` below
            ``min_step_weight`` times its number of samples is skipped.
        plan: the footstep plan (``FootstepPlanner.plan``): its step
            boundaries and stops (``stand_pauses``), read at every tick,
            delimit the whole steps.
        mass_estimate: the latest load estimate [kg] (0 until the first).
        estimate_count: how many estimates were published so far.
        window_force: (baseline F̄₀, latest window F̄) [N] (NaN until known).

    Args:
        config: the parameters.
        period: update period [s].
        baseline: the empty-cart ``(F̄₀ [N], ā₀ [m/s²])`` of a calibration; then
            the first window already gives an estimate.
    """

    def __init__(self, config: MassEstimatorConfig, period: float = 0.01,
                 baseline: tuple[float, float] | None = None):
        super().__init__()
        config.validate()
        self._c = config
        n = config.window_steps
        self.force_estimate_input = self.DeclareVectorInputPort("force_estimate", 2)
        self.com_acc_measured_input = self.DeclareVectorInputPort("com_acc_measured", 3)
        self.sample_weight_input = self.DeclareVectorInputPort("sample_weight", 1)
        self.plan_input = declare_plan_input(self)
        # the running step's weighted sums of F and a (see WholeStepMeans)
        self._means = WholeStepMeans(config.skip_steps, config.min_step_weight)
        self._acc_index = self.DeclareDiscreteState(self._means.initial())
        # ring of the last n step means: F (n), a (n), then number filled
        self._ring_index = self.DeclareDiscreteState(np.zeros(2 * n + 1))
        # [baseline F, baseline a, latest window F, estimate, count]
        f0, a0 = baseline if baseline is not None else (np.nan, np.nan)
        self._est_index = self.DeclareDiscreteState(np.array([f0, a0, np.nan, 0.0, 0.0]))
        self.mass_estimate_output = self.DeclareVectorOutputPort(
            "mass_estimate", 1,
            lambda ctx, out: out.SetFromVector(
                [calibrated_mass(float(self._est(ctx)[3]), config.mass_calibration)]),
            prerequisites_of_calc={self.discrete_state_ticket(self._est_index)},
        )
        self.estimate_count_output = self.DeclareVectorOutputPort(
            "estimate_count", 1,
            lambda ctx, out: out.SetFromVector([self._est(ctx)[4]]),
            prerequisites_of_calc={self.discrete_state_ticket(self._est_index)},
        )
        self.window_force_output = self.DeclareVectorOutputPort(
            "window_force", 2,
            lambda ctx, out: out.SetFromVector(self._est(ctx)[[0, 2]]),
            prerequisites_of_calc={self.discrete_state_ticket(self._est_index)},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=period, offset_sec=0.0, update=self._Update
        )

    def _est(self, context) -> np.ndarray:
        return context.get_discrete_state(self._est_index).get_value()

    def _Update(self, context, discrete_state):
        c = self._c
        n = c.window_steps
        t = context.get_time()
        acc = context.get_discrete_state(self._acc_index).get_value().copy()
        ring = context.get_discrete_state(self._ring_index).get_value().copy()
        est = self._est(context).copy()
        plan = self.plan_input.Eval(context)  # the live plan's
        steps = plan.step_boundaries()

        def sample():
            psi = plan.heading(t)  # the push and the acceleration along the heading
            f = self.force_estimate_input.Eval(context)
            a = self.com_acc_measured_input.Eval(context)
            return (sample_weight(self.sample_weight_input, context),
                    along_heading(float(f[0]), float(f[1]), psi),
                    along_heading(float(a[0]), float(a[1]), psi), False)

        step = self._means.update(acc, t, steps, sample, plan_pauses(
            plan, self._c.max_step_turn, self._c.turn_settle_steps))
        if step is not None:  # a whole step of the walk finished
            ring[:n] = np.roll(ring[:n], -1)
            ring[n : 2 * n] = np.roll(ring[n : 2 * n], -1)
            ring[n - 1] = step.mean_f
            ring[2 * n - 1] = step.mean_a
            ring[2 * n] = min(ring[2 * n] + 1, n)
            if ring[2 * n] >= n:
                f_bar = float(np.mean(ring[:n]))
                a_bar = float(np.mean(ring[n : 2 * n]))
                if math.isnan(est[0]):
                    est[0], est[1] = f_bar, a_bar
                else:
                    th = math.radians(c.slope_deg)
                    # ā − ā₀: the accelerometer/tilt bias cancels against
                    # the baseline window (over whole steps the true ā ≈ 0)
                    denom = (c.friction_coefficient * c.gravity * math.cos(th)
                             + c.gravity * math.sin(th) + (a_bar - est[1]))
                    m = (f_bar - est[0]) / denom
                    est[3] = min(max(m, c.min_mass_kg), c.max_mass_kg)
                    est[4] += 1
                est[2] = f_bar
        discrete_state.set_value(self._acc_index, acc)
        discrete_state.set_value(self._ring_index, ring)
        discrete_state.set_value(self._est_index, est)
