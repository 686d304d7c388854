"""The estimation studies of issue 5: load accuracy, the paper's Fig. 3 (mu) and Fig. 2 (slope).

``cartpush-drake study NAME --out DIR [--quick]`` calls :func:`run_study`:

* ``mass-accuracy``: multibody walks with loads 0–8 kg on the flat and the
  carpet floor, with the default sensor errors (``diagrams/study_mass_accuracy.yaml``),
  and on flat ground again with random ±10 % FSR gain errors. Every run carries
  several observer designs on the same measured signals (one simulation per
  load), so the gain of each design choice is visible:

  - ``default``: the project's observer, hand-height lever arm, in-air FSR
    tare, empty-cart baseline (zero-load calibration);
  - ``no_tare``: the same on the untared FSRs (a second ``KinematicCom``);
  - ``paper_zc``: the paper's form, lever arm and CoM height Z_c, tared,
    with the baseline;
  - ``uncalibrated``: hand height and tare but no empty-cart baseline: the
    load is the absolute window force over ``mu g`` minus the cart's own
    mass;
  - ``fsr_weight``: the default with the measured vertical load (the tared
    FSR sum N) in place of M g, ``F = [N (c − p) − M c_z c̈]/z_h``, computed
    from the logged observer inputs. The FSRs sample one plant step per 10 ms
    tick and so miss the foot-impact force peaks: their window-mean sum is
    ≈ 1.4 % below the robot's weight (all plant steps give it exactly), which
    makes ``M g (c − p)`` over-scale the ZMP term; N is consistent with the
    sampled ZMP.

  It also measures the Kalman estimate's response time to the load step.
  Writes ``mass_accuracy.json`` and ``mass_accuracy.png`` (estimate against
  truth with the paper's ±20 % band) and ``kalman_response.png``.
* ``identify-mu``: three runs with known loads per floor (flat, carpet); mu
  from a least-squares fit of the observed force rise ``ΔF̂_i`` against
  ``m_i (mu g + ā_i)`` (instead of the paper's choice by eye), its standard
  error, and the paper's Fig. 3 (estimated mass against mu for the three runs).
  Writes ``identify_mu.json`` and ``identify_mu.png``.
* ``slope``: the push on flat ground and on a 5° ramp, measured (the true push
  read back from the hand constraint, and the uncalibrated observer) and
  predicted by ``F = m (ẍ + mu g cos θ + g sin θ)`` with the cart's own mass
  (:func:`cartpush_drake.dynamics.push_force`). Writes ``slope.json`` and
  ``slope.png``.

Windows (whole steps of the plan, as the paper's 4 steps ≈ 3 s): the load is
put on at a step boundary ``t_L``; *before* is the ``window_steps`` whole steps
ending at ``t_L``; *after* the ``window_steps`` whole steps starting at the first
step boundary at least ``settle`` s after ``t_L``. The estimate of a design is

    m̂ = (F̄_after − F̄_before) / (mu g)        (with the baseline)
    m̂ = F̄_after / (mu g) − m_cart             (uncalibrated)

with F̄ the window mean of the observer's per-tick moment balance
(``force_raw``) and mu the
floor's coefficient (known here; identify-mu fits it) and m_cart the cart's own
mass. The paper's eq. 3 has ``mu g + ẍ``; over whole steps of a steady walk
the true mean ẍ is ≈ 0 (the true push gives the nominal load within 0.3 % with
``mu g`` alone), while the measured window mean ā carries the accelerometer and
tilt biases (≈ 0.12 m/s², 17 % of mu g) and ±0.005 m/s² of noise between
windows; so ā is only reported (``acc_before_mps2``, ``acc_after_mps2``). The
in-diagram :class:`MassEstimator` divides by ``mu g + ā`` and so reads ≈ 13 %
low with these biases (``mass_estimator_output_kg``). The truth is the nominal
load; ``force_true_*`` are the window means of the true push (hands on the
handle, x).

Kalman response time (``t90``): the time from the load until a centred moving
mean of the Kalman estimate ``force_estimate`` over one step period (0.75 s,
which removes the step-frequency ripple without delaying the crossing) first
reaches ``F̄₀ + 0.9 (F̄₁ − F̄₀)``, where F̄₀, F̄₁ are the Kalman estimate's
means over the before and after windows. The same definition on the true push
is reported alongside (its own t90, the reference).

``quick=True`` runs a short version (two loads, 2-step windows, shorter walks)
for the tests. Outputs are written to a temporary folder and moved into DIR.
"""

from __future__ import annotations

import dataclasses as dc
import json
import math
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.config import Scenario, load_scenario
from cartpush_drake.dynamics import GRAVITY, push_force

#: The studies :func:`run_study` knows.
STUDY_NAMES = ("mass-accuracy", "identify-mu", "slope")

#: Observer designs compared in every run (see the module doc).
VARIANTS = ("default", "no_tare", "paper_zc", "uncalibrated", "fsr_weight")

#: The paper's accuracy (±20 %), drawn as a band.
PAPER_BAND = 0.20

#: Done-when limits of issue 5.
TARGET_MASS_REL = 0.05  # default sensor errors, loads 2–8 kg flat
TARGET_MASS_ABS = 0.15  # [kg] ... or this, whichever is larger
TARGET_GAIN_REL = 0.08  # with ±10 % FSR gain errors
TARGET_KF_T90 = 1.0  # [s]
TARGET_MU_REL = 0.10
TARGET_SLOPE_REL = 0.10

