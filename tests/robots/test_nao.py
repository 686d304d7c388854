"""Tests of the NAO H25 V5 model (models/nao/nao.urdf) and its loader."""

from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    DiscreteContactApproximation,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from cartpush_drake import MODELS_DIR
from cartpush_drake.robots import nao as N

PLANT_CONFIG = MultibodyPlantConfig(
    time_step=1e-3, discrete_contact_approximation="lagged", contact_model="point"
)


def _load_generator():
    spec = importlib.util.spec_from_file_location(
        "make_nao_urdf", MODELS_DIR / "nao" / "make_nao_urdf.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _make_plant(*, weld_torso: bool = False, **kwargs):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(PLANT_CONFIG, builder)
    nao = N.add_nao(plant, **kwargs)
    if weld_torso:
        plant.WeldFrames(plant.world_frame(),
                         plant.GetFrameByName(N.TORSO_BODY, nao),
                         RigidTransform([0, 0, 1.0]))
    plant.Finalize()
    return builder, plant, scene_graph, nao


@pytest.fixture(scope="module")
def model():
    """A finalized plant holding one NAO (free-floating) and its context."""
    builder, plant, scene_graph, nao = _make_plant()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    return plant, scene_graph, nao, diagram, plant.GetMyContextFromRoot(context)


# Published ranges in degrees ([S6]/[S12]/[S13], nao_facts.md §4).
PUBLISHED_LIMITS_DEG = {
    "HeadYaw": (-119.5, 119.5),
    "HeadPitch": (-38.5, 29.5),
    "LShoulderPitch": (-119.5, 119.5),
    "RShoulderPitch": (-119.5, 119.5),
    "LShoulderRoll": (-18.0, 76.0),
    "RShoulderRoll": (-76.0, 18.0),
    "LElbowYaw": (-119.5, 119.5),
    "LElbowRoll": (-88.5, -2.0),
    "RElbowRoll": (2.0, 88.5),
    "LWristYaw": (-104.5, 104.5),
    "LHipYawPitch": (-65.62, 42.44),
    "LHipRoll": (-21.74, 45.29),
    "RHipRoll": (-45.29, 21.74),
    "LHipPitch": (-88.0, 27.73),
    "LKneePitch": (-5.29, 121.04),
    "LAnklePitch": (-68.15, 52.86),
    "RAnklePitch": (-67.97, 53.40),
    "LAnkleRoll": (-22.79, 44.06),
    "RAnkleRoll": (-44.06, 22.79),
}


def test_committed_urdf_is_generated():
    """models/nao/nao.urdf equals what make_nao_urdf.py generates."""
    gen = _load_generator()
    assert N.NAO_URDF.read_text() == gen.generate()


def test_total_mass(model):
    """The model weighs 5.305 ± 0.005 kg (published V5 total 5.30535 kg)."""
    plant, _, nao, _, ctx = model
    mass = plant.CalcTotalMass(ctx, [nao])
    assert mass == pytest.approx(5.305, abs=0.005)
    assert mass == pytest.approx(N.TOTAL_MASS, abs=1e-9)


def test_joint_names_and_actuators(model):
    """26 revolute joints with the Aldebaran names; 25 actuators (no
    RHipYawPitch actuator), effort limits as published, one coupler."""
    plant, _, nao, _, _ = model
    revolute = sorted(plant.get_joint(j).name() for j in plant.GetJointIndices(nao)
                      if plant.get_joint(j).type_name() == "revolute")
    assert len(N.JOINT_NAMES) == 26
    assert revolute == sorted(N.JOINT_NAMES)
    actuated = [plant.get_joint_actuator(a).joint().name()
                for a in plant.GetJointActuatorIndices(nao)]
    assert sorted(actuated) == sorted(N.ACTUATED_JOINTS)
    assert len(actuated) == 25 and "RHipYawPitch" not in actuated
    effort = {plant.get_joint_actuator(a).joint().name():
              plant.get_joint_actuator(a).effort_limit()
              for a in plant.GetJointActuatorIndices(nao)}
    published = {"HeadYaw": 1.547, "LShoulderPitch": 1.329, "LShoulderRoll": 1.7835,
                 "RShoulderRoll": 1.783, "LWristYaw": 0.4075, "LHand": 0.292,
                 "LHipYawPitch": 3.348, "LHipPitch": 3.023, "RKneePitch": 3.0226,
                 "RAnkleRoll": 3.348}
    for name, value in published.items():
        assert effort[name] == pytest.approx(value, abs=1e-9), name
    assert plant.num_constraints() == 1


def test_joint_limits_as_published(model):
    """Position limits match the published degree ranges (± 0.01°) and
    velocity limits the URDF figures (spot check)."""
    plant, _, nao, _, _ = model
    for name, (lo, hi) in PUBLISHED_LIMITS_DEG.items():
        joint = plant.GetJointByName(name, nao)
        assert math.degrees(joint.position_lower_limits()[0]) == pytest.approx(
            lo, abs=0.01), name
        assert math.degrees(joint.position_upper_limits()[0]) == pytest.approx(
            hi, abs=0.01), name
    vel = {"HeadYaw": 8.26797, "HeadPitch": 7.19407, "LWristYaw": 24.6229,
           "LHipRoll": 4.16174, "RKneePitch": 6.40239, "LHand": 8.33}
    for name, v in vel.items():
        assert plant.GetJointByName(name, nao).velocity_upper_limits()[0] == v
    hand = plant.GetJointByName("LHand", nao)
    assert (hand.position_lower_limits()[0], hand.position_upper_limits()[0]) == (
        0.0, 1.0)


def test_torso_height_zero_pose(model):
    """Zero pose, straight legs: torso origin 0.333 m (± 1 mm) above both soles."""
    plant, _, nao, _, ctx = model
    plant.SetPositions(ctx, nao, plant.GetDefaultPositions(nao))
    plant.SetFreeBodyPose(ctx, plant.GetBodyByName(N.TORSO_BODY, nao),
                          RigidTransform())
    for sole in (N.LEFT_SOLE, N.RIGHT_SOLE):
        p = plant.GetFrameByName(sole, nao).CalcPoseInWorld(ctx).translation()
        assert -p[2] == pytest.approx(0.333, abs=1e-3)
        assert -p[2] == pytest.approx(N.TORSO_HEIGHT_ZERO_POSE, abs=1e-12)
        assert abs(p[1]) == pytest.approx(N.HIP_OFFSET_Y, abs=1e-12)
        assert p[0] == pytest.approx(0.0, abs=1e-12)


def _rx(a):
    return np.array(RotationMatrix.MakeXRotation(a).matrix())


def _ry(a):
    return np.array(RotationMatrix.MakeYRotation(a).matrix())


def _axis_rot(axis, a):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]],
                  [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(a) * k + (1 - math.cos(a)) * k @ k


def _leg_fk(side: str, hyp, hr, hp, kp, ap, ar):
    """Independent FK of the sole in the torso frame from the published
    link lengths (nao_facts.md §3) and axes."""
    s = 1.0 if side == "L" else -1.0
    axis = (0.0, 1 / math.sqrt(2), -s / math.sqrt(2))
    R = _axis_rot(axis, hyp) @ _rx(hr) @ _ry(hp)
    p = np.array([0.0, s * 0.050, -0.085])
    p = p + R @ np.array([0, 0, -0.100])
    R = R @ _ry(kp)
    p = p + R @ np.array([0, 0, -0.1029])
    R = R @ _ry(ap) @ _rx(ar)
    p = p + R @ np.array([0, 0, -N.FOOT_HEIGHT])
    return p, R


def test_leg_forward_kinematics(model):
    """Drake's sole pose in the torso frame equals an independent FK from the
    published link lengths (± 0.5 mm) for 20 random leg configurations."""
    plant, _, nao, _, ctx = model
    rng = np.random.default_rng(3)
    torso = plant.GetBodyByName(N.TORSO_BODY, nao)
    plant.SetFreeBodyPose(ctx, torso, RigidTransform())
    worst = 0.0
    for _ in range(20):
        hyp = rng.uniform(-0.5, 0.3)
        for side, sole in (("L", N.LEFT_SOLE), ("R", N.RIGHT_SOLE)):
            a = [hyp] + list(rng.uniform([-0.3, -1.0, 0.0, -0.8, -0.3],
                                         [0.3, 0.4, 1.8, 0.8, 0.3]))
            names = [f"{side}{j}" for j in ("HipYawPitch", "HipRoll", "HipPitch",
                                           "KneePitch", "AnklePitch", "AnkleRoll")]
            for name, value in zip(names, a, strict=True):
                if name != "RHipYawPitch":
                    plant.GetJointByName(name, nao).set_angle(ctx, value)
            plant.GetJointByName("RHipYawPitch", nao).set_angle(ctx, hyp)
            X = plant.GetFrameByName(sole, nao).CalcPoseInWorld(ctx)
            p, R = _leg_fk(side, *a)
            worst = max(worst, np.linalg.norm(X.translation() - p))
            assert np.allclose(X.rotation().matrix(), R, atol=1e-6)
    assert worst < 5e-4
    # link lengths seen by Drake between joint origins, straight leg
    for name in N.LEG_JOINTS + N.ARM_JOINTS:
        plant.GetJointByName(name, nao).set_angle(ctx, 0.0)
    def p_of(frame):
        return plant.GetFrameByName(frame, nao).CalcPoseInWorld(ctx).translation()
    assert np.linalg.norm(p_of("LTibia") - p_of("LThigh")) == pytest.approx(
        N.THIGH, abs=5e-4)
    assert np.linalg.norm(p_of("LAnklePitch") - p_of("LTibia")) == pytest.approx(
        N.TIBIA, abs=5e-4)
    assert np.linalg.norm(p_of("l_sole") - p_of("l_ankle")) == pytest.approx(
        N.FOOT_HEIGHT, abs=5e-4)
    assert np.allclose(p_of("LPelvis"), [0, N.HIP_OFFSET_Y, -N.HIP_OFFSET_Z])
    assert np.allclose(p_of("LShoulder"), [0, 0.098, 0.100])
    assert np.allclose(p_of("l_gripper"), [0.105 + 0.05595 + 0.05775,
                                           0.098 + 0.015, 0.100 - 0.01231])


def test_whole_body_com_matches_published_derivation(model):
    """Zero pose CoM 0.2974 m above the sole and 21.2 mm ahead of the ankles;
    arms down (ShoulderPitch 90°, roll ±0.1): 0.2766 m and 1.0 mm (± 0.5 mm;
    derived figures of nao_facts.md §5)."""
    plant, _, nao, _, ctx = model
    plant.SetPositions(ctx, nao, plant.GetDefaultPositions(nao))
    plant.SetFreeBodyPose(ctx, plant.GetBodyByName(N.TORSO_BODY, nao),
                          RigidTransform([0, 0, N.TORSO_HEIGHT_ZERO_POSE]))
    com = plant.CalcCenterOfMassPositionInWorld(ctx, [nao])
    assert com[2] == pytest.approx(0.2974, abs=5e-4)
    assert com[0] == pytest.approx(0.0212, abs=5e-4)
    for p, s in (("L", 1), ("R", -1)):
        plant.GetJointByName(f"{p}ShoulderPitch", nao).set_angle(ctx, math.pi / 2)
        plant.GetJointByName(f"{p}ShoulderRoll", nao).set_angle(ctx, s * 0.1)
    com = plant.CalcCenterOfMassPositionInWorld(ctx, [nao])
    assert com[2] == pytest.approx(0.2766, abs=5e-4)
    assert com[0] == pytest.approx(0.0010, abs=5e-4)


def test_fsr_spheres(model):
    """8 FSR spheres r = 5 mm at the published FSR x, y with their lowest
    point on the sole plane; robot self-collision is filtered."""
    plant, scene_graph, nao, diagram, _ = model
    inspector = scene_graph.model_inspector()
    found = {}
    for body_name in (N.LEFT_FOOT_BODY, N.RIGHT_FOOT_BODY):
        body = plant.GetBodyByName(body_name, nao)
        for gid in plant.GetCollisionGeometriesForBody(body):
            name = inspector.GetName(gid).split("::")[-1]
            if "fsr" in name:
                found[name] = (body_name, gid)
    assert sorted(found) == sorted(N.FSR_NAMES)
    for name, (body_name, gid) in found.items():
        assert body_name.startswith(name[0])
        p = inspector.GetPoseInFrame(gid).translation()
        assert inspector.GetShape(gid).radius() == N.FSR_RADIUS
        assert p[0:2] == pytest.approx(N.FSR_POSITIONS[name], abs=1e-12)
        assert p[2] - N.FSR_RADIUS == pytest.approx(-N.FOOT_HEIGHT, abs=1e-12)
        props = inspector.GetProximityProperties(gid)
        assert props.GetProperty("material", "coulomb_friction").static_friction() \
            == 1.0
    # self-collision filtered: torso box vs. a shin capsule, shin vs. shin
    torso = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("torso", nao))
    lshin = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("LTibia", nao))
    rshin = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("RTibia", nao))
    assert inspector.CollisionFiltered(torso[0], lshin[0])
    assert inspector.CollisionFiltered(rshin[0], lshin[0])
    assert inspector.CollisionFiltered(found["l_fsr_front_left"][1],
                                       found["r_fsr_rear_right"][1])


