"""Measured force curves in: a CSV file with units in its header plus a sidecar TOML.

The CSV file holds one pure-slip sweep, one row per point, the header naming each
column's quantity and unit (``#`` lines are comments)::

    # LAT100, compound A, 65 N, 3.7 km/h
    slip_angle [deg], Fy [N], Mz [N*m]
    0.0, 0.12, -0.001
    0.5, 1.93, -0.012
    ...

Columns (names are case-sensitive, as in treadsim's results files):

========================  ======================================  =========
column                    meaning                                 required
========================  ======================================  =========
``slip_angle [angle]``    slip angle alpha (any angle unit)       one of the two
``slip_ratio [-]``        slip ratio kappa (``[-]``, ``[1]``,     one of the two
                          ``[%]`` or no unit)
``Fy [force]``            side force, with ``slip_angle``         yes
``Fx [force]``            longitudinal force, with ``slip_ratio`` yes
``Mz [torque]``           aligning moment                         no
``Fz [force]``            vertical load per point                 no
========================  ======================================  =========

A file with both slip columns (``treadsim export`` writes both) is a sweep of the one the
sidecar's ``test`` names, or, without ``test``, of the one that is not 0 at every point
while the other is; otherwise it is refused.

Metadata come from a sidecar TOML file, ``<stem>.toml`` next to the CSV file (or
``<name>.toml``, or a path passed explicitly)::

    compound = "A"
    load = "65 N"            # vertical load of the sweep, with a unit
    speed = "3.7 km/h"       # travel (LAT100: disk surface) speed, with a unit
    machine = "LAT100"       # the machine: "LAT100" (or "lat100", "Grosch wheel") or
                             # "tire" (or "flat", "flat road"); other text is kept as is
    test = "alpha-sweep"     # optional: "alpha-sweep" or "kappa-sweep", must match the slip column
    notes = "..."            # optional free text
    [extra]                  # optional free-form table, kept as read (e.g. true parameters)

The two spellings of the machine map to a scenario's ``[machine] kind``
(:func:`machine_kind`, case and ``-``/``_``/space insensitive):

=====================================  ==================
sidecar ``machine``                    ``machine.kind``
=====================================  ==================
``LAT100``, ``lat100``, ``Grosch wheel``  ``"lat100"``
``tire``, ``tyre``, ``flat``, ``flat road``  ``"flat"``
=====================================  ==================

:func:`~treadsim.analysis.fit.fit_scenario` refuses a curve whose machine maps to another
kind than the scenario's; other text is accepted, and the fit warns that it could not
check it.

Slip values must be physical: ``|slip_angle| < 90 deg`` (a larger value is usually a
column of degrees labelled ``[rad]``) and ``-1 < slip_ratio <= 10`` (``kappa = -1`` is a
locked wheel whose theoretical slip is infinite; a larger ratio is usually a percentage
labelled ``[-]``).

Dialects: cells separated by ``,``, ``;`` or tabs, a decimal comma in files separated by
``;`` or tabs (European lab exports), detected or given (``decimal``); what could be
misread is refused (:mod:`treadsim.csv_rows`).

Bounds: the CSV file is read as :mod:`treadsim.csv_rows` reads every table (UTF-8, a
byte-order mark accepted; at most :data:`~treadsim.csv_rows.MAX_ROWS` data rows, lines of
at most :data:`~treadsim.csv_rows.MAX_LINE_CHARS` characters; a larger file is refused
without being parsed); every cell is a finite number, and forces and moments are at most
:data:`MAX_FORCE` N and :data:`MAX_MOMENT` N m in magnitude (larger values are a unit
mistake, and overflow in the fits); the sidecar is at most :data:`MAX_SIDECAR_BYTES`.

Every mistake is reported as one :class:`~treadsim.errors.ScenarioError` line naming the
file and the key or column (a cell by ``file:line:column``), quoting at most ~80
characters of the input. Values are SI inside: slip angle in rad, slip ratio as a
plain number, forces in N, moments in N m, speed in m/s.
"""

from __future__ import annotations

