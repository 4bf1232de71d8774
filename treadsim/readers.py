"""The inputs of the commands: results files and slip sweeps, read or refused in one line.

Each function raises :class:`~treadsim.errors.TreadsimError` (for a results file that is
not well-formed its subclass :class:`~treadsim.errors.ResultsFileError`) or
:class:`FileNotFoundError` for a path that does not exist, with a message naming the file,
so that a command can print it as the one line it is. Measured curves are read by
:func:`treadsim.analysis.read_curve`, results files by :func:`treadsim.hdf5.read_result`;
nothing here parses a scenario.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import TreadsimError
from .result import FloatArray, Result, TestResult

if TYPE_CHECKING:
    from .analysis.measured import MeasuredCurve
    from .analysis.modalities import ModalityCurve

__all__ = ["RESULTS_SUFFIXES", "read_results_file", "read_results_files", "overlay_inputs",
           "result_test",
           "SlipCurve", "slip_curves", "LoadSweep", "load_sweeps", "modality_curve"]

RESULTS_SUFFIXES = (".h5", ".hdf5")
"""File suffixes taken for results files (anything else is a measured curve, CSV)."""

_SLIP_INPUTS = (("slip_angle",), ("slip_ratio",))
_LOAD_SWEEP_INPUTS = (("load", "slip_angle"), ("load", "slip_ratio"))


def read_results_file(path: Path) -> Result:
    """The result stored in ``path`` (:func:`treadsim.hdf5.read_result`, every part checked).

    Raises:
        FileNotFoundError: ``path`` does not exist ("<path>: no such results file").
        ResultsFileError: it is not a well-formed treadsim results file (not HDF5,
            truncated, HDF5 of another layout, a dataset of the wrong type or shape ...).
    """
    from .hdf5 import read_result

    return read_result(path)


def read_results_files(paths: Sequence[Path]) -> list[Result]:
    """:func:`read_results_file` of each of ``paths``, in order."""
    return [read_results_file(p) for p in paths]


def overlay_inputs(paths: Sequence[Path], decimal: str | None = None
                   ) -> tuple[list[Result], list[MeasuredCurve]]:
    """The results files (by suffix, :data:`RESULTS_SUFFIXES`) and the measured curves
    (anything else: CSV with sidecar, decimal mark ``decimal`` or detected) of ``paths``,
    each in the order given; at least one results file.

    Raises:
        TreadsimError: no results file among ``paths``, or a file that does not read.
    """
    from .analysis import read_curve

    results = [read_results_file(p) for p in paths if p.suffix.lower() in RESULTS_SUFFIXES]
    curves = [read_curve(p, decimal=decimal) for p in paths
              if p.suffix.lower() not in RESULTS_SUFFIXES]
    if not results:
        raise TreadsimError("overlay needs at least one results file (.h5) beside the "
                            "measured curves")
    return results, curves


def result_test(result: Result, name: str, path: Path) -> TestResult:
    """Test ``name`` of the result read from ``path``; an unknown name is bad input."""
    try:
        return result.test(name)
    except KeyError as exc:
        raise TreadsimError(f"{path}: {exc.args[0]}") from None


@dataclass(frozen=True)
class SlipCurve:
    """One pure-slip sweep to characterize, measured or solved (SI units).

    Attributes:
        source: the file it came from.
        compound: compound name (the scenario name for a results file).
        machine: the machine (``machine_kind`` of a result, the sidecar's text of a CSV).
        test: test name.
        slip_kind: ``"slip_angle"`` (force F_y) or ``"slip_ratio"`` (force F_x).
        slip: slip angle [rad] or slip ratio [-], shape (n,).
        force: F_y or F_x [N], shape (n,).
        load: vertical load [N] (of the first point of a solved sweep).
        speed: travel speed [m/s] (likewise).
    """

    source: str
    compound: str
    machine: str
    test: str
    slip_kind: str
    slip: FloatArray
    force: FloatArray
    load: float
    speed: float


def slip_curves(paths: Sequence[Path], test: str | None = None,
                decimal: str | None = None, skip_load_sweeps: bool = False) -> list[SlipCurve]:
    """Every curve of ``paths``: measured CSVs, and slip sweeps of results files.

    A results file gives its test ``test``, or without ``test`` every test that sweeps
    slip_angle or slip_ratio alone; ``test`` is refused for a CSV. ``decimal`` is the
    decimal mark of the CSV files (None: detected, :func:`treadsim.analysis.read_curve`).
    With ``skip_load_sweeps`` a test sweeping load and one slip (:func:`load_sweeps`)
    named by ``test`` gives no curve here instead of an error.
    """
    from .analysis import read_curve

    out = []
    for path in paths:
        if path.suffix.lower() in RESULTS_SUFFIXES:
            if skip_load_sweeps and test and _is_load_sweep(read_results_file(path), test):
                continue
            out += _solved_curves(path, test)
            continue
        if test:
            raise TreadsimError(f"--test applies to results files, not to {path}")
        c = read_curve(path, decimal=decimal)
        out.append(SlipCurve(source=str(path), compound=c.compound, machine=c.machine,
                             test=c.test, slip_kind=c.slip_kind, slip=c.slip, force=c.force,
                             load=c.load, speed=c.speed))
    return out


@dataclass(frozen=True)
class LoadSweep:
    """Pure-slip curves of one compound at several loads (SI units).

    Attributes:
        source: the file(s) it came from.
        compound: compound (scenario) name.
        test: test name (of a results file; the CSVs' ``test`` otherwise).
        slip_kind: ``"slip_angle"`` (force F_y) or ``"slip_ratio"`` (F_x).
        load: load of each curve [N], shape (n_loads,).
        slip: slip of each curve [rad or -], each (n_i,).
        force: F_y or F_x of each curve [N], each (n_i,).
        kb: the bristle stiffness per unit length [N/m^2] the curves were solved with
            (``tread.kb`` of a results file), None when not known (measured curves).
    """

    source: str
    compound: str
    test: str
    slip_kind: str
    load: tuple[float, ...]
    slip: tuple[FloatArray, ...]
    force: tuple[FloatArray, ...]
    kb: float | None


def _is_load_sweep(result: Result, test: str) -> bool:
    return any(t.name == test and tuple(t.swept) in _LOAD_SWEEP_INPUTS for t in result.tests)


def load_sweeps(paths: Sequence[Path], test: str | None = None,
                decimal: str | None = None) -> list[LoadSweep]:
    """The load sweeps of ``paths``: each test of a results file that sweeps the load and
    one slip (its test ``test`` only, when given and it is one), and the measured curves
    grouped by compound, machine and slip when a group holds two or more loads."""
    from .analysis import read_curve

    out: list[LoadSweep] = []
    groups: dict[tuple[str, str, str], list] = {}
    for path in paths:
        if path.suffix.lower() not in RESULTS_SUFFIXES:
            c = read_curve(path, decimal=decimal)
            groups.setdefault((c.compound, c.machine, c.slip_kind), []).append(c)
            continue
        result = read_results_file(path)
        kb = result.resolved.get("tread.kb")
        for t in result.tests:
            if tuple(t.swept) not in _LOAD_SWEEP_INPUTS or (test and t.name != test):
                continue
            kind = t.swept[1]
            force = t.fy if kind == "slip_angle" else t.fx
            loads = sorted(set(float(v) for v in t.load))
            pick = [np.asarray(t.load) == fz for fz in loads]
            out.append(LoadSweep(source=str(path), compound=result.scenario_name, test=t.name,
                                 slip_kind=kind, load=tuple(loads),
                                 slip=tuple(getattr(t, kind)[m] for m in pick),
                                 force=tuple(force[m] for m in pick),
                                 kb=float(kb) if isinstance(kb, int | float) else None))
    for (compound, _, kind), curves in groups.items():
        if len({c.load for c in curves}) < 2:
            continue
        out.append(LoadSweep(source=", ".join(str(c.source) for c in curves),
                             compound=compound, test=curves[0].test, slip_kind=kind,
                             load=tuple(c.load for c in curves),
                             slip=tuple(c.slip for c in curves),
                             force=tuple(c.force for c in curves), kb=None))
    return out


def _solved_curves(path: Path, test: str | None) -> list[SlipCurve]:
    """The slip sweeps of the results file ``path`` (its test ``test``, or every one)."""
    result = read_results_file(path)
    if test:
        tests = [result_test(result, test, path)]
    else:
        tests = [t for t in result.tests if tuple(t.swept) in _SLIP_INPUTS]
    if not tests:
        raise TreadsimError(f"{path}: no test sweeps slip_angle or slip_ratio alone")
    out = []
    for t in tests:
        if tuple(t.swept) not in _SLIP_INPUTS:
            raise TreadsimError(f"{path}: test {t.name!r} sweeps "
                                f"{', '.join(t.swept) or 'nothing'}; need a sweep of "
                                "slip_angle or slip_ratio alone")
        kind = t.swept[0]
        out.append(SlipCurve(source=str(path), compound=result.scenario_name,
                             machine=result.machine_kind, test=t.name, slip_kind=kind,
                             slip=getattr(t, kind),
                             force=t.fy if kind == "slip_angle" else t.fx,
                             load=float(t.load[0]), speed=float(t.speed[0])))
    return out


def modality_curve(spec: str, kind: str) -> ModalityCurve:
    """The ``kind`` ("alpha" or "kappa") sweep named by ``spec``.

    ``spec`` is a measured curve (CSV with sidecar) or a results file, ``RESULTS.h5:TEST``
    or just ``RESULTS.h5`` when exactly one of its tests sweeps the slip alone.
    """
    from .analysis import read_curve
    from .analysis.modalities import curve_from_measured, curve_from_result

    path = Path(spec)
    test = None
    if not path.exists() and ":" in spec:
        head, test = spec.rsplit(":", 1)
        path = Path(head)
    if path.suffix.lower() in RESULTS_SUFFIXES:
        result = read_results_file(path)
        if test is None:
            want = "slip_angle" if kind == "alpha" else "slip_ratio"
            cands = [t for t in result.tests if tuple(t.swept) == (want,)]
            if len(cands) != 1:
                raise TreadsimError(f"{path}: {len(cands)} tests sweep {want} alone; name one "
                                    f"as {path}:TEST")
            t = cands[0]
        else:
            t = result_test(result, test, path)
        try:
            curve = curve_from_result(t, label=f"{result.scenario_name} {t.name}")
        except ValueError as exc:
            raise TreadsimError(str(exc)) from None
    else:
        if test is not None:
            raise TreadsimError(f"{spec}: no such file")
        curve = curve_from_measured(read_curve(path))
    if curve.kind != kind:
        raise TreadsimError(f"--{kind} {spec} is a {curve.kind} sweep")
    return curve