def test_foot_friction_argument():
    """add_nao(foot_friction=0.6) sets mu = 0.6 on the 8 sole spheres only."""
    _, plant, scene_graph, nao = _make_plant(foot_friction=0.6)
    inspector = scene_graph.model_inspector()
    mus = {}
    for b in plant.GetBodyIndices(nao):
        for gid in plant.GetCollisionGeometriesForBody(plant.get_body(b)):
            props = inspector.GetProximityProperties(gid)
            mu = None
            if props.HasProperty("material", "coulomb_friction"):
                mu = props.GetProperty("material", "coulomb_friction")
                mu = mu.dynamic_friction()
            mus[inspector.GetName(gid).split("::")[-1]] = mu
    assert all(mus[name] == 0.6 for name in N.FSR_NAMES)
    assert all(mu != 0.6 for name, mu in mus.items() if "fsr" not in name)


def test_add_nao_requires_sap():
    """add_nao refuses a continuous plant and the (deprecated) TAMSI solver,
    under which the PD and the hip coupler would silently do nothing."""
    with pytest.raises(ValueError):
        N.add_nao(MultibodyPlant(0.0))
    builder = DiagramBuilder()
    plant = builder.AddSystem(MultibodyPlant(1e-3))
    plant.RegisterAsSourceForSceneGraph(builder.AddSystem(SceneGraph()))
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kTamsi)
    with pytest.raises(ValueError):
        N.add_nao(plant)


