"""Metrics of a run (the public ``metrics.json`` keys) from its logged signals.

ZMP deviation ``d`` (x forward, metres): for reduced runs ``zmp − zmp_ref``;
for multibody runs the caller passes the deviation in the measured
support-foot frame against the planned one. Windows are whole steps of the
plan (4 steps = 3 s at the default 0.75 s period):

* ``before``: the last 4 whole steps that end before the load arrives;
* ``loaded``: the last 4 whole steps that end before the trigger (or before
  the end of the run when nothing triggers);
* ``final``: the last 4 whole steps of the run.

The judge is the truth: for multibody runs ``d`` is the local deviation of
the *true* centre of pressure of the feet's contact forces
(:mod:`~cartpush_drake.systems.contact_cop`); the same figures from the
measured FSR ZMP (what the robot sees, sharing its sensors' errors with the
observer) are the ``robot_view_*`` keys.

Multibody runs also report

* ``cop_margin_min_m`` (its time ``cop_margin_min_time_s``): the smallest
  margin of the true CoP inside the polygon of the contacts that touch the
  floor (the FSR spheres, or the plate's corners) [m], after the first
  :data:`MARGIN_SETTLE_S` and up to a fall; ``cop_outside_longest_s``, the
  longest stretch with the CoP outside it [s]; ``success``: no fall and the
  CoP never outside for more than :data:`COP_OUTSIDE_LIMIT_S` (a foot
  rolling on an edge longer than that is tipping);
* ``zmp_margin_min_m`` (and ``zmp_margin_min_time_s``), the robot's view:
  the smallest distance of the measured ZMP inside the support polygon of
  the true soles' outline (see :func:`support_margin`) [m]; negative when it
  left the polygon.

Runs with a ``route:`` add the route's keys (:func:`route_metrics`):
``route_completed``, ``route_time_s``, ``cart_goal_position_error_m``,
``cart_goal_heading_error_deg``, ``cart_path_error_max_m`` and ``waypoints``.
Runs on a floor with ``obstacles`` add :func:`obstacle_metrics`:
``obstacle_clearance_min_m``, ``obstacle_contact`` (then ``success`` is
false), ``obstacle_contact_time_s`` and ``obstacle_contact_name``.
Straight multibody walks with the gait adapter (``adapt.enabled``) add
:func:`gait_metrics`: ``gait_changes``, ``step_length_final_m`` and
``overloaded_time_s``.
"""

import dataclasses as dc
import math

import numpy as np

from cartpush_drake.dynamics import zmp_offset
from cartpush_drake.evaluation.events import FAULT_WARNINGS, faults_detected
from cartpush_drake.gait import FootstepPlan
from cartpush_drake.reporting.outputs import json_safe
from cartpush_drake.robots.cart_realism import plant_c_rr
from cartpush_drake.robots.nao import (
    SOLE_HEEL_X,
    SOLE_INNER_Y,
    SOLE_TOE_X,
    convex_hull,
    sole_corners,
)
from cartpush_drake.routes import RoutePlan, cart_pose_at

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

#: The support-polygon margin ignores the first second (the settle) [s] and
#: averages the measured ZMP over this many control ticks (sensor noise).
MARGIN_SETTLE_S = 1.0
MARGIN_SMOOTH_TICKS = 5
#: A run whose true CoP is outside the contact polygon for longer than this is
#: not a success [s].
COP_OUTSIDE_LIMIT_S = 0.05
#: The CoP is outside the contact polygon below this margin [m] (the contact
#: points of a tilted sphere lie up to a fraction of a millimetre off its
#: site) and on its edge below :data:`COP_EDGE_M` [m].
COP_OUTSIDE_M = -1e-4
COP_EDGE_M = 1e-3
#: A detection later than this after an event (its ramp's end) is not
#: credited to it [s].
DETECTION_S = 4.0
#: A re-target of the controller later than this after an event (its ramp's
#: end) or a false detection is not explained by it [s] (the estimate is
#: refined for a few steps after a change).
ATTRIBUTION_S = 8.0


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


def polygon_margin(point, polygon: np.ndarray) -> float:
    """Signed distance of ``point`` (x, y) inside the convex, counter-clockwise
    ``polygon`` (n, 2) to its nearest edge line [m]: positive inside, negative
    outside (outside, a lower bound of the distance's magnitude)."""
    a = polygon
    b = np.roll(polygon, -1, axis=0)
    e = b - a
    n = np.stack([-e[:, 1], e[:, 0]], axis=1) / np.linalg.norm(e, axis=1)[:, None]
    return float(np.min(np.sum((np.asarray(point)[None, :] - a) * n, axis=1)))


