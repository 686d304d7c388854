"""Running a sweep's scenarios on Dask distributed: one :func:`simulate` per task.

The client process plans the runs (skipping those whose ``metrics.json``
exists), submits one task per run (``pure=False``, ``retries``), writes each
run's folder as its result arrives and rebuilds ``results.parquet``. A task
never raises for a run that fails: the simulation's exception is returned as
data (``status: error``); a fall is ``status: fell``. A worker process that dies
makes the scheduler run its tasks again, up to ``allowed-failures`` times, then
the run is a row with ``status: error`` (KilledWorker). The workers only need
the package (no shared file system): the files of a run travel back in its
result and the client writes them.
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import logging
import os
import sys
import time
from pathlib import Path

from cartpush_drake.scenario import Scenario
from cartpush_drake.sweep.spec import Sweep, SweepError, run_key
from cartpush_drake.sweep.table import (
    TABLE,
    is_done,
    read_records,
    rows_of,
    store_run,
    write_table,
)

log = logging.getLogger("cartpush_drake")

#: The files that mark a folder as a sweep's output folder.
SWEEP_FILE = "sweep.yaml"
SWEEP_MARKER = ".cartpush-drake-sweep"
#: How long a connection to ``scheduler`` may take [s].
CONNECT_TIMEOUT_S = 10.0
#: ``results.parquet`` is also rewritten this often during a sweep [s].
TABLE_EVERY_S = 60.0


@dc.dataclass
class SweepResult:
    """What :func:`run_scenarios` or :func:`run_sweep` did.

    Args:
        rows: one row per scenario given, in their order (the columns of
            :mod:`cartpush_drake.sweep.table`); runs finished before are read
            from their folders.
        table: the ``results.parquet`` written (every run of the folder).
        executed: runs simulated by this call.
        skipped: runs already finished in the folder (not run again).
    """

    rows: list[dict]
    table: Path | None
    executed: int
    skipped: int

    def count(self, status: str) -> int:
        """How many rows have ``status`` ("ok", "fell", "error")."""
        return sum(r["status"] == status for r in self.rows)


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM through the CLI) during a sweep; the finished runs and
    ``results.parquet`` are on disk. ``detail`` is one line saying so."""

    def __init__(self, detail: str):
        super().__init__(detail)
        self.detail = detail


