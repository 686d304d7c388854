"""SensorHealthMonitor on synthetic readings: stale frames (a dropout) become a
zero sample weight for the burst and the hold, and a gyro rate that departs
from the orientation's is flagged, neither without its fault."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from cartpush_drake.evaluation.events import health_events
from cartpush_drake.systems.sensor_health import SensorHealthConfig, SensorHealthMonitor

DT = 0.01


class Readings(LeafSystem):
    """Noisy synthetic sensors as state outputs updated every 10 ms (as the
    NAO's): FSRs (8) and accelerometer (3) with 0.3 N / 0.05 m/s² noise, a
    walking-like roll/pitch sway and its exact body rates plus a gyro drift
    of ``drift`` [rad/s per s] from ``drift_start``; during ``dropouts``
    ``[(start, duration)]`` every reading keeps its last value."""

    def __init__(self, dropouts=(), drift=0.0, drift_start=0.0):
        super().__init__()
        self._dropouts, self._drift, self._t0 = dropouts, drift, drift_start
        self._x = self.DeclareDiscreteState(8 + 3 + 3 + 3)
        for name, sl in (("fsr", slice(0, 8)), ("acc", slice(8, 11)),
                         ("gyro", slice(11, 14)), ("rpy", slice(14, 17))):
            self.DeclareVectorOutputPort(name, BasicVector(sl.stop - sl.start),
                                         lambda c, o, sl=sl: o.SetFromVector(
                                             c.get_discrete_state(self._x).get_value()[sl]))
        self.DeclarePeriodicDiscreteUpdateEvent(DT, 0.0, self._update)

    def _update(self, context, state):
        t = context.get_time()
        if any(a <= t < a + d for a, d in self._dropouts):
            return  # the last frame stays
        rng = np.random.default_rng(int(round(t / DT)))
        w = 2 * np.pi * 0.8
        rpy = np.array([0.05 * np.sin(w * t), 0.02 * np.sin(w * t + 1.0), 0.0])
        rate = np.array([0.05 * w * np.cos(w * t), 0.02 * w * np.cos(w * t + 1.0), 0.0])
        rpy = rpy + 0.0017 * rng.standard_normal(3)
        gyro = rate + 0.01 * rng.standard_normal(3) + self._drift * max(t - self._t0, 0.0)
        state.get_mutable_vector(self._x).SetFromVector(np.concatenate([
            6.6 + 0.3 * rng.standard_normal(8), [0.0, 0.0, 9.81] + 0.05 * rng.standard_normal(3),
            gyro, rpy]))


def run(duration, **kw):
    """(t, weight, stale (2, K), gyro_fault) of the monitor on :class:`Readings`."""
    builder = DiagramBuilder()
    src = builder.AddSystem(Readings(**kw))
    mon = builder.AddSystem(SensorHealthMonitor(SensorHealthConfig(period=DT)))
    for out, port in (("fsr", mon.fsr_forces_input), ("acc", mon.imu_linear_acceleration_input),
                      ("gyro", mon.imu_angular_velocity_input),
                      ("rpy", mon.imu_roll_pitch_yaw_input)):
        builder.Connect(src.GetOutputPort(out), port)
    logs = [LogVectorOutput(p, builder, publish_period=DT) for p in
            (mon.sample_weight_output, mon.stale_output, mon.gyro_fault_output)]
    sim = Simulator(builder.Build())
    sim.AdvanceTo(duration)
    ctx = sim.get_context()
    return (logs[0].FindLog(ctx).sample_times(),
            *[log.FindLog(ctx).data() for log in logs])


def test_healthy_readings_keep_weight_one_and_flag_nothing():
    """8 s of noisy, swaying readings: weight 1 at every tick after the first,
    no stale tick, no gyro flag (the residual of rate against angle change
    stays well under 15 mrad/s)."""
    t, weight, stale, gyro = run(8.0)
    assert weight[0, 2:].min() == 1.0
    assert not stale[:, 2:].any() and not gyro.any()


def test_a_dropout_is_a_stale_burst_with_zero_weight():
    """Every reading held for 0.5 s from 2 s and 0.3 s from 3.5 s: both groups
    stale over exactly those ticks (50 and 30, reported one tick after the
    held frame), the weight 0 over the bursts and the 5-tick hold after them
    and 1 elsewhere; the bursts as ``faults_detected`` entries; the gyro not
    flagged by the frozen frame."""
    t, weight, stale, gyro = run(5.0, dropouts=[(2.0, 0.5), (3.5, 0.3)])
    events = sorted(health_events(t, stale, gyro), key=lambda e: e["time_s"])
    assert [(e["sensor"], e["duration_s"]) for e in events] == [
        ("fsr", 0.5), ("imu", 0.5), ("fsr", 0.3), ("imu", 0.3)]
    assert events[0]["time_s"] == pytest.approx(2.02)
    assert events[2]["time_s"] == pytest.approx(3.52)
    zero = t[weight[0] < 0.5]
    assert zero.min() == pytest.approx(events[0]["time_s"]) and zero.max() < 4.0
    assert len(zero) == 50 + 5 + 30 + 5
    assert not gyro.any()


def test_a_drifting_gyro_is_flagged_after_its_rate_passes_the_tolerance():
    """A gyro drift of 0.01 rad/s per s from 2 s: flagged once the window's mean
    bias (0.01 · (t − 2 − 0.5)) has passed 15 mrad/s for 20 ticks, i.e. at
    about 2 + 1.5 + 0.5 + 0.2 = 4.2 s (between 3.9 and 4.6 s), and latched."""
    t, _, _, gyro = run(6.0, drift=0.01, drift_start=2.0)
    on = t[gyro[0] > 0.5]
    assert 3.9 < on[0] < 4.6
    assert np.all(gyro[0][t >= on[0]] > 0.5)


def test_frames_held_at_start_up_are_not_a_dropout():
    """Every reading held from 0 to 0.03 s (a sensor pipeline whose buffers
    are still filling, e.g. a one-tick latency repeating the first frame): no
    stale tick and weight 1 before the 0.05 s warm-up; the same hold at 1 s is
    a 3-tick stale burst."""
    t, weight, stale, _ = run(1.5, dropouts=[(0.0, 0.03), (1.0, 0.03)])
    assert not stale[:, t < 0.5].any()
    assert weight[0, (t > 0.0) & (t < 0.5)].min() == 1.0
    assert stale[0, (t > 0.9) & (t < 1.1)].sum() == 3


def test_bad_config_is_refused():
    """A negative hold or warm-up, or a window no longer than the period:
    ValueError."""
    for bad in (SensorHealthConfig(hold_ticks=-1), SensorHealthConfig(gyro_window=0.01),
                SensorHealthConfig(warmup=-0.1)):
        with pytest.raises(ValueError):
            SensorHealthMonitor(bad)
