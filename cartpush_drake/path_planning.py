"""Routes planned with the robot's own limits: the fastest path of the cart
across a floor of patches and obstacles that the feasibility map says the
robot carries the load on.

The seed paper ends: the dynamic models "could also be used in determining a
feasible and optimal path while considering the limitations of the humanoid
robot, the characteristics of the cart and the transported load". This module
is that planner, on the project's feasibility map
(:func:`cartpush_drake.feasibility_map.max_load`: the largest load by floor
C_rr, slope and step length).

**The search.** A* (P. E. Hart, N. J. Nilsson and B. Raphael, "A formal basis
for the heuristic determination of minimum cost paths", IEEE Transactions on
Systems Science and Cybernetics 4, 1968) over a lattice of poses of the
cart's steering point A (the fixed axle's midpoint, :mod:`cartpush_drake.routes`):
positions on a square grid of ``resolution`` in the start's frame, headings
in ``headings`` equal steps from the start's. From a node of heading k the
edges go to the next grid point along heading k or its two neighbours, with
heading k or its two neighbours: nine edges, each the shortest Dubins path of
the route's smallest turning radius between the two poses, the very path
:func:`cartpush_drake.routes.cart_path` plans between those goals, so the
planned route is the one the robot walks. The goal (generally off the
lattice) is joined by a Dubins path from every expanded node within
``goal_reach`` of it. The heuristic is the straight-line time at the gait's
speed, admissible because arcs are walked slower. The route starts with
``lead_in`` straight ahead (a load on the cart from the start is weighed on
straight steps) where that is free and carries the load.

**Costs and limits.** An edge's cost is its walking time with the gait: a
straight at ``step_length`` per ``step_period``, an arc at the path per step
the route's step limits allow on its radius
(:func:`~cartpush_drake.routes.path_per_step`). An edge is allowed when every
sampled footprint point (the cart's table and wheels, the robot's body beside
and behind the handle) stays inside the area and off every obstacle by
``clearance``, and when the largest C_rr within ``clearance`` of the cart's
four wheels along it carries the load by the map with ``margin_kg`` (level floors only: slope 0).
One gait (step length) per route: the search runs for each of the map's step
lengths and the fastest feasible route wins.

**The output** (:class:`PlannedRoute`): waypoints of the cart frame C in the
``route:`` form (each relative to the previous goal; runs of one straight
merged), the gait, the time and per-stretch C_rr and load margins; a route
that no gait carries is a one-line :class:`ValueError` naming what blocks it
(an obstacle at the goal, the area, or the patch that the shortest
collision-free route crosses with its largest load).
"""

from __future__ import annotations

import dataclasses as dc
import heapq
import math
import time

import numpy as np

from cartpush_drake.feasibility_map import load_table, max_load
from cartpush_drake.gait import WalkConfig
from cartpush_drake.robots.floor import FloorConfig, FloorObstacle, FloorPatch, FloorRect
from cartpush_drake.routes import (
    DEFAULT_AXLE_X,
    RouteLimits,
    Segment,
    Waypoint,
    dubins_leg,
    path_per_step,
)

#: The rasters' cell [m].
RASTER_M = 0.01


#: A rectangle of the floor plane, world frame [m] (the planning area).
Area = FloorRect


@dc.dataclass
class PlannerConfig:
    """Settings of the search.

    Args:
        resolution: the lattice's grid step [m].
        headings: the lattice's number of headings (8: every 45°).
        margin_kg: the load a stretch must carry beyond the planned one [kg].
        clearance: the footprint's smallest distance to an obstacle or the
            area's edge, and the wheels' to a patch of a larger C_rr than the
            one they are planned on [m]: at least the cart's path error in
            full physics.
        turn_radius: the route's arcs (of the steering point): the planned
            route's ``limits.min_turn_radius`` [m]; at least the route's
            smallest (0.10 m), larger walks faster (on 0.10 m the steps shrink
            to 8 mm of path, on 0.4 m to 3 cm of 4 cm).
        goal_reach: nodes within this of the goal try to join it [m].
        step_lengths: the gaits tried [m] (empty: the feasibility map's).
        max_expansions: the search gives up after this many nodes.
        lead_in: the route starts with this much straight ahead [m] (rounded
            to whole lattice steps; none where it is blocked or the goal is
            nearer): the load on the cart from the start is weighed on
            straight steps (the change detector does not judge steps in a
            turn), before the first turn.
    """

    resolution: float = 0.1  # [m]
    headings: int = 8
    margin_kg: float = 0.25  # [kg]
    clearance: float = 0.05  # [m]
    turn_radius: float = 0.4  # [m]
    goal_reach: float = 0.6  # [m]
    step_lengths: list[float] = dc.field(default_factory=list)  # [m]
    max_expansions: int = 200000
    lead_in: float = 0.2  # [m]

    def validate(self) -> None:
        """Raise ValueError (one line) on settings the search cannot use."""
        if not (0.02 <= self.resolution <= 1.0
                and abs(self.resolution / RASTER_M - round(self.resolution / RASTER_M)) < 1e-9):
            raise ValueError("planner.resolution must be a whole number of centimetres in "
                             f"[0.02, 1] m, got {self.resolution}")
        if self.headings not in (4, 8, 16):
            raise ValueError(f"planner.headings must be 4, 8 or 16, got {self.headings}")
        if not (self.margin_kg >= 0 and self.clearance >= 0 and self.goal_reach > 0
                and 0 <= self.lead_in <= 5.0):
            raise ValueError("planner: margin_kg >= 0, clearance >= 0, goal_reach > 0 and "
                             "lead_in in [0, 5] m needed")
        if not 0.1 <= self.turn_radius <= 2.0:
            raise ValueError(f"planner.turn_radius must be in [0.1, 2] m, got {self.turn_radius}")
        if any(not 0 < s <= 0.08 for s in self.step_lengths):
            raise ValueError("planner.step_lengths must be in (0, 0.08] m")


