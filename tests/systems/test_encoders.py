"""JointEncoders: 12-bit quantisation and offsets, and the encoders reading the
standing robot's joints."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cartpush_drake.robots import nao as N
from cartpush_drake.systems.encoders import ENCODER_12BIT, EncoderConfig, JointEncoders


def test_encoder_quantisation():
    """12-bit encoders: one count is 2π/4096 = 0.0879°; every reading is a
    whole number of counts within half a count of the truth; an offset is
    added before quantising; ideal encoders pass the angles through."""
    assert math.degrees(ENCODER_12BIT) == pytest.approx(0.0879, abs=1e-4)
    q = np.random.default_rng(0).uniform(-2.0, 2.0, 26)
    enc = JointEncoders(26, EncoderConfig(resolution=ENCODER_12BIT))
    ctx = enc.CreateDefaultContext()
    enc.joint_positions_true_input.FixValue(ctx, q)
    r = enc.joint_positions_output.Eval(ctx)
    counts = r / ENCODER_12BIT
    assert np.allclose(counts, np.round(counts), atol=1e-9)
    assert np.max(np.abs(r - q)) <= ENCODER_12BIT / 2 + 1e-12
    assert np.max(np.abs(r - q)) > 0.3 * ENCODER_12BIT  # it does quantise
    off = [0.01] * 26
    enc2 = JointEncoders(26, EncoderConfig(resolution=ENCODER_12BIT, offset=off))
    c2 = enc2.CreateDefaultContext()
    enc2.joint_positions_true_input.FixValue(c2, q)
    assert np.allclose(enc2.joint_positions_output.Eval(c2), enc.quantize(q + 0.01))
    ideal = JointEncoders(26)
    c3 = ideal.CreateDefaultContext()
    ideal.joint_positions_true_input.FixValue(c3, q)
    assert np.array_equal(ideal.joint_positions_output.Eval(c3), q)
    assert not EncoderConfig().active and EncoderConfig(resolution=1e-3).active
    with pytest.raises(ValueError):
        JointEncoders(26, EncoderConfig(offset=[0.0] * 3))


def test_encoders_in_the_standing_robot(study_standing):
    """The 12-bit encoders read the standing robot's 26 joints in whole
    counts, within half a count of the true angles."""
    plant, nao, ctx, s = study_standing
    enc = s["encoders"]
    r = enc.joint_positions_output.Eval(enc.GetMyContextFromRoot(ctx))
    pc = plant.GetMyContextFromRoot(ctx)
    true = [plant.GetJointByName(n, nao).get_angle(pc) for n in N.JOINT_NAMES]
    assert np.max(np.abs(r - true)) <= ENCODER_12BIT / 2 + 1e-12
    assert np.allclose(r / ENCODER_12BIT, np.round(r / ENCODER_12BIT), atol=1e-9)
