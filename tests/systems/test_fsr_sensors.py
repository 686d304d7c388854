"""The sensor-error models of issue 5: encoder quantisation, random FSR gain
errors, FSR noise/quantisation/bias, the IMU's orientation (tilt) bias; all
seeded, and the study scenario's defaults."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import nao_on_flat_ground
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.robots import nao as N
from cartpush_drake.scenario import load_scenario
from cartpush_drake.systems.encoders import ENCODER_12BIT, EncoderConfig, JointEncoders
from cartpush_drake.systems.fsr_sensors import FsrSensors, FsrSensorsConfig
from cartpush_drake.systems.imu import Imu, ImuConfig
from cartpush_drake.systems.kinematic_com import KinematicCom

STUDY = load_scenario(DIAGRAMS_DIR / "study_mass_accuracy.yaml")
TILT = [math.radians(0.25), math.radians(0.5), 0.0]


def test_encoder_quantisation():
    """12-bit encoders: one count is 2π/4096 = 0.0879°; every reading is a
    whole number of counts within half a count of the truth; an offset is
    added before quantising; ideal encoders pass the angles through."""
    assert math.degrees(ENCODER_12BIT) == pytest.approx(0.0879, abs=1e-4)
    q = np.random.default_rng(0).uniform(-2.0, 2.0, 26)
    enc = JointEncoders(26, EncoderConfig(resolution=ENCODER_12BIT))
    ctx = enc.CreateDefaultContext()
    enc.joint_positions_true_input.FixValue(ctx, q)
    r = enc.joint_positions_output.Eval(ctx)
    counts = r / ENCODER_12BIT
    assert np.allclose(counts, np.round(counts), atol=1e-9)
    assert np.max(np.abs(r - q)) <= ENCODER_12BIT / 2 + 1e-12
    assert np.max(np.abs(r - q)) > 0.3 * ENCODER_12BIT  # it does quantise
    off = [0.01] * 26
    enc2 = JointEncoders(26, EncoderConfig(resolution=ENCODER_12BIT, offset=off))
    c2 = enc2.CreateDefaultContext()
    enc2.joint_positions_true_input.FixValue(c2, q)
    assert np.allclose(enc2.joint_positions_output.Eval(c2), enc.quantize(q + 0.01))
    ideal = JointEncoders(26)
    c3 = ideal.CreateDefaultContext()
    ideal.joint_positions_true_input.FixValue(c3, q)
    assert np.array_equal(ideal.joint_positions_output.Eval(c3), q)
    assert not EncoderConfig().active and EncoderConfig(resolution=1e-3).active
    with pytest.raises(ValueError):
        JointEncoders(26, EncoderConfig(offset=[0.0] * 3))


def _standing(fsr_configs: dict, imu_configs: dict, duration: float = 0.3):
    """NAO standing on a half-space with the given FSR/IMU models and 12-bit
    encoders; returns (plant, context, systems)."""
    builder = DiagramBuilder()
    plant, scene_graph, nao = nao_on_flat_ground(builder)
    q0 = N.standing_positions(plant, nao)
    plant.SetDefaultPositions(nao, q0)
    src = builder.AddSystem(ConstantVectorSource(N.desired_state_for(plant, nao, q0)))
    builder.Connect(src.get_output_port(), plant.get_desired_state_input_port(nao))
    systems = {}
    for key, (cfg, seed) in fsr_configs.items():
        s = systems[key] = builder.AddSystem(FsrSensors(plant, scene_graph, nao, cfg, seed=seed))
        builder.Connect(plant.get_contact_results_output_port(), s.contact_results_input_port)
    for key, (cfg, seed) in imu_configs.items():
        s = systems[key] = builder.AddSystem(Imu(plant, nao, cfg, seed=seed))
        builder.Connect(plant.get_body_poses_output_port(), s.GetInputPort("body_poses"))
        builder.Connect(plant.get_body_spatial_velocities_output_port(),
                        s.GetInputPort("body_spatial_velocities"))
        builder.Connect(plant.get_body_spatial_accelerations_output_port(),
                        s.GetInputPort("body_spatial_accelerations"))
    sel = builder.AddSystem(MatrixGain(KinematicCom.encoder_selector(plant, nao)))
    builder.Connect(plant.get_state_output_port(nao), sel.get_input_port())
    enc = systems["encoders"] = builder.AddSystem(JointEncoders(26, STUDY.sensors.encoders))
    builder.Connect(sel.get_output_port(), enc.joint_positions_true_input)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(duration)
    return plant, nao, sim.get_context(), systems


@pytest.fixture(scope="module")
def standing():
    fsr = STUDY.sensors.fsr
    gain = FsrSensorsConfig(gain_error_range=0.1)
    imu_bias = ImuConfig(orientation_bias=TILT)
    return _standing(
        {"ideal": (None, 0), "a": (fsr, 5), "b": (fsr, 5), "c": (fsr, 6),
         "g1": (gain, 3), "g2": (gain, 3), "g3": (gain, 4)},
        {"imu_ideal": (None, 0), "imu_tilt": (imu_bias, 0),
         "imu_a": (STUDY.sensors.imu, 2), "imu_b": (STUDY.sensors.imu, 2)})


def _out(standing, key, port):
    _, _, ctx, s = standing
    sys = s[key]
    return sys.GetOutputPort(port).Eval(sys.GetMyContextFromRoot(ctx)).copy()


def test_fsr_noise_quantisation_bias_are_seeded(standing):
    """The study's FSR model (0.3 N noise, +1 N on LFsrFL, 0.025 N steps):
    same seed → identical readings, another seed → different; every reading
    is a whole number of 0.025 N steps; the biased sensor reads ≈ 1 N above
    the ideal one (within 4σ of the noise) and the others within 4σ."""
    a, b, c = (_out(standing, k, "fsr_forces") for k in "abc")
    ideal = _out(standing, "ideal", "fsr_forces")
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    q = STUDY.sensors.fsr.quantization
    assert np.allclose(a / q, np.round(a / q), atol=1e-9)
    d = a - ideal
    assert d[0] == pytest.approx(1.0, abs=4 * 0.3 + q)
    assert np.max(np.abs(d[1:])) < 4 * 0.3 + q


def test_random_gain_errors(standing):
    """``gain_error_range = 0.1``: each sensor's gain is drawn once in
    [0.9, 1.1] from the seed (same seed, same gains; another seed, others),
    and a noise-free reading is exactly gain × the ideal force."""
    _, _, _, s = standing
    g1, g2, g3 = (np.array(s[k].gains) for k in ("g1", "g2", "g3"))
    assert np.array_equal(g1, g2) and not np.array_equal(g1, g3)
    assert np.all(np.abs(g1 - 1.0) <= 0.1) and np.std(g1) > 0.02
    ideal = _out(standing, "ideal", "fsr_forces")
    assert np.allclose(_out(standing, "g1", "fsr_forces"), g1 * ideal, rtol=1e-12, atol=1e-12)
    assert FsrSensorsConfig().gain_error_range == 0.0  # default: ideal


def test_imu_orientation_bias(standing):
    """An orientation bias (0.25° roll, 0.5° pitch) rotates the orientation
    output by exactly that rotation in the torso frame (R_idealᵀ R_biased =
    R_bias), while the accelerometer and gyro readings are unchanged."""
    qi = _out(standing, "imu_ideal", "orientation")
    qb = _out(standing, "imu_tilt", "orientation")
    from pydrake.common.eigen_geometry import Quaternion

    Ri = RotationMatrix(Quaternion(qi / np.linalg.norm(qi)))
    Rb = RotationMatrix(Quaternion(qb / np.linalg.norm(qb)))
    R_bias = RotationMatrix(RollPitchYaw(TILT))
    assert np.allclose((Ri.inverse() @ Rb).matrix(), R_bias.matrix(), atol=1e-9)
    for port in ("linear_acceleration", "angular_velocity"):
        assert np.array_equal(_out(standing, "imu_ideal", port),
                              _out(standing, "imu_tilt", port))
    plant, nao, _, _ = standing
    with pytest.raises(ValueError):
        Imu(plant, nao, ImuConfig(orientation_bias=[0.1]))


def test_imu_noise_is_seeded(standing):
    """The study's IMU model: same seed → identical outputs."""
    for port in ("linear_acceleration", "angular_velocity", "orientation"):
        assert np.array_equal(_out(standing, "imu_a", port), _out(standing, "imu_b", port))
    assert not np.array_equal(_out(standing, "imu_a", "linear_acceleration"),
                              _out(standing, "imu_ideal", "linear_acceleration"))