@dc.dataclass
class PlanningMap:
    """The floor a route is planned on (a YAML file, ``yaml_load_typed``).

    Args:
        area: the floor the robot and the cart may use (walls beyond) [m].
        floor: the floor's kind (``flat`` or ``carpet``) and its patches of
            another rolling coefficient (:class:`~cartpush_drake.robots.floor.FloorPatch`),
            as in a scenario's ``floor:``.
        obstacles: keep-out rectangles (furniture, walls:
            :class:`~cartpush_drake.robots.floor.FloorObstacle`) [m].
        feasibility_file: the feasibility map (``feasibility.json``), relative
            to the map file; empty: the bundled one.
        planner: the search's settings (:class:`PlannerConfig`).
    """

    area: Area = dc.field(default_factory=lambda: Area(-0.5, 3.0, -1.5, 1.5))
    floor: FloorConfig = dc.field(default_factory=FloorConfig)
    obstacles: list[FloorObstacle] = dc.field(default_factory=list)
    feasibility_file: str = ""
    planner: PlannerConfig = dc.field(default_factory=lambda: PlannerConfig())

    def validate(self) -> None:
        """Raise ValueError (one line) on a map that cannot be planned on."""
        self.area.validate("area")
        self.floor.validate()
        if self.floor.obstacles:
            raise ValueError("a map's obstacles go in its top-level 'obstacles:', "
                             "not in floor.obstacles")
        for k, o in enumerate(self.obstacles):
            o.validate(f"obstacles[{k}]")
        self.planner.validate()


@dc.dataclass(frozen=True)
class Geometry:
    """The robot and cart as the planner sees them.

    Args:
        cart_offset: C's distance ahead of the robot's mid-feet point [m].
        axle_x: the steering point's chassis x (:data:`~cartpush_drake.routes.DEFAULT_AXLE_X`) [m].
        wheelbase, track: the cart's wheel spacing along and across C [m].
        table: the cart's table top (length along C's x, width) about C [m].
        robot: the robot's footprint about its mid-feet point, (back, front,
            half width) [m]: the soles, the body and the arms up to the handle
            are inside (front reaches the handle).
        walk: the gait's timing (``step_period``) and foot width.
        limits: the route's step and turn limits (its ``max_step_length`` is
            replaced by each gait's step length).
    """

    cart_offset: float = 0.28
    axle_x: float = DEFAULT_AXLE_X
    wheelbase: float = 0.24
    track: float = 0.20
    table: tuple[float, float] = (0.32, 0.24)
    robot: tuple[float, float, float] = (0.06, 0.10, 0.15)
    walk: WalkConfig = dc.field(default_factory=WalkConfig)
    limits: RouteLimits = dc.field(default_factory=RouteLimits)

    def outline(self) -> np.ndarray:
        """Footprint points (M, 2) in the steering point's frame [m]: the
        table's and the robot's outlines every 4 cm."""
        def rect(x0, x1, hy):
            nx = max(2, int(math.ceil((x1 - x0) / 0.04)) + 1)
            ny = max(2, int(math.ceil(2 * hy / 0.04)) + 1)
            xs, ys = np.linspace(x0, x1, nx), np.linspace(-hy, hy, ny)
            return np.concatenate([np.c_[xs, np.full(nx, -hy)], np.c_[xs, np.full(nx, hy)],
                                   np.c_[np.full(ny, x0), ys], np.c_[np.full(ny, x1), ys]])

        c = -self.axle_x  # C in A's frame
        lx, ly = self.table
        m = c - self.cart_offset  # the mid-feet point in A's frame
        back, front, hy = self.robot
        return np.concatenate([rect(c - lx / 2, c + lx / 2, ly / 2),
                               rect(m - back, m + front, hy)])

    def wheels(self) -> np.ndarray:
        """The four wheels' contact points (4, 2) in the steering point's frame [m]."""
        c = -self.axle_x
        return np.array([[c + sx * self.wheelbase / 2, sy * self.track / 2]
                         for sx in (1, -1) for sy in (1, -1)])


