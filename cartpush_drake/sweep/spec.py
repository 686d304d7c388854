"""The sweep file: a base scenario and its axes of overrides, typed and validated.

An override sets one field of the :class:`~cartpush_drake.scenario.Scenario`
tree by its dotted path (``load.mass_kg``, ``floor.slope_deg``, ``random_seed``;
a path to a sub-config such as ``load`` takes a mapping, merged into the base's;
a list field such as ``multibody.shove_force`` is replaced as a whole). The
values are checked against the field's type (the messages of the scenario
files), the overridden scenario is read with Drake's ``yaml_load_typed`` on top
of the base (``defaults=``) and must pass :meth:`Scenario.validate`. Every
failure is a :class:`SweepError` of one line naming the file and the run.
"""

from __future__ import annotations

import dataclasses as dc
import difflib
import functools
import hashlib
import itertools
import math
from pathlib import Path

from cartpush_drake.scenario import (
    Scenario,
    ScenarioError,
    derived_key_error,
    load_scenario,
    resolve_robot,
    scenario_path,
)
from cartpush_drake.yaml_schema import (
    load_typed,
    read_text_file,
    resolve_annotations,
    type_error,
    unknown_key,
    yaml_tree,
)

#: Most runs a sweep may have without ``allow_long`` (a typo in a grid must not
#: start a sweep of months).
MAX_RUNS = 10_000


class SweepError(ScenarioError):
    """A sweep file that cannot be loaded or run; its message is one line (the
    CLI turns it into exit status 2, as a :class:`ScenarioError`)."""


@dc.dataclass
class Sweep:
    """A sweep: runs of one base scenario, each with its overrides.

    The runs are the cartesian product of ``grid`` (the last axis varies
    fastest), then the explicit ``runs``; with neither, the base alone. Every
    run gets ``overrides`` (and ``duration``) first, then its grid point or its
    entry of ``runs``, the later value winning.

    Args:
        base: the base scenario: the name of a bundled one (``fig8_experiment``,
            ``events/two_loads``) or a YAML path (relative to the sweep file's
            folder, else to the working directory). Required.
        description: one line for humans.
        duration: simulated time of every run [s] (None: the base's); the same
            as ``overrides: {duration: ...}``.
        overrides: ``{dotted path: value}`` applied to every run.
        grid: ``{dotted path: [values]}``: one run per combination.
        runs: a list of ``{dotted path: value}``, one run each, after the grid's.
        record: multibody: write each run's Meshcat ``recording.html`` (large).
        plots: write each run's PNG plots (about 1 s per run).
        retries: how often a run whose worker process died (or whose task
            failed outside the simulation) is tried again [-]; on a local
            cluster also Dask's ``distributed.scheduler.allowed-failures``.
        allow_long: allow runs over 600 s or 100 load events, and more than
            :data:`MAX_RUNS` runs.
        source: the file it was read from (set by :func:`load_sweep`, not a key).
        base_dir: the folder relative paths are resolved against (idem).
    """

    base: str = ""
    description: str = ""
    duration: float | None = None  # [s]
    overrides: dict = dc.field(default_factory=dict)
    grid: dict = dc.field(default_factory=dict)
    runs: list = dc.field(default_factory=list)
    record: bool = False
    plots: bool = True
    retries: int = 2
    allow_long: bool = False
    source: str = "<string>"
    base_dir: str = ""

    def base_path(self) -> Path:
        """The base scenario's file (see ``base``).

        Raises:
            SweepError: no such file nor bundled scenario.
        """
        if not self.base:
            raise SweepError(f"{self.source}: base: the base scenario is missing (a bundled "
                             "name such as fig8_experiment, or a YAML path)")
        local = Path(self.base_dir or ".") / self.base
        if not Path(self.base).is_absolute() and local.is_file():
            return local.resolve()
        try:
            return scenario_path(self.base).resolve()
        except ScenarioError as e:
            raise SweepError(f"{self.source}: base: {e}") from None

    def points(self) -> list[dict]:
        """The overrides of every run, ``{dotted path: value}`` in file order (the
        common ones first), before any scenario is built."""
        common = dict(self.overrides)
        if self.duration is not None:
            common["duration"] = self.duration
        keys = list(self.grid)
        grid = ([dict(zip(keys, combo, strict=True))
                 for combo in itertools.product(*(self.grid[k] for k in keys))]
                if keys else [])
        points = [{**common, **g} for g in grid] + [{**common, **r} for r in self.runs]
        return points or [common]

    def scenarios(self) -> list[tuple[dict, Scenario]]:
        """``(overrides, scenario)`` of every run, each scenario validated.

        Raises:
            SweepError: a missing base, a value that makes a scenario invalid.
        """
        state = repr((self.base, self.base_dir, self.duration, self.overrides, self.grid,
                      self.runs, self.allow_long))
        cached = getattr(self, "_scenarios", None)
        if cached is not None and cached[0] == state:  # built once per content
            return cached[1]
        try:
            base = load_scenario(self.base_path(), allow_long=self.allow_long)
        except SweepError:
            raise
        except ScenarioError as e:
            raise SweepError(f"{self.source}: base: {e}") from None
        out = []
        for i, point in enumerate(self.points()):
            try:
                out.append((point, apply_overrides(base, point, allow_long=self.allow_long,
                                                   base_dir=self.base_dir or None)))
            except ScenarioError as e:
                raise SweepError(f"{self.source}: run {i} ({_describe(point)}): {e}") from None
        self._scenarios = (state, out)
        return out

    def run_keys(self) -> list[str]:
        """The :func:`run_key` of every run of :meth:`scenarios` (computed once;
        about 7 ms each)."""
        items = self.scenarios()
        cached = getattr(self, "_keys", None)
        if cached is None or cached[0] is not items:
            cached = (items, [run_key(s) for _, s in items])
            self._keys = cached
        return cached[1]

    def to_yaml(self) -> str:
        """The sweep as resolved (the base as an absolute path), loadable again by
        :func:`parse_sweep` into the same runs."""
        import yaml

        data = {"base": str(self.base_path()), "description": self.description,
                "duration": self.duration, "overrides": self.overrides, "grid": self.grid,
                "runs": self.runs, "record": self.record, "plots": self.plots,
                "retries": self.retries, "allow_long": self.allow_long}
        head = (f"# cartpush-drake sweep, as resolved from {self.source} "
                f"({len(self.points())} runs)\n")
        return head + yaml.safe_dump(data, sort_keys=False, default_flow_style=None)


