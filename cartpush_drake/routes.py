"""Routes of the cart: goals or velocity commands → the cart's path → footsteps with yaw.

Pure plane geometry (numpy; matplotlib only in :func:`plot_route`). World frame
as in :mod:`cartpush_drake.gait`: x forward, y left, z up; a pose is
``(x, y, yaw)`` [m, m, rad], yaw counter-clockwise about +z.

**The steering point.** The cart of :mod:`cartpush_drake.robots.cart` with
swivel casters (``plant.cart.casters``) has its two fixed wheels on the axle
at the handle, at chassis x = ``axle_x`` = −wheelbase/2 (−0.12 m for the
default cart). Fixed wheels do not slide sideways, so the cart turns about a
point on that axle line: the axle's midpoint A is the one point of the cart
whose velocity is along the heading, a unicycle. The route plans A as a
Dubins car (L. E. Dubins, "On curves of minimal length with a constraint on
average curvature", American Journal of Mathematics 79, 1957): straight
segments and circular arcs of radius at least ``RouteLimits.min_turn_radius``
about centres on the axle line. The chassis frame C is A shifted by
−``axle_x`` along the heading, so a goal pose of C is reached exactly when A
reaches the same pose shifted. The arc radii, the velocity commands'
``forward`` speed and the arc length ``s`` of the path are A's;
:func:`cart_pose_at` gives C's pose. (With four fixed wheels, the default
cart, every turn skids: there is no point without side slip and the turning
centre of a skid-steered cart lies between its axles; pass ``axle_x=0`` to
plan C itself.)

**The robot.** The robot and the cart turn as one rigid pair: the robot's
mid-feet point M is ``cart_offset`` behind C along the heading, that is
``d = cart_offset + axle_x`` behind A. On an arc of radius R about the
turning centre O, M moves on a circle of radius sqrt(R² + d²) about O, so it
crabs outwards by d per radian of turn while it advances R; each foot lies on
its own circle. The footsteps sit at ±foot_width/2 across the heading of M,
their yaw the path's heading there (continuous, not wrapped to ±π), and are
placed along the path so that every step, measured on the ankle points
against the stance foot:

* advances by at most ``max_step_length``: the landing foot's distance from
  the point beside the stance foot (stance + foot_width across its heading),
  so a straight step measures its length and a crab counts too;
* turns by at most ``max_turn_per_step_deg`` relative to the stance foot;
* keeps the feet at least ``min_foot_separation`` apart across the stance
  foot's heading (the inner foot's step closes the gap by the crab).

On arcs the steps are therefore shorter than on straights ("slow down on
arcs"). Limits of a NAO walk, for scale: NAOqi's ALMotion walk accepts
``MaxStepX`` up to 0.08 m and ``MaxStepTheta`` up to 0.524 rad (30°), with
0.04 m and 0.349 rad as defaults (Aldebaran, NAOqi 2.8 documentation,
"Locomotion control", move config); the defaults here are 0.04 m and 10°.

**The smallest turning radius** (:func:`smallest_turning_radius`). With the
pair turning about O on the fixed axle line at distance R from A (O at
(0, R) in A's frame, left turns; right turns mirror), a point at (x, y) of
A's frame moves with ω·(R − y, x): it rolls forwards iff R ≥ y. The inner fixed
wheel (y = track/2) and the inner caster (x = wheelbase, y = track/2) then
roll forwards iff R ≥ track/2, and the robot's inner foot (y = foot_width/2)
steps forwards iff R ≥ foot_width/2. So R_min = max(track, foot_width)/2 =
0.10 m for the default cart and walk; at R_min the inner fixed wheel stands
still. No radius bound follows from the step limits: on a tight arc they
only slow the walk.

**The drag in a turn** (:func:`turning_drag_ratio`). Each wheel's rolling
drag opposes its own velocity, so on an arc the push along the heading is the
straight one times the mean over the wheels of ``(R − y_i)/|(R − y_i, x_i)|``
(0.41 at R_min for the default cart: the inner fixed wheel stands, the inner
caster rolls sideways). The footstep planner puts that ratio of the path's
curvature at the plan's arc length on the plan
(:meth:`~cartpush_drake.gait.FootstepPlan.drag_ratios`); the ZMP reference
scales the friction offset by it and takes out the part of the cart's own
drag that falls, and the hands lead by what the planned CoM leans back, so the
cart keeps to its path.

**Goals.** Waypoint mode: each goal is a pose of C relative to the previous
goal (the first relative to C's start pose); each leg is the shortest Dubins
path (words LSL, RSR, LSR, RSL, RLR, LRL; A. M. Shkel and V. Lumelsky,
"Classification of the Dubins set", Robotics and Autonomous Systems 34, 2001)
between the goal poses of A, so every goal pose is reached exactly (to
rounding), a sideways goal too (with a loop). Velocity mode: piecewise-constant
commands (forward speed of A, turn rate) integrated as a unicycle, with stops.

**Timing** (:func:`footsteps_along`) follows
:class:`cartpush_drake.gait.FootstepPlan`: stand ``initial_stand``, a
double-support ramp, steps of ``step_period`` with the first swing left, the
last step closing the feet. A straight route of a whole number of steps gives
exactly FootstepPlan's footsteps.
"""

import dataclasses as dc
import math

import numpy as np

from cartpush_drake.gait import WalkConfig

#: Chassis-x of the default cart's fixed axle [m]: −wheelbase/2 of
#: :class:`cartpush_drake.robots.cart.CartConfig` (0.24 m wheelbase).
DEFAULT_AXLE_X = -0.12

#: Slack of the geometric comparisons [m or rad] (rounding, not tolerance).
_EPS = 1e-12
#: A footstep within this of the end of a stretch has reached it [m].
_REACH = 1e-9
_TWO_PI = 2.0 * math.pi


def smallest_turning_radius(track: float, foot_width: float) -> float:
    """The smallest turning radius of the cart path, max(track, foot_width)/2 [m].

    The radius (of the fixed axle's midpoint) below which a fixed wheel, a
    caster or the robot's inner foot would move backwards while the pair
    turns about a point on the fixed axle line; derivation in the module
    docstring.

    Args:
        track: distance between the cart's left and right wheels [m].
        foot_width: lateral distance between the robot's ankles [m].
    """
    return 0.5 * max(track, foot_width)


