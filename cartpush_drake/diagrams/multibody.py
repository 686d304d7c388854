"""The multibody diagram: the NAO walks in a MultibodyPlant pushing the cart.

Diagram (every controller and estimator at the NAO's 10 ms control period)::

    FootstepPlanner ─ plan → ZmpReference, WalkingIK, FsrTare, FsrZmp,
                             FsrFaultDetector, MassEstimator
    ZmpReference → PreviewController → WalkingIK → plant (NAO + cart + floor)
         ▲               ▲   gains        ▲ foot_forces      │
         └ zmp_offset ─ GainScheduler ◄─ MassEstimator ◄─ ForceObserver
                                                   ▲ (measured signals only)
      FSR readings, Imu, encoders → FsrZmp (ZMP), KinematicCom ┘
                 RollingResistance (wheel torques) → plant

With ``sensors.fault_detection`` an :class:`FsrFaultDetector` sits after the
FSR tare and feeds every FSR consumer (KinematicCom, the observer's ZMP, the
FSR total, the walking IK's foot forces) with the corrected readings; while
an FSR is excluded its ZMP weighs them at FsrZmp's sites (``fsr_sites``).
FsrZmp itself weighs the untared readings (the tare feeds KinematicCom, the
FSR total and the detector).

The robot side sees only what a NAO has: the 8 FSR readings, the IMU and the
joint encoders (:data:`SIDES` names every system's side; the robot side reads
no plant port and no sensor model's output but its readings).
:class:`FsrSensors` is the plant-side sensor model: its ``fsr_forces`` are the
readings, its world CoPs and ZMP (at the true contact points) feed no robot
system. The FSR ZMP and foot forces the robot works with come from
:class:`~cartpush_drake.systems.fsr_zmp.FsrZmp`: the readings weighed at the
FSR sites of the soles, placed by the encoders' and the IMU attitude's
kinematics, with the support foot (the larger FSR sum) at its planned
position of the live footstep plan (the ``plan`` port of the
:class:`~cartpush_drake.systems.footstep_planner.FootstepPlanner`, which
every system that follows the walk reads): the world of the robot's belief, the world
frame while the feet are where they were planned (the ``zmp_measured`` of the
logs). ``KinematicCom`` turns encoders, IMU orientation and FSRs into the
measured CoM (in that same frame), lever arm (hand height) and CoM
acceleration. Ground truth (the :class:`WalkMonitor`'s true state, the push
read back from the hand constraints, the true load) is only logged, never
wired into estimation or control.

The plant-side sensor models keep their Python to the control ticks: the
FSRs and the cart's rolling resistance take their contact loads from one
:class:`~cartpush_drake.systems.contact_forces.ContactForces` pass over the
contact results (sphere soles), and the IMU's torso kinematics are Drake's C++
``Gyroscope`` and ``Accelerometer``
(:func:`~cartpush_drake.systems.imu.add_imu`).

The walking settings (PD gains, 0.75 s steps with 0.15 s double support, the
ZMP reference ahead of the ankle, whole-body CoM correction, hands following
the CoM plan along x, the cart rolling on its axis with a ball-constrained
sliding handle) are the scenario's defaults.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain

from cartpush_drake.diagrams.built import (
    LOGGER_SYSTEMS,
    BuiltDiagram,
    Probes,
    SystemSides,
    add_loggers,
)
from cartpush_drake.diagrams.control_stack import (
    STACK_SYSTEMS,
    Measured,
    ObserverFactory,
    add_control_stack,
    add_footstep_planner,
    floor_belief,
    stack_signals,
)
from cartpush_drake.diagrams.planned_route import (
    add_route_replanner,
    resolve_planned_route,
    route_axle_x,
    route_cart_offset,
)
from cartpush_drake.dynamics import LeverArmConfig
from cartpush_drake.preview import GainTable, PreviewConfig
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.cart import add_cart, attach_hands
from cartpush_drake.robots.cart_realism import plant_c_rr, plant_patches
from cartpush_drake.robots.dropped_load import add_drop_load, exclude_robot_collisions
from cartpush_drake.robots.floor import add_floor
from cartpush_drake.robots.mass_perturbation import perturbed_links
from cartpush_drake.robots.servos import (
    ServoConfig,
    apply_servo_realism,
    backlash_widths,
    coulomb_friction,
)
from cartpush_drake.scenario import Scenario, resolve_robot
from cartpush_drake.systems.backlash import Backlash
from cartpush_drake.systems.backlash_compensation import BacklashCompensation
from cartpush_drake.systems.contact_cop import ContactCop
from cartpush_drake.systems.contact_forces import ContactForces
from cartpush_drake.systems.encoders import JointEncoders
from cartpush_drake.systems.fsr_fault_detector import (
    FsrFaultDetector,
    FsrFaultDetectorConfig,
)
from cartpush_drake.systems.fsr_sensors import FsrSensors
from cartpush_drake.systems.fsr_tare import FsrTare
from cartpush_drake.systems.fsr_zmp import FsrZmp
from cartpush_drake.systems.hand_force import HandForceSensor
from cartpush_drake.systems.imu import add_imu
from cartpush_drake.systems.joint_friction import JointFriction
from cartpush_drake.systems.kinematic_com import KinematicCom
from cartpush_drake.systems.rolling_resistance import (
    RollingResistanceConfig,
    add_rolling_resistance,
)
from cartpush_drake.systems.sensor_health import SensorHealthConfig, SensorHealthMonitor
from cartpush_drake.systems.walk_monitor import WalkMonitor
from cartpush_drake.systems.walking_ik import WalkingIK

#: Meshcat publish rate of the recording [Hz].
RECORDING_FPS = 32.0

#: Every system :func:`make_multibody_diagram` adds, by name, on its side
#: (:class:`~cartpush_drake.diagrams.built.SystemSides`): the robot side reads
#: the 8 FSR readings, the IMU and the joint encoders and its own systems'
#: outputs only. A system added to the diagram is added here too
#: (``tests/test_robot_side_inputs.py`` fails on an unclassified one).
SIDES = SystemSides(
    plant=frozenset({
        "plant", "scene_graph",
        # the contact loads of the FSR spheres and the wheels (systems/contact_forces.py)
        "contact_forces",
        # the cart's rolling resistance (systems/rolling_resistance.py)
        "rolling_resistance", "rolling_resistance_omega", "rolling_resistance_mux",
        "rolling_resistance_tanh", "rolling_resistance_embed",
        # the servos' plant-side realism: the gearbox play, dry joint friction
        "backlash", "joint_friction"}),
    sensors={"fsr_sensors": frozenset({"fsr_forces"}),
             "imu": frozenset({"angular_velocity", "linear_acceleration", "orientation",
                               "roll_pitch_yaw"}),
             # the IMU's C++ kinematics (systems/imu.py add_imu): no readings
             "imu_gyroscope": frozenset(), "imu_accelerometer": frozenset(),
             "joint_encoders": frozenset({"y0"}),
             "encoder_quantizer": frozenset({"joint_positions"})},
    evaluation=LOGGER_SYSTEMS | {"walk_monitor", "hand_force_sensor", "contact_cop",
                                 "meshcat_visualizer(visualizer)"},
    robot=STACK_SYSTEMS | {"fsr_tare", "fsr_zmp", "fsr_fault_detector", "sensor_health",
                           "kinematic_com", "fsr_total", "walking_ik",
                           "backlash_compensation"})


def nominal_hand_height(scenario: Scenario) -> float:
    """Height of the hands above the soles at the scenario's arm pose [m]."""
    mb = scenario.multibody
    p_l, p_r = nao_model.hand_points_at_pose(
        shoulder_pitch=mb.shoulder_pitch, shoulder_roll=mb.shoulder_roll,
        elbow_yaw=mb.elbow_yaw, elbow_roll=mb.elbow_roll)
    return float(0.5 * (p_l[2] + p_r[2]) + mb.torso_height)


