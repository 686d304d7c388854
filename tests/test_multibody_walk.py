"""A short multibody walk pushing the cart, and the diagram's sensor wiring.

The long runs (30 s walks, the load-shift figures) are in
``benchmarks/bench_walk.py``.
"""

import numpy as np
import pytest

from cartpush_drake import nao as nao_model
from cartpush_drake.gait import FootstepPlan, WalkConfig
from cartpush_drake.multibody import (
    MultibodyConfig,
    build_multibody_diagram,
    foot_slip_per_stance,
    observer_estimator_factory,
    run_multibody,
    walk_summary,
)
from cartpush_drake.preview import PreviewConfig
from cartpush_drake.systems.force_observer import ForceObserverConfig
from cartpush_drake.systems.gain_scheduler import SchedulerConfig
from cartpush_drake.systems.kinematic_com import KinematicCom
from cartpush_drake.systems.mass_estimator import MassEstimatorConfig

DURATION = 5.0  # [s]: 1.5 s stand, then 4 steps


def _walk():
    return WalkConfig(step_length=0.03, zmp_forward_offset=0.015)


@pytest.fixture(scope="module")
def short_walk():
    walk = _walk()
    steps = FootstepPlan(walk, DURATION).step_boundaries()
    factory = observer_estimator_factory(ForceObserverConfig(),
                                         MassEstimatorConfig(), steps)
    diagram, handles = build_multibody_diagram(
        walk, PreviewConfig(), SchedulerConfig(), MultibodyConfig(),
        duration=DURATION, estimator_factory=factory)
    run = run_multibody(diagram, handles, duration=DURATION)
    return diagram, handles, run


def test_short_walk_with_cart(short_walk):
    """5 s (4 steps of 3 cm) pushing the cart: no fall, torso tilt < 2°, no
    stance slips more than 1 mm, the feet advance ≥ 8 cm and the cart rolls
    forward with them, the whole-body CoM tracks the plan to < 1 cm RMS."""
    _, handles, run = short_walk
    s = walk_summary(run, handles.plan)
    assert not s["fell"]
    assert s["sim_time_s"] == pytest.approx(DURATION)
    assert s["torso_tilt_max_deg"] < 2.0
    assert s["slip_max_per_stance_m"] < 1e-3
    assert s["walked_m"] > 0.08
    cart_x = run.log["cart_x"]
    assert cart_x[-1] - cart_x[0] > 0.07
    assert max(s["com_tracking_rms_m"]) < 0.01
    # the FSRs carry the robot's weight (the handle passes no vertical force)
    m = run.log["t"] > 0.5
    assert run.log["fsr_total"][m].mean() == pytest.approx(
        nao_model.TOTAL_MASS * 9.81, rel=0.05)


def test_logged_signals_have_one_row_per_tick(short_walk):
    """Every logged signal has one row per 10 ms tick, with the sizes of the
    public interface."""
    _, _, run = short_walk
    n = int(round(DURATION / 0.01))
    sizes = {"zmp_measured": 2, "zmp_plan": 2, "support_plan": 2,
             "support_measured": 2, "com_plan": 6, "com_true": 3,
             "com_measured": 3, "push_true": 3, "foot_forces": 2, "feet": 6,
             "feet_target": 6, "torso_pos": 3}
    for name, size in sizes.items():
        assert run.log[name].shape == (n, size), name
    for name in ("t", "torso_tilt_deg", "fsr_total", "hand_height", "cart_x",
                 "w_left", "scheduled_mass", "load_true"):
        assert run.log[name].shape == (n,), name
    assert run.log["force_estimate"].shape == (n, 2)
    assert run.log["mass_estimate"].shape == (n,)
    assert foot_slip_per_stance(run.log, short_walk[1].plan).size >= 4


def test_measured_com_matches_truth(short_walk):
    """KinematicCom (encoders + IMU + FSRs only) gives c − p within 2 mm of the
    true CoM minus the FSR ZMP, and a hand height within 2 mm of the truth."""
    _, handles, run = short_walk
    log = run.log
    m = log["t"] > 0.5
    d_meas = log["com_measured"][m, :2] - log["zmp_measured"][m]
    d_true = log["com_true"][m, :2] - log["zmp_measured"][m]
    # the true CoM is sampled after the tick, the measurement at the tick
    assert np.sqrt(np.mean((d_meas - d_true) ** 2)) < 2e-3
    assert np.median(log["hand_height"][m]) == pytest.approx(handles.hand_height,
                                                             abs=2e-3)