def default_workers() -> int:
    """The cores this process may use (``sched_getaffinity``, else ``cpu_count``)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def sweep_client(workers: int | None = None, scheduler: str | None = None, *,
                 retries: int = 2):
    """Yields a Dask ``Client`` for :func:`run_scenarios`, closed on exit.

    Args:
        workers: size of the local cluster (default :func:`default_workers`):
            a ``LocalCluster`` of single-threaded worker processes, its
            dashboard on a free port.
        scheduler: the address of a running scheduler (``tcp://HOST:8786``) to
            connect to instead; its own ``allowed-failures`` applies.
        retries: a local cluster's ``distributed.scheduler.allowed-failures``
            (how many worker deaths a run survives).

    Raises:
        SweepError: both given, ``workers < 1``, or no scheduler at ``scheduler``.
    """
    import dask
    from dask.distributed import Client, LocalCluster

    if workers is not None and scheduler:
        raise SweepError("give the number of local workers or a scheduler address, not both")
    if workers is not None and workers < 1:
        raise SweepError(f"workers must be >= 1, got {workers}")
    dask_log = logging.getLogger("distributed")
    level = dask_log.level
    dask_log.setLevel(logging.CRITICAL)  # worker deaths are reported as rows instead
    cluster = None
    try:
        if scheduler:
            try:
                client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
            except Exception as e:  # OSError, TimeoutError, ValueError (bad address)
                raise SweepError(f"scheduler {scheduler}: cannot connect "
                                 f"({' '.join(str(e).split()) or type(e).__name__})") from None
        else:
            with dask.config.set({"distributed.scheduler.allowed-failures": retries}):
                cluster = LocalCluster(n_workers=workers or default_workers(),
                                       threads_per_worker=1, processes=True,
                                       dashboard_address=":0", silence_logs=logging.CRITICAL)
            client = Client(cluster)
            from cartpush_drake.sweep.worker import IgnoreSigint

            client.register_plugin(IgnoreSigint())
        try:
            if "dashboard" in client.scheduler_info().get("services", {}):
                log.info(f"dask dashboard: {client.dashboard_link}")
            yield client
        finally:
            with contextlib.suppress(Exception):
                client.close(timeout=5)
    finally:
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=10)
        dask_log.setLevel(level)


def check_sweep_dir(out_dir: str | Path, *, force: bool = False) -> Path:
    """Checks that ``out_dir`` can receive a sweep: absent, empty, a sweep's
    output folder (it holds ``sweep.yaml``; it is continued, not replaced), or
    ``force`` (write into it, keeping what is there); its parent is created.

    Raises:
        SweepError: one line naming the folder.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise SweepError(f"--out {out}: exists and is not a folder")
    is_sweep = (out / SWEEP_FILE).is_file() or (out / SWEEP_MARKER).is_file()
    if out.is_dir() and any(out.iterdir()) and not is_sweep and not force:
        raise SweepError(f"--out {out}: exists and is not a sweep output folder (no "
                         f"{SWEEP_FILE}); choose another or pass --force to write into it")
    parent = out.resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise SweepError(f"--out {out}: cannot create {parent} ({e.strerror})") from None
    if not os.access(parent, os.W_OK):
        raise SweepError(f"--out {out}: {parent} is not writable")
    return out


def run_scenarios(items: list[tuple[dict, Scenario]], out_dir: str | Path, *, client,
                  record: bool = False, plots: bool = True, retries: int = 2,
                  progress: bool = True, simulate_fn=None, keys: list[str] | None = None
                  ) -> SweepResult:
    """Runs ``(overrides, scenario)`` pairs on ``client`` into ``out_dir``.

    Runs already finished in ``out_dir`` (same run key) are not run again; two
    equal scenarios are run once. Each finished run is written as it arrives;
    ``results.parquet`` is rebuilt from every run of the folder at the end (and
    every :data:`TABLE_EVERY_S`, and on an interruption). Reuse one client of
    :func:`sweep_client` over several calls (e.g. a bisection).

    Args:
        items: the runs, e.g. :meth:`Sweep.scenarios`.
        out_dir: the sweep's folder (created).
        client: a Dask ``Client``.
        record: multibody: keep the Meshcat recording of each run.
        plots: write each run's PNG plots.
        retries: Dask's retries of a task that raised outside the simulation.
        progress: a tqdm bar on stderr (runs done, failed, ETA).
        simulate_fn: what a task runs, ``fn(scenario, record=...) -> RunResult``
            (default :func:`cartpush_drake.simulation.simulate`); picklable.
        keys: the :func:`run_key` of each item when known (e.g.
            :meth:`Sweep.run_keys`); computed otherwise.

    Raises:
        SweepInterrupted: on KeyboardInterrupt, after writing the table.
    """
    from tqdm import tqdm

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    keys = list(keys) if keys is not None else [run_key(s) for _, s in items]
    planned: dict[str, tuple[dict, Scenario]] = {}
    for key, item in zip(keys, items, strict=True):
        planned.setdefault(key, item)
    todo = [k for k in planned if not is_done(out, k)]
    records = read_records(out)
    if todo and client is None:
        raise ValueError("run_scenarios: runs to do and no client")
    from cartpush_drake.sweep.worker import run_task

    log.info(f"sweep: {len(planned)} runs, {len(planned) - len(todo)} finished before, "
             f"{len(todo)} to run")
    if todo and not client.scheduler_info().get("workers"):
        log.info("sweep: the scheduler has no workers yet; the runs wait for them")
    bar = tqdm(total=len(todo), desc="sweep", unit="run", file=sys.stderr,
               disable=not progress or not todo, dynamic_ncols=True)
    bar.set_postfix(failed=0, refresh=False)
    failed, finished, last_write = 0, 0, time.monotonic()
    futures: dict = {}
    tag = os.urandom(4).hex()  # task keys unique on a shared scheduler
    try:
        for k in todo:
            futures[client.submit(run_task, planned[k][1], record, plots, simulate_fn,
                                  retries=retries, pure=False,
                                  key=f"cartpush-run-{k}-{tag}")] = k
        for fut in _as_completed(list(futures)):
            key = futures.pop(fut)
            outcome = _outcome(fut)
            overrides, scenario = planned[key]
            records[key] = store_run(out, _record(key, overrides, outcome), outcome["files"]
                                     or _scenario_files(scenario))
            finished += 1
            failed += outcome["status"] != "ok"
            bar.set_postfix(failed=failed, refresh=False)
            bar.update(1)
            if time.monotonic() - last_write > TABLE_EVERY_S:
                _write(out, records, keys)
                last_write = time.monotonic()
    except KeyboardInterrupt:
        with contextlib.suppress(Exception):
            client.cancel(list(futures), force=True)
        bar.close()
        table = _write(out, records, keys)
        raise SweepInterrupted(
            f"{finished} of {len(todo)} runs finished and kept in {out} ({table.name} has "
            f"{len(records)} runs); run the same sweep again to continue") from None
    finally:
        bar.close()
    table = _write(out, records, keys)
    by_key = dict(zip(records, rows_of(list(records.values())), strict=True))
    return SweepResult(rows=[dict(by_key[k]) for k in keys], table=table,
                       executed=len(todo), skipped=len(planned) - len(todo))


def run_sweep(sweep: Sweep, out_dir: str | Path, *, workers: int | None = None,
              scheduler: str | None = None, progress: bool = True, force: bool = False,
              client=None, simulate_fn=None) -> SweepResult:
    """Runs a sweep into ``out_dir``: checks the folder (:func:`check_sweep_dir`),
    writes ``sweep.yaml`` (the sweep as resolved), runs the missing runs on a
    local cluster of ``workers``, on ``scheduler``, or on ``client``, and writes
    ``results.parquet``.

    Raises:
        SweepError: an invalid sweep or folder (before anything is written).
        SweepInterrupted: on KeyboardInterrupt (the finished runs are kept).
    """
    items = sweep.scenarios()
    out = check_sweep_dir(out_dir, force=force)
    keys = sweep.run_keys()
    nothing_to_do = all(is_done(out, k) for k in keys)
    own = (contextlib.nullcontext(client) if client is not None or nothing_to_do
           else sweep_client(workers, scheduler, retries=sweep.retries))
    with own as c:  # connected (or the cluster started) before anything is written
        out.mkdir(parents=True, exist_ok=True)
        (out / SWEEP_MARKER).write_text("a sweep of cartpush-drake: continued, never "
                                        "replaced, by the next sweep into this folder\n")
        tmp = out / f".{SWEEP_FILE}.{os.getpid()}.tmp"
        tmp.write_text(sweep.to_yaml(), encoding="utf-8")
        os.replace(tmp, out / SWEEP_FILE)
        return run_scenarios(items, out, client=c, record=sweep.record, plots=sweep.plots,
                             retries=sweep.retries, progress=progress, simulate_fn=simulate_fn,
                             keys=keys)


def _as_completed(futures: list):
    """The futures as they finish (none: no Dask import)."""
    if not futures:
        return iter(())
    from dask.distributed import as_completed

    return as_completed(futures)


def _write(out: Path, records: dict, keys: list[str]) -> Path:
    """``results.parquet`` of every record, the current keys first."""
    order = list(dict.fromkeys([k for k in keys if k in records] + list(records)))
    return write_table(rows_of([records[k] for k in order]), out / TABLE)


def _outcome(fut) -> dict:
    """The result of a finished future, or the error of a failed one, as data."""
    if fut.status == "finished":
        return fut.result()
    try:
        exc = fut.exception()
    except BaseException as e:  # cancelled
        exc = e
    from distributed import KilledWorker

    if isinstance(exc, KilledWorker):
        msg = "KilledWorker: the worker process running it died (retries exhausted)"
    else:
        msg = f"{type(exc).__name__}: {' '.join(str(exc).split())}".rstrip(": ")
    return {"status": "error", "error": msg, "wall_time_s": None, "files": {}}


def _record(key: str, overrides: dict, outcome: dict) -> dict:
    import json

    from cartpush_drake.sweep.table import flatten

    metrics = outcome["files"].get("metrics.json")
    return {"run_key": key, "status": outcome["status"], "error": outcome["error"],
            "wall_time_s": outcome["wall_time_s"], "overrides": overrides,
            "metrics": flatten(json.loads(metrics)) if metrics else {}}


def _scenario_files(scenario: Scenario) -> dict[str, bytes]:
    from pydrake.common.yaml import yaml_dump_typed

    from cartpush_drake.reporting.outputs import as_run

    return {"scenario.yaml": yaml_dump_typed(as_run(scenario)).encode("utf-8")}
