"""The package under test: the one on PYTHONPATH (BUILD/python, or an installed one), else the
source tree's (without its extension module, whose tests then skip)."""

import pathlib
import sys

try:
    import rotorsweep  # noqa: F401
except ImportError:
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "python"))