#: Workers for the independent simulations (the machine has 2 cores).
WORKERS = int(os.environ.get("CARTPUSH_STUDY_WORKERS", "2"))


@dc.dataclass
class StudyRun:
    """One simulation of a study (plain types, picklable).

    Args:
        label: a name for the run.
        scenario_file: the scenario YAML under ``diagrams/``.
        load_kg: the load put on at ``load.time`` [kg].
        floor: "flat", "carpet" or "slope".
        seed: the sensor-noise seed.
        gain_error_range: random FSR gain errors ±this [-] (0: the file's).
        slope_deg: ramp angle for ``floor = "slope"`` [deg].
        quick: the short version.
    """

    label: str
    scenario_file: str
    load_kg: float = 0.0
    floor: str = "flat"
    seed: int = 0
    gain_error_range: float = 0.0
    slope_deg: float = 0.0
    quick: bool = False


# ---------------------------------------------------------------------------
# Scenarios
# ---------------------------------------------------------------------------
def study_scenario(run: StudyRun) -> Scenario:
    """The scenario of one run: the study file with the run's load, floor, seed."""
    s = load_scenario(DIAGRAMS_DIR / run.scenario_file)
    s.random_seed = run.seed
    s.floor.kind = run.floor
    if run.floor == "slope":
        s.floor.slope_deg = run.slope_deg
    if run.gain_error_range > 0:
        s.sensors.fsr.gain_error_range = run.gain_error_range
    if run.quick:
        _shorten(s)
    s.load.mass_kg = run.load_kg
    s.estimator.friction_coefficient = s.floor.c_rr()
    s.name = f"{s.name}_{run.label}"
    s.validate()
    return s


def _shorten(s: Scenario) -> None:
    """Quick version: 2-step windows, 1 s settle, the load two steps earlier."""
    Ts = s.walk.step_period
    s.estimator.window_steps = 2
    first = s.walk.initial_stand + s.walk.double_support  # first step boundary
    # baseline: steps 1..2 after the first (skip 1)
    s.load.time = first + 3 * Ts
    settle_end = _next_boundary(first, Ts, s.load.time + _settle(s))
    s.duration = settle_end + 2 * Ts + 0.05


def _settle(s: Scenario) -> float:
    """Time left after the load before the 'after' window [s]."""
    return 1.0 if s.estimator.window_steps <= 2 else 1.5


def _next_boundary(first: float, Ts: float, t: float) -> float:
    k = math.ceil((t - first) / Ts - 1e-9)
    return first + k * Ts


def windows_for(s: Scenario, plan) -> dict:
    """The before / after windows [t_a, t_b) of a scenario [s]."""
    b = plan.step_boundaries()
    n = s.estimator.window_steps
    t_load = s.load.time
    i = int(np.searchsorted(b, t_load - 1e-9))
    before = (float(b[i - n]), float(b[i]))
    j = int(np.searchsorted(b, t_load + _settle(s) - 1e-9))
    after = (float(b[j]), float(b[j + n]))
    return {"before": before, "after": after}


# ---------------------------------------------------------------------------
# One simulation with several observer designs
# ---------------------------------------------------------------------------
def _nao_instance(plant):
    from cartpush_drake import nao as nao_model

    for i in range(plant.num_model_instances()):
        from pydrake.multibody.tree import ModelInstanceIndex

        mi = ModelInstanceIndex(i)
        if plant.HasBodyNamed(nao_model.TORSO_BODY, mi):
            return mi
    raise ValueError("no NAO in the plant")


def variants_factory(scenario: Scenario, plan, sinks: dict):
    """An ``estimator_factory`` with the project's observer/estimator plus the
    comparison designs, all on the measured signals; ``sinks`` receives the
    loggers (name → VectorLogSink, 10 ms)."""
    from pydrake.systems.primitives import LogVectorOutput

    from cartpush_drake.systems.force_observer import ForceObserver
    from cartpush_drake.systems.kinematic_com import KinematicCom
    from cartpush_drake.systems.mass_estimator import MassEstimator

    T = scenario.preview.period

    def observer(builder, name, config, com, lever, zmp, acc):
        obs = builder.AddNamedSystem(name, ForceObserver(config, T))
        builder.Connect(zmp, obs.zmp_measured_input)
        builder.Connect(com, obs.com_measured_input)
        builder.Connect(acc, obs.com_acc_measured_input)
        builder.Connect(lever, obs.lever_arm_input)
        return obs

    def factory(builder, m):
        def log(name, port):
            sinks[name] = LogVectorOutput(port, builder, T)

        zmp, acc = m["zmp_measured"], m["com_acc_measured"]
        obs = observer(builder, "force_observer", scenario.observer,
                       m["com_measured"], m["lever_arm"], zmp, acc)
        est = builder.AddNamedSystem(
            "mass_estimator", MassEstimator(scenario.estimator, plan.step_boundaries(), T))
        builder.Connect(obs.force_raw_output, est.force_estimate_input)
        builder.Connect(acc, est.com_acc_measured_input)
        zc = dc.replace(scenario.observer, lever_arm_source="com_height",
                        use_measured_height=False, estimate="lowpass")
        obs_zc = observer(builder, "observer_zc", zc, m["com_measured"], m["lever_arm"],
                          zmp, acc)
        log("default", obs.force_raw_output)
        log("kalman", obs.force_estimate_output)
        log("paper_zc", obs_zc.force_raw_output)
        log("acc", acc)
        log("lever_arm", m["lever_arm"])
        log("com", m["com_measured"])
        log("zmp", zmp)
        log("fsr", m["fsr_forces"])
        log("mass_estimator", est.mass_estimate_output)
        if m["fsr_forces"] is not m["fsr_forces_raw"]:
            plant = builder.GetSubsystemByName("plant")
            kraw = builder.AddNamedSystem(
                "kinematic_com_raw", KinematicCom(plant, _nao_instance(plant), period=T))
            builder.Connect(m["joint_positions"], kraw.joint_positions_input)
            builder.Connect(m["imu_orientation"], kraw.imu_orientation_input)
            builder.Connect(m["imu_linear_acceleration"],
                            kraw.imu_linear_acceleration_input)
            builder.Connect(m["fsr_forces_raw"], kraw.fsr_forces_input)
            builder.Connect(zmp, kraw.zmp_measured_input)
            obs_raw = observer(builder, "observer_raw", dc.replace(
                scenario.observer, estimate="lowpass"), kraw.com_measured_output,
                kraw.hand_height_output, zmp, acc)
            log("no_tare", obs_raw.force_raw_output)
        return (est.mass_estimate_output, est.estimate_count_output,
                {"observer": obs, "estimator": est})

    return factory


