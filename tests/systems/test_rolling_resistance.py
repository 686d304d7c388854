"""The rolling-resistance system on a pushed cart: its ports and its torque law."""

from __future__ import annotations

import numpy as np
import pytest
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


def test_a_polygon_patch_under_one_wheel():
    """A triangular rug (C_rr 0.3, corners (0, 0.3), (0.3, 0.3), (0, −0.3)
    world [m]) whose bounding box holds both front wheels (the axles at x
    ±0.12 m, the wheels at y ±0.1 m) but whose hypotenuse y = 2x − 0.3
    passes between them: the front-left wheel (y 0.1 ≥ −0.06) has its C_rr,
    the front-right (y −0.1 < −0.06) and the rear wheels the floor's 0.07."""
    from cartpush_drake.robots.floor import FloorConfig, FloorPatch

    rug = FloorPatch(polygon=[[0.0, 0.3], [0.3, 0.3], [0.0, -0.3]], rolling_coefficient=0.3)
    x0, x1, y0, y1 = rug.bounds()
    assert x0 <= 0.12 <= x1 and y0 <= -0.1 and 0.1 <= y1  # both front wheels in the box
    run = CartRun(push=0.0, floor=FloorConfig(patches=[rug]))
    run.advance(0.05)
    ctx = run.rr.GetMyContextFromRoot(run.ctx)
    np.testing.assert_array_equal(run.rr.GetOutputPort("wheel_c_rr").Eval(ctx),
                                  [0.3, 0.07, 0.07, 0.07])  # FL, FR, RL, RR


def test_each_wheel_feels_the_patch_its_contact_point_is_on():
    """A carpet patch (C_rr 0.15) under the front axle only (x ≥ 0, the axles
    at ±0.12 m): the front wheels' C_rr is 0.15, the rear wheels' the floor's
    0.07 (the ``wheel_c_rr`` output), each torque amplitude C_rr,k·N_k·r; the
    cart pushed at 2.5 N accelerates as the push less the sum of the wheels'
    drags: (2.5 − (0.15 + 0.07)/2·m g) against (2.5 − 0.07 m g) on the bare
    floor (the same effective mass)."""
    from cartpush_drake.robots.floor import FloorConfig, FloorPatch

    patch = FloorPatch(x_min=0.0, x_max=3.0, rolling_coefficient=0.15, name="carpet")
    run = CartRun(push=2.5, floor=FloorConfig(patches=[patch]))
    bare = CartRun(push=2.5)
    run.advance(0.5)
    bare.advance(0.5)
    ctx = run.rr.GetMyContextFromRoot(run.ctx)
    c = run.rr.GetOutputPort("wheel_c_rr").Eval(ctx)
    np.testing.assert_array_equal(c, [0.15, 0.15, 0.07, 0.07])  # FL, FR, RL, RR
    N = run.rr.GetOutputPort("wheel_normal_forces").Eval(ctx)
    np.testing.assert_allclose(run.rr.GetOutputPort("torque_amplitude").Eval(ctx),
                               c * 0.03 * N, rtol=1e-12)
    bare_ctx = bare.rr.GetMyContextFromRoot(bare.ctx)
    np.testing.assert_array_equal(bare.rr.GetOutputPort("wheel_c_rr").Eval(bare_ctx), 0.07)
    mg = 1.415 * 9.81
    a_run, a_bare = run.acceleration(0.2, 0.5), bare.acceleration(0.2, 0.5)
    assert a_run / a_bare == pytest.approx((2.5 - 0.11 * mg) / (2.5 - 0.07 * mg), rel=0.03)
