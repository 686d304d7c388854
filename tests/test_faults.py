"""Sensor faults, detected and survived: the ``sensors.faults`` entries, the
FSR fault detector on synthetic readings, and the Fig. 8 protocol (realistic
sensors, estimated mass, the controller's own plant) with a dead and a stuck
left-foot FSR in full physics."""

from __future__ import annotations

import dataclasses as dc

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource, LogVectorOutput

from cartpush_drake.evaluation.metrics import faults_detected
from cartpush_drake.gait import FootstepPlan, WalkConfig
from cartpush_drake.robots import nao as N
from cartpush_drake.scenario import ScenarioError, load_scenario, parse_scenario
from cartpush_drake.systems.fsr_fault_detector import FsrFaultDetector, FsrFaultDetectorConfig

PLAN = FootstepPlan(WalkConfig(step_length=0.03, zmp_forward_offset=0.015), 10.0)
#: The FSR sites of the synthetic walk (its feet fixed at y = ±0.05 m) [m].
SITES = np.array([[x, y + (0.05 if k < 4 else -0.05)]
                  for k, (x, y) in enumerate(N.FSR_POSITIONS[n] for n in N.FSR_NAMES)])
W = 5.305 * 9.81


def true_forces(t: float) -> np.ndarray:
    """The 8 true FSR forces of the synthetic walk at ``t`` [N]: the weight
    (±0.5 N of vertical dynamics) shared between the feet by the plan's
    weights, each foot's CoP swaying on its sole (bilinear shares over the
    FSR rectangle)."""
    phase, w_l = PLAN.support_phase(t)
    if phase == "L":
        w_l = 1.0
    elif phase == "R":
        w_l = 0.0
    total = W + 0.5 * np.sin(2 * np.pi * 3.1 * t)
    f = np.zeros(8)
    for j, w in ((0, w_l), (1, 1.0 - w_l)):
        x = 0.015 + 0.02 * np.sin(2 * np.pi * 0.67 * t + j)
        y = 0.004 * np.sin(2 * np.pi * 1.3 * t)
        u = (x + 0.03) / 0.1
        v = (y + 0.025) / 0.05
        f[4 * j:4 * j + 4] = w * total * np.array([u * v, u * (1 - v), (1 - u) * v,
                                                   (1 - u) * (1 - v)])
    return f


class SyntheticFsrs(LeafSystem):
    """Tared FSR readings of the synthetic walk (output at t: the reading of
    the tick t − 10 ms, as the FSRs' state in the diagram), 0.3 N noise, one
    optional fault ``(index, kind, start)`` (dead: 0, stuck: the value at
    start); also their ZMP at the sites and the feet's sums."""

    def __init__(self, fault=None, noise=0.3, full_scale=np.inf):
        super().__init__()
        self._fault, self._noise, self._full_scale = fault, noise, full_scale
        self.DeclareVectorOutputPort("fsr", BasicVector(8), lambda c, o: o.SetFromVector(
            self.readings(c.get_time() - 0.01)))
        self.DeclareVectorOutputPort("zmp", BasicVector(2), self._zmp)
        self.DeclareVectorOutputPort("feet", BasicVector(2), lambda c, o: o.SetFromVector(
            [self.readings(c.get_time() - 0.01)[:4].sum(),
             self.readings(c.get_time() - 0.01)[4:].sum()]))

    def readings(self, t):
        tick = int(round(t / 0.01))
        f = true_forces(t)
        f = f + self._noise * np.random.default_rng(tick + 1000).standard_normal(8)
        f = np.minimum(np.round(f / 0.025) * 0.025, self._full_scale)
        if self._fault is not None:
            k, kind, start = self._fault
            if t >= start - 1e-9:
                f[k] = 0.0 if kind == "dead" else self.readings(start - 0.01)[k]
        return f

    def _zmp(self, context, out):
        f = self.readings(context.get_time() - 0.01)
        out.SetFromVector(f @ SITES / max(f.sum(), 1e-9))


