"""``cartpush-drake calibrate``: a walk with the empty cart records what the estimator needs.

The scenario is walked with its loads removed and no compensation; over its
whole steps (after ``estimator.skip_steps``) the mean push the observer reads
(``force_raw`` x: the cart's friction plus the sensors' bias), the mean
measured CoM acceleration x (the accelerometer and tilt bias), the mean local
ZMP deviation x (the no-load offset) and, with the in-air tare, the FSR
offsets at the end are written to a :class:`~cartpush_drake.calibration.Calibration`
file. A scenario that names the file in ``estimator.calibration_file``
estimates the absolute load from its first steps.
"""

from __future__ import annotations

import copy
import os
import tempfile
from pathlib import Path

from cartpush_drake.calibration import Calibration, fitted_mu
from cartpush_drake.evaluation.metrics import window_mean
from cartpush_drake.reporting.outputs import dumps
from cartpush_drake.scenario import Scenario
from cartpush_drake.simulation import simulate

#: The calibration walk's seed is the scenario's plus this, unless given: a
#: run never uses a calibration made on its own noise stream.
SEED_OFFSET = 1


def calibrate(scenario: Scenario, duration: float | None = None,
              friction_coefficient: float | None = None,
              seed: int | None = None) -> Calibration:
    """Walks ``scenario`` with the empty cart for ``duration`` [s] (default:
    the scenario's) and returns its calibration, with ``friction_coefficient``
    (e.g. fitted by ``study identify-mu``; default: the scenario estimator's)
    as the mu the estimator is to use. The walk's ``random_seed`` is ``seed``
    (default: the scenario's + :data:`SEED_OFFSET`), so that the runs that use
    the file do not share its noise.

    Raises:
        ValueError: the robot fell, or fewer than 4 whole steps were walked.
    """
    s = copy.deepcopy(scenario)
    s.load.events, s.load.mass_kg = [], 0.0
    s.scheduler.trigger = "none"
    s.estimator.calibration_file = ""
    s.random_seed = scenario.random_seed + SEED_OFFSET if seed is None else int(seed)
    if duration is not None:
        s.duration = duration
    s.validate()

    def probes(builder, measured, stack):
        out = {"force_raw": stack.observer.GetOutputPort("force_raw"), "acc": measured.com_acc}
        if "fsr_tare_offsets" in measured.extra:
            out["fsr_tare_offsets"] = measured.extra["fsr_tare_offsets"]
        return out

    r = simulate(s, probes=probes)
    if r.metrics["fell"]:
        raise ValueError(f"calibrate: the robot fell at {r.metrics['fall_time_s']:g} s")
    t, series = r.series["t"], r.series
    b = r.plan.step_boundaries()
    b = b[(b >= b[min(s.estimator.skip_steps, len(b) - 1)] - 1e-9) & (b <= t[-1] + 1e-9)]
    if len(b) < 5:
        raise ValueError("calibrate: fewer than 4 whole steps walked; give a longer --duration")
    window = (float(b[0]), float(b[-1]))
    tare = series.get("fsr_tare_offsets")
    return Calibration(
        baseline_force_N=window_mean(t, series["force_raw"][0], window),
        baseline_acc_mps2=window_mean(t, series["acc"][0], window),
        zmp_offset_x_m=window_mean(t, series["deviation"][0], window),
        friction_coefficient=(s.estimator.friction_coefficient
                              if friction_coefficient is None else friction_coefficient),
        fsr_tare_offsets_N=[] if tare is None else [float(v) for v in tare[:, -1]],
        steps=len(b) - 1, scenario=s.name, random_seed=s.random_seed)


def write_calibration(cal: Calibration, path: str | Path) -> Path:
    """Writes ``cal`` to ``path`` atomically (a temporary file, then a rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(dumps(cal.to_json()))
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


__all__ = ["calibrate", "fitted_mu", "write_calibration"]
