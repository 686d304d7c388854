"""Imu: ports, the accelerometer, gyro and orientation of the standing robot
and with fixed inputs, the seeded noise (also the study scenario's) and the
orientation bias."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import TILT, plant_and_builder, study_out
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialAcceleration, SpatialVelocity

from cartpush_drake.robots import nao as N
from cartpush_drake.systems.imu import Imu, ImuConfig


def test_imu_port_names_and_sizes(standing):
    """Imu has inputs body_poses, body_spatial_velocities,
    body_spatial_accelerations and outputs angular_velocity (3),
    linear_acceleration (3), orientation (4, wxyz) and roll_pitch_yaw (3)."""
    imu = standing["imus"]["ideal"]
    assert [imu.get_input_port(i).get_name() for i in range(imu.num_input_ports())
            ] == ["body_poses", "body_spatial_velocities",
                  "body_spatial_accelerations"]
    sizes = {imu.get_output_port(i).get_name(): imu.get_output_port(i).size()
             for i in range(imu.num_output_ports())}
    assert sizes == {"angular_velocity": 3, "linear_acceleration": 3,
                     "orientation": 4, "roll_pitch_yaw": 3}
    assert imu.p_TA == pytest.approx([-0.008, 0.00606, 0.027], abs=1e-12)


def test_imu_reads_g_when_standing(standing):
    """Standing still, the accelerometer reads +9.81 m/s² up (± 0.02) in the
    torso frame, the gyro < 0.01 rad/s, and the orientation is the torso's
    (± 1e-4 rad: the output is the sample taken at the last 10 ms tick)."""
    out, imu = standing["out"], standing["imus"]["ideal"]
    plant, nao, ctx = standing["plant"], standing["nao"], standing["ctx"]
    R_WT = plant.GetBodyByName(N.TORSO_BODY, nao).EvalPoseInWorld(ctx).rotation()
    f = out(imu, "linear_acceleration")
    assert np.linalg.norm(f) == pytest.approx(9.81, abs=0.02)
    assert R_WT.multiply(f) == pytest.approx([0, 0, 9.81], abs=0.02)
    assert np.abs(out(imu, "angular_velocity")).max() < 0.01
    q = out(imu, "orientation")
    assert abs(np.dot(q, R_WT.ToQuaternion().wxyz())) == pytest.approx(1.0, abs=1e-8)
    assert out(imu, "roll_pitch_yaw") == pytest.approx(
        RollPitchYaw(R_WT).vector(), abs=1e-4)


def test_imu_noise_is_seeded(standing):
    """Two noisy IMUs with the same seed give identical outputs, which differ
    from the ideal ones by a few sigma."""
    out, imus = standing["out"], standing["imus"]
    for port, sigma in (("angular_velocity", 0.01), ("linear_acceleration", 0.05)):
        a, b = out(imus["a"], port), out(imus["b"], port)
        assert np.array_equal(a, b)
        d = np.abs(a - out(imus["ideal"], port))
        assert d.max() > 0 and d.max() < 5 * sigma + 0.001


def test_imu_kinematics_with_fixed_inputs():
    """Torso pitched 0.3 rad spinning at 2 rad/s about world z with no
    angular acceleration: the accelerometer reads R_TW (ω×(ω×r) + g↑), the
    gyro R_TW ω, and the quaternion is the torso's."""
    _, plant, _, nao = plant_and_builder()
    imu = Imu(plant, nao)
    ctx = imu.CreateDefaultContext()
    nb = plant.num_bodies()
    torso = int(plant.GetBodyByName(N.TORSO_BODY, nao).index())
    R_WT = RotationMatrix.MakeYRotation(0.3)
    w_W = np.array([0.0, 0.0, 2.0])
    poses = [RigidTransform()] * nb
    poses[torso] = RigidTransform(R_WT, [0.1, 0.2, 0.3])
    vels = [SpatialVelocity.Zero()] * nb
    vels[torso] = SpatialVelocity(w=w_W, v=[0.5, 0, 0])
    accs = [SpatialAcceleration.Zero()] * nb
    imu.GetInputPort("body_poses").FixValue(ctx, poses)
    imu.GetInputPort("body_spatial_velocities").FixValue(ctx, vels)
    imu.GetInputPort("body_spatial_accelerations").FixValue(ctx, accs)
    values = imu.EvalUniquePeriodicDiscreteUpdate(ctx)
    r_W = R_WT.multiply(imu.p_TA)
    a_WA = np.cross(w_W, np.cross(w_W, r_W))
    expected = R_WT.inverse().multiply(a_WA + [0, 0, 9.81])
    assert values.get_vector(1).value() == pytest.approx(expected, abs=1e-12)
    assert values.get_vector(0).value() == pytest.approx(
        R_WT.inverse().multiply(w_W), abs=1e-12)
    assert values.get_vector(2).value() == pytest.approx(
        R_WT.ToQuaternion().wxyz(), abs=1e-12)
    assert values.get_vector(3).value()[1] == pytest.approx(0.3, abs=1e-12)
    assert math.isclose(np.linalg.norm(values.get_vector(2).value()), 1.0)


