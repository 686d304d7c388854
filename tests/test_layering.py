"""The package's layering: the import-linter contracts of pyproject.toml hold,
no module imports itself through a cycle, and no module is over 450 lines."""

import subprocess
import sys
from pathlib import Path

import grimp

import cartpush_drake

PACKAGE = Path(cartpush_drake.__file__).parent
#: Modules allowed over the size limit, with the reason.
LONG_MODULES: dict[str, str] = {
    "evaluation/metrics.py": "the metrics of a run with their support margin (one domain)",
    "robots/nao.py": "the NAO model with its soles' support polygon (one domain)",
}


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


def test_no_module_over_450_lines():
    """Every module of the package has at most 450 lines (exceptions listed
    with their reason in LONG_MODULES)."""
    long = {str(p.relative_to(PACKAGE)): len(p.read_text().splitlines())
            for p in PACKAGE.rglob("*.py")}
    over = {k: n for k, n in long.items() if n > 450 and k not in LONG_MODULES}
    assert not over, over
