"""Export a results file to tidy CSV: ``treadsim export RESULTS.h5 --csv DIR``.

One CSV file per test, ``DIR/<test>.csv`` (the test name made a safe file stem,
:func:`treadsim.plots.common.file_stem`): one row per operating point (a transient: per
step), one column per series of :data:`treadsim.result.SERIES` the test holds, in that
order (the inputs first), the header naming each with its unit, ``Fy [N]``. Values are
written with 17 significant digits (they read back to the same float64); an undefined
value (the trail at F_y = 0) is ``nan``; flags (``converged``) are 0 or 1. Contact
fields are not exported (they are not one row per point: read them from the HDF5 file).

With ``sidecars`` (``--sidecars``), a successful test that is a steady pure sweep of the
slip angle or the slip ratio alone (no camber, the other slip 0 or, for a slip angle, a
solved free-rolling ratio; one load, one speed, at least
:data:`treadsim.analysis.MIN_POINTS` strictly monotone points) also gets the metadata
file ``DIR/<test>.toml`` that :func:`treadsim.analysis.read_curve` needs beside the CSV
(compound = the scenario's name, load, speed, machine, ``test``, notes saying where it
came from), so the exported curve reads back as a measured one (``treadsim
characterize``, ``fit``, ``overlay``); other tests get none (logged).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from .errors import TreadsimError
from .result import SERIES, Result, Status, TestKind, TestResult

__all__ = ["csv_of_test", "sidecar_of_test", "export_paths", "export_csv"]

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


def sidecar_of_test(result: Result, test: TestResult, source: str | None = None
                    ) -> tuple[str | None, str]:
    """The metadata TOML text of ``test``'s exported CSV as a measured curve, and why not.

    Returns ``(text, "")`` for a steady sweep of ``slip_angle`` or ``slip_ratio`` alone
    (:mod:`treadsim.analysis.measured`'s sidecar: load in N and speed in m/s to 17
    digits, ``machine`` the scenario's ``machine.kind``, ``test`` naming the swept
    column, which the reader needs: the CSV has both slip columns), else ``(None,
    reason)``. ``source``: the results file, named in the notes.
    """
    from .analysis.fit.toml_writer import dumps_toml
    from .analysis.measured import MIN_POINTS

    swept = tuple(test.swept)
    if test.kind != TestKind.STEADY or swept not in (("slip_angle",), ("slip_ratio",)):
        what = "a transient" if test.kind != TestKind.STEADY else \
            f"a sweep of {' x '.join(swept) or 'nothing'}"
        return None, f"{what}, not a sweep of the slip angle or the slip ratio alone"
    if test.status != Status.SUCCESS:
        return None, f"its status is {test.status}, not success"
    # a pure sweep: no camber and the other slip 0; an alpha sweep's slip ratio may vary
    # from point to point (free rolling: the wheel's answer, not an input), a constant
    # non-zero one is combined slip
    ratio = np.asarray(test.slip_ratio)
    combined = {"camber": np.any(np.asarray(test.camber) != 0.0),
                "slip_angle": swept[0] == "slip_ratio" and np.any(test.slip_angle != 0.0),
                "slip_ratio": swept[0] == "slip_angle" and ratio.size > 0
                and np.all(ratio == ratio[0]) and ratio[0] != 0.0}
    for name, bad in combined.items():
        if bad:
            return None, f"its {name} is not 0 (combined slip or camber: not a pure sweep)"
    slip = np.asarray(getattr(test, swept[0]), dtype=float)
    steps = np.diff(slip)
    if slip.size < MIN_POINTS or not (np.all(steps > 0) or np.all(steps < 0)):
        return None, (f"its {swept[0]} is not {MIN_POINTS} or more strictly monotone "
                      "points (a measured curve's)")
    test_name = "alpha-sweep" if swept[0] == "slip_angle" else "kappa-sweep"
    origin = f"results file {source}" if source else "a results file"
    meta = {
        "compound": result.scenario_name,
        "load": f"{float(test.load[0]):.17g} N",
        "speed": f"{float(test.speed[0]):.17g} m/s",
        "machine": result.machine_kind,
        "test": test_name,
        "notes": (f"simulated, not measured: test {test.name!r} of {origin} (scenario "
                  f"{result.scenario_name!r}, status {test.status}), written by treadsim "
                  f"export {result.treadsim_version}"),
        "extra": {"scenario_sha256": result.scenario_sha256},
    }
    return dumps_toml(meta), ""


def _cell(v: object) -> str:
    """One value: an integer or flag as such, a float to 17 significant digits."""
    if isinstance(v, np.bool_ | bool):
        return str(int(v))
    if isinstance(v, np.integer | int):
        return str(int(v))
    x = float(v)   # type: ignore[arg-type]
    return "nan" if np.isnan(x) else f"{x + 0.0:.17g}"


def export_paths(result: Result, folder: Path, overwrite: bool = False,
                 sidecars: bool = False) -> dict[Path, TestResult]:
    """The CSV file of each test of ``result`` in ``folder``, checked before any is written
    (with ``sidecars``, the metadata file beside each CSV that gets one too).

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
    written = list(targets)
    if sidecars:
        written += [path.with_suffix(".toml") for path, t in targets.items()
                    if sidecar_of_test(result, t)[0] is not None]
    for path in written:
        if path.exists() and not overwrite:
            raise FileExistsError(f"{path} exists; use --overwrite to replace it")
    return targets


def export_csv(result: Result, folder: Path, overwrite: bool = False, sidecars: bool = False,
               source: str | None = None) -> list[Path]:
    """Write one tidy CSV per test of ``result`` into ``folder`` (created), with
    ``sidecars`` the metadata file of each that reads back as a measured curve
    (:func:`sidecar_of_test`; ``source`` the results file for its notes); the paths
    written. Each file is written whole or not at all (:func:`treadsim.tables.write_text`).

    Raises:
        FileExistsError, TreadsimError: as :func:`export_paths`, before anything is written.
    """
    from .tables import write_text

    targets = export_paths(result, folder, overwrite, sidecars)
    written = []
    for path, t in targets.items():
        write_text(path, csv_of_test(t))
        logger.info("wrote %s (%d rows)", path, t.n_points)
        written.append(path)
        if sidecars:
            text, why_not = sidecar_of_test(result, t, source)
            if text is None:
                logger.warning("no metadata file for test %r: %s", t.name, why_not)
                continue
            write_text(path.with_suffix(".toml"), text)
            written.append(path.with_suffix(".toml"))
    return written
