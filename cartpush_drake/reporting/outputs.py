"""Writing results: JSON that is always valid, and output folders written atomically."""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np


def json_safe(obj):
    """``obj`` with NaN/inf as None, numpy scalars and arrays as Python values,
    tuples as lists and keys as strings (recursively), so ``json.dumps``
    writes valid JSON."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def dumps(obj) -> str:
    """``obj`` as indented, valid JSON text (see :func:`json_safe`), newline-terminated."""
    return json.dumps(json_safe(obj), indent=2, allow_nan=False) + "\n"


#: The file that marks a folder as written by cartpush-drake (safe to replace).
MARKER = ".cartpush-drake"


def check_output_dir(out_dir: str | Path, *, force: bool = False, option: str = "--out"
                     ) -> Path:
    """Checks, before a run, that ``out_dir`` can receive its outputs.

    An existing folder is replaced as a whole after the run, so it must be
    empty or an output folder of cartpush-drake (it holds :data:`MARKER`), or
    ``force`` must be given; its parent is created.

    Raises:
        ValueError: a one-line message naming ``option``.
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"{option} {out_dir}: exists and is not a folder")
    if (out_dir.is_dir() and any(out_dir.iterdir()) and not (out_dir / MARKER).exists()
            and not force):
        raise ValueError(f"{option} {out_dir}: exists and is not an output folder of "
                         "cartpush-drake; choose another or pass --force to replace it")
    try:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"{option} {out_dir}: cannot create {out_dir.parent} "
                         f"({e.strerror})") from None
    if not os.access(out_dir.parent, os.W_OK):
        raise ValueError(f"{option} {out_dir}: {out_dir.parent} is not writable")
    return out_dir


@contextlib.contextmanager
def atomic_output_dir(out_dir: str | Path):
    """Yields ``(tmp, written)``: a temporary folder beside ``out_dir`` to write
    into, and a list that receives the final paths. On success ``out_dir`` is
    replaced as a whole by it (no stale file of an earlier run stays); on an
    exception nothing is touched, so an interrupted run never leaves
    half-written outputs."""
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    written: list[Path] = []
    try:
        yield tmp, written
        (tmp / MARKER).write_text("written by cartpush-drake; the folder is replaced "
                                  "as a whole by the next run into it\n")
        old = None
        if out_dir.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old.", dir=out_dir.parent))
            os.replace(out_dir, old / "previous")
        os.replace(tmp, out_dir)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        written.extend(sorted(p for p in out_dir.iterdir() if p.name != MARKER))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def versions() -> dict:
    """The versions a run was made with (package, drake, numpy, Python)."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    def v(name):
        try:
            return version(name)
        except PackageNotFoundError:
            return None

    from cartpush_drake import __version__

    return {"cartpush_drake": __version__, "drake": v("drake"), "numpy": v("numpy"),
            "python": platform.python_version()}


def as_run(scenario):
    """``scenario`` as it ran: the loads at or after the end of the run (a run
    cut short by ``--duration``) left out, so that the written scenario.yaml
    loads again (a scenario file with a load after its end is an error)."""
    import dataclasses as dc

    late = [e for e in scenario.load.schedule() if e.time >= scenario.duration]
    if not late:
        return scenario
    load = scenario.load
    if load.events:
        load = dc.replace(load, events=[e for e in load.events if e.time < scenario.duration])
    else:
        load = dc.replace(load, mass_kg=0.0)
    return dc.replace(scenario, load=load)


def write_run(result, out_dir: str | Path) -> list[Path]:
    """Writes a run's ``metrics.json``, its plots, the resolved scenario
    (``scenario.yaml``: every default filled in, loadable again; see
    :func:`as_run`), the versions
    (``versions.json``) and (multibody, recorded) ``recording.html`` into
    ``out_dir``, atomically."""
    from pydrake.common.yaml import yaml_dump_typed

    from cartpush_drake.reporting import plotting

    with atomic_output_dir(out_dir) as (tmp, written):
        (tmp / "metrics.json").write_text(dumps(result.metrics))
        (tmp / "scenario.yaml").write_text(yaml_dump_typed(as_run(result.scenario)))
        (tmp / "versions.json").write_text(dumps(versions()))
        plotting.plot_run(result, tmp)
        if result.recording_html is not None:
            (tmp / "recording.html").write_text(result.recording_html)
    return written
