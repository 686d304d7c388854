"""What runs in a Dask worker process: one run of a sweep, and the local
cluster's worker plugin.

:func:`run_task` never raises for a run that fails: the simulation's exception
is returned as data. Imported by the workers (and by the client only when it
submits), so it may import Dask at module level.
"""

from __future__ import annotations

import signal
import tempfile
import threading
import time
import traceback
from pathlib import Path

from distributed.diagnostics.plugin import WorkerPlugin

from cartpush_drake.scenario import Scenario


class IgnoreSigint(WorkerPlugin):
    """Makes the worker processes of a *local* cluster ignore SIGINT: Ctrl-C in a
    terminal reaches the whole process group, and only the client should stop
    (it then closes the cluster) rather than every worker printing a traceback."""

    name = "cartpush-ignore-sigint"

    def setup(self, worker):
        """Installs the SIG_IGN handler (the worker's event loop runs in the
        process's main thread, where handlers can be set)."""
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_task(scenario: Scenario, record: bool, plots: bool, simulate_fn=None) -> dict:
    """One run: ``{status, error, wall_time_s, files}``.

    ``status`` is "ok", "fell" (``metrics["fell"]``; ``error`` says when) or
    "error" (the exception as one line in ``error``, its traceback in
    ``files["traceback.txt"]``). ``files`` maps file names of the run's folder
    to their content: ``scenario.yaml``, ``versions.json``, ``metrics.json``,
    the PNG plots (``plots``), ``recording.html`` (``record``, multibody).
    ``wall_time_s`` is the task's time in the worker [s].
    """
    from pydrake.common.yaml import yaml_dump_typed

    from cartpush_drake.reporting.outputs import as_run, dumps, versions
    from cartpush_drake.yaml_schema import resolve_annotations

    t0 = time.perf_counter()
    files: dict[str, bytes] = {}
    try:
        resolve_annotations(Scenario)  # a fresh worker process: for yaml_dump_typed
        files["scenario.yaml"] = yaml_dump_typed(as_run(scenario)).encode("utf-8")
        files["versions.json"] = dumps(versions()).encode("utf-8")
        if simulate_fn is None:
            from cartpush_drake.simulation import simulate as simulate_fn
        result = simulate_fn(scenario, record=record)
        m = result.metrics
        if plots:
            from cartpush_drake.reporting import plotting

            with tempfile.TemporaryDirectory(prefix="cartpush-sweep-") as tmp:
                for p in plotting.plot_run(result, Path(tmp)):
                    files[p.name] = p.read_bytes()
        if result.recording_html is not None:
            files["recording.html"] = result.recording_html.encode("utf-8")
        files["metrics.json"] = dumps(m).encode("utf-8")
        fell = bool(m.get("fell"))
        t_fall = m.get("fall_time_s")
        error = (f"fell at {t_fall:.2f} s" if t_fall is not None else "fell") if fell else None
        status = "fell" if fell else "ok"
    except Exception as e:
        files.pop("metrics.json", None)
        files["traceback.txt"] = traceback.format_exc().encode("utf-8")
        status = "error"
        error = f"{type(e).__name__}: {' '.join(str(e).split())}".rstrip(": ")
    return {"status": status, "error": error, "files": files,
            "wall_time_s": time.perf_counter() - t0}