def simulate(scenario: Scenario) -> dict:
    """Runs one multibody scenario with all designs; returns the per-tick series.

    Keys: ``t`` [s]; ``push_true`` (K,) the true push x [N]; per design
    ``force_<name>`` (K,) its ``force_raw`` x [N]; ``kalman`` (K,) the Kalman
    ``force_estimate`` x [N]; ``acc`` (K,) the measured CoM acceleration x
    [m/s²]; ``cart_x``, ``toe_x`` [m]; ``mass_estimator`` (K,) the in-diagram
    estimate [kg]; and ``fell``, ``fall_time``, ``realtime_factor``, ``plan``.
    """
    from cartpush_drake.gait import FootstepPlan
    from cartpush_drake.multibody import build_multibody_diagram, run_multibody
    from cartpush_drake.multibody_run import controller_preview

    plan = FootstepPlan(scenario.walk, scenario.duration)
    sinks: dict = {}
    diagram, handles = build_multibody_diagram(
        scenario.walk, controller_preview(scenario), scenario.scheduler, scenario.multibody,
        scenario.cart, scenario.floor, duration=scenario.duration,
        estimator_factory=variants_factory(scenario, plan, sinks),
        fsr_config=scenario.sensors.fsr, imu_config=scenario.sensors.imu,
        seed=scenario.random_seed, encoder_config=scenario.sensors.encoders,
        tare_config=scenario.sensors.tare)
    m = scenario.load.mass_kg
    run = run_multibody(diagram, handles, duration=scenario.duration, load_mass_kg=m,
                        load_time=scenario.load.time if m > 0 else math.inf)
    log = run.log
    t = log["t"]
    out = {"t": t, "push_true": log["push_true"][:, 0], "cart_x": log["cart_x"],
           "toe_x": np.maximum(log["feet"][:, 0], log["feet"][:, 3]) + 0.112,
           "fell": bool(run.fell), "fall_time": float(run.fall_time),
           "realtime_factor": float(run.realtime_factor),
           "cart_mass": float(handles.cart.config.own_mass)}
    for name, sink in sinks.items():
        lg = sink.FindLog(run.context)
        ts, data = lg.sample_times(), lg.data()
        # align to the runner's ticks (the loggers publish every tick)
        idx = np.clip(np.searchsorted(ts, t - 1e-6), 0, len(ts) - 1)
        data = data[:, idx]
        if name == "com":
            out["com_x"], out["com_z"] = data[0].copy(), data[2].copy()
        elif name == "zmp":
            out["zmp_x"] = data[0].copy()
        elif name == "fsr":
            out["fsr_sum"] = data.sum(axis=0)
        else:
            key = name if name in ("kalman", "acc", "lever_arm", "mass_estimator") \
                else f"force_{name}"
            out[key] = data[0].copy()
    # the moment balance with the measured vertical load (the tared FSR sum)
    # in place of M g: F = [N (c − p) − M c_z c̈] / z_h
    M = scenario.observer.robot_mass
    z_h = np.where(out["lever_arm"] > 0.01, out["lever_arm"], np.nan)
    out["force_fsr_weight"] = (out["fsr_sum"] * (out["com_x"] - out["zmp_x"])
                               - M * out["com_z"] * out["acc"]) / z_h
    return out


def _mean(t, x, w) -> float:
    m = (t >= w[0] - 1e-9) & (t < w[1] - 1e-9)
    return float(np.mean(x[m])) if np.any(m) else math.nan


def response_time(t, x, t_load: float, f0: float, f1: float, width: float,
                  fraction: float = 0.9) -> float:
    """Time after ``t_load`` at which the centred moving mean of ``x`` over
    ``width`` s first reaches ``f0 + fraction (f1 − f0)`` [s] (NaN: never)."""
    T = float(np.median(np.diff(t)))
    k = max(1, int(round(width / T)))
    kernel = np.ones(k) / k
    xs = np.convolve(x, kernel, mode="same")
    level = f0 + fraction * (f1 - f0)
    sign = 1.0 if f1 >= f0 else -1.0
    half = k // 2
    valid = (t >= t_load) & (np.arange(len(t)) >= half) & (np.arange(len(t)) < len(t) - half)
    hit = np.nonzero(valid & (sign * (xs - level) >= 0))[0]
    return float(t[hit[0]] - t_load) if len(hit) else math.nan


