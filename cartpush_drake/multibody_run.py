"""A multibody scenario end to end: diagram, simulation, metrics, recording.

The observer and the estimator are the same :class:`ForceObserver` and
:class:`MassEstimator` as in the reduced diagram, wired to the *measured*
signals only (FSR ZMP, kinematic CoM from the encoders and the IMU, IMU CoM
acceleration, measured hand height). Metrics use the local ZMP of the paper:
the deviation ``(ZMP_meas − S_meas) − (ZMP_plan − S_plan)`` with S the
support point on the measured (resp. planned) soles, over whole-step windows,
so that foot drift does not bias it.
"""

import math

import numpy as np

from cartpush_drake.config import Scenario
from cartpush_drake.dynamics import zmp_offset
from cartpush_drake.gait import FootstepPlan
from cartpush_drake.metrics import clean_for_json
from cartpush_drake.multibody import (
    build_multibody_diagram,
    local_zmp_deviation,
)
from cartpush_drake.multibody import (
    run_multibody as _simulate,
)
from cartpush_drake.systems.force_observer import ForceObserver
from cartpush_drake.systems.mass_estimator import MassEstimator


def observer_factory(scenario: Scenario, plan: FootstepPlan):
    """``estimator_factory`` for :func:`build_multibody_diagram`: adds the
    ForceObserver and MassEstimator on the measured signals."""
    T = scenario.preview.period

    def factory(builder, measured):
        obs = builder.AddNamedSystem("force_observer", ForceObserver(scenario.observer, T))
        est = builder.AddNamedSystem(
            "mass_estimator", MassEstimator(scenario.estimator, plan.step_boundaries(), T)
        )
        builder.Connect(measured["zmp_measured"], obs.zmp_measured_input)
        builder.Connect(measured["com_measured"], obs.com_measured_input)
        builder.Connect(measured["com_acc_measured"], obs.com_acc_measured_input)
        builder.Connect(measured["lever_arm"], obs.lever_arm_input)
        builder.Connect(obs.force_raw_output, est.force_estimate_input)
        builder.Connect(measured["com_acc_measured"], est.com_acc_measured_input)
        return (est.mass_estimate_output, est.estimate_count_output,
                {"observer": obs, "estimator": est})

    return factory


def build(scenario: Scenario, meshcat=None):
    """The multibody diagram of a scenario: ``(diagram, handles)``."""
    plan = FootstepPlan(scenario.walk, scenario.duration)
    return build_multibody_diagram(
        scenario.walk, scenario.preview, scenario.scheduler, scenario.multibody,
        scenario.cart, scenario.floor, duration=scenario.duration,
        estimator_factory=observer_factory(scenario, plan),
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
