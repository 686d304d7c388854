"""The feasibility map: the seeds per load, the rising search without a
monotonicity assumption, the gains up to the heaviest load, the conservative
query, the table and the prediction."""

import itertools
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from cartpush_drake import feasibility
from cartpush_drake.feasibility import (
    REPORTING_SEEDS_START,
    FeasibilityConfig,
    max_load,
    predicted_max_load,
)
from cartpush_drake.robots.nao import SOLE_HEEL_X, SOLE_TOE_X

#: The fake world's cell whose 2 kg load fails for one seed (a hole below
#: loads that pass: the verdict must stop under it).
HOLE = (0.03, -5.0, 0.02)


def _limit(c_rr: float, slope_deg: float, step: float, seed: int) -> float:
    """The fake world's largest safe load [kg] of a cell for one seed: the
    cell's trend plus a seed offset of (seed mod 5 − 2) × 0.3 + 0.05 kg (no
    limit on the 1 kg grid: no ties)."""
    return 10.0 - 40.0 * c_rr - 0.8 * slope_deg + 50.0 * (step - 0.03) \
        + 0.3 * (seed % 5 - 2) + 0.05


def _edge(m: float, limit: float) -> float:
    """The fake world's longest stretch of the true CoP on an edge [s]: 0.05 s
    up to 2 kg below the seed's limit, then 0.02 s per kg, so 0.09 s at the
    limit; beyond it 0.15 s plus 0.05 s per kg (above the 0.1 s limit)."""
    over = m - limit
    return 0.05 + 0.02 * max(0.0, over + 2.0) if over <= 0 else 0.15 + 0.05 * over


def _fake_simulate():
    """A stand-in for ``simulate``: the true CoP rests on an edge as ``_edge``
    says (within the 0.1 s limit up to the seed's ``_limit``); 2 kg beyond it
    the robot falls; the per-tick CoP margin is -0.6 µm as in a walking run;
    in ``HOLE`` the 2 kg load fails for seed mod 5 = 3; a load above the gain
    table (``preview.table_max_mass_kg``) fails (a closure, so cloudpickle
    sends it by value to the workers)."""

    def simulate(scenario, record=False):
        import types

        fl, m, seed = scenario.floor, scenario.load.mass_kg, scenario.random_seed
        limit = 10.0 - 40.0 * fl.rolling_coefficient - 0.8 * fl.slope_deg \
            + 50.0 * (scenario.walk.step_length - 0.03) + 0.3 * (seed % 5 - 2) + 0.05
        over = m - limit
        edge = 0.05 + 0.02 * max(0.0, over + 2.0) if over <= 0 else 0.15 + 0.05 * over
        cell = (fl.rolling_coefficient, fl.slope_deg, scenario.walk.step_length)
        if cell == (0.03, -5.0, 0.02) and m == 2.0 and seed % 5 == 3:
            edge = 0.3
        if m > scenario.preview.table_max_mass_kg:
            edge = 0.5
        fell = over > 2.0
        metrics = {"fell": fell, "fall_time_s": 9.0 if fell else None,
                   "cop_margin_min_m": -6e-7, "success": not fell,
                   "cop_outside_longest_s": 0.0, "cop_edge_longest_s": edge,
                   "cop_edge_fraction": 0.04, "zmp_margin_min_m": 0.005 - 0.002 * over,
                   "mass_estimate_kg": m, "hand_height_m": 0.22,
                   "plant_c_rr": fl.rolling_coefficient * (1.0 + 0.01 * (seed % 5))}
        return types.SimpleNamespace(metrics=metrics, recording_html=None)

    return simulate


def _expected(cell, seeds, loads):
    """The verdict and the first unsafe load of a cell of the fake world,
    computed load by load from ``_limit`` (every seed must stay within it)."""
    for i, m in enumerate(loads):
        for s in seeds:
            bad = m > _limit(*cell, s) + 1e-9 or (cell == HOLE and m == 2.0 and s % 5 == 3)
            if bad:
                return (None if i == 0 else loads[i - 1]), m
    return loads[-1], None


@pytest.fixture(scope="module")
def client():
    from cartpush_drake.sweep import sweep_client

    with sweep_client(workers=2) as c:
        yield c


CONFIG = FeasibilityConfig(c_rr=(0.03, 0.15), slopes_deg=(-5.0, 5.0), step_lengths_m=(0.02, 0.04))


