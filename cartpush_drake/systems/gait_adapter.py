"""GaitAdapter: the step length the feasibility map says carries the estimated load."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from cartpush_drake.feasibility_map import load_table, max_load


@dc.dataclass
class GaitAdapterConfig:
    """The gait that adapts to the load (on the straight walk).

    Args:
        enabled: adapt the step length to the estimated load.
        margin_kg: a step length is chosen only if the map carries the
            estimate plus this [kg] (default: the map's own resolution).
        map_file: the feasibility map (a ``feasibility.json``); "" the one
            bundled with the package.
    """

    enabled: bool = False
    margin_kg: float = 0.25  # [kg]
    map_file: str = ""

    def validate(self) -> None:
        if not (math.isfinite(self.margin_kg) and self.margin_kg >= 0.0):
            raise ValueError(f"adapt.margin_kg must be >= 0 kg, got {self.margin_kg}")


def map_axes(table: dict) -> tuple[list[float], list[float], list[float]]:
    """The map's grid ``(c_rr, slope_deg, step_length_m)``, each sorted."""
    cells = table["cells"]
    return tuple(sorted({float(c[k]) for c in cells})
                 for k in ("c_rr", "slope_deg", "step_length_m"))


def map_coverage(table: dict, mu: float, slope_deg: float, nominal_step: float) -> str | None:
    """Why the map cannot choose a gait for this walk (one line), or None when it
    can: the robot's ``mu`` above the map's largest C_rr (below its smallest
    the smallest serves: a rougher floor carries less), ``slope_deg`` or the
    walk's ``nominal_step`` outside the map's range."""
    c_axis, s_axis, l_axis = map_axes(table)
    if not mu <= c_axis[-1] + 1e-12:
        return (f"the robot's mu {mu:g} is above the feasibility map's C_rr range "
                f"({c_axis[0]:g} to {c_axis[-1]:g})")
    if not s_axis[0] - 1e-12 <= slope_deg <= s_axis[-1] + 1e-12:
        return (f"the slope {slope_deg:g}° is outside the feasibility map "
                f"({s_axis[0]:g} to {s_axis[-1]:g}°)")
    if not l_axis[0] - 1e-12 <= nominal_step <= l_axis[-1] + 1e-12:
        return (f"walk.step_length {nominal_step:g} m is outside the feasibility map "
                f"({l_axis[0]:g} to {l_axis[-1]:g} m)")
    return None


class GaitAdapter(LeafSystem):
    """Chooses the step length from the estimated load by the feasibility map.

    The map (:func:`cartpush_drake.feasibility_map.max_load`: the largest load a
    floor's rolling coefficient, a slope and a step length carry, measured in
    full physics with a 5 mm ZMP margin, never more than a measured
    neighbour) is read at the robot's own mu and slope. Each control period,
    when the ``mass_estimate`` input changed, the output ``step_length`` is
    the longest of the candidate step lengths (the nominal one and the map's
    shorter ones) whose limit is at least the estimate plus ``margin_kg``;
    the footstep planner replans from the next footstep not yet lifted.
    A lighter estimate (a removal) gives the longer gait back. When no
    candidate carries the estimate the robot stops with the cart (step length
    0: it steps in place and the cart stands) and ``overloaded`` is 1, both
    latched for the rest of the run: a cart at rest has no rolling drag, so
    the estimator cannot tell a removal from the stop. A cell capped at the
    map's top load ("at least") sets no limit. Before the first change the
    output is NaN (the planner keeps its plan).

    .. pydrake_system::

        name: GaitAdapter
        input_ports:
        - mass_estimate
        output_ports:
        - step_length
        - overloaded

    Ports:
        mass_estimate: the estimated load [kg] (the scheduler's target mass:
            the load the controller acts on).
        step_length: the commanded step length [m] (NaN: no command yet), for
            ``FootstepPlanner.step_length``.
        overloaded: 1 while the estimate is beyond every candidate's limit,
            else 0.

    Args:
        config: the margin and the map.
        nominal_step: the walk's own step length [m], the longest candidate.
        mu: the floor's rolling coefficient the robot believes [-]; below the
            map's smallest the smallest is used (a rougher floor carries
            less: conservative).
        slope_deg: the slope the robot believes, uphill > 0 [deg].
        period: the update period [s].

    Where the map does not cover the walk (:func:`map_coverage`) the adapter
    never commands (:attr:`uncovered` says why; :attr:`limits` is empty).
    """

    def __init__(self, config: GaitAdapterConfig, nominal_step: float, mu: float,
                 slope_deg: float, period: float = 0.01):
        super().__init__()
        config.validate()
        self._config = config
        self._table = load_table(config.map_file or None)
        #: why the map does not cover this walk (None: it does)
        self.uncovered = map_coverage(self._table, mu, slope_deg, nominal_step)
        c_axis, _, l_axis = map_axes(self._table)
        #: (step length [m], largest load [kg]) per candidate, longest first
        self.limits: list[tuple[float, float]] = []
        if self.uncovered is None:
            mu_map = max(float(mu), c_axis[0])
            steps = sorted({float(nominal_step)}
                           | {v for v in l_axis if v < nominal_step - 1e-12}, reverse=True)
            top = float(self._table["settings"]["max_load_kg"])
            self.limits = [(v, max_load(mu_map, float(slope_deg), v, self._table))
                           for v in steps]
            # every corner capped ("at least the grid's top load"): no limit known
            self.limits = [(v, math.inf if lim >= top - 1e-9 else lim) for v, lim in self.limits]
        self.mass_estimate_input = self.DeclareVectorInputPort("mass_estimate", 1)
        # state: [commanded step length (NaN: none), overloaded, last estimate (NaN)]
        self._state_index = self.DeclareDiscreteState(np.array([np.nan, 0.0, np.nan]))
        self.step_length_output = self.DeclareVectorOutputPort(
            "step_length", 1,
            lambda ctx, out: out.SetFromVector([self._state(ctx)[0]]),
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)})
        self.overloaded_output = self.DeclareVectorOutputPort(
            "overloaded", 1,
            lambda ctx, out: out.SetFromVector([self._state(ctx)[1]]),
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)})
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=period, offset_sec=0.0,
                                                update=self._Update)

    def choose(self, mass_kg: float) -> tuple[float, bool]:
        """``(step length [m], overloaded)`` for an estimate ``mass_kg`` [kg]:
        the longest candidate whose limit is at least ``mass_kg + margin_kg``,
        else ``(0.0, True)``."""
        if not self.limits:
            return math.nan, False
        need = float(mass_kg) + self._config.margin_kg
        for step, limit in self.limits:
            if limit >= need - 1e-9:
                return step, False
        return 0.0, True

    def _state(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state_index).get_value()

    def _Update(self, context, discrete_state):
        s = self._state(context)
        m = float(self.mass_estimate_input.Eval(context)[0])
        if m == s[2] or math.isnan(m) or not self.limits or s[1] > 0.5:
            return  # no change, no map, or stopped (latched)
        step, over = self.choose(m)
        if math.isnan(s[0]) and step == self.limits[0][0]:
            step = np.nan  # the nominal gait, never changed: no command
        new = np.array([step, 1.0 if over else 0.0, m])
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(new)
