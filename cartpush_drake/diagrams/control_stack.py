"""The paper's control stack, written once for both plants.

:func:`add_control_stack` adds ZmpReference → PreviewController ← GainScheduler
← MassEstimator ← ForceObserver to a builder and wires them among themselves,
to the footstep planner
(:class:`~cartpush_drake.systems.footstep_planner.FootstepPlanner`: its
``plan`` port feeds the ZMP reference and the estimator's step windows; the
multibody diagram adds it first, for its FSR systems and the walking IK, see
:func:`add_footstep_planner`) and to the sensor side, a :class:`Measured`
record of output ports. The
reduced diagram passes the CartLipmPlant's "measured" outputs, the multibody
diagram the FSR ZMP the robot computes (``FsrZmp``: readings, encoders, IMU
and the footstep plan), the kinematic CoM from the encoders and the IMU, the
IMU CoM acceleration and the measured hand height. Nothing else reaches the
observer or the estimator.

A study or a user replaces the force observer through ``observer``: any
LeafSystem with input ports named from ``zmp_measured`` (2, m),
``com_measured`` (3, m), ``com_acc_measured`` (3, m/s²) and ``lever_arm``
(1, m) (each connected when present) and an output port ``force_raw`` (2, N:
the push on the hands, world x, y) that the mass estimator averages;
``force_estimate`` (2, N) is logged when present.

What the robot believes about itself (mass, CoM height, period, mu, the
slope it plans with, the cart's own mass) reaches the systems' configs
through the scenario's ``robot:`` section only
(:func:`~cartpush_drake.scenario.resolve_robot`, called by the parser and by
:func:`~cartpush_drake.diagrams.make_diagram`): on an ``incline`` floor the
observer's moment balance, the scheduler's ZMP offset and the estimator's
eq. (3) use the planned slope, and the controller starts with its CoM on the
offset reference (leaning uphill).
"""

from __future__ import annotations

import dataclasses as dc
import functools
import operator
from collections.abc import Callable

import numpy as np
from pydrake.symbolic import Variable
from pydrake.systems.framework import DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import Multiplexer, SymbolicVectorSystem

from cartpush_drake.calibration import read_calibration
from cartpush_drake.dynamics import zmp_offset
from cartpush_drake.gait import FloorBelief
from cartpush_drake.preview import GainTable, PreviewConfig
from cartpush_drake.scenario import (
    Scenario,
    robot_cart_mass,
    robot_floor_patches,
    robot_mu,
    robot_slope_deg,
)
from cartpush_drake.systems.footstep_planner import FootstepPlanner
from cartpush_drake.systems.force_observer import ForceObserver
from cartpush_drake.systems.gain_scheduler import GainScheduler
from cartpush_drake.systems.gait_adapter import GaitAdapter
from cartpush_drake.systems.load_change_estimator import LoadChangeEstimator
from cartpush_drake.systems.mass_estimator import MassEstimator
from cartpush_drake.systems.preview_controller import PreviewController
from cartpush_drake.systems.rolling_gate import RollingGate
from cartpush_drake.systems.zmp_reference import ZmpReference
from cartpush_drake.systems.zmp_trim import ZmpTrim

#: The names of the systems :func:`add_control_stack` adds (all on the robot
#: side, :class:`~cartpush_drake.diagrams.built.SystemSides`); a replacement
#: observer is named ``force_observer`` unless it has a name of its own.
STACK_SYSTEMS = frozenset({"footstep_planner", "zmp_reference", "gain_scheduler", "gait_adapter",
                           "route_replanner",
                           "preview_controller", "zmp_trim",
                           "force_observer", "mass_estimator", "rolling_gate",
                           "sample_weight_mux", "sample_weight_product"})

#: The observer input ports the stack connects, by name, to :class:`Measured`.
OBSERVER_INPUTS = {"zmp_measured": "zmp", "com_measured": "com",
                   "com_acc_measured": "com_acc", "lever_arm": "lever_arm",
                   "vertical_force": "vertical_force"}


