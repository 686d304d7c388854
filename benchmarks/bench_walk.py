"""Long multibody walks: distance, tilt, slip, the load's ZMP shift, compensation, RTF.

Not run by pytest. Prints one JSON object (per case: the walk summary and the
load-shift figures) to stdout. Cases run two at a time (2-core machine), so
the realtime factors are those of two parallel runs.

    .venv/bin/python benchmarks/bench_walk.py            # all cases
    .venv/bin/python benchmarks/bench_walk.py walk30_5kg shove

Statistics (``cartpush_drake.evaluation.metrics``): the local ZMP deviation
``(ZMP_meas − S_meas) − (ZMP_plan − S_plan)`` (S the support point with the
plan's foot weights; the measured soles for S_meas) averaged over 4 whole
steps before the load and over 4 whole steps starting 1.5 s after it; the
prediction is ``−mu m z_hand / M_c`` with the nominal hand height.
"""

from __future__ import annotations

import json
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


def case_scenario(name: str):
    """The scenario of one case (a multibody scenario with the case's settings)."""
    from cartpush_drake.dynamics import LeverArmConfig
    from cartpush_drake.scenario import parse_scenario

    c = _case(name)
    s = parse_scenario("profile: paper\nsensors: {preset: ideal}\n"
                       "walk: {step_length: 0.04, zmp_forward_offset: 0.0}", name)
    s.duration = c["duration"]
    s.walk.step_length, s.walk.zmp_forward_offset = c["step"], c["zmp_off"]
    mb = s.multibody
    mb.plant.time_step, mb.fdc_gain = c["dt"], c["fdc"]
    mb.shoulder_pitch, mb.hands_follow_com = c["shoulder_pitch"], c["hands_follow"]
    if c["shove"] is not None:
        mb.shove_time, mb.shove_duration, f = c["shove"]
        mb.shove_force = list(f)
    s.preview.lever_arm = LeverArmConfig("hand_height" if c["lever"] == "hand"
                                         else "com_height")
    s.scheduler.trigger, s.scheduler.trigger_time = c["trigger"], c["trigger_time"]
    s.scheduler.mass_source = "estimate" if c["estimator"] else "given"
    s.scheduler.given_mass_kg = c["load"]
    s.cart.handle_offset_x = c["handle_offset"]
    s.load.mass_kg, s.load.time = c["load"], c["load_time"]
    s.validate()
    return s


def run_case(name: str) -> dict:
    from cartpush_drake.evaluation.metrics import walk_summary, whole_steps_from, window_mean
    from cartpush_drake.simulation import simulate

    c = _case(name)
    r = simulate(case_scenario(name))
    out = {"case": name, "settings": dict(c)}
    out.update(walk_summary(r))
    s, m = r.series, r.metrics
    z_hand = m["hand_height_m"]
    out["hand_height_m"] = z_hand
    if m["fell"] or c["load"] <= 0 and c["shove"] is not None:
        return out
    b = r.plan.step_boundaries()
    i = int(np.searchsorted(b, c["load_time"] + 1e-9)) - 1
    before = (float(b[i - 4]), float(b[i]))
    after = whole_steps_from(b, c["load_time"] + 1.5, 4)
    t, d = s["t"], s["deviation"]

    def mean_in(x, w):
        return window_mean(t, x, w)

    off_b = [mean_in(d[k], before) for k in range(2)]
    off_a = [mean_in(d[k], after) for k in range(2)]
    out.update(
        window_before_s=before, window_after_s=after,
        zmp_offset_before_m=off_b, zmp_offset_loaded_m=off_a,
        shift_x_m=off_a[0] - off_b[0], shift_y_m=off_a[1] - off_b[1],
        predicted_zmp_offset_x_hand_m=-MU * c["load"] * z_hand / MC,
        predicted_zmp_offset_x_zc_m=-MU * c["load"] * ZC / MC,
        push_before_N=mean_in(s["force_true"][0], before),
        push_loaded_N=mean_in(s["force_true"][0], after),
        fsr_total_before_N=mean_in(s["fsr_total"], before),
        fsr_total_loaded_N=mean_in(s["fsr_total"], after),
    )
    if c["load"] > 0:
        pred = out["predicted_zmp_offset_x_hand_m"]
        if c["trigger"] == "none" or c["trigger_time"] > after[1]:
            out["shift_ratio_to_prediction"] = out["shift_x_m"] / pred
    if c["trigger"] != "none":
        trig = c["trigger_time"]
        if c["estimator"]:
            out["mass_estimate_kg"] = float(s["mass_estimate"][-1])
            out["scheduled_mass_kg"] = float(s["scheduled_mass"][-1])
        final = whole_steps_from(b, c["duration"] - 4 * 0.75 - 2.0, 4)
        off_f = [mean_in(d[k], final) for k in range(2)]
        out["zmp_offset_final_m"] = off_f
        out["final_minus_noload_x_m"] = off_f[0] - off_b[0]
        from cartpush_drake.evaluation.metrics import zmp_return_time

        out["zmp_return_time_s"] = zmp_return_time(
            t, d[0], b[b <= c["duration"] - 2.0], trigger_time=trig, baseline=off_b[0])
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