def controller_preview(scenario: Scenario, hand_height: float) -> PreviewConfig:
    """The controller's preview settings: a ``hand_height`` lever arm becomes
    the value ``hand_height`` [m]."""
    p = scenario.preview
    if p.lever_arm.source == "hand_height":
        p = dc.replace(p, lever_arm=LeverArmConfig("value", hand_height))
    return p


def _route_end(scenario: Scenario, planner, cart) -> dict:
    """The WalkMonitor's route-end arguments: with ``route.end_at_last_goal``
    (waypoints, a cart) the last goal and the time the feet are together."""
    route = scenario.route
    if route is None or not route.end_at_last_goal or route.mode != "waypoints" or cart is None:
        return {}
    rp = planner.route_plan
    return {"route_goal": rp.path.arrivals[-1].pose, "route_end_time": rp.t_end_walk}


@dc.dataclass
class Physics:
    """The plant of a multibody scenario (see :func:`add_physics`)."""

    plant: object
    scene_graph: object
    nao: object
    cart: object | None
    hand_height: float
    X_WC_nominal: RigidTransform | None
    drop_box: object | None


def add_physics(builder: DiagramBuilder, scenario: Scenario) -> Physics:
    """Adds and finalizes the plant of ``scenario`` alone: the NAO with its
    in-plant PD servos (and the ``plant:`` servo realism), the floor, the cart
    held by the hands at the arm pose, the box of a dropped load. The
    multibody factory builds on it; so does the physics-only benchmark."""
    mb = scenario.multibody
    plant, scene_graph = AddMultibodyPlant(mb.plant, builder)
    realism = scenario.plant
    nao = nao_model.add_nao(plant, kp=mb.kp, kd=mb.kd, ankle_kp=mb.ankle_kp,
                            ankle_kd=mb.ankle_kd, foot_friction=mb.foot_friction,
                            sole=realism.sole)
    apply_servo_realism(plant, nao, realism.servos)  # (nothing when off)
    add_floor(plant, scenario.floor)
    p_TL, p_TR = nao_model.hand_points_at_pose(
        shoulder_pitch=mb.shoulder_pitch, shoulder_roll=mb.shoulder_roll,
        elbow_yaw=mb.elbow_yaw, elbow_roll=mb.elbow_roll)
    hand_height = float(0.5 * (p_TL[2] + p_TR[2]) + mb.torso_height)
    cart = X_WC_nominal = None
    if mb.with_cart:
        cart_cfg = dc.replace(scenario.cart, handle_height=hand_height)
        cart = add_cart(plant, cart_cfg, realism=realism.cart)
        # the coupling with the torso at x = 0 (the cart is shifted at t = 0)
        p_WL = p_TL + [0.0, 0.0, mb.torso_height]
        p_WR = p_TR + [0.0, 0.0, mb.torso_height]
        x_mid = 0.5 * (p_WL[0] + p_WR[0])
        X_WC_nominal = RigidTransform([x_mid - cart_cfg.handle_offset_x, 0.0, 0.0])
        attach_hands(plant, nao, cart, [p_WL, p_WR], X_WC_nominal,
                     hand_frame_names=(nao_model.LEFT_HAND, nao_model.RIGHT_HAND))
    drop_box = None
    drops = [(i, e) for i, e in enumerate(scenario.load.schedule()) if e.drop]
    if cart is not None and drops:
        i, e = drops[0]
        before = scenario.load.schedule()[i - 1].mass_kg if i > 0 else 0.0
        drop_box = add_drop_load(plant, cart, e.mass_kg - before)
    plant.Finalize()
    if drop_box is not None:
        exclude_robot_collisions(plant, scene_graph, nao, cart, drop_box)
    return Physics(plant, scene_graph, nao, cart, hand_height, X_WC_nominal, drop_box)


