"""The held-out studies (``study robustness``, ``study events``): the seed
split, the drawn load times and their phases, the failure counting on
synthetic run records (every failure counted, +inf in the percentiles), and
the quick versions end to end."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cartpush_drake import studies
from cartpush_drake.studies import common, events, floors, robustness


def _in(seed, rng) -> bool:
    return rng[0] <= seed <= rng[1]


def test_seed_ranges_are_disjoint_and_every_run_uses_its_own():
    """The tuning and reporting ranges do not overlap, and the seeds earlier
    tuning used (1000-1219) are in the tuning range; in the full robustness
    plan (3 loads x 40) every reported run has a distinct reporting seed and
    every identification run a tuning seed; in the full events plan every run
    has a reporting seed, every floor identification and every loaded start's
    calibration a tuning seed (the identification seeds of the two studies
    all distinct, and distinct from their refinement runs' tuning seeds)."""
    tun, rep = common.TUNING_SEEDS, common.REPORTING_SEEDS
    assert tun[1] < rep[0]
    assert _in(1000, tun) and _in(1219, tun)
    ident, runs = robustness.plan_runs(False, None, robustness.LOADS)
    assert len(runs) == 120 and len({r.seed for r in runs}) == 120
    assert all(_in(r.seed, rep) for r in runs)
    assert all(_in(r.seed, tun) for r in ident)
    assert len(ident) == 2 * robustness.N_FLOORS
    ev = events.plan_runs()
    assert len(ev) == 40 and all(_in(r.seed, rep) for r in ev)
    ev_ident = events.plan_identification(ev)
    assert len(ev_ident) == 2 * 10 + 2 * 5  # flat floors 0-9, carpet floors of 5 runs
    assert all(_in(r.seed, tun) for r in ev_ident)
    assert len({r.seed for r in ev_ident} | {r.seed for r in ident}) == 50
    refine = floors.refine_runs(ident + ev_ident, {
        (r.surface, r.floor): {"mu_identified": 0.07} for r in ident + ev_ident})
    assert all(_in(r.seed, tun) and r.estimate and r.mu == 0.07 for r in refine)
    assert len({r.seed for r in refine} | {r.seed for r in ev_ident + ident}) == 100
    cal = [r for r in ev if r.kind == "loaded_start"]
    assert len(cal) == 5
    assert all(_in(r.calibration_seed, tun) and r.calibration_seed != r.seed for r in cal)
    assert not {r.seed for r in runs} & {r.seed for r in ev}


def test_refined_floor_scales_mu_by_the_estimates_least_squares_ratio():
    """The refinement of a force-rise fit mu = 0.05: estimates 2.4 and 4.8 kg
    of known 2 and 4 kg (and a fallen run, ignored) give the ratio
    (2·2.4 + 4·4.8)/(4 + 16) = 1.2 exactly, mu 0.06, its standard error and
    error scaled alike, the force-rise fit kept; with no valid run the entry
    keeps its mu and has no ratio; runs whose own ratios differ by more than
    20 % (1.2 and 0.68) leave the fit unrefined with the reason, ratios 1.2
    and 1.0 refine it. The refined entry's ``mass_calibration`` pairs the
    estimates the refined mu would give (2.4/1.2 = 2 and 4.8/1.2 = 4) with the
    loads; an unrefined one has none, nor one refined by two runs of one load."""
    entry = {"mu_identified": 0.05, "mu_standard_error": 0.002, "plant_c_rr": 0.06,
             "mu_error_rel": 0.05 / 0.06 - 1.0}
    recs = [{"load_kg": 2.0, "mass_estimate_kg": 2.4, "valid": True},
            {"load_kg": 4.0, "mass_estimate_kg": 4.8, "valid": True},
            {"load_kg": 4.0, "mass_estimate_kg": 9.0, "valid": False}]
    out = floors.refined_floor(entry, recs)
    assert out["refine_ratio"] == pytest.approx(1.2, rel=1e-12)
    assert out["mu_identified"] == pytest.approx(0.06, rel=1e-12)
    assert out["mu_standard_error"] == pytest.approx(0.0024, rel=1e-12)
    assert out["mu_error_rel"] == pytest.approx(0.0, abs=1e-12)
    assert out["mu_force_rise"] == 0.05 and out["refine_runs"] == recs
    assert np.allclose(out["mass_calibration"], [[2.0, 2.0], [4.0, 4.0]], rtol=1e-12)
    none = floors.refined_floor(entry, recs[2:])
    assert none["mu_identified"] == 0.05 and none["refine_ratio"] is None
    # runs that disagree (1.2 against 0.68: 76 % apart): the force-rise fit stays
    bad = floors.refined_floor(entry, [recs[0], dict(recs[1], mass_estimate_kg=2.72)])
    assert bad["mu_identified"] == 0.05 and bad["refine_ratio"] is None
    assert "1.200, 0.680 disagree by more than 20 %" in bad["refine_rejected"]
    assert bad["mass_calibration"] == [] and none["mass_calibration"] == []
    # two runs of one load refine mu but give no calibration (no growth to map)
    twice = floors.refined_floor(entry, [recs[0], dict(recs[0], mass_estimate_kg=2.5)])
    assert twice["refine_ratio"] is not None and twice["mass_calibration"] == []
    # within 20 % of each other (1.2 and 1.0): refined, nothing rejected
    ok = floors.refined_floor(entry, [recs[0], dict(recs[1], mass_estimate_kg=4.0)])
    assert ok["refine_ratio"] == pytest.approx((4.8 + 16.0) / 20.0)
    assert ok["refine_rejected"] is None


def test_seed_split_is_recorded_and_refuses_a_leak():
    """seed_split writes both ranges, the seeds used from each and the note on
    what was chosen on the tuning seeds; a reporting seed from the tuning
    range (or the reverse) is a ValueError."""
    s = common.seed_split([3000, 3001], [5000, 5001, 5000])
    assert s["tuning"] == [1000, 4999] and s["reporting"] == [5000, 6999]
    assert s["tuning_used"] == [3000, 3001] and s["reporting_used"] == [5000, 5001]
    assert "1000-1219" in s["chosen_on_tuning"]
    with pytest.raises(ValueError, match="reporting seeds outside"):
        common.seed_split([3000], [1100])
    with pytest.raises(ValueError, match="tuning seeds outside"):
        common.seed_split([5000], [5001])


def test_load_phases_cover_the_gait_cycle_uniformly():
    """The 120 load times of the full robustness plan lie in [7.65, 9.15) s
    (one gait cycle of two 0.75 s steps from the baseline's end) with phase
    (t − 7.65)/1.5 in [0, 1); the phases pass a Kolmogorov–Smirnov test
    against the uniform law at the 1 % level (D < 1.63/√n), every tenth of the
    cycle holds a load, and the draw depends on the seed only."""
    start, cycle = robustness.gait_cycle(robustness.load_scenario(robustness.SCENARIO))
    assert (start, cycle) == (7.65, 1.5)
    _, runs = robustness.plan_runs(False, None, robustness.LOADS)
    t = np.array([r.load_time for r in runs])
    ph = np.sort((t - start) / cycle)
    assert np.all((ph >= 0) & (ph < 1))
    n = len(ph)
    d = max(np.max(np.arange(1, n + 1) / n - ph), np.max(ph - np.arange(n) / n))
    assert d < 1.63 / math.sqrt(n)
    assert set(np.floor(10 * ph).astype(int)) == set(range(10))
    assert robustness.draw_load_time(5000, start, cycle) == robustness.draw_load_time(
        5000, start, cycle)
    assert robustness.draw_load_time(5000, start, cycle)[1] == pytest.approx(
        (runs[0].load_time - start) / cycle)


def test_event_draws_stay_in_their_documented_ranges():
    """Over 400 drawn events-study runs (50 per kind): masses within 1.5–6 kg (carpet 1.5–4 kg,
    two loads 3–6 kg in all), ramps 1–3 s, drops 1–5 cm, second events 6–7.5 s
    after the first, mid-step loads at 25–75 % of a step, and the put-on
    times' cycle phases over [0, 1) (every tenth hit); the loaded start is at
    t = 0 with a calibration walk."""
    from cartpush_drake.scenario import load_scenario

    s = load_scenario("events/load_at_3s")
    runs = events.plan_runs(runs=400)
    by = {k: [r for r in runs if r.kind == k] for k in events.KINDS}
    assert all(len(v) == 50 for v in by.values())
    for r in runs:
        lo, hi = events.CARPET_MASS_RANGE if r.kind == "carpet" else (1.5, 6.0)
        m = [e["mass_kg"] for e in r.events]
        if r.kind == "two_loads":
            assert 1.5 <= m[0] <= 3.0 and 3.0 <= m[1] <= 6.0
        elif r.kind == "removed":
            assert lo <= m[0] <= hi and m[1] == 0.0
        else:
            assert lo <= m[0] <= hi
        if len(r.events) == 2:
            assert 6.0 - 1e-3 <= r.events[1]["time"] - r.events[0]["time"] <= 7.5 + 1e-3
    assert all(1.0 <= r.events[0]["ramp"] <= 3.0 for r in by["gradual"])
    assert all(0.01 <= r.events[0]["drop_height"] <= 0.05 and r.events[0]["drop"]
               for r in by["dropped"])
    steps = [events.phases(s, r.events[0]["time"])[0] for r in by["mid_step"]]
    assert min(steps) >= 0.25 - 1e-3 and max(steps) <= 0.75 + 1e-3
    cyc = [events.phases(s, r.events[0]["time"])[1] for r in by["put_on"] + by["carpet"]]
    assert set(np.floor(10 * np.array(cyc)).astype(int)) == set(range(10))
    assert all(r.events[0]["time"] == 0.0 and r.calibration_seed >= 0
               for r in by["loaded_start"])


def _rec(seed, err=0.02, ret=2.0, fell=False, success=True, ft=0, first=0.05, margin=0.012):
    """A synthetic reported run (the keys summarise reads)."""
    return {"seed": seed, "load_kg": 5.0, "floor": seed % 10, "load_phase": 0.5,
            "load_time_s": 8.0, "fell": fell, "fall_time_s": 9.0 if fell else None,
            "success": success, "return_time_s": ret, "false_triggers": ft,
            "false_trigger_times_s": [12.0] * ft, "mass_error_rel": err,
            "first_estimate_error_rel": first, "first_estimate_time_s": 8.5,
            "cop_margin_min_m": margin, "cop_outside_longest_s": 0.0,
            "final_offset_mm": 1.0, "shift_over_prediction": 0.9}


def test_failures_are_counted_and_enter_the_percentiles_as_inf():
    """Ten synthetic runs: a fall without an estimate, a run whose ZMP never
    returns, one with two false triggers, one with the true CoP outside (not
    success), six good runs. Four failures with their causes and seeds; the
    |mass error| median and p90 over all ten with the missing estimate as
    +inf equal numpy's on the same list (p90 lands between the largest finite
    error and +inf: inf); the return p90 is inf; 2 false triggers per 10 runs;
    the CoP margin minimum is over the successes only; the targets say no."""
    recs = [_rec(5000 + k, err=0.01 * (k + 1)) for k in range(6)]
    recs += [_rec(5006, err=None, fell=True, success=False, ret=None, first=None, margin=-0.02),
             _rec(5007, err=0.03, ret=None),
             _rec(5008, err=-0.04, ft=2),
             _rec(5009, err=0.02, success=False, margin=-0.001)]
    e = robustness.summarise(5.0, recs)
    assert e["n"] == 10 and e["failures"] == 4
    assert e["failed_seeds"] == [5006, 5007, 5008, 5009]
    c = e["failures_by_cause"]
    assert c["fell"] == {"n": 1, "seeds": [5006]}
    assert c["not_success"] == {"n": 2, "seeds": [5006, 5009]}
    assert c["never_returned"] == {"n": 2, "seeds": [5006, 5007]}
    assert c["false_trigger"] == {"n": 1, "seeds": [5008]}
    errors = [0.01, 0.02, 0.03, 0.04, 0.05, 0.06, math.inf, 0.03, 0.04, 0.02]
    assert e["mass_error_rel_median"] == pytest.approx(0.035)
    assert e["mass_error_rel_median"] == pytest.approx(
        float(np.median([x for x in errors if math.isfinite(x)] + [1e9])))
    assert e["mass_error_rel_p90"] == math.inf and e["mass_error_rel_worst"] == math.inf
    assert e["return_time_s_p90"] == math.inf and e["returned"] == 8
    assert e["return_time_s_median"] == 2.0
    assert e["false_triggers_per_10_runs"] == 2.0
    assert e["successes"] == 8
    assert e["cop_margin_min_m_over_successes"] == 0.012
    assert e["cop_margin_5mm_every_success"] is True
    assert e["targets"] == {"no_failure": False, "mass_error_median_within_5pct": True,
                            "mass_error_p90_within_10pct": False,
                            "false_triggers_within_1_per_10_runs": False}
    assert robustness.study_targets([e])["no_failure_at_2_and_5_kg"] is False
    good = robustness.summarise(5.0, [_rec(5000 + k) for k in range(10)])
    assert good["failures"] == 0 and all(good["targets"].values())


def test_quantile_with_infinite_entries():
    """common.quantile equals numpy's linear percentile on finite data, returns
    the finite neighbour when the rank lands exactly on it, inf when it lands
    between a finite value and inf or on inf, and None on no values; json_infs
    writes +inf as "inf" (nested) and leaves other values alone."""
    rng = np.random.default_rng(3)
    x = rng.normal(size=37)
    for q in (0.0, 0.1, 0.5, 0.9, 1.0):
        assert common.quantile(x, q) == pytest.approx(float(np.percentile(x, 100 * q)))
    v = [1.0, 2.0, 3.0, 4.0, math.inf]
    assert common.quantile(v, 0.75) == 4.0  # rank 3 exactly
    assert common.quantile(v, 0.8) == math.inf
    assert common.quantile(v, 0.5) == 3.0
    assert common.quantile([math.inf, math.inf], 0.5) == math.inf
    assert common.quantile([], 0.5) is None
    assert common.json_infs({"a": [math.inf, 1.0, None], "b": -math.inf}) == {
        "a": ["inf", 1.0, None], "b": -math.inf}


def _event_records() -> list[dict]:
    """Two synthetic events-study runs with 5 events: one never back, one
    without a first estimate, one 30 % off; the second run fell."""
    def ev(ret, err):
        return {"time_s": 8.0, "return_time_s": ret, "first_estimate_error_rel": err,
                "first_estimate_delay_s": None if err is None else 0.6}

    return [{"index": 0, "kind": "put_on", "seed": 6000, "fell": False, "fall_time_s": None,
             "false_triggers": 0, "false_trigger_times_s": [],
             "events": [ev(2.0, 0.05), ev(None, -0.1)]},
            {"index": 1, "kind": "removed", "seed": 6001, "fell": True, "fall_time_s": 12.0,
             "false_triggers": 1, "false_trigger_times_s": [11.0],
             "events": [ev(3.0, None), ev(4.0, 0.3), ev(1.0, 0.02)]}]


def test_event_summary_counts_never_returns_and_missing_estimates():
    """Synthetic events summary: of 5 events (one never back, one without a
    first estimate, one 30 % off) the return median and p90 include +inf, the
    first estimate is within 20 % in 3 of 5 (0.6 < 0.9: target missed), a run
    that fell is listed and the no-fall target fails."""
    recs = _event_records()
    s = events.summarise(recs)
    assert s["events"] == 5 and s["return_time_s_median"] == 3.0
    assert s["return_time_s_p90"] == math.inf
    assert s["never_returned"] == ["put_on#0@8s"]
    assert s["first_estimate_within_20pct_fraction"] == pytest.approx(0.6)
    assert s["first_estimate_error_rel_p90"] == math.inf
    assert s["false_triggers_per_10_runs"] == 5.0
    assert [f["seed"] for f in s["falls"]] == [6001]
    t = events.targets(s)
    assert t == {"return_median_within_4s": True, "return_p90_within_5s": False,
                 "first_estimate_within_20pct_in_90pct": False, "no_fall": False}


@pytest.mark.slow
def test_robustness_quick(tmp_path):
    """The quick held-out robustness study (2 reporting seeds at 5 kg on floors
    0 and 1, each floor's mu identified from 2 and 4 kg runs with the load
    compensated and refined by two runs with the loads unannounced, 6 s after
    the load): robustness.json records the seed split (reporting 5000, 5001;
    tuning 3000-3016), each run's load phase in [0, 1) with its time, the
    floors' force-rise fit equal to the least-squares Σ m ΔF̂ / (g Σ m²) of
    their recorded runs, the refinement runs told it on their seeds 5 on, the
    refined mu that fit times Σ m m̂ / Σ m² of the refinement's estimates
    (or the fit itself where the two runs' ratios m̂/m are more than 20 %
    apart) and plausible (0.02-0.15), with its mass calibration (the
    estimates scaled to it, against the loads), each run's robot mu and
    mass calibration its floor's and its plant C_rr the floor's, its mass error from its
    estimate, the median of two runs their mean, the failures counted from the
    causes, the statistics and the targets; nobody falls, the plot is written
    and the RESULTS section renders one row per load and per floor. (The quick
    identification is too short for accurate estimates: the full study
    reports those.)"""
    assert studies.run_study("robustness", tmp_path, quick=True) == 0
    out = json.loads((tmp_path / "robustness.json").read_text())
    assert out["seed_split"]["reporting_used"] == [5000, 5001]
    assert out["seed_split"]["tuning_used"] == [3000, 3001, 3005, 3006, 3010, 3011, 3015, 3016]
    assert out["identify_refined"] is True
    floors = {f["floor"]: f for f in out["floors"]}
    assert sorted(floors) == [0, 1]
    for f in floors.values():
        assert len(f["runs"]) == 2 and all(r["valid"] for r in f["runs"])
        m = np.array([r["load_kg"] for r in f["runs"]])
        df = np.array([r["delta_force_N"] for r in f["runs"]])
        assert f["mu_force_rise"] == pytest.approx(m @ df / (9.81 * m @ m), rel=1e-3)
        refine = f["refine_runs"]
        assert [r["seed"] for r in refine] == [r["seed"] + 5 for r in f["runs"]]
        assert all(r["valid"] and r["mu_robot"] == f["mu_force_rise"] for r in refine)
        est = np.array([r["mass_estimate_kg"] for r in refine])
        each = est / m
        if each.max() > 1.2 * each.min():  # the runs disagree: the force-rise fit stays
            assert f["refine_ratio"] is None and f["refine_rejected"]
            assert f["mu_identified"] == f["mu_force_rise"]
        else:
            assert f["refine_ratio"] == pytest.approx(m @ est / (m @ m), rel=1e-9)
            assert f["mu_identified"] == pytest.approx(f["mu_force_rise"] * f["refine_ratio"])
            # the calibration: the estimates at the refined mu (empty: they do not grow)
            pairs = [[e / f["refine_ratio"], k] for k, e in zip(m, est, strict=True)]
            assert f["mass_calibration"] == [] or np.allclose(f["mass_calibration"], pairs)
        assert 0.02 < f["mu_identified"] < 0.15
    assert out["calibrate_mass"] is True
    (entry,) = out["loads"]
    assert (entry["mass_kg"], entry["n"], entry["falls"]) == (5.0, 2, 0)
    for r in entry["runs"]:
        assert 0 <= r["load_phase"] < 1
        assert r["load_time_s"] == pytest.approx(7.65 + 1.5 * r["load_phase"])
        assert r["mu_robot"] == pytest.approx(floors[r["floor"]]["mu_identified"])
        assert r["mass_calibration"] == floors[r["floor"]]["mass_calibration"]
        assert r["floor_seed"] == 7000 + r["floor"]
        assert r["plant_c_rr"] == pytest.approx(floors[r["floor"]]["plant_c_rr"])
        assert r["mass_error_rel"] == pytest.approx(r["mass_estimate_kg"] / 5.0 - 1.0)
    errs = sorted(abs(r["mass_error_rel"]) for r in entry["runs"])
    assert entry["mass_error_rel_median"] == pytest.approx(np.mean(errs))
    assert entry["failures"] == sum(bool(r["failure_causes"]) for r in entry["runs"])
    for key in ("failures", "failures_by_cause", "mass_error_rel_median", "mass_error_rel_p90",
                "false_triggers_per_10_runs", "first_estimate_error_rel_median",
                "return_time_s_median", "return_time_s_p90",
                "cop_margin_min_m_over_successes", "cop_margin_5mm_every_success", "targets"):
        assert key in entry, key
    assert set(out["targets"]) == {"no_failure_at_2_and_5_kg", "mass_error_median_within_5pct",
                                   "mass_error_p90_within_10pct",
                                   "false_triggers_within_1_per_10_runs"}
    assert out["realism"]["plant"]["servos"]["enabled"] is True
    assert (tmp_path / "robustness.png").stat().st_size > 10_000
    sec = _bench_module("results_sections").robustness_section(out, "1.51.1")
    assert [r[:2] for r in sec["blocks"][0]["table"]["rows"]] == [["5 kg", "2"]]
    assert len(sec["blocks"][5]["table"]["rows"]) == 2


@pytest.mark.slow
def test_events_quick(tmp_path):
    """The quick events study (a put-on and a loaded start whose calibration
    walk has tuning seed 4001, not the run's 6001; on the realistic plant,
    floors 0 and 1, each floor's mu identified from one 4 kg run with tuning
    seeds 3200 and 3210): events.json holds one event per run with its
    phases, return time and first estimate, the seed split, the floors, the
    summary and the targets; each run's robot mu is its floor's fit, which is
    ΔF̂/(m g) of the floor's run scaled by m̂/m of the floor's refinement run
    (told that force-rise fit, seed 5 on), each run's mass calibration its
    floor's, and the loaded start's calibration carries that mu; no run
    falls; the RESULTS section renders a row per kind and the overall row.
    (The quick identification and calibration are too short for accurate
    estimates: the full study reports those.)"""
    assert studies.run_study("events", tmp_path, quick=True) == 0
    out = json.loads((tmp_path / "events.json").read_text())
    assert [r["kind"] for r in out["runs"]] == ["put_on", "loaded_start"]
    assert out["seed_split"]["reporting_used"] == [6000, 6001]
    assert out["seed_split"]["tuning_used"] == [3200, 3205, 3210, 3215, 4001]
    floors = {f["floor"]: f for f in out["floors"]}
    assert sorted(floors) == [0, 1]
    for f in floors.values():
        (run,), (refine,) = f["runs"], f["refine_runs"]
        assert f["mu_force_rise"] == pytest.approx(run["delta_force_N"] / (4.0 * 9.81),
                                                   rel=1e-3)
        assert refine["valid"] and refine["mu_robot"] == f["mu_force_rise"]
        assert f["mu_identified"] == pytest.approx(
            f["mu_force_rise"] * refine["mass_estimate_kg"] / 4.0, rel=1e-9)
    assert out["calibrate_mass"] is True
    for r in out["runs"]:
        assert r["realistic_plant"] and r["floor_seed"] == 7000 + r["floor"]
        assert r["mass_calibration"] == floors[r["floor"]]["mass_calibration"]
        assert r["mu_robot"] == pytest.approx(floors[r["floor"]]["mu_identified"])
        assert not r["fell"] and len(r["events"]) == 1
        assert r["events"][0]["mass_kg"] == r["schedule"][0]["mass_kg"]
    ls = out["runs"][1]
    assert ls["calibration"]["seed"] == 4001 and ls["seed"] == 6001
    assert ls["calibration"]["steps"] >= 4
    assert ls["calibration"]["friction_coefficient"] == pytest.approx(ls["mu_robot"])
    assert ls["events"][0]["time_s"] == 0.0 and ls["events"][0]["estimate_kg"] > 0
    assert 0 <= out["runs"][0]["events"][0]["cycle_phase"] < 1
    assert out["summary"]["events"] == 2 and set(out["targets"]) == {
        "return_median_within_4s", "return_p90_within_5s",
        "first_estimate_within_20pct_in_90pct", "no_fall"}
    assert (tmp_path / "events.png").stat().st_size > 10_000
    sec = _bench_module("results_sections").events_study_section(out, "1.51.1")
    assert [r[:3] for r in sec["blocks"][1]["table"]["rows"]] == [
        ["`put_on`", "1", "1"], ["`loaded_start`", "1", "1"], ["**all**", "2", "2"]]


def _bench_module(name: str):
    import importlib.util
    import sys
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"_heldout_{name}", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _bench_script(name: str):
    """A benchmark script that imports the benchmarks' ``_common`` (the
    benchmarks folder on the path while it loads)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    try:
        return _bench_module(name)
    finally:
        sys.path.pop(0)


def test_robustness_section_renders_failures_and_infinities():
    """The RESULTS section of a synthetic robustness output (the ten runs of
    the failure-counting test, through json_infs as the study writes them):
    the row names the 4 failures with each cause's seeds, shows the p90 and
    return p90 as ∞ and the 2.0 false triggers per 10 runs; every failure has
    its line; the conditions name the realistic plant with the unknown floor,
    the identified mu, the estimated mass, the default configuration and the
    reporting seeds, and make_results renders them."""
    sections, make_results = _bench_module("results_sections"), _bench_module("make_results")
    recs = [_rec(5000 + k, err=0.01 * (k + 1)) for k in range(6)]
    recs += [_rec(5006, err=None, fell=True, success=False, ret=None, first=None),
             _rec(5007, err=0.03, ret=None), _rec(5008, err=-0.04, ft=2),
             _rec(5009, err=0.02, success=False)]
    entry = robustness.summarise(5.0, recs)
    out = common.json_infs({"loads": [entry], "seeds": 10, "floors": [],
                            "targets": robustness.study_targets([entry]),
                            "seed_split": common.seed_split([3000, 3001],
                                                            [r["seed"] for r in recs])})
    sec = sections.robustness_section(out, "1.51.1")
    (row,) = sec["blocks"][0]["table"]["rows"]
    assert row[2] == ("4: fell 1 (5006); not success 2 (5006, 5009); never returned 2 "
                      "(5006, 5007); false trigger 1 (5008)")
    assert (row[3], row[4], row[6], row[8]) == ("3.5 %", "∞", "2.0", "∞")
    fails = sec["blocks"][2]["text"]
    assert fails.count("5.0 kg, seed") == 0 and fails.count("5 kg, seed") == 4
    assert "seed 5008 (floor 8, load phase 0.50): false trigger, false triggers at 12.00, " \
           "12.00 s" in fails
    c = sec["conditions"]
    assert "unknown floor" in c["plant"] and "identification" in c["plant"]
    assert c["seeds"].startswith("reporting seeds only (10 per load: 5 kg: 5000–5009)")
    assert "estimated" in c["mass_source"] and "default robot-side" in c["configuration"]
    md = "\n".join(make_results.render_section("robustness", sec, {}))
    assert "| 5 kg | 10 | 4: fell 1 (5006);" in md and "**Plant:**" in md


def test_events_section_renders_per_kind_and_overall():
    """The RESULTS section of a synthetic events output (the two runs of the
    events-summary test): one row per kind and an overall row with 5 events,
    the return p90 ∞, one never back, 60 % of the first estimates within 20 %,
    the fall listed; conditions as the robustness section's."""
    sections = _bench_module("results_sections")

    recs = _event_records()
    s = events.summarise(recs)
    out = common.json_infs({
        "n_runs": 2, "realistic_plant": True, "summary": s,
        "by_kind": {k: events.summarise([r for r in recs if r["kind"] == k])
                    for k in ("put_on", "removed")},
        "targets": events.targets(s), "ranges": {
            "t0_s": 7.65, "mass_kg": [1.5, 6.0], "carpet_mass_kg": [1.5, 4.0],
            "two_loads_first_kg": [1.5, 3.0], "two_loads_added_kg": [1.5, 3.0],
            "gap_s": [6.0, 7.5], "ramp_s": [1.0, 3.0], "drop_height_m": [0.01, 0.05],
            "after_s": 8.0},
        "seed_split": common.seed_split([4007], [6000, 6001])})
    sec = sections.events_study_section(out, "1.51.1")
    rows = sec["blocks"][1]["table"]["rows"]
    assert [r[0] for r in rows] == ["`put_on`", "`removed`", "**all**"]
    assert rows[2][1:] == ["2", "5", "3.00", "∞", "1", "10.0 %", "60 %", "0.60", "1", "1"]
    assert "seed 6001 (removed) at 12.00 s" in sec["blocks"][2]["text"]
    assert "unknown floor" in sec["conditions"]["plant"]
    assert sec["conditions"]["seeds"].startswith("reporting seeds only (6000–6001)")


def test_section_tables_have_no_stray_pipes():
    """No header or cell of the held-out sections' tables holds a "|" (it would
    split the markdown column): checked on the synthetic outputs' sections."""
    sections = _bench_module("results_sections")
    recs = [_rec(5000 + k) for k in range(3)]
    entry = robustness.summarise(2.0, recs)
    out = common.json_infs({"loads": [entry], "seeds": 3, "floors": [],
                            "targets": robustness.study_targets([entry]),
                            "seed_split": common.seed_split([3000], [5000, 5001, 5002])})
    ev = {"index": 0, "kind": "put_on", "seed": 6000, "fell": False, "fall_time_s": None,
          "false_triggers": 0, "false_trigger_times_s": [],
          "events": [{"time_s": 8.0, "return_time_s": 2.0, "first_estimate_error_rel": 0.1,
                      "first_estimate_delay_s": 0.5}]}
    s = events.summarise([ev])
    eout = common.json_infs({
        "n_runs": 1, "realistic_plant": True, "summary": s, "by_kind": {"put_on": s},
        "targets": events.targets(s), "seed_split": common.seed_split([], [6000]),
        "ranges": {"t0_s": 7.65, "mass_kg": [1.5, 6.0], "carpet_mass_kg": [1.5, 4.0],
                   "two_loads_first_kg": [1.5, 3.0], "two_loads_added_kg": [1.5, 3.0],
                   "gap_s": [6.0, 7.5], "ramp_s": [1.0, 3.0], "drop_height_m": [0.01, 0.05],
                   "after_s": 8.0}})
    for sec in (sections.robustness_section(out, "x"), sections.events_study_section(eout, "x")):
        for b in sec["blocks"]:
            if "table" in b:
                cells = b["table"]["columns"] + [c for r in b["table"]["rows"] for c in r]
                assert not [c for c in cells if "|" in str(c)]


def test_publish_confirmed_summary_and_section():
    """The publish_confirmed benchmark's summary and RESULTS section on one
    synthetic scenario run off and on: a 5 kg put-on whose first estimate is
    2.5 kg off (−50 %, not within 20 %) and 5.1 kg on (within), then its
    removal, judged against the 5 kg removed (0.9 kg left off: within; on,
    the run fell and published none); the counts (1 of 2 load changes each),
    the return medians (2.5 s off, of 3.0 and 2.0 s; ∞ on, both never back),
    one row per event with the fall on the scenario's first row."""
    bench = _bench_script("bench_publish_confirmed")
    sections = _bench_module("results_sections")

    def ev(t, m, first, ret, t_first):
        e = {"time_s": t, "mass_kg": m, "return_time_s": ret, "first_estimate_kg": first,
             "first_estimate_time_s": t_first, "estimate_kg": first}
        if first is not None and m > 0:
            e["first_estimate_error_rel"] = first / m - 1.0
        return e

    runs = [{"name": "a", "publish_confirmed": False, "fell": False, "fall_time_s": None,
             "false_triggers": 0, "events": [ev(8.0, 5.0, 2.5, 3.0, 8.4),
                                              ev(16.0, 0.0, 0.9, 2.0, 16.4)]},
            {"name": "a", "publish_confirmed": True, "fell": True, "fall_time_s": 12.0,
             "false_triggers": 1, "events": [ev(8.0, 5.0, 5.1, None, 9.1),
                                             ev(16.0, 0.0, None, None, None)]}]
    s = bench.summary(runs)
    assert s["off"]["first_estimate_within_20pct"] == 1  # 2.5 of 5 kg: −50 %
    assert s["off"]["load_changes"] == 2 and s["on"]["first_estimate_within_20pct"] == 1
    assert s["off"]["return_time_s_median"] == 2.5 and s["on"]["return_time_s_median"] == "inf"
    assert s["on"]["falls"] == ["a"] and s["on"]["never_back"] == 2
    sec = sections.publish_confirmed_section({"runs": runs, "summary": s}, "1.51.1")
    rows = sec["blocks"][0]["table"]["rows"]
    assert rows[0] == ["`a`", "8 s", "5", "2.50 (−50.0 %)", "5.10 (+2.0 %)", "8.40", "9.10",
                       "3.00", "∞", "no / yes"]
    assert rows[1][0] == "" and rows[1][-1] == ""
    assert "1 of 2 load changes" in sec["blocks"][1]["text"]


def test_pair_test_summary_and_section():
    """The pair-test benchmark's summary and RESULTS section on one synthetic
    case run on and off: on, the 2 kg load at a step boundary reads 1.9 kg
    (−5 %) and returns after 2.25 s; off, it is missed (no estimate: an
    infinite error, never back). The summary counts the miss, the errors'
    median and worst (5 % and ∞), and the section has one row per case."""
    bench = _bench_script("bench_pair_test")
    sections = _bench_module("results_sections")
    base = {"load_kg": 2.0, "seed": 1100, "floor": 0, "load_time_s": 7.65, "at_boundary": True,
            "fell": False, "first_estimate_kg": None, "detection_time_s": None,
            "false_triggers": 0}
    runs = [{**base, "setting": "on", "estimate_kg": 1.9, "mass_error_rel": -0.05,
             "return_time_s": 2.25},
            {**base, "setting": "off", "estimate_kg": 0.0, "mass_error_rel": None,
             "return_time_s": None}]
    s = bench.summary(runs)
    assert s["on"]["missed"] == 0 and s["off"]["missed"] == 1
    assert s["on"]["mass_error_rel_median"] == pytest.approx(0.05)
    assert s["off"]["mass_error_rel_worst"] == "inf" and s["off"]["never_returned"] == 1
    sec = sections.pair_test_section({"runs": runs, "summary": s}, "1.51.1")
    rows = sec["blocks"][0]["table"]["rows"]
    assert rows == [["2", "7.65 (a step boundary)", "1100", "0", "1.90 (−5.0 %)", "missed",
                     "2.25", "∞", "0 / 0"]]
    assert "1 of 1 loads missed" in sec["blocks"][1]["text"]
    assert "worst ∞" in sec["blocks"][1]["text"]


def test_fsr_saturation_summary_and_section():
    """The FSR-saturation benchmark's summary and RESULTS section on one
    synthetic 2 kg case run off and on: off, −10 % with a first estimate of
    1.0 kg (−50 %), back after 2.5 s; on, +5 %, first 1.8 kg (−10 %: within
    20 %), never back and one false trigger (two failure causes). The summary
    has per setting and load the errors (10 % and 5 %), the first estimates
    within 20 % (0 and 1), the return median (2.5 s and ∞) and the failures
    (0 and 1); the section one summary row per setting and one case row."""
    bench = _bench_script("bench_fsr_saturation")
    sections = _bench_module("results_sections")
    base = {"load_kg": 2.0, "seed": 1100, "floor": 0, "load_time_s": 8.0, "fell": False,
            "success": True, "false_trigger_times_s": []}
    runs = [{**base, "setting": "off", "estimate_kg": 1.8, "mass_error_rel": -0.1,
             "first_estimate_kg": 1.0, "first_estimate_error_rel": -0.5, "return_time_s": 2.5,
             "false_triggers": 0, "failure_causes": []},
            {**base, "setting": "on", "estimate_kg": 2.1, "mass_error_rel": 0.05,
             "first_estimate_kg": 1.8, "first_estimate_error_rel": -0.1, "return_time_s": None,
             "false_triggers": 1, "failure_causes": ["never_returned", "false_trigger"]}]
    s = bench.summary(runs)
    off, on = s["off_2kg"], s["on_2kg"]
    assert off["mass_error_rel_median"] == pytest.approx(0.1)
    assert on["mass_error_rel_worst"] == pytest.approx(0.05)
    assert (off["first_within_20pct"], on["first_within_20pct"]) == (0, 1)
    assert off["return_median_s"] == 2.5 and on["return_median_s"] == "inf"
    assert (off["failures"], on["failures"], on["false_trigger_runs"]) == (0, 1, 1)
    sec = sections.fsr_saturation_section({"runs": runs, "summary": s}, "1.51.1")
    summary_rows, case_rows = (b["table"]["rows"] for b in sec["blocks"][:2])
    cal = _bench_script("bench_mass_calibration")
    assert cal.summary(runs) == s  # the same summary, settings off and on
    same = sections.mass_calibration_section({"runs": runs, "summary": s}, "1.51.1")
    assert same["blocks"] == sec["blocks"] and same["title"] != sec["title"]
    assert summary_rows == [
        ["2 kg", "off", "10.0 %", "10.0 %", "0 of 1", "2.50", "0", "0", "0", "0"],
        ["2 kg", "on", "5.0 %", "5.0 %", "1 of 1", "∞", "1", "1", "0", "1"]]
    assert case_rows == [["2", "8.00", "1100", "0", "1.80 (−10.0 %)", "2.10 (+5.0 %)",
                          "1.00 (−50.0 %)", "1.80 (−10.0 %)", "2.50", "∞", "0 / 1"]]
