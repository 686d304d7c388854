"""Loads that come and go, on the reduced model (fast): the load schedule, the
change detector and the scheduler re-triggered on every change. Each event
kind is detected within 1.6 s (two steps), estimated within 5 %, triggers
once, and no trigger fires without an event."""

import pytest

from cartpush_drake.scenario import ScenarioError, parse_scenario
from cartpush_drake.simulation import simulate

REDUCED = """
base: base/reduced
duration: {duration}
reduced: {{zmp_noise: 0.002, com_noise: 0.001, acc_noise: 0.05}}
scheduler: {{mode: interpolate, trigger: change, mass_source: estimate,
            ramp_duration: 2.0, ramp_reference_kg: 4.0}}
estimator: {{mode: changes, skip_steps: 0}}
load:
  events: {events}
"""

CASES = {
    "step_boundary": (16.0, "[{time: 7.65, mass_kg: 5.0}]"),
    "mid_step": (16.0, "[{time: 8.0, mass_kg: 5.0}]"),
    "early": (12.0, "[{time: 3.0, mass_kg: 5.0}]"),
    "two_loads": (24.0, "[{time: 7.65, mass_kg: 3.0}, {time: 15.3, mass_kg: 6.0}]"),
    "removed": (24.0, "[{time: 7.65, mass_kg: 5.0}, {time: 15.3, mass_kg: 0.0}]"),
    "gradual": (18.0, "[{time: 7.65, mass_kg: 5.0, ramp: 2.0}]"),
}


def _run(duration, events):
    return simulate(parse_scenario(REDUCED.format(duration=duration, events=events)))


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    """One reduced run per event kind."""
    duration, events = CASES[request.param]
    return request.param, _run(duration, events)


def test_each_event_is_detected_estimated_and_triggered_once(case):
    """Every event is detected within 1.6 s of its end (a ramp's end) and
    triggers the scheduler; its estimate is within 5 % of the new load (0.25 kg
    for a removal); no detection is left without an event."""
    name, r = case
    m = r.metrics
    assert m["fell"] is False and m["false_triggers"] == 0, name
    for e, ev in zip(m["events"], r.scenario.load.schedule(), strict=True):
        assert e["detection_time_s"] is not None, (name, e)
        assert 0 < e["detection_time_s"] - ev.time <= ev.ramp + 1.6, (name, e)
        assert e["trigger_time_s"] == pytest.approx(e["detection_time_s"] + 0.01), name
        assert e["estimate_kg"] == pytest.approx(e["mass_kg"], rel=0.05, abs=0.25), name


def test_the_zmp_returns_after_every_event(case):
    """The local ZMP deviation of every whole step is back within 3 mm of its
    no-load value ≤ 5 s after each event."""
    name, r = case
    for e in r.metrics["events"]:
        assert e["return_time_s"] is not None and e["return_time_s"] <= 5.0, (name, e)


def test_no_event_no_trigger():
    """A 30 s reduced walk with sensor noise and no load: nothing is detected,
    the controller's mass stays 0."""
    r = _run(30.0, "[]")
    assert r.metrics["events"] == [] and r.metrics["false_triggers"] == 0
    assert r.series["scheduled_mass"].max() == 0.0


def test_the_old_single_load_is_a_one_event_schedule():
    """`load: {mass_kg, time}` stays valid: the same run as the one-event
    schedule, and its first event is reported under the old keys."""
    a = simulate(parse_scenario(REDUCED.format(duration=16.0, events="[]").replace(
        "load:\n  events: []", "load: {mass_kg: 5.0, time: 7.65}")))
    b = _run(16.0, "[{time: 7.65, mass_kg: 5.0}]")
    assert a.metrics["events"] == b.metrics["events"]
    assert a.metrics["load_time_s"] == 7.65 and a.metrics["mass_true_kg"] == 5.0


@pytest.mark.parametrize("events, message", [
    ("[{time: -1, mass_kg: 5.0}]", "load.events[0].time"),
    ("[{time: 9, mass_kg: 5.0}, {time: 8, mass_kg: 1.0}]", "time order"),
    ("[{time: 8, mass_kg: 5.0, ramp: 2.0}, {time: 9, mass_kg: 1.0}]", "time order"),
    ("[{time: 8, mass_kg: -5.0}]", "load.events[0].mass_kg"),
    ("[{time: 8, mass_kg: 5.0, drop: true}]", "drop needs model: multibody"),
    ("[{time: 8, mass_kg: 5.0, colour: red}]", "colour"),
])
def test_bad_schedules_are_one_line_errors(events, message):
    """Each invalid schedule is a ScenarioError of one line naming the problem."""
    with pytest.raises(ScenarioError) as e:
        parse_scenario(REDUCED.format(duration=10.0, events=events))
    assert message in str(e.value) and "\n" not in str(e.value)


