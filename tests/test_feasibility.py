"""The feasibility map: the bisection, the table, the query and the prediction."""

import json
import math

import pytest

from cartpush_drake import feasibility
from cartpush_drake.feasibility import FeasibilityConfig, max_load, predicted_max_load
from cartpush_drake.robots.nao import SOLE_HEEL_X, SOLE_TOE_X


def _true_limit(c_rr: float, slope_deg: float, step: float) -> float:
    """The fake world's largest safe load [kg] of a cell."""
    return 10.0 - 40.0 * c_rr - 0.8 * slope_deg + 50.0 * (step - 0.03)


def _fake_simulate():
    """A stand-in for ``simulate``: safe (margin ≥ 5 mm, no fall) up to the
    cell's ``_true_limit``; beyond it the margin shrinks and 2 kg beyond it
    the robot falls (a closure, so cloudpickle sends it by value to the
    workers)."""

    def simulate(scenario, record=False):
        import types

        fl = scenario.floor
        limit = 10.0 - 40.0 * fl.rolling_coefficient - 0.8 * fl.slope_deg \
            + 50.0 * (scenario.walk.step_length - 0.03)
        over = scenario.load.mass_kg - limit
        metrics = {"fell": over > 2.0, "fall_time_s": 9.0 if over > 2.0 else None,
                   "zmp_margin_min_m": 0.005 - 0.002 * over, "mass_estimate_kg": 1.0,
                   "hand_height_m": 0.22}
        return types.SimpleNamespace(metrics=metrics, recording_html=None)

    return simulate


@pytest.fixture(scope="module")
def client():
    from cartpush_drake.sweep import sweep_client

    with sweep_client(workers=2) as c:
        yield c


@pytest.fixture(scope="module")
def fake_map(client, tmp_path_factory):
    out = tmp_path_factory.mktemp("feasibility") / "map"
    config = FeasibilityConfig(c_rr=(0.03, 0.15), slopes_deg=(-5.0, 5.0),
                               step_lengths_m=(0.02, 0.04), resolution_kg=0.25)
    table = feasibility.run(out, config, client=client, progress=False,
                            simulate_fn=_fake_simulate())
    return out, config, table


def test_bisection_finds_the_largest_safe_load_of_every_cell(fake_map):
    """Each cell's max_load_kg is the largest 0.25 kg grid load at or below the
    fake world's limit (capped at 12 kg), found in at most 1 + ceil(log2(49))
    runs, with the margin of that run; a cell safe at 12 kg takes one run; a
    cell unsafe even empty has none."""
    _, config, table = fake_map
    assert len(table["cells"]) == 8
    for c in table["cells"]:
        limit = _true_limit(c["c_rr"], c["slope_deg"], c["step_length_m"])
        if limit < 0.0:
            assert c["max_load_kg"] is None and c["margin_mm"] is None
            continue
        expected = min(math.floor(limit / 0.25 + 1e-9) * 0.25, 12.0)
        assert c["max_load_kg"] == pytest.approx(expected)
        assert c["runs"] <= 1 + math.ceil(math.log2(49))
        if limit >= 12.0:
            assert c["runs"] == 1 and c["capped"]
        assert c["margin_mm"] == pytest.approx(5.0 - 2.0 * (expected - limit))
        assert c["margin_mm"] >= 5.0 - 1e-9


def test_table_and_heat_maps_are_written(fake_map):
    """feasibility.json holds the cells with the issue's keys and the settings;
    one heat map per step length; the folder is a sweep folder."""
    out, config, table = fake_map
    on_disk = json.loads((out / "feasibility.json").read_text())
    assert on_disk["cells"][0].keys() >= {"c_rr", "slope_deg", "step_length_m", "max_load_kg",
                                          "margin_mm", "runs", "predicted_max_load_kg"}
    assert on_disk["settings"]["margin_m"] == 0.005
    assert on_disk["settings"]["resolution_kg"] == 0.25
    assert sorted(p.name for p in out.glob("feasibility_step*.png")) == [
        "feasibility_step20mm.png", "feasibility_step40mm.png"]
    assert (out / "results.parquet").is_file()


def test_a_second_run_reuses_every_finished_run(fake_map, client):
    """Computing the same map into the same folder again runs nothing new and
    gives the same table."""
    out, config, table = fake_map

    def never(scenario, record=False):
        raise AssertionError("a finished run was simulated again")

    again = feasibility.run(out, config, client=client, progress=False, simulate_fn=never)
    assert again["runs_executed"] == 0
    assert [c["max_load_kg"] for c in again["cells"]] == [c["max_load_kg"]
                                                          for c in table["cells"]]


