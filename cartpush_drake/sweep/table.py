"""The results of a sweep on disk: one folder per run and the table of all runs.

``DIR/runs/<run_key>/`` holds what the run wrote (``metrics.json``,
``scenario.yaml``, ``versions.json``, the plots) and ``run.json``: its
``run_key``, ``overrides``, ``status``, ``error``, ``wall_time_s``. A run that
failed with ``status: error`` has ``run.json`` (and ``traceback.txt`` when the
simulation raised) but no ``metrics.json``: it is tried again by the next
invocation. ``DIR/results.parquet`` is rebuilt from every run folder.

Columns of the table, one row per run: ``run_key``, ``status`` ("ok" | "fell"
| "error"), ``error`` (one line, or null), ``wall_time_s`` (the task's time in
its worker: simulation and plots [s]), one column per override path, then the
scalar keys of ``metrics.json`` (nested mappings flattened with dots, lists as
JSON text); a metric whose name is taken by one of the columns before (e.g. the
simulation's own ``wall_time_s``, or ``model`` when ``model`` is swept) is
named ``metrics.<key>``. A column's type is bool, int64, float64 or string
(mixed values as JSON text); a run without the key has null.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from cartpush_drake.reporting.outputs import atomic_output_dir, dumps

#: The sub-folder of the runs, the table and the file of a run's sweep data.
RUNS_DIR = "runs"
TABLE = "results.parquet"
RUN_JSON = "run.json"
#: The columns every row has, first.
BASE_COLUMNS = ("run_key", "status", "error", "wall_time_s")


def flatten(obj: dict, prefix: str = "") -> dict:
    """The scalars of a metrics mapping: nested mappings flattened with dots,
    lists as JSON text, other values as they are."""
    out = {}
    for key, value in obj.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, name + "."))
        elif isinstance(value, (list, tuple)):
            out[name] = json.dumps(value)
        else:
            out[name] = value
    return out


def is_done(out_dir: Path, key: str) -> bool:
    """Whether the run ``key`` is finished in ``out_dir`` (its ``metrics.json`` exists)."""
    return (Path(out_dir) / RUNS_DIR / key / "metrics.json").is_file()


def store_run(out_dir: Path, record: dict, files: dict[str, bytes]) -> dict:
    """Writes a run's folder ``out_dir/runs/<run_key>`` atomically (replacing an
    earlier failed attempt): ``files`` (name -> content) and ``run.json``
    (``record`` without its metrics); returns ``record``."""
    info = {k: v for k, v in record.items() if k != "metrics"}
    with atomic_output_dir(Path(out_dir) / RUNS_DIR / record["run_key"]) as (tmp, _):
        for name, data in files.items():
            (tmp / name).write_bytes(data)
        (tmp / RUN_JSON).write_text(dumps(info))
    return record


def read_records(out_dir: Path) -> dict[str, dict]:
    """The records of every run folder of ``out_dir`` with a ``run.json`` or a
    ``metrics.json`` (key -> ``{run_key, status, error, wall_time_s, overrides,
    metrics}``), in folder order; unreadable folders are skipped."""
    records = {}
    runs = Path(out_dir) / RUNS_DIR
    for folder in sorted(p for p in runs.glob("*") if p.is_dir() and not p.name.startswith(".")):
        try:
            info = _read_json(folder / RUN_JSON) or {}
            metrics = _read_json(folder / "metrics.json")
        except (OSError, ValueError):
            continue
        if not info and metrics is None:
            continue
        rec = {"run_key": folder.name, "status": "ok", "error": None, "wall_time_s": None,
               "overrides": {}, **info}
        rec["run_key"] = folder.name
        rec["metrics"] = flatten(metrics) if metrics is not None else {}
        if metrics is None and rec["status"] != "error":
            rec["status"], rec["error"] = "error", rec.get("error") or "no metrics.json"
        records[folder.name] = rec
    return records


def rows_of(records: list[dict]) -> list[dict]:
    """The table rows of ``records`` (see the module docstring for the columns)."""
    taken = set(BASE_COLUMNS)
    for rec in records:
        taken.update(rec["overrides"])
    rows = []
    for rec in records:
        row = {k: rec.get(k) for k in BASE_COLUMNS}
        row.update({k: _cell(v) for k, v in rec["overrides"].items()})
        for k, v in rec["metrics"].items():
            row[f"metrics.{k}" if k in taken else k] = v
        rows.append(row)
    return rows


def write_table(rows: list[dict], path: Path) -> Path:
    """Writes ``rows`` as a parquet table at ``path``, atomically (a temporary
    file beside it, then ``os.replace``); returns ``path``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    columns: dict[str, list] = {}
    for row in rows:
        for k in row:
            columns.setdefault(k, [])
    data = {k: _column([row.get(k) for row in rows]) for k in columns}
    table = pa.table({k: pa.array(v, type=t) for k, (v, t) in data.items()}) if rows else \
        pa.table({k: pa.array([], type=pa.string()) for k in BASE_COLUMNS})
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        pq.write_table(table, tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def read_table(path: Path) -> list[dict]:
    """The rows of a parquet table written by :func:`write_table`."""
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pylist()


def _column(values: list):
    """``(values, arrow type)``: bool, int64, float64, or string (others as JSON)."""
    import pyarrow as pa

    present = [v for v in values if v is not None]
    if all(isinstance(v, bool) for v in present) and present:
        return values, pa.bool_()
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return values, pa.int64()
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return [None if v is None else float(v) for v in values], pa.float64()
    if all(isinstance(v, str) for v in present):
        return values, pa.string()
    return [v if v is None or isinstance(v, str) else json.dumps(v) for v in values], pa.string()


def _cell(value):
    """An override value as a table cell: scalars as they are, others as JSON text."""
    return json.dumps(value) if isinstance(value, (list, tuple, dict)) else value


def _read_json(path: Path):
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else None