def turning_drag_ratio(curvature, track: float, wheelbase: float) -> np.ndarray:
    """The rolling drag along the heading of a cart turning on an arc, over its
    drag on a straight [-] (1 on a straight, about 0.41 at the smallest radius
    of the default cart).

    The cart of the module docstring (fixed wheels on the steering axle at
    (0, ±track/2) of the steering point A's frame, swivel casters at
    (wheelbase, ±track/2)) turns about O = (0, 1/curvature). Each wheel rolls
    along its own velocity ω (R − y, x), and its rolling drag ``C_rr N_i``
    opposes that velocity; the casters' drag is along theirs, the fixed
    wheels' lateral forces are constraint forces. With equal normal forces
    (the load over the chassis centre) the push along the heading is the
    straight one times the mean over the wheels of ``(R − y_i)/|(R − y_i, x_i)|``
    (a wheel that stands, the inner fixed one at R = track/2, adds 0). The
    along-heading drag therefore falls in a turn: at R = 0.10 m, track 0.20 m,
    wheelbase 0.24 m it is (1 + 0 + 0.64 + 0)/4 = 0.41.

    Args:
        curvature: the steering point's path curvature 1/R [1/m] (either sign;
            a scalar or an array).
        track: distance between the left and right wheels [m].
        wheelbase: distance from the steering axle to the casters [m].
    """
    k = np.abs(np.asarray(curvature, dtype=float))
    out = np.ones_like(k)
    turn = k > _EPS
    if not np.any(turn):
        return out
    R = 1.0 / k[turn]
    total = np.zeros_like(R)
    for x in (0.0, wheelbase):
        for y in (0.5 * track, -0.5 * track):
            a = R - y
            n = np.hypot(a, x)
            total += np.where(n > _EPS, a / np.maximum(n, _EPS), 0.0)
    out[turn] = 0.25 * total
    return out


# ---- settings ---------------------------------------------------------------


@dc.dataclass
class Waypoint:
    """A goal pose of the cart frame C, relative to the previous goal.

    Args:
        forward: displacement along the previous goal's +x (the first goal:
            the cart's start pose) [m].
        left: displacement along the previous goal's +y [m].
        turn_deg: heading change from the previous goal, counter-clockwise,
            within [-180, 180] [deg].
    """

    forward: float = 0.0  # [m]
    left: float = 0.0  # [m]
    turn_deg: float = 0.0  # [deg]


@dc.dataclass
class VelocityCommand:
    """A command of the cart, held until the next one's ``time``.

    Args:
        time: start of the command, measured from the start of the walk (the
            end of ``walk.initial_stand``) [s].
        forward: speed of the cart's fixed-axle midpoint along its heading,
            >= 0; 0 with ``turn_deg_s`` 0 is a stop [m/s].
        turn_deg_s: turn rate, counter-clockwise; ``forward``/turn rate (in
            rad/s) must be at least ``limits.min_turn_radius`` [deg/s].
    """

    time: float = 0.0  # [s]
    forward: float = 0.0  # [m/s]
    turn_deg_s: float = 0.0  # [deg/s]

    @property
    def is_stop(self) -> bool:
        """True for a stop (no forward speed, no turn)."""
        return self.forward == 0.0 and self.turn_deg_s == 0.0


@dc.dataclass
class RouteLimits:
    """Limits of the route's steps and arcs.

    Args:
        max_step_length: largest distance of a landing foot from the point
            beside the stance foot (its length on a straight walk), at most
            NAOqi's 0.08 m [m].
        max_turn_per_step_deg: largest yaw of a landing foot relative to the
            stance foot, at most NAOqi's 30 deg [deg].
        min_turn_radius: smallest radius of the path's arcs (of the fixed
            axle's midpoint); max(track, foot_width)/2 = 0.10 m for the default
            cart and walk, see :func:`smallest_turning_radius` [m].
        min_foot_separation: smallest distance between the ankles across the
            stance foot's heading; 0.088 m is the ROS nao_driver's footstep
            clipping ``min_step_y``, 12 mm above the 76 mm at which the soles
            (inner half-width 38 mm) touch [m].
    """

    max_step_length: float = 0.04  # [m]
    max_turn_per_step_deg: float = 10.0  # [deg]
    min_turn_radius: float = 0.10  # [m]
    min_foot_separation: float = 0.088  # [m]

    def validate(self) -> None:
        """Raise ValueError (one line) on limits that cannot be walked."""
        if not 0.0 < self.max_step_length <= 0.08:
            raise ValueError("route.limits.max_step_length must be in (0, 0.08] m (NAOqi "
                             f"MaxStepX), got {self.max_step_length}")
        if not 0.0 < self.max_turn_per_step_deg <= 30.0:
            raise ValueError("route.limits.max_turn_per_step_deg must be in (0, 30] deg (NAOqi "
                             f"MaxStepTheta), got {self.max_turn_per_step_deg}")
        if not (self.min_turn_radius > 0.0 and math.isfinite(self.min_turn_radius)):
            raise ValueError("route.limits.min_turn_radius must be > 0 m, got "
                             f"{self.min_turn_radius}")
        if not 0.0 <= self.min_foot_separation < math.inf:
            raise ValueError("route.limits.min_foot_separation must be >= 0 m, got "
                             f"{self.min_foot_separation}")

    @property
    def max_turn_per_step(self) -> float:
        """``max_turn_per_step_deg`` in radians."""
        return math.radians(self.max_turn_per_step_deg)


@dc.dataclass
class RoutePlanRequest:
    """A route the robot plans itself on a floor map, to a goal
    (:mod:`cartpush_drake.path_planning`), and plans again when its estimate
    of the load changes.

    Args:
        map: the planning map file (:class:`~cartpush_drake.path_planning.PlanningMap`,
            a YAML file; relative to the scenario file).
        goal_x: the cart frame C's goal, world x [m].
        goal_y: the goal's world y [m].
        goal_heading_deg: the goal's heading, counter-clockwise from world +x [deg].
        load_kg: the load the first plan is made for [kg]: what the robot is
            told before it walks (default 0: an empty cart, the estimator finds
            the rest).
        replan: plan again from a point of the walk ahead when the load
            estimate moves by ``replan_threshold_kg`` from the load the route
            was planned for, in ``replan_confirm`` published estimates in a row.
        replan_threshold_kg: the change of the load that plans again [kg]
            (1 kg: twice the scatter of the change detector's estimates on
            the straights between a route's turns under a heavy load).
        replan_confirm: the published estimates in a row, each off by the
            threshold on the same side, that plan again (2: a single estimate
            read across a turn does not) [-].
        lead_steps: the footsteps that lift within this many step periods of
            a replan are kept; the new route starts where the last of them
            lands [-].
    """

    map: str = ""
    goal_x: float = 0.0  # [m]
    goal_y: float = 0.0  # [m]
    goal_heading_deg: float = 0.0  # [deg]
    load_kg: float = 0.0  # [kg]
    replan: bool = True
    replan_threshold_kg: float = 1.0  # [kg]
    replan_confirm: int = 2
    lead_steps: int = 2

    @property
    def goal(self) -> tuple[float, float, float]:
        """The goal pose (x, y, yaw) of the cart frame C [m, m, rad]."""
        return (float(self.goal_x), float(self.goal_y), math.radians(self.goal_heading_deg))

    def validate(self) -> None:
        """Raise ValueError (one line) on a request that cannot be planned."""
        if not self.map:
            raise ValueError("route.plan.map: give the planning map file")
        values = (self.goal_x, self.goal_y, self.goal_heading_deg, self.load_kg,
                  self.replan_threshold_kg)
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"route.plan: non-finite goal or load {values}")
        if self.load_kg < 0:
            raise ValueError(f"route.plan.load_kg must be >= 0 kg, got {self.load_kg}")
        if not self.replan_threshold_kg > 0:
            raise ValueError("route.plan.replan_threshold_kg must be > 0 kg, got "
                             f"{self.replan_threshold_kg}")
        if self.replan_confirm < 1:
            raise ValueError(f"route.plan.replan_confirm must be >= 1, got {self.replan_confirm}")
        if self.lead_steps < 1:
            raise ValueError(f"route.plan.lead_steps must be >= 1, got {self.lead_steps}")


