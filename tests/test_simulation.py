"""The one runner: every bundled scenario loads, builds and runs; the reduced
scenarios reproduce their committed metrics byte for byte; a scenario is found
by name; the README's example (your own force observer) runs as printed."""

import json
import re
from pathlib import Path

import pytest

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.outputs import dumps
from cartpush_drake.scenario import load_scenario
from cartpush_drake.simulation import simulate

REFERENCES = Path(__file__).parent / "data" / "reference_metrics"
README = Path(__file__).resolve().parents[1] / "README.md"
#: Metrics that measure the machine, not the run.
WALL_TIME_KEYS = ("wall_time_s", "realtime_factor")
SCENARIOS = sorted(str(p.relative_to(DIAGRAMS_DIR).with_suffix(""))
                   for p in DIAGRAMS_DIR.rglob("*.yaml"))


@pytest.mark.parametrize("name", sorted(p.stem for p in REFERENCES.glob("*.json")))
def test_reduced_metrics_equal_the_reference(name):
    """The reduced scenario's metrics.json text, restricted to the reference's
    keys (later versions add keys, never rename them) and without the
    wall-time fields, equals the committed reference byte for byte (references
    written by the runner before the layout change)."""
    reference = (REFERENCES / f"{name}.json").read_text()
    metrics = simulate(load_scenario(name)).metrics
    assert list(metrics)[:len(json.loads(reference)) + 2] == [
        k for k in metrics if k in json.loads(reference) or k in WALL_TIME_KEYS]
    kept = {k: v for k, v in metrics.items()
            if k in json.loads(reference) and k not in WALL_TIME_KEYS}
    assert dumps(kept) == reference


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_scenario_runs_briefly(name):
    """Each bundled scenario loads by name, builds and runs for 0.2 s: 20 control
    ticks of series, the model's metrics with every public key, and JSON-valid
    metrics (no NaN)."""
    from cartpush_drake.metrics import METRIC_KEYS

    scenario = load_scenario(name)
    scenario.duration = 0.2
    r = simulate(scenario)
    assert r.series["t"].shape == (20,)
    assert r.series["deviation"].shape == (2, 20)
    assert r.metrics["model"] == scenario.model and r.metrics["fell"] is False
    assert set(METRIC_KEYS) <= set(r.metrics)
    json.loads(dumps(r.metrics))


def test_scenario_by_name_or_path():
    """`load_scenario` takes a bundled scenario's name, its file name or a path,
    and all three give the same scenario."""
    a = load_scenario("fig4_model_validation")
    b = load_scenario("fig4_model_validation.yaml")
    c = load_scenario(DIAGRAMS_DIR / "fig4_model_validation.yaml")
    assert a == b == c and a.name == "fig4_model_validation"


def test_readme_example_runs():
    """The README's Python example (replace the force observer by your own
    LeafSystem) runs as printed, in under 15 lines, and its observer (the
    static moment balance, no acceleration term) estimates the 5 kg load of
    `reduced_observer_auto` within 10 %."""
    text = README.read_text()
    block = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    assert len(block.strip().splitlines()) <= 15
    namespace: dict = {}
    exec(compile(block, "README.md", "exec"), namespace)
    m = namespace["result"].metrics
    assert m["mass_estimate_kg"] == pytest.approx(m["mass_true_kg"], rel=0.10)