@dc.dataclass
class Measured:
    """The sensor-side output ports the control stack reads (world frame, SI).

    Attributes:
        zmp: the measured ZMP (x, y) [m].
        com: the measured CoM (x, y, z) [m].
        com_acc: the measured CoM acceleration (x, y, z) [m/s²].
        lever_arm: the measured height of the push above the soles [m].
        vertical_force: the measured vertical ground force, the FSR total [N]
            (multibody; None for the reduced model).
        extra: further sensor ports a plant offers (multibody: ``fsr_forces``
            (tared when the tare is on), ``fsr_forces_raw``, ``foot_forces``,
            ``joint_positions``, ``imu_orientation``,
            ``imu_linear_acceleration``, ``imu_angular_velocity``,
            ``imu_roll_pitch_yaw``, ``hand_position`` (the measured hands'
            midpoint), with the tare ``fsr_tare_offsets``, with
            fault detection ``fsr_faults`` and ``sample_weight``, 0 at stale
            sensor frames), for observers and estimators that need them.
        robot: multibody: ``(plant, nao_instance)``, for systems that need the
            robot model (e.g. a second ``KinematicCom``); None for the reduced
            model.
    """

    zmp: OutputPort
    com: OutputPort
    com_acc: OutputPort
    lever_arm: OutputPort
    vertical_force: OutputPort | None = None
    extra: dict[str, OutputPort] = dc.field(default_factory=dict)
    robot: tuple | None = None


#: ``observer(scenario) -> LeafSystem``: a replacement force observer (see
#: the module docstring for its ports).
ObserverFactory = Callable[[Scenario], LeafSystem]


@dc.dataclass
class ControlStack:
    """The systems :func:`add_control_stack` added, by role."""

    planner: FootstepPlanner
    table: GainTable
    reference: ZmpReference
    controller: PreviewController
    scheduler: GainScheduler
    observer: LeafSystem
    estimator: MassEstimator | LoadChangeEstimator
    #: the planned CoM (x, y) at t = 0 [m]: the reference plus the initial offset
    initial_com: tuple[float, float] = (0.0, 0.0)
    #: the estimator's sample-weight factors that are on, by series name
    weight_factors: dict[str, OutputPort] = dc.field(default_factory=dict)
    #: the gait adapter (None: off, a route, or the reduced model)
    adapter: GaitAdapter | None = None
    #: the measured-ZMP trim (None: off, or the reduced model)
    trim: ZmpTrim | None = None
    #: a planned route's replanner (None: no ``route.plan`` with replanning;
    #: :func:`~cartpush_drake.diagrams.planned_route.add_route_replanner`)
    replanner: LeafSystem | None = None


