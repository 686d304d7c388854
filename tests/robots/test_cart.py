"""The cart alone: rolling dynamics, rolling resistance, slope, carpet, load
step; its configs from YAML; and attaching the NAO's hands to its handle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import CartRun
from pydrake.common.yaml import yaml_load_typed
from pydrake.math import RigidTransform

from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.cart import CartConfig, cart_mass, place_cart, set_load_mass
from cartpush_drake.robots.floor import FloorConfig
from cartpush_drake.systems.rolling_resistance import RollingResistanceConfig


def _predicted(cfg: CartConfig, push, c_rr, load=0.0, slope_deg=0.0, g=9.81):
    """a = (F − m g sinθ − C_rr m g cosθ) / m_eff, m_eff = m + 4 I_w / r²."""
    m = cfg.own_mass + load
    th = math.radians(slope_deg)
    return (push - m * g * math.sin(th) - c_rr * m * g * math.cos(th)) \
        / cfg.effective_mass(load)


def test_cart_model_masses():
    """The cart weighs 1.415 kg (chassis 1.2, wheels 4×0.05, handle 3×5 g)."""
    run = CartRun(push=0.0)
    assert cart_mass(run.plant, run.pc, run.cart) == pytest.approx(1.415, abs=1e-9)
    assert run.cart.config.effective_mass(0.0) == pytest.approx(1.515, abs=1e-9)
    assert len(run.cart.wheel_joints) == 4
    assert run.plant.gravity_field().gravity_vector()[2] == pytest.approx(-9.81)


@pytest.mark.parametrize("mode", ["per_step", "held"])
def test_steady_acceleration_matches_analytic(mode):
    """F = 1.5 N on level ground: a = (F − C_rr m g)/m_eff within 2 % (0.3487 m/s²).

    Also ΣN = m g within 1 % and no sideways drift (< 0.1 mm).
    """
    run = CartRun(push=1.5, mode=mode)
    run.advance(3.0)
    a = run.acceleration(1.0, 3.0)
    pred = _predicted(run.cart.config, 1.5, 0.07)
    assert pred == pytest.approx(0.3487, abs=1e-4)  # measured 0.3484 (−0.1 %)
    assert a == pytest.approx(pred, rel=0.02)
    assert run.mean_normal(1.0, 3.0) == pytest.approx(1.415 * 9.81, rel=0.01)
    X = run.plant.EvalBodyPoseInWorld(run.pc, run.cart.chassis)
    assert abs(X.translation()[1]) < 1e-4


def test_no_resistance_gives_inertial_acceleration():
    """With C_rr = 0 the push gives F/m_eff (the wheel inertia counts): 0.990 m/s²."""
    run = CartRun(push=1.5, floor=FloorConfig(rolling_coefficient=0.0))
    run.advance(2.0)
    a = run.acceleration(0.5, 2.0)
    assert a == pytest.approx(1.5 / 1.515, rel=0.02)
    # Without the wheel inertia the prediction would be 1.060 m/s², 7 % off.
    assert abs(a - 1.5 / 1.415) > 0.05


def test_below_threshold_the_cart_stays():
    """Half the breakaway force (0.49 of 0.97 N): creep < 5 mm in 3 s (2.5 mm)."""
    threshold = 0.07 * 1.415 * 9.81
    run = CartRun(push=0.5 * threshold)
    run.advance(3.0)
    creep = run.s[-1]
    assert 0.0 <= creep < 5e-3
    assert max(abs(v) for v in run.v) < 2e-3


@pytest.mark.parametrize("slope_deg", [3.0, -3.0])
def test_slope_gravity_component(slope_deg):
    """On a ±3° ramp the gravity component m g sinθ opposes (uphill) or helps.

    Push along the ramp 2.5 N uphill, 1.5 N downhill; ΣN = m g cosθ. Uphill
    a = 0.5301 (level with 2.5 N: 1.0192), downhill a = 0.8291 m/s² (level with
    1.5 N: 0.3487), each within 2 % of the analytic value (measured −0.09 %).
    """
    floor = FloorConfig(kind="slope", slope_deg=slope_deg, slope_start_x=-5.0)
    push = 1.5 if slope_deg < 0 else 2.5
    run = CartRun(push=push, floor=floor)
    run.advance(3.0)
    pred = _predicted(run.cart.config, push, 0.07, slope_deg=slope_deg)
    a = run.acceleration(1.0, 3.0)
    assert a == pytest.approx(pred, rel=0.02)
    level = _predicted(run.cart.config, push, 0.07)
    assert (a < level) if slope_deg > 0 else (a > level)
    assert run.mean_normal(1.0, 3.0) == pytest.approx(
        1.415 * 9.81 * math.cos(math.radians(slope_deg)), rel=0.01)


def test_slope_starts_ahead_on_level_ground():
    """Default slope: level floor at x < 0.6 m, ramp height (x − 0.6)·tanθ after."""
    floor = FloorConfig(kind="slope", slope_deg=5.0)
    assert floor.height_at(0.3) == 0.0
    assert floor.height_at(1.6) == pytest.approx(math.tan(math.radians(5.0)))
    run = CartRun(push=0.0, floor=floor, x0=0.3)
    run.advance(0.5)
    X = run.plant.EvalBodyPoseInWorld(run.pc, run.cart.chassis)
    assert abs(X.translation()[2]) < 1e-4  # rests on level ground
    assert abs(run.s[-1]) < 1e-4


def test_carpet_uses_its_own_coefficient():
    """Carpet C_rr = 0.15: F = 3 N gives (3 − 0.15 m g)/m_eff = 0.6058 m/s² ± 2 %."""
    floor = FloorConfig(kind="carpet")
    assert floor.c_rr() == 0.15
    run = CartRun(push=3.0, floor=floor)
    run.advance(3.0)
    pred = _predicted(run.cart.config, 3.0, 0.15)
    assert run.acceleration(1.0, 3.0) == pytest.approx(pred, rel=0.02)
    # The flat-floor coefficient would predict 1.34 m/s²: clearly different.
    assert abs(run.acceleration(1.0, 3.0) - _predicted(run.cart.config, 3.0, 0.07)) \
        > 0.5


def test_load_mass_set_mid_run():
    """2 kg put on at t = 1.5 s: ΣN 13.9 → 33.5 N and a 1.994 → 0.4706 m/s² (±2 %)."""
    run = CartRun(push=4.0)
    run.advance(1.5)
    set_load_mass(run.plant, run.pc, run.cart, 2.0)
    assert cart_mass(run.plant, run.pc, run.cart) == pytest.approx(3.415)
    I_L = run.cart.load.CalcSpatialInertiaInBodyFrame(run.pc).CalcRotationalInertia()
    np.testing.assert_allclose(np.diag(I_L.CopyToFullMatrix3()),
                               2.0 * (0.1**2 + 0.1**2) / 12, rtol=1e-12)
    run.advance(3.5)
    cfg = run.cart.config
    assert run.mean_normal(0.5, 1.5) == pytest.approx(1.415 * 9.81, rel=0.01)
    assert run.mean_normal(2.0, 3.5) == pytest.approx(3.415 * 9.81, rel=0.01)
    assert run.acceleration(0.5, 1.5) == pytest.approx(
        _predicted(cfg, 4.0, 0.07), rel=0.02)
    assert run.acceleration(2.0, 3.5) == pytest.approx(
        _predicted(cfg, 4.0, 0.07, load=2.0), rel=0.02)


def test_load_mass_rejects_negative():
    """A negative load mass is refused."""
    run = CartRun(push=0.0)
    with pytest.raises(ValueError):
        set_load_mass(run.plant, run.pc, run.cart, -1.0)
    assert run.cart.load.get_mass(run.pc) == 0.0


def test_place_cart_pose():
    """place_cart puts the chassis at X_WC with wheels and handle joints at zero."""
    run = CartRun(push=0.0)
    place_cart(run.plant, run.pc, run.cart, RigidTransform([0.5, 0.2, 0.0]))
    X = run.plant.EvalBodyPoseInWorld(run.pc, run.cart.handle)
    np.testing.assert_allclose(X.translation(), [0.5 - 0.20, 0.2, 0.247], atol=1e-12)


def test_configs_load_from_yaml():
    """CartConfig / FloorConfig / RollingResistanceConfig load with yaml_load_typed."""
    cfg = yaml_load_typed(schema=CartConfig,
                          data="{load_mass: 2.0, table_size: [0.3, 0.2, 0.01]}")
    assert cfg.load_mass == 2.0 and cfg.table_size == [0.3, 0.2, 0.01]
    assert cfg.own_mass == pytest.approx(1.415)
    floor = yaml_load_typed(schema=FloorConfig, data="{kind: slope, slope_deg: 4}")
    assert floor.pitch_at(1.0) == pytest.approx(math.radians(4.0))
    assert floor.c_rr() == 0.07
    rr = yaml_load_typed(schema=RollingResistanceConfig, data="{mode: held}")
    assert rr.mode == "held" and rr.period == 0.01


def test_attach_hands_call_forms():
    """Both attach_hands forms add 2 ball constraints tying the same points."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import MultibodyPlant

    from cartpush_drake.robots.cart import CartConfig, add_cart, attach_hands

    p_W = [np.array([0.145, 0.109, 0.247]), np.array([0.145, -0.109, 0.247])]
    X_WC = RigidTransform([0.345, 0.0, 0.0])
    counts = []
    for legacy in (False, True):
        plant = MultibodyPlant(1e-3)
        nao = nao_model.add_nao(plant)
        cart = add_cart(plant, CartConfig())
        n0 = plant.num_constraints()
        if legacy:
            hands = [plant.GetBodyByName(n, nao)
                     for n in (nao_model.LEFT_HAND, nao_model.RIGHT_HAND)]
            attach_hands(plant, cart, hands, [np.zeros(3)] * 2, p_W, X_WC)
        else:
            attach_hands(plant, nao, cart, p_W, X_WC)
        counts.append(plant.num_constraints() - n0)
    assert counts == [2, 2]