def test_hip_yaw_pitch_coupling_in_simulation():
    """With the torso welded in the air, commanding LHipYawPitch = -0.4 rad
    moves RHipYawPitch (no actuator of its own) to the same angle (± 1 mrad),
    and a PD target on the follower's side has no effect."""
    builder, plant, _, nao = _make_plant(weld_torso=True)
    q = N.nominal_joint_angles()
    q["LHipYawPitch"] = -0.4
    q["RHipYawPitch"] = 0.3  # ignored: RHipYawPitch has no actuator
    src = builder.AddSystem(ConstantVectorSource(N.desired_state_for(plant, nao, q)))
    builder.Connect(src.get_output_port(), plant.get_desired_state_input_port(nao))
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(0.5)
    ctx = plant.GetMyContextFromRoot(sim.get_context())
    left = plant.GetJointByName("LHipYawPitch", nao).get_angle(ctx)
    right = plant.GetJointByName("RHipYawPitch", nao).get_angle(ctx)
    assert left == pytest.approx(-0.4, abs=5e-3)
    assert right == pytest.approx(left, abs=1e-3)


def test_desired_state_layout(model):
    """desired_state_for returns [q_d; v_d] in JointActuatorIndex order, from
    either an instance position vector or a name -> angle mapping."""
    plant, _, nao, _, _ = model
    q = N.standing_positions(plant, nao, shoulder_pitch=1.1)
    x = N.desired_state_for(plant, nao, q)
    angles = N.nominal_joint_angles(shoulder_pitch=1.1)
    x2 = N.desired_state_for(plant, nao, angles)
    nu = plant.num_actuators(nao)
    assert x.shape == (2 * nu,)
    assert np.allclose(x, x2) and np.all(x[nu:] == 0.0)
    for k, a in enumerate(plant.GetJointActuatorIndices(nao)):
        assert x[k] == angles[plant.get_joint_actuator(a).joint().name()]