def add_control_stack(builder: DiagramBuilder, scenario: Scenario, measured: Measured, *,
                      preview: PreviewConfig | None = None,
                      planner: FootstepPlanner | None = None,
                      table: GainTable | None = None,
                      observer: ObserverFactory | None = None,
                      floor: FloorBelief | None = None) -> ControlStack:
    """Adds and wires the reference, the controller and the paper's four systems.

    Args:
        builder: the diagram builder.
        scenario: the scenario (walk, preview, scheduler, observer, estimator).
        measured: the sensor-side ports (see :class:`Measured`).
        preview: the controller's preview settings with the lever arm resolved
            to a value or Z_c (default ``scenario.preview``).
        planner: the diagram's footstep planner, already added (default:
            :func:`add_footstep_planner` adds it).
        table: the preview gain table (default: computed, 0 kg to
            ``preview.table_max_mass_kg``).
        observer: a replacement for :class:`ForceObserver` (default: the
            project's, configured by ``scenario.observer``).
        floor: the robot's map of floor patches (:func:`floor_belief`), for
            the reference's drag ratio and the change estimator (None: one
            coefficient everywhere).

    Returns:
        The added systems; the controller's ``com_plan`` output is left for the
        caller (the reduced plant or the walking IK).
    """
    preview = preview or scenario.preview
    T = preview.period
    if planner is None:
        planner = add_footstep_planner(builder, scenario, T)
    table = table or GainTable(preview)
    reference = builder.AddNamedSystem("zmp_reference", ZmpReference(
        T, preview.n_preview, scenario.duration,
        cart_drag_offset=cart_drag_offset(scenario, table.config), floor=floor))
    builder.Connect(planner.plan_output, reference.plan_input)
    scheduler = builder.AddNamedSystem(
        "gain_scheduler", GainScheduler(table, scenario.scheduler, T))
    c0 = planner.initial_plan.zmp_reference(0.0)
    c0 = (float(c0[0] + scheduler.initial_offset_x), float(c0[1]))
    controller = builder.AddNamedSystem(
        "preview_controller", PreviewController(preview, initial_com=c0))
    obs = observer(scenario) if observer else ForceObserver(scenario.observer, T)
    if not obs.get_name():
        obs.set_name("force_observer")
    obs = builder.AddSystem(obs)
    estimator = builder.AddNamedSystem("mass_estimator", make_estimator(scenario, T, floor))
    builder.Connect(planner.plan_output, estimator.plan_input)
    # sensors -> observer and estimator (measured signals only)
    for port_name, field in OBSERVER_INPUTS.items():
        if obs.HasInputPort(port_name):
            if getattr(measured, field) is None:
                raise ValueError(f"the observer's {port_name} input has no sensor on this "
                                 f"plant (observer.vertical_load: measured needs the FSRs)")
            builder.Connect(getattr(measured, field), obs.GetInputPort(port_name))
    builder.Connect(obs.GetOutputPort("force_raw"), estimator.force_estimate_input)
    factors = sample_weight_factors(builder, scenario, measured, T)
    if factors:  # none on: the input stays unconnected (every sample weighs 1)
        builder.Connect(weight_product(builder, list(factors.values())),
                        estimator.sample_weight_input)
    if estimator.HasInputPort("hand_position") and "hand_position" in measured.extra:
        builder.Connect(measured.extra["hand_position"], estimator.GetInputPort("hand_position"))
    if estimator.HasInputPort("com_acc_measured"):
        builder.Connect(measured.com_acc, estimator.GetInputPort("com_acc_measured"))
    if estimator.HasInputPort("compensating"):  # the controller's own transient
        builder.Connect(scheduler.ramping_output, estimator.GetInputPort("compensating"))
        builder.Connect(controller.com_plan_output, estimator.GetInputPort("com_plan"))
    # estimator -> scheduler -> reference and controller
    builder.Connect(estimator.mass_estimate_output, scheduler.mass_estimate_input)
    builder.Connect(estimator.estimate_count_output, scheduler.estimate_count_input)
    builder.Connect(scheduler.zmp_offset_output, reference.zmp_offset_input)
    builder.Connect(reference.zmp_ref_window_output, controller.zmp_ref_window_input)
    builder.Connect(reference.offset_output, controller.zmp_offset_input)
    builder.Connect(scheduler.gains_output, controller.gains_input)
    adapter = add_gait_adapter(builder, scenario, planner, scheduler, T)
    trim = add_zmp_trim(builder, scenario, measured, planner, reference, controller, scheduler, T)
    return ControlStack(planner, table, reference, controller, scheduler, obs, estimator, c0,
                        factors, adapter, trim)


def add_zmp_trim(builder: DiagramBuilder, scenario: Scenario, measured: Measured,
                 planner: FootstepPlanner, reference: ZmpReference,
                 controller: PreviewController, scheduler: GainScheduler,
                 period: float) -> ZmpTrim | None:
    """Adds the :class:`~cartpush_drake.systems.zmp_trim.ZmpTrim` (named
    ``zmp_trim``) when ``trim.enabled`` on the multibody model: the measured
    ZMP, the controller's planned physical ZMP, the scheduled mass and the
    plan into it (the estimator's turn pauses), its trim into the
    reference. None otherwise."""
    if not (scenario.trim.enabled and scenario.model == "multibody"):
        return None
    e = scenario.estimator
    trim = builder.AddNamedSystem("zmp_trim", ZmpTrim(
        scenario.trim, period, max_step_turn=e.max_step_turn,
        turn_settle_steps=e.turn_settle_steps))
    builder.Connect(measured.zmp, trim.zmp_measured_input)
    builder.Connect(controller.zmp_plan_output, trim.zmp_plan_input)
    builder.Connect(scheduler.scheduled_mass_output, trim.scheduled_mass_input)
    builder.Connect(planner.plan_output, trim.plan_input)
    builder.Connect(trim.side_trim_output, reference.side_trim_input)
    return trim