def analyse(run: StudyRun, s: Scenario, data: dict) -> dict:
    """The per-run figures of the mass study (see the module doc)."""
    from cartpush_drake.gait import FootstepPlan

    plan = FootstepPlan(s.walk, s.duration)
    w = windows_for(s, plan)
    t = data["t"]
    mu = s.floor.c_rr()
    g = GRAVITY
    m_true = s.load.mass_kg
    rec = {"label": run.label, "floor": s.floor.kind, "mu": mu, "seed": s.random_seed,
           "gain_error_range": s.sensors.fsr.gain_error_range,
           "mass_true_kg": m_true, "fell": data["fell"],
           "fall_time_s": data["fall_time"] if data["fell"] else None,
           "realtime_factor": data["realtime_factor"],
           "windows_s": {k: list(v) for k, v in w.items()}}
    if data["fell"] and t[-1] < w["after"][1] - 1e-6:
        rec["valid"] = False
        return rec
    rec["valid"] = True
    a_before = _mean(t, data["acc"], w["before"])
    a_after = _mean(t, data["acc"], w["after"])
    # steady walk: whole-step means of the true ẍ are ~0 (see the module doc)
    th = math.radians(s.floor.slope_deg) if s.floor.kind == "slope" else 0.0
    denom = mu * g * math.cos(th) + g * math.sin(th)
    denom_uncal = denom
    f_true = [_mean(t, data["push_true"], w[k]) for k in ("before", "after")]
    rec["force_true_before_N"], rec["force_true_after_N"] = f_true
    rec["mass_from_true_force_kg"] = (f_true[1] - f_true[0]) / denom
    rec["acc_before_mps2"] = a_before
    rec["acc_after_mps2"] = a_after
    rec["lever_arm_after_m"] = _mean(t, data["lever_arm"], w["after"])
    variants = {}
    m_cart = data["cart_mass"]
    for v in VARIANTS:
        src = "default" if v == "uncalibrated" else v
        key = f"force_{src}"
        if key not in data:
            continue
        fb, fa = (_mean(t, data[key], w[k]) for k in ("before", "after"))
        est = fa / denom_uncal - m_cart if v == "uncalibrated" else (fa - fb) / denom
        variants[v] = {"force_before_N": fb, "force_after_N": fa, "mass_estimate_kg": est,
                       "error_kg": est - m_true,
                       "relative_error": (est - m_true) / m_true if m_true > 0 else None}
    rec["variants"] = variants
    rec["mass_estimate_kg"] = variants["default"]["mass_estimate_kg"]
    rec["relative_error"] = variants["default"]["relative_error"]
    rec["error_kg"] = variants["default"]["error_kg"]
    rec["force_estimate_before_N"] = variants["default"]["force_before_N"]
    rec["force_estimate_after_N"] = variants["default"]["force_after_N"]
    i_end = int(np.searchsorted(t, w["after"][1] - 1e-9)) - 1
    rec["mass_estimator_output_kg"] = float(data["mass_estimator"][max(i_end, 0)])
    # Kalman response to the load step
    if m_true > 0:
        k0, k1 = (_mean(t, data["kalman"], w[k]) for k in ("before", "after"))
        width = s.walk.step_period
        rec["kalman"] = {
            "force_before_N": k0, "force_after_N": k1,
            "t90_s": response_time(t, data["kalman"], s.load.time, k0, k1, width),
            "t90_true_push_s": response_time(t, data["push_true"], s.load.time,
                                             f_true[0], f_true[1], width),
            "t90_raw_moment_balance_s": response_time(
                t, data["force_default"], s.load.time,
                variants["default"]["force_before_N"],
                variants["default"]["force_after_N"], width),
        }
    return rec


def _run_mass_case(run: StudyRun) -> tuple[dict, dict]:
    s = study_scenario(run)
    data = simulate(s)
    rec = analyse(run, s, data)
    keep = {k: data[k] for k in ("t", "push_true", "kalman", "force_default")}
    return rec, keep


def _pool_map(fn, items):
    if WORKERS <= 1 or len(items) <= 1:
        return [fn(i) for i in items]
    with ProcessPoolExecutor(max_workers=WORKERS) as ex:  # fork: no Drake objects yet
        return list(ex.map(fn, items))


# ---------------------------------------------------------------------------
# mass-accuracy
# ---------------------------------------------------------------------------
def _limit(m: float, rel: float) -> float:
    return max(rel * m, TARGET_MASS_ABS)