@dc.dataclass
class PlannedRoute:
    """A planned route (see the module docstring).

    Attributes:
        waypoints: the cart frame C's goals in the ``route:`` form.
        step_length: the gait [m].
        turn_radius: the arcs' radius (the route's ``limits.min_turn_radius``) [m].
        time_s: the walking time by the plan (straights and arcs at their
            paces; the stand and the start and stop steps not included) [s].
        length_m: the steering point's path length [m].
        segments: the path's segments (world frame, the steering point's).
        stretches: per waypoint, ``{"waypoint", "c_rr_max", "max_load_kg",
            "margin_kg"}`` (the largest C_rr under the wheels on it and what the
            map carries there with the gait).
        gaits: per step length tried, the route's time, or None (no route, or
            none faster than a longer step's: the search stops there).
        start, goal: C's poses (x, y, yaw) [m, m, rad].
        load_kg: the planned load [kg].
        expansions: the nodes expanded over every gait.
        planning_time_s: the wall time of the planning [s].
    """

    waypoints: list[Waypoint]
    step_length: float
    turn_radius: float
    time_s: float
    length_m: float
    segments: list[Segment]
    stretches: list[dict]
    gaits: dict
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    load_kg: float
    expansions: int
    planning_time_s: float

    def to_json(self) -> dict:
        """The route as JSON-safe values (``plan.json``)."""
        return {
            "load_kg": self.load_kg, "step_length_m": self.step_length,
            "turn_radius_m": self.turn_radius,
            "time_s": self.time_s, "length_m": self.length_m,
            "start": list(self.start), "goal": list(self.goal),
            "waypoints": [dc.asdict(w) for w in self.waypoints],
            "stretches": self.stretches,
            "gaits": {f"{k:g}": v for k, v in self.gaits.items()},
            "expansions": self.expansions, "planning_time_s": self.planning_time_s,
        }


def _dilate_max(a: np.ndarray, r: int) -> np.ndarray:
    """Each cell's largest value within ``r`` cells along x and y (a square window)."""
    out = a.copy()
    for axis in (0, 1):
        src = out.copy()
        n = src.shape[axis]
        for d in range(1, min(r, n - 1) + 1):
            lo = [slice(None)] * 2
            hi = [slice(None)] * 2
            lo[axis], hi[axis] = slice(0, n - d), slice(d, n)
            out[tuple(lo)] = np.maximum(out[tuple(lo)], src[tuple(hi)])
            out[tuple(hi)] = np.maximum(out[tuple(hi)], src[tuple(lo)])
    return out


class _Rasters:
    """The area's obstacles (inflated by the clearance, everything outside the
    area included) and C_rr at ``RASTER_M``, each cell the largest within the
    clearance (a wheel a clearance off its planned track still sees no worse
    floor)."""

    def __init__(self, world: PlanningMap, clearance: float):
        a = world.area
        self.x0, self.y0 = a.x_min, a.y_min
        nx = int(math.ceil((a.x_max - a.x_min) / RASTER_M)) + 1
        ny = int(math.ceil((a.y_max - a.y_min) / RASTER_M)) + 1
        xs = a.x_min + RASTER_M * np.arange(nx)
        ys = a.y_min + RASTER_M * np.arange(ny)
        self.c_rr = np.full((nx, ny), world.floor.c_rr())
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        for p in world.floor.patches:  # the last listed wins
            self.c_rr[p.contains_points(gx, gy)] = p.rolling_coefficient
        self.c_rr = _dilate_max(self.c_rr, int(math.ceil(clearance / RASTER_M - 1e-9)))
        self.blocked = np.zeros((nx, ny), dtype=np.int16)  # 0 free, −1 outside, k+1 obstacle k
        inside_x = (xs >= a.x_min + clearance) & (xs <= a.x_max - clearance)
        inside_y = (ys >= a.y_min + clearance) & (ys <= a.y_max - clearance)
        self.blocked[~np.outer(inside_x, inside_y)] = -1
        for k, o in enumerate(world.obstacles):
            self.blocked[np.ix_((xs >= o.x_min - clearance) & (xs <= o.x_max + clearance),
                                (ys >= o.y_min - clearance) & (ys <= o.y_max + clearance))] = k + 1
        self.shape = (nx, ny)

    def cells(self, pts: np.ndarray) -> np.ndarray:
        """World points (M, 2) [m] as raster cells (M, 2), rounded."""
        return np.rint((pts - np.array([self.x0, self.y0])) / RASTER_M).astype(np.int64)

    def hit_cells(self, ij: np.ndarray) -> int:
        """0 if every cell is free, −1 if one is outside the area, else 1 + the
        index of an obstacle hit."""
        i, j = ij[:, 0], ij[:, 1]
        if i.min() < 0 or j.min() < 0 or i.max() >= self.shape[0] or j.max() >= self.shape[1]:
            return -1
        b = self.blocked[i, j]
        if not b.any():
            return 0
        nz = b[b != 0]
        return int(nz[0])

    def hit(self, pts: np.ndarray) -> int:
        """:meth:`hit_cells` of world points [m]."""
        return self.hit_cells(self.cells(pts))

    def worst_c_rr_cells(self, ij: np.ndarray) -> float:
        """The largest C_rr at cells inside the raster (after :meth:`hit_cells`)."""
        return float(self.c_rr[ij[:, 0], ij[:, 1]].max())

    def worst_c_rr(self, pts: np.ndarray) -> float:
        """The largest C_rr at world points [m] (clamped to the raster)."""
        ij = self.cells(pts)
        ij[:, 0] = np.clip(ij[:, 0], 0, self.shape[0] - 1)
        ij[:, 1] = np.clip(ij[:, 1], 0, self.shape[1] - 1)
        return self.worst_c_rr_cells(ij)