def add_gait_adapter(builder: DiagramBuilder, scenario: Scenario, planner: FootstepPlanner,
                     scheduler: GainScheduler, period: float) -> GaitAdapter | None:
    """Adds the :class:`~cartpush_drake.systems.gait_adapter.GaitAdapter`
    (named ``gait_adapter``) when ``adapt.enabled`` on a multibody straight
    walk: the scheduler's target mass (the load the controller acts on) into
    it, its step length into the planner (left unconnected where the map
    does not cover the walk). None otherwise (a route's plan takes no
    step-length command). With a floor map the adapter reads the map at the
    roughest coefficient the walk may meet (the robot's mu or a patch's):
    conservative."""
    if not (scenario.adapt.enabled and scenario.model == "multibody"
            and scenario.route is None):
        return None
    adapter = builder.AddNamedSystem("gait_adapter", GaitAdapter(
        scenario.adapt, scenario.walk.step_length,
        max([robot_mu(scenario)] + [p.rolling_coefficient for p in robot_floor_patches(scenario)]),
        robot_slope_deg(scenario), period))
    builder.Connect(scheduler.target_mass_output, adapter.mass_estimate_input)
    if adapter.limits:
        builder.Connect(adapter.step_length_output, planner.step_length_input)
    return adapter


def cart_drag_offset(scenario: Scenario, preview: PreviewConfig) -> float:
    """The ZMP shift of the cart's own rolling drag on a straight that a route's
    reference takes out where the drag falls in turns [m]: ``mu m_cart z_h /
    M_c`` with the robot's beliefs (:func:`~cartpush_drake.dynamics.zmp_offset`
    of the cart's own mass, ``robot.cart_mass_kg``); also where the drag
    changes on the robot's floor map (:func:`robot_floor_patches`); 0 for a
    straight walk without one or without the friction compensation
    (``scheduler.compensate_friction``)."""
    if not scenario.scheduler.compensate_friction or (
            scenario.route is None and not robot_floor_patches(scenario)):
        return 0.0
    return zmp_offset(robot_cart_mass(scenario), preview.friction_coefficient,
                      preview.robot_mass, preview.com_height, preview.lever)


def sample_weight_factors(builder: DiagramBuilder, scenario: Scenario, measured: Measured,
                          period: float) -> dict[str, OutputPort]:
    """Adds the systems of the estimator's sample-weight factors that are on and
    returns their weight outputs (1-vectors in [0, 1]) by series name; empty
    when none is on (a new factor adds its system and entry here).
    ``estimator.rolling_gate``: :class:`RollingGate` (leg odometry from the
    encoders and the FSR sums: does the cart roll?); ``sensor_weight``: the
    plant's ``sample_weight`` sensor port when it has one (multibody with
    ``sensors.fault_detection``: 0 at stale FSR or IMU frames, a dropout)."""
    factors: dict[str, OutputPort] = {}
    if scenario.estimator.rolling_gate:
        c = scenario.estimator
        plant, nao = measured.robot
        gate = builder.AddNamedSystem("rolling_gate", RollingGate(
            plant, nao, period, speed_low=c.rolling_speed_low_mps,
            speed_high=c.rolling_speed_high_mps))
        builder.Connect(measured.extra["joint_positions"], gate.joint_positions_input)
        builder.Connect(measured.extra["foot_forces"], gate.foot_forces_input)
        factors["rolling_weight"] = gate.rolling_weight_output
    if "sample_weight" in measured.extra:
        factors["sensor_weight"] = measured.extra["sample_weight"]
    return factors


def weight_product(builder: DiagramBuilder, ports: list[OutputPort]) -> OutputPort:
    """The product of the 1-vector ``ports`` (Drake primitives: Multiplexer →
    SymbolicVectorSystem, direct feedthrough); the port itself when alone."""
    if len(ports) == 1:
        return ports[0]
    mux = builder.AddNamedSystem("sample_weight_mux", Multiplexer(len(ports)))
    for k, port in enumerate(ports):
        builder.Connect(port, mux.get_input_port(k))
    u = [Variable(f"w{k}") for k in range(len(ports))]
    prod = builder.AddNamedSystem("sample_weight_product", SymbolicVectorSystem(
        input=np.array(u), output=np.array([functools.reduce(operator.mul, u)])))
    builder.Connect(mux.get_output_port(0), prod.get_input_port(0))
    return prod.get_output_port(0)


