"""GainScheduler: picks the preview gains for the estimated load, ramped."""


import dataclasses as dc
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from cartpush_drake.dynamics import zmp_offset
from cartpush_drake.preview import GainTable, PreviewGains


@dc.dataclass
class SchedulerConfig:
    """When and how the controller takes a new load into account.

    Args:
        mode: gain look-up: "nearest" (the paper), "interpolate" or "recompute".
        trigger: "none" (never compensate), "time" (at ``trigger_time``, as the
            paper's manual trigger), "auto" (when the estimate is stable) or
            "change" (every new estimate that differs from the target by more
            than ``retarget_tolerance_kg``: the estimator's detected changes,
            up or down, and their refinements).
        trigger_time: time of the "time" trigger [s].
        mass_source: "estimate" (the MassEstimator's output) or "given"
            (``given_mass_kg``, e.g. the true mass, as the paper's Fig. 7).
        given_mass_kg: the mass used with ``mass_source = "given"`` [kg].
        compensate_friction: add the friction offset to the ZMP reference.
        compensate_inertia: use the gains (output matrix) for the load.
        ramp_duration: the new mass is blended in over this time [s]
            (an abrupt switch of the gains makes a large ZMP transient).
        ramp_reference_kg: 0: every change takes ``ramp_duration``; > 0: a
            change of this size takes ``ramp_duration`` and a smaller one
            proportionally less (at least a quarter of it), and a new target in
            the same direction while a ramp runs extends that ramp instead of
            starting a new one [kg].
        stable_count: "auto": this many consecutive estimates must agree...
        stable_tolerance_kg: ...within this spread [kg]...
        min_change_kg: ...and differ from the scheduled mass by at least this [kg].
        retarget_tolerance_kg: "change": smallest difference between a new
            estimate and the target that moves the target [kg].
        initial_mass_kg: the mass the controller assumes at the start [kg].
        slope_deg: the uniform slope θ under robot and cart, uphill > 0 [deg]
            (the control stack sets it from ``floor.slope_deg`` on an
            ``incline`` floor: a planned, known slope). The ZMP offset gains
            the slope's terms of :func:`~cartpush_drake.dynamics.zmp_offset`:
            the lean ``Z_c tan θ`` and ``cart_mass_kg`` always, the scheduled
            load's ``m z_h tan θ / M_c`` with the friction offset.
        cart_mass_kg: the cart's own mass in the slope term [kg] (the control
            stack: the multibody cart's ``own_mass`` on an incline).
    """

    mode: str = "nearest"
    trigger: str = "none"
    trigger_time: float = 0.0  # [s]
    mass_source: str = "estimate"
    given_mass_kg: float = 0.0  # [kg]
    compensate_friction: bool = True
    compensate_inertia: bool = True
    ramp_duration: float = 1.5  # [s]
    ramp_reference_kg: float = 0.0  # [kg]
    stable_count: int = 3
    stable_tolerance_kg: float = 0.3  # [kg]
    min_change_kg: float = 0.5  # [kg]
    retarget_tolerance_kg: float = 0.15  # [kg]
    initial_mass_kg: float = 0.0  # [kg]
    slope_deg: float = 0.0  # [deg]
    cart_mass_kg: float = 0.0  # [kg]

    def validate(self) -> None:
        """Raise ValueError on a setting that cannot work."""
        if self.mode not in GainTable.MODES:
            raise ValueError(f"scheduler.mode must be one of {GainTable.MODES}, got {self.mode!r}")
        if self.trigger not in ("none", "time", "auto", "change"):
            raise ValueError(
                f"scheduler.trigger must be none|time|auto|change, got {self.trigger!r}")
        if not self.retarget_tolerance_kg >= 0:
            raise ValueError("scheduler.retarget_tolerance_kg must be >= 0 kg")
        if self.mass_source not in ("estimate", "given"):
            raise ValueError(
                f"scheduler.mass_source must be estimate|given, got {self.mass_source!r}"
            )
        if self.given_mass_kg < 0 or self.initial_mass_kg < 0 or self.cart_mass_kg < 0:
            raise ValueError("scheduler masses must be >= 0 kg")
        if not abs(self.slope_deg) < 30:
            raise ValueError(f"scheduler.slope_deg must be within ±30°, got {self.slope_deg}")
        if not self.ramp_reference_kg >= 0:
            raise ValueError("scheduler.ramp_reference_kg must be >= 0 kg")
        if self.ramp_duration < 0 or self.stable_count < 1:
            raise ValueError("scheduler.ramp_duration >= 0 and stable_count >= 1 needed")