def mass_accuracy(quick: bool = False) -> tuple[dict, dict]:
    """The load-accuracy study (module doc); returns (JSON dict, plot data)."""
    f = "study_mass_accuracy.yaml"
    if quick:
        loads_flat, loads_carpet, loads_gain = [0.0, 5.0], [], [5.0]
    else:
        loads_flat = [float(m) for m in range(0, 9)]
        loads_carpet = loads_flat
        loads_gain = [float(m) for m in range(2, 9)]
    runs = ([StudyRun(f"flat_{m:g}kg", f, m, "flat", seed=int(10 + m), quick=quick)
             for m in loads_flat]
            + [StudyRun(f"carpet_{m:g}kg", f, m, "carpet", seed=int(30 + m), quick=quick)
               for m in loads_carpet]
            + [StudyRun(f"flat_{m:g}kg_gain10", f, m, "flat", seed=int(50 + m),
                        gain_error_range=0.10, quick=quick) for m in loads_gain])
    results = _pool_map(_run_mass_case, runs)
    recs = [r for r, _ in results]
    traces = {r["label"]: d for r, d in results}

    def rows(floor, gain):
        return [r for r in recs if r["floor"] == floor
                and (r["gain_error_range"] > 0) == gain]

    lo = 2.0
    flat = [r for r in rows("flat", False) if r["mass_true_kg"] >= lo]
    gain = [r for r in rows("flat", True) if r["mass_true_kg"] >= lo]

    def ok(r, rel):
        return r["valid"] and abs(r["error_kg"]) <= _limit(r["mass_true_kg"], rel)

    def worst(rs, key="default"):
        vals = [abs(r["variants"][key]["relative_error"]) for r in rs
                if r["valid"] and key in r["variants"]]
        return max(vals) if vals else None

    t90 = [r["kalman"]["t90_s"] for r in flat if r["valid"] and "kalman" in r]
    summary = {
        "flat_default_max_abs_relative_error": worst(flat),
        "flat_default_all_within_target": bool(flat) and all(ok(r, TARGET_MASS_REL)
                                                              for r in flat),
        "flat_gain10_max_abs_relative_error": worst(gain),
        "flat_gain10_all_within_target": bool(gain) and all(ok(r, TARGET_GAIN_REL)
                                                            for r in gain),
        "kalman_t90_s_max": max(t90) if t90 else None,
        "kalman_t90_s_median": float(np.median(t90)) if t90 else None,
        "kalman_t90_within_target": bool(t90) and max(t90) <= TARGET_KF_T90,
        "per_variant_max_abs_relative_error_flat": {v: worst(flat, v) for v in VARIANTS},
        "per_variant_mean_relative_error_flat": {
            v: float(np.mean([r["variants"][v]["relative_error"] for r in flat
                              if r["valid"] and v in r["variants"]]))
            if any(r["valid"] and v in r["variants"] for r in flat) else None
            for v in VARIANTS},
        "falls": [r["label"] for r in recs if r["fell"]],
        "invalid": [r["label"] for r in recs if not r["valid"]],
    }
    out = {
        "study": "mass-accuracy", "quick": quick,
        "scenario": f,
        "definitions": {
            "estimate": "(F_after - F_before)/(mu g), window means of "
                        "force_raw x over whole steps; uncalibrated: "
                        "F_after/(mu g) - m_cart (m_cart the cart's own mass)",
            "windows": "before: the window_steps whole steps ending at the load; "
                       "after: window_steps whole steps from the first step boundary "
                       "settle s after the load",
            "t90": "time from the load until the centred one-step (0.75 s) moving "
                   "mean of the Kalman force_estimate reaches F0 + 0.9 (F1 - F0), "
                   "F0/F1 the before/after window means of the estimate",
            "targets": {"default_rel": TARGET_MASS_REL, "default_abs_kg": TARGET_MASS_ABS,
                        "gain10_rel": TARGET_GAIN_REL, "kalman_t90_s": TARGET_KF_T90,
                        "loads_kg": "2-8, flat"},
        },
        "summary": summary,
        "runs": recs,
    }
    return out, {"traces": traces}