def support_margin(t, zmp, feet, plan: FootstepPlan, t_end: float | None = None
                   ) -> tuple[float | None, float | None]:
    """The smallest margin of the measured ZMP inside the support polygon.

    The polygon is the stance sole in single support and the convex hull of
    both soles in double support (phases from the plan), at the soles' true
    positions ``feet`` (6, K: left then right sole origin, x y z) [m]; the ZMP
    (2, K) [m] is averaged over :data:`MARGIN_SMOOTH_TICKS` ticks, the first
    :data:`MARGIN_SETTLE_S` are skipped, and so is everything after
    ``t_end`` (a fall).

    Returns:
        ``(margin [m], time [s])`` of the minimum, or ``(None, None)``.
    """
    k = MARGIN_SMOOTH_TICKS
    kernel = np.ones(k) / k
    zx = np.convolve(zmp[0], kernel, mode="same")
    zy = np.convolve(zmp[1], kernel, mode="same")
    best, when = None, None
    for i in range(k, len(t) - k):
        ti = float(t[i])
        if ti < MARGIN_SETTLE_S or (t_end is not None and ti > t_end):
            continue
        phase, _ = plan.support_phase(ti)
        soles = [sole_corners(feet[0:3, i], "L")] if phase == "L" else \
            [sole_corners(feet[3:6, i], "R")] if phase == "R" else \
            [sole_corners(feet[0:3, i], "L"), sole_corners(feet[3:6, i], "R")]
        poly = convex_hull(np.concatenate(soles))
        m = polygon_margin((zx[i], zy[i]), poly)
        if best is None or m < best:
            best, when = m, ti
    return best, when


def cop_margin_metrics(t, margin, t_end: float | None = None) -> dict:
    """``cop_margin_min_m``, ``cop_margin_min_time_s``, ``cop_outside_longest_s``
    (the longest stretch below :data:`COP_OUTSIDE_M`), ``cop_edge_longest_s``
    and ``cop_edge_fraction`` (the longest stretch and the fraction of ticks
    below :data:`COP_EDGE_M`: a foot resting on an edge of its contacts) from
    the true CoP's margin series ``margin`` (K,) [m] at the ticks ``t`` (K,)
    [s], skipping the first :data:`MARGIN_SETTLE_S` and everything after
    ``t_end``."""
    t = np.asarray(t, dtype=float)
    margin = np.asarray(margin, dtype=float)
    keep = t >= MARGIN_SETTLE_S - 1e-9
    if t_end is not None:
        keep &= t <= t_end + 1e-9
    if not np.any(keep):
        return {"cop_margin_min_m": None, "cop_margin_min_time_s": None,
                "cop_outside_longest_s": None, "cop_edge_longest_s": None,
                "cop_edge_fraction": None}
    tk, mk = t[keep], margin[keep]
    i = int(np.argmin(mk))
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0

    def longest(flags) -> float:
        best = run = 0
        for f in flags:
            run = run + 1 if f else 0
            best = max(best, run)
        return best * dt

    return {"cop_margin_min_m": float(mk[i]), "cop_margin_min_time_s": float(tk[i]),
            "cop_outside_longest_s": longest(mk < COP_OUTSIDE_M),
            "cop_edge_longest_s": longest(mk < COP_EDGE_M),
            "cop_edge_fraction": float(np.mean(mk < COP_EDGE_M))}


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
    keys = [k for k in METRIC_KEYS if k in metrics] + [
        k for k in metrics if k not in METRIC_KEYS
    ]
    return {k: json_safe(metrics[k]) for k in keys}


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


def whole_steps_from(steps, t_start: float, n_steps: int) -> tuple[float, float]:
    """``[t_a, t_b)`` covering ``n_steps`` whole steps from the first step
    boundary at or after ``t_start`` [s] (the counterpart of :func:`step_window`,
    which ends at a time).

    Raises:
        ValueError: fewer than ``n_steps`` whole steps follow ``t_start``.
    """
    b = np.asarray(steps, dtype=float)
    i = int(np.searchsorted(b, t_start - 1e-9))
    if i + n_steps >= len(b):
        raise ValueError(f"not {n_steps} whole steps after t = {t_start} s")
    return float(b[i]), float(b[i + n_steps])