def test_imu_orientation_bias(study_standing):
    """An orientation bias (0.25° roll, 0.5° pitch) rotates the orientation
    output by exactly that rotation in the torso frame (R_idealᵀ R_biased =
    R_bias), while the accelerometer and gyro readings are unchanged."""
    qi = study_out(study_standing, "imu_ideal", "orientation")
    qb = study_out(study_standing, "imu_tilt", "orientation")
    from pydrake.common.eigen_geometry import Quaternion

    Ri = RotationMatrix(Quaternion(qi / np.linalg.norm(qi)))
    Rb = RotationMatrix(Quaternion(qb / np.linalg.norm(qb)))
    R_bias = RotationMatrix(RollPitchYaw(TILT))
    assert np.allclose((Ri.inverse() @ Rb).matrix(), R_bias.matrix(), atol=1e-9)
    for port in ("linear_acceleration", "angular_velocity"):
        assert np.array_equal(study_out(study_standing, "imu_ideal", port),
                              study_out(study_standing, "imu_tilt", port))
    plant, nao, _, _ = study_standing
    with pytest.raises(ValueError):
        Imu(plant, nao, ImuConfig(orientation_bias=[0.1]))


def test_imu_study_noise_is_seeded(study_standing):
    """The study's IMU model: same seed → identical outputs."""
    for port in ("linear_acceleration", "angular_velocity", "orientation"):
        assert np.array_equal(study_out(study_standing, "imu_a", port),
                              study_out(study_standing, "imu_b", port))
    assert not np.array_equal(study_out(study_standing, "imu_a", "linear_acceleration"),
                              study_out(study_standing, "imu_ideal", "linear_acceleration"))