import logging
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import units as u
from ..csv_rows import CsvRows, read_rows
from ..errors import ScenarioError, did_you_mean
from ..quoting import clipped, quoted
from ..tables import header_columns, table_columns
from .slip import SLIP_KINDS, SlipKind

__all__ = ["MeasuredCurve", "SlipKind", "read_curve", "sidecar_path", "machine_kind",
           "MACHINE_SPELLINGS", "MIN_POINTS", "MAX_SLIP_RATIO", "MAX_FORCE", "MAX_MOMENT",
           "MAX_SIDECAR_BYTES"]

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

#: fewest points a curve may have (a stiffness fit needs 4 near zero, a Magic Formula 7)
MIN_POINTS = 5

#: largest slip ratio accepted [-] (a wheel turning 11 times faster than it travels)
MAX_SLIP_RATIO = 10.0

#: largest |F_x|, |F_y|, |F_z| accepted [N]: 10^4 times an aircraft tyre's load, small
#: enough that no sum of squares in the fits (at most MAX_ROWS rows) overflows
MAX_FORCE = 1e9

#: largest |M_z| accepted [N m] (as MAX_FORCE)
MAX_MOMENT = 1e9

#: largest sidecar file [bytes]
MAX_SIDECAR_BYTES = 1 << 20

#: sidecar ``machine`` spellings (normalised: lower case, single spaces) -> ``machine.kind``
MACHINE_SPELLINGS: Mapping[str, str] = MappingProxyType({
    "lat100": "lat100", "lat 100": "lat100", "grosch wheel": "lat100",
    "tire": "flat", "tyre": "flat", "flat": "flat", "flat road": "flat"})

_FORCE_COLUMN: dict[str, str] = {"slip_angle": "Fy", "slip_ratio": "Fx"}
_TEST_OF: dict[str, str] = {"slip_angle": "alpha-sweep", "slip_ratio": "kappa-sweep"}
_TORQUE = u.Dimension("a moment", "N*m", "0.1 N*m")
_RATIO_SCALE = {"": 1.0, "-": 1.0, "1": 1.0, "%": 0.01}
_REQUIRED_KEYS = ("compound", "load", "speed", "machine")
_OPTIONAL_KEYS = ("test", "notes", "extra")
_LIMITS = {"Fx": MAX_FORCE, "Fy": MAX_FORCE, "Fz": MAX_FORCE, "Mz": MAX_MOMENT}


@dataclass(frozen=True)
class MeasuredCurve:
    """One measured pure-slip sweep, in SI units, sorted by increasing slip.

    Attributes:
        slip: slip values, shape (n,): slip angle [rad] or slip ratio [-], strictly
            increasing (a file written in decreasing order is reversed on reading).
        slip_kind: ``"slip_angle"`` (then ``force`` is F_y) or ``"slip_ratio"`` (F_x).
        force: F_y or F_x [N], shape (n,).
        moment: aligning moment M_z [N m], shape (n,), or None if the file has none.
        fz: vertical load per point [N], shape (n,), or None if the file has none.
        compound: compound name.
        load: vertical load of the sweep [N] (sidecar ``load``).
        speed: travel speed [m/s] (sidecar ``speed``).
        machine: the machine, as written in the sidecar (e.g. ``"LAT100"``); see
            :attr:`machine_kind`.
        test: ``"alpha-sweep"`` or ``"kappa-sweep"``.
        source: the CSV file.
        sidecar: the metadata file.
        notes: free text from the sidecar (``""`` if none).
        extra: the sidecar's ``[extra]`` table, read-only (empty if none).
    """

    slip: FloatArray
    slip_kind: SlipKind
    force: FloatArray
    moment: FloatArray | None
    fz: FloatArray | None
    compound: str
    load: float
    speed: float
    machine: str
    test: str
    source: Path
    sidecar: Path
    notes: str = ""
    extra: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))

    @property
    def force_name(self) -> str:
        """``"Fy"`` for a slip-angle sweep, ``"Fx"`` for a slip-ratio sweep."""
        return _FORCE_COLUMN[self.slip_kind]

    @property
    def machine_kind(self) -> str | None:
        """The scenario ``machine.kind`` of :attr:`machine` (``"lat100"`` or ``"flat"``),
        or None for a spelling treadsim does not know (see :func:`machine_kind`)."""
        return machine_kind(self.machine)

    def __len__(self) -> int:
        return int(self.slip.size)


