"""PreviewController: ports, and one 10 ms update against hand-computed values."""

import numpy as np
import pytest
from helpers import ports
from pydrake.common.value import AbstractValue

from cartpush_drake.dynamics import GRAVITY
from cartpush_drake.preview import PreviewConfig, compute_preview_gains
from cartpush_drake.systems.preview_controller import PreviewController

CONFIG = PreviewConfig()


def test_preview_controller_one_update_by_hand():
    """One 10 ms update equals e = cX − p(k), Σe, u = −GiΣe − GxX − ΣGp p(k+j), X ← AX + bu."""
    gains = compute_preview_gains(CONFIG, 3.0)
    dut = PreviewController(CONFIG, initial_com=(0.01, -0.02))
    ins, outs = ports(dut)
    assert ins == {"zmp_ref_window": 302, "gains": 0, "zmp_offset": 2}
    assert outs == {"com_plan": 6, "zmp_plan": 2, "zmp_model": 2}
    ctx = dut.CreateDefaultContext()
    rng = np.random.default_rng(0)
    window = rng.uniform(-0.05, 0.05, 302)
    dut.zmp_ref_window_input.FixValue(ctx, window)
    dut.gains_input.FixValue(ctx, AbstractValue.Make(gains))
    X = np.array([0.01, 0.02, 0.1, -0.02, 0.01, -0.2])
    ctx.SetDiscreteState(0, X)
    ctx.SetDiscreteState(1, [0.003, -0.001])
    new = dut.EvalUniquePeriodicDiscreteUpdate(ctx)
    for a, ax in enumerate((gains.x, gains.y)):
        xa = X[3 * a:3 * a + 3]
        ref = window[151 * a:151 * (a + 1)]
        c = np.array([1.0, 0.0, -ax.z_eff / GRAVITY])
        esum = [0.003, -0.001][a] + c @ xa - ref[0]
        u = -ax.Gi * esum - ax.Gx @ xa - ax.Gp @ ref[1:]
        T = 0.01
        x1 = np.array([[1, T, T * T / 2], [0, 1, T], [0, 0, 1]]) @ xa + np.array(
            [T**3 / 6, T * T / 2, T]) * u
        np.testing.assert_allclose(new.get_vector(0).value()[3 * a:3 * a + 3], x1, rtol=1e-12)
        assert new.get_vector(1).value()[a] == pytest.approx(esum)
        zmp = c @ x1 - (gains.offset_x if a == 0 else 0.0)
        assert new.get_vector(2).value()[a] == pytest.approx(zmp)


def test_the_planned_zmp_takes_the_offset_input():
    """With the ``zmp_offset`` input connected (a route's offset along the
    heading, here ψ = 90°: world y, the square's second leg), the planned
    physical ZMP is the model's output less that input; unconnected, less
    ``(gains.offset_x, 0)``. The tracked output c X and the CoM do not depend
    on it."""
    gains = compute_preview_gains(CONFIG, 3.0)
    assert gains.offset_x > 0.005
    dut = PreviewController(CONFIG, initial_com=(0.01, -0.02))
    ctx = dut.CreateDefaultContext()
    window = np.random.default_rng(1).uniform(-0.05, 0.05, 302)
    dut.zmp_ref_window_input.FixValue(ctx, window)
    dut.gains_input.FixValue(ctx, AbstractValue.Make(gains))
    def update():  # (CoM state, planned ZMP, model output), copied
        new = dut.EvalUniquePeriodicDiscreteUpdate(ctx)
        return [new.get_vector(i).value().copy() for i in (0, 2, 3)]

    com, zmp, model = update()
    psi = np.pi / 2
    offset = 0.7 * gains.offset_x * np.array([np.cos(psi), np.sin(psi)])
    dut.zmp_offset_input.FixValue(ctx, offset)
    com_t, zmp_t, model_t = update()
    np.testing.assert_array_equal(model_t, model)
    np.testing.assert_array_equal(com_t, com)
    np.testing.assert_allclose(zmp, model - [gains.offset_x, 0.0], atol=1e-15)
    np.testing.assert_allclose(zmp_t, model - offset, atol=1e-15)