def test_encoders_in_the_standing_robot(standing):
    """The 12-bit encoders read the standing robot's 26 joints in whole
    counts, within half a count of the true angles."""
    plant, nao, ctx, s = standing
    enc = s["encoders"]
    r = enc.joint_positions_output.Eval(enc.GetMyContextFromRoot(ctx))
    pc = plant.GetMyContextFromRoot(ctx)
    true = [plant.GetJointByName(n, nao).get_angle(pc) for n in N.JOINT_NAMES]
    assert np.max(np.abs(r - true)) <= ENCODER_12BIT / 2 + 1e-12
    assert np.allclose(r / ENCODER_12BIT, np.round(r / ENCODER_12BIT), atol=1e-9)


def test_study_defaults_are_the_documented_figures():
    """The study scenario's default sensor errors are those documented in
    diagrams/study_mass_accuracy.yaml: FSR 0.3 N noise, one +1 N bias, 0.025 N
    steps; IMU 0.05 m/s² noise and bias, 0.01 rad/s gyro noise, 0.1°
    orientation noise, 0.25°/0.5° roll/pitch bias; 12-bit encoders; tare on."""
    f, i, e, t = (STUDY.sensors.fsr, STUDY.sensors.imu, STUDY.sensors.encoders,
                  STUDY.sensors.tare)
    assert f.noise_std == 0.3 and f.bias == [1.0] + [0.0] * 7 and f.quantization == 0.025
    assert i.accel_noise_std == 0.05 and i.accel_bias == [0.05] * 3
    assert i.gyro_noise_std == 0.01
    assert math.degrees(i.orientation_noise_std) == pytest.approx(0.1)
    assert np.allclose(np.degrees(i.orientation_bias), [0.25, 0.5, 0.0])
    assert e.resolution == pytest.approx(ENCODER_12BIT)
    assert t.enabled and t.source == "plan"
