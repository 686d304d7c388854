"""Sphinx configuration: reference docs from the docstrings, user guide in MyST Markdown.

``make docs`` builds ``outputs/docs`` with warnings as errors
(``sphinx-build -W --keep-going -b html docs outputs/docs``).
"""

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS.parent))  # the package of this tree, installed or not
sys.path.insert(0, str(DOCS / "_ext"))

import cartpush_drake  # noqa: E402

project = "cartpush_drake"
author = "cartpush_drake authors"
copyright = "cartpush_drake authors, BSD-3-Clause"
version = release = cartpush_drake.__version__ if hasattr(cartpush_drake, "__version__") else ""

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "myst_parser",
    "scenario_reference",  # docs/_ext: writes _generated/scenario_reference.md
    "pydrake_system",  # docs/_ext: Drake's `.. pydrake_system::` port blocks
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
templates_path = ["_templates"]

# The API reference: recursive autosummary over the package, so modules moved into
# (or added to) subpackages appear without editing the docs.
autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"members": True, "show-inheritance": True,
                           "member-order": "bysource"}
autodoc_typehints = "description"
autodoc_member_order = "bysource"
autodoc_mock_imports: list[str] = []
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True
napoleon_attr_annotations = True
# The systems list their ports in a "Ports:" section, in the Args: style.
napoleon_custom_sections = [("Ports", "params_style")]

nitpicky = False
# A dataclass documents its fields in the class's Args: and autodoc lists them again
# as attributes; the two descriptions are one object.
suppress_warnings = ["ref.python", "autosummary.import_cycle", "myst.header"]

myst_enable_extensions = ["colon_fence", "dollarmath"]
myst_heading_anchors = 3

try:
    import furo  # noqa: F401
    html_theme = "furo"
except ImportError:  # the theme is cosmetic: fall back to Sphinx's own
    html_theme = "alabaster"
html_title = "cartpush_drake"
html_static_path: list[str] = []