@dc.dataclass
class RouteConfig:
    """The cart's route: goal poses (``waypoints``), velocity commands, or a
    route planned on a map (``plan``): one of the three.

    Args:
        waypoints: goal poses of the cart frame C, each relative to the
            previous goal, the first to the cart's start pose.
        velocity: piecewise-constant commands of the cart, by increasing
            ``time``; before the first one the cart stands.
        limits: the step and turning limits.
        plan: a route the robot plans on a map to a goal, and plans again
            when the load changes (:class:`RoutePlanRequest`; multibody). The
            diagram turns it into ``waypoints`` (and the gait's step length
            and the arcs' radius into ``walk`` and ``limits``) before it walks.
        end_at_last_goal: waypoint mode, multibody: the run ends once the feet
            are together after the last step and the cart frame C is within
            5 cm and 3° of the last goal (the route metrics' reach), instead
            of at ``duration``.
    """

    waypoints: list[Waypoint] = dc.field(default_factory=list)
    velocity: list[VelocityCommand] = dc.field(default_factory=list)
    limits: RouteLimits = dc.field(default_factory=RouteLimits)
    plan: RoutePlanRequest | None = None
    end_at_last_goal: bool = False

    @property
    def mode(self) -> str:
        """``"waypoints"``, ``"velocity"`` or ``"plan"`` (after :meth:`validate`;
        a planned route with its waypoints filled in is ``"waypoints"``)."""
        if self.waypoints:
            return "waypoints"
        return "plan" if self.plan is not None else "velocity"

    def validate(self) -> None:
        """Raise ValueError (one line, naming the item 1-based) on a bad route."""
        self.limits.validate()
        if self.plan is not None:
            self.plan.validate()
            if self.velocity:
                raise ValueError("route: give plan or velocity, not both")
        if self.waypoints and self.velocity:
            raise ValueError("route: give waypoints or velocity, not both")
        if not (self.waypoints or self.velocity or self.plan is not None):
            raise ValueError("route: give waypoints, velocity or plan (all are empty)")
        for k, w in enumerate(self.waypoints, 1):
            values = (w.forward, w.left, w.turn_deg)
            if not all(math.isfinite(v) for v in values):
                raise ValueError(f"route: waypoint {k} has a non-finite value {values}")
            if not -180.0 <= w.turn_deg <= 180.0:
                raise ValueError(f"route: waypoint {k} turn_deg must be in [-180, 180], "
                                 f"got {w.turn_deg}")
            if values == (0.0, 0.0, 0.0):
                raise ValueError(f"route: waypoint {k} is the previous goal itself "
                                 "(forward, left, turn_deg all 0)")
        previous = -math.inf
        r_min = self.limits.min_turn_radius
        for k, c in enumerate(self.velocity, 1):
            values = (c.time, c.forward, c.turn_deg_s)
            if not all(math.isfinite(v) for v in values):
                raise ValueError(f"route: velocity command {k} has a non-finite value {values}")
            if c.time < 0.0 or c.time <= previous:
                raise ValueError(f"route: velocity command {k} time {c.time} s must be >= 0 "
                                 "and after the previous command's")
            previous = c.time
            if c.forward < 0.0:
                raise ValueError(f"route: velocity command {k} forward {c.forward} m/s < 0 "
                                 "(the robot pushes, it does not walk backwards)")
            if c.turn_deg_s != 0.0:
                radius = c.forward / math.radians(abs(c.turn_deg_s))
                if radius < r_min:
                    raise ValueError(
                        f"route: velocity command {k} turns on a radius of {radius:.3g} m "
                        f"(forward/turn rate), below the smallest turning radius {r_min} m")


# ---- the path -----------------------------------------------------------------


@dc.dataclass(frozen=True)
class Segment:
    """A straight segment (``curvature`` 0) or circular arc of the steering point's path.

    Args:
        s0: arc length at its start [m].
        length: its length [m], >= 0.
        x0: x of the steering point at its start [m].
        y0: y of the steering point at its start [m].
        yaw0: heading at its start [rad].
        curvature: 1/radius, > 0 turning left, < 0 right, 0 straight [1/m].
    """

    s0: float
    length: float
    x0: float
    y0: float
    yaw0: float
    curvature: float

    def pose(self, s: float) -> tuple[float, float, float]:
        """Steering-point pose (x, y, yaw) at arc length ``s``."""
        return self.point(s, 0.0, 0.0)

    def point(self, s: float, bx: float, by: float) -> tuple[float, float, float]:
        """Pose at arc length ``s`` (not clamped) of a frame fixed at (``bx``, ``by``)
        [m] of the steering point's frame (same yaw). On a straight segment the
        point's start is formed first, so a point that starts at 0 moves by
        exactly ``s``."""
        u = s - self.s0
        c0, s0 = math.cos(self.yaw0), math.sin(self.yaw0)
        if self.curvature == 0.0:
            bx0 = self.x0 + (c0 * bx - s0 * by)
            by0 = self.y0 + (s0 * bx + c0 * by)
            return bx0 + u * c0, by0 + u * s0, self.yaw0
        k = self.curvature
        yaw = self.yaw0 + k * u
        c, sn = math.cos(yaw), math.sin(yaw)
        x = self.x0 + (sn - s0) / k
        y = self.y0 - (c - c0) / k
        return x + c * bx - sn * by, y + sn * bx + c * by, yaw

    @property
    def end(self) -> tuple[float, float, float]:
        """Steering-point pose at the segment's end."""
        return self.pose(self.s0 + self.length)


@dc.dataclass(frozen=True)
class GoalArrival:
    """Where the path reaches a goal.

    Args:
        goal: the waypoint's number, 1-based.
        s: arc length of the path at the goal [m].
        pose: the goal pose (x, y, yaw) of the cart frame C [m, m, rad].
    """

    goal: int
    s: float
    pose: tuple[float, float, float]


