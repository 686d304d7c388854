"""Typed-YAML helpers for the scenario files: one-line errors that name the key.

Drake's ``yaml_load_typed`` reads a document into a dataclass tree; these
helpers make its failures readable (the key of a wrong type, the key a
misspelt one probably meant, a key given twice) and resolve string
annotations so that it can read the fields' types.
"""

import dataclasses as dc
import typing


class ScenarioError(ValueError):
    """A scenario that cannot be loaded or run; its message is one line."""


def resolve_annotations(cls, seen=None) -> None:
    """Turn string annotations (``from __future__ import annotations``) of a
    dataclass tree into types, as ``yaml_load_typed`` reads ``field.type``."""
    seen = set() if seen is None else seen
    if cls in seen:
        return
    seen.add(cls)
    hints = typing.get_type_hints(cls)
    for f in dc.fields(cls):
        f.type = hints[f.name]
        for t in (f.type, *typing.get_args(f.type)):  # list[LoadEvent] too
            if dc.is_dataclass(t):
                resolve_annotations(t, seen)


def read_text_file(path, error=ValueError, what: str = "") -> str:
    """The UTF-8 text of the file ``path``; an unreadable file or one that is
    not UTF-8 raises ``error`` with one line (``what``: how the file is
    named in it, e.g. ``"map file "``)."""
    from pathlib import Path

    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except OSError as e:
        raise error(f"cannot read {what}{path}: {e.strerror}") from None
    except UnicodeDecodeError as e:
        raise error(f"{path}: not UTF-8 text (byte {e.start})") from None


def yaml_tree(text: str, source: str, error=ValueError):
    """The YAML document as plain Python data; a key given twice in one mapping
    (YAML would keep the last silently) or bad YAML raises ``error`` with one line."""
    import yaml

    class _Loader(yaml.SafeLoader):
        pass

    def mapping(loader, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=deep)
            if key in seen:
                raise error(f"{source}: duplicate key {key!r} "
                                    f"(line {key_node.start_mark.line + 1})")
            seen.add(key)
        return loader.construct_mapping(node, deep=deep)

    _Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, mapping)
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as e:
        raise error(f"{source}: {' '.join(str(e).split())}") from None


_TYPE_NAMES = {float: "a number", int: "a whole number", bool: "true or false",
               str: "a string"}


def type_error(data, cls, prefix: str = "") -> str | None:
    """``key: expected <type>, got <value>`` for the first scalar of ``data``
    whose type does not fit the dataclass ``cls`` (None if none is found)."""
    if not isinstance(data, dict) or not dc.is_dataclass(cls):
        return None
    fields = {f.name: f.type for f in dc.fields(cls)}
    for key, value in data.items():
        if key not in fields:
            continue
        t, name = fields[key], f"{prefix}{key}"
        args = typing.get_args(t)
        if dc.is_dataclass(t):
            found = type_error(value, t, name + ".")
        elif typing.get_origin(t) is list and args and isinstance(value, list):
            found = next((msg for i, v in enumerate(value)
                          if (msg := _item_error(v, args[0], f"{name}[{i}]"))), None)
        else:
            found = _item_error(value, t, name)
        if found:
            return found
    return None


def unknown_key(data, cls, prefix: str = "") -> str | None:
    """``unknown key 'x' (did you mean 'y'?)`` for the first key of ``data`` that
    the dataclass ``cls`` does not have (None if there is none)."""
    import difflib

    if not isinstance(data, dict) or not dc.is_dataclass(cls):
        return None
    fields = {f.name: f.type for f in dc.fields(cls)}
    for key, value in data.items():
        if key not in fields:
            close = difflib.get_close_matches(str(key), list(fields), n=1)
            hint = f" (did you mean '{prefix}{close[0]}'?)" if close else \
                f" (one of: {', '.join(fields)})"
            return f"unknown key '{prefix}{key}'{hint}"
        t = fields[key]
        args = typing.get_args(t)
        if dc.is_dataclass(t):
            found = unknown_key(value, t, f"{prefix}{key}.")
        elif args and dc.is_dataclass(args[0]) and isinstance(value, list):
            found = next((m for i, v in enumerate(value)
                          if (m := unknown_key(v, args[0], f"{prefix}{key}[{i}]."))), None)
        else:
            found = None
        if found:
            return found
    return None


def load_typed(schema, data, source: str, error=ValueError):
    """``data`` (plain YAML data) as the dataclass ``schema`` by Drake's
    ``yaml_load_typed``; a wrong type raises ``error`` with one line naming
    ``source`` and the key (:func:`type_error`)."""
    import yaml
    from pydrake.common.yaml import yaml_load_typed

    resolve_annotations(schema)
    try:
        return yaml_load_typed(schema=schema, data=yaml.safe_dump(data))
    except Exception as e:
        msg = type_error(data, schema) or " ".join(str(e).split()) or type(e).__name__
        raise error(f"{source}: {msg}") from None


def _item_error(value, t, name: str) -> str | None:
    if dc.is_dataclass(t):
        return type_error(value, t, name + ".")
    if t not in _TYPE_NAMES:
        return None
    ok = (isinstance(value, (int, float)) and not isinstance(value, bool) if t is float
          else isinstance(value, t) and not (t is int and isinstance(value, bool)))
    return None if ok else f"{name}: expected {_TYPE_NAMES[t]}, got {value!r}"
