"""The multibody diagram: a short walk pushing the cart, the logged series and
the wiring of the single control stack (no ground truth reaches the observer,
the estimator or the controllers).

The long runs (30 s walks, the load-shift figures) are in
``benchmarks/bench_scenarios.py``.
"""

import numpy as np
import pytest

from cartpush_drake.diagrams.multibody import make_multibody_diagram, nominal_hand_height
from cartpush_drake.diagrams.reduced import make_reduced_diagram
from cartpush_drake.evaluation.metrics import foot_slip_per_stance, walk_summary
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.scenario import load_scenario, parse_scenario
from cartpush_drake.simulation import simulate
from cartpush_drake.systems.kinematic_com import KinematicCom

DURATION = 5.0  # [s]: 1.5 s stand, then 4 steps
SHORT_WALK = f"""
profile: paper
sensors: {{preset: ideal}}
duration: {DURATION}
walk: {{step_length: 0.03, zmp_forward_offset: 0.015}}
"""


@pytest.fixture(scope="module")
def short_walk():
    """One 5 s walk (4 steps of 3 cm) pushing the empty cart, ideal sensors."""
    return simulate(parse_scenario(SHORT_WALK, "short_walk"))


def test_short_walk_with_cart(short_walk):
    """5 s (4 steps of 3 cm) pushing the cart: no fall, torso tilt < 2°, no
    stance slips more than 1 mm, the feet advance ≥ 8 cm and the cart rolls
    forward with them, the whole-body CoM tracks the plan to < 1 cm RMS, and
    the FSRs carry the robot's weight within 5 % (the handle passes no
    vertical force)."""
    s = walk_summary(short_walk)
    assert not s["fell"]
    assert s["sim_time_s"] == pytest.approx(DURATION)
    assert s["torso_tilt_max_deg"] < 2.0
    assert s["slip_max_per_stance_m"] < 1e-3
    assert s["walked_m"] > 0.08
    cart_x = short_walk.series["cart_x"]
    assert cart_x[-1] - cart_x[0] > 0.07
    assert max(s["com_tracking_rms_m"]) < 0.01
    m = short_walk.series["t"] > 0.5
    assert short_walk.series["fsr_total"][m].mean() == pytest.approx(
        nao_model.TOTAL_MASS * 9.81, rel=0.05)


def test_series_have_one_column_per_tick(short_walk):
    """Every series has one column per 10 ms tick (t = 0.01 … 5.00 s), with the
    sizes of the documented vocabulary."""
    s = short_walk.series
    n = int(round(DURATION / 0.01))
    np.testing.assert_allclose(s["t"], 0.01 * np.arange(1, n + 1), atol=1e-9)
    sizes = {"zmp_measured": 2, "zmp_plan": 2, "zmp_ref": 2, "support": 2,
             "support_measured": 2, "deviation": 2, "com_plan": 6, "com_true": 3,
             "com_measured": 3, "force_true": 2, "force_estimate": 2, "foot_forces": 2,
             "feet": 6, "feet_target": 6, "torso": 4}
    for name, size in sizes.items():
        assert s[name].shape == (size, n), name
    for name in ("torso_tilt_deg", "fsr_total", "hand_height", "cart_x", "scheduled_mass",
                 "mass_true", "mass_estimate", "trigger_time", "local_zmp_x", "local_ref_x"):
        assert s[name].shape == (n,), name
    assert foot_slip_per_stance(s["t"], s["feet"], short_walk.plan).size >= 4


def test_measured_com_matches_truth(short_walk):
    """KinematicCom (encoders + IMU + FSRs only) gives c − p within 2 mm of the
    true CoM minus the FSR ZMP, and a hand height within 2 mm of the nominal
    hand height of the arm pose."""
    s = short_walk.series
    m = s["t"] > 0.5
    d_meas = s["com_measured"][:2, m] - s["zmp_measured"][:, m]
    d_true = s["com_true"][:2, m] - s["zmp_measured"][:, m]
    assert np.sqrt(np.mean((d_meas - d_true) ** 2)) < 2e-3
    assert np.median(s["hand_height"][m]) == pytest.approx(
        nominal_hand_height(short_walk.scenario), abs=2e-3)


# Systems whose inputs must carry measured signals only.
_CONTROL = ("walking_ik", "preview_controller", "gain_scheduler", "zmp_reference",
            "kinematic_com", "fsr_zmp", "force_observer", "mass_estimator", "zmp_trim")
# What the NAO measures (sensor systems) and the controllers' own outputs
# (the footstep planner's plan included).
_ALLOWED_SOURCES = set(_CONTROL) | {"fsr_sensors", "imu", "joint_encoders", "footstep_planner"}


def _check_wiring(diagram, allowed, checked_inputs=_CONTROL) -> int:
    checked = 0
    for (dst, _), (src, src_port) in diagram.connection_map().items():
        if dst.get_name() in checked_inputs:
            assert src.get_name() in allowed, (
                f"{dst.get_name()} reads {src.get_name()}."
                f"{src.get_output_port(src_port).get_name()}")
            checked += 1
    return checked


