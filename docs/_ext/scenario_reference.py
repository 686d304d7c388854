"""The scenario reference, generated from the scenario's dataclass tree.

A Sphinx extension (``builder-inited``) and a script (``python
docs/_ext/scenario_reference.py OUT.md``): it walks the fields of the class named
by :data:`SCENARIO_CLASS`, recursing into nested dataclasses and lists of them,
and writes one Markdown table per section with each field's YAML path, type,
default and the description from its class docstring's Google-style ``Args:``
entry (a subclass inherits its bases' entries). Nothing is hard-coded but the
class: a field added to the tree appears in the reference on the next build.
"""

import dataclasses as dc
import importlib
import inspect
import re
import sys
import typing
from pathlib import Path

#: ``module:Class`` of the scenario's root dataclass (change here if it moves).
SCENARIO_CLASS = "cartpush_drake.scenario:Scenario"

#: Where the Sphinx build writes the page (relative to the docs folder).
OUTPUT = Path("_generated") / "scenario_reference.md"

_ARG = re.compile(r"^(\s*)(\w+(?:\s*,\s*\w+)*)(?:\s*\([^)]*\))?:\s?(.*)$")


def scenario_class():
    """The root dataclass named by :data:`SCENARIO_CLASS`."""
    module, name = SCENARIO_CLASS.split(":")
    return getattr(importlib.import_module(module), name)


def args_section(cls) -> dict[str, str]:
    """``{field: description}`` from the ``Args:`` sections of ``cls`` and its bases
    (the class's own entry wins)."""
    out: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        doc = inspect.getdoc(klass) if "__doc__" in vars(klass) else None
        if not doc:
            continue
        lines = doc.splitlines()
        try:
            start = next(i for i, ln in enumerate(lines) if ln.strip() in ("Args:", "Attributes:"))
        except StopIteration:
            continue
        entry_indent, name = None, None
        for ln in lines[start + 1:]:
            if not ln.strip():
                name = None if entry_indent is None else name
                continue
            indent = len(ln) - len(ln.lstrip())
            if entry_indent is None:
                entry_indent = indent
            if indent < entry_indent or (indent == 0):
                break
            m = _ARG.match(ln)
            if indent == entry_indent and m:
                name = [n.strip() for n in m.group(2).split(",")]
                for n in name:
                    out[n] = m.group(3).strip()
            elif name is not None:
                for n in name:
                    out[n] = (out[n] + " " + ln.strip()).strip()
    return out


def _type_name(tp) -> str:
    origin = typing.get_origin(tp)
    if origin is None:
        return getattr(tp, "__name__", str(tp).replace("typing.", ""))
    args = typing.get_args(tp)
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", typing.Union)):
        return " | ".join(_type_name(a) for a in args)
    return f"{getattr(origin, '__name__', str(origin))}[{', '.join(_type_name(a) for a in args)}]"


def _default(field: dc.Field):
    if field.default is not dc.MISSING:
        return field.default
    if field.default_factory is not dc.MISSING:
        return field.default_factory()
    return dc.MISSING


def _item_dataclass(tp):
    """The dataclass of ``list[SomeDataclass]`` (or None)."""
    if typing.get_origin(tp) in (list, tuple):
        args = typing.get_args(tp)
        if args and dc.is_dataclass(args[0]):
            return args[0]
    return None


def walk(cls, prefix: str = ""):
    """``(section, path, type, default, description)`` for every leaf field of the tree
    under ``cls``; a nested dataclass is its own section, a list of dataclasses a
    section ``path[]``."""
    hints = typing.get_type_hints(cls)
    docs = args_section(cls)
    section = prefix or "(top level)"
    nested = []
    for f in dc.fields(cls):
        tp = hints.get(f.name, f.type)
        path = f"{prefix}.{f.name}" if prefix else f.name
        item = _item_dataclass(tp)
        if dc.is_dataclass(tp):
            yield section, path, tp.__name__, "(section below)", docs.get(f.name, "")
            nested.append((tp, path))
        elif item is not None:
            yield section, path, _type_name(tp), "[]", docs.get(f.name, "")
            nested.append((item, path + "[]"))
        else:
            default = _default(f)
            shown = "required" if default is dc.MISSING else repr(default)
            yield section, path, _type_name(tp), shown, docs.get(f.name, "")
    for tp, path in nested:
        yield from walk(tp, path)


def _markdown(text: str) -> str:
    """Docstring RST (roles, literals) as MyST Markdown in one table cell."""
    text = re.sub(r":(\w+(?::\w+)?):`([^`]+)`", r"{\1}`\2`", text)
    text = text.replace("``", "`")
    return text.replace("|", "\\|")


def render() -> str:
    """The reference page (MyST Markdown)."""
    cls = scenario_class()
    out = [
        "# Scenario reference",
        "",
        f"Generated at build time from the dataclasses of `{SCENARIO_CLASS.replace(':', '.')}` "
        "(`docs/_ext/scenario_reference.py`): every key of a scenario file, its type, its "
        "default and its description from the class docstring. Every key is optional; "
        "units are SI unless the name says otherwise.",
    ]
    current = None
    for section, path, tp, default, doc in walk(cls):
        if section != current:
            current = section
            out += ["", f"## `{section}`", "", "| YAML path | type | default | description |",
                    "|---|---|---|---|"]
        out.append(f"| `{path}` | `{_markdown(tp)}` | `{_markdown(default)}` | "
                   f"{_markdown(doc)} |")
    return "\n".join(out) + "\n"


def write(path: Path) -> bool:
    """Write the page to ``path`` if its text changed; True if it was written."""
    text = render()
    if path.exists() and path.read_text(encoding="utf-8") == text:
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return True


def _on_builder_inited(app) -> None:
    write(Path(app.srcdir) / OUTPUT)


def setup(app):
    """Sphinx entry point: write the page before the sources are read."""
    app.connect("builder-inited", _on_builder_inited)
    return {"parallel_read_safe": True, "parallel_write_safe": True}


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parents[1] / OUTPUT
    write(target)
    print(target)