def add_footstep_planner(builder: DiagramBuilder, scenario: Scenario,
                         period: float, *, cart_offset: float = 0.0,
                         axle_x: float = 0.0) -> FootstepPlanner:
    """Adds the diagram's
    :class:`~cartpush_drake.systems.footstep_planner.FootstepPlanner` (named
    ``footstep_planner``):
    the straight walk of ``scenario.walk`` over ``scenario.duration``, or the
    walk along ``scenario.route`` (the cart frame ``cart_offset`` [m] ahead of
    the mid-feet point at t = 0, the path's steering point at chassis x
    ``axle_x`` [m]), updated every ``period`` [s]; its ``step_length`` input is
    left unconnected."""
    if scenario.route is None:
        return builder.AddNamedSystem("footstep_planner", FootstepPlanner(
            scenario.walk, scenario.duration, period=period))
    return builder.AddNamedSystem("footstep_planner", FootstepPlanner(
        scenario.walk, scenario.duration, period=period, route=scenario.route,
        cart_offset=cart_offset, axle_x=axle_x,
        cart_wheels=(scenario.cart.track, scenario.cart.wheelbase)))


def floor_belief(scenario: Scenario, cart_offset: float) -> FloorBelief | None:
    """The robot's map of floor patches (:func:`robot_floor_patches`) as a
    :class:`~cartpush_drake.gait.FloorBelief` at the robot's mu, the cart
    frame ``cart_offset`` [m] ahead of the mid-feet point, the cart model's
    wheel spacing and handle height (the push's pitch moment); None without
    patches."""
    patches = robot_floor_patches(scenario)
    if not patches:
        return None
    return FloorBelief(robot_mu(scenario), patches, float(cart_offset),
                       scenario.cart.wheelbase, scenario.cart.track,
                       pitch_ratio=scenario.cart.handle_height / scenario.cart.wheelbase)


def make_estimator(scenario: Scenario, period: float, floor: FloorBelief | None = None):
    """The mass estimator of ``scenario.estimator.mode``, with the baseline and
    the mu of its calibration file when it names one (the change detector
    knows the cart's own rolling mass, ``robot.cart_mass_kg``, and the
    robot's ``floor`` map; the paper's window estimator assumes one mu)."""
    config = scenario.estimator
    baseline = None
    if config.calibration_file:
        cal = read_calibration(config.calibration_file)
        baseline = (cal.baseline_force_N, cal.baseline_acc_mps2)
        config = dc.replace(config, friction_coefficient=cal.friction_coefficient)
    if config.mode == "changes":
        return LoadChangeEstimator(config, period, baseline=baseline,
                                   cart_mass=robot_cart_mass(scenario), floor=floor,
                                   hand_to_cart=-scenario.cart.handle_offset_x)
    return MassEstimator(config, period, baseline=baseline)


def stack_signals(stack: ControlStack) -> dict[str, OutputPort]:
    """The control stack's signals every run logs, by series name."""
    signals = {
        "zmp_ref": stack.reference.zmp_ref_output,
        "zmp_plan": stack.controller.zmp_plan_output,
        "com_plan": stack.controller.com_plan_output,
        "mass_estimate": stack.estimator.mass_estimate_output,
        "estimate_count": stack.estimator.estimate_count_output,
        "scheduled_mass": stack.scheduler.scheduled_mass_output,
        "trigger_time": stack.scheduler.trigger_time_output,
        "target_mass": stack.scheduler.target_mass_output,
    }
    if isinstance(stack.estimator, LoadChangeEstimator):
        signals["change_count"] = stack.estimator.change_count_output
        signals["baseline_known"] = stack.estimator.baseline_known_output
    signals.update(stack.weight_factors)
    if stack.adapter is not None:
        signals["gait_step_length"] = stack.adapter.step_length_output
        signals["overloaded"] = stack.adapter.overloaded_output
    if stack.trim is not None:
        signals["zmp_trim"] = stack.trim.side_trim_output
    if stack.replanner is not None:
        signals["planned_load"] = stack.replanner.planned_load_output
        signals["replans"] = stack.replanner.replans_output
        signals["route_infeasible"] = stack.replanner.infeasible_output
    obs = stack.observer
    name = "force_estimate" if obs.HasOutputPort("force_estimate") else "force_raw"
    signals["force_estimate"] = obs.GetOutputPort(name)
    return signals