def make_multibody_diagram(scenario: Scenario, *, meshcat=None,
                           table: GainTable | None = None,
                           observer: ObserverFactory | None = None,
                           probes: Probes | None = None) -> BuiltDiagram:
    """Builds the NAO + cart diagram of ``scenario`` (``model: multibody``).

    Args:
        scenario: the scenario; the cart's ``handle_height`` is replaced by
            the nominal hand height of the arm pose.
        meshcat: visualise (and so record) in this Meshcat (None: no visualizer).
        table: the preview gain table (default: computed).
        observer: a replacement force observer (see
            :mod:`cartpush_drake.diagrams.control_stack`).
        probes: extra signals to log (see :data:`~cartpush_drake.diagrams.built.Probes`).
    """
    scenario = resolve_robot(scenario)  # the robot-side copies from scenario.robot
    scenario = resolve_planned_route(scenario)  # route.plan: planned for the told load
    mb = scenario.multibody
    T = scenario.preview.period
    builder = DiagramBuilder()
    # 0. The footstep planner: the live plan every system of the walk reads.
    planner = add_footstep_planner(builder, scenario, T,
                                   cart_offset=route_cart_offset(scenario),
                                   axle_x=route_axle_x(scenario))
    plan_port = planner.plan_output

    # 1. Plant: the NAO (in-plant PD servos), the floor, the cart held by the hands.
    physics = add_physics(builder, scenario)
    plant, scene_graph, nao, cart = (physics.plant, physics.scene_graph, physics.nao,
                                     physics.cart)
    hand_height, X_WC_nominal = physics.hand_height, physics.X_WC_nominal
    realism = scenario.plant
    masses = scenario.plant.masses
    hardware = realism.hardware_seed(scenario.random_seed)  # the simulated robot's own draws
    links = (perturbed_links(plant, nao, masses, hardware)
             if masses.active else {})
    parts: dict = {"scene_graph": scene_graph, "nao": nao, "cart": cart,
                   "hand_height": hand_height, "drop_box": physics.drop_box, "links": links}

    # 2. The NAO's sensors: FSRs (8 readings), IMU, joint encoders; the FSR ZMP
    #    and foot forces the robot computes from them (FsrZmp, no plant pose).
    seed = scenario.random_seed
    sensors = scenario.sensors
    fsr_cfg, imu_cfg = realism.sensor_configs(sensors.fsr, sensors.imu, hardware)
    fsr = builder.AddNamedSystem("fsr_sensors", FsrSensors(
        plant, scene_graph, nao, fsr_cfg, seed=seed, faults=sensors.faults))
    contact_forces = None  # one pass over the contacts for the FSRs and the wheels
    if fsr_cfg.sole == "spheres":
        contact_forces = builder.AddNamedSystem("contact_forces", ContactForces(
            plant, scene_graph, nao, () if cart is None else cart.wheel_bodies))
        builder.Connect(plant.get_contact_results_output_port(),
                        contact_forces.contact_results_input)
        builder.Connect(contact_forces.fsr_contacts_output, fsr.fsr_contacts_input_port)
    else:
        builder.Connect(plant.get_contact_results_output_port(),
                        fsr.contact_results_input_port)
    builder.Connect(plant.get_body_poses_output_port(), fsr.body_poses_input_port)
    # the torso kinematics in C++ (Drake's Gyroscope, Accelerometer), the
    # sensor model in the Imu on top
    imu = add_imu(builder, plant, nao, imu_cfg, seed=seed + 1, faults=sensors.faults)
    encoders = builder.AddNamedSystem(
        "joint_encoders", MatrixGain(KinematicCom.encoder_selector(plant, nao)))
    builder.Connect(plant.get_state_output_port(nao), encoders.get_input_port())
    joint_port = encoders.get_output_port()
    if sensors.encoders.active:
        quant = builder.AddNamedSystem(
            "encoder_quantizer", JointEncoders(len(nao_model.JOINT_NAMES), sensors.encoders))
        builder.Connect(joint_port, quant.joint_positions_true_input)
        joint_port = quant.joint_positions_output
    fsr_port = fsr.fsr_forces_port
    extra = {}
    if sensors.tare.enabled:
        tare = builder.AddNamedSystem("fsr_tare", FsrTare(sensors.tare))
        builder.Connect(fsr.fsr_forces_port, tare.fsr_forces_input)
        builder.Connect(plan_port, tare.plan_input)
        fsr_port = tare.fsr_forces_tared_output
        extra["fsr_tare_offsets"] = tare.offsets_output
    # the FSR ZMP in the world of the robot's belief (the untared readings, as
    # the FSR model's own world ZMP, which stays for evaluation only)
    fsr_zmp = builder.AddNamedSystem("fsr_zmp", FsrZmp(
        plant, nao, period=T, min_load=fsr_cfg.min_load))
    builder.Connect(fsr.fsr_forces_port, fsr_zmp.fsr_forces_input)
    builder.Connect(plan_port, fsr_zmp.plan_input)
    builder.Connect(joint_port, fsr_zmp.joint_positions_input)
    builder.Connect(imu.orientation_port, fsr_zmp.imu_orientation_input)
    zmp_port, foot_port = fsr_zmp.zmp_output, fsr_zmp.foot_forces_output
    parts["fsr_zmp"] = fsr_zmp
    detector = None
    if sensors.fault_detection:  # after the tare, before every consumer
        g_z = float(-scenario.floor.gravity_vector()[2])  # the normal load per kg
        detector = builder.AddNamedSystem("fsr_fault_detector", FsrFaultDetector(
            FsrFaultDetectorConfig(period=T, robot_mass=scenario.observer.robot_mass,
                                   gravity=g_z, complete_saturated=sensors.fsr_saturation)))
        builder.Connect(fsr_port, detector.fsr_forces_input)
        builder.Connect(fsr.fsr_forces_port, detector.fsr_raw_input)
        builder.Connect(plan_port, detector.plan_input)
        builder.Connect(zmp_port, detector.zmp_input)
        builder.Connect(foot_port, detector.foot_forces_input)
        builder.Connect(fsr_zmp.fsr_sites_output, detector.fsr_sites_input)
        fsr_port, zmp_port = detector.fsr_forces_output, detector.zmp_output
        foot_port = detector.foot_forces_output
        extra["fsr_faults"] = detector.faults_output
        # Stale frames (a dropout) and a drifting gyro: SensorHealthMonitor.
        health = builder.AddNamedSystem("sensor_health", SensorHealthMonitor(
            SensorHealthConfig(period=T)))
        builder.Connect(fsr.fsr_forces_port, health.fsr_forces_input)
        builder.Connect(imu.linear_acceleration_port, health.imu_linear_acceleration_input)
        builder.Connect(imu.angular_velocity_port, health.imu_angular_velocity_input)
        builder.Connect(imu.roll_pitch_yaw_port, health.imu_roll_pitch_yaw_input)
        extra["sample_weight"] = health.sample_weight_output

    # 3. The measured CoM, its acceleration and the hand height.
    kcom = builder.AddNamedSystem("kinematic_com", KinematicCom(
        plant, nao, period=T, gravity=scenario.floor.gravity_vector()))  # the planned slope's
    builder.Connect(joint_port, kcom.joint_positions_input)
    builder.Connect(imu.orientation_port, kcom.imu_orientation_input)
    builder.Connect(imu.linear_acceleration_port, kcom.imu_linear_acceleration_input)
    builder.Connect(fsr_port, kcom.fsr_forces_input)
    builder.Connect(zmp_port, kcom.zmp_measured_input)
    fsr_total = builder.AddNamedSystem("fsr_total", MatrixGain(np.ones((1, 8))))
    builder.Connect(fsr_port, fsr_total.get_input_port())
    measured = Measured(
        zmp=zmp_port, com=kcom.com_measured_output,
        com_acc=kcom.com_acc_measured_output, lever_arm=kcom.hand_height_output,
        vertical_force=fsr_total.get_output_port(),
        extra={"fsr_forces": fsr_port, "fsr_forces_raw": fsr.fsr_forces_port,
               "foot_forces": foot_port, "joint_positions": joint_port,
               "imu_orientation": imu.orientation_port,
               "imu_linear_acceleration": imu.linear_acceleration_port,
               "imu_angular_velocity": imu.angular_velocity_port,
               "imu_roll_pitch_yaw": imu.roll_pitch_yaw_port,
               "hand_position": kcom.hand_position_output, **extra},
        robot=(plant, nao))

    # 4. The cart's rolling resistance (C++ systems at the plant rate) on the
    #    simulated floor: its C_rr drawn around the nominal (plant.floor_seed).
    if cart is not None:
        parts["plant_c_rr"] = plant_c_rr(scenario)
        add_rolling_resistance(builder, plant, cart, RollingResistanceConfig(
            c_rr=parts["plant_c_rr"], omega_eps=mb.rolling_omega_eps, period=T,
            patches=plant_patches(scenario)),
            normal_forces=None if contact_forces is None
            else contact_forces.wheel_normal_forces_output)

    # 5. The control stack, and the walking IK that turns the CoM plan into
    #    joint targets for the in-plant PD.
    stack = add_control_stack(builder, scenario, measured,
                              preview=controller_preview(scenario, hand_height),
                              planner=planner, table=table, observer=observer,
                              floor=floor_belief(scenario, route_cart_offset(scenario)))
    stack.replanner = add_route_replanner(builder, scenario, planner,
                                          stack.estimator.mass_estimate_output,
                                          stack.estimator.estimate_count_output, T)
    c0 = stack.initial_com  # the reference at t = 0 plus the offset (on a slope: leaning)
    wik = builder.AddNamedSystem("walking_ik", WalkingIK(
        plant, nao, mb.walking_ik_config(), initial_com=tuple(c0), period=T,
        initial_feet=planner.initial_plan.feet_positions(0.0)))
    builder.Connect(stack.controller.com_plan_output, wik.com_plan_input)
    builder.Connect(plan_port, wik.plan_input)
    builder.Connect(foot_port, wik.foot_forces_input)
    builder.Connect(stack.reference.drag_lean_output, wik.hand_lead_input)
    builder.Connect(kcom.handle_yaw_output, wik.handle_yaw_input)  # steering (routes)
    desired = wik.desired_state_output
    if mb.backlash_compensation_rad > 0.0:  # the controller's dead-band inverse
        comp = builder.AddNamedSystem("backlash_compensation", BacklashCompensation(
            backlash_widths(plant, nao, ServoConfig(
                enabled=True, backlash_rad=mb.backlash_compensation_rad,
                backlash_arms=False)), period=T))
        builder.Connect(desired, comp.desired_state_input)
        desired = comp.desired_state_output
    servos = realism.servos
    if servos.has_backlash:  # the gearbox play, as a dead band on the target
        play = builder.AddNamedSystem("backlash", Backlash(
            backlash_widths(plant, nao, servos, seed=hardware), period=T))
        builder.Connect(desired, play.desired_state_input)
        desired = play.desired_state_output
    builder.Connect(desired, plant.get_desired_state_input_port(nao))
    if servos.has_friction_system:  # dry joint friction, into the actuation input
        friction = builder.AddNamedSystem("joint_friction", JointFriction(
            plant, nao, coulomb_friction(plant, nao, servos), servos.coulomb_omega_eps,
            period=T))
        builder.Connect(plant.get_state_output_port(nao), friction.nao_state_input)
        builder.Connect(friction.actuation_output, plant.get_actuation_input_port(nao))

    # 6. Evaluation only: the true state, the fall test, the true push, the
    #    true centre of pressure.
    monitor = builder.AddNamedSystem("walk_monitor", WalkMonitor(
        plant, nao, cart=None if cart is None else cart.model_instance,
        chassis=None if cart is None else cart.chassis,
        fall_height=mb.fall_height, fall_tilt_deg=mb.fall_tilt_deg, period=T,
        links=links, **_route_end(scenario, planner, cart)))
    builder.Connect(plant.get_state_output_port(nao), monitor.nao_state_input)
    if cart is not None:
        builder.Connect(plant.get_state_output_port(cart.model_instance),
                        monitor.cart_state_input)
    signals = {
        "zmp_measured": zmp_port, "foot_forces": foot_port,
        "com_measured": kcom.com_measured_output, "hand_height": kcom.hand_height_output,
        "feet_target": wik.feet_target_output, "steer": wik.steer_output,
        "handle_yaw": kcom.handle_yaw_output, **stack_signals(stack),
        "torso": monitor.torso_output, "feet": monitor.feet_output,
        "com_true": monitor.com_true_output, "cart_x": monitor.cart_x_output,
    }
    true_cop = builder.AddNamedSystem("contact_cop", ContactCop(
        plant, scene_graph, nao, period=T))  # the judge's CoP, from the contact forces
    builder.Connect(plant.get_contact_results_output_port(),
                    true_cop.contact_results_input)
    builder.Connect(plant.get_state_output_port(), true_cop.plant_state_input)
    signals.update(cop_true=true_cop.cop_output, cop_margin=true_cop.margin_output,
                   cop_normal_force=true_cop.normal_force_output)
    if detector is not None:
        signals["fsr_faults"] = detector.faults_output
        signals["sensor_stale"] = health.stale_output
        signals["gyro_fault"] = health.gyro_fault_output
    if cart is not None and scenario.route is not None:
        signals["cart_pose"] = monitor.cart_pose_output
    if cart is not None:
        hands = builder.AddNamedSystem("hand_force_sensor",
                                       HandForceSensor(plant, nao, cart))
        builder.Connect(plant.get_reaction_forces_output_port(),
                        hands.GetInputPort("reaction_forces"))
        builder.Connect(plant.get_state_output_port(), hands.GetInputPort("plant_state"))
        signals["hand_forces_true"] = hands.F_Hands_W_port
    if probes is not None:
        signals.update(probes(builder, measured, stack))
    log = add_loggers(builder, signals, T)

    # 7. Visualisation (recording) and the initial state.
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                       MeshcatVisualizerParams(publish_period=1 / RECORDING_FPS))
    diagram = builder.Build()
    diagram.set_name("cartpush_multibody")
    q0 = wik.initial_positions()
    if X_WC_nominal is not None:
        parts["X_WC0"] = RigidTransform([X_WC_nominal.translation()[0] + q0[4], q0[5], 0.0])
    parts.update(q0_nao=q0, monitor=monitor, fsr=fsr, imu=imu, kinematic_com=kcom,
                 walking_ik=wik, fsr_fault_detector=detector)
    return BuiltDiagram(diagram, scenario, "multibody", planner, stack, measured, plant,
                        log, parts)