@pytest.fixture(scope="module")
def fake_map(client, tmp_path_factory):
    out = tmp_path_factory.mktemp("feasibility") / "map"
    table = feasibility.run(out, CONFIG, client=client, progress=False,
                            simulate_fn=_fake_simulate())
    return out, table


def test_every_load_up_to_the_verdict_is_safe_for_every_seed(fake_map):
    """Each cell's max_load_kg is the largest load of the 1 kg grid up to which
    every load keeps the true CoP off an edge for at most 0.1 s for each of
    the cell's 5 seeds (computed from the fake world's limits), with the
    longest edge stretch of those seeds at that load; a lighter failing load caps it (the hole at
    2 kg gives 1 kg, though 3-8 kg would pass); loads are tried in rising order
    and none above the first unsafe one; capped cells are safe up to 12 kg."""
    _, table = fake_map
    loads = [float(x) for x in range(13)]
    assert len(table["cells"]) == 8
    for c in table["cells"]:
        cell = (c["c_rr"], c["slope_deg"], c["step_length_m"])
        best, unsafe = _expected(cell, c["seeds"], loads)
        assert c["max_load_kg"] == best, cell
        assert c["first_unsafe_load_kg"] == unsafe
        assert c["capped"] == (unsafe is None)
        tried = [t["load_kg"] for t in c["tried"]]
        assert tried == loads[:len(tried)]
        assert tried[-1] == (12.0 if unsafe is None else unsafe)
        assert all(t["passed"] and t["success_fraction"] == 1.0 for t in c["tried"]
                   if t["load_kg"] != unsafe)
        if best is not None:
            at_best = next(t for t in c["tried"] if t["load_kg"] == best)
            assert at_best["seeds_run"] == 5
            assert c["edge_longest_s"] == pytest.approx(max(
                _edge(best, _limit(*cell, s)) for s in c["seeds"]))
            assert c["edge_longest_s"] <= 0.1 and c["margin_mm"] == pytest.approx(-6e-4)
    hole = next(c for c in table["cells"]
                if (c["c_rr"], c["slope_deg"], c["step_length_m"]) == HOLE)
    assert hole["max_load_kg"] == 1.0 and hole["first_unsafe_load_kg"] == 2.0


def test_a_load_stops_at_its_first_failing_seed(fake_map):
    """At the first unsafe load the seeds run up to the first one that fails
    (its failures: exactly the last run); every safe load ran its 5 seeds; the
    cell's runs are the sum."""
    _, table = fake_map
    for c in table["cells"]:
        for t in c["tried"]:
            ok = [r["succeeded"] for r in t["runs"]]
            assert [r["seed"] for r in t["runs"]] == c["seeds"][:len(ok)]
            if t["load_kg"] == c["first_unsafe_load_kg"]:
                assert not ok[-1] and all(ok[:-1]) and not t["passed"]
            else:
                assert len(ok) == 5 and all(ok)
        assert c["runs"] == sum(t["seeds_run"] for t in c["tried"])
    assert table["runs_total"] == sum(c["runs"] for c in table["cells"])
    assert table["runs_executed"] == table["runs_total"]


def test_seeds_phases_and_the_runs_overrides(fake_map):
    """The seeds are the map's range (>= 10000: above the project's tuning
    range, the same as the held-out studies', and their reporting range),
    contiguous per cell and distinct across cells, recorded in seed_split; each run's load time is
    7.65 s plus its phase (in [0, 1)) times two steps of 0.75 s, and the run
    was simulated with it, with the robot told the cell's C_rr, the plant's
    floor drawn from the seed (±30 %) and the gain table up to 12 kg."""
    out, table = fake_map
    seeds = [s for c in table["cells"] for s in c["seeds"]]
    assert seeds == list(range(REPORTING_SEEDS_START, REPORTING_SEEDS_START + 40))
    assert table["seed_split"]["reporting"] == [10000, 10039]
    from cartpush_drake.studies.common import REPORTING_SEEDS, TUNING_SEEDS

    assert table["seed_split"]["tuning"] == list(TUNING_SEEDS) == [1000, 4999]
    assert REPORTING_SEEDS[1] < REPORTING_SEEDS_START  # the studies' reporting seeds
    assert table["settings"]["seeds_per_load"] == 5 and table["settings"]["safe_fraction"] == 1.0
    runs = {json.loads(p.read_text())["run_key"]: json.loads(p.read_text())["overrides"]
            for p in (out / "runs").glob("*/run.json")}
    phases = []
    for c in table["cells"]:
        for t in c["tried"]:
            for r in t["runs"]:
                assert 0.0 <= r["phase"] < 1.0
                assert r["load_time_s"] == pytest.approx(7.65 + 1.5 * r["phase"], abs=1e-9)
                ov = runs[r["run_key"]]
                assert ov["load.time"] == r["load_time_s"] and ov["random_seed"] == r["seed"]
                assert ov["load.mass_kg"] == t["load_kg"] and ov["robot.mu"] == c["c_rr"]
                assert ov["plant.cart.c_rr_spread"] == 0.3 and ov["plant.floor_seed"] == -1
                assert ov["preview.table_max_mass_kg"] == 12.0
                phases.append(r["phase"])
        # one seed, one phase, whatever the load
        by_seed = {}
        for t in c["tried"]:
            for r in t["runs"]:
                assert by_seed.setdefault(r["seed"], r["phase"]) == r["phase"]
    assert min(phases) < 0.2 and max(phases) > 0.8
    assert "robot_mu" in table["conditions"] and "plant_c_rr" in table["conditions"]


