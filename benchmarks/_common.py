"""Shared by the benchmark scripts (not a benchmark itself)."""

import json
from pathlib import Path


def emit(result: dict, out: Path | None, **json_kwargs) -> dict:
    """Print ``result`` as JSON and, with ``out``, also write it there."""
    text = json.dumps(result, indent=json_kwargs.pop("indent", 2), **json_kwargs)
    print(text)
    if out:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text + "\n")
    return result
