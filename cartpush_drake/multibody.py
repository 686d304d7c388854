"""The multibody diagram: the NAO walks in a MultibodyPlant pushing the cart.

Diagram (every controller/estimator at the NAO's 10 ms control period)::

    ZmpReference → PreviewController → WalkingIK → plant(NAO + cart + floor)
         ▲               ▲   gains        ▲ foot_forces      │
         └ zmp_offset ─ GainScheduler ◄─ MassEstimator ◄─ ForceObserver
                                                   ▲ (measured signals only)
                 FsrSensors, Imu, encoders → KinematicCom ┘
                 RollingResistance (wheel torques) → plant

The observer side sees only what a NAO has (FSRs, IMU, joint encoders):
``KinematicCom`` turns encoders + IMU orientation + FSRs into the measured CoM,
lever arm (hand height) and CoM acceleration. Ground truth (the plant state,
the push read back from the reaction forces, the true load mass) is only
logged by :func:`run_multibody`, never wired into estimation or control
(``tests/test_multibody_walk.py`` walks the connections to check it).

The settings that walk are those of ``shared/notes/walking_experiment.md``
(kp 1000/6.3, ankles 300/3, 0.75 s steps with 0.15 s double support, 18 mm
lift, ZMP reference +15 mm ahead of the ankle, whole-body CoM correction,
hands following the CoM plan along x, the cart rolling on its axis with a
ball-constrained sliding handle).
"""

from __future__ import annotations

import dataclasses as dc
import math
import time

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    ExternallyAppliedSpatialForce,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain

from cartpush_drake import nao as nao_model
from cartpush_drake.cart import (
    CartConfig,
    FloorConfig,
    add_cart,
    add_floor,
    attach_hands,
    place_cart,
    set_load_mass,
)
from cartpush_drake.gait import FootstepPlan, WalkConfig
from cartpush_drake.preview import GainTable, PreviewConfig
from cartpush_drake.systems.encoders import EncoderConfig, JointEncoders
from cartpush_drake.systems.fsr_sensors import FsrSensors, FsrSensorsConfig
from cartpush_drake.systems.fsr_tare import FsrTare, FsrTareConfig
from cartpush_drake.systems.gain_scheduler import GainScheduler, SchedulerConfig
from cartpush_drake.systems.hand_force import hand_forces_on_cart_W
from cartpush_drake.systems.imu import Imu, ImuConfig
from cartpush_drake.systems.kinematic_com import KinematicCom
from cartpush_drake.systems.preview_controller import PreviewController
from cartpush_drake.systems.rolling_resistance import (
    RollingResistanceConfig,
    add_rolling_resistance,
)
from cartpush_drake.systems.walking_ik import WalkingIK, WalkingIKConfig
from cartpush_drake.systems.zmp_reference import ZmpReference


