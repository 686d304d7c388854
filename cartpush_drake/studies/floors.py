"""The unknown floors of the held-out studies, and the robot's identification of each.

A floor is ``plant.floor_seed = FLOOR_SEED_BASE + k`` (k = 0..9): the
realistic plant draws the cart's rolling coefficient from it (``plant_c_rr``
in a run's metrics); robot k walks it (``plant.robot_seed = ROBOT_SEED_BASE +
k``: its own link masses, gearbox play and FSR gains), in every run and in the
identification alike. The robot does not know it; as a user would on a new
floor (Hawley & Suleiman's Fig. 3, with least squares), it walks the floor
with known loads put on at a step boundary (the studies tell the controller
the known load, ``IdentifyRun.compensate``, so that the walk is compensated as
it is when the fit is used; without it, ``scheduler.trigger: none``) and fits
mu to the observer's force rise:
``ΔF̂_i = m_i mu g`` over whole-step windows (:func:`~cartpush_drake.studies.common.windows_for`:
4 steps before the load, 4 steps from 1.5 s after it; quick: 2 and 2, from
``common._shorten``), by :func:`~cartpush_drake.studies.identify_mu.fit_mu`.
That fit is then **refined through the robot's own estimator**
(:func:`refine_runs`, :func:`refined_floor`): the floor is walked again with
the same known loads, now put on unannounced, the robot told the fit as its
mu and its default side estimating and compensating the load as in any run;
mu is scaled by the least-squares ratio of the estimates to the known loads,
``mu ← mu · Σ m̂_i m_i / Σ m_i²``. The estimate is ``ΔF̂ / (mu g)``, so the
scaled mu makes the estimator read the known loads as themselves (in the
least-squares sense) with everything between the push and the estimate that
a force-rise fit leaves out: the observer's filtering and whole-step means,
the compensation's own lean under the estimated load, the ZMP trim. A floor
whose refinement runs disagree (their own ratios ``m̂_i / m_i`` more than
:data:`REFINE_AGREEMENT` apart) keeps its force-rise fit. The runs use tuning
seeds; the studies then give each reported run its floor's refined fit as
``robot.mu``.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from cartpush_drake.estimation import validate_calibration
from cartpush_drake.studies.common import _shorten, windows_for
from cartpush_drake.studies.identify_mu import fit_mu

#: Floor ``k`` has ``plant.floor_seed = FLOOR_SEED_BASE + k``, k < N_FLOORS,
#: and is walked by robot ``k`` (``plant.robot_seed = ROBOT_SEED_BASE + k``:
#: its link masses, gearbox play and FSR gains), so that a floor's
#: identification is that robot's own, on other noise seeds than its runs.
N_FLOORS = 10
FLOOR_SEED_BASE = 7000
ROBOT_SEED_BASE = 8000


def place_on_floor(s, floor_seed: int) -> None:
    """Puts scenario ``s`` on the floor of ``floor_seed`` (``FLOOR_SEED_BASE
    + k``) with that floor's robot (``ROBOT_SEED_BASE + k``); −1 leaves both
    to the run's ``random_seed``."""
    s.plant.floor_seed = int(floor_seed)
    s.plant.robot_seed = (-1 if floor_seed < 0
                          else ROBOT_SEED_BASE + int(floor_seed) - FLOOR_SEED_BASE)

#: A refinement run's seed is its force-rise run's plus this (tuning seeds).
REFINE_SEED_OFFSET = 5
#: The refinement is trusted only when its runs agree: the largest of their
#: ratios m̂_i / m_i at most this fraction above the smallest; otherwise the
#: force-rise fit stays (a run whose estimator found a wrong level would set
#: the floor's mu alone).
REFINE_AGREEMENT = 0.2
#: How long a refinement run walks after its load [s] (quick: 4 s): the
#: estimator's later re-estimates settle within it.
REFINE_AFTER_S = 10.0

#: When an identification run's known load is put on: the first step boundary
#: at or after this [s] (the robustness study's 7.65 s).
IDENTIFY_LOAD_TIME = 7.65


@dc.dataclass
class IdentifyRun:
    """One known-load run of a floor's mu identification.

    Args:
        floor: the floor's index k (``plant.floor_seed = FLOOR_SEED_BASE + k``).
        load_kg: the known load, put on at a step boundary [kg].
        seed: the run's ``random_seed`` (a tuning seed).
        quick: 2-step windows and a shorter walk (``common._shorten``).
        scenario: the scenario file walked (its walk, floor kind and robot side).
        realistic: replace the file's plant with ``PlantConfig.realistic()``
            (for files without ``plant: {preset: realistic}``).
        surface: a label of the floor kind the fit is for ("flat", "carpet").
        compensate: the controller told the known load when it is put on
            (``scheduler.trigger: time``, ``mass_source: given``) instead of
            no compensation (``trigger: none``, the default).
        estimate: a refinement run: the scenario's own robot side (its
            estimator and scheduler) finds and compensates the load, which
            the robot is not told; ``compensate`` is then ignored.
        mu: the robot's mu (``robot.mu``) in a refinement run (None: the
            scenario's).
    """

    floor: int
    load_kg: float
    seed: int
    quick: bool = False
    scenario: str = "study_robustness.yaml"
    realistic: bool = False
    surface: str = "flat"
    compensate: bool = False
    estimate: bool = False
    mu: float | None = None


