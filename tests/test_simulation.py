"""The one runner: every bundled scenario loads, builds and runs; the reduced
scenarios reproduce their committed metrics (to 1e-12); a scenario is found
by name; the README's example (your own force observer) runs as printed."""

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.reporting.outputs import dumps
from cartpush_drake.scenario import bundled_scenarios, load_scenario
from cartpush_drake.simulation import simulate

REFERENCES = Path(__file__).parent / "data" / "reference_metrics"
README = Path(__file__).resolve().parents[1] / "README.md"
#: Metrics that measure the machine, not the run.
WALL_TIME_KEYS = ("wall_time_s", "realtime_factor")
SCENARIOS = [str(p.relative_to(DIAGRAMS_DIR).with_suffix("")) for p in bundled_scenarios()]


def _same(a, b) -> bool:
    """Equal JSON values: the same structure, keys, strings, flags and nulls,
    numbers within 1e-12 (relative or absolute)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return list(a) == list(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        return a is b
    if isinstance(a, int | float) and isinstance(b, int | float):
        return math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-12)
    return a == b


@pytest.mark.parametrize("name", sorted(p.stem for p in REFERENCES.glob("*.json")))
def test_reduced_metrics_equal_the_reference(name):
    """The reduced scenario's metrics.json, restricted to the reference's keys
    (later versions add keys, never rename them) and without the wall-time
    fields, has the committed reference's keys in its order and its values,
    numbers to 1e-12 (the last bits of a float vary with the machine's BLAS
    kernels: about 1e-15 m between two machines of this project)."""
    reference = json.loads((REFERENCES / f"{name}.json").read_text())
    metrics = simulate(load_scenario(name)).metrics
    assert list(metrics)[:len(reference) + 2] == [
        k for k in metrics if k in reference or k in WALL_TIME_KEYS]
    kept = json.loads(dumps({k: v for k, v in metrics.items()
                             if k in reference and k not in WALL_TIME_KEYS}))
    bad = [k for k in reference if not _same(kept[k], reference[k])]
    assert not bad, {k: (kept[k], reference[k]) for k in bad}


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_scenario_runs_briefly(name):
    """Each bundled scenario loads by name, builds and runs for 0.2 s: 20 control
    ticks of series, the model's metrics with every public key, and JSON-valid
    metrics (no NaN)."""
    from cartpush_drake.evaluation.metrics import METRIC_KEYS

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


def test_polygon_margin_and_hull_against_hand_computation():
    """The support-polygon margin: the hull of two squares and the signed
    distance of points inside (to the nearest edge) and outside (negative)."""
    from cartpush_drake.evaluation.metrics import polygon_margin
    from cartpush_drake.robots.nao import convex_hull

    sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    hull = convex_hull(np.concatenate([sq, sq + [2.0, 0.5]]))
    assert len(hull) == 6  # (0,0) (1,0) (3,0.5) (3,1.5) (2,1.5) (0,1)
    assert polygon_margin((0.5, 0.5), sq) == pytest.approx(0.5)
    assert polygon_margin((0.9, 0.2), sq) == pytest.approx(0.1)
    assert polygon_margin((1.3, 0.5), sq) == pytest.approx(-0.3)
    # nearest edge: (1, 0) -> (3, 0.5), distance (-0.5·0.5 + 2·0.5)/√4.25
    assert polygon_margin((1.5, 0.5), hull) == pytest.approx(0.75 / np.sqrt(4.25))


def test_support_margin_of_a_planned_zmp_on_the_planned_soles():
    """The plan's own ZMP on the plan's soles stays inside the support
    polygon: the margin is positive and no larger than the sole's inner
    half-width (the lateral limit of a centred ZMP), and a ZMP moved 60 mm
    behind every sole gives a negative margin."""
    from cartpush_drake.evaluation.metrics import support_margin
    from cartpush_drake.gait import FootstepPlan, WalkConfig
    from cartpush_drake.robots.nao import SOLE_HEEL_X, SOLE_INNER_Y

    plan = FootstepPlan(WalkConfig(), 6.0)  # the paper's walk: the ZMP under the ankle
    t = np.arange(0.01, 6.0, 0.01)
    zmp = np.array([plan.zmp_reference(float(ti))[:2] for ti in t]).T
    feet = np.zeros((6, len(t)))
    for i, ti in enumerate(t):
        f = plan.feet_positions(float(ti))
        feet[0:2, i], feet[3:5, i] = f["L"][:2], f["R"][:2]
    margin, when = support_margin(t, zmp, feet, plan)
    assert 0.0 < margin <= SOLE_INNER_Y + 1e-9 and 1.0 <= when <= 6.0
    behind, _ = support_margin(t, zmp + [[SOLE_HEEL_X - 0.012], [0.0]], feet, plan)
    assert behind < 0.0


def test_progress_is_a_bar_in_a_terminal(monkeypatch):
    """In a terminal a long run's progress is a tqdm bar with the simulated
    time and the real-time factor; with messages off (--quiet) nothing."""
    import io
    import logging

    from cartpush_drake.simulation import _Progress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    log = logging.getLogger("cartpush_drake")
    monkeypatch.setattr(log, "level", logging.INFO)
    tty = Tty()
    monkeypatch.setattr("sys.stderr", tty)
    p = _Progress("run", 10.0)
    assert p.bar is not None and p.step == pytest.approx(0.2)
    p.report(5.0)
    p.bar.refresh()
    assert "5.0/10.0 s simulated" in tty.getvalue() and "real-time factor" in tty.getvalue()
    p.close()
    monkeypatch.setattr(log, "level", logging.WARNING)
    assert not _Progress("run", 10.0).enabled


def test_run_figures_have_the_papers_panels(tmp_path, monkeypatch):
    """The run's figures in the paper's layout: the global ZMP x, y and its
    deviation in mm; the local ZMP and its deviation in mm with the predicted
    shift drawn and the load marked; the estimates' force and mass panels;
    Fig. 6 the signed x gains, one curve per mass."""
    from cartpush_drake.preview import GainTable, PreviewConfig
    from cartpush_drake.reporting import plotting

    seen = {}
    real_save = plotting._save

    def capture(fig, path):
        seen[path.name] = [(ax.get_ylabel(), [ln.get_label() for ln in ax.get_lines()])
                           for ax in fig.axes if ax.get_ylabel()]
        return real_save(fig, path)

    monkeypatch.setattr(plotting, "_save", capture)
    plotting.plot_run(simulate(load_scenario("fig4_model_validation")), tmp_path)
    glob, local, est = seen["zmp_global.png"], seen["zmp_local_x.png"], seen["estimates.png"]
    assert [y for y, _ in glob] == ["ZMP x (sagittal) [m]", "ZMP y (coronal) [m]",
                                    "ZMP x − plan [mm]"]
    assert [y for y, _ in local] == ["local ZMP x [mm]", "deviation x [mm]"]
    assert any(lbl.startswith("predicted shift -17.") for lbl in local[1][1])
    assert "load added" in local[1][1] and "mean of each step" in local[1][1]
    assert [y for y, _ in est] == ["push force x [N]", "load [kg]"]
    plotting.plot_gains(GainTable(PreviewConfig()), tmp_path / "g.png")
    ((ylabel, lines),) = seen["g.png"]
    assert ylabel == "G_p(j), x" and "0 kg" in lines and "8 kg" in lines
