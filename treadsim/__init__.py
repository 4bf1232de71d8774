"""treadsim: contact-patch simulator of a rolling rubber wheel.

Three calls from file to file::

    scenario = treadsim.load_scenario("scenarios/lat100_compound_A.toml")
    result = treadsim.solve(scenario)
    treadsim.write_result(result, "A.h5")

``treadsim.load_scenario`` reads a file and checks that its method can honour it
(:func:`treadsim.scenario.load_scenario` only reads; :func:`treadsim.check_scenario`
checks). ``treadsim.read_result(path)`` returns the same :class:`Result` from a file. The
closed-form brush model is :mod:`treadsim.closed_form`; the exact LAT100 disk
kinematics are :mod:`treadsim.kinematics`.

``import treadsim`` is light (a few milliseconds): the names below that need NumPy,
Pint or h5py are imported on first use (:func:`__getattr__`), so that the ``treadsim``
command handles a signal from its first moment (:mod:`treadsim.cli`). Submodules are
attributes on first use too (``treadsim.units`` after ``import treadsim``).
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING, Any

from .errors import ScenarioError, TreadsimError

if TYPE_CHECKING:   # the lazy names, for type checkers and editors
    from ._version import __version__
    from .hdf5 import read_result, write_result
    from .result import Result, Status, TestResult
    from .solve import check_scenario, load_scenario, loads_scenario, solve

__all__ = ["__version__", "load_scenario", "loads_scenario", "check_scenario", "solve",
           "write_result", "read_result", "Result", "TestResult", "Status", "ScenarioError",
           "TreadsimError"]

_LAZY: dict[str, str] = {
    "__version__": "_version",
    "read_result": "hdf5", "write_result": "hdf5",
    "Result": "result", "Status": "result", "TestResult": "result",
    "check_scenario": "solve", "load_scenario": "solve", "loads_scenario": "solve",
    "solve": "solve",
}
"""Public name -> the submodule that defines it (imported on first access)."""


def __getattr__(name: str) -> Any:
    """A lazy public name (imported from its submodule on first access, then cached), or
    a submodule (``treadsim.units``); AttributeError for anything else."""
    module = _LAZY.get(name)
    if module is not None:
        value = getattr(importlib.import_module(f".{module}", __name__), name)
        globals()[name] = value
        return value
    if not name.startswith("_"):
        try:
            return importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as err:
            if err.name != f"{__name__}.{name}":
                raise
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


class _Package(types.ModuleType):
    """This package's module type: importing the submodule :mod:`treadsim.solve` does not
    replace the function ``treadsim.solve`` (the import system sets a package attribute
    named after each submodule it loads; the eager ``__init__`` used to overwrite it)."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name in _LAZY and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
