"""Export a results file to tidy CSV: ``treadsim export RESULTS.h5 --csv DIR``.

One CSV file per test, ``DIR/<test>.csv`` (the test name made a safe file stem,
:func:`treadsim.plots.common.file_stem`): one row per operating point (a transient: per
step), one column per series of :data:`treadsim.result.SERIES` the test holds, in that
order (the inputs first), the header naming each with its unit, ``Fy [N]``. Values are
written with 17 significant digits (they read back to the same float64); an undefined
value (the trail at F_y = 0) is ``nan``; flags (``converged``) are 0 or 1. Contact
fields are not exported (they are not one row per point: read them from the HDF5 file).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from .errors import TreadsimError
from .result import SERIES, Result, TestResult

__all__ = ["csv_of_test", "export_paths", "export_csv"]

logger = logging.getLogger(__name__)


def csv_of_test(test: TestResult) -> str:
    """The tidy CSV text of ``test``: header ``name [unit],...``, then one row per point."""
    series = test.series()
    names = [k for k in SERIES if k in series]
    header = ",".join(f"{SERIES[k][0]} [{SERIES[k][1]}]" for k in names)
    columns = [np.asarray(series[k]) for k in names]
    rows = [header]
    for i in range(test.n_points):
        rows.append(",".join(_cell(c[i]) for c in columns))
    return "\n".join(rows) + "\n"


def _cell(v: object) -> str:
    """One value: an integer or flag as such, a float to 17 significant digits."""
    if isinstance(v, np.bool_ | bool):
        return str(int(v))
    if isinstance(v, np.integer | int):
        return str(int(v))
    x = float(v)   # type: ignore[arg-type]
    return "nan" if np.isnan(x) else f"{x + 0.0:.17g}"


def export_paths(result: Result, folder: Path, overwrite: bool = False) -> dict[Path, TestResult]:
    """The CSV file of each test of ``result`` in ``folder``, checked before any is written.

    Raises:
        FileExistsError: a file to write exists and ``overwrite`` is False.
        TreadsimError: two test names give the same file name.
    """
    from .plots.common import file_stem

    targets: dict[Path, TestResult] = {}
    for t in result.tests:
        path = Path(folder) / f"{file_stem(t.name)}.csv"
        if path in targets:
            raise TreadsimError(f"tests {targets[path].name!r} and {t.name!r} both export to "
                                f"{path}")
        targets[path] = t
    for path in targets:
        if path.exists() and not overwrite:
            raise FileExistsError(f"{path} exists; use --overwrite to replace it")
    return targets


def export_csv(result: Result, folder: Path, overwrite: bool = False) -> list[Path]:
    """Write one tidy CSV per test of ``result`` into ``folder`` (created); the paths.
    Each file is written whole or not at all (:func:`treadsim.tables.write_text`).

    Raises:
        FileExistsError, TreadsimError: as :func:`export_paths`, before anything is written.
    """
    from .tables import write_text

    targets = export_paths(result, folder, overwrite)
    for path, t in targets.items():
        write_text(path, csv_of_test(t))
        logger.info("wrote %s (%d rows)", path, t.n_points)
    return list(targets)