def support_points(plan: FootstepPlan, t: np.ndarray) -> np.ndarray:
    """The plan's support point (2, K) at the sample times ``t`` [m]."""
    S = np.empty((2, len(t)))
    for i, ti in enumerate(t):
        S[:, i] = plan.support_point(float(ti))
    return S


def local_zmp_deviation(zmp_measured, support_measured, zmp_plan, support_plan):
    """``(ZMP_meas − S_meas) − (ZMP_plan − S_plan)`` (2, K) [m].

    S is the support point (the plan's foot weights on the measured or the
    planned soles), so foot drift and slip cancel: the paper's local ZMP.
    """
    return (zmp_measured - support_measured) - (zmp_plan - support_plan)


def reduced_fall_time(t, zmp, plan: FootstepPlan) -> float | None:
    """First time the true ZMP (2, K) leaves the stance sole in single support [s].

    The reduced model cannot fall; a ZMP outside the support polygon is where
    a real robot would start to tip, so it is reported as a fall. The lateral
    test uses the sole's narrower inner half-width on both sides.
    """
    for i, ti in enumerate(t):
        phase, _ = plan.support_phase(float(ti))
        if phase == "D":
            continue
        foot = plan.feet_positions(float(ti))[phase]
        dx = zmp[0, i] - foot[0]
        dy = zmp[1, i] - foot[1]
        if not (SOLE_HEEL_X <= dx <= SOLE_TOE_X) or abs(dy) > SOLE_INNER_Y:
            return float(ti)
    return None


def run_metrics(scenario, plan: FootstepPlan, series: dict, *, trigger_time,
                fall_time, wall_time: float) -> dict:
    """The public metrics of a run from its series (see the module docstring
    and :mod:`cartpush_drake.simulation` for the series)."""
    t = series["t"]
    d = series["deviation"]
    first = scenario.load.first()
    windows = run_windows(plan.step_boundaries(), load_time=first.time,
                          trigger_time=trigger_time, t_end=float(t[-1]),
                          n_steps=scenario.estimator.window_steps)
    sim_time = float(t[-1])  # a multibody run that falls ends at the fall
    m = {
        "scenario": scenario.name,
        "model": scenario.model,
        "sim_time_s": sim_time,
        "wall_time_s": wall_time,
        "realtime_factor": sim_time / wall_time if wall_time > 0 else None,
        "fell": fall_time is not None,
        "fall_time_s": fall_time,
        "load_time_s": first.time,
        "trigger_time_s": trigger_time,
        "mass_true_kg": first.mass_kg,
        "mass_estimate_kg": float(series["mass_estimate"][-1]),
        "force_true_x_N": window_mean(t, series["force_true"][0], windows.final),
        "force_estimate_x_N": window_mean(t, series["force_estimate"][0], windows.final),
    }
    m.update(zmp_metrics(t, d, windows))
    if "deviation_robot_view" in series:
        m.update({f"robot_view_{k}": v for k, v in
                  zmp_metrics(t, series["deviation_robot_view"], windows).items()})
    m["zmp_return_time_s"] = zmp_return_time(
        t, d[0], plan.step_boundaries(), trigger_time=trigger_time,
        baseline=m["zmp_offset_x_before_m"])
    m_o = first.mass_kg
    if scenario.model == "reduced":
        r = scenario.reduced
        m["predicted_zmp_offset_x_m"] = -zmp_offset(
            m_o, r.friction_coefficient, r.robot_mass, r.com_height, r.lever_arm.height())
    else:
        p = scenario.preview
        mu = scenario.floor.c_rr()
        z_hand = float(np.mean(series["hand_height"]))
        m["predicted_zmp_offset_x_m"] = -zmp_offset(m_o, mu, p.robot_mass, p.com_height)
        m["hand_height_m"] = z_hand
        m["plant_c_rr"] = plant_c_rr(scenario)  # the simulated floor's (robot: robot.mu)
        m["predicted_zmp_offset_x_hand_m"] = -zmp_offset(
            m_o, mu, p.robot_mass, p.com_height, z_hand)
        m["zmp_margin_min_m"], m["zmp_margin_min_time_s"] = support_margin(
            t, series["zmp_measured"], series["feet"], plan, fall_time)
        if "cop_margin" in series:
            m.update(cop_margin_metrics(t, series["cop_margin"], fall_time))
            outside = m["cop_outside_longest_s"]
            m["success"] = (fall_time is None and outside is not None
                            and outside <= COP_OUTSIDE_LIMIT_S + 1e-9)
    m.update(event_metrics(scenario, plan, series))
    if not m["estimate_valid"]:  # a number, but not the load: kept apart
        m["mass_estimate_raw_kg"], m["mass_estimate_kg"] = m["mass_estimate_kg"], None
    m["faults_detected"] = faults_detected(series)
    for f in m["faults_detected"]:
        m["warnings"].append(FAULT_WARNINGS[f["kind"]].format(**f))
    return m


