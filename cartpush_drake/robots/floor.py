"""The floors under robot and cart: flat, carpet (another rolling coefficient), a
ramp ahead of the robot (``slope``) and a uniform slope under both (``incline``).

:func:`add_floor` registers a half-space for ``flat`` / ``carpet`` / ``incline``
and two boxes for ``slope`` (flat for x < ``slope_start_x``, then a ramp), so
that robot and cart can start on level ground and meet the slope ahead of them.
``incline`` is an infinite uniform slope: the floor stays the level half-space
of the world frame, **the world frame is the slope's frame** (x along the slope,
z normal to it) **and gravity is tilted by θ** (:meth:`FloorConfig.gravity_vector`,
set on the plant by :func:`add_floor`).
"""

import dataclasses as dc
import logging
import math

import numpy as np
from pydrake.geometry import Box, Convex, HalfSpace, ProximityProperties
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant


class _NoDeformableHalfSpaceWarning(logging.Filter):
    """Drops Drake's warning that a rigid half-space gets no *deformable*
    contact data: the floor is a half-space, and the project has no deformable
    bodies, so the warning says nothing about its runs."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "half spaces are not currently supported for deformable" not in \
            record.getMessage()


_FILTER = _NoDeformableHalfSpaceWarning()

#: Visual colours (RGBA) by floor kind.
_FLOOR_RGBA = {
    "flat": np.array([0.75, 0.75, 0.72, 1.0]),
    "carpet": np.array([0.45, 0.15, 0.15, 1.0]),
    "slope": np.array([0.6, 0.7, 0.6, 1.0]),
    "incline": np.array([0.6, 0.7, 0.6, 1.0]),
}
#: The obstacles' colour in the recording.
_OBSTACLE_RGBA = np.array([0.35, 0.35, 0.4, 0.8])

#: The floor kinds :func:`add_floor` builds.
FLOOR_KINDS = ("flat", "carpet", "slope", "incline")


@dc.dataclass
class FloorRect:
    """A rectangle of the floor plane, world frame.

    Args:
        x_min, x_max: its extent along world x [m].
        y_min, y_max: its extent along world y [m].
        name: what it is (for the messages).
    """

    x_min: float = 0.0  # [m]
    x_max: float = 0.0  # [m]
    y_min: float = 0.0  # [m]
    y_max: float = 0.0  # [m]
    name: str = ""

    def validate(self, label: str) -> None:
        """Raise ValueError (one line naming ``label``) on an empty or
        non-finite rectangle."""
        box = (self.x_min, self.x_max, self.y_min, self.y_max)
        if not (all(math.isfinite(v) for v in box) and self.x_min < self.x_max
                and self.y_min < self.y_max):
            raise ValueError(f"{label}: need x_min < x_max and y_min < y_max (finite, m), "
                             f"got x {self.x_min:g}..{self.x_max:g}, "
                             f"y {self.y_min:g}..{self.y_max:g}")


@dc.dataclass
class FloorPatch(FloorRect):
    """A region of the floor plane with a rolling coefficient of its own (a
    carpet, a rug, a rough tile) [m, world frame]: a rectangle, or a polygon.

    Args:
        x_min, x_max, name: as in :class:`FloorRect` [m].
        y_min, y_max: its extent along world y [m] (default: a band across
            the floor).
        rolling_coefficient: C_rr of the cart's wheels on it [-].
        polygon: the vertices ``[[x, y], ...]`` of a simple polygon (at least
            3, in order, either sense, no edge crossing another) [m, world
            frame]; when given, the patch is the polygon (edges included) and
            ``x_min`` … ``y_max`` must be left out (:meth:`bounds` gives its
            bounding box).
    """

    y_min: float = -10.0  # [m]
    y_max: float = 10.0  # [m]
    rolling_coefficient: float = 0.15  # [-]
    polygon: list[list[float]] = dc.field(default_factory=list)  # [m]

    def validate(self, label: str) -> None:
        """Raise ValueError (one line naming ``label``, e.g.
        ``floor.patches[0]``) on an empty rectangle, a polygon that is not
        simple (fewer than 3 vertices, no area, crossing edges) or given with
        a rectangle, or a negative coefficient."""
        if self.polygon:
            rect = (self.x_min, self.x_max, self.y_min, self.y_max)
            if rect != (0.0, 0.0, -10.0, 10.0):
                raise ValueError(f"{label}: give either polygon or x_min/x_max/y_min/y_max, "
                                 "not both")
            _validate_polygon(self.polygon, label)
        else:
            super().validate(label)
        if not (math.isfinite(self.rolling_coefficient) and self.rolling_coefficient >= 0):
            raise ValueError(f"{label}.rolling_coefficient must be >= 0, "
                             f"got {self.rolling_coefficient}")

    def bounds(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` [m]: the rectangle, or the
        polygon's bounding box."""
        if not self.polygon:
            return self.x_min, self.x_max, self.y_min, self.y_max
        v = np.asarray(self.polygon, dtype=float)
        return (float(v[:, 0].min()), float(v[:, 0].max()),
                float(v[:, 1].min()), float(v[:, 1].max()))

    def contains(self, x: float, y: float) -> bool:
        """Whether world (x, y) [m] is on the patch (its edges included)."""
        if not self.polygon:
            return self.x_min <= x <= self.x_max and self.y_min <= y <= self.y_max
        return bool(self.contains_points(np.array([x]), np.array([y]))[0])

    def contains_points(self, x, y) -> np.ndarray:
        """:meth:`contains` of each point of the arrays ``x``, ``y`` (one
        shape) [m], as a boolean array: even-odd crossings, the edges
        included (within 1e-12 m)."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        if not self.polygon:
            return (x >= self.x_min) & (x <= self.x_max) & (y >= self.y_min) & (y <= self.y_max)
        v = np.asarray(self.polygon, dtype=float)
        inside = np.zeros(x.shape, dtype=bool)
        edge = np.zeros(x.shape, dtype=bool)
        for (x1, y1), (x2, y2) in zip(v, np.roll(v, -1, axis=0), strict=True):
            dx, dy = x2 - x1, y2 - y1
            cross = dx * (y - y1) - dy * (x - x1)
            dot = (x - x1) * dx + (y - y1) * dy
            edge |= ((np.abs(cross) <= 1e-12 * max(1.0, math.hypot(dx, dy)))
                     & (dot >= -1e-12) & (dot <= dx * dx + dy * dy + 1e-12))
            spans = (y1 > y) != (y2 > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                x_at = x1 + (y - y1) * dx / dy
            inside ^= spans & (x < x_at)
        return inside | edge

    def triangles(self) -> list[np.ndarray]:
        """The patch as triangles (each 3 × 2 vertices [m]; a rectangle: two),
        by ear clipping of the polygon (for drawing it)."""
        if not self.polygon:
            a = np.array([[self.x_min, self.y_min], [self.x_max, self.y_min],
                          [self.x_max, self.y_max], [self.x_min, self.y_max]])
            return [a[[0, 1, 2]], a[[0, 2, 3]]]
        return _ear_clip(np.asarray(self.polygon, dtype=float))


def _area2(v: np.ndarray) -> float:
    """Twice the signed area of polygon ``v`` (n × 2) [m²] (> 0: counter-clockwise)."""
    x, y = v[:, 0], v[:, 1]
    return float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _segments_cross(p1, p2, q1, q2) -> bool:
    """Whether the closed segments p1p2 and q1q2 (2-vectors) meet."""
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    def on(a, b, c):  # c on segment ab, given collinear
        return (min(a[0], b[0]) <= c[0] <= max(a[0], b[0])
                and min(a[1], b[1]) <= c[1] <= max(a[1], b[1]))

    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    if ((d1 > 0) != (d2 > 0)) and ((d3 > 0) != (d4 > 0)) and 0 not in (d1, d2, d3, d4):
        return True
    return ((d1 == 0 and on(q1, q2, p1)) or (d2 == 0 and on(q1, q2, p2))
            or (d3 == 0 and on(p1, p2, q1)) or (d4 == 0 and on(p1, p2, q2)))


def _validate_polygon(polygon, label: str) -> None:
    """Raise ValueError (one line naming ``label``) unless ``polygon`` is a
    simple polygon of at least 3 finite [x, y] vertices with an area."""
    if len(polygon) < 3 or any(len(p) != 2 for p in polygon):
        raise ValueError(f"{label}.polygon: need at least 3 vertices [x, y], got {polygon}")
    v = np.asarray(polygon, dtype=float)
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{label}.polygon: the vertices must be finite, got {polygon}")
    n = len(v)
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):  # neighbours share a vertex
                continue
            if _segments_cross(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]):
                raise ValueError(f"{label}.polygon: edges {i} and {j} cross (the polygon "
                                 "must be simple)")
    if abs(_area2(v)) < 1e-12:
        raise ValueError(f"{label}.polygon: it has no area")


def _ear_clip(v: np.ndarray) -> list[np.ndarray]:
    """Triangles (3 × 2 each) of the simple polygon ``v`` (n × 2), by ear clipping."""
    idx = list(range(len(v))) if _area2(v) > 0 else list(range(len(v)))[::-1]
    out = []
    while len(idx) > 3:
        for k in range(len(idx)):
            a, b, c = v[idx[k - 1]], v[idx[k]], v[idx[(k + 1) % len(idx)]]
            if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) <= 1e-15:
                continue  # a reflex or flat corner: not an ear
            tri = FloorPatch(polygon=[list(a), list(b), list(c)])
            others = [v[i] for i in idx if i not in (idx[k - 1], idx[k], idx[(k + 1) % len(idx)])]
            if others and np.any(tri.contains_points(np.array([p[0] for p in others]),
                                                     np.array([p[1] for p in others]))):
                continue
            out.append(np.array([a, b, c]))
            del idx[k]
            break
        else:  # numerically degenerate: fan the rest
            out.extend(np.array([v[idx[0]], v[idx[i]], v[idx[i + 1]]])
                       for i in range(1, len(idx) - 1))
            return out
    out.append(v[idx])
    return out


@dc.dataclass
class FloorObstacle(FloorRect):
    """A keep-out rectangle of the floor plane (a wall, furniture), world frame.

    Not a body of the plant: the run's metrics judge the cart's table and the
    robot's footprint at their true poses against it
    (:func:`cartpush_drake.evaluation.metrics.obstacle_metrics`), and the
    recording shows it.

    Args:
        x_min, x_max, y_min, y_max, name: the rectangle (:class:`FloorRect`) [m].
        height: its height, for the recording [m].
    """

    height: float = 0.5  # [m]

    def validate(self, label: str) -> None:
        """Raise ValueError (one line naming ``label``, e.g.
        ``floor.obstacles[0]``) on an empty rectangle or a height ≤ 0."""
        super().validate(label)
        if not (math.isfinite(self.height) and self.height > 0):
            raise ValueError(f"{label}: need height > 0 (finite, m), got {self.height:g}")


def c_rr_at(patches, default: float, x: float, y: float) -> float:
    """The rolling coefficient [-] at world (x, y) [m]: that of the last of
    ``patches`` that holds the point, else ``default``."""
    for p in reversed(patches):
        if p.contains(x, y):
            return float(p.rolling_coefficient)
    return float(default)


@dc.dataclass
class FloorConfig:
    """The floor under robot and cart.

    ``incline``: an infinite uniform slope of ``slope_deg`` under robot *and*
    cart. The world frame W is the slope's frame: its x axis runs along the
    slope (the walking direction, uphill for ``slope_deg`` > 0), its z axis is
    the slope's normal, and the floor is W's level half-space z ≤ 0 as on flat
    ground; gravity is tilted by θ instead, ``g_W = g (−sin θ, 0, −cos θ)``
    (:meth:`gravity_vector`). Every world-frame quantity of a run (positions,
    the ZMP, the push, the CoM acceleration) is then in the slope's frame; the
    wheels' rolling drag is C_rr·N with the plant's normal force N = m g cos θ.
    The robot's side knows the slope from the scenario (a planned, known
    slope): the control stack gives θ to the observer, the estimator, the
    scheduler's ZMP offset and the kinematic CoM's gravity. The simulated
    IMU's orientation is relative to W too (a real NAO's attitude is relative
    to gravity and would be rotated by the known θ).

    Args:
        kind: ``"flat"`` (level half-space), ``"carpet"`` (level half-space with
            ``carpet_rolling_coefficient``), ``"slope"`` (level for
            x < ``slope_start_x``, then a ramp of ``slope_deg``; the robot stays
            on level ground) or ``"incline"`` (a uniform slope of ``slope_deg``
            under robot and cart: tilted gravity, see above).
        rolling_coefficient: Rolling-resistance coefficient C_rr of the cart's
            wheels on the flat, slope or incline floor [-] (drag = C_rr·N).
        carpet_rolling_coefficient: C_rr on the carpet floor [-].
        friction: Coulomb friction coefficient of the floor surface [-].
        slope_deg: Ramp (``slope``) or incline (``incline``) angle θ, positive =
            uphill along world +x [deg]; ignored by ``flat`` and ``carpet``.
        slope_start_x: World x where the ramp begins [m]; the default leaves robot
            (at x ≈ 0) and cart (front wheels at x ≈ 0.3) on level ground
            (``slope`` only).
        patches: rectangles or polygons of the floor with a rolling
            coefficient of their own (:class:`FloorPatch`; the last listed wins where they
            overlap), on ``flat`` and ``carpet`` floors: each wheel feels the
            C_rr of the patch its contact point is on.
        obstacles: keep-out rectangles (:class:`FloorObstacle`: walls,
            furniture; not bodies of the plant, judged by the metrics).
    """

    kind: str = "flat"
    rolling_coefficient: float = 0.07  # [-]
    carpet_rolling_coefficient: float = 0.15  # [-]
    friction: float = 1.0  # [-]
    slope_deg: float = 0.0  # [deg]
    slope_start_x: float = 0.6  # [m]
    patches: list[FloorPatch] = dc.field(default_factory=list)
    obstacles: list[FloorObstacle] = dc.field(default_factory=list)

    def validate(self) -> None:
        """Raise ValueError on a floor that cannot be built."""
        if self.kind not in FLOOR_KINDS:
            raise ValueError(f"floor.kind must be {'|'.join(FLOOR_KINDS)}, got {self.kind!r}")
        if not (self.rolling_coefficient >= 0 and self.carpet_rolling_coefficient >= 0
                and self.friction > 0):
            raise ValueError("floor: rolling coefficients >= 0, friction > 0")
        if not abs(self.slope_deg) < 30:
            raise ValueError("floor.slope_deg must be within ±30°")
        if self.patches and self.kind not in ("flat", "carpet"):
            raise ValueError(f"floor.patches: only on a flat or carpet floor, not {self.kind!r}")
        for k, p in enumerate(self.patches):
            p.validate(f"floor.patches[{k}]")
        for k, o in enumerate(self.obstacles):
            o.validate(f"floor.obstacles[{k}]")

    def c_rr(self) -> float:
        """The rolling-resistance coefficient in force on this floor [-]."""
        if self.kind == "carpet":
            return self.carpet_rolling_coefficient
        return self.rolling_coefficient

    def c_rr_at(self, x: float, y: float) -> float:
        """The rolling coefficient at world (x, y) [m]: a patch's there, else
        :meth:`c_rr` [-]."""
        return c_rr_at(self.patches, self.c_rr(), x, y)

    def incline_rad(self) -> float:
        """The uniform slope θ under robot and cart [rad]: ``slope_deg`` on an
        ``incline`` floor, else 0 (a ``slope`` ramp leaves the robot level)."""
        return math.radians(self.slope_deg) if self.kind == "incline" else 0.0

    def gravity_vector(self, g: float = 9.81) -> np.ndarray:
        """Gravity in the world frame [m/s²]: ``g (−sin θ, 0, −cos θ)`` with θ
        = :meth:`incline_rad` (``(0, 0, −g)`` on every other floor).

        Args:
            g: the magnitude of gravity [m/s²].
        """
        th = self.incline_rad()
        if th == 0.0:
            return np.array([0.0, 0.0, -g])
        return g * np.array([-math.sin(th), 0.0, -math.cos(th)])

    def height_at(self, x: float) -> float:
        """Floor height at world x (y-independent) [m]."""
        if self.kind != "slope" or x <= self.slope_start_x:
            return 0.0
        return (x - self.slope_start_x) * math.tan(math.radians(self.slope_deg))

    def pitch_at(self, x: float) -> float:
        """Inclination of the floor at world x, positive = uphill along +x [rad]."""
        if self.kind != "slope" or x <= self.slope_start_x:
            return 0.0
        return math.radians(self.slope_deg)


def add_floor(plant: MultibodyPlant, floor: FloorConfig | None = None) -> None:
    """Registers the floor's collision and visual geometry on the world body
    (and, for ``incline``, tilts the plant's gravity).

    ``flat``, ``carpet`` and ``incline`` are a half-space at z = 0 (``flat`` and
    ``carpet`` differ only in the rolling coefficient the RollingResistance
    system uses and in colour); ``incline`` sets the plant's gravity to
    :meth:`FloorConfig.gravity_vector` with the plant's gravity magnitude (the
    world frame is the slope's frame);
    Drake's warning that a rigid half-space gets no deformable contact data is
    filtered from the ``drake`` logger (there are no deformable bodies).
    ``slope`` is a 20 m flat box ending at ``slope_start_x`` plus a 40 m ramp box
    beginning there, inclined by ``slope_deg`` about world y (uphill along +x for a
    positive angle); both top faces meet at (slope_start_x, ·, 0).

    The obstacles (``floor.obstacles``) are drawn as boxes of their height,
    without collision geometry.

    Args:
        plant: An unfinalized MultibodyPlant (with its default gravity).
        floor: The floor description; defaults to ``FloorConfig()``.
    """
    fl = floor or FloorConfig()
    logger = logging.getLogger("drake")
    if _FILTER not in logger.filters:
        logger.addFilter(_FILTER)
    if fl.kind not in FLOOR_KINDS:
        raise ValueError(f"unknown floor kind {fl.kind!r}")
    props = ProximityProperties()
    props.AddProperty("material", "coulomb_friction",
                      CoulombFriction(fl.friction, fl.friction))
    world = plant.world_body()
    rgba = _FLOOR_RGBA[fl.kind]
    for k, o in enumerate(fl.obstacles):  # drawn only: judged by the metrics, no collision
        plant.RegisterVisualGeometry(
            world, RigidTransform([(o.x_min + o.x_max) / 2, (o.y_min + o.y_max) / 2,
                                   o.height / 2]),
            Box(o.x_max - o.x_min, o.y_max - o.y_min, o.height), f"floor_obstacle_{k}_visual",
            _OBSTACLE_RGBA)
    if fl.kind == "incline":
        g = float(np.linalg.norm(plant.gravity_field().gravity_vector()))
        plant.mutable_gravity_field().set_gravity_vector(fl.gravity_vector(g))
    if fl.kind in ("flat", "carpet", "incline"):
        plant.RegisterCollisionGeometry(world, RigidTransform(), HalfSpace(),
                                        f"floor_{fl.kind}", props)
        plant.RegisterVisualGeometry(world, RigidTransform([0, 0, -0.005]),
                                     Box(6.0, 6.0, 0.01), f"floor_{fl.kind}_visual",
                                     rgba)
        for k, p in enumerate(fl.patches):  # drawn 1 mm above the floor, no collision
            if p.polygon:  # its triangles as thin prisms
                for j, tri in enumerate(p.triangles()):
                    pts = np.vstack([np.hstack([tri, np.full((3, 1), z)])
                                     for z in (-0.009, 0.001)]).T
                    plant.RegisterVisualGeometry(
                        world, RigidTransform(), Convex(pts, f"floor_patch_{k}_{j}"),
                        f"floor_patch_{k}_{j}_visual", _FLOOR_RGBA["carpet"])
                continue
            lx = min(p.x_max, 3.0) - max(p.x_min, -3.0)
            ly = min(p.y_max, 3.0) - max(p.y_min, -3.0)
            if lx > 0 and ly > 0:
                cx = (min(p.x_max, 3.0) + max(p.x_min, -3.0)) / 2
                cy = (min(p.y_max, 3.0) + max(p.y_min, -3.0)) / 2
                plant.RegisterVisualGeometry(world, RigidTransform([cx, cy, -0.004]),
                                             Box(lx, ly, 0.01), f"floor_patch_{k}_visual",
                                             _FLOOR_RGBA["carpet"])
        return
    length, width, thick = 20.0, 20.0, 1.0
    x0 = fl.slope_start_x
    X_Wflat = RigidTransform([x0 - length / 2, 0.0, -thick / 2])
    plant.RegisterCollisionGeometry(world, X_Wflat, Box(length, width, thick),
                                    "floor_level", props)
    plant.RegisterVisualGeometry(world, X_Wflat, Box(length, 6.0, thick),
                                 "floor_level_visual", _FLOOR_RGBA["flat"])
    X_WR = RigidTransform(RollPitchYaw(0.0, -math.radians(fl.slope_deg), 0.0),
                          [x0, 0.0, 0.0])
    X_Wramp = X_WR @ RigidTransform([length, 0.0, -thick / 2])
    plant.RegisterCollisionGeometry(world, X_Wramp, Box(2 * length, width, thick),
                                    "floor_ramp", props)
    plant.RegisterVisualGeometry(world, X_Wramp, Box(2 * length, 6.0, thick),
                                 "floor_ramp_visual", rgba)


def cart_pose_on_floor(floor: FloorConfig, x: float, y: float = 0.0,
                       yaw: float = 0.0) -> RigidTransform:
    """X_WC for the cart standing on the floor with its chassis origin above x.

    On the ramp the chassis is pitched with the floor (uphill = nose up).
    """
    pitch = floor.pitch_at(x)
    return RigidTransform(RollPitchYaw(0.0, -pitch, yaw),
                          [x, y, floor.height_at(x)])