def test_standing_positions_put_soles_on_ground(model):
    """standing_positions() puts both soles flat on z = 0, centred on xy, for
    a crouch, a lean and a heading."""
    plant, _, nao, _, ctx = model
    for kwargs in ({}, {"lean": 0.08}, {"xy": (0.3, -0.1), "yaw": 0.5},
                   {"hip_pitch": -0.3, "knee": 0.6}):
        plant.SetPositions(ctx, nao, N.standing_positions(plant, nao, **kwargs))
        mid = np.zeros(3)
        for sole in (N.LEFT_SOLE, N.RIGHT_SOLE):
            X = plant.GetFrameByName(sole, nao).CalcPoseInWorld(ctx)
            assert X.translation()[2] == pytest.approx(0.0, abs=1e-12)
            assert X.rotation().matrix()[2, 2] == pytest.approx(1.0, abs=1e-12)
            mid += 0.5 * X.translation()
        assert mid[0:2] == pytest.approx(kwargs.get("xy", (0.0, 0.0)), abs=1e-12)


def test_desired_state_with_other_model_first():
    """desired_state_for picks the right coordinates when another free body
    precedes the NAO in the plant, for positions and velocities."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(PLANT_CONFIG, builder)
    other = plant.AddModelInstance("other")
    plant.AddRigidBody("box", other, SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
    nao = N.add_nao(plant)
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    rng = np.random.default_rng(1)
    for name in N.JOINT_NAMES:
        plant.GetJointByName(name, nao).set_angle(ctx, rng.uniform(0, 0.5))
        plant.GetJointByName(name, nao).set_angular_rate(ctx, rng.uniform(-1, 1))
    x = N.desired_state_for(plant, nao, plant.GetPositions(ctx, nao),
                            plant.GetVelocities(ctx, nao))
    nu = plant.num_actuators(nao)
    for k, a in enumerate(plant.GetJointActuatorIndices(nao)):
        joint = plant.get_joint_actuator(a).joint()
        assert x[k] == joint.get_angle(ctx)
        assert x[nu + k] == joint.get_angular_rate(ctx)


def test_walking_crouch_matches_published_derivation(model):
    """Torso upright 0.315 m above the soles (NAOqi walk height): knee 48.7°
    and, arms down, CoM 0.263 m above the sole, 6.6 mm ahead of the ankles
    (± 0.1°, ± 1 mm; derived figures of nao_facts.md §5)."""
    plant, _, nao, _, ctx = model
    hip, knee, ankle = N.leg_angles_for_torso_height(0.315)
    assert math.degrees(knee) == pytest.approx(48.7, abs=0.1)
    q = N.standing_positions(plant, nao, hip_pitch=hip, knee=knee, ankle=ankle,
                             shoulder_pitch=math.pi / 2,
                             joint_overrides={"LShoulderRoll": 0.1,
                                              "RShoulderRoll": -0.1})
    plant.SetPositions(ctx, nao, q)
    torso = plant.GetBodyByName(N.TORSO_BODY, nao).EvalPoseInWorld(ctx)
    assert torso.translation()[2] == pytest.approx(0.315, abs=1e-9)
    assert torso.rotation().matrix()[2, 2] == pytest.approx(1.0, abs=1e-12)
    com = plant.CalcCenterOfMassPositionInWorld(ctx, [nao])
    ankle_x = plant.GetFrameByName(N.LEFT_SOLE, nao).CalcPoseInWorld(ctx
                                                                      ).translation()[0]
    assert com[2] == pytest.approx(0.263, abs=1e-3)
    assert com[0] - ankle_x == pytest.approx(0.0066, abs=1e-3)