def identify_scenario(run: IdentifyRun):
    """The scenario of one identification run: ``run.scenario`` with its
    schedule replaced by the known load at a step boundary, no compensation
    (``run.compensate``: the known load compensated from its time on), the
    floor's seed; the walk ends with the after-window."""
    from cartpush_drake.gait import FootstepPlan
    from cartpush_drake.realism import PlantConfig
    from cartpush_drake.scenario import load_scenario

    s = load_scenario(run.scenario)
    if run.realistic:
        s.plant = PlantConfig.realistic()
    s.random_seed = run.seed
    place_on_floor(s, FLOOR_SEED_BASE + run.floor)
    if not run.estimate:
        s.scheduler.trigger = "none"
    s.estimator.calibration_file = ""
    s.load.events = []
    if run.quick:
        _shorten(s)
    else:
        b = FootstepPlan(s.walk, IDENTIFY_LOAD_TIME + 10.0).step_boundaries()
        s.load.time = float(b[b >= IDENTIFY_LOAD_TIME - 1e-9][0])
    s.load.mass_kg = run.load_kg
    if run.estimate:
        if run.mu is not None:
            s.robot.mu = float(run.mu)
        s.duration = s.load.time + (4.0 if run.quick else REFINE_AFTER_S)
    elif run.compensate:
        s.scheduler.trigger, s.scheduler.trigger_time = "time", s.load.time
        s.scheduler.mass_source, s.scheduler.given_mass_kg = "given", run.load_kg
    if not run.quick and not run.estimate:
        s.duration = windows_for(s, FootstepPlan(s.walk, s.duration + 10.0))["after"][1] + 0.05
    kind = "refine" if run.estimate else "identify"
    s.name = f"{kind}_{run.surface}_floor{run.floor}_{run.load_kg:g}kg"
    s.validate()
    return s


def identify_case(run: IdentifyRun) -> dict:
    """Simulates one identification run: the window means of the observer's
    per-tick push (``force_raw`` x) and of the true push before and after the
    load [N], their rises, and the plant's true ``plant_c_rr``; a refinement
    run (``run.estimate``): the estimator's last estimate
    (``mass_estimate_kg`` [kg]), valid when the run walked to its end (its
    log within 50 ms of it) without a fall and published one."""
    from cartpush_drake.evaluation.metrics import window_mean
    from cartpush_drake.simulation import simulate

    s = identify_scenario(run)

    def probes(builder, measured, stack):
        return {"force_raw": stack.observer.GetOutputPort("force_raw")}

    r = simulate(s, probes=None if run.estimate else probes)
    m, t = r.metrics, r.series["t"]
    rec = {"surface": run.surface, "floor": run.floor, "floor_seed": FLOOR_SEED_BASE + run.floor,
           "load_kg": run.load_kg, "seed": run.seed, "scenario": run.scenario,
           "compensated": run.compensate and not run.estimate,
           "fell": bool(m["fell"]), "plant_c_rr": m.get("plant_c_rr")}
    if run.estimate:
        est = m.get("mass_estimate_kg")
        rec.update(mu_robot=run.mu, load_time_s=s.load.time, mass_estimate_kg=est,
                   valid=bool(not m["fell"] and t[-1] >= s.duration - 0.05
                              and est is not None and est > 0.0))
        return rec
    w = windows_for(s, r.plan)
    rec["windows_s"] = {k: list(v) for k, v in w.items()}
    rec["valid"] = bool(not m["fell"] and t[-1] >= w["after"][1] - 1e-6)
    if rec["valid"]:
        f = [window_mean(t, r.series["force_raw"][0], w[k]) for k in ("before", "after")]
        ft = [window_mean(t, r.series["force_true"][0], w[k]) for k in ("before", "after")]
        rec.update(force_before_N=f[0], force_after_N=f[1], delta_force_N=f[1] - f[0],
                   delta_force_true_N=ft[1] - ft[0])
    return rec


def identify_floor(floor: int, recs: list[dict], surface: str = "flat") -> dict:
    """A floor's entry: mu by least squares on its valid known-load runs, its
    standard error, the plant's true coefficient (``plant_c_rr`` of the runs'
    metrics) and the relative error; mu ``None`` when no run is valid."""
    valid = [r for r in recs if r["valid"]]
    c_rr = [r["plant_c_rr"] for r in recs if r["plant_c_rr"] is not None]
    entry = {"surface": surface, "floor": floor, "floor_seed": FLOOR_SEED_BASE + floor,
             "plant_c_rr": c_rr[0] if c_rr else None,
             "plant_c_rr_consistent": len({round(c, 12) for c in c_rr}) <= 1,
             "mu_identified": None, "mu_standard_error": None, "mu_error_rel": None,
             "mu_from_true_push": None, "runs": recs}
    if valid:
        mass = [r["load_kg"] for r in valid]
        zeros = [0.0] * len(valid)
        mu, se = fit_mu(mass, [r["delta_force_N"] for r in valid], zeros)
        entry["mu_identified"] = mu
        entry["mu_standard_error"] = None if math.isnan(se) else se
        entry["mu_from_true_push"] = fit_mu(mass, [r["delta_force_true_N"] for r in valid],
                                            zeros)[0]
        if entry["plant_c_rr"]:
            entry["mu_error_rel"] = mu / entry["plant_c_rr"] - 1.0
    return entry


