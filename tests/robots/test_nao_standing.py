"""NAO standing 5 s on flat ground under in-plant PD.

Plant: MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation=
"lagged", contact_model="point"), flat ground (mu = 1), NAO from add_nao with
the default gains, constant desired state = the initial crouched pose.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import nao_on_flat_ground
from pydrake.math import RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from cartpush_drake.robots import nao as N
from cartpush_drake.systems.fsr_sensors import FsrSensors

SIM_TIME = 5.0  # [s]


def build_standing(lean: float = 0.0, **pose):
    """Builds NAO on flat ground with FsrSensors; returns a dict of handles."""
    builder = DiagramBuilder()
    plant, scene_graph, nao = nao_on_flat_ground(builder)
    q0 = N.standing_positions(plant, nao, lean=lean, **pose)
    plant.SetDefaultPositions(nao, q0)
    src = builder.AddSystem(ConstantVectorSource(N.desired_state_for(plant, nao, q0)))
    builder.Connect(src.get_output_port(), plant.get_desired_state_input_port(nao))
    fsr = builder.AddSystem(FsrSensors(plant, scene_graph, nao))
    builder.Connect(plant.get_contact_results_output_port(),
                    fsr.GetInputPort("contact_results"))
    builder.Connect(plant.get_body_poses_output_port(), fsr.GetInputPort("body_poses"))
    diagram = builder.Build()
    return dict(plant=plant, nao=nao, fsr=fsr, diagram=diagram, q0=q0)


def _soles(plant, ctx, nao):
    return [plant.GetFrameByName(s, nao).CalcPoseInWorld(ctx).translation()
            for s in (N.LEFT_SOLE, N.RIGHT_SOLE)]


@pytest.fixture(scope="module", params=[0.0, 0.08], ids=["upright", "lean0.08"])
def stood(request):
    """Runs the 5 s stand once per pose and returns the measured figures."""
    lean = request.param
    h = build_standing(lean=lean)
    plant, nao, fsr = h["plant"], h["nao"], h["fsr"]
    sim = Simulator(h["diagram"])
    root = sim.get_mutable_context()
    ctx = plant.GetMyContextFromRoot(root)
    torso = plant.GetBodyByName(N.TORSO_BODY, nao)
    X0 = plant.EvalBodyPoseInWorld(ctx, torso)
    soles0 = _soles(plant, ctx, nao)
    sim.AdvanceTo(SIM_TIME)
    fctx = fsr.GetMyContextFromRoot(root)
    X1 = plant.EvalBodyPoseInWorld(ctx, torso)
    out = dict(
        lean=lean,
        dz=X1.translation()[2] - X0.translation()[2],
        tilt=np.abs(RollPitchYaw(X1.rotation()).vector()
                    - RollPitchYaw(X0.rotation()).vector()).max(),
        slip=max(np.linalg.norm((a - b)[0:2])
                 for a, b in zip(_soles(plant, ctx, nao), soles0, strict=True)),
        fsr=fsr.GetOutputPort("fsr_forces").Eval(fctx),
        feet=fsr.GetOutputPort("foot_forces").Eval(fctx),
        zmp=fsr.GetOutputPort("zmp").Eval(fctx),
        cop_l=fsr.GetOutputPort("cop_left").Eval(fctx),
        cop_r=fsr.GetOutputPort("cop_right").Eval(fctx),
        com=plant.CalcCenterOfMassPositionInWorld(ctx, [nao]),
        weight=plant.CalcTotalMass(ctx, [nao]) * 9.81,
        sole_x=0.5 * sum(s[0] for s in soles0),
    )
    print(f"\nlean={lean}: dz={out['dz']*1e3:.3f} mm tilt={out['tilt']:.2e} rad "
          f"slip={out['slip']*1e3:.4f} mm FSR sum={out['fsr'].sum():.3f} N "
          f"weight={out['weight']:.3f} N zmp={out['zmp']*1e3} mm "
          f"com={out['com'][:2]*1e3} mm")
    return out


@pytest.mark.slow
def test_does_not_fall(stood):
    """After 5 s the torso has sunk < 5 mm and rotated < 0.02 rad."""
    assert abs(stood["dz"]) < 5e-3
    assert stood["tilt"] < 0.02


@pytest.mark.slow
def test_feet_do_not_slide(stood):
    """Both sole origins moved < 1 mm horizontally in 5 s."""
    assert stood["slip"] < 1e-3


@pytest.mark.slow
def test_fsr_sum_equals_weight(stood):
    """The 8 FSR readings add up to the robot's weight (± 1 %), each is
    compressive, and the two feet carry about half each (± 5 %)."""
    assert stood["fsr"].sum() == pytest.approx(stood["weight"], rel=0.01)
    assert np.all(stood["fsr"] > 0.0)
    assert stood["feet"] == pytest.approx([stood["weight"] / 2] * 2, rel=0.05)


@pytest.mark.slow
def test_zmp_equals_com_projection(stood):
    """Static stance: the measured ZMP equals the ground projection of the
    CoM (± 2 mm); the feet's CoPs are mirror images about y = 0."""
    assert np.abs(stood["zmp"] - stood["com"][0:2]).max() < 2e-3
    assert stood["cop_l"][0] == pytest.approx(stood["cop_r"][0], abs=1e-3)
    assert stood["cop_l"][1] == pytest.approx(-stood["cop_r"][1], abs=1e-3)
    if stood["lean"] > 0:
        # leaning forward 0.08 rad moves the CoM ≈ 20 mm ahead of the upright one
        assert stood["com"][0] - stood["sole_x"] > 0.035


@pytest.mark.slow
def test_fsr_readings_follow_the_load(stood):
    """The FSR order is FSR_NAMES: left and right feet read mirror images
    (± 2 %: the published rear FSR x differ by 0.6 mm between feet), and
    leaning forward loads the front sensors more than the rear ones."""
    f = stood["fsr"]
    assert f[[0, 1, 2, 3]] == pytest.approx(f[[5, 4, 7, 6]], rel=0.02)
    if stood["lean"] > 0:
        assert f[[0, 1, 4, 5]].min() > 1.5 * f[[2, 3, 6, 7]].max()
