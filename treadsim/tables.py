"""CSV files whose header names each column's quantity and unit: ``x [mm], y [mm], p [kPa]``.

Used for pressure maps (and measured curves). Values are converted to SI on reading.
"""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from . import units as u
from .errors import ScenarioError

__all__ = ["read_table"]

_COLUMN = re.compile(r"^\s*([^\[\]]+?)\s*(?:\[\s*([^\]]*)\s*\])?\s*$")


def read_table(path: Path, columns: dict[str, u.Dimension | None],
               key: str | None = None) -> dict[str, NDArray[np.float64]]:
    """Read the named ``columns`` of a CSV file into SI float arrays.

    Args:
        path: the CSV file.
        columns: column name -> its dimension (None: dimensionless, no unit needed).
        key: dotted scenario key that names this file, for messages.

    Raises:
        ScenarioError: missing file or column, unknown unit, non-numeric or NaN cell.
    """
    where = str(path)
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    except FileNotFoundError:
        raise ScenarioError(f"file not found: {where}", key=key) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"cannot read {where} ({exc})", key=key) from None
    if len(rows) < 2:
        raise ScenarioError(f"{where} needs a header line and at least one data row",
                            key=key)
    header: dict[str, tuple[int, str]] = {}
    for i, cell in enumerate(rows[0]):
        m = _COLUMN.match(cell)
        if m:
            header[m.group(1)] = (i, (m.group(2) or "").strip())
    out: dict[str, NDArray[np.float64]] = {}
    for name, dim in columns.items():
        if name not in header:
            found = ", ".join(repr(c.strip()) for c in rows[0])
            raise ScenarioError(f"{where} has no column {name!r} (header: {found})", key=key)
        col, unit = header[name]
        scale = 1.0
        if dim is not None:
            if not unit:
                raise ScenarioError(f"{where}: column {name!r} needs a unit, e.g. "
                                    f"'{name} [{dim.example.split(' ', 1)[1]}]'", key=key)
            try:
                scale = u.to_si(f"1 {unit}", dim)
            except ValueError as exc:
                raise ScenarioError(f"{where}: column {name!r} unit [{unit}] {exc}",
                                    key=key) from None
        values = []
        for lineno, row in enumerate(rows[1:], start=2):
            try:
                v = float(row[col])
            except (IndexError, ValueError):
                cell = row[col] if col < len(row) else ""
                raise ScenarioError(f"{where}: row {lineno}, column {name!r} is not a number "
                                    f"(got {cell!r})", key=key) from None
            if not math.isfinite(v):
                raise ScenarioError(f"{where}: row {lineno}, column {name!r} is not finite "
                                    f"(got {row[col]!r})", key=key)
            values.append(v * scale)
        out[name] = np.asarray(values, dtype=np.float64)
    return out
