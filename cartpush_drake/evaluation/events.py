"""Events of a run, told from its logs: the sensor faults found and an overload.

* **Sensor faults** (``faults_detected``): read from the logs of the
  estimation side's detectors, the FSR fault detector's exclusions
  (``fsr_faults``) and the sensor-health monitor's stale frames and gyro flag
  (``sensor_stale``, ``gyro_fault``; see
  :mod:`cartpush_drake.systems.fsr_fault_detector` and
  :mod:`cartpush_drake.systems.sensor_health`).
* **Overload** (``cart_stalled``): a load the robot cannot push, told from the
  cart's own motion against the plan's (:func:`cart_progress`).
"""

from __future__ import annotations

import numpy as np

from cartpush_drake.gait import FootstepPlan
from cartpush_drake.robots.nao import FSR_NAMES

#: The warning line of each kind of ``faults_detected`` entry.
FAULT_WARNINGS = {
    "implausible": "FSR {sensor} judged faulty and excluded at {time_s:g} s"
                   " (its force reconstructed from the weight balance)",
    "stale": "{sensor} frames stale (a dropout) from {time_s:g} s for {duration_s:g} s"
             " (left out of the estimate)",
    "drift": "gyrometer judged drifting at {time_s:g} s (its rate against the IMU's"
             " orientation)",
}


def faults_detected(series: dict) -> list[dict]:
    """``[{sensor, kind, time_s, ...}]`` in time order, empty without the
    detectors: each FSR the FSR fault detector excluded (the ``fsr_faults``
    series, 8 rows in ``nao.FSR_NAMES`` order; ``kind`` ``implausible``), each
    burst of stale FSR or IMU frames (``kind`` ``stale``, with ``duration_s``)
    and a drifting gyrometer (``kind`` ``drift``) found by the sensor-health
    monitor (``sensor_stale``, ``gyro_fault``; see
    :func:`health_events`)."""
    x, t = series.get("fsr_faults"), series["t"]
    if len(t) == 0:
        return []
    out = [] if x is None else [
        {"sensor": FSR_NAMES[k], "kind": "implausible", "time_s": float(t[np.argmax(row > 0.5)])}
        for k, row in enumerate(np.atleast_2d(x)) if np.any(row > 0.5)]
    out += health_events(t, series.get("sensor_stale"), series.get("gyro_fault"))
    return sorted(out, key=lambda f: f["time_s"])


def health_events(t: np.ndarray, stale: np.ndarray | None, gyro: np.ndarray | None,
                  period: float = 0.01) -> list[dict]:
    """The monitor's findings from its logs at times ``t`` [s]: one
    ``{sensor, kind, time_s, duration_s}`` per burst of stale ticks (``stale``:
    (2, K); ``sensor`` ``fsr`` or ``imu``, ``kind`` ``stale``, ``time_s`` its
    first stale tick, ``duration_s`` its ticks times ``period``) and one
    ``{sensor: imu_gyro, kind: drift, time_s}`` when the gyro was flagged
    (``gyro``: (1, K))."""
    out = []
    if stale is not None:
        for name, row in zip(("fsr", "imu"), np.atleast_2d(stale), strict=True):
            on = np.concatenate([[0], (row > 0.5).astype(int), [0]])
            starts, ends = np.nonzero(np.diff(on) == 1)[0], np.nonzero(np.diff(on) == -1)[0]
            out += [{"sensor": name, "kind": "stale", "time_s": float(t[a]),
                     "duration_s": round(float(b - a) * period, 6)}
                    for a, b in zip(starts, ends, strict=True)]
    if gyro is not None and np.any(np.atleast_2d(gyro)[0] > 0.5):
        out.append({"sensor": "imu_gyro", "kind": "drift",
                    "time_s": float(t[np.argmax(np.atleast_2d(gyro)[0] > 0.5)])})
    return out


#: The cart "does not move" when, after the load, it rolls less than this
#: share of the distance the plan walks over the same time ...
STALL_SHARE = 0.5
#: ... judged over at least this long a time [s], from this long after the
#: load on (the load's own arrival jolts the cart) [s].
STALL_MIN_WINDOW_S = 1.0
STALL_SETTLE_S = 0.5


def cart_progress(t: np.ndarray, cart_x: np.ndarray, plan: FootstepPlan,
                  t_from: float) -> dict:
    """How far the cart rolled from ``t_from`` + :data:`STALL_SETTLE_S` to the
    end of the run (or the fall) against how far the plan walks in that time (the mean of the two
    planned feet's x) [m], and whether it stalled (``cart_stalled``: it rolled
    less than :data:`STALL_SHARE` of the plan over at least
    :data:`STALL_MIN_WINDOW_S`; None when the window is shorter).

    ``cart_x`` is the cart's true position (ground truth, for evaluation only).
    """
    t = np.asarray(t, float)
    t_from = t_from + STALL_SETTLE_S
    sel = t >= t_from
    if not np.any(sel) or t[-1] - t_from < STALL_MIN_WINDOW_S:
        return {"cart_distance_after_load_m": None, "planned_distance_after_load_m": None,
                "cart_stalled": None}
    i0 = int(np.argmax(sel))

    def walk(ti):
        f = plan.feet_positions(float(ti))
        return 0.5 * (f["L"][0] + f["R"][0])

    cart = float(cart_x[-1] - cart_x[i0])
    planned = float(walk(t[-1]) - walk(t[i0]))
    stalled = bool(planned > 0.0 and cart < STALL_SHARE * planned)
    return {"cart_distance_after_load_m": cart, "planned_distance_after_load_m": planned,
            "cart_stalled": stalled}
