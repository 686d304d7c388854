"""Meshcat recordings of multibody runs, exported as self-contained HTML.

On top of the MeshcatVisualizer's animation of the robot and the cart this
adds, as animated overlays: the measured ZMP as a moving red marker, its trace
on the floor (a polyline that grows with time), and the support polygon of
the planned support (the stance sole, or both soles in double support). The
load box is shown only while a load is on the cart (:func:`add_load_visibility`:
the deck's box while the deck carries a mass, a dropped box from its drop on).
The camera frames the robot and the cart over the whole walk
(:func:`scene_box`, :func:`place_camera`). :func:`export_html` makes the
animation loop, opens the page's controls and adds a text panel
(:func:`load_panel`) that follows the animation's clock: the time, the true
load, the estimate and the mass the gains are scheduled for.

Every animated track ends on the run's last frame (:func:`last_frame`): three.js
loops each track over its own duration, so a shorter track would drift out of
step with the robot on every repetition.
"""

import json
import logging
import math

import numpy as np
from pydrake.geometry import Meshcat, MeshcatAnimation, MeshcatParams, Rgba, Sphere
from pydrake.math import RigidTransform

from cartpush_drake.gait import FootstepPlan
from cartpush_drake.loads import LoadEvent, load_mass_at
from cartpush_drake.robots.nao import convex_hull, sole_corners

#: Frames per second of the recordings.
FPS = 32.0
#: The MeshcatVisualizer's scene-tree prefix (its default).
VISUALIZER_PREFIX = "/drake/visualizer"
#: Repetitions of the recording's loop (three.js needs a finite number).
LOOP_REPETITIONS = 1_000_000
#: Vertical field of view of Meshcat's default camera [deg].
CAMERA_FOV_DEG = 75.0
#: The narrowest window (width / height) the camera's framing allows for.
CAMERA_MIN_ASPECT = 4.0 / 3.0
#: Direction from the framed box's centre to the camera: beside the walk
#: (-y), a little behind the robot and above.
CAMERA_DIRECTION = (-0.30, -1.0, 0.40)
#: The id of the text panel's ``<div>`` in the exported page.
PANEL_ID = "cartpush-panel"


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


def last_frame(t_end: float) -> int:
    """The recording's frame at the run's last sample ``t_end`` [s] (the
    visualizer's last publication); every added track ends there."""
    return int(math.floor(t_end * FPS + 1e-6))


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
    end = last_frame(float(t[-1]))

    def frame(time: float) -> int:
        return min(anim.frame(time), end)

    red = Rgba(0.9, 0.1, 0.1, 1.0)
    meshcat.SetObject("/overlays/zmp_marker", Sphere(0.008), red)
    for k in range(len(t)):
        p = [float(zmp[k, 0]), float(zmp[k, 1]), z0 + 0.004]
        anim.SetTransform(frame(float(t[k])), "/overlays/zmp_marker", RigidTransform(p))
    anim.SetTransform(end, "/overlays/zmp_marker", RigidTransform(
        [float(zmp[-1, 0]), float(zmp[-1, 1]), z0 + 0.004]))
    # the trace: pieces that become visible as time passes
    n_per = max(2, int(round(trace_chunk / max(float(np.median(np.diff(t))), 1e-3))))
    for i, start in enumerate(range(0, len(t) - 1, n_per)):
        seg = zmp[start:start + n_per + 1]
        path = f"/overlays/zmp_trace/{i:04d}"
        pts = np.vstack([seg.T, np.full(len(seg), z0 + 0.002)])
        meshcat.SetLine(path, pts, 2.0, Rgba(0.9, 0.2, 0.2, 0.8))
        anim.SetProperty(0, path, "visible", False)
        anim.SetProperty(frame(float(t[min(start + n_per, len(t) - 1)])), path,
                         "visible", True)
        anim.SetProperty(end, path, "visible", True)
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
        last = i == len(phases) - 1
        anim.SetProperty(0, path, "visible", False)
        if not last:
            anim.SetProperty(end, path, "visible", False)
        anim.SetProperty(frame(float(t[a])), path, "visible", True)
        if not last:
            anim.SetProperty(min(frame(float(t[b])) + 1, end), path, "visible", False)
        else:
            anim.SetProperty(end, path, "visible", True)