#: The local ZMP is "back" when every whole step's mean is within this of the
#: no-load offset [m].
RETURN_TOLERANCE = 3e-3


def _change_times(t, x) -> np.ndarray:
    """Sample times at which the series ``x`` changed value."""
    if x is None or len(x) < 2:
        return np.array([])
    idx = np.nonzero(np.abs(np.diff(x)) > 1e-9)[0]
    return t[idx + 1]


def _step_means(t, d, steps, t_from, t_to):
    """``[(start, end, mean)]`` of the whole steps inside ``[t_from, t_to)``."""
    out = []
    for a, b in zip(steps[:-1], steps[1:], strict=True):
        if a < t_from - 1e-9 or b > t_to + 1e-9 or b > t[-1] + 1e-9:
            continue
        sel = (t >= a - 1e-9) & (t < b - 1e-9)
        if np.any(sel):
            out.append((float(a), float(b), float(np.mean(d[sel]))))
    return out


def event_return_time(t, d_x, steps, t_event, t_next, baseline,
                      tol: float = RETURN_TOLERANCE) -> float | None:
    """Time from ``t_event`` until the local ZMP is back [s] (None: never).

    Back: the end of the first whole step after the event from which the mean
    of ``d_x`` over every whole step up to ``t_next`` (the next event, or the
    end) is within ``tol`` of ``baseline`` (the no-load offset).
    """
    if baseline is None:
        return None
    means = _step_means(t, d_x, steps, t_event, t_next)
    for k in range(len(means)):
        if all(abs(m - baseline) < tol for _, _, m in means[k:]):
            return means[k][1] - t_event
    return None


def baseline_end(scenario, plan: FootstepPlan) -> float:
    """When the estimator's empty-cart baseline is complete without a
    calibration [s]: the end of its first window (``windows``) or of its first
    whole step (``changes``)."""
    e = scenario.estimator
    b = plan.step_boundaries()
    n = e.window_steps if e.mode == "windows" else 1
    k = min(e.skip_steps + n, len(b) - 1)
    return float(b[k])


def _no_load_offset(scenario, plan, t, d, events, n):
    """The no-load local ZMP offset x: the mean of ``d`` over the whole steps
    before the first event, else the calibration file's [m] (None)."""
    no_load = None
    if events:
        no_load = _finite_or_none(window_mean(t, d, step_window(plan.step_boundaries(),
                                                                events[0].time, n)))
    if no_load is None and scenario.estimator.calibration_file:
        from cartpush_drake.calibration import read_calibration

        no_load = read_calibration(scenario.estimator.calibration_file).zmp_offset_x_m
    return no_load


def _tick(t, c) -> int:
    """Index of the sample at time ``c`` (a change time taken from ``t``)."""
    return int(np.clip(np.searchsorted(t, c - 1e-9), 0, len(t) - 1))


