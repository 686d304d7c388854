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


@contextlib.contextmanager
def atomic_output_dir(out_dir: str | Path):
    """Yields ``(tmp, written)``: a temporary folder beside ``out_dir`` to write
    into, and a list that receives the final paths. On success the files are
    moved into ``out_dir`` (created if needed); on an exception nothing is, so
    an interrupted run never leaves half-written outputs."""
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    written: list[Path] = []
    try:
        yield tmp, written
        out_dir.mkdir(parents=True, exist_ok=True)
        for f in sorted(tmp.iterdir()):
            dest = out_dir / f.name
            os.replace(f, dest)
            written.append(dest)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def write_run(result, out_dir: str | Path) -> list[Path]:
    """Writes a run's ``metrics.json``, its plots and (multibody, recorded)
    ``recording.html`` into ``out_dir``, atomically."""
    from cartpush_drake import plotting

    with atomic_output_dir(out_dir) as (tmp, written):
        (tmp / "metrics.json").write_text(dumps(result.metrics))
        plotting.plot_run(result, tmp)
        if result.recording_html is not None:
            (tmp / "recording.html").write_text(result.recording_html)
    return written
