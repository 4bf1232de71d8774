"""What a results file must hold, checked as it is read (:func:`treadsim.hdf5.read_result`).

A file that is HDF5 but not a well-formed treadsim results file, or not HDF5 at all, is
refused with one :class:`~treadsim.errors.ResultsFileError` line naming the file, the
HDF5 path of the attribute or dataset, what was expected and what was found (quoting at
most ~80 characters of it, :mod:`treadsim.quoting`). The rules, on top of the layout in
:mod:`treadsim.hdf5`:

* text attributes are text; run times are finite numbers >= 0 [s]; a ``status`` is a
  value of :class:`~treadsim.result.Status`, a test ``kind`` one of
  :class:`~treadsim.result.TestKind`; ``machine_kind`` is one of :data:`MACHINE_KINDS`;
  ``test_order`` is a list of distinct names; ``swept`` names distinct inputs of
  :data:`~treadsim.result.INPUTS`;
* every dataset of :data:`~treadsim.result.SERIES` is a 1-D array of numbers, one per
  point (as many as ``Fy``); the series a :class:`~treadsim.result.TestResult` cannot do
  without (and ``distance`` of a transient) are present; inputs (:data:`INPUT_SERIES`)
  are finite, outputs finite or NaN (NaN marks an undefined value such as the trail at
  F_y = 0); ``passes`` are integers >= 0, ``converged`` flags 0 or 1;
* contact fields: ``x`` of shape (m, n_x), ``y`` (m, n_y) finite, the others
  (m, n_y, n_x), with m, n_x, n_y >= 1, ``stick`` flags 0 or 1;
* no dataset is read that would take more than half of this machine's memory.

Attributes and datasets the reader does not know are left alone (a newer writer may add
them): the dimension scales ``point``, ``snapshot``, ``x_cell``, ``y_cell`` of format 3, the
``coordinates`` and ``long_name`` attributes. ``format_version``, when present, is an
integer >= 1 (checked in :func:`treadsim.hdf5.read_result`).
"""

from __future__ import annotations

import dataclasses
import enum
import os
import re
from pathlib import Path
from typing import TypeVar

import h5py
import numpy as np

from .errors import ResultsFileError, did_you_mean
from .quoting import clipped, quoted
from .result import INPUTS, SERIES, ContactFields, TestResult

__all__ = ["MACHINE_KINDS", "INPUT_SERIES", "REQUIRED_SERIES", "ResultsFile",
           "open_results_file", "damaged", "describe"]

MACHINE_KINDS = ("flat", "lat100")
"""Values of the root attribute ``machine_kind`` (the scenario's ``machine.kind``)."""

INPUT_SERIES = ("slip_angle", "slip_ratio", "camber", "speed", "load", "distance", "time",
                "half_length")
"""Series (attribute names) that describe the operating point: never NaN or infinite."""

REQUIRED_SERIES = tuple(f.name for f in dataclasses.fields(TestResult)
                        if f.name in SERIES and f.default is dataclasses.MISSING)
"""Series (attribute names) every test stores; a transient also stores ``distance``."""

_INTEGER_SERIES, _FLAG_SERIES = ("passes",), ("converged",)
_NUMBER_KINDS = "fiu"          # numpy dtype kinds taken as numbers (float, int, uint)
_FLAG_KINDS = "biu"            # ... as 0/1 flags (bool, int, uint)

E = TypeVar("E", bound=enum.Enum)


def _first_line(exc: BaseException) -> str:
    """The first line of an h5py (HDF5 library) error message, clipped."""
    text = str(exc).strip().splitlines()
    return clipped(text[0] if text else type(exc).__name__)