@dc.dataclass
class MultibodyConfig(WalkingIKConfig):
    """Settings of the multibody NAO + cart simulation (plain types for YAML).

    The walking-pattern fields (torso height, CoM iterations, the arm pose
    ``shoulder_pitch`` …, ``hands_follow_com``, the FDC gains) are inherited
    from :class:`~cartpush_drake.systems.walking_ik.WalkingIKConfig` and
    documented there; with the elbows bent 0.7 rad, ShoulderPitch 0.95 puts the
    hands 0.249 m high, 1.2 0.229 m. The FDC gain is 2e-4: the experiment's
    5e-4 rocked the standing robot from foot to foot.

    Args:
        time_step: plant step [s] (2 ms changes no metric by more than 5 %
            against 1 ms: ``benchmarks/bench_walk.py``).
        kp: PD stiffness of all non-ankle joints [N·m/rad] (≥ 1000 walks).
        kd: PD damping of all non-ankle joints [N·m·s/rad].
        ankle_kp: PD stiffness of the ankle pitch/roll joints [N·m/rad].
        ankle_kd: PD damping of the ankle joints [N·m·s/rad].
        foot_friction: Coulomb friction of the sole spheres [-].
        with_cart: add the cart and hold its handle (False: walk alone).
        rolling_omega_eps: tanh regularisation of the wheel drag [rad/s].
        fall_height: the run stops as fallen when the torso origin is lower
            than this above the floor [m].
        fall_tilt_deg: ...or the torso tilts more than this [deg].
        shove_time: start of a horizontal shove on the torso [s] (< 0: none).
        shove_duration: its duration [s].
        shove_force: its force (x, y) in world [N].
    """

    time_step: float = 0.002  # [s]
    kp: float = 1000.0  # [N·m/rad]
    kd: float = 6.3  # [N·m·s/rad]
    ankle_kp: float = 300.0  # [N·m/rad]
    ankle_kd: float = 3.0  # [N·m·s/rad]
    foot_friction: float = 1.0  # [-]
    with_cart: bool = True
    rolling_omega_eps: float = 0.05  # [rad/s]
    fall_height: float = 0.2  # [m]
    fall_tilt_deg: float = 30.0  # [deg]
    shove_time: float = -1.0  # [s]
    shove_duration: float = 0.1  # [s]
    shove_force: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])  # [N]

    def validate(self) -> None:
        """Raise ValueError on a setting that cannot work."""
        if not 0.0 < self.time_step <= 0.005:
            raise ValueError(f"multibody.time_step must be in (0, 5 ms], got {self.time_step}")
        if min(self.kp, self.kd, self.ankle_kp, self.ankle_kd) <= 0.0:
            raise ValueError("multibody PD gains must be > 0")
        if self.com_iterations < 0 or self.fdc_gain < 0 or self.fdc_leak <= 0:
            raise ValueError("com_iterations >= 0, fdc_gain >= 0 and fdc_leak > 0 needed")
        if len(self.shove_force) != 2:
            raise ValueError("multibody.shove_force needs 2 values (x, y) [N]")

    def walking_ik_config(self) -> WalkingIKConfig:
        """The :class:`WalkingIKConfig` part of these settings."""
        return WalkingIKConfig(**{f.name: getattr(self, f.name)
                                  for f in dc.fields(WalkingIKConfig)})


@dc.dataclass
class MultibodyHandles:
    """What :func:`build_multibody_diagram` built (for the runner and tests).

    Attributes:
        plant, scene_graph: the MultibodyPlant and its SceneGraph.
        nao: the NAO model instance.
        cart: the :class:`~cartpush_drake.cart.CartModel` (None without cart).
        plan: the footstep plan.
        systems: the diagram's LeafSystems by role ("zmp_reference",
            "preview", "scheduler", "walking_ik", "fsr", "imu",
            "kinematic_com", "observer", "estimator", "rolling_resistance").
        q0_nao: the NAO's initial positions (quaternion, xyz, joints).
        X_WC0: the cart's initial chassis pose.
        hand_height: nominal hand height above the soles [m].
        config: the MultibodyConfig used.
        period: control period [s].
    """

    plant: MultibodyPlant
    scene_graph: object
    nao: object
    cart: object
    plan: FootstepPlan
    systems: dict
    q0_nao: np.ndarray
    X_WC0: RigidTransform | None
    hand_height: float
    config: MultibodyConfig
    period: float


def nominal_hand_points(mb: MultibodyConfig) -> tuple[np.ndarray, np.ndarray]:
    """Left and right hand points in the torso frame at the arm pose [m].

    Computed on a throw-away NAO plant, so that the cart's handle height can be
    set before the simulation plant is finalized.
    """
    plant = MultibodyPlant(time_step=1e-3)
    nao = nao_model.add_nao(plant)
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    angles = nao_model.nominal_joint_angles(
        shoulder_pitch=mb.shoulder_pitch, shoulder_roll=mb.shoulder_roll,
        elbow_yaw=mb.elbow_yaw, elbow_roll=mb.elbow_roll)
    for name, value in angles.items():
        plant.GetJointByName(name, nao).set_angle(ctx, value)
    T = plant.GetFrameByName(nao_model.TORSO_BODY, nao)
    return tuple(plant.GetFrameByName(h, nao).CalcPose(ctx, T).translation()
                 for h in (nao_model.LEFT_HAND, nao_model.RIGHT_HAND))


