"""The paper's reduced-model study (Fig. 4, 7) and the estimator loop, as numbers."""

import numpy as np
import pytest

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.scenario import load_scenario
from cartpush_drake.simulation import simulate as run_reduced


def _run(name, **changes):
    scenario = load_scenario(DIAGRAMS_DIR / f"{name}.yaml")
    for key, value in changes.items():
        obj = scenario
        *path, last = key.split(".")
        for p in path:
            obj = getattr(obj, p)
        setattr(obj, last, value)
    scenario.validate()
    return run_reduced(scenario)


@pytest.fixture(scope="module")
def fig7():
    return {k: _run(f"fig7{k}") for k in ("a_friction_only", "b_inertia_only", "c_full")}


def test_fig4_shift_equals_prediction():
    """Fig. 4: with 5 kg and no compensation the mean ZMP offset equals
    −mu m Zc/Mc within 5 %, and the lateral offsets stay below 0.5 mm."""
    m = _run("fig4_model_validation").metrics
    assert m["predicted_zmp_offset_x_m"] == pytest.approx(-0.07 * 5 * 0.26 / 5.305)
    assert m["zmp_offset_x_loaded_m"] == pytest.approx(m["predicted_zmp_offset_x_m"], rel=0.05)
    assert abs(m["zmp_offset_x_before_m"]) < 5e-4
    for k in ("zmp_offset_y_before_m", "zmp_offset_y_loaded_m", "zmp_offset_y_final_m"):
        assert abs(m[k]) < 5e-4
    assert m["fell"] is False and m["trigger_time_s"] is None
    assert m["force_true_x_N"] == pytest.approx(0.07 * 5 * 9.81, rel=0.01)


def test_fig7_ablations(fig7):
    """Fig. 7: (a) friction only removes the mean shift but leaves a larger RMS than
    (c); (b) inertia only keeps the mean shift; (c) full: |final offset| < 1 mm."""
    a = fig7["a_friction_only"].metrics
    b = fig7["b_inertia_only"].metrics
    c = fig7["c_full"].metrics
    predicted = c["predicted_zmp_offset_x_m"]
    assert abs(a["zmp_offset_x_final_m"]) < 1e-3
    assert a["zmp_rms_x_final_m"] > 5 * c["zmp_rms_x_final_m"]
    assert b["zmp_offset_x_final_m"] == pytest.approx(predicted, rel=0.05)
    assert abs(c["zmp_offset_x_final_m"]) < 1e-3
    assert c["zmp_rms_x_final_m"] < 1e-3
    assert c["zmp_return_time_s"] < 3.0  # the paper: back after about 3 s
    assert b["zmp_return_time_s"] is None  # inertia only never brings it back
    for m in (a, b, c):
        assert m["trigger_time_s"] == pytest.approx(4.0)
        assert m["fell"] is False


@pytest.mark.parametrize("mass", [2.0, 3.0, 5.0, 8.0])
def test_observer_and_estimator_with_2mm_noise(mass):
    """Observer + estimator on the reduced plant with 2 mm ZMP noise (and CoM and
    acceleration noise): the 4-step estimate is within 10 % for 2–8 kg, the
    automatic trigger fires, and the compensated final offset is < 1.5 mm."""
    r = _run("reduced_observer_auto", **{"load.mass_kg": mass})
    m = r.metrics
    assert m["mass_estimate_kg"] == pytest.approx(mass, rel=0.10)
    assert m["trigger_time_s"] is not None and m["trigger_time_s"] > m["load_time_s"]
    assert abs(m["zmp_offset_x_final_m"]) < 1.5e-3
    assert abs(m["force_estimate_x_N"] - m["force_true_x_N"]) < 0.1


@pytest.mark.parametrize("mode", ["nearest", "interpolate", "recompute"])
def test_gain_switch_transient_below_steady_peak(mode):
    """The scheduled switch (ramped over 1.5 s) causes no ZMP error larger than the
    peak of the steady loaded walk before it; without the ramp it is ~0.2 m."""
    def peaks(ramp):
        r = _run("reduced_observer_auto", **{"scheduler.mode": mode,
                                              "scheduler.ramp_duration": ramp})
        s, tt = r.series, r.metrics["trigger_time_s"]
        d = s["zmp_true"][0] - s["zmp_ref"][0]
        t = s["t"]
        before = np.abs(d[(t >= tt - 3) & (t < tt)]).max()
        after = np.abs(d[(t >= tt) & (t < tt + 3)]).max()
        return before, after

    before, after = peaks(1.5)
    assert after < before
    _, abrupt = peaks(0.0)
    assert abrupt > 0.1  # why the ramp exists (control_notes.md §2.6, pitfall 8)


def test_same_seed_same_run_other_seed_other_noise():
    """Noise comes from the scenario seed: same seed → identical series."""
    a = _run("reduced_observer_auto", duration=8.0)
    b = _run("reduced_observer_auto", duration=8.0)
    c = _run("reduced_observer_auto", duration=8.0, random_seed=7)
    np.testing.assert_array_equal(a.series["zmp_measured"], b.series["zmp_measured"])
    assert not np.array_equal(a.series["zmp_measured"], c.series["zmp_measured"])