def event_metrics(scenario, plan: FootstepPlan, series: dict) -> dict:
    """``events`` (one entry per load event), ``false_triggers``,
    ``estimate_valid`` and ``warnings`` of a run (see the README).

    A detection (a change the estimator counted) is credited to the latest
    event before it when it comes within :data:`DETECTION_S` of that event's
    end and moves the estimate the event's way; every other detection, one of
    the wrong sign, and a re-target of the controller (``target_mass``
    changed) that no event or counted detection explains within
    :data:`ATTRIBUTION_S` is a false trigger (windows mode has no detections:
    its re-targets are judged alone)."""
    events = scenario.load.schedule()
    t, d = series["t"], series["deviation"][0]
    d_robot = series.get("deviation_robot_view")
    d_robot = None if d_robot is None else d_robot[0]
    steps = plan.step_boundaries()
    n = scenario.estimator.window_steps
    est = np.asarray(series["mass_estimate"], dtype=float)
    changes = _change_times(t, series.get("change_count"))
    retargets = _change_times(t, series.get("target_mass"))
    published = _change_times(t, series.get("estimate_count"))
    calibrated = bool(scenario.estimator.calibration_file)
    warnings = []
    valid = True
    if events and not calibrated and events[0].time < baseline_end(scenario, plan) - 1e-9:
        valid = False
        warnings.append(
            f"the load at {events[0].time:g} s arrives before the estimator's empty-cart "
            f"baseline is complete ({baseline_end(scenario, plan):g} s) and there is no "
            "calibration file: its mass estimate is not valid")
    if calibrated:
        from cartpush_drake.calibration import read_calibration

        cal_seed = read_calibration(scenario.estimator.calibration_file).random_seed
        if cal_seed is not None and int(cal_seed) == int(scenario.random_seed):
            warnings.append(
                f"the calibration file was made with this run's random_seed ({cal_seed}): "
                "the run sees the calibration's own sensor noise (not a held-out run)")
    limit = scenario.estimator.max_mass_kg
    for e in events:
        if e.mass_kg > limit + 1e-9:
            warnings.append(
                f"the load of {e.mass_kg:g} kg at {e.time:g} s is beyond the gain table "
                f"and the estimator's range ({limit:g} kg): the controller compensates "
                f"for {limit:g} kg only")
    no_load = _no_load_offset(scenario, plan, t, d, events, n)
    no_load_robot = (None if d_robot is None
                     else _no_load_offset(scenario, plan, t, d_robot, events, n))
    out, attributed, wrong_sign, windows = [], set(), [], []
    t_end = float(t[-1])
    for i, e in enumerate(events):
        t_next = events[i + 1].time if i + 1 < len(events) else t_end + 1e-6
        settled = e.time + e.ramp
        prev_end = events[i - 1].time + events[i - 1].ramp if i else 0.0
        before = step_window(steps, e.time, n, t_min=prev_end)
        after = step_window(steps, min(t_next, t_end), n, t_min=settled)
        k_est = int(np.searchsorted(t, t_next - 1e-9)) - 1
        sign = np.sign(e.mass_kg - (events[i - 1].mass_kg if i else 0.0))
        det = None
        for c in changes:
            if not e.time < c <= min(t_next, settled + DETECTION_S) + 1e-9:
                continue
            k = _tick(t, c)
            moved = np.sign(est[k] - (est[k - 1] if k else 0.0))
            if moved == 0 or sign == 0 or moved == sign:
                det = float(c)
                break
            wrong_sign.append(float(c))
        if det is not None:
            attributed.add(det)
        windows.append((e.time, min(t_next, settled + ATTRIBUTION_S)))
        trig = [c for c in retargets if e.time < c <= t_next + 1e-9]
        pub = [c for c in published if e.time < c <= t_next + 1e-9]
        sel = (t >= e.time - 1e-9) & (t < t_next - 1e-9)
        dev = (np.abs(d[sel] - no_load) if no_load is not None and np.any(sel)
               else np.array([]))
        entry = {
            "time_s": e.time, "mass_kg": e.mass_kg,
            "estimate_kg": float(est[k_est]) if k_est >= 0 else None,
            "first_estimate_kg": float(est[_tick(t, pub[0])]) if pub else None,
            "first_estimate_time_s": float(pub[0]) if pub else None,
            "detection_time_s": det,
            "trigger_time_s": float(trig[0]) if trig else None,
            "zmp_offset_x_before_m": _finite_or_none(window_mean(t, d, before)),
            "zmp_offset_x_after_m": _finite_or_none(window_mean(t, d, after)),
            "return_time_s": event_return_time(t, d, steps, e.time, t_next, no_load),
            "deviation_peak_m": float(np.max(dev)) if len(dev) else None,
            "deviation_p95_m": float(np.percentile(dev, 95)) if len(dev) else None,
        }
        if d_robot is not None:
            entry["robot_view_return_time_s"] = event_return_time(
                t, d_robot, steps, e.time, t_next, no_load_robot)
        out.append(entry)
    false = [float(c) for c in changes if float(c) not in attributed]
    for c in retargets:  # re-targets that no event and no counted detection explain
        explained = any(a < c <= b + 1e-9 for a, b in windows) or any(
            f < c <= f + ATTRIBUTION_S for f in false)
        if not explained:
            false.append(float(c))
    false = sorted(set(false))
    return {"events": out, "false_triggers": len(false),
            "false_trigger_times_s": false, "wrong_sign_detection_times_s": wrong_sign,
            "no_load_zmp_offset_x_m": no_load,
            "robot_view_no_load_zmp_offset_x_m": no_load_robot,
            "estimate_valid": valid, "warnings": warnings}