def machine_kind(machine: str) -> str | None:
    """The scenario ``machine.kind`` of a sidecar's ``machine`` text, or None if unknown.

    ``"LAT100"``, ``"lat100"``, ``"Grosch wheel"`` -> ``"lat100"``; ``"tire"``, ``"tyre"``,
    ``"flat"``, ``"flat road"`` -> ``"flat"`` (case, ``-``, ``_`` and spaces do not matter).
    """
    key = " ".join(re.split(r"[\s_-]+", machine.strip().lower())).strip()
    return MACHINE_SPELLINGS.get(key)


def sidecar_path(csv_path: str | Path) -> Path:
    """The metadata file of ``csv_path``: ``<stem>.toml`` if it exists, else ``<name>.toml``.

    Returns the ``<stem>.toml`` path when neither exists (for the error message).
    """
    p = Path(csv_path)
    stem, name = p.with_suffix(".toml"), p.with_name(p.name + ".toml")
    return name if (not stem.exists() and name.exists()) else stem


def read_curve(path: str | Path, sidecar: str | Path | None = None,
               decimal: str | None = None) -> MeasuredCurve:
    """Read a measured sweep from a CSV file and its sidecar TOML (see the module docstring).

    Args:
        path: the CSV file.
        sidecar: the metadata TOML; default :func:`sidecar_path` of ``path``.
        decimal: the decimal mark of the CSV file, ``"."`` or ``","`` (``--decimal``);
            None: detected (:mod:`treadsim.csv_rows`: cells separated by ``,``, ``;`` or
            tabs; a decimal comma in a file separated by ``;`` or tabs).

    Returns:
        The curve in SI units, sorted by increasing slip.

    Raises:
        ScenarioError: one line naming file and key/column: missing file, column or key,
            unknown unit or key, a non-numeric or NaN cell, non-monotone slip, fewer than
            :data:`MIN_POINTS` points, a ``test`` that contradicts the slip column.
    """
    path = Path(path)
    table = read_rows(path, lambda message: ScenarioError(message), decimal=decimal)
    header = {name: unit for name, (_, unit) in header_columns(table).items()}
    meta_path = Path(sidecar) if sidecar is not None else sidecar_path(path)
    exported = {"passes", "converged", "Fz"} <= header.keys()   # by treadsim export
    meta = _read_sidecar(meta_path, "; `treadsim export --sidecars` writes it for a test "
                                    "that sweeps the slip angle or the slip ratio alone"
                         if exported else "")
    slip_kinds = [k for k in SLIP_KINDS if k in header]
    if not slip_kinds:
        found = ", ".join(repr(c) for c in header) or "none"
        raise ScenarioError(f"needs a slip column, 'slip_angle [deg]' or 'slip_ratio [-]' "
                            f"(has neither; header: {found})", file=str(path))
    kind: SlipKind = (slip_kinds[0] if len(slip_kinds) == 1      # type: ignore[assignment]
                      else _sweep_of_both(table, header, meta, path, meta_path))
    force_name = _FORCE_COLUMN[kind]
    test = meta.get("test", _TEST_OF[kind])
    if test != _TEST_OF[kind]:
        raise ScenarioError(f"is {test!r} but {path} has a {kind} column (expected "
                            f"{_TEST_OF[kind]!r})", file=str(meta_path), key="test",
                            line=_line_of(meta_path, "test"))

    columns: dict[str, u.Dimension | None] = {
        kind: u.ANGLE if kind == "slip_angle" else None, force_name: u.FORCE}
    if "Mz" in header:
        columns["Mz"] = _TORQUE
    if "Fz" in header:
        columns["Fz"] = u.FORCE
    if kind == "slip_ratio" and header[kind] not in _RATIO_SCALE:
        raise ScenarioError(f"column 'slip_ratio' unit [{clipped(header[kind])}] is not a "
                            "slip-ratio unit (use [-], [1] or [%])", file=str(path))
    data = table_columns(table, columns, limits=_LIMITS)

    slip = data[kind]
    if kind == "slip_ratio":
        slip = slip * _RATIO_SCALE[header[kind]]
    if slip.size < MIN_POINTS:
        raise ScenarioError(f"has {slip.size} data row(s); a curve needs at least "
                            f"{MIN_POINTS}", file=str(path))
    steps = np.diff(slip)
    if not (np.all(steps > 0) or np.all(steps < 0)):
        sign0 = np.sign(steps[0])
        k = 0 if sign0 == 0 else int(np.nonzero(np.sign(steps) != sign0)[0][0])
        column = header_columns(table)[kind][0]     # quoted as written, at their lines
        first, second = (table.rows[i][column].strip() for i in (k, k + 1))
        raise ScenarioError(f"column {kind!r} must be strictly monotone (increasing or "
                            f"decreasing); it is not between lines {table.lines[k]} and "
                            f"{table.lines[k + 1]} ({first} then {second} "
                            f"[{header[kind]}])", file=str(path), line=table.lines[k + 1])
    _check_slip_range(slip, kind, header[kind], path)
    order = np.argsort(slip)
    moment = data["Mz"][order] if "Mz" in data else None
    fz = data["Fz"][order] if "Fz" in data else None
    if fz is not None and abs(float(np.mean(fz)) - meta["load"]) > 0.05 * meta["load"]:
        log.warning("%s: mean Fz %.4g N differs from the sidecar load %.4g N by more than 5 %%",
                    path, float(np.mean(fz)), meta["load"])
    return MeasuredCurve(
        slip=_frozen(slip[order]), slip_kind=kind, force=_frozen(data[force_name][order]),
        moment=None if moment is None else _frozen(moment),
        fz=None if fz is None else _frozen(fz), compound=meta["compound"],
        load=meta["load"], speed=meta["speed"], machine=meta["machine"], test=test,
        source=path, sidecar=meta_path, notes=meta.get("notes", ""),
        extra=MappingProxyType(dict(meta.get("extra", {}))))