def test_a_safe_fraction_below_one_tolerates_a_failing_seed(client, tmp_path):
    """safe_fraction 0.8 with 5 seeds: a load with one failing seed is safe
    (fraction 0.8) and the search goes on, a second failure stops it: the
    verdict follows the second-lowest seed limit; the hole (one failing seed
    at 2 kg) no longer caps its cell."""
    config = FeasibilityConfig(c_rr=(0.03, 0.15), slopes_deg=(-5.0,), step_lengths_m=(0.02,),
                               safe_fraction=0.8)
    table = feasibility.run(tmp_path / "map", config, client=client, progress=False,
                            simulate_fn=_fake_simulate())
    hole, other = table["cells"]
    assert (hole["c_rr"], other["c_rr"]) == (0.03, 0.15)
    two = next(t for t in hole["tried"] if t["load_kg"] == 2.0)
    assert two["passed"] and two["success_fraction"] == pytest.approx(0.8)
    for c in (hole, other):
        limits = sorted(_limit(c["c_rr"], -5.0, 0.02, s) for s in c["seeds"])
        assert c["max_load_kg"] == min(math.floor(limits[1]), 12.0)
    assert hole["capped"] and other["max_load_kg"] == 7.0
    last = other["tried"][-1]
    assert not last["passed"] and [r["succeeded"] for r in last["runs"]] == [False, False]


def test_table_and_heat_maps_are_written(fake_map):
    """feasibility.json holds the cells with their keys, the settings, the
    conditions and the seed split; one heat map per step length; the folder is
    a sweep folder."""
    out, table = fake_map
    on_disk = json.loads((out / "feasibility.json").read_text())
    assert on_disk["cells"][0].keys() >= {"c_rr", "slope_deg", "step_length_m", "max_load_kg",
                                          "margin_mm", "runs", "predicted_max_load_kg",
                                          "capped", "first_unsafe_load_kg", "seeds", "tried"}
    assert on_disk["settings"]["margin_m"] == 0.005
    assert on_disk["settings"]["resolution_kg"] == 1.0
    assert on_disk["conditions"]["gain_table_max_kg"] == 12.0
    assert sorted(p.name for p in out.glob("feasibility_step*.png")) == [
        "feasibility_step20mm.png", "feasibility_step40mm.png"]
    assert (out / "results.parquet").is_file()


def test_a_second_run_reuses_every_finished_run(fake_map, client):
    """Computing the same map into the same folder again runs nothing new and
    gives the same verdicts."""
    out, table = fake_map

    def never(scenario, record=False):
        raise AssertionError("a finished run was simulated again")

    again = feasibility.run(out, CONFIG, client=client, progress=False, simulate_fn=never)
    assert again["runs_executed"] == 0
    assert [c["max_load_kg"] for c in again["cells"]] == [c["max_load_kg"]
                                                          for c in table["cells"]]