def foot_slip_per_stance(t: np.ndarray, feet: np.ndarray, plan: FootstepPlan,
                         settle: float = 0.05) -> np.ndarray:
    """Largest horizontal sole displacement within each stance phase [m].

    ``feet`` (6, K) are the measured soles [p_L; p_R]. A stance of a foot runs
    from its landing (+ ``settle`` s) to its next lift (the plan's times); the
    displacement is taken from the stance's first sample. Returns one value
    per stance with samples.
    """
    out = []
    for k, side in enumerate("LR"):
        steps = [fs for fs in plan.footsteps if fs.side == side]
        starts = [0.0] + [fs.t_land + settle for fs in steps]
        ends = [fs.t_lift for fs in steps] + [math.inf]
        for a, b in zip(starts, ends, strict=True):
            m = (t >= a) & (t < b)
            if m.sum() < 2:
                continue
            p = feet[3 * k:3 * k + 2, m]
            out.append(float(np.max(np.linalg.norm(p - p[:, :1], axis=0))))
    return np.asarray(out)


def walked_distance(t: np.ndarray, feet: np.ndarray, plan: FootstepPlan) -> float:
    """The distance the mid-feet point walked [m]: its x displacement on a
    straight walk; on a route's plan the length of its polyline through the
    samples at the plan's step boundaries (both feet down) and the last sample.

    Args:
        t: sample times (K,) [s].
        feet: both soles' positions (6, K) [m] (``feet`` of the series).
        plan: the plan that was walked.
    """
    mid = 0.5 * (feet[0:2] + feet[3:5])
    if not plan.is_route:
        return float(mid[0, -1] - mid[0, 0])
    bounds = plan.step_boundaries()
    k = np.unique(np.concatenate([[0], np.searchsorted(t, bounds[bounds <= t[-1]]),
                                  [len(t) - 1]]))
    k = k[k < len(t)]
    return float(np.sum(np.hypot(np.diff(mid[0, k]), np.diff(mid[1, k]))))


def walk_summary(result) -> dict:
    """Distance, tilt, slip and CoM tracking of a multibody run (plain floats);
    ``walked_m`` by :func:`walked_distance`."""
    s, plan = result.series, result.plan
    feet = s["feet"]
    slip = foot_slip_per_stance(s["t"], feet, plan)
    com_err = s["com_true"][:2] - s["com_plan"][[0, 3]]
    m = result.metrics
    return {
        "fell": bool(m["fell"]),
        "fall_time_s": m["fall_time_s"],
        "sim_time_s": m["sim_time_s"],
        "walked_m": walked_distance(s["t"], feet, plan),
        "torso_tilt_max_deg": float(np.max(s["torso_tilt_deg"])),
        "slip_max_per_stance_m": float(slip.max()) if len(slip) else 0.0,
        "com_tracking_rms_m": [float(v) for v in np.sqrt(np.mean(com_err**2, axis=1))],
        "realtime_factor": m["realtime_factor"],
    }


# ---- the route: goals reached, final error, path error ------------------------
# How well the cart followed its route (world frame as in
# cartpush_drake.routes): the cart frame C's logged pose (x, y, yaw) against
# the planned goals (CartPath.arrivals) and the planned path of C. A goal
# counts as reached at the first sample, after the previous goal was
# reached, where C is within REACH_POSITION_M of its position and
# REACH_HEADING_DEG of its heading.

#: A goal is reached within this distance [m] and heading [deg] of it.
REACH_POSITION_M = 0.05
REACH_HEADING_DEG = 3.0
#: Resolution of the planned path's samples for the path error [m].
_PATH_STEP_M = 1e-3


def _heading_error_deg(yaw, goal_yaw) -> np.ndarray:
    d = (np.asarray(yaw, dtype=float) - goal_yaw + math.pi) % (2.0 * math.pi) - math.pi
    return np.degrees(np.abs(d))