#: The keys of a sweep file.
FILE_KEYS = ("base", "description", "duration", "overrides", "grid", "runs", "record",
             "plots", "retries", "allow_long")


@functools.cache
def override_paths() -> tuple[str, ...]:
    """Every dotted path of the scenario tree an override may set."""
    resolve_annotations(Scenario)

    def walk(cls, prefix):
        fields = dc.fields(cls) if dc.is_dataclass(cls) else cls.__fields__  # a Drake struct
        for f in fields:
            yield prefix + f.name
            if dc.is_dataclass(f.type) or hasattr(f.type, "__fields__"):
                yield from walk(f.type, prefix + f.name + ".")

    return tuple(walk(Scenario, ""))


def check_override(path: str, value, where: str = "") -> None:
    """Raise :class:`SweepError` when ``path`` is not a field of the scenario tree
    (with the closest path) or ``value`` does not fit its type."""
    paths = override_paths()
    if not isinstance(path, str) or path not in paths:
        close = difflib.get_close_matches(str(path), list(paths), n=1, cutoff=0.6)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise SweepError(f"{where}unknown override path '{path}'{hint}")
    nested = _nest({path: value})
    msg = unknown_key(nested, Scenario) or type_error(nested, Scenario)
    if msg:
        raise SweepError(f"{where}{msg}")


def apply_overrides(base: Scenario, overrides: dict, *, allow_long: bool = False,
                    base_dir: str | Path | None = None) -> Scenario:
    """A copy of ``base`` with ``overrides`` (``{dotted path: value}``, later
    winning), read by ``yaml_load_typed`` on top of it, then validated; relative
    ``estimator.calibration_file`` / ``robot.mu_file`` values are relative to ``base_dir``.

    Raises:
        SweepError: an unknown path, a wrong type, an invalid scenario.
    """
    import yaml
    from pydrake.common.yaml import yaml_load_typed

    for path, value in overrides.items():
        check_override(path, value)
    try:
        scenario = yaml_load_typed(schema=Scenario, defaults=base,
                                   data=yaml.safe_dump(_nest(overrides)))
    except Exception as e:  # yaml_load_typed: RuntimeError / ValueError
        raise SweepError(" ".join(str(e).split()) or type(e).__name__) from None
    if base_dir is not None:
        for obj, attr, path in ((scenario.estimator, "calibration_file",
                                 "estimator.calibration_file"),
                                (scenario.robot, "mu_file", "robot.mu_file")):
            value = getattr(obj, attr)
            if path in overrides and value and not Path(value).is_absolute():
                setattr(obj, attr, str((Path(base_dir) / value).resolve()))
    try:
        scenario = resolve_robot(scenario)
        if msg := derived_key_error(_nest(overrides), scenario):
            raise ScenarioError(msg)
        scenario.validate(allow_long=allow_long)
    except ScenarioError as e:
        raise SweepError(str(e)) from None
    return scenario


