"""treadsim: contact-patch simulator of a rolling rubber wheel.

The closed-form brush model is :mod:`treadsim.closed_form`; the exact LAT100 disk
kinematics are :mod:`treadsim.kinematics`.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("treadsim")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = ["__version__"]