def plot_mass_accuracy(out: dict, extra: dict, folder: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    recs = [r for r in out["runs"] if r["valid"]]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    mx = 8.5
    for ax, floor in zip(axes, ("flat", "carpet"), strict=True):
        xs = np.linspace(0, mx, 10)
        ax.fill_between(xs, xs * (1 - PAPER_BAND), xs * (1 + PAPER_BAND), color="0.88",
                        label="paper ±20 %")
        ax.plot(xs, xs, "k-", lw=0.8)
        styles = {"default": ("o", "tab:blue"), "no_tare": ("^", "tab:orange"),
                  "fsr_weight": ("v", "tab:cyan"),
                  "paper_zc": ("s", "tab:green"), "uncalibrated": ("x", "tab:red")}
        for v, (mk, col) in styles.items():
            pts = [(r["mass_true_kg"], r["variants"][v]["mass_estimate_kg"])
                   for r in recs if r["floor"] == floor and r["gain_error_range"] == 0
                   and v in r["variants"]]
            if pts:
                p = np.array(pts)
                ax.plot(p[:, 0], p[:, 1], mk, color=col, label=v, ms=6, mfc="none"
                        if v != "default" else col)
        if floor == "flat":
            pts = [(r["mass_true_kg"], r["mass_estimate_kg"]) for r in recs
                   if r["floor"] == "flat" and r["gain_error_range"] > 0]
            if pts:
                p = np.array(pts)
                ax.plot(p[:, 0], p[:, 1], "D", color="tab:purple", ms=5,
                        label="default, ±10 % FSR gains")
        fell = [r["mass_true_kg"] for r in out["runs"] if r["floor"] == floor
                and not r["valid"]]
        for m in fell:
            ax.axvline(m, color="tab:red", ls=":", lw=0.8)
        ax.set_xlim(0, mx)
        ax.set_ylim(-0.5, mx + 1.5)
        ax.set_xlabel("true load [kg]")
        ax.set_ylabel("estimated load [kg]")
        mu = {"flat": 0.07, "carpet": 0.15}[floor]
        ax.set_title(f"{floor} floor (mu = {mu:g})" + (", dotted: fell" if fell else ""))
        ax.legend(fontsize=8, loc="upper left")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(folder / "mass_accuracy.png", dpi=110)
    plt.close(fig)

    traces = extra.get("traces", {})
    by_label = {r["label"]: r for r in out["runs"]}
    fig, ax = plt.subplots(figsize=(8, 4))
    shown = 0
    for label, d in traces.items():
        r = by_label.get(label)
        if (r is None or not r.get("valid") or "kalman" not in r or r["floor"] != "flat"
                or r["gain_error_range"] > 0 or r["mass_true_kg"] not in (2.0, 5.0, 8.0)):
            continue
        k = r["kalman"]
        t_load = r["windows_s"]["before"][1]
        m = (d["t"] > t_load - 1.5) & (d["t"] < t_load + 3.0)
        line, = ax.plot(d["t"][m] - t_load, d["kalman"][m], lw=1.2,
                        label=f"Kalman, {r['mass_true_kg']:g} kg (t90 {k['t90_s']:.2f} s)")
        ax.plot(d["t"][m] - t_load, d["push_true"][m], lw=0.5, color=line.get_color(),
                alpha=0.45)
        level = k["force_before_N"] + 0.9 * (k["force_after_N"] - k["force_before_N"])
        ax.hlines(level, 0, 3.0, colors=line.get_color(), linestyles=":", lw=0.8)
        t90 = k["t90_s"]
        if t90 is not None and math.isfinite(t90):
            ax.plot(t90, level, "v", color=line.get_color())
        shown += 1
    ax.axvline(0.0, color="k", ls="--", lw=0.8, label="load on")
    ax.set_xlabel("time from the load [s]")
    ax.set_ylabel("push x [N]")
    ax.set_title("Kalman force estimate at the load step (thin: true push; "
                 "dotted: 90 % level)", fontsize=10)
    if shown:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(folder / "kalman_response.png", dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------
# identify-mu (Fig. 3)
# ---------------------------------------------------------------------------
def fit_mu(masses, delta_forces, accelerations, g: float = GRAVITY) -> tuple[float, float]:
    """Least-squares mu from ``ΔF_i = m_i (mu g + a_i)``: ``(mu, standard error)``.

    Minimises ``Σ (ΔF_i − m_i a_i − mu g m_i)²``; the standard error is
    ``σ / (g √Σ m_i²)`` with ``σ² = RSS/(n − 1)``.
    """
    m = np.asarray(masses, float)
    y = np.asarray(delta_forces, float) - m * np.asarray(accelerations, float)
    x = g * m
    mu = float(x @ y / (x @ x))
    n = len(m)
    rss = float(np.sum((y - mu * x) ** 2))
    se = math.sqrt(rss / (n - 1)) / math.sqrt(float(x @ x)) if n > 1 else math.nan
    return mu, se


def identify_mu(quick: bool = False) -> tuple[dict, dict]:
    """Fig. 3: mu by least squares on three known loads per floor."""
    f = "study_identify_mu.yaml"
    if quick:
        cases = {"flat": [3.0, 5.0], "carpet": []}
    else:
        # the carpet's larger drag limits the load the walk can take (falls above ~3 kg)
        cases = {"flat": [3.0, 5.0, 7.0], "carpet": [1.0, 2.0, 3.0]}
    runs = [StudyRun(f"{fl}_{m:g}kg", f, m, fl, seed=int(70 + 10 * i + m), quick=quick)
            for i, (fl, ms) in enumerate(cases.items()) for m in ms]
    results = [r for r, _ in _pool_map(_run_mass_case, runs)]
    floors = {}
    for fl, ms in cases.items():
        if not ms:
            continue
        rs = [r for r in results if r["floor"] == fl and r["valid"]]
        mu_true = rs[0]["mu"] if rs else (0.15 if fl == "carpet" else 0.07)
        entry = {"mu_true": mu_true, "runs": [], "fell": [r["label"] for r in results
                                                         if r["floor"] == fl
                                                         and not r["valid"]]}
        if len(rs) >= 2:
            mass = [r["mass_true_kg"] for r in rs]
            dF = [r["force_estimate_after_N"] - r["force_estimate_before_N"] for r in rs]
            dFt = [r["force_true_after_N"] - r["force_true_before_N"] for r in rs]
            acc = [0.0] * len(rs)  # steady walk (see the module doc)
            mu, se = fit_mu(mass, dF, acc)
            mu_t, se_t = fit_mu(mass, dFt, acc)
            entry.update(mu_fit=mu, mu_standard_error=se,
                         mu_relative_error=(mu - mu_true) / mu_true,
                         within_target=abs(mu - mu_true) <= TARGET_MU_REL * mu_true,
                         mu_fit_on_true_push=mu_t, mu_standard_error_true_push=se_t)
            entry["runs"] = [{"label": r["label"], "mass_true_kg": r["mass_true_kg"],
                              "delta_force_estimate_N": d, "delta_force_true_N": dt,
                              "acc_used_mps2": a, "seed": r["seed"]}
                             for r, d, dt, a in zip(rs, dF, dFt, acc, strict=True)]
        floors[fl] = entry
    out = {"study": "identify-mu", "quick": quick, "scenario": f,
           "definitions": {
               "fit": "least squares on dF_i = m_i (mu g + a_i), a_i = 0 (whole-step "
                      "windows of a steady walk), dF the observer's "
                      "window-mean force rise (default design), m_i the known loads; "
                      "standard error sigma/(g sqrt(sum m_i^2)), sigma^2 = RSS/(n-1)",
               "target": f"|mu_fit - mu_true| <= {TARGET_MU_REL:g} mu_true"},
           "floors": floors,
           "all_within_target": bool(floors) and all(e.get("within_target", False)
                                                     for e in floors.values())}
    return out, {}


def plot_identify_mu(out: dict, extra: dict, folder: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    floors = out["floors"]
    fig, axes = plt.subplots(1, max(1, len(floors)), figsize=(5.5 * max(1, len(floors)), 4.2),
                             squeeze=False)
    for ax, (fl, e) in zip(axes[0], floors.items(), strict=False):
        mus = np.linspace(0.3 * e["mu_true"], 2.0 * e["mu_true"], 200)
        for r in e["runs"]:
            m_hat = r["delta_force_estimate_N"] / (mus * GRAVITY + r["acc_used_mps2"])
            line, = ax.plot(mus, m_hat, label=f"{r['mass_true_kg']:g} kg run")
            ax.axhline(r["mass_true_kg"], color=line.get_color(), ls=":", lw=0.8)
        if "mu_fit" in e:
            ax.axvline(e["mu_fit"], color="k", lw=1.2,
                       label=f"LS fit mu = {e['mu_fit']:.4f} ± {e['mu_standard_error']:.4f}")
        ax.axvline(e["mu_true"], color="tab:red", ls="--", lw=1.0,
                   label=f"true mu = {e['mu_true']:g}")
        ax.set_xlabel("mu [-]")
        ax.set_ylabel("estimated mass [kg]")
        ax.set_title(f"Fig. 3: {fl} floor")
        ax.set_ylim(0, 1.6 * max([r["mass_true_kg"] for r in e["runs"]] + [1.0]))
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(folder / "identify_mu.png", dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------
# slope (Fig. 2)
# ---------------------------------------------------------------------------
def _slope_window(s: Scenario, data: dict, plan) -> tuple[float, float] | None:
    """Whole steps while all four wheels are on the ramp and the robot's toes
    are still on the level part (slope runs), else the same times as the
    window of the matching slope run (flat runs use :func:`_slope_times`)."""
    b = plan.step_boundaries()
    n = s.estimator.window_steps
    t = data["t"]
    rear = data["cart_x"] - 0.5 * s.cart.wheelbase - s.cart.wheel_radius
    on = np.nonzero(rear > s.floor.slope_start_x)[0]
    if not len(on):
        return None
    t_on = t[on[0]] + 0.5
    toe = np.nonzero(data["toe_x"] > s.floor.slope_start_x - 0.005)[0]
    t_off = t[toe[0]] if len(toe) else t[-1]
    i = int(np.searchsorted(b, t_on - 1e-9))
    j = int(np.searchsorted(b, t_off + 1e-9, side="right")) - 1
    if j - i < 1:
        return None
    i = max(i, j - n)
    return float(b[i]), float(b[j])


def _run_slope_case(run: StudyRun) -> dict:
    from cartpush_drake.gait import FootstepPlan

    s = study_scenario(run)
    data = simulate(s)
    plan = FootstepPlan(s.walk, s.duration)
    return {"run": dc.asdict(run), "scenario": s, "data": data, "plan": plan}


def slope(quick: bool = False) -> tuple[dict, dict]:
    """Fig. 2: the push on flat ground and on the ramp, measured and predicted."""
    f = "study_slope.yaml"
    base = load_scenario(DIAGRAMS_DIR / f)
    angle = base.floor.slope_deg or 5.0
    runs = [StudyRun("flat", f, 0.0, "flat", seed=90, quick=False),
            StudyRun(f"slope_{angle:g}deg", f, 0.0, "slope", seed=91, slope_deg=angle,
                     quick=False)]
    if quick:
        runs = runs[1:]
    res = _pool_map(_run_slope_case, runs)
    slope_res = res[-1]
    w = _slope_window(slope_res["scenario"], slope_res["data"], slope_res["plan"])
    cases = []
    for r in res:
        s, d = r["scenario"], r["data"]
        t = d["t"]
        entry = {"label": r["run"]["label"], "floor": s.floor.kind,
                 "slope_deg": s.floor.slope_deg if s.floor.kind == "slope" else 0.0,
                 "fell": d["fell"], "window_s": list(w) if w else None}
        if w is None or (d["fell"] and t[-1] < w[1]):
            entry["valid"] = False
            cases.append(entry)
            continue
        th = math.radians(entry["slope_deg"])
        m_load = s.cart.load_mass
        m_cart = d["cart_mass"]
        mu = s.floor.c_rr()
        # cart acceleration along x over the window: (v(t1) - v(t0)) / (t1 - t0)
        v = np.gradient(d["cart_x"], t)
        i0, i1 = (int(np.searchsorted(t, x - 1e-9)) for x in w)
        k = 10
        v0 = float(np.mean(v[max(i0 - k, 0):i0 + k]))
        v1 = float(np.mean(v[i1 - k:i1 + k]))
        xdd = (v1 - v0) / (w[1] - w[0])
        pred = float(push_force(m_load, xdd, mu, m_cart=m_cart, slope_rad=th))
        meas = _mean(t, d["push_true"], w)
        obs = _mean(t, d["force_default"], w)
        entry.update(valid=True, mu=mu, mass_total_kg=m_load + m_cart,
                     cart_acc_mps2=xdd, force_predicted_N=pred, force_measured_N=meas,
                     force_observer_N=obs,
                     relative_difference=(pred - meas) / meas,
                     within_target=abs(pred - meas) <= TARGET_SLOPE_REL * abs(meas),
                     observer_relative_to_measured=(obs - meas) / meas)
        cases.append(entry)
    flat_c = next((c for c in cases if c["floor"] == "flat" and c.get("valid")), None)
    for c in cases:
        if c["floor"] == "slope" and c.get("valid") and flat_c is not None:
            # the rise over flat ground: the observer's constant offsets cancel
            c["rise_over_flat"] = {
                "predicted_N": c["force_predicted_N"] - flat_c["force_predicted_N"],
                "measured_N": c["force_measured_N"] - flat_c["force_measured_N"],
                "observer_N": c["force_observer_N"] - flat_c["force_observer_N"]}
    out = {"study": "slope", "quick": quick, "scenario": f,
           "definitions": {
               "prediction": "F = m (xdd + mu g cos(th) + g sin(th)), m = load + the cart's "
                             "own mass, xdd the cart's mean acceleration over the window",
               "measured": "window mean of the true push (hands on the handle, x)",
               "observer": "window mean of the default observer's force_raw x "
                           "(uncalibrated, absolute)",
               "window": "whole steps while all four wheels are on the ramp and the "
                         "robot's toes still on the level floor (the same times on flat)",
               "target": f"|pred - meas| <= {TARGET_SLOPE_REL:g} |meas|"},
           "cases": cases,
           "all_within_target": bool(cases) and all(c.get("within_target", False)
                                                    for c in cases)}
    traces = {c["label"]: {k: r["data"][k] for k in ("t", "push_true", "force_default")}
              for c, r in zip(cases, res, strict=True)}
    return out, {"traces": traces}


def plot_slope(out: dict, extra: dict, folder: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    cases = [c for c in out["cases"] if c.get("valid")]
    x = np.arange(len(cases))
    ax = axes[0]
    for off, key, lab in ((-0.25, "force_measured_N", "measured (true push)"),
                          (0.0, "force_predicted_N", "model F = m(ẍ + mu g cosθ + g sinθ)"),
                          (0.25, "force_observer_N", "observer (absolute)")):
        ax.bar(x + off, [c[key] for c in cases], width=0.25, label=lab)
    ax.set_xticks(x, [f"{c['slope_deg']:g}°" for c in cases])
    ax.set_ylabel("push [N]")
    ax.set_title("Fig. 2: push on flat ground and on the ramp")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    ax = axes[1]
    for label, d in extra.get("traces", {}).items():
        line, = ax.plot(d["t"], d["push_true"], lw=0.6, label=f"true push, {label}")
    for c in cases:
        if c.get("window_s"):
            ax.axvspan(*c["window_s"], color="0.9")
            break
    ax.set_xlabel("t [s]")
    ax.set_ylabel("push x [N]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(folder / "slope.png", dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------
# Entry point
# ---------------------------------------------------------------------------
_STUDIES = {
    "mass-accuracy": (mass_accuracy, plot_mass_accuracy, "mass_accuracy.json"),
    "identify-mu": (identify_mu, plot_identify_mu, "identify_mu.json"),
    "slope": (slope, plot_slope, "slope.json"),
}


def _clean(obj):
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_study(out: dict, extra: dict, plot, json_name: str, out_dir: Path) -> list[Path]:
    """Writes the JSON and the plots atomically into ``out_dir``
    (:func:`cartpush_drake.simulate.atomic_output_dir`)."""
    from cartpush_drake.simulate import atomic_output_dir

    with atomic_output_dir(out_dir) as (tmp, written):
        (tmp / json_name).write_text(json.dumps(_clean(out), indent=2) + "\n")
        plot(out, extra, tmp)
    return written


def run_study(name: str, out_dir, quick: bool = False) -> int:
    """Runs a study and writes its JSON and plots into ``out_dir``; returns 0.

    Raises:
        ValueError: an unknown study name (the CLI turns it into exit status 2).
    """
    if name not in _STUDIES:
        raise ValueError(f"unknown study {name!r}; one of {', '.join(STUDY_NAMES)}")
    fn, plot, json_name = _STUDIES[name]
    out, extra = fn(quick)
    written = write_study(out, extra, plot, json_name, Path(out_dir))
    print(f"study {name}{' (quick)' if quick else ''}: {_headline(out)}")
    for p in written:
        print(f"  {p}")
    return 0


def _headline(out: dict) -> str:
    """One line with the study's main figures and whether its targets are met."""
    def pct(x):
        return "n/a" if x is None else f"{100 * x:.1f} %"

    if out["study"] == "mass-accuracy":
        s = out["summary"]
        return (f"flat 2-8 kg max |error| {pct(s['flat_default_max_abs_relative_error'])} "
                f"(target met: {s['flat_default_all_within_target']}), ±10 % gains "
                f"{pct(s['flat_gain10_max_abs_relative_error'])} "
                f"({s['flat_gain10_all_within_target']}), Kalman t90 max "
                f"{s['kalman_t90_s_max'] or math.nan:.2f} s ({s['kalman_t90_within_target']}); "
                f"falls: {', '.join(s['falls']) or 'none'}")
    if out["study"] == "identify-mu":
        return "; ".join(f"{fl} mu {e.get('mu_fit', math.nan):.4f} ± "
                         f"{e.get('mu_standard_error', math.nan):.4f} (true {e['mu_true']:g})"
                         for fl, e in out["floors"].items()) + \
            f"; target met: {out['all_within_target']}"
    return "; ".join(f"{c['label']}: measured {c.get('force_measured_N', math.nan):.2f} N, "
                     f"predicted {c.get('force_predicted_N', math.nan):.2f} N"
                     for c in out["cases"]) + f"; target met: {out['all_within_target']}"
