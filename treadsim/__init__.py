"""treadsim: contact-patch simulator of a rolling rubber wheel.

Three calls from file to file::

    scenario = treadsim.load_scenario("scenarios/lat100_compound_A.toml")
    result = treadsim.solve(scenario)
    treadsim.write_result(result, "A.h5")

``treadsim.read_result(path)`` returns the same :class:`Result` from a file. The
closed-form brush model is :mod:`treadsim.closed_form`; the exact LAT100 disk
kinematics are :mod:`treadsim.kinematics`.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("treadsim")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

from .errors import ScenarioError, TreadsimError  # noqa: E402
from .hdf5 import read_result, write_result  # noqa: E402
from .result import Result, Status, TestResult  # noqa: E402
from .scenario import load_scenario, loads_scenario  # noqa: E402
from .solve import solve  # noqa: E402

__all__ = ["__version__", "load_scenario", "loads_scenario", "solve", "write_result",
           "read_result", "Result", "TestResult", "Status", "ScenarioError", "TreadsimError"]