def build_multibody_diagram(
    walk: WalkConfig,
    preview: PreviewConfig,
    scheduler: SchedulerConfig,
    mb: MultibodyConfig,
    cart: CartConfig | None = None,
    floor: FloorConfig | None = None,
    *,
    duration: float,
    gain_table: GainTable | None = None,
    estimator_factory=None,
    fsr_config: FsrSensorsConfig | None = None,
    imu_config: ImuConfig | None = None,
    seed: int = 0,
    encoder_config: EncoderConfig | None = None,
    tare_config: FsrTareConfig | None = None,
    meshcat=None,
) -> tuple[Diagram, MultibodyHandles]:
    """Builds the NAO + cart diagram.

    Args:
        walk, preview, scheduler: the gait, preview and gain-scheduler settings
            (the same classes as the reduced diagram).
        mb: the multibody settings.
        cart, floor: the cart and floor (defaults: ``CartConfig()``, flat).
            The cart's ``handle_height`` is replaced by the nominal hand height.
        duration: simulated time the plan must cover [s].
        gain_table: the preview gain table (default: computed, 0–8 kg).
        estimator_factory: ``f(builder, measured) -> (mass_port, count_port,
            systems: dict)``, adding the force observer and mass estimator;
            ``measured`` maps names to the measured output ports
            ("zmp_measured", "com_measured", "com_acc_measured", "lever_arm",
            "foot_forces", "fsr_forces" (tared when the tare is on),
            "fsr_forces_raw", "joint_positions" (the encoder readings),
            "imu_orientation", "imu_linear_acceleration"). None: constant
            estimate 0 kg (the
            scheduler's "given" mass source still works).
        fsr_config, imu_config: sensor models (default ideal).
        encoder_config: joint-encoder quantisation (default ideal: none);
            when active a ``JointEncoders`` system ("encoder_quantizer")
            sits between the encoder selector and ``KinematicCom``.
        tare_config: in-air FSR tare; when enabled an ``FsrTare``
            ("fsr_tare") feeds ``KinematicCom`` and ``measured["fsr_forces"]``
            (the controller's foot forces stay untared).
        seed: sensor-noise seed.
        meshcat: a Meshcat to visualise in (None: no visualizer).

    Returns:
        ``(diagram, handles)``.
    """
    mb.validate()
    cart_cfg = cart or CartConfig()
    floor_cfg = floor or FloorConfig()
    T = preview.period
    plan = FootstepPlan(walk, duration)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=mb.time_step, contact_model="point",
                             discrete_contact_approximation="lagged"), builder)
    nao = nao_model.add_nao(plant, kp=mb.kp, kd=mb.kd, ankle_kp=mb.ankle_kp,
                            ankle_kd=mb.ankle_kd, foot_friction=mb.foot_friction)
    add_floor(plant, floor_cfg)
    p_TL, p_TR = nominal_hand_points(mb)
    hand_height = float(0.5 * (p_TL[2] + p_TR[2]) + mb.torso_height)
    cart_model = None
    X_WC_nominal = None
    if mb.with_cart:
        cart_cfg = dc.replace(cart_cfg, handle_height=hand_height)
        cart_model = add_cart(plant, cart_cfg)
        # coupling configuration with the torso at x = 0 (shifted at run time)
        p_WL = p_TL + [0.0, 0.0, mb.torso_height]
        p_WR = p_TR + [0.0, 0.0, mb.torso_height]
        x_mid = 0.5 * (p_WL[0] + p_WR[0])
        X_WC_nominal = RigidTransform([x_mid - cart_cfg.handle_offset_x, 0.0, 0.0])
        attach_hands(plant, nao, cart_model, [p_WL, p_WR], X_WC_nominal,
                     hand_frame_names=(nao_model.LEFT_HAND, nao_model.RIGHT_HAND))
    plant.Finalize()
    systems: dict = {}

    # Sensors: FSRs (ZMP, foot forces), IMU, encoders.
    fsr = builder.AddSystem(FsrSensors(plant, scene_graph, nao, fsr_config, seed=seed))
    fsr.set_name("fsr_sensors")
    builder.Connect(plant.get_contact_results_output_port(),
                    fsr.contact_results_input_port)
    builder.Connect(plant.get_body_poses_output_port(), fsr.body_poses_input_port)
    imu = builder.AddSystem(Imu(plant, nao, imu_config, seed=seed + 1))
    imu.set_name("imu")
    builder.Connect(plant.get_body_poses_output_port(), imu.GetInputPort("body_poses"))
    builder.Connect(plant.get_body_spatial_velocities_output_port(),
                    imu.GetInputPort("body_spatial_velocities"))
    builder.Connect(plant.get_body_spatial_accelerations_output_port(),
                    imu.GetInputPort("body_spatial_accelerations"))
    encoders = builder.AddSystem(MatrixGain(KinematicCom.encoder_selector(plant, nao)))
    encoders.set_name("joint_encoders")
    builder.Connect(plant.get_state_output_port(nao), encoders.get_input_port())
    kcom = builder.AddSystem(KinematicCom(plant, nao, period=T))
    kcom.set_name("kinematic_com")
    joint_port = encoders.get_output_port()
    if encoder_config is not None and encoder_config.active:
        quant = builder.AddNamedSystem(
            "encoder_quantizer", JointEncoders(len(nao_model.JOINT_NAMES), encoder_config))
        builder.Connect(joint_port, quant.joint_positions_true_input)
        joint_port = quant.joint_positions_output
        systems["encoder_quantizer"] = quant
    fsr_port = fsr.fsr_forces_port
    if tare_config is not None and tare_config.enabled:
        tare = builder.AddNamedSystem("fsr_tare", FsrTare(tare_config, plan))
        builder.Connect(fsr.fsr_forces_port, tare.fsr_forces_input)
        fsr_port = tare.fsr_forces_tared_output
        systems["fsr_tare"] = tare
    builder.Connect(joint_port, kcom.joint_positions_input)
    builder.Connect(imu.orientation_port, kcom.imu_orientation_input)
    builder.Connect(imu.linear_acceleration_port, kcom.imu_linear_acceleration_input)
    builder.Connect(fsr_port, kcom.fsr_forces_input)
    builder.Connect(fsr.zmp_port, kcom.zmp_measured_input)
    systems.update(fsr=fsr, imu=imu, kinematic_com=kcom, encoders=encoders)

    # Cart rolling resistance.
    if cart_model is not None:
        rr, _ = add_rolling_resistance(builder, plant, cart_model,
                                       RollingResistanceConfig(
                                           c_rr=floor_cfg.c_rr(),
                                           omega_eps=mb.rolling_omega_eps,
                                           period=T))
        systems["rolling_resistance"] = rr

    # Observer and estimator (measured signals only), or a constant estimate.
    measured = {
        "zmp_measured": fsr.zmp_port,
        "com_measured": kcom.com_measured_output,
        "com_acc_measured": kcom.com_acc_measured_output,
        "lever_arm": kcom.hand_height_output,
        "foot_forces": fsr.foot_forces_port,
        "fsr_forces": fsr_port,
        "fsr_forces_raw": fsr.fsr_forces_port,
        "joint_positions": joint_port,
        "imu_orientation": imu.orientation_port,
        "imu_linear_acceleration": imu.linear_acceleration_port,
    }
    if estimator_factory is None:
        src = builder.AddSystem(ConstantVectorSource([0.0]))
        src.set_name("no_mass_estimate")
        cnt = builder.AddSystem(ConstantVectorSource([0.0]))
        cnt.set_name("no_estimate_count")
        mass_port, count_port = src.get_output_port(), cnt.get_output_port()
    else:
        mass_port, count_port, est_systems = estimator_factory(builder, measured)
        systems.update(est_systems)

    # Controller: reference, scheduler, preview, walking IK.
    table = gain_table or GainTable(preview)
    sched = builder.AddSystem(GainScheduler(table, scheduler, T))
    sched.set_name("gain_scheduler")
    builder.Connect(mass_port, sched.mass_estimate_input)
    builder.Connect(count_port, sched.estimate_count_input)
    zref = builder.AddSystem(ZmpReference(plan, T, preview.n_preview, duration))
    zref.set_name("zmp_reference")
    builder.Connect(sched.zmp_offset_output, zref.zmp_offset_input)
    c0 = plan.zmp_reference(0.0)
    ctrl = builder.AddSystem(PreviewController(preview, initial_com=tuple(c0)))
    ctrl.set_name("preview_controller")
    builder.Connect(zref.zmp_ref_window_output, ctrl.zmp_ref_window_input)
    builder.Connect(sched.gains_output, ctrl.gains_input)
    wik = builder.AddSystem(WalkingIK(plant, nao, plan, mb.walking_ik_config(),
                                      initial_com=tuple(c0), period=T))
    wik.set_name("walking_ik")
    builder.Connect(ctrl.com_plan_output, wik.com_plan_input)
    builder.Connect(fsr.foot_forces_port, wik.foot_forces_input)
    builder.Connect(wik.desired_state_output, plant.get_desired_state_input_port(nao))
    systems.update(zmp_reference=zref, preview=ctrl, scheduler=sched, walking_ik=wik)

    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams

        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                       MeshcatVisualizerParams(publish_period=1 / 32))
    diagram = builder.Build()
    diagram.set_name("cartpush_multibody")
    q0 = wik.initial_positions()
    X_WC0 = None
    if X_WC_nominal is not None:
        X_WC0 = RigidTransform([X_WC_nominal.translation()[0] + q0[4], q0[5], 0.0])
    return diagram, MultibodyHandles(
        plant=plant, scene_graph=scene_graph, nao=nao, cart=cart_model, plan=plan,
        systems=systems, q0_nao=q0, X_WC0=X_WC0, hand_height=hand_height,
        config=mb, period=T)