# --------------------------------------------------------------------------- helpers


def _sweep_of_both(table: CsvRows, header: Mapping[str, str], meta: Mapping[str, Any],
                   path: Path, meta_path: Path) -> str:
    """The swept column of a CSV file with both slip columns (``treadsim export`` writes
    both): the one the sidecar's ``test`` names, else the one that varies while the
    other is 0 at every point (a pure sweep); anything else is refused."""
    of_test = {test: kind for kind, test in _TEST_OF.items()}
    if "test" in meta:
        if meta["test"] not in of_test:
            raise ScenarioError(f"must be {' or '.join(map(repr, of_test))} (got "
                                f"{quoted(meta['test'])})", file=str(meta_path), key="test",
                                line=_line_of(meta_path, "test"))
        return of_test[meta["test"]]
    data = table_columns(table, {"slip_angle": u.ANGLE, "slip_ratio": None})
    zero = [kind for kind in SLIP_KINDS if not np.any(data[kind])]
    if len(zero) == 1:
        return "slip_ratio" if zero[0] == "slip_angle" else "slip_angle"
    what = "both are 0 at every point" if len(zero) == 2 else "neither is 0 at every point"
    raise ScenarioError(f"has both slip columns, 'slip_angle [{header['slip_angle']}]' and "
                        f"'slip_ratio [{header['slip_ratio']}]', and {what}: a curve is a "
                        f"pure sweep of one; say which with test = \"alpha-sweep\" or "
                        f"\"kappa-sweep\" in {meta_path}", file=str(path))


