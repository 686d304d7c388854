"""FsrSensors: ports, the seeded noise, bias, gain errors and quantisation of
the sensor model (also the study scenario's), the feet's forces and CoPs, and
no contact at all."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import NOISY, STUDY, plant_and_builder, study_out
from pydrake.multibody.plant import ContactResults

from cartpush_drake.robots import nao as N
from cartpush_drake.systems.fsr_sensors import FSR_NAMES, FsrSensors, FsrSensorsConfig


def test_fsr_port_names_and_sizes(standing):
    """FsrSensors has inputs contact_results, body_poses, fsr_contacts and outputs
    fsr_forces (8), cop_left/cop_right/zmp (2) and foot_forces (2)."""
    fsr = standing["fsrs"]["ideal"]
    assert [fsr.get_input_port(i).get_name() for i in range(fsr.num_input_ports())
            ] == ["contact_results", "body_poses", "fsr_contacts"]
    sizes = {fsr.get_output_port(i).get_name(): fsr.get_output_port(i).size()
             for i in range(fsr.num_output_ports())}
    assert sizes == {"fsr_forces": 8, "cop_left": 2, "cop_right": 2, "zmp": 2,
                     "foot_forces": 2}
    assert len(FSR_NAMES) == 8 and FSR_NAMES[0] == "l_fsr_front_left"


def test_fsr_noise_is_seeded(standing):
    """Same seed, same readings; another seed, other readings; the noisy
    readings stay within 5 sigma of the sensor model applied to the ideal ones
    and are quantised to 0.01 N."""
    out, f = standing["out"], standing["fsrs"]
    ideal = out(f["ideal"], "fsr_forces")
    a, b, c = (out(f[k], "fsr_forces") for k in "abc")
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)
    expected = ideal * (1 + np.array(NOISY.gain_error)) + 0.1
    assert np.abs(a - expected).max() < 5 * 0.3 + 0.01
    assert np.allclose(np.round(a / 0.01) * 0.01, a, atol=1e-9)
    assert np.all(np.isfinite(out(f["a"], "zmp")))


def test_fsr_foot_forces_and_cops(standing):
    """foot_forces are the sums of each foot's 4 readings; each CoP lies
    inside its foot's FSR rectangle and the ZMP between the feet."""
    out, f = standing["out"], standing["fsrs"]["ideal"]
    forces = out(f, "fsr_forces")
    assert out(f, "foot_forces") == pytest.approx([forces[:4].sum(),
                                                   forces[4:].sum()], abs=1e-12)
    cop_l, cop_r, zmp = (out(f, p) for p in ("cop_left", "cop_right", "zmp"))
    for cop, y0 in ((cop_l, N.HIP_OFFSET_Y), (cop_r, -N.HIP_OFFSET_Y)):
        assert -0.03 < cop[0] < 0.07 and abs(cop[1] - y0) < 0.03
    assert zmp[1] == pytest.approx(0.0, abs=1e-4)


def test_fsr_empty_contacts_give_zeros_not_nan():
    """With no contact at all (unloaded feet) every output is finite: forces
    0 N and the CoPs/ZMP hold their last value (initially 0, 0)."""
    _, plant, scene_graph, nao = plant_and_builder()
    fsr = FsrSensors(plant, scene_graph, nao)
    ctx = fsr.CreateDefaultContext()
    fsr.GetInputPort("contact_results").FixValue(ctx, ContactResults())
    values = fsr.EvalUniquePeriodicDiscreteUpdate(ctx)
    for i in range(values.num_groups()):
        v = values.get_vector(i).value()
        assert np.all(np.isfinite(v))
    assert np.all(values.get_vector(0).value() == 0.0)


def test_fsr_noise_quantisation_bias_are_seeded(study_standing):
    """The study's FSR model (0.3 N noise, +1 N on LFsrFL, 0.025 N steps):
    same seed → identical readings, another seed → different; every reading
    is a whole number of 0.025 N steps; the biased sensor reads ≈ 1 N above
    the ideal one (within 4σ of the noise) and the others within 4σ."""
    a, b, c = (study_out(study_standing, k, "fsr_forces") for k in "abc")
    ideal = study_out(study_standing, "ideal", "fsr_forces")
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    q = STUDY.sensors.fsr.quantization
    assert np.allclose(a / q, np.round(a / q), atol=1e-9)
    d = a - ideal
    assert d[0] == pytest.approx(1.0, abs=4 * 0.3 + q)
    assert np.max(np.abs(d[1:])) < 4 * 0.3 + q


def test_random_gain_errors(study_standing):
    """``gain_error_range = 0.1``: each sensor's gain is drawn once in
    [0.9, 1.1] from the seed (same seed, same gains; another seed, others),
    and a noise-free reading is exactly gain × the ideal force."""
    _, _, _, s = study_standing
    g1, g2, g3 = (np.array(s[k].gains) for k in ("g1", "g2", "g3"))
    assert np.array_equal(g1, g2) and not np.array_equal(g1, g3)
    assert np.all(np.abs(g1 - 1.0) <= 0.1) and np.std(g1) > 0.02
    ideal = study_out(study_standing, "ideal", "fsr_forces")
    assert np.allclose(study_out(study_standing, "g1", "fsr_forces"), g1 * ideal,
                       rtol=1e-12, atol=1e-12)
    assert FsrSensorsConfig().gain_error_range == 0.0  # default: ideal