def observer_estimator_factory(observer_config, estimator_config, step_times,
                               period: float = 0.01):
    """An ``estimator_factory`` with the project's ForceObserver and MassEstimator.

    The observer reads the measured ZMP, CoM, CoM acceleration and lever arm
    (hand height); the estimator the observer's per-tick force (``force_raw``:
    whole-step means need no filter) and the measured CoM acceleration.
    Nothing else is connected.

    Args:
        observer_config: a :class:`~cartpush_drake.systems.force_observer.ForceObserverConfig`.
        estimator_config: a :class:`~cartpush_drake.systems.mass_estimator.MassEstimatorConfig`.
        step_times: the plan's step boundaries [s].
        period: control period [s].
    """
    from cartpush_drake.systems.force_observer import ForceObserver
    from cartpush_drake.systems.mass_estimator import MassEstimator

    def factory(builder, measured):
        obs = builder.AddSystem(ForceObserver(observer_config, period))
        obs.set_name("force_observer")
        for name in ("zmp_measured", "com_measured", "com_acc_measured", "lever_arm"):
            builder.Connect(measured[name], obs.GetInputPort(name))
        est = builder.AddSystem(MassEstimator(estimator_config, step_times, period))
        est.set_name("mass_estimator")
        builder.Connect(obs.GetOutputPort("force_raw"),
                        est.GetInputPort("force_estimate"))
        builder.Connect(measured["com_acc_measured"],
                        est.GetInputPort("com_acc_measured"))
        return (est.mass_estimate_output, est.estimate_count_output,
                {"observer": obs, "estimator": est})

    return factory


