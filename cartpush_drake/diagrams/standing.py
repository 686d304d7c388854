"""NAO standing and holding the cart: the scene of ``show-models`` and the coupling tests.

:func:`build_standing_scene` assembles the full-physics scene used to look at the
models and to test the hand–cart coupling: NAO (in-plant PD, arms forward) standing
on the floor, the cart placed under its hands with the handle tied to both hands by
ball constraints, the rolling-resistance torque on the wheels, ideal FSRs, the
true hand forces, and optionally a constant horizontal push on the chassis.
"""

from __future__ import annotations

import copy
import dataclasses as dc

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    ExternallyAppliedSpatialForce,
    MultibodyPlant,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantValueSource,
    ConstantVectorSource,
    LogVectorOutput,
)

from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.cart import (
    CartConfig,
    CartModel,
    add_cart,
    attach_hands,
    place_cart,
)
from cartpush_drake.robots.floor import FloorConfig, add_floor
from cartpush_drake.scenario import MultibodyConfig
from cartpush_drake.systems.fsr_sensors import FsrSensors
from cartpush_drake.systems.hand_force import HandForceSensor
from cartpush_drake.systems.rolling_resistance import (
    RollingResistanceConfig,
    add_rolling_resistance,
)
from cartpush_drake.systems.walk_monitor import WalkMonitor


@dc.dataclass
class StandingScene:
    """The built scene (see :func:`build_standing_scene`)."""

    diagram: object
    simulator: Simulator
    plant: MultibodyPlant
    scene_graph: object
    nao: object
    cart: CartModel
    plant_context: object
    q_stand: np.ndarray
    X_WC: RigidTransform
    hand_points_W: np.ndarray
    hand_force_sensor: HandForceSensor
    fsr: FsrSensors
    monitor: WalkMonitor
    loggers: dict
    meshcat: Meshcat | None = None


def standing_hand_points(shoulder_pitch: float = 0.8) -> np.ndarray:
    """World positions of NAO's two effector points (l, r) in the standing pose [m].

    Uses a scratch plant holding only the NAO at
    ``nao.standing_positions(shoulder_pitch=...)`` (soles on z = 0, midpoint at the
    origin, facing +x).
    """
    plant = MultibodyPlant(1e-3)
    plant.set_discrete_contact_approximation(
        plant.get_discrete_contact_approximation().kLagged)
    inst = nao_model.add_nao(plant)
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, inst, nao_model.standing_positions(
        plant, inst, shoulder_pitch=shoulder_pitch))
    return np.array([
        plant.GetFrameByName(name, inst).CalcPoseInWorld(ctx).translation()
        for name in (nao_model.LEFT_HAND, nao_model.RIGHT_HAND)])