def run_detector(fault=None, duration=8.0, noise=0.3, full_scale=np.inf, raw=False,
                 complete=True):
    """The detector on the synthetic walk: (t, faults (8, K), corrected
    forces (8, K), zmp (2, K)) logged every 10 ms. ``full_scale``: the
    readings saturate there [N] (and the detector is told so); ``raw``: the
    readings are also on its ``fsr_raw`` input (no tare: the same);
    ``complete``: its ``complete_saturated``."""
    builder = DiagramBuilder()
    src = builder.AddSystem(SyntheticFsrs(fault, noise, full_scale))
    det = builder.AddSystem(FsrFaultDetector(FsrFaultDetectorConfig(
        full_scale=min(full_scale, N.FSR_RANGE), complete_saturated=complete)))
    if raw:
        builder.Connect(src.GetOutputPort("fsr"), det.fsr_raw_input)
    plan = builder.AddSystem(ConstantValueSource(AbstractValue.Make(PLAN)))
    builder.Connect(plan.get_output_port(), det.plan_input)
    builder.Connect(src.GetOutputPort("fsr"), det.fsr_forces_input)
    builder.Connect(src.GetOutputPort("zmp"), det.zmp_input)
    builder.Connect(src.GetOutputPort("feet"), det.foot_forces_input)
    sites = builder.AddSystem(ConstantVectorSource(SITES.ravel()))
    builder.Connect(sites.get_output_port(), det.fsr_sites_input)
    logs = [LogVectorOutput(p, builder, publish_period=0.01) for p in
            (det.faults_output, det.fsr_forces_output, det.zmp_output)]
    sim = Simulator(builder.Build())
    sim.AdvanceTo(duration)
    ctx = sim.get_context()
    data = [log.FindLog(ctx).data() for log in logs]
    return (logs[0].FindLog(ctx).sample_times(), *data)


def test_detector_healthy_noise_excludes_nothing():
    """8 s of the synthetic walk with 0.3 N noise and 0.025 N steps (and
    without noise: the swing foot's FSRs read exactly 0): no FSR is excluded
    and every output is its input."""
    for noise in (0.3, 0.0):
        t, faults, forces, _ = run_detector(noise=noise)
        assert not faults.any(), noise
        src = SyntheticFsrs(noise=noise)
        assert forces[:, -1] == pytest.approx(src.readings(t[-1] - 0.01), abs=1e-12)


@pytest.mark.parametrize("k, kind, start", [(2, "dead", 3.0), (1, "dead", 4.1),
                                            (3, "stuck", 3.5), (6, "stuck", 2.9)])