def body_path(plant, body) -> str:
    """The Meshcat path of ``body``'s geometry in the MeshcatVisualizer's tree
    (``/drake/visualizer/<model instance>/<body>``)."""
    name = f"{plant.GetModelInstanceName(body.model_instance())}::{body.name()}"
    return f"{VISUALIZER_PREFIX}/{name.replace('::', '/')}"


def load_visibility(schedule: list[LoadEvent], base_kg: float = 0.0
                    ) -> tuple[list[tuple[float, bool]], list[tuple[float, bool]]]:
    """When the load boxes are on the cart, as ``[(time, visible), ...]``
    changes from t = 0 on, for the deck's load body and for a dropped box.

    The deck's box shows while the deck carries a mass (``base_kg``, the
    cart's own initial load, plus the schedule's non-drop events; a ramp
    shows it while the ramped mass is above 0); a dropped box (the last event,
    ``drop``) from its drop on (it waits off the walk before).
    """
    deck = [e for e in schedule if not e.drop]
    times = sorted({0.0, *(e.time for e in deck), *(e.time + e.ramp for e in deck)})

    def on(time: float) -> bool:
        return base_kg + load_mass_at(deck, time) > 1e-9

    deck_changes: list[tuple[float, bool]] = []
    for time in times:
        # a ramp is above 0 just after it starts, and until it ends when it removes
        state = on(time + 1e-6) if time > 0 else on(0.0)
        if not deck_changes or deck_changes[-1][1] != state:
            deck_changes.append((time, state))
    drops = [e for e in schedule if e.drop]
    drop_changes = [(0.0, False), (drops[0].time, True)] if drops else []
    if drop_changes and drops[0].time <= 0:
        drop_changes = [(0.0, True)]
    return deck_changes, drop_changes


def set_visibility(meshcat: Meshcat, path: str, changes: list[tuple[float, bool]],
                   t_end: float) -> None:
    """Animate ``path``'s visibility: each ``(time, visible)`` holds from its
    time on, to the run's end ``t_end`` [s] (the last frame gets a key too);
    the page shows the state at t = 0 before the animation starts."""
    if not changes:
        return
    anim = meshcat.get_mutable_recording()
    end = last_frame(t_end)
    state = changes[0][1]
    for time, visible in changes:
        if time > t_end:
            break
        anim.SetProperty(min(anim.frame(time), end) if time > 0 else 0, path, "visible",
                         bool(visible))
        state = visible
    anim.SetProperty(end, path, "visible", bool(state))
    meshcat.SetProperty(path, "visible", bool(changes[0][1]))


def add_load_visibility(meshcat: Meshcat, plant, cart, drop_box, schedule: list[LoadEvent],
                        t_end: float) -> None:
    """The load boxes appear while their load is on the cart
    (:func:`load_visibility`): the deck's load body of ``cart`` (a
    :class:`~cartpush_drake.robots.cart.CartModel`, or None) and the dropped
    box ``drop_box`` (a body, or None); ``t_end``: the run's last sample [s]."""
    if cart is None:
        return
    deck, drop = load_visibility(schedule, float(cart.config.load_mass))
    set_visibility(meshcat, body_path(plant, cart.load), deck, t_end)
    if drop_box is not None:
        set_visibility(meshcat, body_path(plant, drop_box), drop, t_end)


