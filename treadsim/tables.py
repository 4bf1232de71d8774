"""CSV tables whose header names each column's quantity and unit: ``x [mm], y [mm], p [kPa]``.

:func:`read_table` reads the files a scenario names (pressure maps), converting values
to SI (:func:`table_columns` does the same for rows already read);
:func:`read_compound_column` reads a table of compounds (such as ``treadsim characterize``
writes), each file read within the bounds of :mod:`treadsim.csv_rows`; :func:`write_text`
and :func:`write_columns` write tables atomically, cells formatted by :func:`format_cell`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import units as u
from .csv_rows import CsvRows, not_a_number, parse_number, read_rows
from .errors import ScenarioError, TreadsimError, did_you_mean, shorten
from .quoting import clipped, quoted

__all__ = ["read_table", "table_columns", "header_columns", "read_compound_column",
           "read_optional_compound_column", "MAX_COMPOUND_VALUE", "format_cell", "write_text",
           "write_columns"]

_COLUMN = re.compile(r"^\s*([^\[\]]+?)\s*(?:\[\s*([^\]]*)\s*\])?\s*$")
MAX_UNIT_CHARS = 100
"""Most characters of a unit in a CSV header (``N*m``, ``mm^3/(N*m)``)."""


def read_table(path: Path, columns: dict[str, u.Dimension | None],
               key: str | None = None,
               limits: Mapping[str, float] | None = None) -> dict[str, NDArray[np.float64]]:
    """Read the named ``columns`` of a CSV file into SI float arrays.

    The file is read within the bounds of :func:`treadsim.csv_rows.read_rows` (at most
    :data:`~treadsim.csv_rows.MAX_ROWS` data rows, lines of at most
    :data:`~treadsim.csv_rows.MAX_LINE_CHARS` characters, UTF-8 with or without a
    byte-order mark).

    Args:
        path: the CSV file.
        columns: column name -> its dimension (None: dimensionless, no unit needed).
        key: dotted scenario key that names this file, for messages.
        limits: column name -> largest magnitude accepted in SI units (optional).

    Raises:
        ScenarioError: missing file or column, unknown unit, a cell that is not a number
            or not finite (or overflows in SI units, or exceeds its limit), named by
            ``file:line:column:`` and its row in the table (the header is row 1; comment
            and blank lines are not rows).
    """
    table = read_rows(Path(path), lambda message: ScenarioError(message, key=key))
    return table_columns(table, columns, key, limits)


def header_columns(table: CsvRows, key: str | None = None) -> dict[str, tuple[int, str]]:
    """Column name -> (index, unit text) of the header of ``table``; ``name [unit]``
    cells (a cell without ``[...]`` has no unit). A name given twice is refused."""
    header: dict[str, tuple[int, str]] = {}
    for i, cell in enumerate(table.header):
        m = _COLUMN.match(cell)
        if not m:
            continue
        name, unit = m.group(1), (m.group(2) or "").strip()
        if name in header:
            raise ScenarioError(f"{table.at(table.header_line)} column {quoted(name)} appears "
                                f"twice in the header (columns {header[name][0] + 1} and "
                                f"{i + 1})", key=key)
        header[name] = (i, unit)
    return header


def table_columns(table: CsvRows, columns: dict[str, u.Dimension | None],
                  key: str | None = None,
                  limits: Mapping[str, float] | None = None) -> dict[str, NDArray[np.float64]]:
    """The named ``columns`` of ``table`` as SI float arrays (see :func:`read_table`)."""
    where = str(table.path)
    header = header_columns(table, key)
    out: dict[str, NDArray[np.float64]] = {}
    for name in columns:
        if name not in header:
            found = clipped(", ".join(repr(c) for c in table.header))
            raise ScenarioError(f"{where} has no column {name!r} (header: {found})", key=key)
    width = len(table.header)
    for k, (row, line) in enumerate(zip(table.rows, table.lines, strict=True)):
        if len(row) > width and any(c.strip() for c in row[width:]):
            raise ScenarioError(f"{table.at(line)} row {k + 2} has {len(row)} cells but the "
                                f"header {width} (a decimal comma? the decimal point is '.')",
                                key=key)
    for name, dim in columns.items():
        col, unit = header[name]
        scale, si_unit = 1.0, ""
        if dim is not None:
            if not unit:
                raise ScenarioError(f"{where}: column {name!r} needs a unit, e.g. "
                                    f"'{name} [{dim.example.split(' ', 1)[1]}]'", key=key)
            if len(unit) > MAX_UNIT_CHARS:
                raise ScenarioError(f"{where}: column {name!r} unit of {len(unit)} "
                                    f"characters; a unit has at most {MAX_UNIT_CHARS}",
                                    key=key)
            try:
                scale = u.to_si(f"1 {unit}", dim)
            except ValueError as exc:
                raise ScenarioError(f"{where}: column {name!r} unit [{shorten(unit)}] {exc}",
                                    key=key) from None
            si_unit = f" {dim.si_unit}"
        limit = math.inf if limits is None else limits.get(name, math.inf)
        values = np.empty(len(table.rows), dtype=np.float64)
        for k, (row, line) in enumerate(zip(table.rows, table.lines, strict=True)):
            cell = row[col] if col < len(row) else ""
            v = parse_number(cell)
            at = f"{table.at(line, col + 1)} row {k + 2}, column {name!r}"  # header: row 1
            if v is None:
                got = (not_a_number(cell) if col < len(row) else
                       f"(got nothing: the row has {len(row)} cell(s))")
                raise ScenarioError(f"{at} is not a number {got}", key=key)
            if not math.isfinite(v):
                raise ScenarioError(f"{at} is not finite (got {quoted(cell.strip())})", key=key)
            v *= scale
            if not math.isfinite(v):
                raise ScenarioError(f"{at} overflows in SI units ({quoted(cell.strip())} "
                                    f"{unit} is beyond the float range in{si_unit})", key=key)
            if abs(v) > limit:
                raise ScenarioError(f"{at}: expected |{name}| <= {limit:g}{si_unit}, found "
                                    f"{v:.6g}{si_unit}", key=key)
            values[k] = v
        out[name] = values
    return out


def read_compound_column(path: Path, column: str) -> tuple[dict[str, float], str]:
    """compound -> value of ``column`` from a CSV file with a header (units in [...]), and
    the column's unit.

    A unit with alternatives, ``[N/rad|N]`` as ``characterize`` writes it (the first for
    slip_angle rows, the second for slip_ratio rows), is resolved by the table's ``slip``
    column when all rows have the same kind of slip. The file is read within the bounds
    of :func:`treadsim.csv_rows.read_rows`.

    Raises:
        TreadsimError: missing file or column, a cell that is not a finite number (or
            larger than :data:`MAX_COMPOUND_VALUE`), a compound listed twice; named by
            ``file:line:column``.
    """
    table = read_rows(Path(path), _plain_error)
    names = [c.split("[", 1)[0].strip() for c in table.header]
    units = [c.split("[", 1)[1].rsplit("]", 1)[0].strip() if "[" in c else ""
             for c in table.header]
    for need in ("compound", column):
        if need not in names:
            hint = did_you_mean(need, [n for n in names if n])
            raise TreadsimError(f"{path}: no column {need!r}{hint} (header: "
                                f"{clipped(', '.join(n for n in names if n), 200)})")
    ic, iv = names.index("compound"), names.index(column)
    out: dict[str, float] = {}
    for k, (row, lineno) in enumerate(zip(table.rows, table.lines, strict=True)):
        name = row[ic].strip() if ic < len(row) else ""
        cell = row[iv].strip() if iv < len(row) else ""
        at = f"{table.at(lineno, iv + 1)} row {k + 2}, column {column!r}"
        value = parse_number(cell)
        if value is None:
            raise TreadsimError(f"{at} is not a number {not_a_number(cell)}")
        if not math.isfinite(value):
            raise TreadsimError(f"{at} is not finite (got {quoted(cell)})")
        if abs(value) > MAX_COMPOUND_VALUE:
            raise TreadsimError(f"{at}: expected |{column}| <= {MAX_COMPOUND_VALUE:g}, "
                                f"found {value:.6g}")
        if name in out:
            raise TreadsimError(f"{table.at(lineno, ic + 1)} compound {quoted(name)} "
                                "appears twice")
        out[name] = value
    unit = units[iv]
    if "|" in unit:
        isl = names.index("slip") if "slip" in names else -1
        kinds = {r[isl].strip() if 0 <= isl < len(r) else "" for r in table.rows}
        choices = unit.split("|")
        if kinds == {"slip_angle"}:
            unit = choices[0]
        elif kinds == {"slip_ratio"} and len(choices) > 1:
            unit = choices[1]
    return out, unit


MAX_COMPOUND_VALUE = 1e100
"""Largest magnitude of a value in a table of compounds: far beyond any physical value in
SI units, small enough that the correlations of :func:`treadsim.analysis.compare_rankings`
(sums of squares and products over the compounds) cannot overflow."""


def _plain_error(message: str) -> TreadsimError:
    return TreadsimError(message)


def read_optional_compound_column(path: Path, column: str,
                                  like: dict[str, float]) -> dict[str, float] | None:
    """``column`` of the table (e.g. ``stiffness_stderr``) for the compounds of ``like``,
    or None if the table has no such column or a cell is not a finite number."""
    try:
        values, _ = read_compound_column(path, column)
    except TreadsimError:
        return None
    return values if set(like) <= set(values) else None


def format_cell(v: Any) -> str:
    """A CSV cell: empty for None, 10 significant digits (no ``-0``) for a float, else
    the text with commas replaced by semicolons."""
    if v is None:
        return ""
    if isinstance(v, float | np.floating):
        return "nan" if not math.isfinite(v) else f"{float(v) + 0.0:.10g}"   # no "-0"
    return str(v).replace(",", ";")


def write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` (parents created) whole or not at all: a unique
    temporary file beside it, then a rename (:func:`treadsim.output_paths.publish_bytes`)."""
    from .output_paths import publish_bytes

    publish_bytes(text.encode("utf-8"), path, overwrite=True)