@dc.dataclass
class CartPath:
    """The planned path of the cart: its steering point's segments and arcs.

    Attributes:
        segments: straight segments and arcs, by increasing ``s0``, continuous.
        axle_x: chassis-x of the steering point (the fixed axle's midpoint) [m].
        limits: the limits it was planned with.
        mode: ``"waypoints"`` or ``"velocity"``.
        arrivals: the goals reached (waypoint mode), in order.
        command_times: velocity mode: the knot times of s_cmd(t), measured from
            the walk start [s] (the commands' times, then the horizon).
        command_s: velocity mode: the arc length at those times [m].
        stops: velocity mode: intervals (t0, t1, s) [s, s, m] where the cart
            stands, times from the walk start.
    """

    segments: list[Segment]
    axle_x: float
    limits: RouteLimits
    mode: str
    arrivals: list[GoalArrival] = dc.field(default_factory=list)
    command_times: list[float] = dc.field(default_factory=list)
    command_s: list[float] = dc.field(default_factory=list)
    stops: list[tuple[float, float, float]] = dc.field(default_factory=list)

    @property
    def length(self) -> float:
        """Total arc length of the steering point's path [m]."""
        last = self.segments[-1]
        return last.s0 + last.length

    def segment_at(self, s: float) -> Segment:
        """The segment that holds arc length ``s`` (the first of equal ones)."""
        for seg in self.segments:
            if s <= seg.s0 + seg.length:
                return seg
        return self.segments[-1]

    def point(self, s: float, bx: float = 0.0, by: float = 0.0) -> tuple[float, float, float]:
        """Pose at arc length ``s`` [m] of a frame fixed at (``bx``, ``by``) [m] of the
        steering point's frame: (x, y, yaw). ``s`` is clamped to the path, but for
        rounding beyond its end (a footstep that reaches the end by whole steps)."""
        s = min(max(s, 0.0), self.length + _REACH)
        return self.segment_at(s).point(s, bx, by)

    def commanded_s(self, t) -> np.ndarray:
        """Velocity mode: the commanded arc length at time(s) ``t`` from the walk start [m]
        (0 before the first command, held after the horizon)."""
        return np.interp(np.asarray(t, dtype=float), self.command_times, self.command_s)


def cart_pose_at(path: CartPath, s: float) -> tuple[float, float, float]:
    """The planned pose (x, y, yaw) of the cart frame C at arc length ``s`` [m] of the path."""
    return path.point(s, -path.axle_x, 0.0)


def _compose(pose, forward: float, left: float, turn: float) -> tuple[float, float, float]:
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    return x + c * forward - s * left, y + s * forward + c * left, yaw + turn


def _wrap(a: float) -> float:
    """``a`` wrapped to [-pi, pi)."""
    return (a + math.pi) % _TWO_PI - math.pi


def _mod2pi(a: float) -> float:
    m = a % _TWO_PI
    return 0.0 if m > _TWO_PI - _EPS else m


def _dubins_words(alpha: float, beta: float, d: float):
    """The six Dubins words for unit radius: (word, (t, p, q)) with the normalised
    lengths, the start heading ``alpha`` and goal heading ``beta`` measured from the
    start-goal line and ``d`` their distance over the radius (Shkel and Lumelsky);
    where the two circles of LSL or RSR coincide, also the single arc between them."""
    sa, sb, ca, cb = math.sin(alpha), math.sin(beta), math.cos(alpha), math.cos(beta)
    cab = math.cos(alpha - beta)
    out = []
    p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb)
    if p2 >= 0.0:
        th = math.atan2(cb - ca, d + sa - sb)
        out.append(("LSL", (_mod2pi(th - alpha), math.sqrt(p2), _mod2pi(beta - th))))
        if p2 < 1e-12:  # the two circles coincide: the straight's direction is lost
            out.append(("L", (_mod2pi(beta - alpha),)))
    p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa)
    if p2 >= 0.0:
        th = math.atan2(ca - cb, d - sa + sb)
        out.append(("RSR", (_mod2pi(alpha - th), math.sqrt(p2), _mod2pi(th - beta))))
        if p2 < 1e-12:
            out.append(("R", (_mod2pi(alpha - beta),)))
    p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb)
    if p2 >= 0.0:
        p = math.sqrt(p2)
        th = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)
        out.append(("LSR", (_mod2pi(th - alpha), p, _mod2pi(th - beta))))
    p2 = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb)
    if p2 >= 0.0:
        p = math.sqrt(p2)
        th = math.atan2(ca + cb, d - sa - sb) - math.atan2(2.0, p)
        out.append(("RSL", (_mod2pi(alpha - th), p, _mod2pi(beta - th))))
    tmp = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0
    if abs(tmp) <= 1.0:
        p = _mod2pi(_TWO_PI - math.acos(tmp))
        t = _mod2pi(alpha - math.atan2(ca - cb, d - sa + sb) + p / 2.0)
        out.append(("RLR", (t, p, _mod2pi(alpha - beta - t + p))))
    tmp = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0
    if abs(tmp) <= 1.0:
        p = _mod2pi(_TWO_PI - math.acos(tmp))
        t = _mod2pi(-alpha - math.atan2(ca - cb, d + sa - sb) + p / 2.0)
        out.append(("LRL", (t, p, _mod2pi(beta - alpha - t + p))))
    return out


def _chain(start, s0: float, pieces) -> list[Segment]:
    """Segments of (curvature, length) ``pieces`` from pose ``start`` at arc length ``s0``
    (pieces shorter than rounding are dropped)."""
    segs, pose, s = [], start, s0
    for k, length in pieces:
        if length <= _EPS:
            continue
        seg = Segment(s, length, pose[0], pose[1], pose[2], k)
        segs.append(seg)
        pose, s = seg.end, s + length
    return segs


def _dubins(start, goal, radius: float, s0: float) -> list[Segment] | None:
    """The shortest Dubins path of ``radius`` from pose ``start`` to pose ``goal``
    (steering point), as segments from arc length ``s0``; None if none checks out."""
    dx, dy = goal[0] - start[0], goal[1] - start[1]
    c, s = math.cos(start[2]), math.sin(start[2])
    fwd, lat, turn = c * dx + s * dy, -s * dx + c * dy, _wrap(goal[2] - start[2])
    if abs(lat) <= _EPS and abs(turn) <= _EPS and fwd > 0.0:
        return _chain(start, s0, [(0.0, fwd)])  # straight ahead: one segment
    dist = math.hypot(dx, dy)
    th = math.atan2(dy, dx) if dist > 0.0 else 0.0
    d = dist / radius
    alpha, beta = _mod2pi(start[2] - th), _mod2pi(goal[2] - th)
    best = None
    for word, lengths in _dubins_words(alpha, beta, d):
        total = sum(lengths) * radius
        if best is not None and total >= best[0]:
            continue
        pieces = [({"L": 1.0, "S": 0.0, "R": -1.0}[w] / (radius if w != "S" else 1.0),
                   n * radius) for w, n in zip(word, lengths, strict=True)]
        segs = _chain(start, s0, pieces)
        end = segs[-1].end if segs else start
        scale = max(1.0, dist)
        if (math.hypot(end[0] - goal[0], end[1] - goal[1]) <= 1e-10 * scale
                and abs(_wrap(end[2] - goal[2])) <= 1e-10):
            best = (total, segs)
    return None if best is None else best[1]


