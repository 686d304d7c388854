"""Metrics of a run (the public ``metrics.json`` keys) from its logged signals.

ZMP deviation ``d`` (x forward, metres): for reduced runs ``zmp − zmp_ref``;
for multibody runs the caller passes the deviation in the measured
support-foot frame against the planned one. Windows are whole steps of the
plan (4 steps = 3 s at the default 0.75 s period):

* ``before``: the last 4 whole steps that end before the load arrives;
* ``loaded``: the last 4 whole steps that end before the trigger (or before
  the end of the run when nothing triggers);
* ``final``: the last 4 whole steps of the run.
"""

import dataclasses as dc
import math

import numpy as np

#: The public metric names, in the order they are written.
METRIC_KEYS = (
    "scenario",
    "model",
    "sim_time_s",
    "wall_time_s",
    "realtime_factor",
    "fell",
    "fall_time_s",
    "load_time_s",
    "trigger_time_s",
    "mass_true_kg",
    "mass_estimate_kg",
    "force_true_x_N",
    "force_estimate_x_N",
    "predicted_zmp_offset_x_m",
    "zmp_offset_x_before_m",
    "zmp_offset_y_before_m",
    "zmp_offset_x_loaded_m",
    "zmp_offset_y_loaded_m",
    "zmp_offset_x_final_m",
    "zmp_offset_y_final_m",
    "zmp_rms_x_final_m",
)


def step_window(steps: np.ndarray, t_end: float, n_steps: int = 4, t_min: float = 0.0):
    """The last ``n_steps`` whole steps that end at or before ``t_end``.

    Args:
        steps: step start times and the end of the last step [s], increasing.
        t_end: the window must end at or before this time [s].
        n_steps: window length in steps.
        t_min: the window must not start before this time [s].

    Returns:
        ``(t0, t1)`` [s], or ``None`` when not even one whole step fits.
    """
    steps = np.asarray(steps, dtype=float)
    j = int(np.searchsorted(steps, t_end + 1e-9, side="right")) - 1
    if j < 1:
        return None
    i = max(j - n_steps, 0)
    while i < j and steps[i] < t_min - 1e-9:
        i += 1
    if i >= j:
        return None
    return float(steps[i]), float(steps[j])


def window_mean(t: np.ndarray, x: np.ndarray, window) -> float:
    """Mean of samples ``x`` with ``t0 ≤ t < t1`` (NaN without a window)."""
    if window is None:
        return float("nan")
    m = (t >= window[0] - 1e-9) & (t < window[1] - 1e-9)
    return float(np.mean(x[m])) if np.any(m) else float("nan")


def window_rms(t: np.ndarray, x: np.ndarray, window) -> float:
    """RMS of samples ``x`` with ``t0 ≤ t < t1`` (NaN without a window)."""
    if window is None:
        return float("nan")
    m = (t >= window[0] - 1e-9) & (t < window[1] - 1e-9)
    return float(np.sqrt(np.mean(x[m] ** 2))) if np.any(m) else float("nan")


@dc.dataclass
class Windows:
    """The three averaging windows of a run, ``(t0, t1)`` [s] or None."""

    before: tuple | None
    loaded: tuple | None
    final: tuple | None


def run_windows(
    steps, *, load_time: float, trigger_time: float, t_end: float, n_steps: int = 4
) -> Windows:
    """The before / loaded / final windows (see the module docstring)."""
    before = step_window(steps, load_time, n_steps)
    has_trigger = trigger_time is not None and math.isfinite(trigger_time)
    loaded_end = trigger_time if has_trigger else t_end
    loaded = step_window(steps, loaded_end, n_steps, t_min=load_time)
    final = step_window(steps, t_end, n_steps)
    return Windows(before, loaded, final)


def _finite_or_none(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def zmp_metrics(t, d, windows: Windows) -> dict:
    """The ``zmp_offset_*`` and ``zmp_rms_x_final_m`` metrics from ``d`` (2, K)."""
    out = {}
    for name, w in (("before", windows.before), ("loaded", windows.loaded),
                    ("final", windows.final)):
        out[f"zmp_offset_x_{name}_m"] = _finite_or_none(window_mean(t, d[0], w))
        out[f"zmp_offset_y_{name}_m"] = _finite_or_none(window_mean(t, d[1], w))
    out["zmp_rms_x_final_m"] = _finite_or_none(window_rms(t, d[0], windows.final))
    return out


def clean_for_json(metrics: dict) -> dict:
    """NaN/inf → None and numpy scalars → Python, keys in the public order first."""
    out = {}
    keys = [k for k in METRIC_KEYS if k in metrics] + [
        k for k in metrics if k not in METRIC_KEYS
    ]
    for k in keys:
        v = metrics[k]
        if isinstance(v, (bool, np.bool_)):
            out[k] = bool(v)
        elif isinstance(v, (int, np.integer)):
            out[k] = int(v)
        elif isinstance(v, (float, np.floating)):
            out[k] = _finite_or_none(v)
        else:
            out[k] = v
    return out


def zmp_return_time(t, d_x, steps, *, trigger_time, baseline, tol: float = 3e-3,
                    hold_steps: int = 4):
    """Time from the trigger until the ZMP is back [s] (None if it never is).

    "Back" is the end of the first whole step after ``trigger_time`` from which
    the mean of ``d_x`` over each of ``hold_steps`` consecutive whole steps is
    within ``tol`` of ``baseline`` (the no-load mean offset). Steps that end
    after the last sample are not used.
    """
    if trigger_time is None or baseline is None or not math.isfinite(trigger_time):
        return None
    steps = np.asarray(steps, dtype=float)
    good = []
    for k in range(int(np.searchsorted(steps, trigger_time - 1e-9)), len(steps) - 1):
        if steps[k + 1] > t[-1] + 1e-9:
            break
        sel = (t >= steps[k]) & (t < steps[k + 1])
        if not np.any(sel):
            break
        good.append((float(steps[k + 1]), abs(float(np.mean(d_x[sel])) - baseline) < tol))
    for n, (t_end, ok) in enumerate(good):
        if ok and len(good) - n >= hold_steps and all(g for _, g in good[n:n + hold_steps]):
            return t_end - trigger_time
    return None
