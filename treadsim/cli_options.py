"""Option values shared by the ``treadsim`` commands, checked and converted to SI.

Every bad value is a one-line :class:`~treadsim.errors.TreadsimError` naming the option
(exit 2); an existing output file is refused without ``--overwrite``, and every output
path is checked before the work (:mod:`treadsim.output_paths`); an OS error while writing
after the work is exit 1 (:func:`saving`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from . import units as u
from .errors import TreadsimError

__all__ = ["guard", "refuse_existing", "check_plots", "saving", "floats", "speed", "grid"]

T = TypeVar("T")


def guard(call: Callable[[], T]) -> T:
    """Run ``call``; a ValueError of the analysis becomes a one-line TreadsimError."""
    try:
        return call()
    except ValueError as exc:
        raise TreadsimError(str(exc)) from None


def refuse_existing(path: Path, overwrite: bool) -> None:
    """Check an output file before any work (:func:`treadsim.output_paths.check_output_file`):
    FileExistsError if ``path`` exists and ``overwrite`` is not set, a one-line
    TreadsimError for a path that cannot be written (a folder, no such parent ...)."""
    from .output_paths import check_output_file

    check_output_file(path, overwrite)


def check_plots(folder: Path | None) -> None:
    """Check a ``--plots`` folder before any work (None: no plots)."""
    if folder is not None:
        from .output_paths import check_output_folder

        check_output_folder(folder)


def saving(call: Callable[[], T], what: Path | str) -> T:
    """Run ``call`` that writes ``what`` after the work is done: an OS error (a full
    disk) becomes :class:`~treadsim.output_paths.ResultNotSaved` (one line, exit 1)."""
    from .output_paths import ResultNotSaved, os_error_text

    try:
        return call()
    except OSError as err:
        reason = os_error_text(err) if err.strerror else str(err)
        raise ResultNotSaved(f"{what}: not written: {reason}") from None


def floats(text: str, option: str) -> list[float]:
    """The finite numbers of comma-separated ``text`` given to ``option``."""
    try:
        values = [float(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise TreadsimError(f"{option} must be numbers separated by commas (got {text!r})"
                            ) from None
    if not values or not all(math.isfinite(v) for v in values):
        raise TreadsimError(f"{option} must be finite numbers (got {text!r})")
    return values


def speed(text: str, option: str) -> float:
    """A positive speed with its unit (``"6.5 km/h"``) given to ``option``, in m/s."""
    try:
        value = u.to_si(text, u.SPEED)
    except ValueError as exc:
        raise TreadsimError(f"{option} {exc}") from None
    if not value > 0:
        raise TreadsimError(f"{option} must be > 0 (got {text!r})")
    return value


def grid(text: str | None, option: str = "--grid") -> tuple[int, int] | None:
    """``NX,NY`` of a bristle grid (None when not given): at least 2 cells along x, as a
    scenario's ``grid.nx``, and 1 row."""
    if not text:
        return None
    try:
        nx, ny = (int(v) for v in text.split(","))
    except ValueError:
        raise TreadsimError(f"{option} must be NX,NY like 30,1 (got {text!r})") from None
    if nx < 2 or ny < 1:
        raise TreadsimError(f"{option} needs NX >= 2 and NY >= 1, as grid.nx and grid.ny "
                            f"(got {text!r})")
    return nx, ny