def test_imu_faults_are_injected_before_the_latency():
    """With fixed kinematics and noise, against the same IMU without faults:
    a gyro drift adds size·(t − start) on each axis from its start (the other
    outputs untouched), and a dropout of ``all`` holds every output (gyro,
    accelerometer, orientation) for its size, then follows again; without
    faults no state is added."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantValueSource, LogVectorOutput

    from cartpush_drake.estimation import SensorFault

    _, plant, _, nao = plant_and_builder()
    n = plant.num_bodies()
    builder = DiagramBuilder()
    cfg = ImuConfig(gyro_noise_std=0.01, accel_noise_std=0.05, orientation_noise_std=0.002)
    faults = {"drift": [SensorFault("imu_gyro", "drift", 0.1, 0.5)],
              "drop": [SensorFault("all", "dropout", 0.1, 0.05)]}
    from pydrake.common.value import AbstractValue
    values = (AbstractValue.Make([RigidTransform(RollPitchYaw(0.1, -0.2, 0.3), [0, 0, 0.3])] * n),
              AbstractValue.Make([SpatialVelocity([0.1, 0.2, 0.3], [0, 0, 0])] * n),
              AbstractValue.Make([SpatialAcceleration([0, 0, 0], [0, 0, 0])] * n))
    logs, imus = {}, {}
    for key, f in (("ref", ()), *faults.items()):
        imu = imus[key] = builder.AddSystem(Imu(plant, nao, cfg, seed=2, faults=f))
        for i, v in enumerate(values):
            builder.Connect(builder.AddSystem(ConstantValueSource(v)).get_output_port(),
                            imu.get_input_port(i))
        logs[key] = [LogVectorOutput(imu.get_output_port(j), builder, publish_period=0.01)
                     for j in range(3)]
    sim = Simulator(builder.Build())
    sim.AdvanceTo(0.3)
    ctx = sim.get_context()
    data = {k: [log.FindLog(ctx).data() for log in v] for k, v in logs.items()}
    t = logs["ref"][0].FindLog(ctx).sample_times() - 0.01  # the tick of each sample
    on = t >= 0.1 - 1e-9
    d = data["drift"][0] - data["ref"][0]
    assert np.allclose(d[:, ~on], 0.0)
    assert d[:, on] == pytest.approx(np.tile(0.5 * (t[on] - 0.1), (3, 1)), abs=1e-9)
    assert np.array_equal(data["drift"][1], data["ref"][1])
    held = (t >= 0.1 - 1e-9) & (t < 0.15 - 1e-9)
    i0 = np.nonzero(t < 0.1 - 1e-9)[0][-1]
    for j in range(3):
        assert np.all(data["drop"][j][:, held] == data["ref"][j][:, [i0]])
        assert np.array_equal(data["drop"][j][:, t >= 0.15 - 1e-9],
                              data["ref"][j][:, t >= 0.15 - 1e-9])
    assert imus["ref"].num_discrete_state_groups() + 1 == \
        imus["drift"].num_discrete_state_groups()


def test_add_imu_matches_the_body_list_imu():
    """``add_imu`` (Drake's C++ Gyroscope and Accelerometer, the quaternion
    from the plant state, ``Imu(inputs="measurements")`` on top) against the
    body-list ``Imu`` with the same noisy config, seed, faults and a 2-tick
    latency, on a NAO that falls from a bent pose for 0.6 s: every output
    agrees to 1e-12 at every 10 ms sample, while the torso really moves
    (gyro > 0.3 rad/s) and the noise is on (the outputs differ from an ideal
    IMU's)."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

    from cartpush_drake.estimation import SensorFault
    from cartpush_drake.systems.imu import add_imu

    builder, plant, _, nao = plant_and_builder()
    q0 = N.standing_positions(plant, nao)
    plant.SetDefaultPositions(nao, q0)
    q_bent = np.array(q0, float)
    q_bent[7:] += 0.4  # every joint 0.4 rad off: the robot tips over
    src = builder.AddSystem(ConstantVectorSource(N.desired_state_for(plant, nao, q_bent)))
    builder.Connect(src.get_output_port(), plant.get_desired_state_input_port(nao))
    cfg = ImuConfig(gyro_noise_std=0.01, accel_noise_std=0.05, gyro_bias=[0.001, 0, 0],
                    accel_bias=[0.05, 0.05, 0.05], orientation_noise_std=0.002,
                    orientation_bias=TILT, latency_ticks=2)
    faults = [SensorFault("imu_gyro", "drift", 0.2, 0.5)]
    old = builder.AddSystem(Imu(plant, nao, cfg, seed=4, faults=faults))
    builder.Connect(plant.get_body_poses_output_port(), old.GetInputPort("body_poses"))
    builder.Connect(plant.get_body_spatial_velocities_output_port(),
                    old.GetInputPort("body_spatial_velocities"))
    builder.Connect(plant.get_body_spatial_accelerations_output_port(),
                    old.GetInputPort("body_spatial_accelerations"))
    new = add_imu(builder, plant, nao, cfg, seed=4, faults=faults)
    ideal = add_imu(builder, plant, nao, name="imu_ideal")
    names = ("angular_velocity", "linear_acceleration", "orientation", "roll_pitch_yaw")
    logs = {(key, p): LogVectorOutput(imu.GetOutputPort(p), builder, 0.01)
            for key, imu in (("old", old), ("new", new), ("ideal", ideal)) for p in names}
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(0.6)
    ctx = sim.get_context()

    def data(key, port):
        return logs[key, port].FindLog(ctx).data()

    for p in names:
        assert data("new", p).shape[1] >= 60
        assert np.max(np.abs(data("new", p) - data("old", p))) < 1e-12, p
        assert np.max(np.abs(data("new", p) - data("ideal", p))) > 1e-4, p
    assert np.max(np.abs(data("ideal", "angular_velocity"))) > 0.3
