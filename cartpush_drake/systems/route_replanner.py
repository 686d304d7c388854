"""RouteReplanner: the cart's route planned again when the estimated load changes.

A route the robot plans itself (``route.plan``,
:class:`~cartpush_drake.routes.RoutePlanRequest`) is planned before the walk
for the load the robot is told (:func:`~cartpush_drake.path_planning.plan_route`
on the floor map, with the feasibility map's limits). During the walk the
mass estimator's published estimate may differ: a load put on or taken off.
At each newly published estimate this system compares it with the load the
route in force was planned for; when ``replan_confirm`` estimates in a row
differ from it by ``replan_threshold_kg`` or more, on the same side, it plans
again for the latest (a single estimate read across a turn does not):

* **where from**: the footsteps that lift within ``lead_steps`` step periods
  are kept (a swing under way, and the next steps, are never moved); the new
  route starts where one of the next kept footsteps lands on the route in
  force (footstep ``keep − 1``), at the first such landing where the path's
  heading is one of the planning lattice's (a straight of the planned route;
  on an arc it waits for the straight after it). The branch pose is the cart
  frame C's planned pose there.
* **what**: :func:`~cartpush_drake.path_planning.plan_route` from that pose to
  the goal with the new load: the fastest route and gait (step length) that
  the map says carries it, perhaps the way round a patch the heavier load
  cannot cross, or, after a removal, the short way again.
* **if nothing carries it**: the route ends at the branch pose (the feet
  close there, the cart stands), ``infeasible`` is 1 and the planner's
  one-line reason is logged as a warning: the robot stops with the cart
  rather than walking where the map says it falls. It plans no more then.

The result is a :class:`~cartpush_drake.routes.RouteCommand` on the
``route_command`` port, which the
:class:`~cartpush_drake.systems.footstep_planner.FootstepPlanner` splices into
its plan at its next update (:func:`~cartpush_drake.routes.splice_route`).
The planning itself takes 0.03–0.5 s of wall time on a 2-core machine
(``benchmarks/bench_planning.py``); in the simulation it is instantaneous,
which the ``lead_steps`` of kept footsteps (1.5 s by default) covers on a robot.

Ports: ``load`` in, the published load estimate [kg] (the estimator's
``mass_estimate``; NaN: no change);
``estimate_count`` in, the estimates published so far (optional: when
connected, the estimates are judged as they are published, and nothing is
replanned before the count moves from its value at the first update: the
estimate before it, a prior, is no news; unconnected, every tick is judged and
one estimate off by the threshold plans again);
``route_plan`` in, the footstep planner's
:class:`~cartpush_drake.routes.RoutePlan` (an AbstractValue); ``route_command``
out (an AbstractValue); ``planned_load`` out, the load the route in force was
planned for [kg]; ``replans`` out, the replans so far [-]; ``infeasible`` out,
1 once a replan found no route [-].
"""

from __future__ import annotations

import dataclasses as dc
import logging
import math

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Context, EventStatus, LeafSystem, State

from cartpush_drake.feasibility_map import load_table
from cartpush_drake.path_planning import Geometry, PlanningMap, plan_route
from cartpush_drake.routes import RouteCommand, RoutePlan, RoutePlanRequest, cart_pose_at

_LOG = logging.getLogger(__name__)

#: How far ahead of the first footstep it may keep the branch looks for a
#: straight of a lattice heading [footsteps].
_BRANCH_SEARCH_STEPS = 40


