"""The rolling-resistance system on a pushed cart: its ports and its torque law."""

from __future__ import annotations

import numpy as np
from helpers import CartRun


def test_rolling_resistance_ports_and_law():
    """Ports are named and sized; the per-step torque is −C_rr·N·r·tanh(ω/ω_ε).

    After 1 s at 1.5 N the wheels turn at ≈ 11.6 rad/s, so each torque is
    −0.07·N_k·0.03 to 1e-9 N·m, evaluated from the current ω (not the held one).
    """
    run = CartRun(push=1.5)
    rr = run.rr
    assert rr.GetOutputPort("wheel_normal_forces").size() == 4
    assert rr.GetOutputPort("torque_amplitude").size() == 4
    nv = run.plant.num_velocities()
    assert rr.GetOutputPort("generalized_force").size() == nv
    run.advance(1.0)
    rr_ctx = rr.GetMyContextFromRoot(run.ctx)
    N = rr.GetOutputPort("wheel_normal_forces").Eval(rr_ctx)
    np.testing.assert_allclose(N, 1.415 * 9.81 / 4, rtol=0.05)
    a = rr.GetOutputPort("torque_amplitude").Eval(rr_ctx)
    np.testing.assert_allclose(a, 0.07 * 0.03 * N, rtol=1e-12)
    tau = run.plant.get_applied_generalized_force_input_port().Eval(run.pc)
    v = run.plant.GetVelocities(run.pc)
    vi = rr.wheel_velocity_indices
    np.testing.assert_allclose(tau[vi], -a * np.tanh(v[vi] / 0.05), atol=1e-12)
    np.testing.assert_allclose(v[vi], 0.3484 / 0.03, rtol=0.02)
    assert np.count_nonzero(tau) == 4
