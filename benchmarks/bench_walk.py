"""Long multibody walks: distance, tilt, slip, the load's ZMP shift, compensation, RTF.

Not run by pytest. Prints one JSON object (per case: the walk summary and the
load-shift figures) to stdout. Cases run two at a time (2-core machine), so
the realtime factors are those of two parallel runs.

    .venv/bin/python benchmarks/bench_walk.py            # all cases
    .venv/bin/python benchmarks/bench_walk.py walk30_5kg shove

Statistics (``cartpush_drake.multibody``): the local ZMP deviation
``(ZMP_meas − S_meas) − (ZMP_plan − S_plan)`` (S the support point with the
plan's foot weights; the measured soles for S_meas) averaged over 4 whole
steps before the load and over 4 whole steps starting 1.5 s after it; the
prediction is ``−mu m z_hand / M_c`` with the nominal hand height.
"""

from __future__ import annotations

import dataclasses as dc
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

MU, MC, ZC = 0.07, 5.305, 0.26
STEP0 = 1.65  # first step boundary of the default plan [s]
LOAD_T = STEP0 + 8 * 0.75  # 7.65 s: a step boundary


def _case(name: str) -> dict:
    base = dict(duration=30.0, load=0.0, load_time=LOAD_T, fdc=2e-4, dt=0.002,
                shoulder_pitch=0.95, zmp_off=0.015, step=0.03, trigger="none",
                trigger_time=LOAD_T + 5.0, shove=None, estimator=False,
                handle_offset=-0.20, lever="hand", hands_follow=True)
    cases = {
        "walk30_empty": dict(),
        "walk30_5kg": dict(load=5.0),
        "walk30_5kg_nofdc": dict(load=5.0, fdc=0.0),
        "walk30_5kg_comp": dict(load=5.0, trigger="time"),
        "walk30_5kg_comp_est": dict(load=5.0, trigger="time", estimator=True),
        "walk40_8kg_comp": dict(duration=40.0, load=8.0, trigger="time",
                                trigger_time=LOAD_T,
                                shoulder_pitch=1.2, zmp_off=0.030, step=0.02),
        "walk40_8kg": dict(duration=40.0, load=8.0, shoulder_pitch=1.2,
                           zmp_off=0.030, step=0.02),
        "walk30_5kg_hands_low": dict(load=5.0, shoulder_pitch=1.3,
                                     handle_offset=-0.28),
        "walk30_5kg_hands_low_comp_zc": dict(load=5.0, shoulder_pitch=1.3,
                                             handle_offset=-0.28, trigger="time",
                                             lever="zc"),
        "walk30_5kg_no_hand_track": dict(load=5.0, hands_follow=False),
        "walk20_5kg_dt1ms": dict(duration=20.0, load=5.0, dt=0.001),
        "walk20_5kg_dt2ms": dict(duration=20.0, load=5.0, dt=0.002),
        "shove": dict(duration=8.0, shove=(4.0, 0.1, (0.0, 40.0))),
    }
    base.update(cases[name])
    return base


