"""CartLipmPlant: the true ZMP of eq. (4), the push of eq. (2) and the seeded
measurement noise."""

import numpy as np
import pytest
from helpers import ports

from cartpush_drake.dynamics import GRAVITY
from cartpush_drake.systems.cart_lipm_plant import CartLipmConfig, CartLipmPlant


def test_cart_lipm_plant_eq4_and_seeded_noise():
    """The true ZMP is eq. (4) with the true load (0 before load_time), the push is
    eq. (2), and the measurement noise is reproducible per seed."""
    cfg = CartLipmConfig(zmp_noise=0.002, com_noise=0.001, acc_noise=0.05)
    dut = CartLipmPlant(cfg, load_mass=5.0, load_time=2.0, seed=3)
    ins, outs = ports(dut)
    assert ins == {"com_plan": 6}
    assert outs == {"zmp_true": 2, "zmp_measured": 2, "com_measured": 3,
                    "com_acc_measured": 3, "lever_arm": 1, "push_force_true": 2,
                    "load_mass_true": 1}
    ctx = dut.CreateDefaultContext()
    X = [0.1, 0.2, 0.5, -0.03, 0.0, 0.4]
    dut.com_plan_input.FixValue(ctx, X)
    ctx.SetTime(1.0)
    assert dut.zmp_true_output.Eval(ctx)[0] == pytest.approx(0.1 - 0.26 / GRAVITY * 0.5)
    ctx.SetTime(2.5)
    m, M, Z, mu = 5.0, 5.305, 0.26, 0.07
    expected = 0.1 - (m + M) * Z / (M * GRAVITY) * 0.5 - mu * m * Z / M
    np.testing.assert_allclose(dut.zmp_true_output.Eval(ctx), [expected, -0.03 - Z / GRAVITY * 0.4])
    assert dut.push_force_true_output.Eval(ctx)[0] == pytest.approx(m * 0.5 + mu * m * GRAVITY)
    assert dut.load_mass_true_output.Eval(ctx)[0] == 5.0
    a = dut.zmp_measured_output.Eval(ctx).copy()
    dut2 = CartLipmPlant(cfg, load_mass=5.0, load_time=2.0, seed=3)
    ctx2 = dut2.CreateDefaultContext()
    dut2.com_plan_input.FixValue(ctx2, X)
    ctx2.SetTime(2.5)
    np.testing.assert_array_equal(dut2.zmp_measured_output.Eval(ctx2), a)
    noise = a - dut.zmp_true_output.Eval(ctx)
    assert 0 < np.abs(noise).max() < 0.01
