"""Shared test scaffolding (not a test module): the NAO on flat ground, a
system's port sizes, step times for an estimator's plan input, the sensor
models of the study scenario, a cart pushed alone and the NAO standing with
the cart."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    ExternallyAppliedSpatialForce,
    MultibodyPlantConfig,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.diagrams.standing import build_standing_scene, fsr_normal_sum
from cartpush_drake.robots import nao as N
from cartpush_drake.robots.cart import CartConfig, add_cart, place_cart
from cartpush_drake.robots.floor import FloorConfig, add_floor, cart_pose_on_floor
from cartpush_drake.scenario import load_scenario
from cartpush_drake.systems.fsr_sensors import FsrSensorsConfig
from cartpush_drake.systems.hand_force import (
    hand_forces_on_cart_W,
    handle_force_on_chassis_W,
)
from cartpush_drake.systems.rolling_resistance import (
    RollingResistanceConfig,
    add_rolling_resistance,
)

#: A noisy FSR model (noise, bias, gain errors, quantisation).
NOISY = FsrSensorsConfig(noise_std=0.3, bias=(0.1,) * 8,
                         gain_error=(0.02, -0.02, 0, 0, 0, 0, 0, 0.05),
                         quantization=0.01)
#: The mass-accuracy study's scenario, whose sensor models the tests use.
STUDY = load_scenario(DIAGRAMS_DIR / "study_mass_accuracy.yaml")
#: An IMU orientation bias: 0.25° roll, 0.5° pitch.
TILT = [math.radians(0.25), math.radians(0.5), 0.0]
PUSH_N = 2.0  # [N], along world +x on the chassis


def nao_on_flat_ground(builder, time_step: float = 1e-3):
    """Adds a finalized discrete plant (SAP lagged, point contact) holding the
    NAO on flat ground to ``builder``; returns ``(plant, scene_graph, nao)``."""
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=time_step, discrete_contact_approximation="lagged",
                             contact_model="point"), builder)
    nao = N.add_nao(plant)
    add_floor(plant, FloorConfig())
    plant.Finalize()
    return plant, scene_graph, nao


def plant_and_builder():
    """A new builder holding the NAO on flat ground: ``(builder, plant, scene_graph, nao)``."""
    builder = DiagramBuilder()
    plant, scene_graph, nao = nao_on_flat_ground(builder)
    return builder, plant, scene_graph, nao


def ports(system):
    """The input and output port sizes of ``system``, by name: ``(ins, outs)``."""
    ins = {system.get_input_port(i).get_name(): system.get_input_port(i).size()
           for i in range(system.num_input_ports())}
    outs = {system.get_output_port(i).get_name(): system.get_output_port(i).size()
            for i in range(system.num_output_ports())}
    return ins, outs


class StepTimes:
    """A stand-in for the footstep plan on an estimator's ``plan`` input: only
    its step boundaries, the given times [s], and a constant heading [rad]
    (synthetic walks that are no :class:`~cartpush_drake.gait.FootstepPlan`)."""

    def __init__(self, times, heading: float = 0.0):
        self._times = np.asarray(times, dtype=float)
        self._heading = float(heading)

    def step_boundaries(self) -> np.ndarray:
        """The step boundaries [s]."""
        return self._times

    def heading(self, t: float) -> float:
        """The walk's heading at ``t`` [rad] (constant)."""
        return self._heading


def study_out(standing, key, port):
    """The value of output ``port`` of system ``key`` in the ``study_standing``
    fixture's final context."""
    _, _, ctx, s = standing
    sys = s[key]
    return sys.GetOutputPort(port).Eval(sys.GetMyContextFromRoot(ctx)).copy()