def write_columns(path: Path, columns: dict[str, tuple[NDArray[np.float64], str]],
                  comment: str = "") -> None:
    """Write equal-length columns ``name -> (values, unit)`` to ``path``, whole or not
    at all (built in memory, then :func:`treadsim.output_paths.publish_bytes`).

    A ``.h5``/``.hdf5`` path gets one float64 dataset per column with a ``units``
    attribute and the ``comment`` as the root ``description``; any other path a CSV file
    with a ``# comment`` line and the header ``name [unit], ...``.
    """
    if path.suffix.lower() in (".h5", ".hdf5"):
        import h5py

        from .output_paths import publish_bytes

        with h5py.File(f"treadsim-columns-{id(columns)}.h5", "w", driver="core",
                       backing_store=False) as fh:
            fh.attrs["description"] = comment
            for name, (values, unit) in columns.items():
                ds = fh.create_dataset(name, data=np.asarray(values, dtype=np.float64))
                ds.attrs["units"] = unit
            fh.flush()
            image = bytes(fh.id.get_file_image())
        publish_bytes(image, path, overwrite=True)
        return
    names = list(columns)
    lines = [f"# {comment}"] if comment else []
    lines.append(", ".join(f"{n} [{columns[n][1]}]" for n in names))
    n = len(next(iter(columns.values()))[0])
    for i in range(n):
        lines.append(", ".join(format_cell(float(columns[c][0][i])) for c in names))
    write_text(path, "\n".join(lines) + "\n")
