"""FootstepPlanner: the live footstep plan, owned in the Context and published.

The planner holds the footstep queue of the walk as abstract state: one
immutable :class:`~cartpush_drake.gait.FootstepPlan` snapshot (footsteps with
side, world position x, y [m], heading yaw [rad], lift and landing times [s];
the ZMP reference knots; the queries ``feet_positions(t)``,
``support_phase(t)``, ``support_point(t)``, ``zmp_reference(t)``,
``step_boundaries()``). Every robot-side system that follows the walk (the
ZMP reference and its preview window, the walking IK, the FSR tare, the FSR
ZMP, the FSR fault detector, the mass estimators' whole-step windows) reads
the plan from its ``plan`` port; nothing else holds a plan. After a run the
planner's state in the final Context is the plan that was walked (footsteps
already lifted never change, so it holds every executed step).

At t = 0 the plan is the straight walk ``FootstepPlan(walk, duration)``
exactly, or, with a ``route`` (:class:`~cartpush_drake.routes.RouteConfig`),
the walk along the cart's route: the cart path from the cart frame's start
pose ``(cart_offset, 0, 0)`` (:func:`~cartpush_drake.routes.cart_path`, the
velocity commands' horizon the end of the run), its footsteps
(:func:`~cartpush_drake.routes.footsteps_along`), as
:meth:`~cartpush_drake.gait.FootstepPlan.from_footsteps`; the feet start at
x = 0, y = ±foot_width/2 as in the straight walk. A route's plan is not
replanned by the ``step_length`` input (a command there raises).

A change is commanded on the optional ``step_length`` input: every
control period an unrestricted update compares it with the plan's current
step length and, when they differ, replaces the plan by
:meth:`~cartpush_drake.gait.FootstepPlan.replan` at the update's time ``t``:
the footsteps with ``t_lift ≤ t`` (in the air or landed) are kept exactly,
every later one is planned anew with the new length (the last still closes
the feet), the ZMP knots follow, and so does every consumer's view from that
tick on (the preview window included: the systems updating at ``t`` read the
new plan, Drake running the unrestricted update before the discrete ones).
A swing already under way is never moved. Without a change the update does
nothing (``EventStatus.DidNothing``: the state is not written), so the
``plan`` output depends on the planner's abstract state alone, so it is
computed again only when that state is marked changed. Where Drake marks it
anyway (in the multibody diagram the consumers' plan caches were found
re-evaluated every tick), the plan is the same object, and the costly
samplings (the ZMP reference, the headings, the swing intervals) are
memoised on the plan itself (:meth:`~cartpush_drake.gait.FootstepPlan.memo`):
each is computed once per plan.

The ZMP preview window stays in
:class:`~cartpush_drake.systems.zmp_reference.ZmpReference`, which samples
the live plan's reference (recomputed when the plan changes) and adds the
friction offset; the planner publishes the plan only.

A velocity route (``route.velocity``) can also be steered live from the
optional ``velocity_command`` input, e.g. by a user's LeafSystem: the cart's
forward speed [m/s] and turn rate [rad/s]. When the command read at a tick
``t`` differs from the route's command in force, it becomes a new velocity
command at ``t + (step_period − double_support) + step_period/2`` (the plan's
latency: the footsteps already lifted at ``t`` land at the commanded arc
length half a step period after their landing, so none of them moves); the
route's commands from then on are replaced by it, and the plan (cart path,
footsteps, ZMP knots) is built again from the start with the new command
list (a footstep lifted at or before ``t`` is the same in the new plan). A
forward speed and a turn rate of 0 is a stop. The route with every command so
far is :meth:`FootstepPlanner.route_plan_in` of the Context.

A waypoint route can be planned again during the walk from the optional
``route_command`` input (a :class:`~cartpush_drake.routes.RouteCommand`, e.g.
from :class:`~cartpush_drake.systems.route_replanner.RouteReplanner`): when its
``revision`` is newer than the plan's, the route plan becomes
:func:`~cartpush_drake.routes.splice_route` of it (its first ``keep``
footsteps exactly, then the command's path and gait), and the plan is built
from that. A command whose kept footsteps do not include every one lifted by
then is an error (the replanner keeps the next ``lead_steps`` step periods).

Ports: ``step_length`` in, the commanded forward advance of each footstep [m]
(optional: unconnected or NaN, no change); ``velocity_command`` in, the
cart's (forward speed [m/s], turn rate [rad/s]) (optional: unconnected or NaN,
no change; velocity routes only); ``route_command`` in, a replanned route
(optional; waypoint routes only); ``plan`` out, the current snapshot
(an AbstractValue; world frame: x forward, y left, z up, SI units, as in
:mod:`cartpush_drake.gait`); ``route_plan`` out, the route's cart path and
footsteps in force (:class:`~cartpush_drake.routes.RoutePlan`, an
AbstractValue; None on a straight walk).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Context, EventStatus, LeafSystem, State

from cartpush_drake.gait import FootstepPlan, WalkConfig
from cartpush_drake.routes import (
    DEFAULT_AXLE_X,
    RouteConfig,
    RoutePlan,
    VelocityCommand,
    cart_path,
    footsteps_along,
    splice_route,
    turning_drag_ratio,
)


class FootstepPlanner(LeafSystem):
    """The walk's footstep plan in the Context, on the ``plan`` port (see the module doc).

    .. pydrake_system::

        name: FootstepPlanner
        input_ports:
        - step_length
        - velocity_command
        - route_command
        output_ports:
        - plan
        - route_plan

    Ports:
        step_length: the commanded forward advance of each footstep [m]
            (optional: unconnected or NaN, no change); ≥ 0.
        velocity_command: the cart's forward speed [m/s] (≥ 0) and turn rate
            [rad/s, counter-clockwise] (optional: unconnected or NaN, no
            change; a velocity route only, see the module doc).
        route_command: a :class:`~cartpush_drake.routes.RouteCommand`
            (optional; a waypoint route only, see the module doc).
        plan: the current :class:`~cartpush_drake.gait.FootstepPlan` (an
            AbstractValue; world frame, SI units as in :mod:`cartpush_drake.gait`).
        route_plan: the :class:`~cartpush_drake.routes.RoutePlan` in force
            (an AbstractValue; None: a straight walk).

    Args:
        walk: the gait of the initial straight walk.
        duration: the simulated time the walk covers [s] (see
            :class:`~cartpush_drake.gait.FootstepPlan`).
        period: the update period [s] (the control period).
        route: the cart's route (None: the straight walk).
        cart_offset: route only: the distance from the robot's mid-feet
            point to the cart frame C along the heading at t = 0 [m].
        axle_x: route only: the chassis-x of the cart's fixed axle, the
            path's steering point [m].
        cart_wheels: route only: the cart's (track, wheelbase) [m], for the
            plan's :meth:`~cartpush_drake.gait.FootstepPlan.drag_ratios` (the
            along-heading rolling drag on the path's arcs,
            :func:`~cartpush_drake.routes.turning_drag_ratio`, sampled every
            ``period``); None: no turning drag (ratio 1).
    """

    def __init__(self, walk: WalkConfig, duration: float, period: float = 0.01, *,
                 route: RouteConfig | None = None, cart_offset: float = 0.0,
                 axle_x: float = DEFAULT_AXLE_X,
                 cart_wheels: tuple[float, float] | None = None):
        super().__init__()
        if not period > 0.0:
            raise ValueError(f"FootstepPlanner: period must be > 0 s, got {period}")
        self._route_plan = None
        self._walk, self._duration = walk, float(duration)
        self._cart_offset, self._axle_x = float(cart_offset), float(axle_x)
        self._cart_wheels = None if cart_wheels is None else tuple(map(float, cart_wheels))
        self._period = float(period)
        if route is None:
            self._initial = FootstepPlan(walk, duration)
        else:
            rp = self._plan_route(route)
            self._route_plan = rp
            self._initial = self._footstep_plan(rp)
        self._plan_index = self.DeclareAbstractState(AbstractValue.Make(self._initial))
        self._route_index = self.DeclareAbstractState(AbstractValue.Make(
            (route, self._route_plan, 0)))  # (route, route plan, command revision)
        self.step_length_input = self.DeclareVectorInputPort("step_length", 1)
        self.velocity_command_input = self.DeclareVectorInputPort("velocity_command", 2)
        self.route_command_input = self.DeclareAbstractInputPort(
            "route_command", AbstractValue.Make(None))
        self.plan_output = self.DeclareAbstractOutputPort(
            "plan", lambda: AbstractValue.Make(self._initial), self._CalcPlan,
            prerequisites_of_calc={self.abstract_state_ticket(self._plan_index)})
        self.route_plan_output = self.DeclareAbstractOutputPort(
            "route_plan", lambda: AbstractValue.Make(self._route_plan),
            lambda ctx, out: out.set_value(self.route_plan_in(ctx)),
            prerequisites_of_calc={self.abstract_state_ticket(self._route_index)})
        self.DeclarePeriodicUnrestrictedUpdateEvent(
            period_sec=self._period, offset_sec=0.0, update=self._Update)

    @property
    def initial_plan(self) -> FootstepPlan:
        """The plan at t = 0 (the default state): the straight walk."""
        return self._initial

    @property
    def route_plan(self) -> RoutePlan | None:
        """The route's cart path and footsteps (None: the straight walk)."""
        return self._route_plan

    def _plan_route(self, route: RouteConfig) -> RoutePlan:
        path = cart_path((self._cart_offset, 0.0, 0.0), route,
                         horizon=max(self._duration - self._walk.initial_stand, 1e-3),
                         axle_x=self._axle_x)
        return footsteps_along(path, self._walk, self._cart_offset)

    def _footstep_plan(self, rp: RoutePlan) -> FootstepPlan:
        drag = None
        if self._cart_wheels is not None:
            t = self._period * np.arange(int(math.ceil(rp.t_end_walk / self._period)) + 1)
            drag = (t, turning_drag_ratio(rp.curvatures(t), *self._cart_wheels))
        return FootstepPlan.from_footsteps(rp.walk, rp.footsteps, rp.stands,
                                           rp.initial_feet, rp.t_end_walk, drag_ratio=drag)

    def route_plan_in(self, context: Context) -> RoutePlan | None:
        """The route plan in the planner's own ``context``: :attr:`route_plan`
        with the ``velocity_command`` input's commands so far."""
        return context.get_abstract_state(self._route_index).get_value()[1]

    def command_route(self, route: RouteConfig, t: float, forward: float,
                      turn: float) -> RouteConfig:
        """The velocity ``route`` with the command (``forward`` [m/s], ``turn``
        [rad/s]) read at ``t`` [s]: the same object when it is the command in
        force at its effective time (see the module doc), else the route with
        the commands from then on replaced by it."""
        if route is None or route.mode != "velocity":
            raise ValueError("footstep_planner: a velocity_command needs a velocity route "
                             "(route.velocity)")
        w = self._walk
        t_cmd = (t - w.initial_stand + (w.step_period - w.double_support)
                 + 0.5 * w.step_period)  # commands' time: from the walk start
        turn_deg_s = math.degrees(turn)
        kept = [c for c in route.velocity if c.time < t_cmd - 1e-9]
        current = kept[-1] if kept else VelocityCommand()
        if (current.forward == forward and current.turn_deg_s == turn_deg_s
                and len(kept) == len(route.velocity)):
            return route
        new = VelocityCommand(time=max(t_cmd, 0.0), forward=float(forward),
                              turn_deg_s=turn_deg_s)
        return dc.replace(route, velocity=kept + [new])

    def plan(self, context: Context) -> FootstepPlan:
        """The plan held in the planner's own ``context``."""
        return context.get_abstract_state(self._plan_index).get_value()

    def replan(self, plan: FootstepPlan, t: float, step_length: float) -> FootstepPlan:
        """The plan that follows ``plan`` after the command at ``t`` [s]: the
        same object when the command is NaN or the plan's own step length
        [m], else :meth:`FootstepPlan.replan` from the first footstep not yet
        lifted (a new command, e.g. a heading, plugs in here)."""
        if math.isnan(step_length) or step_length == plan.walk.step_length:
            return plan
        if plan.is_route:
            raise ValueError("footstep_planner: a route's plan takes no step_length command")
        if step_length < 0.0:
            raise ValueError(f"footstep_planner: step_length must be >= 0 m, got {step_length}")
        return plan.replan(t, step_length=step_length)

    def _CalcPlan(self, context, output):
        output.set_value(self.plan(context))

    def splice(self, rp: RoutePlan, command, t: float) -> RoutePlan:
        """The route plan after the replanned route ``command`` (a
        :class:`~cartpush_drake.routes.RouteCommand`) read at ``t`` [s]."""
        if rp is None or rp.path.mode != "waypoints":
            raise ValueError("footstep_planner: a route_command needs a waypoint route")
        if command.keep < rp.n_steps and rp.footsteps[command.keep].t_lift <= t + 1e-9:
            raise ValueError(f"footstep_planner: a route_command at {t:g} s keeps "
                             f"{command.keep} footsteps, but footstep {command.keep} lifted "
                             f"at {rp.footsteps[command.keep].t_lift:g} s")
        return splice_route(rp, command.keep, list(command.tail), walk=command.walk,
                            limits=command.limits)

    def _Update(self, context: Context, state: State):
        changed = False
        if self.route_command_input.HasValue(context):
            command = self.route_command_input.Eval(context)
            route, rp, revision = context.get_abstract_state(self._route_index).get_value()
            if command is not None and command.revision > revision:
                rp = self.splice(rp, command, context.get_time())
                state.get_mutable_abstract_state(self._route_index).set_value(
                    (route, rp, command.revision))
                state.get_mutable_abstract_state(self._plan_index).set_value(
                    self._footstep_plan(rp))
                changed = True
        if self.velocity_command_input.HasValue(context):
            cmd = self.velocity_command_input.Eval(context)
            if not (math.isnan(cmd[0]) or math.isnan(cmd[1])):
                route, _, revision = context.get_abstract_state(self._route_index).get_value()
                new_route = self.command_route(route, context.get_time(), float(cmd[0]),
                                               float(cmd[1]))
                if new_route is not route:
                    rp = self._plan_route(new_route)
                    state.get_mutable_abstract_state(self._route_index).set_value(
                        (new_route, rp, revision))
                    state.get_mutable_abstract_state(self._plan_index).set_value(
                        self._footstep_plan(rp))
                    changed = True
        if not self.step_length_input.HasValue(context):
            return EventStatus.Succeeded() if changed else EventStatus.DidNothing()
        plan = self.plan(context)
        new = self.replan(plan, context.get_time(),
                          float(self.step_length_input.Eval(context)[0]))
        if new is plan:
            return EventStatus.Succeeded() if changed else EventStatus.DidNothing()
        state.get_mutable_abstract_state(self._plan_index).set_value(new)
        return EventStatus.Succeeded()