def identify_all(ident: list[IdentifyRun], recs: list[dict]) -> dict:
    """``{(surface, floor): identify_floor(...)}`` of the runs ``ident`` and their
    records ``recs`` (in the same order)."""
    keys = list(dict.fromkeys((r.surface, r.floor) for r in ident))
    return {k: identify_floor(k[1], [rec for run, rec in zip(ident, recs, strict=True)
                                     if (run.surface, run.floor) == k], k[0])
            for k in keys}


def refine_runs(ident: list[IdentifyRun], floors: dict) -> list[IdentifyRun]:
    """The refinement runs of the force-rise runs ``ident``: each walked again
    with its known load unannounced (``estimate``), the robot told its
    floor's fit (``floors``, :func:`identify_all`'s; None: the scenario's mu),
    on the seed :data:`REFINE_SEED_OFFSET` on."""
    return [dc.replace(r, seed=r.seed + REFINE_SEED_OFFSET, estimate=True, compensate=False,
                       mu=floors[(r.surface, r.floor)]["mu_identified"]) for r in ident]


def refined_floor(entry: dict, recs: list[dict]) -> dict:
    """``entry`` (a floor's force-rise fit, :func:`identify_floor`) with its mu
    scaled by the least-squares ratio of the refinement runs' estimates to
    their known loads, ``Σ m̂_i m_i / Σ m_i²`` over the valid runs ``recs``
    (the ratio of the fit that makes ``m̂_i ≈ m_i``; none valid: unchanged).
    Keeps the force-rise fit as ``mu_force_rise`` and the ratio as
    ``refine_ratio``; ``mu_error_rel`` is the refined mu's. When the valid
    runs' own ratios ``m̂_i / m_i`` disagree (the largest more than
    :data:`REFINE_AGREEMENT` above the smallest) the fit is left unrefined
    and ``refine_rejected`` says why. ``mass_calibration`` (refined only,
    else empty): the pairs ``[m̂_i / ratio, m_i]`` by load, what the refined
    mu's estimates of the known loads would be (an estimate scales as
    1 / mu) against the loads, for ``estimator.mass_calibration`` (empty
    when they do not grow with the loads, or two runs share a load)."""
    out = dict(entry, mu_force_rise=entry["mu_identified"], refine_ratio=None,
               refine_rejected=None, refine_runs=recs, mass_calibration=[])
    valid = [r for r in recs if r["valid"]]
    if not valid or entry["mu_identified"] is None:
        return out
    m = np.array([r["load_kg"] for r in valid])
    est = np.array([r["mass_estimate_kg"] for r in valid])
    each = est / m
    if each.max() > (1.0 + REFINE_AGREEMENT) * each.min():
        out["refine_rejected"] = (
            "the runs' ratios " + ", ".join(f"{x:.3f}" for x in each) + " disagree by more "
            f"than {100 * REFINE_AGREEMENT:g} %: the force-rise fit is kept")
        return out
    ratio = float(m @ est / (m @ m))
    mu = float(entry["mu_identified"]) * ratio
    pairs = [[float(e / ratio), float(k)] for k, e in sorted(zip(m, est, strict=True))]
    try:  # a calibration needs estimates that grow with the loads
        validate_calibration(pairs, "mass_calibration")
    except ValueError:
        pairs = []
    out.update(mu_identified=mu, refine_ratio=ratio, mass_calibration=pairs)
    if entry["mu_standard_error"] is not None:
        out["mu_standard_error"] = entry["mu_standard_error"] * ratio
    if entry["plant_c_rr"]:
        out["mu_error_rel"] = mu / entry["plant_c_rr"] - 1.0
    return out


def identify_refined(ident: list[IdentifyRun], run_all, desc: str) -> dict:
    """The floors of the runs ``ident``, identified and refined:
    ``{(surface, floor): entry}``, the force-rise fit (:func:`identify_all`)
    scaled by its refinement runs (:func:`refine_runs`,
    :func:`refined_floor`). ``run_all(fn, items, desc)`` maps the runs (the
    studies' ``pool_map``)."""
    floors = identify_all(ident, run_all(identify_case, ident, f"{desc}: floors' mu"))
    refine = refine_runs(ident, floors)
    recs = run_all(identify_case, refine, f"{desc}: floors' mu refined")
    return {k: refined_floor(v, [rec for run, rec in zip(refine, recs, strict=True)
                                 if (run.surface, run.floor) == k])
            for k, v in floors.items()}
