"""The estimation studies, short versions: mass accuracy with the
observer designs side by side, the least-squares mu of Fig. 3, the slope of
Fig. 2; plus their building blocks (the mu fit, the response time) and the
CLI. The full studies' figures are in the report and in the studies' JSON
(``cartpush-drake study NAME --out DIR``)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cartpush_drake import studies
from cartpush_drake.cli import main
from cartpush_drake.studies import common, identify_mu


@pytest.fixture(scope="module")
def mass_quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("mass")
    assert studies.run_study("mass-accuracy", out, quick=True) == 0
    return out, json.loads((out / "mass_accuracy.json").read_text())


def _run(d, label):
    return next(r for r in d["runs"] if r["label"] == label)


def test_mass_accuracy_quick(mass_quick):
    """Short mass study (0 and 5 kg on flat ground, 2-step windows, the study's
    default sensor errors): the 5 kg estimate of the default design is within
    5 %, the empty cart reads |m̂| < 0.15 kg, the ±10 % FSR gain-error run is
    within 8 %; the JSON carries the truth (the true push rise gives 5 kg
    within 3 %) and the plots are written, no temporary folder is left."""
    out, d = mass_quick
    r5 = _run(d, "flat_5kg")
    assert r5["valid"] and not r5["fell"]
    assert abs(r5["relative_error"]) <= common.TARGET_MASS_REL
    truth = (r5["force_true_after_N"] - r5["force_true_before_N"]) / (r5["mu"] * 9.81)
    assert truth == pytest.approx(5.0, rel=0.03)
    assert abs(_run(d, "flat_0kg")["mass_estimate_kg"]) < 0.15
    g = _run(d, "flat_5kg_gain10")
    assert g["gain_error_range"] == 0.1
    assert abs(g["relative_error"]) <= common.TARGET_GAIN_REL
    assert d["summary"]["flat_default_all_within_target"]
    for f in ("mass_accuracy.json", "mass_accuracy.png", "kalman_response.png"):
        assert (out / f).stat().st_size > 1000
    assert not [p for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.")]


def test_design_choices_side_by_side(mass_quick):
    """Every run carries the four designs on the same measured signals: the
    paper's Z_c form reads at least 5 % lower than the hand-height default at
    5 kg (the hands are at 0.229 m, not Z_c = 0.26 m), and the uncalibrated
    observer (no empty-cart baseline) is off by more than the default."""
    _, d = mass_quick
    v = _run(d, "flat_5kg")["variants"]
    assert set(v) == set(common.VARIANTS)
    assert v["paper_zc"]["mass_estimate_kg"] < 0.95 * v["default"]["mass_estimate_kg"]
    assert abs(v["uncalibrated"]["error_kg"]) > abs(v["default"]["error_kg"])
    assert abs(v["no_tare"]["relative_error"]) < 0.05


def test_kalman_response_time(mass_quick):
    """The Kalman estimate reaches 90 % of the 5 kg step within 1 s (t90 on a
    centred one-step moving mean; the true push's own t90 on the same
    definition, 0.3 s, is the smoothing's share)."""
    _, d = mass_quick
    k = _run(d, "flat_5kg")["kalman"]
    assert k["t90_s"] <= common.TARGET_KF_T90
    assert k["t90_true_push_s"] == pytest.approx(0.3, abs=0.05)
    assert k["t90_s"] >= k["t90_true_push_s"]


def test_identify_mu_quick(tmp_path):
    """Short Fig. 3 (3 and 5 kg on flat ground): the least-squares mu is
    within 10 % of the floor's 0.07, with a standard error, and the plot is
    written."""
    assert studies.run_study("identify-mu", tmp_path, quick=True) == 0
    d = json.loads((tmp_path / "identify_mu.json").read_text())
    e = d["floors"]["flat"]
    assert e["mu_true"] == 0.07
    assert abs(e["mu_fit"] - 0.07) <= 0.1 * 0.07
    assert 0 < e["mu_standard_error"] < 0.01
    assert len(e["runs"]) == 2
    assert (tmp_path / "identify_mu.png").stat().st_size > 1000


def test_slope_quick(tmp_path):
    """Short Fig. 2 (the 5° ramp only): the true push, with all four wheels on
    the ramp, agrees with F = m(ẍ + mu g cos θ + g sin θ) within 10 %, and it
    is well above the flat-ground value mu m g (≥ 2×)."""
    assert studies.run_study("slope", tmp_path, quick=True) == 0
    d = json.loads((tmp_path / "slope.json").read_text())
    (c,) = d["cases"]
    assert c["valid"] and c["slope_deg"] == 5.0
    assert abs(c["force_measured_N"] - c["force_predicted_N"]) <= 0.1 * c["force_measured_N"]
    assert c["force_measured_N"] > 2.0 * c["mu"] * c["mass_total_kg"] * 9.81
    assert (tmp_path / "slope.png").stat().st_size > 1000


def test_fit_mu_recovers_a_known_coefficient():
    """fit_mu on exact data ΔF = m (mu g + a) returns mu with zero standard
    error; with noise the error bar covers the truth."""
    m = np.array([3.0, 5.0, 7.0])
    a = np.array([0.01, -0.02, 0.0])
    mu, se = identify_mu.fit_mu(m, m * (0.07 * 9.81 + a), a)
    assert mu == pytest.approx(0.07, rel=1e-12) and se == pytest.approx(0.0, abs=1e-12)
    noisy = m * 0.15 * 9.81 + np.array([0.05, -0.04, 0.02])
    mu, se = identify_mu.fit_mu(m, noisy, np.zeros(3))
    assert abs(mu - 0.15) < 3 * se and se > 0


def test_response_time_of_a_known_step():
    """A first-order lag with τ = 0.2 s has t90 = τ ln 10 = 0.46 s; measured on
    a centred moving mean of width w the crossing comes 0.4 w later for an
    ideal step (0.4 · 0.75 = 0.3 s), and within a tick of that for the lag at
    a small width."""
    t = np.arange(0, 6, 0.01)
    step = np.where(t >= 2.0, 1.0, 0.0)
    assert common.response_time(t, step, 2.0, 0.0, 1.0, 0.75) == pytest.approx(0.3, abs=0.011)
    lag = np.where(t >= 2.0, 1 - np.exp(-(t - 2.0) / 0.2), 0.0)
    assert common.response_time(t, lag, 2.0, 0.0, 1.0, 0.01) == pytest.approx(
        0.2 * math.log(10), abs=0.011)


def test_unknown_study_is_a_usage_error(tmp_path, capsys):
    """An unknown study name raises ValueError in run_study; the CLI prints one
    line and exits with status 2, writing nothing."""
    with pytest.raises(ValueError):
        studies.run_study("fig9", tmp_path)
    assert main(["study", "fig9", "--out", str(tmp_path / "x")]) == 2
    assert "unknown study" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("args, message", [
    (["study", "slope", "--seeds", "3"], "--seeds applies to the robustness and events"),
    (["study", "robustness", "--seeds", "0"], "--seeds must be 1..100,"),
    (["study", "robustness", "--seeds", "101"], "--seeds must be 1..100,"),
    (["study", "events", "--seeds", "1001"], "--seeds must be 1..1000,"),
])
def test_seeds_misuse_is_a_usage_error(tmp_path, capsys, args, message):
    """``--seeds`` on another study, or out of range, is one line and exit 2,
    before anything runs or is written."""
    out = tmp_path / "x"
    assert main([*args, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_push_recovery_quick_bisection(tmp_path):
    """The push-recovery study's quick version (empty cart, a shove from behind
    at 4 s, a 10 N grid): the bisection ends with a survived force below a
    force that fell, one grid step apart, and writes its JSON and plot."""
    import json

    from cartpush_drake.studies import run_study

    assert run_study("push-recovery", tmp_path / "pr", quick=True) == 0
    out = json.loads((tmp_path / "pr" / "push_recovery.json").read_text())
    (case,) = out["cases"]
    fell = [r["force_N"] for r in case["tried"] if r["fell"]]
    kept = [r["force_N"] for r in case["tried"] if not r["fell"]]
    assert case["max_force_N"] == (max(kept) if kept else 0.0)
    assert fell and min(fell) == case["max_force_N"] + 10.0
    assert case["max_impulse_Ns"] == pytest.approx(0.1 * case["max_force_N"])
    assert (tmp_path / "pr" / "push_recovery.png").is_file()
