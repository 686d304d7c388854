"""The picture of a scenario's diagram: Drake's Graphviz description, rendered by ``dot``."""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

#: The file types ``dot`` renders (by the output's suffix); ``.dot`` is the text.
FORMATS = ("svg", "png", "pdf", "dot")


def graphviz(scenario, max_depth: int = 1) -> str:
    """The Graphviz text of ``scenario``'s diagram (``Diagram.GetGraphvizString``),
    subsystems expanded to ``max_depth`` levels (1: the top diagram's systems
    and their ports)."""
    from cartpush_drake.diagrams import make_diagram

    return make_diagram(scenario).diagram.GetGraphvizString(max_depth=max_depth)


def write_picture(scenario, out: str | Path, *, max_depth: int = 1,
                  dot: str | None = "dot") -> tuple[Path, str | None]:
    """Writes the diagram's picture to ``out`` (its suffix: ``.svg``, ``.png``,
    ``.pdf`` rendered by Graphviz ``dot``, or ``.dot`` for the text), atomically.

    Without ``dot`` on the PATH (or ``dot=None``) the Graphviz text is written
    to ``out`` with the suffix ``.dot`` instead.

    Returns:
        ``(path written, note)``: the note says why a ``.dot`` was written
        instead of the picture, else None.

    Raises:
        ValueError: an unknown suffix, or ``dot`` failing (one line).
    """
    out = Path(out)
    fmt = out.suffix.lstrip(".").lower()
    if fmt not in FORMATS:
        raise ValueError(f"--out {out}: the suffix must be one of "
                         f"{', '.join('.' + f for f in FORMATS)}")
    text = graphviz(scenario, max_depth)
    exe = shutil.which(dot) if dot else None
    note = None
    if fmt != "dot" and exe is None:
        out, fmt = out.with_suffix(".dot"), "dot"
        note = ("Graphviz 'dot' is not installed (Debian: apt-get install graphviz); wrote "
                f"the Graphviz text, render it with: dot -Tsvg {out} -o diagram.svg")
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", dir=out.parent)
    os.close(fd)
    try:
        if fmt == "dot":
            Path(tmp).write_text(text)
        else:
            r = subprocess.run([exe, f"-T{fmt}", "-o", tmp], input=text, text=True,
                               capture_output=True)
            if r.returncode != 0:
                raise ValueError(f"dot failed: {' '.join(r.stderr.split())[:200]}")
        os.chmod(tmp, 0o644)
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return out, note