# ---------------------------------------------------------------------------
# Runner
# ---------------------------------------------------------------------------
@dc.dataclass
class MultibodyRun:
    """The result of :func:`run_multibody`.

    Attributes:
        log: per-tick signals, numpy arrays keyed by name (see
            :func:`run_multibody`).
        fell: whether the robot fell.
        fall_time: time of the fall [s] (NaN if it did not fall).
        sim_time: simulated time [s].
        wall_time: wall-clock time of the simulation loop [s].
        realtime_factor: sim_time / wall_time.
        load_time: when the load was set [s] (NaN: never).
    """

    log: dict
    fell: bool
    fall_time: float
    sim_time: float
    wall_time: float
    realtime_factor: float
    load_time: float
    context: object = None  # the root context at the end (for loggers added by callers)


def initialize_context(diagram: Diagram, handles: MultibodyHandles, context=None):
    """Puts the NAO at its t = 0 pose and the cart at its handle; returns the context."""
    context = context or diagram.CreateDefaultContext()
    plant = handles.plant
    pc = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(pc, handles.nao, handles.q0_nao)
    plant.SetVelocities(pc, handles.nao, np.zeros(plant.num_velocities(handles.nao)))
    if handles.cart is not None:
        place_cart(plant, pc, handles.cart, handles.X_WC0)
        set_load_mass(plant, pc, handles.cart, handles.cart.config.load_mass)
    return context


