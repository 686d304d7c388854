"""Runs are reproducible and independent: the same scenario and seed give the
same metrics.json byte for byte (apart from the wall-time fields), two runs
started at once in one folder tree do not clash, and a run without recording
starts no Meshcat server."""

import json
import subprocess
import sys

from cartpush_drake.reporting.outputs import dumps
from cartpush_drake.scenario import load_scenario
from cartpush_drake.simulation import simulate

WALL = ("wall_time_s", "realtime_factor")


def _metrics_text(name: str, duration: float) -> str:
    s = load_scenario(name)
    s.duration = duration
    m = simulate(s).metrics
    return dumps({k: v for k, v in m.items() if k not in WALL})


def test_same_scenario_same_seed_same_metrics():
    """events/mid_step (realistic sensors, noise seeded by the scenario) for
    9 s, twice: identical metrics text, the load event included."""
    a = _metrics_text("events/mid_step", 9.0)
    assert a == _metrics_text("events/mid_step", 9.0)
    assert json.loads(a)["events"][0]["detection_time_s"] is not None


def test_two_runs_at_once_do_not_clash(tmp_path):
    """Two recorded multibody runs started together, into two folders of one
    parent: both succeed, each with its own recording (Meshcat on a free port
    each) and no temporary folder left behind."""
    procs = [subprocess.Popen(
        [sys.executable, "-m", "cartpush_drake", "simulate", "fig8_experiment",
         "--duration", "1.0", "--out", str(tmp_path / f"run{k}")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for k in range(2)]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    for k in range(2):
        assert (tmp_path / f"run{k}" / "recording.html").stat().st_size > 1_000_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run0", "run1"]


def test_no_recording_no_meshcat(monkeypatch):
    """simulate(record=False) of a multibody scenario never creates a Meshcat."""
    from cartpush_drake.reporting import recording

    def no_server():
        raise AssertionError("a Meshcat was started")

    monkeypatch.setattr(recording, "make_meshcat", no_server)
    s = load_scenario("fig8_experiment")
    s.duration = 0.3
    assert simulate(s, record=False).recording_html is None