def build_standing_scene(
    *,
    push_N: float = 0.0,
    floor: FloorConfig | None = None,
    cart_config: CartConfig | None = None,
    time_step: float = 1e-3,
    kp: float = 1000.0,
    kd: float = 6.3,
    shoulder_pitch: float = 0.8,
    meshcat: Meshcat | None = None,
    publish_period: float = 1.0 / 32,
    rolling_resistance: RollingResistanceConfig | None = None,
    fall_height: float = 0.25,
    fall_tilt_deg: float = 30.0,
    loggers: bool = False,
) -> StandingScene:
    """NAO standing (arms forward) holding the cart; optional constant push.

    The handle height is set to the hands' height in the standing pose, and the
    chassis is placed so that the handle axis passes through both hand points.

    Args:
        push_N: Horizontal force along world +x applied to the chassis (at the
            table-top height, from t = 0) [N].
        floor: The floor; default flat.
        cart_config: Cart geometry; ``handle_height`` is overwritten.
        time_step: Plant time step [s] (the scenario's plant settings,
            ``MultibodyConfig().plant``, otherwise).
        kp: NAO joint PD stiffness (ankles use nao's defaults) [N·m/rad].
        kd: NAO joint PD damping [N·m·s/rad].
        shoulder_pitch: Arm pose [rad] (0.8: hands ≈ 0.247 m high).
        meshcat: If given, a MeshcatVisualizer is added.
        publish_period: Visualizer publish period [s].
        rolling_resistance: Wheel rolling-resistance settings; default
            ``RollingResistanceConfig(c_rr=floor.c_rr())``; ``mode="none"`` leaves
            the wheels free.
        fall_height, fall_tilt_deg: the monitor's fall test: torso origin
            below [m] or tilted more than [deg] (ends the simulation).
    """
    floor = floor or FloorConfig()
    p_W_hands = standing_hand_points(shoulder_pitch)
    cfg = dc.replace(cart_config or CartConfig(),
                     handle_height=float(np.mean(p_W_hands[:, 2])))
    builder = DiagramBuilder()
    plant_config = copy.copy(MultibodyConfig().plant)
    plant_config.time_step = time_step
    plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    add_floor(plant, floor)
    nao = nao_model.add_nao(plant, kp=kp, kd=kd)
    cart = add_cart(plant, cfg)
    X_WC = RigidTransform([float(np.mean(p_W_hands[:, 0])) - cfg.handle_offset_x,
                           float(np.mean(p_W_hands[:, 1])), 0.0])
    attach_hands(plant, nao, cart, p_W_hands, X_WC,
                 hand_frame_names=(nao_model.LEFT_HAND, nao_model.RIGHT_HAND))
    plant.Finalize()

    q_stand = nao_model.standing_positions(plant, nao, shoulder_pitch=shoulder_pitch)
    plant.SetDefaultPositions(nao, q_stand)
    xd = builder.AddSystem(ConstantVectorSource(
        nao_model.desired_state_for(plant, nao, q_stand)))
    xd.set_name("nao_desired_state")
    builder.Connect(xd.get_output_port(), plant.get_desired_state_input_port(nao))
    rr_config = rolling_resistance or RollingResistanceConfig(c_rr=floor.c_rr())
    if rr_config.mode != "none":
        add_rolling_resistance(builder, plant, cart, rr_config)
    force = ExternallyAppliedSpatialForce()
    force.body_index = cart.chassis.index()
    force.p_BoBq_B = np.array([0.0, 0.0, cfg.table_height])
    force.F_Bq_W = SpatialForce(np.zeros(3), [push_N, 0.0, 0.0])
    push = builder.AddSystem(ConstantValueSource(AbstractValue.Make([force])))
    push.set_name("cart_push")
    builder.Connect(push.get_output_port(),
                    plant.get_applied_spatial_force_input_port())
    sensor = builder.AddSystem(HandForceSensor(plant, nao, cart))
    sensor.set_name("hand_force_sensor")
    builder.Connect(plant.get_reaction_forces_output_port(),
                    sensor.GetInputPort("reaction_forces"))
    builder.Connect(plant.get_state_output_port(), sensor.GetInputPort("plant_state"))
    fsr = builder.AddNamedSystem("fsr_sensors", FsrSensors(plant, scene_graph, nao))
    builder.Connect(plant.get_contact_results_output_port(), fsr.contact_results_input_port)
    builder.Connect(plant.get_body_poses_output_port(), fsr.body_poses_input_port)
    monitor = builder.AddNamedSystem("walk_monitor", WalkMonitor(
        plant, nao, cart=cart.model_instance, chassis=cart.chassis, fall_height=fall_height,
        fall_tilt_deg=fall_tilt_deg, period=0.01))
    builder.Connect(plant.get_state_output_port(nao), monitor.nao_state_input)
    builder.Connect(plant.get_state_output_port(cart.model_instance), monitor.cart_state_input)
    logs = {}
    if loggers:
        for name, port in (("torso", monitor.torso_output),
                           ("foot_forces", fsr.foot_forces_port),
                           ("hand_forces", sensor.F_Hands_W_port),
                           ("handle_force", sensor.F_Handle_W_port)):
            logs[name] = LogVectorOutput(port, builder, publish_period=0.01)
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(
            builder, scene_graph, meshcat,
            MeshcatVisualizerParams(publish_period=publish_period))
    diagram = builder.Build()
    diagram.set_name("nao_standing_with_cart")
    simulator = Simulator(diagram)
    plant_context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetPositions(plant_context, nao, q_stand)
    place_cart(plant, plant_context, cart, X_WC)
    return StandingScene(diagram, simulator, plant, scene_graph, nao, cart,
                         plant_context, q_stand, X_WC, p_W_hands, sensor, fsr, monitor,
                         logs, meshcat)


def fsr_normal_sum(plant: MultibodyPlant, plant_context, nao_instance) -> float:
    """Sum of the normal contact forces on NAO's bodies (the 8 FSR spheres) [N]."""
    cr = plant.get_contact_results_output_port().Eval(plant_context)
    nao_bodies = {int(i) for i in plant.GetBodyIndices(nao_instance)}
    total = 0.0
    for i in range(cr.num_point_pair_contacts()):
        info = cr.point_pair_contact_info(i)
        if (int(info.bodyA_index()) in nao_bodies
                or int(info.bodyB_index()) in nao_bodies):
            f = info.contact_force()
            n = info.point_pair().nhat_BA_W
            total += abs(float(f @ n))
    return total