# Systems whose inputs must carry measured signals only.
_CONTROL = ("walking_ik", "preview_controller", "gain_scheduler", "zmp_reference",
            "kinematic_com", "force_observer", "mass_estimator")
# What the NAO measures (sensor systems) and the controllers' own outputs.
_ALLOWED_SOURCES = set(_CONTROL) | {"fsr_sensors", "imu", "joint_encoders",
                                    "no_mass_estimate", "no_estimate_count"}


def test_wiring_uses_measured_signals_only(short_walk):
    """Walks the diagram's connections: every input of the observer,
    estimator, scheduler, preview, walking IK and KinematicCom comes from a
    sensor (FSRs, IMU, encoders) or another controller system, never from the
    plant (state, reaction forces) directly; the encoders select the 26 joint
    angles and none of the floating base's 13 state entries."""
    diagram, handles, _ = short_walk
    checked = 0
    for (dst, _), (src, src_port) in diagram.connection_map().items():
        if dst.get_name() in _CONTROL:
            assert src.get_name() in _ALLOWED_SOURCES, (
                f"{dst.get_name()} reads {src.get_name()}."
                f"{src.get_output_port(src_port).get_name()}")
            checked += 1
    names = {dst.get_name() for (dst, _) in diagram.connection_map()}
    assert {"force_observer", "mass_estimator"} <= names
    assert checked >= 18
    S = KinematicCom.encoder_selector(handles.plant, handles.nao)
    nq = handles.plant.num_positions(handles.nao)
    assert S.shape == (26, nq + handles.plant.num_velocities(handles.nao))
    assert np.all(S[:, :7] == 0.0) and np.all(S[:, nq:] == 0.0)
    assert np.all(S.sum(axis=1) == 1.0)
    encoders = handles.systems["encoders"]
    assert np.array_equal(encoders.D(), S)


def test_shove_reports_a_clean_fall():
    """A 40 N lateral shove on the torso for 0.1 s at t = 2 s topples the robot:
    the run stops at the fall (tilt > 30°) within 1 s of the shove, without an
    exception, and the logs end at the fall time."""
    mb = MultibodyConfig(shove_time=2.0, shove_duration=0.1, shove_force=[0.0, 40.0])
    diagram, handles = build_multibody_diagram(
        _walk(), PreviewConfig(), SchedulerConfig(), mb, duration=4.0)
    run = run_multibody(diagram, handles, duration=4.0)
    assert run.fell
    assert 2.0 < run.fall_time < 3.0
    assert run.sim_time == pytest.approx(run.fall_time)
    assert run.log["t"][-1] == pytest.approx(run.fall_time)
    assert run.log["torso_tilt_deg"][-1] > mb.fall_tilt_deg
    assert run.log["torso_tilt_deg"][run.log["t"] < 2.0].max() < 1.0


def test_wiring_with_realistic_sensors_uses_measured_signals_only():
    """The study scenario (FSR noise and bias, IMU noise, bias and tilt bias,
    12-bit encoders, in-air FSR tare): the controllers and estimators still read
    only sensors, the encoder quantiser and the tare, never the plant."""
    from cartpush_drake import DIAGRAMS_DIR
    from cartpush_drake.config import load_scenario
    from cartpush_drake.multibody_run import build

    scenario = load_scenario(DIAGRAMS_DIR / "study_mass_accuracy.yaml")
    assert scenario.sensors.tare.enabled and scenario.sensors.encoders.resolution > 0
    diagram, _ = build(scenario)
    allowed = _ALLOWED_SOURCES | {"encoder_quantizer", "fsr_tare"}
    names = set()
    for (dst, _), (src, src_port) in diagram.connection_map().items():
        names.add(src.get_name())
        if dst.get_name() in _CONTROL or dst.get_name() in ("encoder_quantizer", "fsr_tare"):
            assert src.get_name() in allowed, (
                f"{dst.get_name()} reads {src.get_name()}."
                f"{src.get_output_port(src_port).get_name()}")
    assert {"encoder_quantizer", "fsr_tare"} <= names