def test_run_success_needs_the_true_cop():
    """A run succeeds only when it finished, its success metric holds and the
    true CoP rested on an edge for at most the limit (and, when asked, kept
    the CoP margin): the robot's view (zmp_margin_min_m) does not count; a
    missing or NaN figure fails."""
    good = {"status": "ok", "fell": False, "success": True, "cop_edge_longest_s": 0.1,
            "cop_margin_min_m": -6e-7, "zmp_margin_min_m": -0.01}
    ok = feasibility.run_succeeded
    assert ok(good, 0.1)
    assert not ok({**good, "cop_edge_longest_s": 0.11}, 0.1)
    assert not ok({**good, "cop_edge_longest_s": float("nan")}, 0.1)
    assert not ok({**good, "cop_edge_longest_s": None}, 0.1)
    assert not ok({**good, "success": False}, 0.1)
    assert not ok({**good, "success": None}, 0.1)
    assert not ok({**good, "status": "fell"}, 0.1)
    assert not ok({**good, "status": "error"}, 0.1)
    assert not ok(good, 0.1, cop_margin_m=0.005)
    assert ok({**good, "cop_margin_min_m": 0.005}, 0.1, cop_margin_m=0.005)
    assert not ok({**good, "cop_margin_min_m": None}, 0.1, cop_margin_m=0.0)


def _synthetic_table(rng):
    """A 3 × 5 × 3 table of random verdicts (one cell without a safe load
    removed from the random part: all have one), some capped at 12 kg."""
    axes = ((0.03, 0.07, 0.15), (-5.0, -2.5, 0.0, 2.5, 5.0), (0.02, 0.03, 0.04))
    cells = []
    for a, b, c in itertools.product(*axes):
        v = float(rng.integers(0, 13))
        cells.append({"c_rr": a, "slope_deg": b, "step_length_m": c, "max_load_kg": v,
                      "capped": v == 12.0})
    return axes, {"cells": cells, "settings": {"max_load_kg": 12.0}}


def test_max_load_never_exceeds_the_smallest_neighbour():
    """At 2000 random points (a quarter of them on grid lines) of a random
    table, max_load is at most every cell of the enclosing grid box (found here
    by scanning each axis for the grid values at or below and at or above the
    point) and at most the trilinear interpolation; at each grid point it is
    the cell's own value."""
    rng = np.random.default_rng(7)
    axes, table = _synthetic_table(rng)
    cells = {(c["c_rr"], c["slope_deg"], c["step_length_m"]): c["max_load_kg"]
             for c in table["cells"]}
    for _ in range(2000):
        p = [float(rng.uniform(ax[0], ax[-1])) if rng.uniform() > 0.25
             else float(rng.choice(ax)) for ax in axes]
        around = [sorted({max(v for v in ax if v <= x), min(v for v in ax if v >= x)})
                  for ax, x in zip(axes, p, strict=True)]
        box = [cells[k] for k in itertools.product(*around)]
        got = max_load(*p, table)
        assert got <= min(box) + 1e-12
        assert got == min(box)
        # the trilinear value of the same box
        tri = 0.0
        for k in itertools.product(*around):
            w = 1.0
            for ax_pts, x, v in zip(around, p, k, strict=True):
                if len(ax_pts) == 2:
                    lo, hi = ax_pts
                    w *= (hi - x) / (hi - lo) if v == lo else (x - lo) / (hi - lo)
            tri += w * cells[k]
        assert got <= tri + 1e-9
    for k, v in cells.items():
        assert max_load(*k, table) == v


def test_max_load_errors_and_capped_lower_bound(fake_map):
    """Outside the grid: one line naming the axis and its range; next to a
    cell with no safe load: an error; between two capped cells the result is
    the cap (a lower bound), between a capped and a measured cell the measured
    one."""
    out, table = fake_map
    path = out / "feasibility.json"
    cells = {(c["c_rr"], c["slope_deg"], c["step_length_m"]): c for c in table["cells"]}
    with pytest.raises(ValueError, match=r"^slope_deg 6 is outside the table \(-5 to 5\)$"):
        max_load(0.07, 6.0, 0.03, path)
    with pytest.raises(ValueError, match="c_rr nan is outside"):
        max_load(float("nan"), 0.0, 0.03, path)
    assert cells[(0.15, 5.0, 0.02)]["max_load_kg"] is None
    with pytest.raises(ValueError, match="no safe load"):
        max_load(0.09, 0.0, 0.03, path)
    a, b = cells[(0.03, -5.0, 0.04)], cells[(0.15, -5.0, 0.04)]
    assert a["capped"] and not b["capped"]
    assert max_load(0.09, -5.0, 0.04, path) == b["max_load_kg"]
    assert max_load(0.03, -5.0, 0.04, path) == 12.0