def test_events_plot_is_written(tmp_path):
    """A run with load events writes events.png (true, estimated and
    scheduled mass with the detection and trigger instants, the local ZMP x in
    mm) beside the other plots; a run without events does not."""
    from cartpush_drake.reporting.outputs import write_run

    written = write_run(_run(16.0, "[{time: 7.65, mass_kg: 5.0}]"), tmp_path / "a")
    assert (tmp_path / "a" / "events.png").stat().st_size > 20_000
    assert tmp_path / "a" / "events.png" in written
    write_run(_run(6.0, "[]"), tmp_path / "b")
    assert not (tmp_path / "b" / "events.png").exists()


def test_a_cart_that_starts_loaded_needs_the_calibration(tmp_path):
    """Reduced model, 5 kg from t = 0: without a calibration the estimator
    cannot know the empty cart (`estimate_valid` false, with a warning); with
    the file of `calibrate` (the same robot walked empty) the
    first whole step gives the absolute load within 5 %, counted as the
    event's detection, and the ZMP is back ≤ 5 s after t = 0."""
    from cartpush_drake.studies.calibrate import calibrate, write_calibration

    text = REDUCED.format(duration=14.0, events="[{time: 0.0, mass_kg: 5.0}]")
    plain = simulate(parse_scenario(text)).metrics
    assert plain["estimate_valid"] is False and "calibration" in plain["warnings"][0]
    cal = calibrate(parse_scenario(text), duration=10.0)
    assert cal.baseline_force_N == pytest.approx(0.0, abs=0.05)  # no cart in the paper's model
    path = write_calibration(cal, tmp_path / "calib.json")
    m = simulate(parse_scenario(text.replace(
        "estimator: {mode: changes, skip_steps: 0}",
        f"estimator: {{mode: changes, skip_steps: 0, calibration_file: {path}}}"))).metrics
    e = m["events"][0]
    assert m["estimate_valid"] is True and m["false_triggers"] == 0
    assert e["detection_time_s"] == pytest.approx(2.41)  # the end of the first step
    assert e["estimate_kg"] == pytest.approx(5.0, rel=0.05)
    assert e["return_time_s"] is not None and e["return_time_s"] <= 5.0


def test_calibration_takes_a_fitted_mu(tmp_path):
    """`calibrate(..., friction_coefficient=...)` records the mu that
    `study identify-mu` fitted (`fitted_mu` reads it for the scenario's
    floor), and the estimator then divides by that mu: the same push reads
    0.07/0.0735 of the load."""
    import json

    from cartpush_drake.studies.calibrate import calibrate, fitted_mu, write_calibration

    fit = tmp_path / "identify_mu.json"
    fit.write_text(json.dumps({"floors": {"flat": {"mu_fit": 0.0735}}}))
    assert fitted_mu(fit, "flat") == 0.0735
    with pytest.raises(ValueError, match="carpet"):
        fitted_mu(fit, "carpet")
    text = REDUCED.format(duration=16.0, events="[{time: 7.65, mass_kg: 5.0}]")
    path = write_calibration(calibrate(parse_scenario(text), 8.0, fitted_mu(fit, "flat")),
                             tmp_path / "c.json")
    m = simulate(parse_scenario(text.replace(
        "estimator: {mode: changes, skip_steps: 0}",
        f"estimator: {{mode: changes, skip_steps: 0, calibration_file: {path}}}"))).metrics
    assert m["events"][0]["estimate_kg"] == pytest.approx(5.0 * 0.07 / 0.0735, rel=0.03)


def test_a_load_beyond_the_table_is_clamped_with_a_warning(capsys, tmp_path):
    """A 10 kg load (the table and the estimator end at 8 kg): the estimate and
    the controller's mass are clamped to 8 kg, and both metrics.json
    (`warnings`) and the terminal say so."""
    from cartpush_drake.cli import main

    r = _run(16.0, "[{time: 7.65, mass_kg: 10.0}]")
    assert r.series["scheduled_mass"].max() == pytest.approx(8.0)
    assert r.metrics["events"][0]["estimate_kg"] == pytest.approx(8.0)
    assert any("beyond the gain table" in w for w in r.metrics["warnings"])
    capsys.readouterr()
    path = tmp_path / "s.yaml"
    path.write_text(REDUCED.format(duration=16.0, events="[{time: 7.65, mass_kg: 10.0}]"))
    assert main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "warning:" in err and "10 kg" in err



@pytest.mark.slow
def test_a_cart_the_robot_cannot_push_is_reported():
    """Overload: on the C_rr 0.6 floor the 5 kg cart rolls less than half the
    planned distance after the load: cart_stalled with a warning naming the
    distances; the nominal Fig. 8 run (shortened) does not stall."""
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import simulate

    m = simulate(load_scenario("overload_stalled_cart")).metrics
    assert m["cart_stalled"] is True
    assert m["cart_distance_after_load_m"] < 0.5 * m["planned_distance_after_load_m"]
    assert any("could not push the cart" in w for w in m["warnings"])
    s = load_scenario("fig8_experiment")
    s.duration = 10.0
    ok = simulate(s).metrics
    assert ok["cart_stalled"] is False
    assert ok["cart_distance_after_load_m"] >= 0.8 * ok["planned_distance_after_load_m"]
