"""Preview gains: Drake's LQR, the Katayama identities, the paper's Fig. 6 facts."""

import numpy as np
import pytest
from pydrake.all import PiecewisePolynomial, ZmpPlanner
from pydrake.systems.controllers import DiscreteTimeLinearQuadraticRegulator

from cartpush_drake.dynamics import cart_table_matrices, effective_height
from cartpush_drake.preview import (
    GainTable,
    PreviewConfig,
    axis_gains,
    compute_preview_gains,
    default_table_masses,
)
from cartpush_drake.scenario import parse_scenario
from cartpush_drake.simulation import simulate as run_reduced

CONFIG = PreviewConfig()


@pytest.mark.parametrize("mass", [0.0, 2.0, 5.0, 8.0])
def test_gains_equal_drake_lqr(mass):
    """[G_i, G_x] equal DiscreteTimeLinearQuadraticRegulator on (Ã, B̃) to 1e-6 (relative)."""
    g = compute_preview_gains(CONFIG, mass)
    for ax in (g.x, g.y):
        A, b, c = cart_table_matrices(CONFIG.period, ax.z_eff)
        At = np.block([[np.eye(1), c @ A], [np.zeros((3, 1)), A]])
        Bt = np.vstack([c @ b, b])
        Q = np.diag([CONFIG.Qe, CONFIG.Qx, CONFIG.Qx, CONFIG.Qx])
        K, _ = DiscreteTimeLinearQuadraticRegulator(At, Bt, Q, np.array([[CONFIG.R]]))
        ours = np.concatenate([[ax.Gi], ax.Gx])
        np.testing.assert_allclose(ours, K[0], rtol=1e-6)


def test_gains_match_published_table():
    """Gi, Gx for 0 and 5 kg match control_notes.md §2.4 (652.6 / 570.8 ...)."""
    g0 = compute_preview_gains(CONFIG, 0.0)
    assert abs(g0.x.Gi - 652.61) < 0.1
    np.testing.assert_allclose(g0.x.Gx, [23095, 4202, 78.0], rtol=1e-3)  # 3-4 digits
    g5 = compute_preview_gains(CONFIG, 5.0)
    assert abs(g5.x.Gi - 570.8) < 0.1
    np.testing.assert_allclose(g5.x.Gx, [27104, 6570, 99.8], rtol=1e-3)
    assert g5.x.z_eff == pytest.approx(0.26 * (1 + 5 / 5.305))
    assert g5.offset_x == pytest.approx(0.07 * 5 * 0.26 / 5.305)
    # the lateral axis keeps Z_c whatever the load
    np.testing.assert_allclose(g5.y.Gx, g0.x.Gx, rtol=1e-12)


@pytest.mark.parametrize("mass", range(9))
def test_preview_gain_identities_and_decay(mass):
    """G_p(1) = −G_i, Σ G_p ≈ −G_x[0] (0.3 %), and |G_p(1.5 s)| < 1 % of |G_p(1)|."""
    g = compute_preview_gains(CONFIG, float(mass))
    gp = g.x.Gp
    assert gp[0] == pytest.approx(-g.x.Gi, rel=1e-12)
    assert gp.sum() / -g.x.Gx[0] == pytest.approx(1.0, abs=0.004)
    norms = np.linalg.norm(g.Gp, axis=(1, 2))
    assert norms[-1] < 0.01 * norms[0]
    assert g.Gi.shape == (2, 2) and g.Gx.shape == (2, 6) and g.Gp.shape == (150, 2, 2)


def test_gain_scaling_invariance():
    """Scaling Qe and R together leaves the gains unchanged (pitfall 2/3 check)."""
    a = axis_gains(0.01, 0.3, 150, Qe=1.0, R=1e-6)
    b = axis_gains(0.01, 0.3, 150, Qe=1e3, R=1e-3)
    np.testing.assert_allclose(b.Gx, a.Gx, rtol=1e-6)
    np.testing.assert_allclose(b.Gp, a.Gp, rtol=1e-5, atol=1e-6 * abs(a.Gp).max())