def path_distance(path, xy: np.ndarray) -> np.ndarray:
    """The distance [m] of each point ``xy`` (2, K) from the planned path of C
    (sampled every millimetre of arc length, so to within 0.5 mm)."""
    n = max(2, int(math.ceil(path.length / _PATH_STEP_M)) + 1)
    pts = np.array([cart_pose_at(path, s)[:2] for s in np.linspace(0.0, path.length, n)])
    out = np.empty(xy.shape[1])
    for k0 in range(0, xy.shape[1], 512):
        chunk = xy[:, k0:k0 + 512].T
        d = np.linalg.norm(chunk[:, None, :] - pts[None, :, :], axis=-1)
        out[k0:k0 + 512] = d.min(axis=1)
    return out


def gait_metrics(t: np.ndarray, step_length: np.ndarray, overloaded: np.ndarray,
                 nominal_step: float, uncovered: str | None = None) -> tuple[dict, list]:
    """The gait adapter's record and its warnings: ``gait_changes`` (each change of the
    commanded step length: ``time_s``, ``step_length_m``), ``step_length_final_m``
    (the nominal one when never changed), ``overloaded_time_s`` (when the load
    was found beyond every gait, None: never); the warnings say that stop, or
    why the map does not cover the walk."""
    cmd = np.asarray(step_length, dtype=float).reshape(-1)
    over = np.asarray(overloaded, dtype=float).reshape(-1)
    changes, last = [], float(nominal_step)
    for k, v in enumerate(cmd):
        if math.isfinite(v) and abs(v - last) > 1e-12:
            changes.append({"time_s": float(t[k]), "step_length_m": float(v)})
            last = float(v)
    hit = np.nonzero(over > 0.5)[0]
    t_over = float(t[hit[0]]) if len(hit) else None
    warnings = []
    if t_over is not None:
        warnings.append(f"the estimated load at {t_over:g} s is beyond every gait of the "
                        "feasibility map: the robot stopped with the cart (stepping in place)")
    if uncovered:
        warnings.append(f"the gait was not adapted to the load: {uncovered}")
    return {"gait_changes": changes, "step_length_final_m": last,
            "overloaded_time_s": t_over}, warnings


def route_metrics(t: np.ndarray, cart_pose: np.ndarray, route: RoutePlan) -> dict:
    """The route's metrics of a run.

    Args:
        t: the sample times [s] (K,).
        cart_pose: C's logged pose (3, K) [m, m, rad].
        route: the planned route (``FootstepPlanner.route_plan``).

    Returns:
        ``route_completed`` (every goal reached, in order), ``route_time_s``
        (when the last was reached, None if not), ``cart_goal_position_error_m``
        and ``cart_goal_heading_error_deg`` (C against the last goal at the
        end of the run), ``cart_path_error_max_m`` (C's largest distance from
        the planned path of C), ``waypoints`` (per goal: ``reached_time_s``
        or None, and the position [m] and heading [deg] errors at the time it
        was reached, else at C's closest approach).
    """
    t = np.asarray(t, dtype=float)
    pose = np.asarray(cart_pose, dtype=float)
    xy = pose[0:2]
    goals, k_from, reached_all = [], 0, True
    for arrival in route.path.arrivals:
        gx, gy, gyaw = arrival.pose
        dist = np.hypot(xy[0] - gx, xy[1] - gy)
        head = _heading_error_deg(pose[2], gyaw)
        ok = np.nonzero((dist[k_from:] <= REACH_POSITION_M)
                        & (head[k_from:] <= REACH_HEADING_DEG))[0]
        if len(ok) and reached_all:
            k = k_from + int(ok[0])
            k_from = k
            reached = float(t[k])
        else:
            k = int(np.argmin(dist))
            reached, reached_all = None, False
        goals.append({"reached_time_s": reached, "position_error_m": float(dist[k]),
                      "heading_error_deg": float(head[k])})
    last = route.path.arrivals[-1].pose if route.path.arrivals else None
    metrics = {
        "route_completed": bool(reached_all and goals),
        "route_time_s": goals[-1]["reached_time_s"] if goals and reached_all else None,
        "cart_path_error_max_m": float(path_distance(route.path, xy).max()),
        "waypoints": goals,
    }
    if last is not None:
        metrics["cart_goal_position_error_m"] = float(
            math.hypot(xy[0, -1] - last[0], xy[1, -1] - last[1]))
        metrics["cart_goal_heading_error_deg"] = float(_heading_error_deg(pose[2, -1],
                                                                          last[2]))
    return metrics