def test_max_load_interpolates_the_table(fake_map):
    """The query returns the cells' values at the grid points, the trilinear
    mean between them, and refuses a point outside the grid."""
    out, _, table = fake_map
    cells = {(c["c_rr"], c["slope_deg"], c["step_length_m"]): c["max_load_kg"]
             for c in table["cells"]}
    path = out / "feasibility.json"
    assert max_load(0.03, -5.0, 0.02, path) == pytest.approx(cells[(0.03, -5.0, 0.02)])
    with pytest.raises(ValueError, match="no safe load"):
        max_load(0.09, 0.0, 0.03, path)  # one corner (0.15, 5°, 2 cm) has none
    a, b = cells[(0.03, -5.0, 0.04)], cells[(0.15, -5.0, 0.04)]
    assert max_load(0.09, -5.0, 0.04, path) == pytest.approx(0.5 * (a + b))
    with pytest.raises(ValueError, match="slope_deg 6 is outside"):
        max_load(0.07, 6.0, 0.03, path)


def test_prediction_against_a_hand_computation():
    """The analytic limit: M cos θ · room / (z_h |mu cos θ + sin θ|) minus the
    cart, with the room behind the planned ZMP to the heel (a push) or ahead of
    it to the toe (a pull, steep downhill), less the margin."""
    m = predicted_max_load(0.07, 0.0, hand_height=0.22, robot_mass=5.3,
                           zmp_forward_offset=0.03, margin_m=0.005, cart_mass=1.5)
    assert m == pytest.approx(5.3 * (0.03 - SOLE_HEEL_X - 0.005) / (0.22 * 0.07) - 1.5)
    th = math.radians(-5.0)
    k = 0.03 * math.cos(th) + math.sin(th)
    m = predicted_max_load(0.03, -5.0, hand_height=0.22, robot_mass=5.3,
                           zmp_forward_offset=0.03, margin_m=0.005)
    assert k < 0 and m == pytest.approx(
        5.3 * math.cos(th) * (SOLE_TOE_X - 0.03 - 0.005) / (0.22 * -k))


def test_quick_config_is_the_corner_map():
    """--quick: the lightest and heaviest floor, the steepest down- and uphill,
    one step length: 4 cells."""
    q = FeasibilityConfig.quick()
    assert q.cells() == [(0.03, -5.0, 0.03), (0.03, 5.0, 0.03), (0.15, -5.0, 0.03),
                         (0.15, 5.0, 0.03)]
    assert FeasibilityConfig().loads()[-1] == 12.0 and len(FeasibilityConfig().loads()) == 49


@pytest.mark.slow
def test_one_cell_in_full_physics(client, tmp_path):
    """One real cell (the nominal floor, level, 3 cm steps) on a 4 kg grid with
    12 s runs: the bisection runs at most 3 multibody runs and the result is a
    load of the grid whose run kept the 5 mm margin."""
    config = FeasibilityConfig(c_rr=(0.07,), slopes_deg=(0.0,), step_lengths_m=(0.03,),
                               resolution_kg=4.0, duration=12.0)
    table = feasibility.run(tmp_path / "map", config, client=client, progress=False)
    (cell,) = table["cells"]
    assert cell["runs"] <= 3
    assert cell["max_load_kg"] in (0.0, 4.0, 8.0, 12.0)
    assert cell["margin_mm"] >= 5.0
    assert cell["predicted_max_load_kg"] > 0.0


def test_bundled_map_follows_the_support_polygon_trend():
    """The bundled full map (the package's copy equals benchmarks/feasibility/):
    45 cells; every measured load is at most the support-polygon prediction;
    on level and uphill ground the load does not grow with the floor's C_rr
    nor with the incline (the push per kg grows); the query returns a cell's
    own value at a grid point."""
    from cartpush_drake import DIAGRAMS_DIR, REPO_ROOT

    table = feasibility.load_table()
    bench = REPO_ROOT / "benchmarks" / "feasibility" / "feasibility.json"
    if bench.exists():
        assert json.loads(bench.read_text()) == json.loads(
            (DIAGRAMS_DIR / "feasibility.json").read_text())
    cells = {(c["c_rr"], c["slope_deg"], c["step_length_m"]): c for c in table["cells"]}
    assert len(cells) == 45
    for c in cells.values():
        if c["max_load_kg"] is not None:
            assert c["max_load_kg"] <= c["predicted_max_load_kg"] + 1e-9
    for h in (0.02, 0.03, 0.04):
        for s in (0.0, 2.5, 5.0):
            loads = [cells[(c, s, h)]["max_load_kg"] for c in (0.03, 0.07, 0.15)]
            assert loads == sorted(loads, reverse=True)
        for c in (0.03, 0.07, 0.15):
            loads = [cells[(c, s, h)]["max_load_kg"] for s in (0.0, 2.5, 5.0)]
            assert loads == sorted(loads, reverse=True)
    assert max_load(0.07, 5.0, 0.03) == cells[(0.07, 5.0, 0.03)]["max_load_kg"]