def dubins_leg(start, goal, radius: float) -> list[Segment] | None:
    """The shortest Dubins path of ``radius`` [m] from pose ``start`` to pose
    ``goal`` (x, y, yaw) [m, m, rad] of the steering point, as segments from
    arc length 0: the leg :func:`cart_path` plans between two goals; None if
    no path of the six words reaches the goal."""
    return _dubins(tuple(start), tuple(goal), float(radius), 0.0)


def cart_path(start_pose, route: RouteConfig, limits: RouteLimits | None = None, *,
              horizon: float | None = None, axle_x: float = DEFAULT_AXLE_X) -> CartPath:
    """The planned path of the cart from ``start_pose`` along ``route``.

    Args:
        start_pose: the cart frame C's start pose (x, y, yaw) [m, m, rad]; with
            (cart_offset, 0, 0) the robot's feet start at x = 0 as in
            :class:`cartpush_drake.gait.FootstepPlan`.
        route: the goals or commands (validated here).
        limits: the limits (default: ``route.limits``).
        horizon: velocity mode: the end of the last command, from the walk
            start [s] (commands from the horizon on are dropped); required
            there, ignored for waypoints.
        axle_x: chassis-x of the fixed axle [m] (default: the default cart's
            −wheelbase/2; 0 plans the chassis origin itself).

    Returns:
        The path of the steering point (the fixed axle's midpoint): waypoint
        mode, the shortest Dubins path of radius ``limits.min_turn_radius``
        from goal to goal, each goal's arrival recorded; velocity mode, the
        commands integrated (arcs of radius forward/turn rate), with the stops.

    Raises:
        ValueError: one line, on a bad route, a missing horizon, or a goal
            that no path of the radius reaches (naming the waypoint, 1-based).
    """
    limits = route.limits if limits is None else limits
    route = dc.replace(route, limits=limits)
    route.validate()
    x, y, yaw = (float(v) for v in start_pose)
    start_a = _compose((x, y, yaw), axle_x, 0.0, 0.0)
    if route.mode == "plan":
        raise ValueError("route: a planned route (route.plan) has no waypoints yet: the "
                         "diagram plans it (cartpush_drake.diagrams.control_stack)")
    if route.mode == "waypoints":
        return _waypoint_path((x, y, yaw), start_a, route, axle_x)
    if horizon is None or not horizon > 0.0:
        raise ValueError(f"route: velocity mode needs a horizon > 0 s, got {horizon}")
    horizon = float(horizon)
    # commands from the horizon on never take effect (a run shorter than the
    # command list); the first is kept, the path then ends just after it
    kept = [c for c in route.velocity if c.time < horizon] or route.velocity[:1]
    horizon = max(horizon, kept[-1].time + 1e-3)
    return _velocity_path(start_a, dc.replace(route, velocity=kept), horizon, axle_x)


def _waypoint_path(start_c, start_a, route: RouteConfig, axle_x: float) -> CartPath:
    r = route.limits.min_turn_radius
    segments: list[Segment] = []
    arrivals: list[GoalArrival] = []
    goal_c, pose_a, s = start_c, start_a, 0.0
    for k, w in enumerate(route.waypoints, 1):
        goal_c = _compose(goal_c, w.forward, w.left, math.radians(w.turn_deg))
        goal_a = _compose(goal_c, axle_x, 0.0, 0.0)
        leg = _dubins(pose_a, goal_a, r, s)
        if leg is None:
            raise ValueError(f"route: waypoint {k} cannot be reached by a path of turning "
                             f"radius >= {r} m")
        end = leg[-1].end
        s = leg[-1].s0 + leg[-1].length
        # the next leg starts on the goal exactly, its yaw continuous with this leg's
        unwrapped = goal_a[2] + _TWO_PI * round((end[2] - goal_a[2]) / _TWO_PI)
        pose_a = (goal_a[0], goal_a[1], unwrapped)
        goal_c = (goal_c[0], goal_c[1], unwrapped)
        segments += leg
        arrivals.append(GoalArrival(k, s, goal_c))
    return CartPath(segments, axle_x, route.limits, "waypoints", arrivals=arrivals)


def _velocity_path(start_a, route: RouteConfig, horizon: float, axle_x: float) -> CartPath:
    cmds = route.velocity
    times = [0.0] if cmds[0].time > 0.0 else []
    values = [0.0] if times else []
    stops: list[tuple[float, float, float]] = []
    pieces: list[tuple[float, float]] = []
    s = 0.0
    if times:
        stops.append((0.0, cmds[0].time, 0.0))
    for k, c in enumerate(cmds):
        t1 = cmds[k + 1].time if k + 1 < len(cmds) else horizon
        times.append(c.time)
        values.append(s)
        if c.is_stop:
            if stops and stops[-1][1] == c.time:
                stops[-1] = (stops[-1][0], t1, s)
            else:
                stops.append((c.time, t1, s))
            continue
        length = c.forward * (t1 - c.time)
        pieces.append((math.radians(c.turn_deg_s) / c.forward, length))
        s += length
    times.append(horizon)
    values.append(s)
    segments = _chain(start_a, 0.0, pieces)
    if not segments:  # the cart never moves: a path of length 0 at the start
        segments = [Segment(0.0, 0.0, start_a[0], start_a[1], start_a[2], 0.0)]
    return CartPath(segments, axle_x, route.limits, "velocity", command_times=times,
                    command_s=values, stops=stops)


# ---- footsteps ----------------------------------------------------------------


@dc.dataclass(frozen=True)
class RouteFootstep:
    """One footstep of a route: the ``side`` foot ("L" or "R") lands at (x, y) with
    ``yaw`` at ``t_land``.

    Args:
        side: "L" or "R".
        x: ankle (sole frame origin) x [m].
        y: ankle y [m].
        yaw: foot heading, the path's heading there (continuous) [rad].
        t_lift: start of its swing [s].
        t_land: end of its swing [s].
        s: the path's arc length at the footstep [m].
    """

    side: str
    x: float
    y: float
    yaw: float
    t_lift: float
    t_land: float
    s: float


