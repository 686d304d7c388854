"""Floor patches given as polygons: the scenario's checks, the coefficient at
a point (a non-convex L-shaped patch, its notch, its edges), the triangles
that draw it, the planner's raster and the plant's visuals, each against a
hand computation."""

import numpy as np
import pytest

from cartpush_drake.robots.floor import FloorConfig, FloorPatch, c_rr_at
from cartpush_drake.scenario import ScenarioError, parse_scenario

#: An L: the square 0..2 × 0..2 less its upper-right quarter 1..2 × 1..2 [m].
L_SHAPE = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]]


def _area(tri: np.ndarray) -> float:
    (x1, y1), (x2, y2), (x3, y3) = tri
    return 0.5 * abs((x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1))


@pytest.mark.parametrize("text, message", [
    ("[[0, 0], [1, 0]]", "floor.patches[0].polygon: need at least 3 vertices"),
    ("[[0, 0], [1, 0], [2, 0]]", "floor.patches[0].polygon: it has no area"),
    ("[[0, 0], [1, 1], [1, 0], [0, 1]]", "floor.patches[0].polygon: edges 0 and 2 cross"),
    ("[[0, 0], [1, 0], [.nan, 1]]", "floor.patches[0].polygon: the vertices must be finite"),
])
def test_bad_polygons_are_one_line_errors(text, message):
    """Two vertices, three in a line, a bow-tie (edges 0 and 2 cross) or a
    NaN vertex is a one-line scenario error naming the patch."""
    with pytest.raises(ScenarioError, match=message.replace("[", r"\[").replace("]", r"\]")) as e:
        parse_scenario(f"model: multibody\nfloor: {{patches: [{{polygon: {text}}}]}}")
    assert "\n" not in str(e.value)


def test_a_polygon_with_a_rectangle_is_an_error():
    """A patch is either a polygon or a rectangle: both given is an error."""
    with pytest.raises(ScenarioError, match="give either polygon or x_min"):
        parse_scenario("model: multibody\nfloor: {patches: [{x_max: 1.0, "
                       "polygon: [[0, 0], [1, 0], [0, 1]]}]}")


def test_the_coefficient_on_an_l_shaped_patch():
    """Inside the L its coefficient, in its notch (1.5, 1.5) and outside the
    floor's; its edges and corners (the re-entrant corner (1, 1) too) belong
    to it; the vectorised test agrees point by point with the scalar one, and
    the bounding box is 0..2 × 0..2 (either vertex order)."""
    p = FloorPatch(polygon=L_SHAPE, rolling_coefficient=0.2, name="L")
    p.validate("p")
    for xy, on in (((0.5, 0.5), True), ((1.5, 0.5), True), ((0.5, 1.5), True),
                   ((1.5, 1.5), False), ((2.5, 0.5), False), ((-0.1, 1.0), False),
                   ((1.0, 1.0), True), ((2.0, 0.5), True), ((1.0, 1.7), True),
                   ((0.0, 0.0), True), ((1.5, 1.0), True), ((1.5, 1.0001), False)):
        assert p.contains(*xy) is on, xy
        assert c_rr_at((p,), 0.07, *xy) == (0.2 if on else 0.07)
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-0.5, 2.5, 500), rng.uniform(-0.5, 2.5, 500)
    inside = p.contains_points(x, y)
    expected = ((x >= 0) & (x <= 2) & (y >= 0) & (y <= 2)) & ~((x > 1) & (y > 1))
    np.testing.assert_array_equal(inside, expected)
    assert p.bounds() == (0.0, 2.0, 0.0, 2.0)
    assert FloorPatch(polygon=L_SHAPE[::-1]).contains(1.5, 1.5) is False
    rect = FloorPatch(x_min=0.5, x_max=3.0)
    assert rect.bounds() == (0.5, 3.0, -10.0, 10.0)
    np.testing.assert_array_equal(rect.contains_points(np.array([0.4, 0.5, 3.0, 3.1]),
                                                       np.zeros(4)), [False, True, True, False])


def test_the_triangles_tile_the_polygon():
    """Ear clipping: the L (area 3 m²) in 4 triangles whose areas sum to 3,
    each triangle's centroid on the patch and none in the notch; a clockwise
    L gives the same area; a rectangle is two triangles of its area."""
    p = FloorPatch(polygon=L_SHAPE)
    for poly in (p, FloorPatch(polygon=L_SHAPE[::-1])):
        tris = poly.triangles()
        assert len(tris) == 4
        assert sum(_area(t) for t in tris) == pytest.approx(3.0, rel=1e-12)
        for t in tris:
            c = t.mean(axis=0)
            assert p.contains(*c) and not (c[0] > 1 and c[1] > 1)
    rect = FloorPatch(x_min=0.0, x_max=2.0, y_min=-0.5, y_max=0.5)
    assert sum(_area(t) for t in rect.triangles()) == pytest.approx(2.0)


def test_the_planner_raster_and_the_floor_take_the_polygon():
    """The route planner's C_rr raster (no clearance) holds the L's
    coefficient on its cells and the floor's elsewhere, the notch included;
    the floor's own look-up agrees."""
    from cartpush_drake.path_planning import RASTER_M, PlanningMap, _Rasters
    from cartpush_drake.robots.floor import FloorRect

    floor = FloorConfig(patches=[FloorPatch(polygon=L_SHAPE, rolling_coefficient=0.2)])
    floor.validate()
    world = PlanningMap(area=FloorRect(x_min=-0.5, x_max=2.5, y_min=-0.5, y_max=2.5),
                        floor=floor)
    r = _Rasters(world, clearance=0.0)
    for x, y in ((0.5, 0.5), (1.5, 0.5), (1.5, 1.5), (2.3, 2.3), (0.5, 1.9)):
        i, j = round((x + 0.5) / RASTER_M), round((y + 0.5) / RASTER_M)
        assert r.c_rr[i, j] == floor.c_rr_at(x, y)
    assert floor.c_rr_at(1.5, 1.5) == 0.07 and floor.c_rr_at(0.5, 1.9) == 0.2


def test_the_plant_draws_a_polygon_patch():
    """A multibody plant on a floor with the L registers one visual prism per
    triangle (4 ``floor_patch_0_*`` convex shapes), each 1 cm thick with its
    top 1 mm above the floor and its footprint a triangle of the L, and no
    collision geometry for it (the floor's half-space is the only one)."""
    from pydrake.geometry import Convex
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder

    from cartpush_drake.robots.floor import add_floor

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.001)
    add_floor(plant, FloorConfig(patches=[FloorPatch(polygon=L_SHAPE)]))
    plant.Finalize()
    inspector = scene_graph.model_inspector()
    prisms = [g for g in plant.GetVisualGeometriesForBody(plant.world_body())
              if inspector.GetName(g).startswith("floor_patch_0_")]
    assert len(prisms) == 4
    p = FloorPatch(polygon=L_SHAPE)
    for g in prisms:
        shape = inspector.GetShape(g)
        assert isinstance(shape, Convex)
        v = np.array([shape.GetConvexHull().vertex(i)
                      for i in range(shape.GetConvexHull().num_vertices())])
        assert v[:, 2].min() == pytest.approx(-0.009) and v[:, 2].max() == pytest.approx(0.001)
        assert len(v) == 6 and all(p.contains(x, y) for x, y in v[:, :2])
    assert len(plant.GetCollisionGeometriesForBody(plant.world_body())) == 1
