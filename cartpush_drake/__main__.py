"""``python -m cartpush_drake ...``: the ``cartpush-drake`` command line.

The same entry point as the console script (:func:`cartpush_drake.cli.main`); it works
from any folder once the package is installed (a wheel or ``pip install -e .``).
"""

from cartpush_drake.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
