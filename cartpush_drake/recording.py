"""Meshcat recordings of multibody runs, exported as self-contained HTML.

On top of the MeshcatVisualizer's animation of the robot and the cart this
adds, as animated overlays: the measured ZMP as a moving red marker, its trace
on the floor (a polyline that grows with time), and the support polygon of
the planned support (the stance sole, or both soles in double support). The
camera is placed beside the walk so that the robot and the cart stay in view.
"""

import logging

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams, Rgba, Sphere
from pydrake.math import RigidTransform

from cartpush_drake.gait import FootstepPlan
from cartpush_drake.robots.nao import sole_corners
from cartpush_drake.support_polygon import convex_hull

#: Frames per second of the recordings.
FPS = 32.0


#: Messages of this package (the CLI shows INFO and above unless ``--quiet``).
log = logging.getLogger("cartpush_drake")


class _NoListeningLine(logging.Filter):
    """Drops Drake's "Meshcat listening for connections" line: :func:`make_meshcat`
    says once what the address is for."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "Meshcat listening for connections" not in record.getMessage()


_LISTENING = _NoListeningLine()


def make_meshcat() -> Meshcat:
    """A headless Meshcat on a free ephemeral port (one per run); its address
    is logged once (INFO) as where to watch the run live."""
    drake_log = logging.getLogger("drake")
    if _LISTENING not in drake_log.filters:
        drake_log.addFilter(_LISTENING)
    meshcat = Meshcat(MeshcatParams(port=0, host="localhost"))
    log.info("recording the run in Meshcat: watch it live at %s (the recording is "
             "saved as recording.html)", meshcat.web_url())
    return meshcat


def _loop3(poly2: np.ndarray, z: float = 0.001) -> np.ndarray:
    closed = np.vstack([poly2, poly2[:1]])
    return np.vstack([closed.T, np.full(len(closed), z)])


def add_overlays(meshcat: Meshcat, plan: FootstepPlan, t: np.ndarray, zmp: np.ndarray,
                 feet: np.ndarray, *, z0: float = 0.0, trace_chunk: float = 0.25) -> None:
    """Animate the ZMP marker, its trace and the support polygon into the
    recording that ``meshcat`` holds (call after the simulation's
    ``StopRecording``; then ``PublishRecording``).

    Args:
        t: sample times (K,) [s]; zmp: measured ZMP (K, 2) [m], world frame;
        feet: measured sole positions (K, 6) = [p_L; p_R] [m].
        z0: floor height under the walk [m].
        trace_chunk: the trace grows in pieces of this duration [s].
    """
    anim = meshcat.get_mutable_recording()
    red = Rgba(0.9, 0.1, 0.1, 1.0)
    meshcat.SetObject("/overlays/zmp_marker", Sphere(0.008), red)
    for k in range(len(t)):
        frame = anim.frame(float(t[k]))
        p = [float(zmp[k, 0]), float(zmp[k, 1]), z0 + 0.004]
        anim.SetTransform(frame, "/overlays/zmp_marker", RigidTransform(p))
    # the trace: pieces that become visible as time passes
    n_per = max(2, int(round(trace_chunk / max(float(np.median(np.diff(t))), 1e-3))))
    for i, start in enumerate(range(0, len(t) - 1, n_per)):
        seg = zmp[start:start + n_per + 1]
        path = f"/overlays/zmp_trace/{i:04d}"
        pts = np.vstack([seg.T, np.full(len(seg), z0 + 0.002)])
        meshcat.SetLine(path, pts, 2.0, Rgba(0.9, 0.2, 0.2, 0.8))
        anim.SetProperty(0, path, "visible", False)
        anim.SetProperty(anim.frame(float(t[min(start + n_per, len(t) - 1)])), path,
                         "visible", True)
    # the support polygon of the planned support phases
    phases = []
    for k in range(len(t)):
        phase, _ = plan.support_phase(float(t[k]))
        if not phases or phases[-1][0] != phase:
            phases.append([phase, k, k])
        phases[-1][2] = k
    for i, (phase, a, b) in enumerate(phases):
        pl, pr = feet[a, :3], feet[a, 3:]
        if phase == "L":
            poly = sole_corners(pl, "L")
        elif phase == "R":
            poly = sole_corners(pr, "R")
        else:
            poly = convex_hull(np.vstack([sole_corners(pl, "L"), sole_corners(pr, "R")]))
        path = f"/overlays/support/{i:04d}"
        meshcat.SetLine(path, _loop3(poly, z0 + 0.001), 3.0, Rgba(0.1, 0.4, 0.9, 1.0))
        anim.SetProperty(0, path, "visible", False)
        anim.SetProperty(anim.frame(float(t[a])), path, "visible", True)
        anim.SetProperty(anim.frame(float(t[b])) + 1, path, "visible", False)


def place_camera(meshcat: Meshcat, x_start: float, x_end: float, z0: float = 0.0) -> None:
    """Camera beside the walk, looking at its middle, robot and cart in view."""
    x_mid = 0.5 * (x_start + x_end) + 0.15
    span = max(0.6, x_end - x_start + 0.5)
    meshcat.SetCameraPose([x_mid - 0.25 * span, -0.85 * span, z0 + 0.4 * span],
                          [x_mid, 0.0, z0 + 0.2])


def export_html(meshcat: Meshcat) -> str:
    """Publish the recording and return the self-contained HTML page."""
    meshcat.PublishRecording()
    return meshcat.StaticHtml()