def test_gain_table_reaches_table_max_mass():
    """preview.table_max_mass_kg sets the default table: 0-12 kg in 1 kg steps
    for 12, the last entry 8.5 kg for 8.5 (not a whole number); a 12 kg table
    looks 11 kg up as 11 kg, where the default (8 kg) clamps it to 8 kg; a
    negative maximum is refused."""
    import dataclasses as dc

    assert default_table_masses(12.0).tolist() == [float(m) for m in range(13)]
    assert default_table_masses(8.5).tolist() == [float(m) for m in range(9)] + [8.5]
    assert default_table_masses(0.0).tolist() == [0.0]
    assert PreviewConfig().table_max_mass_kg == 8.0
    small = dc.replace(CONFIG, horizon=0.2)  # a short preview: a quick DARE
    table = GainTable(dc.replace(small, table_max_mass_kg=12.0))
    assert table.mass_range == (0.0, 12.0) and table.clamp(11.0) == 11.0
    assert table.lookup(11.0, "nearest").mass_kg == 11.0
    assert GainTable(small).clamp(11.0) == 8.0
    with pytest.raises(ValueError, match="table_max_mass_kg"):
        dc.replace(CONFIG, table_max_mass_kg=-1.0).validate()


def test_gain_table_lookup_modes(tmp_path):
    """nearest / interpolate / recompute, clamping, and save → load round trip."""
    table = GainTable(CONFIG)
    assert table.masses.tolist() == list(range(9))
    assert table.lookup(4.4, "nearest").mass_kg == 4.0
    assert table.lookup(4.6, "nearest").mass_kg == 5.0
    assert table.lookup(12.0, "nearest").mass_kg == 8.0
    assert table.lookup(-1.0, "nearest").mass_kg == 0.0
    gi = table.lookup(4.5, "interpolate")
    g4, g5 = table.entries[4], table.entries[5]
    assert gi.x.Gi == pytest.approx(0.5 * (g4.x.Gi + g5.x.Gi))
    exact = table.lookup(4.5, "recompute")
    assert gi.x.Gi == pytest.approx(exact.x.Gi, rel=2e-3)  # smooth in the mass
    assert gi.x.z_eff == pytest.approx(effective_height(0.26, 5.305, 4.5))
    with pytest.raises(ValueError):
        table.lookup(1.0, "bogus")
    path = tmp_path / "table.json"
    table.save(path)
    loaded = GainTable.load(path)
    for a, b in zip(table.entries, loaded.entries, strict=True):
        np.testing.assert_allclose(a.Gp, b.Gp)
        np.testing.assert_allclose(a.Gx, b.Gx)
        assert a.offset_x == pytest.approx(b.offset_x)
        np.testing.assert_allclose(a.x.c, b.x.c)


def test_com_plan_matches_drake_zmp_planner():
    """Our preview CoM plan equals Drake's ZmpPlanner (Tedrake 2015) on the same
    footstep ZMP reference to within 0.5 mm (the two are independent optimal
    tracking laws of the same LIPM)."""
    scenario = parse_scenario("base: base/reduced\nduration: 10\nload: {mass_kg: 0}")
    run = run_reduced(scenario)
    t = np.arange(0.0, 14.0, 0.01)
    zmp = PiecewisePolynomial.FirstOrderHold(t, run.plan.zmp_reference(t).T)
    planner = ZmpPlanner()
    planner.Plan(zmp, np.zeros(4), 0.26, 9.81, np.eye(2), 1e-6 * np.eye(2))
    com = planner.get_nominal_com()
    ts = run.series["t"]
    theirs = np.array([com.value(ti).ravel() for ti in ts]).T
    ours = run.series["com_plan"][[0, 3]]
    m = (ts > 1.0) & (ts < 9.5)
    assert np.abs(ours - theirs)[:, m].max() < 5e-4
    # and the plan really walks: 4 cm steps, ±5 cm sway
    assert ours[0, m].max() > 0.25
    assert np.ptp(ours[1, m]) > 0.03