def scene_box(feet: np.ndarray, cart_x: np.ndarray | None = None, cart=None,
              robot_height: float = 0.60) -> tuple[np.ndarray, np.ndarray]:
    """A world box (lo, hi) [m] that holds the robot and the cart over the run.

    Args:
        feet: measured sole positions (6, K) = [p_L; p_R] [m].
        cart_x: the chassis x (K,) [m], or None (no cart).
        cart: the :class:`~cartpush_drake.robots.cart.CartModel` (its
            geometry), or None.
        robot_height: the robot's height above its soles [m] (the NAO: 0.574).
    """
    fx = np.concatenate([feet[0], feet[3]])
    fy = np.concatenate([feet[1], feet[4]])
    fz = np.concatenate([feet[2], feet[5]])
    lo = np.array([fx.min() - 0.12, fy.min() - 0.12, fz.min() - 0.02])
    hi = np.array([fx.max() + 0.12, fy.max() + 0.12, fz.max() + robot_height])
    if cart is not None and cart_x is not None and len(cart_x):
        cfg = cart.config
        front = 0.5 * max(cfg.table_size[0], cfg.wheelbase + 2 * cfg.wheel_radius)
        side = 0.5 * max(cfg.table_size[1], cfg.track + cfg.wheel_width)
        top = cfg.table_height + (cfg.load_size[2] if cfg.load_size else 0.0)
        lo[0] = min(lo[0], float(np.min(cart_x)) + cfg.handle_offset_x - 0.02)
        hi[0] = max(hi[0], float(np.max(cart_x)) + front + 0.02)
        lo[1], hi[1] = min(lo[1], -side), max(hi[1], side)
        hi[2] = max(hi[2], fz.max() + top + 0.02)
    return lo, hi


def _camera_fits(camera: np.ndarray, target: np.ndarray, corners: np.ndarray,
                 tan_v: float, tan_h: float) -> bool:
    f = target - camera
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    q = corners - camera
    depth = q @ f
    return bool(np.all(depth > 0.05) and np.all(np.abs(q @ r) <= tan_h * depth)
                and np.all(np.abs(q @ u) <= tan_v * depth))


def place_camera(meshcat: Meshcat, lo, hi, *, margin: float = 0.9) -> None:
    """Camera beside the walk, looking at the middle of the box ``lo``-``hi``
    (:func:`scene_box`) from :data:`CAMERA_DIRECTION`, as close as lets the
    whole box fill at most ``margin`` of Meshcat's default view
    (:data:`CAMERA_FOV_DEG` vertical, a window at least
    :data:`CAMERA_MIN_ASPECT` wide)."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    target = 0.5 * (lo + hi)
    d = np.asarray(CAMERA_DIRECTION, dtype=float)
    d /= np.linalg.norm(d)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    tan_v = margin * math.tan(math.radians(CAMERA_FOV_DEG) / 2)
    tan_h = tan_v * CAMERA_MIN_ASPECT
    near, far = 0.1, 50.0
    if not _camera_fits(target + far * d, target, corners, tan_v, tan_h):
        near = far  # cannot happen for a walk of sane size: take the far view
    while far - near > 1e-3:
        mid = 0.5 * (near + far)
        if _camera_fits(target + mid * d, target, corners, tan_v, tan_h):
            far = mid
        else:
            near = mid
    meshcat.SetCameraPose(target + far * d, target)


def load_panel(t: np.ndarray, mass_true: np.ndarray, mass_estimate: np.ndarray,
               scheduled_mass: np.ndarray, schedule: list[LoadEvent] | None = None, *,
               rate: float = 20.0) -> dict:
    """The text panel's data (JSON-ready) for :func:`export_html`: the
    samples (time [s], true load, estimate, scheduled mass [kg]) at about
    ``rate`` per second and at every change of the true load, and the load
    schedule ``[[time, mass_kg, "drop"|"ramp"|""], ...]``. A non-finite
    estimate is null (shown as a dash)."""
    t = np.asarray(t, dtype=float)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0 / rate
    step = max(1, int(round(1.0 / (rate * dt))))
    keep = np.zeros(len(t), dtype=bool)
    keep[::step] = True
    keep[-1:] = True
    truth = np.asarray(mass_true, dtype=float)
    keep[1:] |= truth[1:] != truth[:-1]

    def column(x) -> list:
        x = np.asarray(x, dtype=float)[keep]
        return [round(float(v), 3) if math.isfinite(v) else None for v in x]

    return {
        "t": [round(float(v), 3) for v in t[keep]],
        "mass_true": column(truth),
        "mass_estimate": column(mass_estimate),
        "scheduled_mass": column(scheduled_mass),
        "schedule": [[round(float(e.time), 3), round(float(e.mass_kg), 3),
                      "drop" if e.drop else ("ramp" if e.ramp > 0 else "")]
                     for e in (schedule or [])],
    }


#: The panel's page part: a ``<div>``, its data and the script that shows, at
#: every animation frame, the sample at the animation's time (the time of its
#: longest track). ``window.cartpushPanel.update()`` refreshes it at once and
#: returns its text.
_PANEL_TEMPLATE = """
<div id="@ID@" style="position:absolute;left:8px;top:8px;z-index:10;
  padding:6px 10px;border-radius:4px;background:rgba(255,255,255,0.85);color:#111;
  font:13px/1.4 monospace;white-space:pre;pointer-events:none"></div>
