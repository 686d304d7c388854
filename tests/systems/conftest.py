"""Fixtures shared by the sensor-system tests: the NAO standing on flat ground
with FSR, IMU and encoder models attached, run once per test session."""

from __future__ import annotations

import pytest
from helpers import NOISY, STUDY, TILT, nao_on_flat_ground, plant_and_builder
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain

from cartpush_drake.robots import nao as N
from cartpush_drake.systems.encoders import JointEncoders
from cartpush_drake.systems.fsr_sensors import FsrSensors, FsrSensorsConfig
from cartpush_drake.systems.imu import Imu, ImuConfig
from cartpush_drake.systems.kinematic_com import KinematicCom

IMU_NOISY = ImuConfig(gyro_noise_std=0.01, accel_noise_std=0.05,
                      gyro_bias=(0.001, 0, 0), orientation_noise_std=0.002)


def _connect_imu(builder, plant, imu):
    builder.Connect(plant.get_body_poses_output_port(),
                    imu.GetInputPort("body_poses"))
    builder.Connect(plant.get_body_spatial_velocities_output_port(),
                    imu.GetInputPort("body_spatial_velocities"))
    builder.Connect(plant.get_body_spatial_accelerations_output_port(),
                    imu.GetInputPort("body_spatial_accelerations"))


@pytest.fixture(scope="session")
def standing():
    """NAO standing 1 s with: ideal FSRs, two noisy FSRs with the same seed,
    one with another seed, and an ideal and two same-seed noisy IMUs."""
    builder, plant, scene_graph, nao = plant_and_builder()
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


def _standing(fsr_configs: dict, imu_configs: dict, duration: float = 0.3):
    """NAO standing on a half-space with the given FSR/IMU models and 12-bit
    encoders; returns (plant, nao, context, systems)."""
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


@pytest.fixture(scope="session")
def study_standing():
    """NAO standing 0.3 s with the study scenario's FSR, IMU and encoder
    models (two same-seed copies and one other seed), ±10 % random FSR gains
    and a tilted IMU."""
    fsr = STUDY.sensors.fsr
    gain = FsrSensorsConfig(gain_error_range=0.1)
    imu_bias = ImuConfig(orientation_bias=TILT)
    return _standing(
        {"ideal": (None, 0), "a": (fsr, 5), "b": (fsr, 5), "c": (fsr, 6),
         "g1": (gain, 3), "g2": (gain, 3), "g3": (gain, 4)},
        {"imu_ideal": (None, 0), "imu_tilt": (imu_bias, 0),
         "imu_a": (STUDY.sensors.imu, 2), "imu_b": (STUDY.sensors.imu, 2)})