def _smooth(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


class GainScheduler(LeafSystem):
    """Selects the preview gains and the friction offset for the load.

    State (discrete, updated every ``period``): the mass the ramp starts from,
    the target mass, the ramp start time, the current (ramped) mass, the first
    trigger time (NaN before), the last estimate count seen and a history of
    the last ``stable_count`` estimates.

    .. pydrake_system::

        name: GainScheduler
        input_ports:
        - mass_estimate
        - estimate_count
        output_ports:
        - gains
        - scheduled_mass
        - zmp_offset
        - trigger_time
        - target_mass
        - ramping

    Ports:
        mass_estimate: the load estimate [kg].
        estimate_count: how many estimates the estimator has published (a new
            value means a new whole-window estimate).
        gains: :class:`~cartpush_drake.preview.PreviewGains` for the ramped mass.
        scheduled_mass: the ramped mass the controller accounts for [kg].
        zmp_offset: the friction offset (x, y) for :class:`ZmpReference` [m]
            (with ``slope_deg``: plus the slope's, see :class:`SchedulerConfig`).
        trigger_time: time of the first trigger [s] (NaN before).
        target_mass: the mass the ramp moves to [kg] (changes at each trigger).
        ramping: 1 while the scheduled mass moves towards the target, else 0.
    """

    def __init__(self, table: GainTable, config: SchedulerConfig, period: float = 0.01):
        super().__init__()
        config.validate()
        self._table = table
        self._config = config
        self._memo: dict[tuple[float, float], PreviewGains] = {}
        n_hist = config.stable_count
        self.mass_estimate_input = self.DeclareVectorInputPort("mass_estimate", 1)
        self.estimate_count_input = self.DeclareVectorInputPort("estimate_count", 1)
        m0 = table.clamp(config.initial_mass_kg)
        # [m_from, m_to, t_ramp, m_now, t_trigger, last_count, ramp duration, hist...]
        s0 = np.concatenate([[m0, m0, -1e9, m0, np.nan, 0.0, config.ramp_duration],
                             np.full(n_hist, np.nan)])
        self._state_index = self.DeclareDiscreteState(s0)
        self.gains_output = self.DeclareAbstractOutputPort(
            "gains",
            lambda: AbstractValue.Make(self._gains_for(m0)),
            self._CalcGains,
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)},
        )
        self.scheduled_mass_output = self.DeclareVectorOutputPort(
            "scheduled_mass", 1, self._CalcMass,
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)},
        )
        self.zmp_offset_output = self.DeclareVectorOutputPort(
            "zmp_offset", 2, self._CalcOffset,
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)},
        )
        self.trigger_time_output = self.DeclareVectorOutputPort(
            "trigger_time", 1, self._CalcTrigger,
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)},
        )
        self.target_mass_output = self.DeclareVectorOutputPort(
            "target_mass", 1,
            lambda context, out: out.SetFromVector([self._state(context)[1]]),
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)},
        )
        self.ramping_output = self.DeclareVectorOutputPort(
            "ramping", 1, self._CalcRamping,
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index),
                                   self.time_ticket()},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=period, offset_sec=0.0, update=self._Update
        )

    # ---- gains for a mass ---------------------------------------------------
    def _gains_for(self, m: float) -> PreviewGains:
        c = self._config
        mi = m if c.compensate_inertia else 0.0
        mf = m if c.compensate_friction else 0.0
        key = (round(mi, 9), round(mf, 9))
        g = self._memo.get(key)  # a pure-function cache, not system state
        if g is None:
            base = self._table.lookup(mi, c.mode)
            pc = self._table.config
            off = zmp_offset(mf, pc.friction_coefficient, pc.robot_mass, pc.com_height, pc.lever,
                             slope_rad=math.radians(c.slope_deg), m_cart=c.cart_mass_kg)
            g = dc.replace(base, offset_x=off)
            if len(self._memo) > 4096:
                self._memo.clear()
            self._memo[key] = g
        return g

    @property
    def initial_offset_x(self) -> float:
        """The ZMP offset x at t = 0, for the initial mass [m] (0 on level
        ground without an initial load)."""
        return float(self._gains_for(self._table.clamp(self._config.initial_mass_kg)).offset_x)

    def ramp_time(self, change_kg: float) -> float:
        """How long a change of ``change_kg`` [kg] is blended in over [s]:
        ``ramp_duration``, or with ``ramp_reference_kg`` that time for a
        change of that size and proportionally less (at least a quarter) for
        a smaller one, so the compensation never changes faster than
        ``ramp_reference_kg / ramp_duration``."""
        c = self._config
        if c.ramp_reference_kg <= 0:
            return c.ramp_duration
        return c.ramp_duration * min(max(change_kg / c.ramp_reference_kg, 0.25), 1.0)

    def _state(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state_index).get_value()

    def _CalcGains(self, context, output):
        output.set_value(self._gains_for(float(self._state(context)[3])))

    def _CalcMass(self, context, output):
        output.SetFromVector([self._state(context)[3]])

    def _CalcOffset(self, context, output):
        output.SetFromVector([self._gains_for(float(self._state(context)[3])).offset_x, 0.0])

    def _CalcRamping(self, context, output):
        s = self._state(context)
        moving = abs(s[1] - s[3]) > 1e-9 or context.get_time() < s[2] + s[6]
        output.SetFromVector([1.0 if moving else 0.0])

    def _CalcTrigger(self, context, output):
        output.SetFromVector([self._state(context)[4]])

    # ---- update -------------------------------------------------------------
    def _Update(self, context, discrete_state):
        c = self._config
        t = context.get_time()
        s = self._state(context).copy()
        m_from, m_to, t_ramp, _, t_trig, last_count = s[:6]
        hist = s[7:]
        target = None
        count = float(self.estimate_count_input.Eval(context)[0])
        estimate = float(self.mass_estimate_input.Eval(context)[0])
        if count != last_count:
            s[5] = count
            hist = np.roll(hist, -1)
            hist[-1] = estimate
        if c.trigger == "time" and math.isnan(t_trig) and t >= c.trigger_time - 1e-9:
            target = c.given_mass_kg if c.mass_source == "given" else estimate
        elif c.trigger == "change" and count != last_count:
            new = c.given_mass_kg if c.mass_source == "given" else estimate
            if abs(self._table.clamp(new) - m_to) > c.retarget_tolerance_kg:
                target = new
        elif c.trigger == "auto" and count != last_count and not np.any(np.isnan(hist)):
            spread = float(hist.max() - hist.min())
            mean = float(hist.mean())
            if spread <= c.stable_tolerance_kg and abs(mean - m_to) >= c.min_change_kg:
                target = c.given_mass_kg if c.mass_source == "given" else mean
        m_now = s[3]
        if target is not None:
            new_to = self._table.clamp(target)
            ramping = t < t_ramp + s[6] and abs(m_to - m_from) > 1e-9
            if (c.ramp_reference_kg > 0 and ramping
                    and (new_to - m_from) * (m_to - m_from) > 0):
                m_to = new_to  # a refinement in the same direction: the ramp goes on
            else:
                m_from, m_to, t_ramp = m_now, new_to, t
            if math.isnan(t_trig):
                s[4] = t
            s[6] = self.ramp_time(abs(m_to - m_from))
        if s[6] > 0:
            blend = _smooth((t - t_ramp) / s[6])
        else:
            blend = 1.0
        m_now = m_from + (m_to - m_from) * blend
        s[0], s[1], s[2], s[3] = m_from, m_to, t_ramp, m_now
        s[7:] = hist
        discrete_state.set_value(self._state_index, s)