def _memory_budget() -> int:
    """Largest dataset read [bytes]: half the physical memory (8 GiB if unknown)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 2
    except (ValueError, OSError, AttributeError):
        return 8 << 30


def _size(n_bytes: float) -> str:
    """``"768 bytes"``, ``"3.5 MiB"``, ``"90.9 GiB"``."""
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{int(n_bytes)} bytes"


def damaged(source: str, exc: BaseException) -> ResultsFileError:
    """The error for a file that h5py cannot read beyond its first bytes."""
    return ResultsFileError(source, "is damaged: it opens as HDF5 but cannot be read "
                            f"({_first_line(exc)})")


def open_results_file(path: str | Path) -> h5py.File:
    """``path`` opened read-only as HDF5, or one line saying why it cannot be.

    Raises:
        FileNotFoundError: ``path`` does not exist ("<path>: no such results file").
        ResultsFileError: a folder, not HDF5, a truncated HDF5 file, unreadable.
    """
    source, p = str(path), Path(path)
    if p.is_dir():
        raise ResultsFileError(source, "is a folder, not a results file")
    if not p.exists():
        raise FileNotFoundError(f"{source}: no such results file")
    try:
        return h5py.File(p, "r")
    except OSError as exc:
        text = str(exc)
        if "file signature not found" in text:
            raise ResultsFileError(source, "is not an HDF5 file, so not a treadsim results "
                                   "file") from None
        m = re.search(r"truncated file: eof = (\d+).*stored_eof = (\d+)", text)
        if m:
            raise ResultsFileError(source, f"is a truncated HDF5 file ({m.group(1)} of "
                                   f"{m.group(2)} bytes): not a readable results "
                                   "file") from None
        if isinstance(exc, PermissionError) or "Permission denied" in text:
            raise ResultsFileError(source, "cannot be read (permission denied)") from None
        raise ResultsFileError(source, "cannot be opened as HDF5 "
                               f"({_first_line(exc)})") from None


class ResultsFile:
    """Checked access to the groups, attributes and datasets of an open results file.

    Every method either returns a value of the promised type and shape or raises
    :class:`~treadsim.errors.ResultsFileError` naming ``source`` and the HDF5 path.
    """

    def __init__(self, f: h5py.File, source: str) -> None:
        self.f = f
        self.source = source
        self.budget = _memory_budget()

    def error(self, where: str, detail: str) -> ResultsFileError:
        """The one-line error for the object at HDF5 path ``where``."""
        return ResultsFileError(self.source, detail, where=where)

    # ------------------------------------------------------------------ objects

    def member(self, parent: h5py.Group, name: str,
               want: type[h5py.Group] | type[h5py.Dataset],
               required: bool = True) -> h5py.Group | h5py.Dataset | None:
        """Member ``name`` of ``parent``, a group or a dataset as ``want`` says; None when
        it is absent and not ``required``."""
        try:
            obj = parent[name]
        except (KeyError, OSError, RuntimeError) as exc:
            where = _join(parent.name, name)
            what = "a group" if want is h5py.Group else "a dataset"
            if parent.get(name, getlink=True) is not None:
                raise self.error(where, f"expected {what}, found a link that cannot be "
                                 f"followed ({_first_line(exc)})") from None
            if required:
                raise self.error(where, f"expected {what}, found nothing (it is "
                                 "required)") from None
            return None
        if not isinstance(obj, want):
            where = _join(parent.name, name)
            what = "a group" if want is h5py.Group else "a dataset"
            found = "a group" if isinstance(obj, h5py.Group) else "a dataset"
            raise self.error(where, f"expected {what}, found {found}")
        return obj

    def group(self, parent: h5py.Group, name: str, required: bool = True) -> h5py.Group | None:
        """Group ``name`` of ``parent`` (see :meth:`member`)."""
        return self.member(parent, name, h5py.Group, required)   # type: ignore[return-value]

    def groups(self, parent: h5py.Group) -> list[tuple[str, h5py.Group]]:
        """Every member of ``parent`` as (name, group), in stored order; each a group."""
        return [(n, self.group(parent, n)) for n in parent]   # type: ignore[misc]

    # ------------------------------------------------------------------ attributes

    def attr(self, obj: h5py.HLObject, key: str, required: bool = True) -> object:
        """The raw value of attribute ``key`` of ``obj`` (None if absent, not required)."""
        if key not in obj.attrs:
            if required:
                raise self.error(obj.name, f"attribute {key!r} is missing (it is required)")
            return None
        try:
            return obj.attrs[key]
        except (OSError, RuntimeError, ValueError, TypeError) as exc:
            raise self.error(obj.name, f"attribute {key!r} cannot be read "
                             f"({_first_line(exc)})") from None

    def text(self, obj: h5py.HLObject, key: str, required: bool = True) -> str | None:
        """Attribute ``key`` as text (UTF-8 bytes are decoded)."""
        value = self.attr(obj, key, required)
        if value is None:
            return None
        if isinstance(value, bytes | np.bytes_):
            try:
                return bytes(value).decode("utf-8")
            except UnicodeDecodeError:
                raise self.error(obj.name, f"attribute {key!r}: expected UTF-8 text, found "
                                 f"bytes {quoted(bytes(value))}") from None
        if isinstance(value, str):
            return str(value)
        raise self.error(obj.name,
                         f"attribute {key!r}: expected text, found {describe(value)}")

    def number(self, obj: h5py.HLObject, key: str) -> float:
        """Attribute ``key`` as a finite number >= 0 (a time [s])."""
        value = self.attr(obj, key)
        if (isinstance(value, bool | np.bool_)
                or not isinstance(value, int | float | np.integer | np.floating)):
            raise self.error(obj.name, f"attribute {key!r}: expected a number >= 0, found "
                             f"{describe(value)}")
        number = float(value)
        if not (np.isfinite(number) and number >= 0):
            raise self.error(obj.name, f"attribute {key!r}: expected a finite number >= 0, "
                             f"found {number!r}")
        return number

    def choice(self, obj: h5py.HLObject, key: str, choices: type[E]) -> E:
        """Attribute ``key`` as a member of the string enum ``choices``."""
        value = self.text(obj, key)
        try:
            return choices(value)
        except ValueError:
            known = [str(c.value) for c in choices]
            raise self.error(obj.name, f"attribute {key!r}: expected one of "
                             f"{', '.join(map(repr, known))}, found {quoted(value)}"
                             f"{did_you_mean(str(value), known)}") from None

    def names(self, obj: h5py.HLObject, key: str) -> tuple[str, ...]:
        """Attribute ``key`` as a list of distinct names (a 1-D array of text)."""
        value = self.attr(obj, key)
        if not (isinstance(value, np.ndarray) and value.ndim == 1
                and value.dtype.kind in "OS"
                and all(isinstance(v, str | bytes) for v in value)):
            raise self.error(obj.name, f"attribute {key!r}: expected a list of names, found "
                             f"{describe(value)}")
        names = tuple(v.decode("utf-8", "replace") if isinstance(v, bytes) else v
                      for v in value)
        seen: set[str] = set()
        for n in names:
            if n in seen:
                raise self.error(obj.name, f"attribute {key!r}: names {quoted(n)} twice")
            seen.add(n)
        return names

    def swept(self, g: h5py.Group) -> tuple[str, ...]:
        """Attribute ``swept``: comma-separated distinct names of INPUTS (may be empty)."""
        text = self.text(g, "swept") or ""
        names = tuple(s for s in text.split(",") if s)
        for i, n in enumerate(names):
            if n not in INPUTS:
                raise self.error(g.name, f"attribute 'swept': expected names of inputs "
                                 f"({', '.join(INPUTS)}), found {quoted(n)}"
                                 f"{did_you_mean(n, INPUTS)}")
            if n in names[:i]:
                raise self.error(g.name, f"attribute 'swept': names {n!r} twice")
        return names

    # ------------------------------------------------------------------ datasets

    def array(self, ds: h5py.Dataset, kinds: str, what: str) -> np.ndarray:
        """The values of ``ds``: its dtype of one of the numpy ``kinds``, its size within
        the memory budget."""
        if ds.dtype.kind not in kinds or ds.dtype.names is not None:
            raise self.error(ds.name, f"expected {what}, found {_dtype(ds.dtype)}")
        n_bytes = int(np.prod(ds.shape, dtype=np.float64)) * ds.dtype.itemsize
        if n_bytes > self.budget:
            raise self.error(ds.name, f"holds {_size(n_bytes)}, more than half of this "
                             f"machine's memory ({_size(2 * self.budget)}): not read")
        try:
            return np.asarray(ds[()])
        except (OSError, RuntimeError, ValueError, TypeError) as exc:
            raise self.error(ds.name, f"cannot be read ({_first_line(exc)})") from None

    def series(self, g: h5py.Group, attr: str, n_points: int,
               required: bool) -> np.ndarray | None:
        """Series ``attr`` (:data:`SERIES`) of test group ``g``: 1-D, ``n_points`` long
        (:meth:`n_points`), values checked as the module docstring says."""
        ds = self.member(g, SERIES[attr][0], h5py.Dataset, required)
        if ds is None:
            return None
        if len(ds.shape) != 1:
            raise self.error(ds.name, f"expected a 1-D array (one value per point), found "
                             f"shape {ds.shape}")
        if ds.shape[0] != n_points:
            raise self.error(ds.name, f"holds {ds.shape[0]} values but Fy holds {n_points} "
                             "(every series holds one value per point)")
        if attr in _FLAG_SERIES:
            return self._flags(ds).astype(bool)
        if attr in _INTEGER_SERIES:
            values = self.array(ds, "iu", "integers")
            if values.size and values.min() < 0:
                raise self.error(ds.name, f"expected integers >= 0, found {values.min()}")
            return values.astype(np.int64)
        values = self.array(ds, _NUMBER_KINDS, "numbers").astype(np.float64)
        self._check_finite(ds.name, values, allow_nan=attr not in INPUT_SERIES)
        return values

    def n_points(self, g: h5py.Group) -> int:
        """The number of points of test group ``g``: the length of its ``Fy``."""
        ds = self.member(g, SERIES["fy"][0], h5py.Dataset)
        if len(ds.shape) != 1:
            raise self.error(ds.name, f"expected a 1-D array (one value per point), found "
                             f"shape {ds.shape}")
        return int(ds.shape[0])

    def fields(self, fg: h5py.Group) -> ContactFields:
        """The :class:`ContactFields` of group ``fg``, every array of a consistent shape."""
        arrays: dict[str, np.ndarray] = {}
        names = list(ContactFields.UNITS) + [k for k in ContactFields.OPTIONAL_UNITS
                                             if k in fg]
        for name in names:
            ds = self.member(fg, name, h5py.Dataset)
            arrays[name] = self._flags(ds) if name == "stick" else self.array(
                ds, _NUMBER_KINDS, "numbers")
        x, y = arrays["x"], arrays["y"]
        for name, arr in (("x", x), ("y", y)):
            if arr.ndim != 2 or 0 in arr.shape:
                raise self.error(_join(fg.name, name), "expected a 2-D array (point, cell), "
                                 f"found shape {arr.shape}")
        if x.shape[0] != y.shape[0]:
            raise self.error(_join(fg.name, "y"), f"expected {x.shape[0]} rows (as x), found "
                             f"{y.shape[0]}")
        shape = (x.shape[0], y.shape[1], x.shape[1])
        for name, arr in arrays.items():
            if name not in ("x", "y") and arr.shape != shape:
                raise self.error(_join(fg.name, name), f"expected shape {shape} (point, y, "
                                 f"x as x and y), found {arr.shape}")
            if name != "stick":
                self._check_finite(_join(fg.name, name), arr.astype(np.float64),
                                   allow_nan=name not in ("x", "y"))
        arrays["stick"] = arrays["stick"].astype(bool)
        return ContactFields(**{k: (v if k == "stick" else v.astype(np.float64))
                                for k, v in arrays.items()})

    def _flags(self, ds: h5py.Dataset) -> np.ndarray:
        values = self.array(ds, _FLAG_KINDS, "flags 0 or 1")
        bad = np.flatnonzero((values != 0) & (values != 1))
        if bad.size:
            raise self.error(ds.name, f"expected flags 0 or 1, found {values.flat[bad[0]]} at "
                             f"index {bad[0]}")
        return values

    def _check_finite(self, where: str, values: np.ndarray, allow_nan: bool) -> None:
        bad = np.isinf(values) if allow_nan else ~np.isfinite(values)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            found = values.flat[i]
            index = (tuple(int(k) for k in np.unravel_index(i, values.shape))
                     if values.ndim > 1 else i)
            expected = "finite numbers or NaN" if allow_nan else "finite numbers"
            raise self.error(where, f"expected {expected}, found {found} at index {index}")


def _join(parent: str, name: str) -> str:
    return f"{parent.rstrip('/')}/{name}"


def describe(value: object) -> str:
    """What ``value`` is, for "found ...": a number, an array of shape (2, 2), text."""
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} ({_dtype(value.dtype)})"
    if isinstance(value, bool | np.bool_):
        return f"true/false ({value})"
    if isinstance(value, int | float | np.number):
        return f"a number ({value})"
    if isinstance(value, str | bytes | np.bytes_):
        return f"text {quoted(value)}"
    return f"a {type(value).__name__}"


def _dtype(dtype: np.dtype) -> str:
    """A dtype in words: text, a compound of (re, im), float64."""
    if dtype.names is not None:
        return f"a compound of ({', '.join(dtype.names)})"
    if dtype.kind in "OSU":
        return "text"
    return str(dtype)