class RouteReplanner(LeafSystem):
    """Plans the cart's route again when the load changes (see the module doc).

    .. pydrake_system::

        name: RouteReplanner
        input_ports:
        - load
        - estimate_count
        - route_plan
        output_ports:
        - route_command
        - planned_load
        - replans
        - infeasible

    Args:
        request: the route request (goal, threshold, kept steps).
        world: the floor map it plans on.
        geometry: the robot and cart as the planner sees them.
        initial_load: the load the route before the walk was planned for [kg].
        period: the update period [s] (the control period).
        table: the feasibility map's content (default: the map file's or the
            bundled one).
    """

    def __init__(self, request: RoutePlanRequest, world: PlanningMap, geometry: Geometry,
                 initial_load: float, period: float, *, table: dict | None = None):
        super().__init__()
        request.validate()
        if not period > 0.0:
            raise ValueError(f"RouteReplanner: period must be > 0 s, got {period}")
        self._request, self._world, self._geometry = request, world, geometry
        self._table = table if table is not None else load_table(world.feasibility_file or None)
        self._initial = RouteCommand(load_kg=float(initial_load))
        self._state = self.DeclareAbstractState(AbstractValue.Make(self._initial))
        #: [the estimate count at the first update (NaN before it), the count
        #: last judged, the estimates in a row off the planned load, their side]
        self._count0 = self.DeclareDiscreteState([math.nan, math.nan, 0.0, 0.0])
        self.load_input = self.DeclareVectorInputPort("load", 1)
        self.estimate_count_input = self.DeclareVectorInputPort("estimate_count", 1)
        self.route_plan_input = self.DeclareAbstractInputPort(
            "route_plan", AbstractValue.Make(None))
        ticket = {self.abstract_state_ticket(self._state)}
        self.route_command_output = self.DeclareAbstractOutputPort(
            "route_command", lambda: AbstractValue.Make(self._initial),
            lambda ctx, out: out.set_value(self.command(ctx)), prerequisites_of_calc=ticket)
        self.planned_load_output = self.DeclareVectorOutputPort(
            "planned_load", 1, lambda ctx, out: out.SetFromVector([self.command(ctx).load_kg]),
            prerequisites_of_calc=ticket)
        self.replans_output = self.DeclareVectorOutputPort(
            "replans", 1, lambda ctx, out: out.SetFromVector([self.command(ctx).revision]),
            prerequisites_of_calc=ticket)
        self.infeasible_output = self.DeclareVectorOutputPort(
            "infeasible", 1,
            lambda ctx, out: out.SetFromVector([float(self.command(ctx).infeasible)]),
            prerequisites_of_calc=ticket)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_sec=float(period), offset_sec=0.0,
                                                   update=self._Update)

    def command(self, context: Context) -> RouteCommand:
        """The route command in force in the replanner's own ``context``."""
        return context.get_abstract_state(self._state).get_value()

    def branch(self, plan: RoutePlan, t: float) -> int | None:
        """The footsteps a replan at ``t`` [s] keeps (see the module doc), or
        None: none can be kept yet (on an arc) or the walk is ending."""
        step = 2.0 * math.pi / self._world.planner.headings
        t_keep = t + self._request.lead_steps * plan.walk.step_period
        first = next((i for i, fs in enumerate(plan.footsteps) if fs.t_lift > t_keep),
                     plan.n_steps)
        for keep in range(max(first, 1), min(first + _BRANCH_SEARCH_STEPS, plan.n_steps - 1)):
            yaw = plan.path.point(plan.footsteps[keep - 1].s)[2]
            if abs(yaw - step * round(yaw / step)) <= 1e-9:
                return keep
        return None

    def replan(self, plan: RoutePlan, t: float, load: float,
               revision: int) -> RouteCommand | None:
        """The command of a replan at ``t`` [s] for ``load`` [kg] on ``plan``
        (None: no branch yet, see :meth:`branch`)."""
        keep = self.branch(plan, t)
        if keep is None:
            return None
        start = cart_pose_at(plan.path, plan.footsteps[keep - 1].s)
        try:
            route = plan_route(self._world, load, self._request.goal, geometry=self._geometry,
                               table=self._table, start=start)
        except ValueError as e:
            _LOG.warning("route replan at %.2f s for %.2f kg: %s; the walk stops at "
                         "(%.3f, %.3f)", t, load, e, start[0], start[1])
            return RouteCommand(revision + 1, keep, (), None, None, float(load), float(t),
                                True, str(e))
        walk = dc.replace(plan.walk, step_length=route.step_length)
        limits = dc.replace(plan.path.limits, max_step_length=route.step_length,
                            min_turn_radius=route.turn_radius)
        return RouteCommand(revision + 1, keep, tuple(route.segments), walk, limits,
                            float(load), float(t))

    def _Update(self, context: Context, state: State):
        load = float(self.load_input.Eval(context)[0])
        current = self.command(context)
        off = load - current.load_kg
        far = abs(off) >= self._request.replan_threshold_kg
        counts = context.get_discrete_state(self._count0).get_value()
        count0, judged, streak, side = (float(v) for v in counts)
        changed = False
        if self.estimate_count_input.HasValue(context):
            count = float(self.estimate_count_input.Eval(context)[0])
            if math.isnan(count0):  # the first update: what counts as no news
                count0 = judged = count
                changed = True
            elif count > judged:  # a newly published estimate: judge it
                sign = math.copysign(1.0, off)
                streak = (streak + 1.0 if sign == side else 1.0) if far else 0.0
                side, judged, changed = sign, count, True
        else:  # no count: every tick is judged
            streak = 1.0 if far else 0.0
        status = EventStatus.Succeeded() if changed else EventStatus.DidNothing()
        if changed:
            state.get_mutable_discrete_state(self._count0).set_value(
                [count0, judged, streak, side])
        need = self._request.replan_confirm if self.estimate_count_input.HasValue(context) \
            else 1
        if math.isnan(load) or current.infeasible or not far or streak < need:
            return status
        plan = self.route_plan_input.Eval(context)
        if plan is None:
            return status
        command = self.replan(plan, context.get_time(), load, current.revision)
        if command is None:
            return status  # no branch yet: tried again at the next tick
        state.get_mutable_abstract_state(self._state).set_value(command)
        state.get_mutable_discrete_state(self._count0).set_value([count0, judged, 0.0, 0.0])
        return EventStatus.Succeeded()