class CartRun:
    """A cart pushed by a constant force along the floor at its start point."""

    def __init__(self, *, push: float, floor: FloorConfig | None = None,
                 x0: float = 0.0, mode: str = "per_step", load: float = 0.0):
        self.floor = floor or FloorConfig()  # its patches: the wheels' own C_rr
        builder = DiagramBuilder()
        self.plant, _ = AddMultibodyPlant(
            MultibodyPlantConfig(time_step=1e-3, contact_model="point",
                                 discrete_contact_approximation="lagged"), builder)
        add_floor(self.plant, self.floor)
        self.cart = add_cart(self.plant, CartConfig(load_mass=load))
        self.plant.Finalize()
        self.rr, _ = add_rolling_resistance(
            builder, self.plant, self.cart,
            RollingResistanceConfig(c_rr=self.floor.c_rr(), mode=mode,
                                    patches=list(self.floor.patches)))
        X_WC = cart_pose_on_floor(self.floor, x0)
        self.dir_W = X_WC.rotation().col(0)  # chassis x = rolling direction
        force = ExternallyAppliedSpatialForce()
        force.body_index = self.cart.chassis.index()
        force.p_BoBq_B = np.array([0.0, 0.0, 0.1])
        force.F_Bq_W = SpatialForce(np.zeros(3), push * self.dir_W)
        src = builder.AddSystem(ConstantValueSource(AbstractValue.Make([force])))
        builder.Connect(src.get_output_port(),
                        self.plant.get_applied_spatial_force_input_port())
        self.diagram = builder.Build()
        self.sim = Simulator(self.diagram)
        self.ctx = self.sim.get_mutable_context()
        self.pc = self.plant.GetMyMutableContextFromRoot(self.ctx)
        place_cart(self.plant, self.pc, self.cart, X_WC)
        self.sim.Initialize()
        self.t, self.s, self.v, self.N = [], [], [], []
        self._p0 = X_WC.translation()

    def advance(self, t_end: float, dt: float = 0.01) -> None:
        """Advances to t_end, logging along-track position/speed and ΣN every dt."""
        t = self.ctx.get_time()
        rr_ctx = self.rr.GetMyContextFromRoot(self.ctx)
        while t < t_end - 1e-9:
            t = min(t + dt, t_end)
            self.sim.AdvanceTo(t)
            X = self.plant.EvalBodyPoseInWorld(self.pc, self.cart.chassis)
            V = self.plant.EvalBodySpatialVelocityInWorld(self.pc, self.cart.chassis)
            self.t.append(t)
            self.s.append(float(self.dir_W @ (X.translation() - self._p0)))
            self.v.append(float(self.dir_W @ V.translational()))
            self.N.append(float(np.sum(
                self.rr.GetOutputPort("wheel_normal_forces").Eval(rr_ctx))))

    def acceleration(self, t0: float, t1: float) -> float:
        """Least-squares slope of the along-track speed over [t0, t1] [m/s²]."""
        t, v = np.array(self.t), np.array(self.v)
        m = (t > t0) & (t <= t1)
        return float(np.polyfit(t[m], v[m], 1)[0])

    def mean_normal(self, t0: float, t1: float) -> float:
        """Mean of the summed wheel normal forces over (t0, t1] [N]."""
        t, N = np.array(self.t), np.array(self.N)
        return float(np.mean(N[(t > t0) & (t <= t1)]))


def run_standing_scene(push_N: float, duration: float = 2.0, window: float = 0.5) -> dict:
    """Simulates the standing scene; means over the last ``window`` s, 10 ms ticks."""
    scene = build_standing_scene(push_N=push_N)
    sim, plant, ctx = scene.simulator, scene.plant, scene.plant_context
    sim.Initialize()
    torso = plant.GetBodyByName(N.TORSO_BODY, scene.nao)
    log = {"hands": [], "handle": [], "fsr": [], "torso_z": [], "sensor": []}
    sensor = scene.hand_force_sensor
    sensor_ctx = sensor.GetMyContextFromRoot(sim.get_context())
    for t in np.arange(0.01, duration + 1e-9, 0.01):
        sim.AdvanceTo(t)
        if t > duration - window:
            log["hands"].append(hand_forces_on_cart_W(plant, ctx, scene.nao))
            log["handle"].append(handle_force_on_chassis_W(plant, ctx, scene.cart))
            log["fsr"].append(fsr_normal_sum(plant, ctx, scene.nao))
            log["sensor"].append(np.concatenate([
                sensor.GetOutputPort("F_Hands_W").Eval(sensor_ctx),
                sensor.GetOutputPort("F_Handle_W").Eval(sensor_ctx)]))
        log["torso_z"].append(plant.EvalBodyPoseInWorld(ctx, torso).translation()[2])
    X_WC = plant.EvalBodyPoseInWorld(ctx, scene.cart.chassis)
    return {
        "hands": np.mean(log["hands"], axis=0),  # (2, 3)
        "sensor": np.mean(log["sensor"], axis=0),  # (9,) left, right, handle
        "handle": np.mean(log["handle"], axis=0),
        "fsr": float(np.mean(log["fsr"])),
        "torso_z_min": float(np.min(log["torso_z"])),
        "weight": float(plant.CalcTotalMass(ctx, [scene.nao]) * 9.81),
        "cart_dx": float(X_WC.translation()[0] - scene.X_WC.translation()[0]),
        "hand_z": scene.hand_points_W[:, 2],
    }