#: Obstacle metrics: the outlines' sample spacing [m] and the time step of the
#: samples [s].
OBSTACLE_SPACING_M = 0.01
OBSTACLE_DT_S = 0.05


def _rect_outline(x0: float, x1: float, y0: float, y1: float, ds: float) -> np.ndarray:
    """Points (M, 2) every ``ds`` [m] along a rectangle's edges."""
    nx = max(2, int(math.ceil((x1 - x0) / ds)) + 1)
    ny = max(2, int(math.ceil((y1 - y0) / ds)) + 1)
    xs, ys = np.linspace(x0, x1, nx), np.linspace(y0, y1, ny)
    return np.concatenate([np.c_[xs, np.full(nx, y0)], np.c_[xs, np.full(nx, y1)],
                           np.c_[np.full(ny, x0), ys], np.c_[np.full(ny, x1), ys]])


def obstacle_metrics(t, cart_pose, feet, obstacles, *, table, robot) -> dict:
    """The footprint's distance to the floor's obstacles over a run.

    The footprint is the cart's table outline (``table``: length, width [m]
    about the cart frame C) at C's true pose and the robot's box (``robot``:
    back, front, half width [m] about the true mid-feet point, along C's
    heading: the soles, the body and the arms up to the handle) at the true
    soles, both sampled every :data:`OBSTACLE_SPACING_M` along their edges,
    every :data:`OBSTACLE_DT_S` of the run.

    Args:
        t: the sample times [s] (K,).
        cart_pose: C's logged pose (3, K) [m, m, rad].
        feet: the true soles (6, K): left then right x, y, z [m].
        obstacles: :class:`~cartpush_drake.robots.floor.FloorObstacle` list.
        table, robot: the outlines (see above) [m].

    Returns:
        ``obstacle_clearance_min_m``: the smallest distance of a footprint
        point to an obstacle [m] (negative: the depth inside one);
        ``obstacle_contact``: whether a point was ever inside one;
        ``obstacle_contact_time_s`` and ``obstacle_contact_name``: the first
        (None without contact).
    """
    t = np.asarray(t, dtype=float)
    pose, feet = np.asarray(cart_pose, dtype=float), np.asarray(feet, dtype=float)
    lx, ly = float(table[0]), float(table[1])
    back, front, hy = (float(v) for v in robot)
    table_pts = _rect_outline(-lx / 2, lx / 2, -ly / 2, ly / 2, OBSTACLE_SPACING_M)
    robot_pts = _rect_outline(-back, front, -hy, hy, OBSTACLE_SPACING_M)
    stride = max(1, int(round(OBSTACLE_DT_S / max(float(np.median(np.diff(t))), 1e-9))))
    best, first, name = math.inf, None, None
    for k in range(0, len(t), stride):
        x, y, yaw = pose[:, k]
        c, s = math.cos(yaw), math.sin(yaw)
        mx, my = 0.5 * (feet[0, k] + feet[3, k]), 0.5 * (feet[1, k] + feet[4, k])
        pts = np.concatenate([
            np.c_[x + c * table_pts[:, 0] - s * table_pts[:, 1],
                  y + s * table_pts[:, 0] + c * table_pts[:, 1]],
            np.c_[mx + c * robot_pts[:, 0] - s * robot_pts[:, 1],
                  my + s * robot_pts[:, 0] + c * robot_pts[:, 1]]])
        for o in obstacles:
            px, py = pts[:, 0], pts[:, 1]
            dx = np.maximum(np.maximum(o.x_min - px, px - o.x_max), 0.0)
            dy = np.maximum(np.maximum(o.y_min - py, py - o.y_max), 0.0)
            depth = np.minimum.reduce([px - o.x_min, o.x_max - px, py - o.y_min, o.y_max - py])
            d = np.where(depth > 0.0, -depth, np.hypot(dx, dy))
            dmin = float(d.min())
            best = min(best, dmin)
            if dmin < 0.0 and first is None:
                first, name = float(t[k]), o.name
    return {"obstacle_clearance_min_m": None if math.isinf(best) else best,
            "obstacle_contact": first is not None,
            "obstacle_contact_time_s": first, "obstacle_contact_name": name}
