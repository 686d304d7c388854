"""The ``.. pydrake_system::`` directive of Drake's own documentation, for this package.

The systems' docstrings name their ports in Drake's YAML form (``name``,
``input_ports``, ``output_ports``); Drake's docs draw a block from it. The pip
wheel of Drake ships no Sphinx extension, so this one renders the same YAML as a
two-column table (input ports, output ports).
"""

from docutils import nodes
from docutils.parsers.rst import Directive


class PydrakeSystem(Directive):
    """``.. pydrake_system::`` with a YAML body of the system's name and ports."""

    has_content = True

    def run(self):
        import yaml

        spec = yaml.safe_load("\n".join(self.content)) or {}
        inputs = [str(p) for p in spec.get("input_ports") or []]
        outputs = [str(p) for p in spec.get("output_ports") or []]
        table = nodes.table(classes=["pydrake-system"])
        group = nodes.tgroup(cols=3)
        table += group
        for width in (3, 2, 3):
            group += nodes.colspec(colwidth=width)
        head = nodes.thead()
        group += head
        row = nodes.row()
        for text in ("input ports", "system", "output ports"):
            row += nodes.entry("", nodes.paragraph(text=text))
        head += row
        body = nodes.tbody()
        group += body
        row = nodes.row()
        for cell in (inputs, [str(spec.get("name", ""))], outputs):
            entry = nodes.entry()
            for name in cell:
                entry += nodes.paragraph("", "", nodes.literal(text=name))
            row += entry
        body += row
        return [table]


def setup(app):
    """Sphinx entry point."""
    app.add_directive("pydrake_system", PydrakeSystem)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