def test_the_map_schedules_heavy_loads_as_themselves():
    """A run of the map (11 kg, the nominal floor) builds its gain table up to
    12 kg: the scheduler, given an estimate of 11 kg, ramps to 11 kg and uses
    the 11 kg gains; the paper's 0-8 kg table would schedule 8 kg."""
    import dataclasses as dc

    from pydrake.systems.analysis import Simulator

    from cartpush_drake.diagrams.multibody import controller_preview, nominal_hand_height
    from cartpush_drake.preview import GainTable
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.sweep import apply_overrides
    from cartpush_drake.systems.gain_scheduler import GainScheduler

    config = FeasibilityConfig()
    base = load_scenario(config.base)
    ov = feasibility.run_overrides(config, (0.07, 0.0, 0.03), 11.0, 10000, 8.0,
                                   max(config.max_load_kg, base.estimator.max_mass_kg))
    s = apply_overrides(base, ov)
    assert s.estimator.max_mass_kg >= 11.0

    def scheduled(table):
        dut = GainScheduler(table, s.scheduler, s.preview.period)
        sim = Simulator(dut)
        ctx = sim.get_mutable_context()
        dut.mass_estimate_input.FixValue(ctx, [11.0])
        dut.estimate_count_input.FixValue(ctx, [1.0])
        sim.AdvanceTo(10.0)
        return dut.scheduled_mass_output.Eval(ctx)[0], dut.gains_output.Eval(ctx).mass_kg

    preview = controller_preview(s, nominal_hand_height(s))  # as the multibody factory
    table = GainTable(preview)
    assert table.mass_range == (0.0, 12.0)
    m, gains_mass = scheduled(table)
    assert m == pytest.approx(11.0, abs=1e-9) and gains_mass == pytest.approx(11.0)
    paper = GainTable(dc.replace(preview, table_max_mass_kg=8.0))
    assert paper.mass_range == (0.0, 8.0) and scheduled(paper)[0] == pytest.approx(8.0)


def test_config_checks():
    """A seed below the map's range, a top load off the grid, no seeds, or a
    fraction outside (0, 1] are one-line errors; the full map's loads are
    0-12 kg, 1 kg apart; --quick is 2 cells, 2 loads, 2 seeds."""
    for bad, needle in ((dict(seed_start=9999), "the project.s"),
                        (dict(max_load_kg=12.5), "whole number"),
                        (dict(seeds_per_load=0), "seeds_per_load"),
                        (dict(safe_fraction=0.0), "safe_fraction")):
        with pytest.raises(ValueError, match=needle):
            FeasibilityConfig(**bad).validate()
    assert list(FeasibilityConfig().loads()) == [float(x) for x in range(13)]
    q = FeasibilityConfig.quick()
    q.validate()
    assert len(q.cells()) == 2 and list(q.loads()) == [0.0, 4.0] and q.seeds_per_load == 2
    assert FeasibilityConfig().allowed_failures() == 0
    assert FeasibilityConfig(safe_fraction=0.8).allowed_failures() == 1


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


@pytest.mark.slow
def test_quick_map_in_full_physics(tmp_path):
    """`cartpush-drake feasibility --quick` (2 cells, 0 and 4 kg, 2 seeds, on
    2 workers): each cell's verdict follows from its runs' metrics in
    results.parquet by the criterion (recomputed here: status ok, success,
    cop_edge_longest_s <= 0.1 s, both seeds), the plant's C_rr of each run is
    within ±30 % of the cell's 0.07, and the seeds are the reporting range."""
    from cartpush_drake.sweep.table import read_table

    out = tmp_path / "map"
    proc = subprocess.run([sys.executable, "-m", "cartpush_drake.cli", "feasibility",
                           "--out", str(out), "--quick", "--workers", "2", "--quiet"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    table = json.loads((out / "feasibility.json").read_text())
    by_key = {r["run_key"]: r for r in read_table(out / "results.parquet")}
    assert len(table["cells"]) == 2 and table["runs_total"] <= 8
    for c in table["cells"]:
        verdict = None
        for t in c["tried"]:
            rows = [by_key[r["run_key"]] for r in t["runs"]]
            ok = [r["status"] == "ok" and bool(r["success"]) and r["cop_edge_longest_s"] <= 0.1
                  for r in rows]
            assert [r["succeeded"] for r in t["runs"]] == ok
            assert all(0.7 * 0.07 - 1e-9 <= r["plant_c_rr"] <= 1.3 * 0.07 + 1e-9 for r in rows)
            if len(ok) < 2 or not all(ok):
                break
            verdict = t["load_kg"]
        assert c["max_load_kg"] == verdict
        assert all(s >= REPORTING_SEEDS_START for s in c["seeds"])
    assert table["run_wall_time_s_mean"] > 0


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