def _samples(segments: list[Segment], spacing: float = 0.02) -> np.ndarray:
    """Poses (K, 3) along ``segments`` every ``spacing`` of arc length (and per
    5° of turn), both ends included."""
    out = []
    for seg in segments:
        n = max(1, int(math.ceil(max(seg.length / spacing,
                                     abs(seg.curvature) * seg.length / math.radians(5)))))
        for u in np.linspace(0.0, seg.length, n + 1):
            out.append(seg.pose(seg.s0 + u))
    return np.array(out)


def _place(points: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """``points`` (M, 2) of the steering point's frame at each of ``poses``
    (K, 3): world points (K·M, 2)."""
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    x = poses[:, 0:1] + c * points[None, :, 0] - s * points[None, :, 1]
    y = poses[:, 1:2] + s * points[None, :, 0] + c * points[None, :, 1]
    return np.stack([x.ravel(), y.ravel()], axis=-1)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _compose(pose, forward, left, turn):
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return (pose[0] + c * forward - s * left, pose[1] + s * forward + c * left, pose[2] + turn)


class _Edges:
    """The lattice's edges with their samples, checks and costs, cached."""

    def __init__(self, world, config, geometry, rasters, start_a):
        self.g, self.r = geometry, rasters
        self.h, self.K = config.resolution, config.headings
        self.start = start_a
        self.radius = config.turn_radius
        self.outline, self.wheel_pts = geometry.outline(), geometry.wheels()
        self._prims: dict = {}
        self._checked: dict = {}
        self._joins: dict = {}
        # the lattice is axis-aligned (its origin's yaw is 0) on whole raster cells
        self.cells_per_node = int(round(self.h / RASTER_M))
        #: the start node: heading k0 of the lattice at its origin
        self.start_node = (0, 0, 0)

    def pose(self, node) -> tuple[float, float, float]:
        """World pose of the steering point at lattice node (i, j, k)."""
        i, j, k = node
        return _compose(self.start, i * self.h, j * self.h, k * 2.0 * math.pi / self.K)

    def direction(self, k: int) -> tuple[int, int]:
        """The grid step along lattice heading k."""
        a = k * 2.0 * math.pi / self.K
        c, s = math.cos(a), math.sin(a)
        m = max(abs(c), abs(s))
        return int(round(c / m)), int(round(s / m))

    def primitives(self, k: int) -> list:
        """The edges from heading k: (di, dj, k', segments in the lattice frame
        from its origin, the footprint outline's and the wheels' sample points
        relative to the node's world position, the straight and arc lengths)."""
        k %= self.K
        if k not in self._prims:
            step = 2.0 * math.pi / self.K
            a0 = k * step
            reach = self.radius * step + 2.5 * self.h  # the longest turn kept [m]
            n = int(math.ceil(reach / self.h))
            di, dj = self.direction(k)
            candidates = [(di, dj, k)]  # one cell straight ahead
            for dk in (-1, 1):  # a turn by one heading step: one turning direction only
                candidates += [(i, j, k + dk) for i in range(-n, n + 1)
                               for j in range(-n, n + 1)
                               if (i, j) != (0, 0) and math.hypot(i, j) * self.h <= reach]
            prims = []
            x0, y0, _ = self.pose((0, 0, k))
            for di, dj, k2 in candidates:
                leg = dubins_leg((0.0, 0.0, a0), (di * self.h, dj * self.h, k2 * step),
                                 self.radius)
                if leg is None:
                    continue
                turning = sum(abs(g.curvature) * g.length for g in leg)
                if abs(turning - abs(k2 - k) * step) > 1e-9:
                    continue  # a loop or an S-bend: the lattice has better ways
                if sum(g.length for g in leg) > reach:
                    continue  # longer turns are a shorter one and straights
                poses = _samples(self.world((0, 0, k), leg))
                lengths = (sum(g.length for g in leg if g.curvature == 0.0),
                           sum(g.length for g in leg if g.curvature != 0.0))
                prims.append((di, dj, k2, leg, self.r.cells(_place(self.outline, poses)),
                              self.r.cells(_place(self.wheel_pts, poses)), lengths))
            self._prims[k] = prims
        return self._prims[k]

    def check_edge(self, node, prim):
        """(obstacle hit code, worst C_rr) of primitive ``prim`` from ``node``, cached."""
        i, j, k = node
        key = (i, j, k, prim[0], prim[1], prim[2])
        out = self._checked.get(key)
        if out is None:
            shift = np.array([i * self.cells_per_node, j * self.cells_per_node])
            hit = self.r.hit_cells(prim[4] + shift)
            worst = self.r.worst_c_rr_cells(prim[5] + shift) if hit == 0 else math.inf
            out = self._checked[key] = (hit, worst)
        return out

    def join_goal(self, node, goal_a):
        """The Dubins leg from ``node`` to the goal and its (hit, worst C_rr), cached."""
        out = self._joins.get(node)
        if out is None:
            leg = dubins_leg(self.pose(node), goal_a, self.radius)
            if leg is None:
                out = (None, (-1, math.inf))
            elif not leg:  # the node is the goal: nothing to check
                out = ([], (0, None))
            else:
                out = (leg, self.check(None, leg))
            self._joins[node] = out
        return out

    def check(self, key, segments):
        """(obstacle hit code, worst C_rr) of a path (world-frame segments)."""
        poses = _samples(segments)
        hit = self.r.hit(_place(self.outline, poses))
        worst = self.r.worst_c_rr(_place(self.wheel_pts, poses)) if hit == 0 else math.inf
        return hit, worst

    def world(self, node, leg) -> list[Segment]:
        """A primitive's segments placed at ``node`` (world frame)."""
        x, y, _ = self.pose(node)
        c, s = math.cos(self.start[2]), math.sin(self.start[2])
        out = []
        for seg in leg:
            out.append(Segment(seg.s0, seg.length, x + c * seg.x0 - s * seg.y0,
                               y + s * seg.x0 + c * seg.y0, seg.yaw0 + self.start[2],
                               seg.curvature))
        return out


def _time(segments, speed_straight, speed_arc) -> float:
    return sum(seg.length / (speed_straight if seg.curvature == 0.0 else speed_arc)
               for seg in segments)


def _lead_in(edges: _Edges, cells: int, carries):
    """The first ``cells`` straight edges from the start node: ``(path of
    (from node, (to node, leg)) pairs, end node)``, or None where one is blocked or
    does not carry the load."""
    path, node = [], edges.start_node
    k = node[2]
    di, dj = edges.direction(k)
    for _ in range(cells):
        prim = next(p for p in edges.primitives(k) if p[:3] == (di, dj, k))
        hit, worst = edges.check_edge(node, prim)
        if hit != 0 or (carries is not None and not carries(worst)):
            return None
        nxt = (node[0] + di, node[1] + dj, k)
        path.append((node, (nxt, prim[3])))  # (from, (to, leg)) as the search's
        node = nxt
    return path, node


def _search(edges: _Edges, goal_a, carries, speeds, config: PlannerConfig,
            bound: float = math.inf):
    """A* to ``goal_a`` from the start node, through ``config.lead_in``
    straight ahead first (without it when that finds nothing).
    ``carries(c_rr)``: whether a C_rr carries the load (None: every C_rr
    does); ``bound``: give up once no route can be faster (a faster gait's
    time). Returns (path of (node, leg) pairs with the goal leg last, or None;
    expansions; the blocking C_rr seen)."""
    cells = int(round(config.lead_in / config.resolution))
    lead = _lead_in(edges, cells, carries) if cells > 0 else None
    if lead is not None:
        v_s = speeds[0]
        g0 = cells * config.resolution / v_s
        path, n, blocked = _astar(edges, goal_a, carries, speeds, config, bound,
                                  lead[1], g0)
        if path is not None:
            return lead[0] + path, n, blocked
        more, n2, blocked2 = _astar(edges, goal_a, carries, speeds, config, bound)
        return more, n + n2, blocked | blocked2
    return _astar(edges, goal_a, carries, speeds, config, bound)


def _astar(edges: _Edges, goal_a, carries, speeds, config: PlannerConfig,
           bound: float = math.inf, start=None, g0: float = 0.0):
    """A* from ``start`` (reached at cost ``g0``) to ``goal_a`` (see :func:`_search`)."""
    v_s, v_a = speeds
    gx, gy = goal_a[0], goal_a[1]
    start = edges.start_node if start is None else start

    def h(pose):
        return math.hypot(pose[0] - gx, pose[1] - gy) / v_s

    best = {start: g0}
    parent: dict = {}
    # ties of cost broken by the node: the goal first, then (i, j, k) in order
    heap = [(g0 + h(edges.pose(start)), g0, (0, start), start)]
    expansions = 0
    blocked_by = set()
    while heap:
        f, g, _, node = heapq.heappop(heap)
        if f >= bound:
            break
        if node == "goal":
            path = []
            while node != start:
                node, leg = parent[node]
                path.append((node, leg))
            return path[::-1], expansions, blocked_by
        if g > best.get(node, math.inf) + 1e-12:
            continue
        expansions += 1
        if expansions > config.max_expansions:
            break
        pose = edges.pose(node)
        if math.hypot(pose[0] - gx, pose[1] - gy) <= config.goal_reach:
            leg, (hit, worst) = edges.join_goal(node, goal_a)
            if leg is not None and hit == 0:
                if carries is None or not leg or carries(worst):
                    g2 = g + _time(leg, v_s, v_a)
                    if g2 < best.get("goal", math.inf):
                        best["goal"] = g2
                        parent["goal"] = (node, ("goal", leg))
                        heapq.heappush(heap, (g2, g2, (-1,), "goal"))
                else:
                    blocked_by.add(worst)
        i, j, k = node
        for prim in edges.primitives(k):
            di, dj, k2, leg, _, _, (ls, la) = prim
            nxt = (i + di, j + dj, k2 % edges.K)
            hit, worst = edges.check_edge(node, prim)
            if hit != 0:
                continue
            if carries is not None and not carries(worst):
                blocked_by.add(worst)
                continue
            g2 = g + ls / v_s + la / v_a
            if g2 < best.get(nxt, math.inf) - 1e-12:
                best[nxt] = g2
                parent[nxt] = (node, (nxt, leg))
                heapq.heappush(heap, (g2 + h(edges.pose(nxt)), g2, (0, nxt), nxt))
    return None, expansions, blocked_by


def _waypoints(goals_c) -> list[Waypoint]:
    """C's goal poses → ``route:`` waypoints (each relative to the previous)."""
    out = []
    for p, q in zip(goals_c, goals_c[1:], strict=False):
        c, s = math.cos(p[2]), math.sin(p[2])
        dx, dy = q[0] - p[0], q[1] - p[1]
        out.append(Waypoint(forward=c * dx + s * dy, left=-s * dx + c * dy,
                            turn_deg=math.degrees(_wrap(q[2] - p[2]))))
    return out


def plan_route(world: PlanningMap, load_kg: float, goal, *,
               geometry: Geometry | None = None, config: PlannerConfig | None = None,
               table: dict | None = None, start=None) -> PlannedRoute:
    """The fastest route of the cart from the robot's start to ``goal`` that the
    feasibility map says carries ``load_kg`` everywhere (module docstring).

    Args:
        world: the floor, its patches and obstacles.
        load_kg: the load on the cart [kg].
        goal: C's goal pose (x [m], y [m], yaw [rad]), world frame.
        start: C's start pose (x [m], y [m], yaw [rad]), world frame, its yaw
            a whole number of the lattice's heading steps (a replan during a
            walk, from a pose of a planned route); default: the robot's start,
            ``(geometry.cart_offset, 0, 0)``. The lattice is laid from the
            start's position, along world x.
        geometry: the robot and cart (default: the default scenario's).
        config: the search's settings (default: ``world.planner``).
        table: the feasibility map's content (default: ``world.feasibility_file``
            or the bundled map).

    Raises:
        ValueError: one line: bad settings, a goal on an obstacle or outside
            the area, a goal no collision-free route reaches, or one that no
            gait carries the load to (naming the C_rr that blocks it and the
            most any gait carries there).
    """
    t0 = time.perf_counter()
    geometry = geometry or Geometry()
    config = config or world.planner
    world.validate()
    config.validate()
    if not (math.isfinite(load_kg) and load_kg >= 0):
        raise ValueError(f"--load must be >= 0 kg, got {load_kg}")
    table = table if table is not None else load_table(world.feasibility_file or None)
    steps = sorted(config.step_lengths) or sorted(
        {c["step_length_m"] for c in table["cells"]})
    rasters = _Rasters(world, config.clearance)
    start_c = (geometry.cart_offset, 0.0, 0.0) if start is None else tuple(
        float(v) for v in start)
    start_a = _compose(start_c, geometry.axle_x, 0.0, 0.0)
    step_yaw = 2.0 * math.pi / config.headings
    k0 = round(start_a[2] / step_yaw)
    if abs(start_a[2] - k0 * step_yaw) > 1e-9:
        raise ValueError(f"the start heading {math.degrees(start_a[2]):g}° is not a multiple "
                         f"of the lattice's {math.degrees(step_yaw):g}°")
    gx, gy, gyaw = (float(v) for v in goal)
    goal_a = _compose((gx, gy, gyaw), geometry.axle_x, 0.0, 0.0)
    edges = _Edges(world, config, geometry, rasters, (start_a[0], start_a[1], 0.0))
    edges.start_node = (0, 0, k0 % config.headings)
    names = {k + 1: (o.name or f"obstacles[{k}]") for k, o in enumerate(world.obstacles)}
    for label, pose in (("the start", start_a), ("the goal", goal_a)):
        hit = rasters.hit(_place(edges.outline, np.array([pose])))
        if hit:
            where = "leaves the area" if hit < 0 else f"touches {names[hit]}"
            raise ValueError(f"{label}: the robot and cart there {where} "
                             f"(clearance {config.clearance:g} m)")

    def carries_fn(step):
        memo = {}

        def carries(c):
            if c not in memo:
                try:
                    memo[c] = max_load(c, 0.0, step, table) >= load_kg + config.margin_kg
                except ValueError:  # a C_rr outside the map: no promise
                    memo[c] = False
            return memo[c]
        return carries

    gaits, best, expansions, blocking = {}, None, 0, set()
    for step in sorted(steps, reverse=True):  # the fastest first: a bound for the others
        limits = dc.replace(geometry.limits, max_step_length=step,
                            min_turn_radius=config.turn_radius)
        T = geometry.walk.step_period
        v_s = path_per_step(math.inf, geometry.walk, geometry.cart_offset, limits,
                            geometry.axle_x) / T
        v_a = path_per_step(edges.radius, geometry.walk, geometry.cart_offset, limits,
                            geometry.axle_x) / T
        path, n, blocked = _search(edges, goal_a, carries_fn(step), (v_s, v_a), config,
                                   bound=math.inf if best is None else best[0])
        expansions += n
        blocking |= blocked
        if path is None:
            gaits[step] = None
            continue
        legs = [edges.world(node, leg) if tag != "goal" else leg
                for node, (tag, leg) in path if leg]  # a node on the goal: no leg
        t = sum(_time(leg, v_s, v_a) for leg in legs)
        gaits[step] = t
        if best is None or t < best[0] - 1e-9:
            best = (t, step, path, legs)
    if best is None:
        floor_c = world.floor.c_rr()
        if not any(carries_fn(step)(floor_c) for step in steps):
            raise ValueError(f"no gait carries {load_kg:g} kg (+{config.margin_kg:g} kg margin) "
                             f"even on the {world.floor.kind} floor (C_rr {floor_c:g}): the map "
                             f"carries at most {_most_carried(floor_c, steps, table)} there")
        free, n, _ = _search(edges, goal_a, None, (1.0, 1.0), config)
        expansions += n
        if free is None:
            raise ValueError(f"no route reaches the goal ({gx:g}, {gy:g}, "
                             f"{math.degrees(gyaw):g}°) without touching an obstacle or "
                             f"leaving the area (clearance {config.clearance:g} m, lattice "
                             f"{config.resolution:g} m)")
        legs = [edges.world(node, leg) if tag != "goal" else leg
                for node, (tag, leg) in free if leg]
        worst = max(edges.check(None, leg)[1] for leg in legs)
        most = _most_carried(worst, steps, table)
        where = _patch_named(world.floor, worst)
        raise ValueError(f"no gait carries {load_kg:g} kg (+{config.margin_kg:g} kg margin) "
                         f"to the goal: the shortest collision-free route crosses {where} "
                         f"(C_rr {worst:g}), where the map carries at most {most}")
    t_best, step, path, legs = best
    goals_c = [start_c]
    for leg in legs:  # each edge's end is a goal; runs of one straight merged
        end = leg[-1].end
        pose_c = _compose(end, -geometry.axle_x, 0.0, 0.0)
        straight = all(s.curvature == 0.0 for s in leg)
        if (straight and len(goals_c) > 1 and goals_c[-1][3]
                and abs(_wrap(goals_c[-1][2] - pose_c[2])) < 1e-12):
            goals_c[-1] = (*pose_c, True)
        else:
            goals_c.append((*pose_c, straight))
    goals = [g[:3] for g in goals_c]
    goals[0] = start_c
    waypoints = _waypoints(goals)
    stretches = []
    for k, (p, q) in enumerate(zip(goals, goals[1:], strict=False), 1):
        seg_legs = dubins_leg(_compose(p, geometry.axle_x, 0.0, 0.0),
                              _compose(q, geometry.axle_x, 0.0, 0.0), edges.radius)
        worst = edges.check(None, seg_legs)[1]
        carried = max_load(worst, 0.0, step, table)
        stretches.append({"waypoint": k, "c_rr_max": worst, "max_load_kg": carried,
                          "margin_kg": carried - load_kg})
    segments = [s for leg in legs for s in leg]
    s = 0.0
    placed = []
    for seg in segments:
        placed.append(dc.replace(seg, s0=s))
        s += seg.length
    return PlannedRoute(waypoints, step, config.turn_radius, t_best, s, placed, stretches, gaits,
                        start_c, (gx, gy, gyaw), float(load_kg), expansions,
                        time.perf_counter() - t0)


def load_planning_map(path) -> PlanningMap:
    """A :class:`PlanningMap` from a YAML file (``yaml_load_typed``), its
    ``feasibility_file`` made absolute, validated.

    Raises:
        ValueError: one line naming the file: unreadable, bad YAML, an
            unknown key (with the closest one), a wrong type, a bad value.
    """
    from pathlib import Path

    from cartpush_drake.yaml_schema import (
        load_typed,
        read_text_file,
        resolve_annotations,
        unknown_key,
        yaml_tree,
    )

    path = Path(path)
    text = read_text_file(path, ValueError, "map file ")
    data = yaml_tree(text, str(path), ValueError) or {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: a map file is a mapping (area:, floor:, obstacles: ...)")
    resolve_annotations(PlanningMap)
    unknown = unknown_key(data, PlanningMap)
    if unknown:
        raise ValueError(f"{path}: {unknown}")
    world = load_typed(PlanningMap, data, str(path))
    if world.feasibility_file:
        f = Path(world.feasibility_file)
        world.feasibility_file = str(f if f.is_absolute() else path.parent / f)
    try:
        world.validate()
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None
    return world


def _most_carried(c_rr: float, steps, table) -> str:
    best = None
    for step in steps:
        try:
            v = max_load(c_rr, 0.0, step, table)
        except ValueError:
            continue
        if best is None or v > best[0]:
            best = (v, step)
    if best is None:
        return "nothing (outside the feasibility map)"
    top = table.get("settings", {}).get("max_load_kg")
    capped = " (the map's largest load: more was not tried)" if best[0] == top else ""
    return f"{best[0]:g} kg ({100 * best[1]:g} cm steps){capped}"


def _patch_named(floor: FloorConfig, c_rr: float) -> str:
    for p in reversed(floor.patches):
        if p.rolling_coefficient == c_rr:
            return f"patch {p.name!r}" if p.name else "a patch"
    return f"the {floor.kind} floor"


def plot_plan(route: PlannedRoute, world: PlanningMap, path, *,
              geometry: Geometry | None = None) -> None:
    """A top view of the map, the route and its gait, written to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon, Rectangle

    geometry = geometry or Geometry()
    a = world.area
    fig, ax = plt.subplots(figsize=(7, 7 * (a.y_max - a.y_min) / (a.x_max - a.x_min) + 0.8))
    ax.add_patch(Rectangle((a.x_min, a.y_min), a.x_max - a.x_min, a.y_max - a.y_min,
                           fill=False, lw=2, color="k"))
    for p in world.floor.patches:
        b = p.bounds()
        x0, x1 = max(b[0], a.x_min), min(b[1], a.x_max)
        y0, y1 = max(b[2], a.y_min), min(b[3], a.y_max)
        label_at = (0.5 * (x0 + x1), 0.5 * (y0 + y1))
        if p.polygon:
            ax.add_patch(Polygon(p.polygon, closed=True, color="tab:brown", alpha=0.3))
            tri = max(p.triangles(), key=lambda t: abs(
                (t[1, 0] - t[0, 0]) * (t[2, 1] - t[0, 1])
                - (t[2, 0] - t[0, 0]) * (t[1, 1] - t[0, 1])))
            label_at = tuple(tri.mean(axis=0))  # on the patch (a C's box centre is not)
        else:
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color="tab:brown", alpha=0.3))
        ax.text(*label_at,
                f"{p.name or 'patch'}\nC_rr {p.rolling_coefficient:g}",
                ha="center", va="center", fontsize=8)
    for o in world.obstacles:
        ax.add_patch(Rectangle((o.x_min, o.y_min), o.x_max - o.x_min, o.y_max - o.y_min,
                               color="0.4"))
    poses = _samples(route.segments, 0.01)
    c = _place(np.array([[-geometry.axle_x, 0.0]]), poses)
    ax.plot(c[:, 0], c[:, 1], "-", color="tab:blue", lw=2, label="cart frame C")
    outline = geometry.outline()
    for pose in (poses[0], poses[-1]):
        pts = _place(outline, np.array([pose]))
        ax.plot(pts[:, 0], pts[:, 1], ".", ms=1.5, color="tab:gray")
    ax.plot(*route.goal[:2], "r*", ms=12, label="goal")
    ax.set_aspect("equal")
    ax.set_xlim(a.x_min - 0.05, a.x_max + 0.05)
    ax.set_ylim(a.y_min - 0.05, a.y_max + 0.05)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{route.load_kg:g} kg: {100 * route.step_length:g} cm steps, "
                 f"{route.time_s:.0f} s, {route.length_m:.2f} m")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


__all__ = ["Area", "FloorPatch", "Geometry", "PlannedRoute", "PlannerConfig", "PlanningMap",
           "load_planning_map", "plan_route", "plot_plan"]