def run_key(scenario: Scenario) -> str:
    """The key of a run: the first 16 hex digits of the SHA-256 of the resolved
    scenario's ``yaml_dump_typed`` text (the same scenario, the same key)."""
    from pydrake.common.yaml import yaml_dump_typed

    resolve_annotations(Scenario)
    return hashlib.sha256(yaml_dump_typed(scenario).encode("utf-8")).hexdigest()[:16]


def load_sweep(path: str | Path) -> Sweep:
    """Load and check a sweep file (its base, the override paths and their types;
    the scenarios themselves are validated by :meth:`Sweep.scenarios`).

    Raises:
        SweepError: missing file, bad YAML, an unknown key or path, a wrong type.
    """
    path = Path(path)
    text = read_text_file(path, SweepError, "sweep file ")
    return parse_sweep(text, source=str(path), base_dir=path.parent)


def parse_sweep(text: str, source: str = "<string>", base_dir: str | Path | None = None
                ) -> Sweep:
    """Parse sweep YAML text (see :func:`load_sweep`)."""

    data = yaml_tree(text, source, SweepError)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise SweepError(f"{source}: a sweep file is a mapping (base:, grid:, runs: ...)")
    for key in data:
        if key not in FILE_KEYS:
            close = difflib.get_close_matches(str(key), FILE_KEYS, n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"one of: {', '.join(FILE_KEYS)}"
            raise SweepError(f"{source}: unknown key '{key}' ({hint})")
    axes = ("duration", "overrides", "grid", "runs")
    settings = {k: v for k, v in data.items() if k not in axes}
    sweep = load_typed(Sweep, settings, source, SweepError)
    sweep.source, sweep.base_dir = source, str(base_dir or "")
    sweep.base_path()  # a missing base fails here, before any run
    if sweep.retries < 0:
        raise SweepError(f"{source}: retries must be >= 0, got {sweep.retries}")
    if data.get("duration") is not None:
        check_override("duration", data["duration"], f"{source}: ")
        sweep.duration = float(data["duration"])
    sweep.overrides = _mapping(data.get("overrides"), f"{source}: overrides")
    sweep.grid = _mapping(data.get("grid"), f"{source}: grid")
    for path, values in sweep.grid.items():
        if not isinstance(values, list) or not values:
            raise SweepError(f"{source}: grid: {path}: expected a non-empty list of values, "
                             f"got {values!r}")
        for value in values:
            check_override(path, value, f"{source}: grid: ")
    runs = data.get("runs") or []
    if not isinstance(runs, list):
        raise SweepError(f"{source}: runs: expected a list of overrides, got {runs!r}")
    sweep.runs = [_mapping(r, f"{source}: runs[{i}]") for i, r in enumerate(runs)]
    for where, overrides in ([(f"{source}: overrides: ", sweep.overrides)]
                             + [(f"{source}: runs[{i}]: ", r) for i, r in enumerate(sweep.runs)]):
        for path, value in overrides.items():
            check_override(path, value, where)
    n = math.prod(len(v) for v in sweep.grid.values()) if sweep.grid else 0
    if n + len(sweep.runs) > MAX_RUNS and not sweep.allow_long:
        raise SweepError(f"{source}: {n + len(sweep.runs)} runs is over {MAX_RUNS}; set "
                         "allow_long: true if you mean it")
    return sweep


def _mapping(value, where: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise SweepError(f"{where}: expected a mapping of dotted paths to values, got {value!r}")
    return dict(value)


def _nest(overrides: dict) -> dict:
    """``{"a.b": 1, "a.c": 2}`` -> ``{"a": {"b": 1, "c": 2}}`` (mappings merged)."""
    out: dict = {}
    for path, value in overrides.items():
        *parents, leaf = str(path).split(".")
        node = out
        for p in parents:
            if not isinstance(node.get(p), dict):
                node[p] = {}
            node = node[p]
        if isinstance(value, dict) and isinstance(node.get(leaf), dict):
            node[leaf] = _merge(node[leaf], value)
        else:
            node[leaf] = value
    return out


def _merge(a: dict, b: dict) -> dict:
    out = dict(a)
    for k, v in b.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _describe(point: dict, width: int = 80) -> str:
    text = ", ".join(f"{k}={v}" for k, v in point.items()) or "the base"
    return text if len(text) <= width else text[:width - 3] + "..."