def torso_tilt(R: np.ndarray) -> float:
    """Angle between the torso z axis and world z [rad]."""
    return math.acos(min(1.0, max(-1.0, float(R[2, 2]))))


def run_multibody(diagram: Diagram, handles: MultibodyHandles, *, duration: float,
                  load_mass_kg: float = 0.0, load_time: float = math.inf,
                  meshcat=None, log_push: bool = True) -> MultibodyRun:
    """Simulates, adding the load at ``load_time``; stops cleanly at a fall.

    Each control tick (``handles.period``) the loop advances the simulator and
    logs (arrays with one row per tick; world frame, SI units):

    * ``t`` [s];
    * ``zmp_measured`` (2) FSR ZMP [m]; ``zmp_plan`` (2) the preview's ZMP;
      ``zmp_ref`` (2) the reference incl. the scheduler offset [m];
    * ``support_plan`` (2) the plan's support point, ``support_measured`` (2)
      the same weights on the measured soles, ``w_left`` the plan's left-foot
      weight; ``phase`` 0 double support, 1 left stance, 2 right stance;
    * ``com_plan`` (6) [x, ẋ, ẍ, y, ẏ, ÿ]; ``com_true`` (3) the true whole-body
      CoM (ground truth) [m]; ``com_measured`` (3) KinematicCom's [m];
    * ``push_true`` (3) the hands' force on the handle, ground truth [N];
    * ``foot_forces`` (2) FSR sums left/right [N]; ``fsr_total`` [N];
    * ``torso_tilt_deg`` [deg]; ``torso_pos`` (3) [m];
    * ``feet`` (6) measured soles [p_L; p_R], ``feet_target`` (6) commanded [m];
    * ``hand_height`` measured [m]; ``cart_x`` chassis x [m];
    * ``scheduled_mass`` [kg]; ``load_true`` the true load [kg] (ground truth);
    * ``mass_estimate`` [kg] and ``force_estimate`` (2) [N] when an estimator
      is present (NaN otherwise).

    Args:
        diagram, handles: from :func:`build_multibody_diagram`.
        duration: simulated time [s].
        load_mass_kg: the load put on the cart at ``load_time`` [kg].
        load_time: when [s] (between two ticks; ``inf``: never).
        meshcat: record the run into this Meshcat (its recording is started
            and stopped here; publish it with ``meshcat.PublishRecording()``,
            e.g. after :func:`cartpush_drake.recording.add_overlays`).
        log_push: read the true push from the reaction forces each tick.
    """
    plant = handles.plant
    T = handles.period
    mb = handles.config
    context = initialize_context(diagram, handles)
    simulator = Simulator(diagram, context)
    pc = plant.GetMyMutableContextFromRoot(context)
    s = handles.systems
    ctx_of = {k: v.GetMyContextFromRoot(context) for k, v in s.items()}
    torso = plant.GetBodyByName(nao_model.TORSO_BODY, handles.nao)
    soles = [plant.GetFrameByName(n, handles.nao)
             for n in (nao_model.LEFT_SOLE, nao_model.RIGHT_SOLE)]
    plan = handles.plan
    estimator = s.get("estimator")
    observer = s.get("observer")
    if meshcat is not None:
        # the ZMP marker, trace and support polygon are animated into this
        # recording afterwards (cartpush_drake.recording.add_overlays)
        meshcat.StartRecording(frames_per_second=32)
    rows: dict[str, list] = {}

    def put(name, value):
        rows.setdefault(name, []).append(value)

    simulator.Initialize()
    n_ticks = int(round(duration / T))
    fell, fall_time = False, math.nan
    loaded_at = math.nan
    shove_on = False
    load_now = 0.0 if handles.cart is None else handles.cart.config.load_mass
    wall0 = time.perf_counter()
    for k in range(1, n_ticks + 1):
        t = k * T
        # load and shove (events between ticks)
        if handles.cart is not None and math.isnan(loaded_at) and t - T >= load_time:
            set_load_mass(plant, pc, handles.cart, load_mass_kg)
            load_now = load_mass_kg
            loaded_at = t - T
        if mb.shove_time >= 0:
            active = mb.shove_time <= t - T < mb.shove_time + mb.shove_duration
            if active != shove_on:
                f = ExternallyAppliedSpatialForce()
                f.body_index = torso.index()
                f.p_BoBq_B = np.zeros(3)
                fx, fy = (mb.shove_force if active else (0.0, 0.0))
                f.F_Bq_W = SpatialForce(np.zeros(3), np.array([fx, fy, 0.0]))
                plant.get_applied_spatial_force_input_port().FixValue(pc, [f])
                shove_on = active
        simulator.AdvanceTo(t)
        # log
        X_WT = torso.EvalPoseInWorld(pc)
        tilt = math.degrees(torso_tilt(X_WT.rotation().matrix()))
        p_l = soles[0].CalcPoseInWorld(pc).translation()
        p_r = soles[1].CalcPoseInWorld(pc).translation()
        phase, w_l = plan.support_phase(t)
        put("t", t)
        put("zmp_measured", s["fsr"].zmp_port.Eval(ctx_of["fsr"]).copy())
        put("zmp_plan", s["preview"].zmp_plan_output.Eval(ctx_of["preview"]).copy())
        put("zmp_ref", s["zmp_reference"].zmp_ref_output.Eval(
            ctx_of["zmp_reference"]).copy())
        put("support_plan", plan.support_point(t))
        put("support_measured", w_l * p_l[:2] + (1.0 - w_l) * p_r[:2])
        put("w_left", w_l)
        put("phase", {"D": 0, "L": 1, "R": 2}[phase])
        put("com_plan", s["preview"].com_plan_output.Eval(ctx_of["preview"]).copy())
        put("com_true", plant.CalcCenterOfMassPositionInWorld(pc, [handles.nao]))
        put("com_measured", s["kinematic_com"].com_measured_output.Eval(
            ctx_of["kinematic_com"]).copy())
        put("hand_height", float(s["kinematic_com"].hand_height_output.Eval(
            ctx_of["kinematic_com"])[0]))
        ff = s["fsr"].foot_forces_port.Eval(ctx_of["fsr"]).copy()
        put("foot_forces", ff)
        put("fsr_total", float(ff.sum()))
        put("torso_tilt_deg", tilt)
        put("torso_pos", X_WT.translation().copy())
        put("feet", np.concatenate([p_l, p_r]))
        put("feet_target", s["walking_ik"].feet_target_output.Eval(
            ctx_of["walking_ik"]).copy())
        put("scheduled_mass", float(s["scheduler"].scheduled_mass_output.Eval(
            ctx_of["scheduler"])[0]))
        put("load_true", load_now)
        if handles.cart is not None:
            put("cart_x", float(handles.cart.chassis.EvalPoseInWorld(pc)
                                .translation()[0]))
            if log_push:
                put("push_true", hand_forces_on_cart_W(plant, pc, handles.nao)
                    .sum(axis=0))
        if estimator is not None:
            put("mass_estimate", float(estimator.mass_estimate_output.Eval(
                ctx_of["estimator"])[0]))
        if observer is not None:
            put("force_estimate", observer.GetOutputPort("force_estimate").Eval(
                ctx_of["observer"]).copy())
        if X_WT.translation()[2] < mb.fall_height or tilt > mb.fall_tilt_deg:
            fell, fall_time = True, t
            break
    wall = time.perf_counter() - wall0
    if meshcat is not None:
        meshcat.StopRecording()
    log = {k: np.asarray(v) for k, v in rows.items()}
    sim_time = float(context.get_time())
    return MultibodyRun(log=log, fell=fell, fall_time=fall_time, sim_time=sim_time,
                        wall_time=wall, realtime_factor=sim_time / max(wall, 1e-9),
                        load_time=loaded_at, context=context)