def test_wiring_uses_measured_signals_only():
    """Walks the multibody diagram's connections: every input of the observer,
    estimator, scheduler, preview, walking IK and KinematicCom comes from a
    sensor (FSRs, IMU, encoders) or another controller system (the footstep
    planner's plan among them), never from the plant (state, reaction forces)
    or the evaluation systems (walk monitor, hand-force sensor) directly; the
    encoders select the 26 joint angles and none of the floating base's 13
    state entries."""
    built = make_multibody_diagram(parse_scenario(SHORT_WALK))
    diagram = built.diagram
    assert _check_wiring(diagram, _ALLOWED_SOURCES) >= 18
    names = {dst.get_name() for (dst, _) in diagram.connection_map()}
    assert {"force_observer", "mass_estimator", "walk_monitor",
            "hand_force_sensor"} <= names
    plant, nao = built.plant, built.parts["nao"]
    S = KinematicCom.encoder_selector(plant, nao)
    nq = plant.num_positions(nao)
    assert S.shape == (26, nq + plant.num_velocities(nao))
    assert np.all(S[:, :7] == 0.0) and np.all(S[:, nq:] == 0.0)
    assert np.all(S.sum(axis=1) == 1.0)
    assert np.array_equal(diagram.GetSubsystemByName("joint_encoders").D(), S)


def test_wiring_with_realistic_sensors_uses_measured_signals_only():
    """The study scenario (FSR noise and bias, IMU noise, bias and tilt bias,
    12-bit encoders, in-air FSR tare; the default profile's fault detection,
    FSR total and rolling gate): the controllers and estimators still read only
    sensors and what is computed from them, never the plant."""
    scenario = load_scenario("study_mass_accuracy")
    assert scenario.sensors.tare.enabled and scenario.sensors.encoders.resolution > 0
    diagram = make_multibody_diagram(scenario).diagram
    derived = ("encoder_quantizer", "fsr_tare", "fsr_fault_detector", "sensor_health",
               "fsr_total", "rolling_gate", "sample_weight_mux", "sample_weight_product")
    _check_wiring(diagram, _ALLOWED_SOURCES | set(derived), _CONTROL + derived)
    names = {src.get_name() for (src, _) in diagram.connection_map().values()}
    assert {"encoder_quantizer", "fsr_tare"} <= names


def test_reduced_wiring_reads_the_plants_measured_outputs_only():
    """The same control stack on the reduced plant: the observer and the
    estimator read only the CartLipmPlant's measured outputs (ZMP, CoM, CoM
    acceleration, lever arm), never its true ZMP, push or load (and the
    estimator the footstep planner's plan)."""
    built = make_reduced_diagram(load_scenario("reduced_observer_auto"))
    read = set()
    for (dst, _), (src, src_port) in built.diagram.connection_map().items():
        if dst.get_name() in ("force_observer", "mass_estimator"):
            read.add((src.get_name(), src.get_output_port(src_port).get_name()))
    plant_ports = {p for s, p in read if s == "cart_lipm_plant"}
    assert plant_ports == {"zmp_measured", "com_measured", "com_acc_measured", "lever_arm"}
    assert {s for s, _ in read} <= {"cart_lipm_plant", "force_observer", "footstep_planner"}
    assert ("footstep_planner", "plan") in read


def test_shove_reports_a_clean_fall():
    """A 40 N lateral shove on the torso for 0.1 s at t = 2 s topples the robot:
    the run stops at the fall (tilt > 30°) within 1 s of the shove, without an
    exception, and the series end at the fall time."""
    s = parse_scenario(SHORT_WALK.replace(f"duration: {DURATION}", "duration: 4.0") + """
multibody: {shove_time: 2.0, shove_duration: 0.1, shove_force: [0.0, 40.0]}
""")
    r = simulate(s)
    m = r.metrics
    assert m["fell"]
    assert 2.0 < m["fall_time_s"] < 3.0
    assert m["sim_time_s"] == pytest.approx(m["fall_time_s"])
    assert r.series["t"][-1] == pytest.approx(m["fall_time_s"])
    assert r.series["torso_tilt_deg"][-1] > s.multibody.fall_tilt_deg
    assert r.series["torso_tilt_deg"][r.series["t"] < 2.0].max() < 1.0


def test_a_dropped_box_lands_on_the_deck_and_rides_with_the_cart():
    """events/dropped cut to 9.5 s: the 5 kg box waits on the floor at its
    parking place, is dropped from 3 cm at 7.65 s, and 1.5 s later rests on
    the table top (its centre 5 cm above it) above the deck's centre, moving
    with the chassis; the true load in the series steps from 0 to 5 kg."""
    from pydrake.systems.framework import LeafSystem

    from cartpush_drake.robots.dropped_load import DROP_PARKING

    class BoxPosition(LeafSystem):
        def __init__(self, plant, body_index):
            super().__init__()
            self._i = int(body_index)
            self._poses = self.DeclareAbstractInputPort(
                "body_poses", plant.get_body_poses_output_port().Allocate())
            self.DeclareVectorOutputPort("p", 3, lambda ctx, out: out.SetFromVector(
                self._poses.Eval(ctx)[self._i].translation()))

    def probe(builder, measured, stack):
        plant, _ = measured.robot
        box = builder.AddSystem(BoxPosition(plant, plant.GetBodyByName("dropped_load").index()))
        builder.Connect(plant.get_body_poses_output_port(), box.get_input_port())
        return {"box": box.get_output_port()}

    s = load_scenario("events/dropped")
    s.duration = 9.5
    r = simulate(s, probes=probe)
    t, box = r.series["t"], r.series["box"]
    before = t < 7.6
    assert np.allclose(box[:2, before].T, DROP_PARKING, atol=1e-3)
    cfg = s.cart
    chassis_x = r.series["cart_x"][-1]
    assert box[2, -1] == pytest.approx(cfg.table_height + cfg.load_size[2] / 2, abs=2e-3)
    assert box[0, -1] == pytest.approx(chassis_x, abs=0.01)
    assert r.series["mass_true"][t < 7.65].max() == 0.0
    assert r.series["mass_true"][-1] == 5.0
    assert not r.metrics["fell"]