@dc.dataclass
class RoutePlan:
    """The footsteps along a cart path, with the plan's timing.

    Attributes:
        path: the cart path.
        walk: the gait (timing, foot width).
        cart_offset: distance from the robot's mid-feet point to C along the
            heading [m].
        footsteps: the footsteps, in time order.
        stands: intervals (t0, t1, s) [s, s, m] where the feet stand together
            at arc length s: the initial stand, each stop (from the landing of
            the closing step to the next lift), the final stand (t1 = inf).
        t_walk: end of the initial stand, the origin of the commands' times [s].
        t_end_walk: the feet together after the last step [s].
    """

    path: CartPath
    walk: WalkConfig
    cart_offset: float
    footsteps: list[RouteFootstep]
    stands: list[tuple[float, float, float]]
    t_walk: float
    t_end_walk: float

    @property
    def n_steps(self) -> int:
        """Number of footsteps."""
        return len(self.footsteps)

    @property
    def initial_feet(self) -> dict[str, tuple[float, float, float]]:
        """The ankle poses (x, y, yaw) of both feet before the first step."""
        d, half = self.cart_offset + self.path.axle_x, 0.5 * self.walk.foot_width
        s0 = self.stands[0][2]
        return {"L": self.path.point(s0, -d, half), "R": self.path.point(s0, -d, -half)}

    def s_at(self, t) -> np.ndarray:
        """The plan's arc length at time(s) ``t`` [m]: the mean of the two feet's
        arc lengths, each moving linearly in s over its swing (the cart is pushed
        by the pair, so it follows the robot's mid-feet progress)."""
        t = np.asarray(t, dtype=float)
        s0 = self.stands[0][2]
        total = np.zeros_like(t)
        for side in ("L", "R"):
            kt, ks = [0.0], [s0]
            for fs in self.footsteps:
                if fs.side == side:
                    kt += [fs.t_lift, fs.t_land]
                    ks += [ks[-1], fs.s]
            total = total + np.interp(t, kt, ks)
        return 0.5 * total

    def curvatures(self, t) -> np.ndarray:
        """The path curvature [1/m] at the plan's arc length at time(s) ``t``
        (:meth:`s_at`; 0 during the stands)."""
        t = np.asarray(t, dtype=float)
        s = self.s_at(t)
        segs = self.path.segments
        ends = np.array([seg.s0 + seg.length for seg in segs])
        curv = np.array([seg.curvature for seg in segs])
        i = np.minimum(np.searchsorted(ends, s, side="left"), len(segs) - 1)
        out = curv[i]
        for t0, t1, _ in self.stands:
            out = np.where((t >= t0) & (t < t1), 0.0, out)
        return out

    def cart_pose_at_time(self, t: float) -> tuple[float, float, float]:
        """The cart frame C's planned pose (x, y, yaw) at time ``t`` [s]."""
        return cart_pose_at(self.path, float(self.s_at(t)))


class _Feet:
    """The ankle points of a path: at (−d, ±foot_width/2) of the steering frame."""

    def __init__(self, path: CartPath, d: float, width: float, limits: RouteLimits):
        self.path, self.d, self.half, self.limits = path, d, 0.5 * width, limits

    def at(self, side: str, s: float) -> tuple[float, float, float]:
        return self.path.point(s, -self.d, self.half if side == "L" else -self.half)

    def step(self, side: str, s_stance: float, s: float) -> tuple[float, float, float]:
        """(advance, turn, separation) of the ``side`` foot landing at ``s``, the
        other foot standing at ``s_stance``."""
        other = "R" if side == "L" else "L"
        px, py, yaw = self.at(side, s)
        bx, by, _ = self.at(side, s_stance)  # the point beside the stance foot
        sx, sy, syaw = self.at(other, s_stance)
        c, sn = math.cos(syaw), math.sin(syaw)
        across = -sn * (px - sx) + c * (py - sy)
        return (math.hypot(px - bx, py - by), abs(yaw - syaw),
                across if side == "L" else -across)

    def feasible(self, side: str, s_stance: float, s: float) -> bool:
        adv, turn, sep = self.step(side, s_stance, s)
        lim = self.limits
        return (adv <= lim.max_step_length + _EPS and turn <= lim.max_turn_per_step + _EPS
                and sep >= lim.min_foot_separation - _EPS)

    def landing(self, side: str, s_stance: float, s_goal: float, s_end: float) -> float:
        """The farthest arc length up to ``s_goal`` where the ``side`` foot may land;
        ``s_goal`` within rounding of ``s_end`` reaches it. A straight step of
        exactly ``max_step_length`` adds it to ``s_stance`` (no other rounding)."""
        if s_goal > s_end + _REACH:
            s_goal = s_end
        if s_goal <= s_stance or self.feasible(side, s_stance, s_goal):
            return max(s_goal, s_stance)
        lo, hi = s_stance, s_goal
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            if self.feasible(side, s_stance, mid):
                lo = mid
            else:
                hi = mid
            if hi - lo <= 1e-15:
                break
        return lo


def _bout(feet: _Feet, walk: WalkConfig, t_start: float, s_start: float, s_end: float,
          target, out: list[RouteFootstep], goals: tuple[float, ...] = (),
          resume: tuple[int, dict[str, float]] | None = None) -> float:
    """Footsteps from feet together at ``s_start`` to feet together at ``s_end``,
    as FootstepPlan times them from ``t_start`` (its ``t_walk``); each lands at
    ``target(t_land)`` (None: as far as the limits allow). Each foot lands on
    every arc length of ``goals`` it would otherwise step over (the feet side by
    side there: the pair's heading is the goal's). ``resume`` = (i, the feet's
    arc lengths {"L": s, "R": s}) continues a bout under way from its footstep
    i (``s_start`` unused). Returns the time the feet are together again
    (FootstepPlan's ``t_end_walk``)."""
    w = walk
    ss = w.step_period - w.double_support
    t_first = t_start + w.double_support
    s_feet = {"L": s_start, "R": s_start}
    reached = {"L": False, "R": False}
    i = 0
    if resume is not None:
        i, s_feet = int(resume[0]), dict(resume[1])
        reached = {k: abs(v - s_end) <= _REACH for k, v in s_feet.items()}
    while True:
        side = "L" if i % 2 == 0 else "R"
        other = "R" if side == "L" else "L"
        t0 = t_first + i * w.step_period
        s_stance = s_feet[other]
        if reached[other]:
            s_new = s_stance  # the closing step
        else:
            goal = (s_stance + w.step_length) if target is None else target(t0 + ss)
            for s_goal in goals:  # the first goal this foot has not landed on
                if s_goal > s_feet[side] + _REACH:
                    if goal > s_goal + _REACH:
                        goal = s_goal
                    break
            s_new = feet.landing(side, s_stance, goal, s_end)
        reached[side] = reached[other] or abs(s_new - s_end) <= _REACH
        s_feet[side] = s_new
        x, y, yaw = feet.at(side, s_new)
        out.append(RouteFootstep(side, x, y, yaw, t0, t0 + ss, s_new))
        i += 1
        if reached["L"] and reached["R"]:
            return t_first + i * w.step_period


