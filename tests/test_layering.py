"""The package's layering and cohesion: the import-linter contracts of
pyproject.toml hold, no module imports itself through a cycle, every module
belongs to a declared layer, and no small module is a satellite of one other.

Module boundaries follow domains (evaluation, reporting, the systems, the
robot models, ...), not a line count: a long module that is one domain is
fine, and a short module that only one other module uses belongs in it."""

import subprocess
import sys
from pathlib import Path

import grimp

import cartpush_drake

PACKAGE = Path(cartpush_drake.__file__).parent
PYPROJECT = PACKAGE.parent / "pyproject.toml"
#: A module shorter than this (lines) is small (see SATELLITES).
SMALL_MODULE_LINES = 100
#: Small modules used by exactly one other module that stay modules of their
#: own, with the reason (each is its own domain, not a piece of its user).
SATELLITES: dict[str, str] = {
    "cartpush_drake.diagrams.reduced": "the reduced plant's diagram factory, one factory per "
                                       "plant beside the multibody one; make_diagram dispatches",
    "cartpush_drake.diagrams.picture": "Graphviz rendering of a diagram (the CLI's picture "
                                       "command), no part of building one",
    "cartpush_drake.studies.show_models": "one study per module; the CLI dispatches",
    "cartpush_drake.studies.route_planning": "one study per module (`plan`); the CLI dispatches",
    "cartpush_drake.sweep.worker": "what a Dask worker process imports, kept apart from the "
                                   "client-side engine",
}


def _layer_names() -> list[str]:
    """The modules and packages named in the layers contract of pyproject.toml."""
    import tomllib

    contracts = tomllib.loads(PYPROJECT.read_text())["tool"]["importlinter"]["contracts"]
    (layers,) = [c["layers"] for c in contracts if c["type"] == "layers"]
    return [name.strip() for layer in layers for name in layer.split("|")]


def _source(module: str) -> Path:
    """The file of ``module`` (a package's ``__init__.py``)."""
    path = PACKAGE.joinpath(*module.split(".")[1:])
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


def test_import_linter_contracts_hold():
    """`lint-imports` (the layers and the systems' independence) exits 0."""
    exe = Path(sys.executable).with_name("lint-imports")
    r = subprocess.run([str(exe)], cwd=PACKAGE.parent, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:]


def _cycle(graph) -> list[str] | None:
    """A cycle of module imports, or None (iterative depth-first search)."""
    state: dict[str, int] = {}
    for root in sorted(graph.modules):
        if state.get(root):
            continue
        stack = [(root, iter(sorted(graph.find_modules_directly_imported_by(root))))]
        path = [root]
        state[root] = 1
        while stack:
            node, children = stack[-1]
            child = next(children, None)
            if child is None:
                state[node] = 2
                stack.pop()
                path.pop()
            elif state.get(child) == 1:
                return path[path.index(child):] + [child]
            elif not state.get(child):
                state[child] = 1
                path.append(child)
                stack.append((child, iter(sorted(graph.find_modules_directly_imported_by(child)))))
    return None


def test_no_import_cycle():
    """No chain of imports (module-level or inside functions) leads from a
    module of the package back to itself."""
    assert _cycle(grimp.build_graph("cartpush_drake")) is None


def test_every_module_belongs_to_a_declared_layer():
    """Every module of the package (but its root ``__init__``) is, or lies
    inside, a module or package named in the import-linter layers contract:
    no module outside the declared domains escapes the layering."""
    names = _layer_names()
    orphans = [m for m in sorted(grimp.build_graph("cartpush_drake").modules)
               if m != "cartpush_drake"
               and not any(m == n or m.startswith(n + ".") for n in names)]
    assert not orphans, f"modules in no layer of pyproject.toml: {orphans}"


def test_no_satellite_module():
    """No module of fewer than SMALL_MODULE_LINES lines (packages' ``__init__``
    aside) is imported by exactly one other module of the package, unless
    SATELLITES lists it with its reason: such a module is a piece of its one
    user and belongs in it. Listed ones must still exist and be small
    satellites (a stale entry fails)."""
    graph = grimp.build_graph("cartpush_drake")
    found = {}
    for m in sorted(graph.modules):
        path = _source(m)
        users = graph.find_modules_that_directly_import(m) - {m}
        if (path.name != "__init__.py" and len(users) == 1
                and len(path.read_text().splitlines()) < SMALL_MODULE_LINES):
            found[m] = next(iter(users))
    unlisted = {m: user for m, user in found.items() if m not in SATELLITES}
    assert not unlisted, f"small modules used by one module only (merge or list): {unlisted}"
    assert set(SATELLITES) <= set(found), sorted(set(SATELLITES) - set(found))