def test_detector_finds_a_dead_or_stuck_fsr_within_a_second(k, kind, start):
    """A dead FSR (reads 0) or a stuck one (holds its value at the start) of
    either foot is the only one excluded, within 1 s of its start, never
    before; from then on its corrected force follows the true one (the weight
    balance; within 1.5 N RMS) and the corrected ZMP the true CoP (within
    2 mm RMS) while its foot is loaded."""
    t, faults, forces, zmp = run_detector((k, kind, start))
    on = np.nonzero(faults[k] > 0.5)[0]
    assert len(on) and start < t[on[0]] <= start + 1.0
    others = np.delete(faults, k, axis=0)
    assert not others.any()
    after = t > t[on[0]] + 0.02
    true = np.array([true_forces(ti - 0.01) for ti in t[after]]).T
    loaded = true[4 * (k // 4):4 * (k // 4) + 4].sum(axis=0) > 5.0
    err = forces[k, after][loaded] - true[k][loaded]
    assert np.sqrt(np.mean(err**2)) < 1.5
    zmp_true = (SITES.T @ true) / true.sum(axis=0)
    assert np.sqrt(np.mean((zmp[:, after] - zmp_true) ** 2)) < 2e-3


def test_saturated_readings_are_completed_from_the_weight_balance():
    """Readings that saturate at 15 N (the synthetic walk's rear sensors
    reach about 20 N in single support): with the untared readings on
    ``fsr_raw`` the detector adds the weight balance's deficit to the
    saturated ones, so its sagittal ZMP (x) follows the true CoP within
    0.5 mm RMS where the clipped readings' own is off by more than 3 mm, and
    the lateral one (y, the deficit shared equally) is no worse; the
    corrected total is max(W, the readings' total); no FSR is excluded (a
    saturated reading is flat but not a fault). The same readings without
    ``fsr_raw`` come out unchanged until the flatness rule takes a saturated
    rear FSR for a stuck one and excludes it (FSR 7, 2.25 s); with
    ``fsr_raw`` but no completion (the default robot) nothing is excluded and
    every output is its input."""
    t, faults, forces, zmp = run_detector(full_scale=15.0, raw=True, noise=0.0)
    assert not faults.any()
    true = np.array([true_forces(ti - 0.01) for ti in t]).T
    src = SyntheticFsrs(noise=0.0, full_scale=15.0)
    clipped = np.array([src.readings(ti - 0.01) for ti in t]).T
    saturated = (clipped >= 15.0 - 0.05).any(axis=0) & (t > 0.05)
    assert saturated.mean() > 0.2  # the case is exercised
    zmp_true = (SITES.T @ true) / true.sum(axis=0)
    zmp_clipped = (SITES.T @ clipped) / clipped.sum(axis=0)

    def rms(z, axis):
        return float(np.sqrt(np.mean((z[axis, saturated] - zmp_true[axis, saturated]) ** 2)))

    assert rms(zmp_clipped, 0) > 3.0e-3
    assert rms(zmp, 0) < 0.5e-3
    assert rms(zmp, 1) <= rms(zmp_clipped, 1)
    assert forces[:, saturated].sum(axis=0) == pytest.approx(
        np.maximum(W, clipped[:, saturated].sum(axis=0)),
        abs=1e-9)
    _, faults_off, forces_off, zmp_off = run_detector(full_scale=15.0, raw=False, noise=0.0)
    out = np.nonzero(faults_off.any(axis=1))[0].tolist()
    assert out == [7] and t[np.argmax(faults_off[7] > 0.5)] == pytest.approx(2.25)
    before = t < 2.25 - 1e-9
    assert forces_off[:, before] == pytest.approx(clipped[:, before], abs=1e-12)
    assert zmp_off[:, before & saturated] == pytest.approx(zmp_clipped[:, before & saturated],
                                                           abs=1e-12)
    _, faults_kept, forces_kept, zmp_kept = run_detector(full_scale=15.0, raw=True, noise=0.0,
                                                         complete=False)
    assert not faults_kept.any()
    assert np.array_equal(forces_kept, clipped)
    assert zmp_kept[:, saturated] == pytest.approx(zmp_clipped[:, saturated], abs=1e-12)


def test_saturation_completion_by_hand():
    """One update by hand: readings summing to W − 10 N with two saturated
    FSRs get 5 N each; a surplus adds nothing; the flags come from the
    untared readings at ``full_scale − saturation_margin`` or above."""
    det = FsrFaultDetector(FsrFaultDetectorConfig(complete_saturated=True))
    f = np.array([20.0, 25.0, 3.0, 2.0, 0.0, 0.0, 0.0, 0.0])
    f[2] += W - 10.0 - f.sum()
    sat = np.array([False, True, True, False, False, False, False, False])
    assert det.added(f, sat) == pytest.approx([0, 5, 5, 0, 0, 0, 0, 0], abs=1e-12)
    assert det.added(f + 20.0 / 8, sat) == pytest.approx(np.zeros(8), abs=1e-12)
    ctx = det.CreateDefaultContext()
    det.fsr_raw_input.FixValue(ctx, [24.96, 24.94, 25.0, 0, 0, 0, 0, 0])
    assert det.saturated(ctx).tolist() == [True, False, True] + [False] * 5
    assert det.saturated(det.CreateDefaultContext()).tolist() == [False] * 8


def test_fault_entries_load_and_bad_ones_fail_in_one_line():
    """``sensors.faults`` loads into typed SensorFault entries; an unknown
    sensor (the NAOqi name LFsrFL is not the model's), an unknown kind, a
    negative start, ``all`` with a kind other than dropout, a dropout without
    a duration, faults on the reduced model: one-line ScenarioErrors."""
    s = load_scenario("faults/fsr_dead")
    assert s.sensors.fault_detection and s.sensors.faults[0].sensor == "l_fsr_rear_left"
    assert s.sensors.faults[0].size is None
    bad = ["{sensor: LFsrFL, kind: dead, start: 5}",
           "{sensor: l_fsr_front_left, kind: broken, start: 5}",
           "{sensor: l_fsr_front_left, kind: dead, start: -1}",
           "{sensor: all, kind: stuck, start: 5}",
           "{sensor: all, kind: dropout, start: 5}",
           "{sensor: imu_gyro, kind: drift, start: 5}"]
    for entry in bad:
        with pytest.raises(ScenarioError) as e:
            parse_scenario(f"model: multibody\nsensors: {{faults: [{entry}]}}")
        assert "\n" not in str(e.value) and "sensors.faults[0]" in str(e.value)
    with pytest.raises(ScenarioError, match="need model: multibody"):
        parse_scenario("model: reduced\nprofile: paper\nsensors: {fault_detection: true}")


def test_saturation_option_wiring_and_its_one_line_error():
    """The default robot's fault detector reads the FSRs' untared readings
    (``fsr_raw``, for the saturation flags) with the completion off;
    ``sensors.fsr_saturation: true`` turns it on; without fault detection it
    is a one-line ScenarioError."""
    from cartpush_drake.diagrams.multibody import make_multibody_diagram

    for flag in (False, True):
        s = load_scenario("study_robustness")
        s.sensors.fsr_saturation = flag
        diagram = make_multibody_diagram(s).diagram
        det = diagram.GetSubsystemByName("fsr_fault_detector")
        src = diagram.connection_map()[(det, det.fsr_raw_input.get_index())]
        assert src[0].get_name() == "fsr_sensors"
        assert det._config.complete_saturated is flag
    with pytest.raises(ScenarioError) as e:
        parse_scenario("model: multibody\nsensors: {fault_detection: false, "
                       "fsr_saturation: true}")
    assert "\n" not in str(e.value) and "fsr_saturation" in str(e.value)


def test_faults_detected_metric_from_the_log():
    """``faults_detected``: one ``{sensor, kind: implausible, time_s}`` per
    excluded FSR, at the first logged tick of its exclusion, and one
    ``{sensor, kind: stale, time_s, duration_s}`` per burst of stale frames, in
    time order; empty without a log."""
    t = np.arange(1, 6) * 0.01
    x = np.zeros((8, 5))
    x[3, 2:] = 1.0
    x[0, 4:] = 1.0
    stale = np.zeros((2, 5))
    stale[0, 1:3] = 1.0
    assert faults_detected({"t": t, "fsr_faults": x, "sensor_stale": stale}) == [
        {"sensor": "fsr", "kind": "stale", "time_s": 0.02, "duration_s": 0.02},
        {"sensor": "l_fsr_rear_right", "kind": "implausible", "time_s": 0.03},
        {"sensor": "l_fsr_front_left", "kind": "implausible", "time_s": 0.05}]
    assert faults_detected({"t": t}) == []


# -- full physics: the Fig. 8 protocol with one faulty FSR ---------------------------


def _simulate(name: str, **changes):
    from cartpush_drake.simulation import simulate

    s = load_scenario(name)
    return simulate(dc.replace(s, **changes) if changes else s)


@pytest.fixture(scope="module")
def dead_run():
    """faults/fsr_dead (l_fsr_rear_left reads 0 from 5 s), 20 s, once."""
    return _simulate("faults/fsr_dead")


@pytest.fixture(scope="module")
def stuck_run():
    """faults/fsr_stuck (l_fsr_rear_right stuck at its 5.6 s value), 20 s, once."""
    return _simulate("faults/fsr_stuck")


def _estimate_at(result, t: float = 12.65) -> float:
    """The published estimate just before ``t`` [s] (default T0 + 5 s, the
    paper's trigger time) [kg]."""
    s = result.series
    return float(s["mass_estimate"][np.searchsorted(s["t"], t) - 1])


@pytest.mark.slow
@pytest.mark.parametrize("run, sensor, start", [("dead_run", "l_fsr_rear_left", 5.0),
                                                ("stuck_run", "l_fsr_rear_right", 5.6)])
def test_a_dead_or_stuck_fsr_is_detected_and_survived(request, run, sensor, start):
    """Dead (from 5 s) / stuck (from 5.6 s) left FSR, realistic sensors, the
    estimated 5 kg at 7.65 s, the default robot side: the faulty FSR, and only
    it, is excluded within 1 s of its start (``faults_detected`` and a line in
    ``warnings``); the 5 kg estimate at 12.65 s (T0 + 5 s) and at 20 s is within
    10 %; the robot does not fall and its local ZMP comes back within 3 mm
    of the no-load offset after the compensation."""
    m = request.getfixturevalue(run).metrics
    assert [f["sensor"] for f in m["faults_detected"]] == [sensor]
    assert start < m["faults_detected"][0]["time_s"] <= start + 1.0
    assert any(sensor in w for w in m["warnings"])
    assert m["mass_estimate_kg"] == pytest.approx(5.0, rel=0.10)
    assert _estimate_at(request.getfixturevalue(run)) == pytest.approx(5.0, rel=0.10)
    assert m["fell"] is False
    assert m["zmp_return_time_s"] is not None


@pytest.mark.slow
def test_a_healthy_run_has_no_detection():
    """fsr_dead without its fault, 8 s (the baseline and four stances of each
    foot, realistic sensors, detector on): no FSR excluded, no warning,
    ``faults_detected`` present and empty. (The 30 s fig8_experiment,
    fig8_experiment_ideal, fig8_8kg, incline_up_5deg_3kg and study_robustness
    with the detector on: none excluded, metrics unchanged.)"""
    s = load_scenario("faults/fsr_dead")
    r = _simulate("faults/fsr_dead", duration=8.0,
                  sensors=dc.replace(s.sensors, faults=[]))
    assert r.metrics["faults_detected"] == []
    assert r.metrics["warnings"] == []
    assert not r.series["fsr_faults"].any()


@pytest.mark.slow
def test_a_drifting_gyro_is_flagged_and_changes_nothing_else():
    """faults/gyro_drift (0.01 rad/s per s from 5 s, realistic sensors,
    detection on) to 8.5 s: the sensor-health monitor flags the gyrometer
    once its mean rate departs from the IMU orientation's by 15 mrad/s
    (between 6.5 and 8 s), the only entry of ``faults_detected``, with its
    warning; no FSR excluded and no stale frame; the robot walks on."""
    r = _simulate("faults/gyro_drift", duration=8.5)
    m = r.metrics
    assert [(f["sensor"], f["kind"]) for f in m["faults_detected"]] == [("imu_gyro", "drift")]
    assert 6.5 < m["faults_detected"][0]["time_s"] < 8.0
    assert any("gyrometer judged drifting" in w for w in m["warnings"])
    assert m["fell"] is False


@pytest.mark.slow
def test_a_dropout_is_detected_and_left_out_of_the_estimate():
    """faults/dropout (every FSR and the IMU held 0.5 s at 10 s and 0.3 s at
    11.5 s, in the loaded steps the estimator averages): four stale
    bursts in ``faults_detected`` (fsr and imu, each at its first tick, with
    its length) and their warnings; their ticks weigh 0 in the estimator, so
    the 5 kg estimate at 12.65 s and at 20 s is within 5 %; no fall, the
    local ZMP back within 3 mm."""
    r = _simulate("faults/dropout")
    m = r.metrics
    got = [(f["sensor"], f["kind"], round(f["duration_s"], 2)) for f in m["faults_detected"]]
    assert got == [("fsr", "stale", 0.5), ("imu", "stale", 0.5), ("fsr", "stale", 0.3),
                   ("imu", "stale", 0.3)]
    assert 10.0 < m["faults_detected"][0]["time_s"] <= 10.05
    assert 11.5 < m["faults_detected"][2]["time_s"] <= 11.55
    assert sum("stale" in w for w in m["warnings"]) == 4
    assert _estimate_at(r) == pytest.approx(5.0, rel=0.05)
    assert m["mass_estimate_kg"] == pytest.approx(5.0, rel=0.05)
    assert m["fell"] is False and m["zmp_return_time_s"] is not None
    w = np.atleast_2d(r.series["sensor_weight"])[0]
    assert w[(r.series["t"] > 10.05) & (r.series["t"] < 10.5)].max() == 0.0