# ---------------------------------------------------------------------------
# Walk statistics (evaluation only)
# ---------------------------------------------------------------------------
def step_window(plan: FootstepPlan, t_start: float, n_steps: int) -> tuple[float, float]:
    """``[t_a, t_b)`` covering ``n_steps`` whole steps, starting at the first step
    boundary at or after ``t_start`` [s]."""
    b = plan.step_boundaries()
    i = int(np.searchsorted(b, t_start - 1e-9))
    if i + n_steps >= len(b):
        raise ValueError(f"not {n_steps} whole steps after t = {t_start} s")
    return float(b[i]), float(b[i + n_steps])


def local_zmp_deviation(log: dict) -> np.ndarray:
    """Per tick ``(ZMP_meas − S_meas) − (ZMP_plan − S_plan)`` (x, y) [m].

    S is the support point (the plan's foot weights on the measured or the
    planned soles), so foot drift and slip cancel: the paper's local ZMP.
    """
    return ((log["zmp_measured"] - log["support_measured"])
            - (log["zmp_plan"] - log["support_plan"]))


def mean_local_zmp_offset(log: dict, t_a: float, t_b: float) -> np.ndarray:
    """Mean local ZMP deviation (x, y) over ``[t_a, t_b)`` [m]."""
    t = log["t"]
    m = (t >= t_a - 1e-9) & (t < t_b - 1e-9)
    if not np.any(m):
        raise ValueError(f"no samples in [{t_a}, {t_b})")
    return local_zmp_deviation(log)[m].mean(axis=0)