<script type="application/json" id="@ID@-data">@DATA@</script>
<script>
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("@ID@-data").textContent);
  var el = document.getElementById("@ID@");
  function animationTime() {
    var a = window.viewer && window.viewer.animator;
    if (!a || !a.actions || a.actions.length === 0) { return 0; }
    var t = 0;
    for (var i = 0; i < a.actions.length; i++) { t = Math.max(t, a.actions[i].time); }
    return t;
  }
  function sampleAt(t) {
    var lo = 0, hi = data.t.length - 1;
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (data.t[mid] <= t + 1e-9) { lo = mid; } else { hi = mid - 1; }
    }
    return lo;
  }
  function kg(x) { return (x === null || x === undefined) ? "   -   " : x.toFixed(2) + " kg"; }
  var events = data.schedule.map(function (e) {
    return e[1].toFixed(1) + " kg at " + e[0].toFixed(2) + " s" + (e[2] ? " (" + e[2] + ")" : "");
  });
  function render(t) {
    var text = "t = " + t.toFixed(2) + " s";
    if (data.t.length > 0) {
      var i = sampleAt(t);
      text += "\\nload on the cart  " + kg(data.mass_true[i]) +
              "\\nestimate          " + kg(data.mass_estimate[i]) +
              "\\nscheduled (gains) " + kg(data.scheduled_mass[i]);
    }
    text += "\\nload events: " + (events.length ? events.join(", ") : "none");
    if (el.textContent !== text) { el.textContent = text; }
    return text;
  }
  function tick() { render(animationTime()); window.requestAnimationFrame(tick); }
  window.cartpushPanel = {
    time: animationTime,
    update: function () { return render(animationTime()); }
  };
  render(0);
  window.requestAnimationFrame(tick);
})();
</script>
"""

#: Opens the page's controls (play, pause, reset, the time slider, the speed)
#: with the scene tree folded, so that the animation's controls show.
_CONTROLS_SCRIPT = """
<script>
(function () {
  "use strict";
  var gui = window.viewer && window.viewer.gui;
  if (!gui) { return; }
  gui.open();
  if (gui.__folders && gui.__folders.Scene) { gui.__folders.Scene.close(); }
})();
</script>
"""


def _panel_html(panel: dict) -> str:
    data = json.dumps(panel, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    return _PANEL_TEMPLATE.replace("@ID@", PANEL_ID).replace("@DATA@", data)


def export_html(meshcat: Meshcat, *, panel: dict | None = None, loop: bool = True,
                open_controls: bool = True) -> str:
    """Publish the recording and return the self-contained HTML page.

    Args:
        panel: :func:`load_panel`'s data: the page gets the text panel; None:
            no panel.
        loop: the animation repeats (:data:`LOOP_REPETITIONS` times) instead
            of playing once and jumping back to its start.
        open_controls: the page's controls start open (Meshcat's start closed).
    """
    if loop:
        anim = meshcat.get_mutable_recording()
        anim.set_loop_mode(MeshcatAnimation.LoopMode.kLoopRepeat)
        anim.set_repetitions(LOOP_REPETITIONS)
    meshcat.PublishRecording()
    html = meshcat.StaticHtml()
    extra = (_panel_html(panel) if panel is not None else "") + (
        _CONTROLS_SCRIPT if open_controls else "")
    if extra:
        at = html.rfind("</body>")
        if at < 0:
            raise RuntimeError("Meshcat's StaticHtml page has no </body>")
        html = html[:at] + extra + html[at:]
    return html