def footsteps_along(path: CartPath, walk: WalkConfig, cart_offset: float,
                    limits: RouteLimits | None = None) -> RoutePlan:
    """The robot's footsteps along ``path``, timed as :class:`cartpush_drake.gait.FootstepPlan`.

    The robot's mid-feet point is the cart path shifted back by ``cart_offset``
    along the heading; the feet at ±``walk.foot_width``/2 across it, yawed with
    the path. Waypoint mode: one walk from the start to the path's end, each
    footstep as far as the limits allow (``walk.step_length`` on straights,
    shorter on arcs), the last one closing the feet; ``walk.n_steps`` is not
    used (the route sets the count); each foot lands on every goal's arc
    length, so the feet stand side by side at each goal pose (a goal between
    two landings would otherwise be passed with the feet at two headings, the
    pair's never the goal's). Velocity mode: one walk per stretch between
    stops, each starting like FootstepPlan (ramp, first swing left) at the
    stretch's command time (or when the feet have closed, if later); footstep i
    lands at the commanded arc length half a step period after its landing,
    which makes the plan's :meth:`RoutePlan.s_at` equal a constant command at
    every landing once under way (the first landing lags, both feet starting
    together, and the limits clamp a step that would be too long; the plan
    catches up when the command is slower than the limits); a stop closes the
    feet at the stop point, and they stand together until the next stretch.

    Args:
        path: the cart path (:func:`cart_path`).
        walk: the gait; its timing and ``foot_width`` are used.
        cart_offset: distance from the robot's mid-feet point to C along the
            heading [m].
        limits: the step limits (default: ``path.limits``).

    Raises:
        ValueError: one line, if a straight step of ``walk.step_length`` or the
            feet at ``walk.foot_width`` break the limits, or a velocity command
            asks for more path per step than the limits allow on its arc.
    """
    walk.validate()
    limits = path.limits if limits is None else limits
    limits.validate()
    if walk.step_length > limits.max_step_length + _EPS:
        raise ValueError(f"route: walk.step_length {walk.step_length} m exceeds "
                         f"route.limits.max_step_length {limits.max_step_length} m")
    if walk.foot_width < limits.min_foot_separation - _EPS:
        raise ValueError(f"route: walk.foot_width {walk.foot_width} m is below "
                         f"route.limits.min_foot_separation {limits.min_foot_separation} m")
    feet = _Feet(path, cart_offset + path.axle_x, walk.foot_width, limits)
    t_walk = walk.initial_stand
    steps: list[RouteFootstep] = []
    if path.mode == "waypoints":
        t_end = _bout(feet, walk, t_walk, 0.0, path.length, None, steps,
                      goals=tuple(a.s for a in path.arrivals))
        stands = [(0.0, steps[0].t_lift, 0.0), (t_end, math.inf, steps[-1].s)]
        return RoutePlan(path, walk, cart_offset, steps, stands, t_walk, t_end)
    _check_commands(path, walk, cart_offset, limits)
    stands, t_free = [], 0.0
    half_period = 0.5 * walk.step_period
    for t0, t1 in _moving_stretches(path):
        s_start, s_end = float(path.commanded_s(t0)), float(path.commanded_s(t1))
        start = max(t_walk + t0, t_free)
        n_before = len(steps)
        t_free = _bout(feet, walk, start, s_start, s_end,
                       lambda t: float(path.commanded_s(t - t_walk + half_period)), steps)
        t_stand = steps[n_before - 1].t_land if n_before else 0.0
        stands.append((t_stand, steps[n_before].t_lift, s_start))
    if not steps:
        return RoutePlan(path, walk, cart_offset, [], [(0.0, math.inf, 0.0)], t_walk, 0.0)
    stands.append((steps[-1].t_land, math.inf, steps[-1].s))
    return RoutePlan(path, walk, cart_offset, steps, stands, t_walk, t_free)


def splice_route(plan: RoutePlan, keep: int, tail: list[Segment], *,
                 walk: WalkConfig | None = None,
                 limits: RouteLimits | None = None) -> RoutePlan:
    """A waypoint route's plan that walks ``plan``'s first ``keep`` footsteps
    exactly and then the path ``tail`` (a route planned again during the walk).

    The new path is ``plan``'s up to the arc length ``s_b`` where footstep
    ``keep − 1`` lands, then the ``tail`` segments (the steering point's,
    from arc length 0), which must start at the old path's pose at ``s_b``
    (within 1e-9 m, any whole turns of yaw taken out); the goals are the old
    ones up to ``s_b`` and the tail's end. From footstep ``keep`` on the feet
    step as :func:`footsteps_along` places them (``walk``'s step length,
    ``limits``), on the same timing, the last closing the feet. An empty
    ``tail`` ends the walk at ``s_b`` (a stop: the next step closes the feet).

    Args:
        plan: a waypoint route's plan (one bout: no stops).
        keep: the footsteps kept (≥ 1, at most all but the last).
        tail: the new path's segments from the branch pose, or [] to stop.
        walk: the gait from footstep ``keep`` on (default ``plan.walk``; its
            timing must be the plan's).
        limits: the step limits from then on (default the path's).

    Raises:
        ValueError: one line: a velocity route, ``keep`` out of range, a tail
            that does not start at the branch pose, other timing.
    """
    path = plan.path
    if path.mode != "waypoints":
        raise ValueError("splice_route: only a waypoint route's plan is spliced")
    if not 1 <= keep <= plan.n_steps - 1:
        raise ValueError(f"splice_route: keep must be in [1, {plan.n_steps - 1}], got {keep}")
    walk = plan.walk if walk is None else walk
    limits = path.limits if limits is None else limits
    if (walk.step_period, walk.double_support, walk.initial_stand) != (
            plan.walk.step_period, plan.walk.double_support, plan.walk.initial_stand):
        raise ValueError("splice_route: the new walk must keep the plan's timing")
    kept = plan.footsteps[:keep]
    s_b = kept[-1].s
    segments = []
    for seg in path.segments:  # the old path up to s_b
        if seg.s0 >= s_b - _EPS:
            break
        segments.append(dc.replace(seg, length=min(seg.length, s_b - seg.s0)))
    arrivals = [a for a in path.arrivals if a.s <= s_b + _REACH]
    if tail:
        bx, by, byaw = path.point(s_b)
        t0 = tail[0]
        if math.hypot(t0.x0 - bx, t0.y0 - by) > 1e-9 or abs(_wrap(t0.yaw0 - byaw)) > 1e-9:
            raise ValueError("splice_route: the tail does not start at the branch pose "
                             f"({bx:.4f}, {by:.4f}, {math.degrees(byaw):.2f}°)")
        s, yaw = s_b, byaw
        for seg in tail:  # the yaw continuous (whole turns taken out)
            seg = dc.replace(seg, s0=s, yaw0=seg.yaw0 + _TWO_PI * round((yaw - seg.yaw0)
                                                                         / _TWO_PI))
            segments.append(seg)
            s, yaw = s + seg.length, seg.end[2]
        end = segments[-1].end
        arrivals.append(GoalArrival(len(arrivals) + 1, s,
                                    _compose(end, -path.axle_x, 0.0, 0.0)))
    new_path = CartPath(segments, path.axle_x, limits, "waypoints", arrivals=arrivals)
    feet = _Feet(new_path, plan.cart_offset + path.axle_x, walk.foot_width, limits)
    s_feet = {fs.side: fs.s for fs in kept}
    for side in "LR":
        s_feet.setdefault(side, plan.stands[0][2])
    steps = list(kept)
    t_end = _bout(feet, walk, plan.t_walk, 0.0, new_path.length, None, steps,
                  goals=tuple(a.s for a in arrivals if a.s > s_b + _REACH),
                  resume=(keep, s_feet))
    stands = [plan.stands[0], (t_end, math.inf, steps[-1].s)]
    return RoutePlan(new_path, walk, plan.cart_offset, steps, stands, plan.t_walk, t_end)