def foot_slip_per_stance(log: dict, plan: FootstepPlan, settle: float = 0.05
                         ) -> np.ndarray:
    """Largest horizontal sole displacement within each stance phase [m].

    A stance of a foot runs from its landing (+ ``settle`` s) to its next lift
    (the plan's times); the displacement is taken from the stance's first
    sample. Returns one value per stance with samples.
    """
    t = log["t"]
    feet = log["feet"]
    out = []
    for k, side in enumerate("LR"):
        steps = [fs for fs in plan.footsteps if fs.side == side]
        starts = [0.0] + [fs.t_land + settle for fs in steps]
        ends = [fs.t_lift for fs in steps] + [math.inf]
        for a, b in zip(starts, ends, strict=True):
            m = (t >= a) & (t < b)
            if m.sum() < 2:
                continue
            p = feet[m][:, 3 * k:3 * k + 2]
            out.append(float(np.max(np.linalg.norm(p - p[0], axis=1))))
    return np.asarray(out)


def walk_summary(run: MultibodyRun, plan: FootstepPlan) -> dict:
    """Distance, tilt, slip and CoM tracking of a run (plain floats)."""
    log = run.log
    feet = log["feet"]
    x0 = 0.5 * (feet[0, 0] + feet[0, 3])
    x1 = 0.5 * (feet[-1, 0] + feet[-1, 3])
    slip = foot_slip_per_stance(log, plan)
    com_err = log["com_true"][:, :2] - log["com_plan"][:, [0, 3]]
    return {
        "fell": bool(run.fell),
        "fall_time_s": float(run.fall_time),
        "sim_time_s": float(run.sim_time),
        "walked_m": float(x1 - x0),
        "torso_tilt_max_deg": float(log["torso_tilt_deg"].max()),
        "slip_max_per_stance_m": float(slip.max()) if len(slip) else 0.0,
        "com_tracking_rms_m": [float(v) for v in np.sqrt(np.mean(com_err**2, 0))],
        "realtime_factor": float(run.realtime_factor),
    }