def run_case(name: str) -> dict:
    from cartpush_drake.gait import WalkConfig
    from cartpush_drake.multibody import (
        MultibodyConfig,
        build_multibody_diagram,
        local_zmp_deviation,
        mean_local_zmp_offset,
        observer_estimator_factory,
        run_multibody,
        step_window,
        walk_summary,
    )
    from cartpush_drake.preview import PreviewConfig
    from cartpush_drake.systems.force_observer import ForceObserverConfig
    from cartpush_drake.systems.gain_scheduler import SchedulerConfig
    from cartpush_drake.systems.mass_estimator import MassEstimatorConfig

    c = _case(name)
    walk = WalkConfig(step_length=c["step"], zmp_forward_offset=c["zmp_off"])
    mb = MultibodyConfig(time_step=c["dt"], fdc_gain=c["fdc"],
                         shoulder_pitch=c["shoulder_pitch"],
                         hands_follow_com=c["hands_follow"])
    if c["shove"] is not None:
        t0, dur, f = c["shove"]
        mb = dc.replace(mb, shove_time=t0, shove_duration=dur, shove_force=list(f))
    from cartpush_drake.multibody import nominal_hand_points

    p_l, p_r = nominal_hand_points(mb)
    z_hand = float(0.5 * (p_l[2] + p_r[2]) + mb.torso_height)
    preview = PreviewConfig(lever_arm=z_hand if c["lever"] == "hand" else 0.0)
    est = c["estimator"]
    sched = SchedulerConfig(trigger=c["trigger"], trigger_time=c["trigger_time"],
                            mass_source="estimate" if est else "given",
                            given_mass_kg=c["load"])
    factory = None
    if est:
        from cartpush_drake.gait import FootstepPlan

        plan = FootstepPlan(walk, c["duration"])
        factory = observer_estimator_factory(ForceObserverConfig(),
                                             MassEstimatorConfig(),
                                             plan.step_boundaries())
    from cartpush_drake.cart import CartConfig

    cart = CartConfig(handle_offset_x=c["handle_offset"])
    diagram, h = build_multibody_diagram(walk, preview, sched, mb, cart,
                                         duration=c["duration"],
                                         estimator_factory=factory)
    run = run_multibody(diagram, h, duration=c["duration"], load_mass_kg=c["load"],
                        load_time=c["load_time"] if c["load"] > 0 else math.inf)
    out = {"case": name, "settings": {k: v for k, v in c.items()}}
    out.update(walk_summary(run, h.plan))
    out["hand_height_m"] = h.hand_height
    log = run.log
    if run.fell or c["load"] <= 0 and c["shove"] is not None:
        return out
    b = h.plan.step_boundaries()
    i = int(np.searchsorted(b, c["load_time"] + 1e-9)) - 1
    before = (float(b[i - 4]), float(b[i]))
    after = step_window(h.plan, c["load_time"] + 1.5, 4)
    off_b = mean_local_zmp_offset(log, *before)
    off_a = mean_local_zmp_offset(log, *after)
    t = log["t"]

    def mean_in(key, w, col=None):
        m = (t >= w[0] - 1e-9) & (t < w[1] - 1e-9)
        v = log[key][m]
        return float((v[:, col] if col is not None else v).mean())

    out.update(
        window_before_s=before, window_after_s=after,
        zmp_offset_before_m=off_b.tolist(), zmp_offset_loaded_m=off_a.tolist(),
        shift_x_m=float(off_a[0] - off_b[0]), shift_y_m=float(off_a[1] - off_b[1]),
        predicted_zmp_offset_x_hand_m=-MU * c["load"] * z_hand / MC,
        predicted_zmp_offset_x_zc_m=-MU * c["load"] * ZC / MC,
        push_before_N=mean_in("push_true", before, 0),
        push_loaded_N=mean_in("push_true", after, 0),
        fsr_total_before_N=mean_in("fsr_total", before),
        fsr_total_loaded_N=mean_in("fsr_total", after),
    )
    if c["load"] > 0:
        pred = out["predicted_zmp_offset_x_hand_m"]
        if c["trigger"] == "none" or c["trigger_time"] > after[1]:
            out["shift_ratio_to_prediction"] = out["shift_x_m"] / pred
    if c["trigger"] != "none":
        trig = c["trigger_time"]
        if est and "mass_estimate" in log:
            out["mass_estimate_kg"] = float(log["mass_estimate"][-1])
            out["scheduled_mass_kg"] = float(log["scheduled_mass"][-1])
        final = step_window(h.plan, c["duration"] - 4 * 0.75 - 2.0, 4)
        off_f = mean_local_zmp_offset(log, *final)
        out["zmp_offset_final_m"] = off_f.tolist()
        out["final_minus_noload_x_m"] = float(off_f[0] - off_b[0])
        from cartpush_drake.metrics import zmp_return_time

        ret = zmp_return_time(t, local_zmp_deviation(log)[:, 0],
                              b[b <= c["duration"] - 2.0], trigger_time=trig,
                              baseline=float(off_b[0]))
        out["zmp_return_time_s"] = ret
    return out


def main(argv: list[str]) -> None:
    names = argv or ["walk30_empty", "walk30_5kg", "walk30_5kg_nofdc",
                     "walk30_5kg_comp", "walk30_5kg_comp_est", "walk40_8kg_comp",
                     "walk40_8kg", "walk30_5kg_hands_low",
                     "walk30_5kg_hands_low_comp_zc", "walk30_5kg_no_hand_track",
                     "walk20_5kg_dt1ms", "walk20_5kg_dt2ms", "shove"]
    with ProcessPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(run_case, names))
    out = {r["case"]: r for r in results}
    if "walk20_5kg_dt1ms" in out and "walk20_5kg_dt2ms" in out:
        a, b = out["walk20_5kg_dt1ms"], out["walk20_5kg_dt2ms"]
        keys = ("shift_x_m", "push_loaded_N", "walked_m", "zmp_offset_before_m")
        rel = {}
        for k in keys:
            va, vb = np.ravel(a[k])[0], np.ravel(b[k])[0]
            rel[k] = float(abs(vb - va) / max(abs(va), 1e-12))
        out["dt_2ms_vs_1ms_relative_change"] = rel
        out["rtf_1ms"] = a["realtime_factor"]
        out["rtf_2ms"] = b["realtime_factor"]
    print(json.dumps(out, indent=1, default=float))


if __name__ == "__main__":
    main(sys.argv[1:])
