"""``show-models``: the NAO standing and holding the cart, recorded in Meshcat.

Simulates :func:`cartpush_drake.diagrams.standing.build_standing_scene` for a
short time with a headless Meshcat and writes, atomically, ``recording.html``
(self-contained, opens offline) and ``metrics.json``: ``sim_time_s``,
``wall_time_s``, ``realtime_factor``, ``fell`` (the monitor's fall test: torso
below 0.25 m), ``torso_height_m``, ``fsr_sum_N`` (mean of the last 0.5 s),
``weight_N``, ``hand_force_x_N`` / ``hand_force_z_N`` (both hands' force on the
cart, mean of the last 0.5 s), ``handle_force_x_N``, ``push_N``, ``cart_x_m``
(chassis displacement) and ``html_bytes``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from cartpush_drake.reporting.outputs import atomic_output_dir, dumps
from cartpush_drake.reporting.recording import FPS, export_html, make_meshcat


def show_models(out_dir: str | Path, duration: float = 2.0, *, push_N: float = 0.0) -> dict:
    """Simulates the standing scene for ``duration`` [s] (a constant push
    ``push_N`` [N] on the chassis) and writes its outputs into ``out_dir``.

    Returns:
        The metrics dictionary (as written).

    Raises:
        ValueError: ``duration`` not > 0.
    """


    from cartpush_drake.diagrams.standing import build_standing_scene

    if not duration > 0:
        raise ValueError(f"--duration must be > 0 s, got {duration}")
    meshcat = make_meshcat()
    scene = build_standing_scene(push_N=push_N, meshcat=meshcat, loggers=True)
    meshcat.SetCameraPose(np.array([0.35, -1.1, 0.55]), np.array([0.25, 0.0, 0.18]))
    sim: Simulator = scene.simulator
    meshcat.StartRecording(frames_per_second=FPS)
    wall0 = time.perf_counter()
    sim.AdvanceTo(duration)
    wall = time.perf_counter() - wall0
    meshcat.StopRecording()
    html = export_html(meshcat)
    ctx = sim.get_context()
    logs = {k: v.FindLog(ctx) for k, v in scene.loggers.items()}
    t = logs["torso"].sample_times()
    last = (t > duration - 0.5 - 1e-9) & (t > 1e-12)
    hands = logs["hand_forces"].data()[:, last]
    torso = logs["torso"].data()
    plant, pc = scene.plant, scene.plant_context
    g = -plant.gravity_field().gravity_vector()[2]
    X_WC = plant.EvalBodyPoseInWorld(pc, scene.cart.chassis)
    metrics = {
        "sim_time_s": float(ctx.get_time()),
        "wall_time_s": float(wall),
        "realtime_factor": float(ctx.get_time() / wall),
        "fell": bool(ctx.get_time() < duration - 1e-9),
        "torso_height_m": float(torso[2, -1]),
        "fsr_sum_N": float(np.mean(logs["foot_forces"].data()[:, last].sum(axis=0))),
        "weight_N": float(plant.CalcTotalMass(pc, [scene.nao]) * g),
        "hand_force_x_N": float(np.mean(hands[0] + hands[3])),
        "hand_force_z_N": float(np.mean(hands[2] + hands[5])),
        "handle_force_x_N": float(np.mean(logs["handle_force"].data()[0, last])),
        "push_N": float(push_N),
        "cart_x_m": float(X_WC.translation()[0] - scene.X_WC.translation()[0]),
        "html_bytes": len(html.encode("utf-8")),
    }
    with atomic_output_dir(out_dir) as (tmp, _):
        (tmp / "recording.html").write_text(html, encoding="utf-8")
        (tmp / "metrics.json").write_text(dumps(metrics))
    return metrics
