"""The measured-ZMP trim in full physics: the robustness study's run of a
5 kg load on the realistic plant (unknown floor 2, the robot's mu from that
floor's refined identification, realistic sensors, the estimated mass,
tuning seed 1102) with the trim on (the default) and off. Without it the
true CoP stays off its no-load value by more than 3 mm on one foot's steps,
to the end (the push differs from one support foot to the other and the
robot's rolling law misses it); with it the true CoP comes back within
3 mm."""

from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

#: the run: load [kg], seed, floor, the floor's refined mu (RESULTS, robustness, commit 02b11a4)
RUN = (5.0, 1102, 2, 0.0637)


def _run(trim: bool) -> dict:
    from cartpush_drake.simulation import simulate
    from cartpush_drake.studies import robustness as R

    s = R.study_scenario(R.seed_run(*RUN))
    s.trim.enabled = trim
    res = simulate(s)
    m = res.metrics
    ts, d = res.series["t"], res.series["deviation"][0]
    b = res.plan.step_boundaries()
    means = [float(np.mean(d[(ts >= a) & (ts < c)])) for a, c in zip(b[:-1], b[1:], strict=True)
             if c <= ts[-1]]
    out = {"metrics": m, "step_means": np.array(means), "load_time": s.load.time,
           "steps": b}
    if "zmp_trim" in res.series:
        out["trim_final"] = res.series["zmp_trim"][:, -1]
    return out


@pytest.fixture(scope="module")
def runs():
    """The run with the trim and without, two at a time."""
    with ProcessPoolExecutor(max_workers=2) as pool:
        on, off = pool.map(_run, (True, False))
    return {"on": on, "off": off}


def _last_steps_error(r: dict, n: int = 6) -> np.ndarray:
    """The mean true-CoP deviation against the no-load value of the ``n`` whole
    steps before the last (the stop, feet together) [m]."""
    no_load = r["metrics"]["no_load_zmp_offset_x_m"]
    return r["step_means"][-n - 1:-1] - no_load


def test_without_the_trim_the_cop_never_returns(runs):
    """The model alone leaves one foot's steps more than 3 mm off (the
    return time is None) although nothing falls."""
    m = runs["off"]["metrics"]
    ev = m["events"][0]
    assert not m["fell"] and ev["return_time_s"] is None
    assert np.abs(_last_steps_error(runs["off"])).max() > 0.003


def test_with_the_trim_the_cop_returns_and_stays(runs):
    """With the trim the true CoP is back within 3 mm and stays (the return
    time exists); the six whole steps before the stop are closer to the
    no-load value than without it; the trim learnt is a few millimetres,
    under its 10 mm clamp; no fall, no false trigger; the estimate within
    6 % of the one without (the trim's lean, which alternates from foot to
    foot, reads in part as push: it raises the estimate by a few per cent)."""
    on, off = runs["on"], runs["off"]
    m = on["metrics"]
    ev = m["events"][0]
    assert not m["fell"] and m["success"] is True and not m.get("false_triggers")
    assert ev["return_time_s"] is not None and ev["return_time_s"] < 14.0
    assert np.abs(_last_steps_error(on)).max() < np.abs(_last_steps_error(off)).max()
    assert 0.002 < np.abs(on["trim_final"]).max() < 0.010
    assert m["mass_estimate_kg"] == pytest.approx(off["metrics"]["mass_estimate_kg"], rel=0.06)