def _check_slip_range(slip: FloatArray, kind: str, unit: str, path: Path) -> None:
    """Refuse slip values no pure-slip sweep can have (see the module docstring).

    ``slip`` is in SI (rad or -), in file order; ``unit`` is the column's unit as written.
    """
    col = f"{kind} [{unit}]" if unit else kind
    if kind == "slip_angle":
        k = int(np.argmax(np.abs(slip)))
        if abs(slip[k]) >= 0.5 * np.pi:
            hint = (" (degrees in a column labelled [rad]? check the unit in the header)"
                    if unit.lower() in ("rad", "radian", "radians", "") else "")
            raise ScenarioError(f"column {col!r}: expected |slip angle| < 90 deg, found "
                                f"{np.degrees(slip[k]):.6g} deg at data point {k + 1}{hint}",
                                file=str(path))
        return
    hint = "" if unit == "%" else f" (a percentage in a column labelled [{unit}]? use [%])"
    lo, hi = int(np.argmin(slip)), int(np.argmax(slip))
    if slip[lo] <= -1.0:
        raise ScenarioError(f"column {col!r}: expected a slip ratio > -1 (-1 is a locked "
                            f"wheel), found {slip[lo]:.6g} at data point {lo + 1}{hint}",
                            file=str(path))
    if slip[hi] > MAX_SLIP_RATIO:
        raise ScenarioError(f"column {col!r}: expected a slip ratio <= {MAX_SLIP_RATIO:g}, "
                            f"found {slip[hi]:.6g} at data point {hi + 1}{hint}",
                            file=str(path))


def _frozen(a: FloatArray) -> FloatArray:
    out = np.array(a, dtype=np.float64)
    out.flags.writeable = False
    return out


def _line_of(path: Path, key: str) -> int | None:
    """The line of ``path`` (a sidecar already read and checked) that sets ``key``."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError):
        return None
    pattern = re.compile(rf"^\s*{re.escape(key)}\s*=")
    for lineno, line in enumerate(text.splitlines(), start=1):
        if pattern.match(line):
            return lineno
    return None


def _read_sidecar(path: Path, missing_hint: str = "") -> dict[str, Any]:
    """Validated metadata: compound, machine (str), load [N], speed [m/s], optional rest;
    ``missing_hint`` ends the message when the file does not exist."""
    where = str(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_SIDECAR_BYTES + 1)
    except FileNotFoundError:
        raise ScenarioError("metadata file not found (it names compound, load, speed, "
                            f"machine){missing_hint}", file=where) from None
    except OSError as exc:
        raise ScenarioError(f"cannot read the metadata file ({exc.strerror or exc})",
                            file=where) from None
    if len(data) > MAX_SIDECAR_BYTES:
        raise ScenarioError(f"is larger than {MAX_SIDECAR_BYTES} bytes; a metadata file "
                            "holds a few lines", file=where)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise ScenarioError(f"is not UTF-8 text (byte 0x{data[exc.start]:02x})", file=where,
                            line=line) from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"\(at line (\d+), column \d+\)", str(exc))
        raise ScenarioError(f"is not valid TOML: {clipped(str(exc))}", file=where,
                            line=int(m.group(1)) if m else None) from None
    except RecursionError:
        raise ScenarioError("is not valid TOML: nested too deeply", file=where) from None

    def err(key: str, message: str) -> ScenarioError:
        return ScenarioError(message, file=where, key=key, line=_line_of(path, key))

    known = _REQUIRED_KEYS + _OPTIONAL_KEYS
    for key in raw:
        if key not in known:
            raise ScenarioError("is not a metadata key" + did_you_mean(key, known)
                                + f" (known: {', '.join(known)})", file=where,
                                key=clipped(key), line=_line_of(path, key))
    for key in _REQUIRED_KEYS:
        if key not in raw:
            raise ScenarioError("is required but missing", file=where, key=key)
    meta: dict[str, Any] = {}
    for key in ("compound", "machine", "test", "notes"):
        if key in raw:
            value = raw[key]
            if not isinstance(value, str) or (key != "notes" and not value.strip()):
                raise err(key, f"must be a non-empty string (got {quoted(value)})")
            meta[key] = value.strip() if key != "notes" else value
    for key, dim in (("load", u.FORCE), ("speed", u.SPEED)):
        try:
            value = u.to_si(raw[key], dim)
        except ValueError as exc:
            raise err(key, str(exc)) from None
        if not value > 0:
            raise err(key, f"must be > 0 {dim.si_unit} (got {quoted(raw[key])})")
        meta[key] = value
    if "extra" in raw:
        if not isinstance(raw["extra"], dict):
            raise err("extra", f"must be a table (got {quoted(raw['extra'])})")
        meta["extra"] = raw["extra"]
    return meta
