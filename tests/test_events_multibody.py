"""Loads that come and go in full physics: the scenario set ``diagrams/events/``
(realistic sensors, the estimated mass, the change detector, the scheduler
re-triggered on every change) meets its targets: every event detected and
compensated, the local ZMP back within 3 mm of its no-load value ≤ 4.0 s after
the event at the median and ≤ 5.0 s for every event, no fall, each estimate
within 8 % (or 0.25 kg), one trigger per event and none in the 60 s empty walk.
The figures are in ``benchmarks/RESULTS.md`` (``benchmarks/bench_events.py``)."""

import statistics
from concurrent.futures import ProcessPoolExecutor

import pytest

from cartpush_drake import DIAGRAMS_DIR

NAMES = sorted(p.stem for p in (DIAGRAMS_DIR / "events").glob("*.yaml"))


def _run(name: str) -> dict:
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import simulate

    r = simulate(load_scenario(f"events/{name}"))
    return dict(r.metrics, n_scheduled=len(r.scenario.load.schedule()))


@pytest.fixture(scope="module")
def runs():
    """Every events scenario, two at a time."""
    with ProcessPoolExecutor(max_workers=2) as pool:
        return dict(zip(NAMES, pool.map(_run, NAMES), strict=True))


def test_the_set_is_complete():
    """The nine kinds of the events set are there."""
    assert set(NAMES) == {"load_at_3s", "loaded_start", "carpet_4kg", "mid_step",
                          "two_loads", "load_removed", "gradual", "dropped", "empty_60s"}


def test_no_fall_and_one_trigger_per_event(runs):
    """No run falls; every event is detected once and triggers the scheduler;
    no detection without an event (the 60 s empty walk has none at all)."""
    for name, m in runs.items():
        assert m["fell"] is False, name
        assert len(m["events"]) == m["n_scheduled"], name
        assert m["false_triggers"] == 0, (name, m["false_trigger_times_s"])
        for e in m["events"]:
            assert e["detection_time_s"] is not None and e["trigger_time_s"] is not None, \
                (name, e)
    assert runs["empty_60s"]["events"] == [] and runs["empty_60s"]["sim_time_s"] == 60.0


def test_estimates_within_8_percent(runs):
    """Each event's estimate is within 8 % of the new load, or 0.25 kg (the
    removal back to 0; the cart that starts loaded, with its calibration)."""
    for name, m in runs.items():
        for e in m["events"]:
            assert abs(e["estimate_kg"] - e["mass_kg"]) <= max(0.08 * e["mass_kg"], 0.25), \
                (name, e)


def test_the_zmp_is_back_within_4_s(runs):
    """The time from the event until every whole step's mean local ZMP stays
    within 3 mm of the no-load value: ≤ 4.0 s at the median over the events,
    ≤ 5.0 s for every event."""
    returns = {(n, e["time_s"]): e["return_time_s"] for n, m in runs.items()
               for e in m["events"]}
    assert all(r is not None and r <= 5.0 for r in returns.values()), returns
    assert statistics.median(returns.values()) <= 4.0, returns
