"""A multibody scenario end to end: diagram, simulation, metrics, recording.

The observer and the estimator are the same :class:`ForceObserver` and
:class:`MassEstimator` as in the reduced diagram, wired to the *measured*
signals only (FSR ZMP, kinematic CoM from the encoders and the IMU, IMU CoM
acceleration, measured hand height). Metrics use the local ZMP of the paper:
the deviation ``(ZMP_meas − S_meas) − (ZMP_plan − S_plan)`` with S the
support point on the measured (resp. planned) soles, over whole-step windows,
so that foot drift does not bias it.
"""

import dataclasses as dc
import math

import numpy as np

from cartpush_drake.config import Scenario
from cartpush_drake.dynamics import zmp_offset
from cartpush_drake.gait import FootstepPlan
from cartpush_drake.metrics import clean_for_json
from cartpush_drake.multibody import (
    build_multibody_diagram,
    local_zmp_deviation,
    nominal_hand_points,
    observer_estimator_factory,
)
from cartpush_drake.multibody import (
    run_multibody as _simulate,
)


def nominal_hand_height(scenario: Scenario) -> float:
    """Height of the hands above the soles in the scenario's arm pose [m]."""
    p_l, p_r = nominal_hand_points(scenario.multibody)
    return float(0.5 * (p_l[2] + p_r[2]) + scenario.multibody.torso_height)


def controller_preview(scenario: Scenario):
    """The preview settings the controller uses: ``lever_arm < 0`` means the
    robot's nominal hand height (the lever arm the multibody runs measure)."""
    p = scenario.preview
    if p.lever_arm < 0:
        p = dc.replace(p, lever_arm=nominal_hand_height(scenario))
    return p


def build(scenario: Scenario, meshcat=None):
    """The multibody diagram of a scenario: ``(diagram, handles)``."""
    plan = FootstepPlan(scenario.walk, scenario.duration)
    return build_multibody_diagram(
        scenario.walk, controller_preview(scenario), scenario.scheduler, scenario.multibody,
        scenario.cart, scenario.floor, duration=scenario.duration,
        estimator_factory=observer_estimator_factory(
            scenario.observer, scenario.estimator, plan.step_boundaries(),
            scenario.preview.period),
        fsr_config=scenario.sensors.fsr, imu_config=scenario.sensors.imu,
        seed=scenario.random_seed, meshcat=meshcat,
        encoder_config=scenario.sensors.encoders, tare_config=scenario.sensors.tare,
    )


def _trigger_time(log, T: float) -> float | None:
    """First tick at which the scheduled mass left its initial value, minus one
    tick (the scheduler's ramp starts at the trigger tick)."""
    sm = log["scheduled_mass"]
    moved = np.nonzero(np.abs(sm - sm[0]) > 1e-9)[0]
    return float(log["t"][moved[0]] - T) if len(moved) else None


def run_multibody(scenario: Scenario, *, record: bool = True):
    """Simulate a multibody scenario and compute its metrics (and recording)."""
    from cartpush_drake import recording
    from cartpush_drake.simulate import RunResult, _common_metrics

    meshcat = recording.make_meshcat() if record else None
    diagram, handles = build(scenario, meshcat)
    load_time = scenario.load.time if scenario.load.mass_kg > 0 else math.inf
    run = _simulate(diagram, handles, duration=scenario.duration,
                    load_mass_kg=scenario.load.mass_kg, load_time=load_time,
                    meshcat=meshcat)
    log = run.log
    plan = handles.plan
    T = handles.period
    t = log["t"]
    d = local_zmp_deviation(log).T
    series = {
        "t": t,
        "zmp": log["zmp_measured"].T,
        "zmp_ref": log["zmp_ref"].T,
        "zmp_plan": log["zmp_plan"].T,
        "com_plan": log["com_plan"].T,
        "local_zmp_x": log["zmp_measured"][:, 0] - log["support_measured"][:, 0],
        "local_ref_x": log["zmp_plan"][:, 0] - log["support_plan"][:, 0],
        "deviation": d,
        "force_true": (log["push_true"][:, :2].T if "push_true" in log
                       else np.zeros((2, len(t)))),
        "force_estimate": log["force_estimate"].T,
        "mass_true": log["load_true"],
        "mass_estimate": log["mass_estimate"],
        "scheduled_mass": log["scheduled_mass"],
        "torso_tilt_deg": log["torso_tilt_deg"],
        "feet": log["feet"].T,
        "fsr_total": log["fsr_total"],
        "hand_height": log["hand_height"],
    }
    trigger = _trigger_time(log, T)
    fall = run.fall_time if run.fell else None
    metrics = _common_metrics(scenario, plan, t, d, series, trigger, fall, run.wall_time)
    metrics["model"] = "multibody"
    metrics["realtime_factor"] = run.realtime_factor
    mu = scenario.floor.c_rr()
    m_o = scenario.load.mass_kg
    p = scenario.preview
    z_hand = float(np.mean(log["hand_height"]))
    metrics["predicted_zmp_offset_x_m"] = -zmp_offset(m_o, mu, p.robot_mass, p.com_height)
    metrics["hand_height_m"] = z_hand
    metrics["predicted_zmp_offset_x_hand_m"] = -zmp_offset(
        m_o, mu, p.robot_mass, p.com_height, z_hand)
    html = None
    if meshcat is not None:
        recording.add_overlays(meshcat, plan, t, log["zmp_measured"], log["feet"])
        feet = log["feet"]
        recording.place_camera(meshcat, float(feet[0, 0]), float(feet[-1, 0]))
        html = recording.export_html(meshcat)
    return RunResult(scenario, clean_for_json(metrics), series, plan, recording_html=html)
