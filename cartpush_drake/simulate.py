"""Running scenarios: simulation, metrics and outputs written atomically."""

import contextlib
import dataclasses as dc
import json
import math
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from cartpush_drake.config import Scenario
from cartpush_drake.dynamics import zmp_offset
from cartpush_drake.gait import FootstepPlan
from cartpush_drake.metrics import (
    clean_for_json,
    run_windows,
    window_mean,
    zmp_metrics,
    zmp_return_time,
)

#: Support rectangle of one NAO sole around the ankle for the reduced model's
#: fall test [m] (nao_facts.md §7: heel −48 mm, toe +112 mm, inner edge 38 mm;
#: the lateral test uses the narrower inner half-width on both sides).
SOLE_X = (-0.048, 0.112)
SOLE_Y = 0.038


@dc.dataclass
class RunResult:
    """What a run produced.

    Args:
        scenario: the scenario that ran.
        metrics: the public metrics (``metrics.json``).
        series: logged signals as numpy arrays, ``series["t"]`` the times [s];
            names and units are listed in :func:`run_reduced`.
        plan: the footstep plan.
        recording_html: the Meshcat recording (multibody runs), or None.
    """

    scenario: Scenario
    metrics: dict
    series: dict
    plan: FootstepPlan
    recording_html: str | None = None


def _support_points(plan: FootstepPlan, t: np.ndarray):
    """Planned support point (2, K) and phase ('L'/'R'/'D') per sample."""
    S = np.empty((2, len(t)))
    phase = []
    for i, ti in enumerate(t):
        S[:, i] = plan.support_point(float(ti))
        phase.append(plan.support_phase(float(ti))[0])
    return S, np.array(phase)


def reduced_fall_time(t, zmp, plan: FootstepPlan) -> float | None:
    """First time the true ZMP leaves the stance sole in single support [s].

    The reduced model cannot fall; a ZMP outside the support polygon is where
    a real robot would start to tip, so it is reported as a fall.
    """
    for i, ti in enumerate(t):
        phase, _ = plan.support_phase(float(ti))
        if phase == "D":
            continue
        foot = plan.feet_positions(float(ti))[phase]
        dx = zmp[0, i] - foot[0]
        dy = zmp[1, i] - foot[1]
        if not (SOLE_X[0] <= dx <= SOLE_X[1]) or abs(dy) > SOLE_Y:
            return float(ti)
    return None


def run_reduced(scenario: Scenario) -> RunResult:
    """Simulate the reduced diagram and compute its metrics.

    Series (all sampled at the control period): ``t`` [s]; ``zmp``,
    ``zmp_measured``, ``zmp_ref``, ``zmp_plan`` (2, K) [m]; ``com_plan`` (6, K);
    ``force_true``, ``force_estimate`` (2, K) [N]; ``mass_true``,
    ``mass_estimate``, ``scheduled_mass`` (K,) [kg]; ``support`` (2, K) [m] the
    plan's support point; ``local_zmp_x``, ``local_ref_x`` (K,) [m].
    """
    from cartpush_drake.diagrams import build_reduced_diagram

    built = build_reduced_diagram(scenario)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    wall0 = time.perf_counter()
    simulator.AdvanceTo(scenario.duration)
    wall = time.perf_counter() - wall0
    logs = {k: v.FindLog(context) for k, v in built.logs.items()}
    t = logs["zmp"].sample_times().copy()
    series = {"t": t}
    for k, log in logs.items():
        data = log.data().copy()
        series[k] = data[0] if data.shape[0] == 1 else data
    plan = built.stack.plan
    support, _ = _support_points(plan, t)
    series["support"] = support
    series["local_zmp_x"] = series["zmp"][0] - support[0]
    series["local_ref_x"] = series["zmp_ref"][0] - support[0]
    trig = series["trigger_time"][-1]
    trigger_time = float(trig) if math.isfinite(trig) else None
    fall = reduced_fall_time(t, series["zmp"], plan)
    d = series["zmp"] - series["zmp_ref"]
    metrics = _common_metrics(scenario, plan, t, d, series, trigger_time, fall, wall)
    metrics["model"] = "reduced"
    r = scenario.reduced
    lever = r.lever_arm if r.lever_arm > 0 else None
    metrics["predicted_zmp_offset_x_m"] = -zmp_offset(
        scenario.load.mass_kg, r.friction_coefficient, r.robot_mass, r.com_height, lever
    )
    return RunResult(scenario, clean_for_json(metrics), series, plan)


def _common_metrics(scenario, plan, t, d, series, trigger_time, fall, wall) -> dict:
    """The metrics both models share, from the deviation ``d`` (2, K)."""
    t_end = float(t[-1])  # a multibody run that falls ends at the fall
    windows = run_windows(
        plan.step_boundaries(),
        load_time=scenario.load.time,
        trigger_time=trigger_time,
        t_end=t_end,
        n_steps=scenario.estimator.window_steps,
    )
    sim_time = float(t[-1])
    m = {
        "scenario": scenario.name,
        "sim_time_s": sim_time,
        "wall_time_s": wall,
        "realtime_factor": sim_time / wall if wall > 0 else None,
        "fell": fall is not None,
        "fall_time_s": fall,
        "load_time_s": scenario.load.time,
        "trigger_time_s": trigger_time,
        "mass_true_kg": scenario.load.mass_kg,
        "mass_estimate_kg": float(series["mass_estimate"][-1]),
        "force_true_x_N": window_mean(t, series["force_true"][0], windows.final),
        "force_estimate_x_N": window_mean(t, series["force_estimate"][0], windows.final),
    }
    m.update(zmp_metrics(t, d, windows))
    m["zmp_return_time_s"] = zmp_return_time(
        t, d[0], plan.step_boundaries(), trigger_time=trigger_time,
        baseline=m["zmp_offset_x_before_m"])
    return m


def run_scenario(scenario: Scenario, *, record: bool = True) -> RunResult:
    """Run a scenario of either model."""
    if scenario.model == "reduced":
        return run_reduced(scenario)
    from cartpush_drake.multibody_run import run_multibody

    return run_multibody(scenario, record=record)


@contextlib.contextmanager
def atomic_output_dir(out_dir: str | Path):
    """Yields a temporary folder beside ``out_dir``; on success its files are
    moved into ``out_dir`` (created if needed), on an exception nothing is, so
    an interrupted run never leaves half-written outputs. The moved paths are
    appended to the list the context manager yields as ``(tmp, written)``."""
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    written: list[Path] = []
    try:
        yield tmp, written
        out_dir.mkdir(parents=True, exist_ok=True)
        for f in sorted(tmp.iterdir()):
            dest = out_dir / f.name
            os.replace(f, dest)
            written.append(dest)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def write_outputs(result: RunResult, out_dir: str | Path) -> list[Path]:
    """Write ``metrics.json``, the plots and (multibody) ``recording.html``,
    atomically (:func:`atomic_output_dir`)."""
    from cartpush_drake import plotting

    with atomic_output_dir(out_dir) as (tmp, written):
        (tmp / "metrics.json").write_text(json.dumps(result.metrics, indent=2) + "\n")
        plotting.plot_run(result, tmp)
        if result.recording_html is not None:
            (tmp / "recording.html").write_text(result.recording_html)
    return written