def _faulty_fsr_logs(faults, duration=0.6):
    """NAO standing 0.6 s with two FsrSensors of one noisy model and seed, the
    second with ``faults``; returns (t, healthy readings, faulty readings,
    the healthy and the faulty system)."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

    builder, plant, scene_graph, nao = plant_and_builder()
    q0 = N.standing_positions(plant, nao)
    plant.SetDefaultPositions(nao, q0)
    src = builder.AddSystem(ConstantVectorSource(N.desired_state_for(plant, nao, q0)))
    builder.Connect(src.get_output_port(), plant.get_desired_state_input_port(nao))
    systems, logs = [], []
    for f in ((), faults):
        s = builder.AddSystem(FsrSensors(plant, scene_graph, nao, NOISY, seed=5, faults=f))
        builder.Connect(plant.get_contact_results_output_port(), s.contact_results_input_port)
        logs.append(LogVectorOutput(s.fsr_forces_port, builder, publish_period=0.01))
        systems.append(s)
    sim = Simulator(builder.Build())
    sim.AdvanceTo(duration)
    ctx = sim.get_context()
    healthy, faulty = (log.FindLog(ctx) for log in logs)
    return healthy.sample_times(), healthy.data(), faulty.data(), *systems


def test_fsr_faults_are_injected_after_the_sensor_model():
    """Faults of ``sensors.faults`` on a noisy standing NAO, against the same
    sensor model and seed without them: equal before each start; ``dead``
    reads 0 from its start, ``stuck`` holds the reading of the tick before its
    start, ``drift`` adds size·(t − start) (5 N/s), ``dropout`` holds the last
    reading before its start for its size (0.2 s) and then follows again; the
    faults of other sensors are ignored, and without faults no state is added
    (the default Context unchanged)."""
    from cartpush_drake.estimation import SensorFault

    faults = [SensorFault("l_fsr_front_left", "dead", 0.2),
              SensorFault("l_fsr_front_right", "stuck", 0.2),
              SensorFault("l_fsr_rear_left", "drift", 0.2, 5.0),
              SensorFault("l_fsr_rear_right", "dropout", 0.3, 0.2),
              SensorFault("r_fsr_rear_right", "stuck", 0.4, 3.0),
              SensorFault("imu_gyro", "dead", 0.1)]
    t, ref, bad, healthy, faulty = _faulty_fsr_logs(faults)
    t = t - 0.01  # a sample logged at t is the reading of the tick t − 10 ms
    before = t < 0.2 - 1e-9
    assert np.array_equal(ref[:, before], bad[:, before])
    on = ~before
    assert np.all(bad[0, on] == 0.0) and np.any(ref[0, on] != 0.0)
    i_hold = np.nonzero(before)[0][-1]
    assert np.all(bad[1, on] == ref[1, i_hold]) and np.ptp(ref[1, on]) > 0.1
    assert bad[2, on] - ref[2, on] == pytest.approx(5.0 * (t[on] - 0.2), abs=1e-9)
    drop = (t >= 0.3 - 1e-9) & (t < 0.5 - 1e-9)
    assert np.all(bad[3, drop] == ref[3, np.nonzero(t < 0.3 - 1e-9)[0][-1]])
    after = t >= 0.5 - 1e-9
    assert np.array_equal(bad[3, after], ref[3, after])
    assert np.all(bad[7, t >= 0.4 - 1e-9] == 3.0)
    assert np.array_equal(bad[4:7], ref[4:7])  # the others untouched
    assert healthy.num_discrete_state_groups() + 1 == faulty.num_discrete_state_groups()
    gyro_only = FsrSensors(*plant_and_builder()[1:], NOISY, faults=faults[-1:])
    assert gyro_only.num_discrete_state_groups() == healthy.num_discrete_state_groups()


def test_fsr_fault_entries_are_parsed_and_checked():
    """The FSR faults among the scenario's entries become (indices, kind,
    start, size) (a dropout of ``all``: every FSR; the gyro's are skipped);
    an unknown kind is a one-line ValueError of FsrSensors, and the scenario's
    SensorFault.validate names a bad entry in one line."""
    from cartpush_drake.estimation import SensorFault
    from cartpush_drake.systems.fsr_sensors import fsr_faults

    assert fsr_faults([SensorFault("all", "dropout", 1.0, 0.5), SensorFault("imu_gyro", "dead"),
                       SensorFault(FSR_NAMES[2], "drift", 2.0, 1)]) == [
        (tuple(range(8)), "dropout", 1.0, 0.5), ((2,), "drift", 2.0, 1.0)]
    with pytest.raises(ValueError, match="fault kinds"):
        FsrSensors(*plant_and_builder()[1:], faults=[SensorFault(FSR_NAMES[0], "broken")])
    for bad in (SensorFault(FSR_NAMES[0], "dead", -1.0), SensorFault(FSR_NAMES[0], "drift", 1.0),
                SensorFault("all", "dropout", 1.0, 0.0), SensorFault("LFsrFL", "dead", 1.0)):
        with pytest.raises(ValueError) as e:
            bad.validate("f")
        assert "\n" not in str(e.value)