@dc.dataclass(frozen=True)
class RouteCommand:
    """A replanned route for the footstep planner: walk the plan's first
    ``keep`` footsteps, then ``tail`` (:func:`splice_route`).

    Attributes:
        revision: 0 for the route planned before the walk, +1 per replan.
        keep: the footsteps kept (0 with revision 0).
        tail: the new path's segments from the branch pose (the steering
            point's, world frame, from arc length 0); empty: stop there.
        walk: the gait from footstep ``keep`` on (None: the plan's).
        limits: the step limits from then on (None: the path's).
        load_kg: the load the route was planned for [kg].
        time_s: when it was planned [s].
        infeasible: no route carries ``load_kg`` from the branch: the walk stops there.
        message: why (the planner's one line), or "".
    """

    revision: int = 0
    keep: int = 0
    tail: tuple[Segment, ...] = ()
    walk: WalkConfig | None = None
    limits: RouteLimits | None = None
    load_kg: float = 0.0
    time_s: float = 0.0
    infeasible: bool = False
    message: str = ""


def _moving_stretches(path: CartPath) -> list[tuple[float, float]]:
    """Velocity mode: the intervals (t0, t1) between stops, times from the walk start."""
    t, out, start = path.command_times, [], None
    for k in range(len(t) - 1):
        moving = path.command_s[k + 1] > path.command_s[k]
        if moving and start is None:
            start = t[k]
        if not moving and start is not None:
            out.append((start, t[k]))
            start = None
    if start is not None:
        out.append((start, t[-1]))
    return out


def path_per_step(radius: float, walk: WalkConfig, cart_offset: float,
                  limits: RouteLimits, axle_x: float = DEFAULT_AXLE_X) -> float:
    """The most path (of the steering point) that every step can cover, in steady
    walking on an arc of ``radius`` [m] (inf: a straight line) [m per step].

    The step limits are invariant along a uniform arc, so the steady pace is the
    smaller of the two feet's farthest landings from a stance foot; divided by
    ``walk.step_period`` it is the fastest command the plan follows there.
    """
    k = 0.0 if math.isinf(radius) else 1.0 / radius
    arc = CartPath([Segment(0.0, 1.0, 0.0, 0.0, 0.0, k)], axle_x, limits, "velocity")
    feet = _Feet(arc, cart_offset + axle_x, walk.foot_width, limits)
    s0 = 0.5
    reach = 2.0 * limits.max_step_length
    return min(feet.landing(side, s0, s0 + reach, 1.0) - s0 for side in ("L", "R"))


def _check_commands(path: CartPath, walk: WalkConfig, cart_offset: float,
                    limits: RouteLimits) -> None:
    """Raise ValueError if a command needs more path per step than its arc allows."""
    t, s = path.command_times, path.command_s
    for k in range(len(t) - 1):
        if t[k + 1] <= t[k] or s[k + 1] <= s[k]:
            continue
        speed = (s[k + 1] - s[k]) / (t[k + 1] - t[k])
        seg = path.segment_at(0.5 * (s[k] + s[k + 1]))
        radius = math.inf if seg.curvature == 0.0 else 1.0 / abs(seg.curvature)
        need = speed * walk.step_period
        room = path_per_step(radius, walk, cart_offset, limits, path.axle_x)
        if need > room + _EPS:
            raise ValueError(
                f"route: velocity from {t[k]} s needs {need:.4g} m of path per step, the "
                f"limits allow {room:.4g} m per {walk.step_period} s step on radius "
                f"{radius:.3g} m")


def steps_for_distance(distance: float, step_length: float) -> int:
    """Footsteps of a straight walk of ``distance`` [m]: one per ``step_length``
    [m] started, and the closing one (FootstepPlan's ``n_steps`` for it)."""
    return int(math.ceil(distance / step_length - _REACH)) + 1


# ---- the top view ------------------------------------------------------------


def plot_route(ax, path: CartPath, footsteps, goals=None, n_samples: int = 400) -> None:
    """Top view on a matplotlib ``ax``: the cart frame C's path (solid), the fixed
    axle's midpoint (dotted), the goals as arrows (default: the path's arrivals),
    the footsteps as sole rectangles rotated by their yaw (left blue, right red).

    Args:
        ax: a matplotlib Axes.
        path: the cart path.
        footsteps: :class:`RouteFootstep` items (e.g. ``RoutePlan.footsteps``).
        goals: goal poses (x, y, yaw) [m, m, rad] to draw, or None.
        n_samples: points along the path.
    """
    from matplotlib.patches import Polygon

    from cartpush_drake.robots.nao import SOLE_HEEL_X, SOLE_INNER_Y, SOLE_OUTER_Y, SOLE_TOE_X

    s = np.linspace(0.0, path.length, n_samples)
    c = np.array([cart_pose_at(path, v) for v in s])
    a = np.array([path.point(v) for v in s])
    ax.plot(c[:, 0], c[:, 1], "k-", lw=1.5, label="cart C")
    ax.plot(a[:, 0], a[:, 1], "k:", lw=1.0, label="fixed axle")
    if goals is None:
        goals = [g.pose for g in path.arrivals]
    if goals:
        g = np.asarray(goals, dtype=float)
        ax.quiver(g[:, 0], g[:, 1], np.cos(g[:, 2]), np.sin(g[:, 2]), color="g",
                  angles="xy", scale_units="xy", scale=10.0, width=0.006, label="goals")
    for fs in footsteps:
        outer, inner = (SOLE_OUTER_Y, -SOLE_INNER_Y) if fs.side == "L" else \
            (-SOLE_OUTER_Y, SOLE_INNER_Y)
        corners = np.array([[SOLE_TOE_X, inner], [SOLE_TOE_X, outer],
                            [SOLE_HEEL_X, outer], [SOLE_HEEL_X, inner]])
        rot = np.array([[math.cos(fs.yaw), -math.sin(fs.yaw)],
                        [math.sin(fs.yaw), math.cos(fs.yaw)]])
        pts = corners @ rot.T + [fs.x, fs.y]
        ax.add_patch(Polygon(pts, closed=True, fill=False, lw=0.6,
                             ec="tab:blue" if fs.side == "L" else "tab:red"))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
