"""Tests of the FsrSensors and Imu systems."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import nao_on_flat_ground
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialAcceleration, SpatialVelocity
from pydrake.multibody.plant import (
    ContactResults,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from cartpush_drake.robots import nao as N
from cartpush_drake.systems.fsr_sensors import FSR_NAMES, FsrSensors, FsrSensorsConfig
from cartpush_drake.systems.imu import Imu, ImuConfig

NOISY = FsrSensorsConfig(noise_std=0.3, bias=(0.1,) * 8,
                         gain_error=(0.02, -0.02, 0, 0, 0, 0, 0, 0.05),
                         quantization=0.01)
IMU_NOISY = ImuConfig(gyro_noise_std=0.01, accel_noise_std=0.05,
                      gyro_bias=(0.001, 0, 0), orientation_noise_std=0.002)


def _plant_and_builder():
    builder = DiagramBuilder()
    plant, scene_graph, nao = nao_on_flat_ground(builder)
    return builder, plant, scene_graph, nao


def _connect_imu(builder, plant, imu):
    builder.Connect(plant.get_body_poses_output_port(),
                    imu.GetInputPort("body_poses"))
    builder.Connect(plant.get_body_spatial_velocities_output_port(),
                    imu.GetInputPort("body_spatial_velocities"))
    builder.Connect(plant.get_body_spatial_accelerations_output_port(),
                    imu.GetInputPort("body_spatial_accelerations"))


@pytest.fixture(scope="module")
def standing():
    """NAO standing 1 s with: ideal FSRs, two noisy FSRs with the same seed,
    one with another seed, and an ideal and two same-seed noisy IMUs."""
    builder, plant, scene_graph, nao = _plant_and_builder()
    q0 = N.standing_positions(plant, nao)
    plant.SetDefaultPositions(nao, q0)
    src = builder.AddSystem(ConstantVectorSource(N.desired_state_for(plant, nao, q0)))
    builder.Connect(src.get_output_port(), plant.get_desired_state_input_port(nao))
    fsrs = {}
    for key, cfg, seed in (("ideal", None, 0), ("a", NOISY, 7), ("b", NOISY, 7),
                           ("c", NOISY, 8)):
        fsrs[key] = builder.AddSystem(FsrSensors(plant, scene_graph, nao, cfg,
                                                 seed=seed))
        builder.Connect(plant.get_contact_results_output_port(),
                        fsrs[key].GetInputPort("contact_results"))
    imus = {}
    for key, cfg, seed in (("ideal", None, 0), ("a", IMU_NOISY, 3),
                           ("b", IMU_NOISY, 3)):
        imus[key] = builder.AddSystem(Imu(plant, nao, cfg, seed=seed))
        _connect_imu(builder, plant, imus[key])
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(1.0)
    root = sim.get_context()

    def out(system, port):
        return system.GetOutputPort(port).Eval(system.GetMyContextFromRoot(root))

    return dict(plant=plant, nao=nao, fsrs=fsrs, imus=imus, out=out,
                ctx=plant.GetMyContextFromRoot(root))


def test_fsr_port_names_and_sizes(standing):
    """FsrSensors has inputs contact_results, body_poses and outputs
    fsr_forces (8), cop_left/cop_right/zmp (2) and foot_forces (2)."""
    fsr = standing["fsrs"]["ideal"]
    assert [fsr.get_input_port(i).get_name() for i in range(fsr.num_input_ports())
            ] == ["contact_results", "body_poses"]
    sizes = {fsr.get_output_port(i).get_name(): fsr.get_output_port(i).size()
             for i in range(fsr.num_output_ports())}
    assert sizes == {"fsr_forces": 8, "cop_left": 2, "cop_right": 2, "zmp": 2,
                     "foot_forces": 2}
    assert len(FSR_NAMES) == 8 and FSR_NAMES[0] == "l_fsr_front_left"


def test_fsr_noise_is_seeded(standing):
    """Same seed, same readings; another seed, other readings; the noisy
    readings stay within 5 sigma of the sensor model applied to the ideal ones
    and are quantised to 0.01 N."""
    out, f = standing["out"], standing["fsrs"]
    ideal = out(f["ideal"], "fsr_forces")
    a, b, c = (out(f[k], "fsr_forces") for k in "abc")
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)
    expected = ideal * (1 + np.array(NOISY.gain_error)) + 0.1
    assert np.abs(a - expected).max() < 5 * 0.3 + 0.01
    assert np.allclose(np.round(a / 0.01) * 0.01, a, atol=1e-9)
    assert np.all(np.isfinite(out(f["a"], "zmp")))


def test_fsr_foot_forces_and_cops(standing):
    """foot_forces are the sums of each foot's 4 readings; each CoP lies
    inside its foot's FSR rectangle and the ZMP between the feet."""
    out, f = standing["out"], standing["fsrs"]["ideal"]
    forces = out(f, "fsr_forces")
    assert out(f, "foot_forces") == pytest.approx([forces[:4].sum(),
                                                   forces[4:].sum()], abs=1e-12)
    cop_l, cop_r, zmp = (out(f, p) for p in ("cop_left", "cop_right", "zmp"))
    for cop, y0 in ((cop_l, N.HIP_OFFSET_Y), (cop_r, -N.HIP_OFFSET_Y)):
        assert -0.03 < cop[0] < 0.07 and abs(cop[1] - y0) < 0.03
    assert zmp[1] == pytest.approx(0.0, abs=1e-4)


def test_fsr_empty_contacts_give_zeros_not_nan():
    """With no contact at all (unloaded feet) every output is finite: forces
    0 N and the CoPs/ZMP hold their last value (initially 0, 0)."""
    _, plant, scene_graph, nao = _plant_and_builder()
    fsr = FsrSensors(plant, scene_graph, nao)
    ctx = fsr.CreateDefaultContext()
    fsr.GetInputPort("contact_results").FixValue(ctx, ContactResults())
    values = fsr.EvalUniquePeriodicDiscreteUpdate(ctx)
    for i in range(values.num_groups()):
        v = values.get_vector(i).value()
        assert np.all(np.isfinite(v))
    assert np.all(values.get_vector(0).value() == 0.0)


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
    _, plant, _, nao = _plant_and_builder()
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
