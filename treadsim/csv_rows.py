"""The rows of a CSV file, read within bounds: the first step of every CSV reader.

:func:`read_rows` reads a UTF-8 CSV file (a byte-order mark is accepted) into its header
and data rows, skipping blank lines and ``#`` comment lines, each row with the line it
starts on. It refuses, in one line naming the file and the line:

* a line longer than :data:`MAX_LINE_CHARS` characters (read no further than that);
* more than :data:`MAX_ROWS` data rows (the count of lines is given; the rest of the file
  is only counted, not parsed);
* bytes that are not UTF-8.

Dialects (European lab exports): the cell separator is ``,``, ``;`` or a tab, detected
from the header and the first data rows (:func:`detect_separator`): the one that splits
the header into two or more cells and every sampled row into as many; ``,`` when none
or only ``,`` does. In a file separated by ``;`` or tabs the decimal mark is detected
from the numbers themselves (:data:`DECIMALS`): ``4,5`` is 4.5 when no number of the file
is written with a point, and a file that writes numbers both ways is refused at the
first cell that differs. ``decimal`` given (the ``--decimal`` option) fixes the mark.
What could be misread is refused in one line instead: a decimal comma in a file
separated by commas (``1,234`` is one number or two cells), a header that splits as well
on two separators, a number with a point in a decimal-comma file (``1.234``: a thousands
separator?). Cells are handed on with a decimal point (``4,5`` becomes ``4.5``), so every
reader parses them with :func:`parse_number`.

Reading is linear in the file size. :func:`parse_number` is the number syntax of a cell.
"""

from __future__ import annotations

import codecs
import csv
import dataclasses
import io
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from .errors import TreadsimError
from .quoting import quoted

__all__ = ["MAX_ROWS", "MAX_LINE_CHARS", "SEPARATORS", "DECIMALS", "CsvRows", "read_rows",
           "detect_separator", "parse_number", "not_a_number"]

MAX_ROWS = 100_000
"""Most data rows a CSV file may have (a measured sweep has tens to thousands)."""

MAX_LINE_CHARS = 10_000
"""Most characters in one line of a CSV file."""

SEPARATORS = (",", ";", "\t")
"""Cell separators read (detected, :func:`detect_separator`)."""

DECIMALS = (".", ",")
"""Decimal marks read: ``.`` always; ``,`` in files separated by ``;`` or tabs."""

SAMPLE_ROWS = 20
"""Data rows (after the header) the separator is detected on."""

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_NON_FINITE = re.compile(r"[+-]?(?:inf|infinity|nan)", re.IGNORECASE)
_DECIMAL_COMMA = re.compile(r"[+-]?\d+,\d+")
_COMMA_NUMBER = re.compile(r"[+-]?(?:\d+,\d*|,\d+)(?:[eE][+-]?\d+)?")
_POINT_NUMBER = re.compile(r"[+-]?(?:\d+\.\d*|\.\d+)(?:[eE][+-]?\d+)?")
_CHUNK = 1 << 20

ErrorFactory = Callable[[str], TreadsimError]
"""Builds the error a reader raises from its one-line message (file and line included)."""


@dataclass(frozen=True)
class CsvRows:
    """A CSV file's header and data rows (comments and blank lines left out).

    Attributes:
        path: the file.
        header: the cells of the first row, stripped.
        header_line: its line number (1-based).
        rows: the data rows, each a list of cells as written.
        lines: the line number of each data row, same length as ``rows``.
        separator: the cell separator (one of :data:`SEPARATORS`).
        decimal: the decimal mark of the file (one of :data:`DECIMALS`); the cells of
            ``rows`` are written with a point whatever it is.
    """

    path: Path
    header: list[str]
    header_line: int
    rows: list[list[str]]
    lines: list[int]
    separator: str = ","
    decimal: str = "."

    def at(self, line: int, column: int | None = None) -> str:
        """``"<path>:<line>:"`` (or ``"<path>:<line>:<column>:"``, 1-based) for a message."""
        return f"{self.path}:{line}:" if column is None else f"{self.path}:{line}:{column}:"


def read_rows(path: Path, error: ErrorFactory, decimal: str | None = None) -> CsvRows:
    """The header and data rows of the CSV file ``path`` (see the module docstring).

    Args:
        path: the CSV file.
        error: makes the exception to raise from a message (which names the file).
        decimal: the decimal mark, ``"."`` or ``","``; None: detected.

    Raises:
        FileNotFoundError is not raised: a missing file is ``error("file not found: ...")``,
        as every other problem (no header, no data row, too long, too many rows, not UTF-8).
    """
    try:
        fh = open(path, "rb")  # noqa: SIM115 - closed below; bytes so lines are bounded
    except FileNotFoundError:
        raise error(f"file not found: {path}") from None
    except IsADirectoryError:
        raise error(f"{path} is a folder, not a CSV file") from None
    except OSError as exc:
        raise error(f"cannot read {path} ({exc.strerror or exc})") from None
    if decimal is not None and decimal not in DECIMALS:
        raise error(f"the decimal mark must be '.' or ',' (got {quoted(decimal)})")
    with fh:
        fh = _lines_ended_by_newline(path, fh, error)
        separator = detect_separator(path, fh, error)
        fh.seek(0)
        if decimal == "," and separator == ",":
            raise error(f"{path}: a decimal comma in a file whose cells are separated by "
                        "commas is ambiguous ('1,234' is one number or two cells): separate "
                        "the cells with ';' or write the decimals with '.'")
        table = _parse(path, fh, error, separator)
    return table if separator == "," else _with_decimal(table, decimal, error)


CR_ONLY_MAX_BYTES = 64 * 2**20
"""Largest file with lines ended by a carriage return alone that is read (whole, to
convert its line ends)."""


def _lines_ended_by_newline(path: Path, fh: BinaryIO, error: ErrorFactory) -> BinaryIO:
    """``fh``, or for a file whose lines end in a carriage return alone (classic Mac
    OS; no newline in its first 64 KiB) its bytes with those as newlines (read whole, at
    most :data:`CR_ONLY_MAX_BYTES`)."""
    head = fh.read(65536)
    fh.seek(0)
    if b"\r" not in head or b"\n" in head:
        return fh
    data = fh.read(CR_ONLY_MAX_BYTES + 1)
    if len(data) > CR_ONLY_MAX_BYTES:
        raise error(f"{path}: lines ended by a carriage return alone, in a file larger than "
                    f"{CR_ONLY_MAX_BYTES // 2**20} MiB (convert its line ends to newlines)")
    return io.BytesIO(data.replace(b"\r", b"\n"))


def detect_separator(path: Path, fh: BinaryIO, error: ErrorFactory) -> str:
    """The cell separator of the open CSV file ``fh`` (read from its start; see the
    module docstring), from its header and first :data:`SAMPLE_ROWS` data rows."""
    sample: list[str] = []
    for text in _Lines(path, fh, error):
        stripped = text.strip()
        if stripped and not stripped.startswith("#"):
            sample.append(text)
            if len(sample) > SAMPLE_ROWS:
                break
    if not sample:
        return ","
    fits = []
    for sep in SEPARATORS:
        try:
            counts = [_filled(row) for row in csv.reader(sample, delimiter=sep,
                                                         skipinitialspace=True)]
        except csv.Error as exc:
            raise error(f"{path}: not valid CSV ({exc})") from None
        if counts[0] >= 2 and all(c == counts[0] for c in counts[1:]):
            fits.append(sep)
    others = [s for s in fits if s != ","]
    if len(others) == 1 and "," not in fits:
        return others[0]
    if len(fits) > 1:
        names = " and ".join("tab" if s == "\t" else repr(s) for s in fits)
        raise error(f"{path}: the header and first rows split as well on {names}: the "
                    "cell separator is ambiguous (use one separator only)")
    return ","


def _filled(row: list[str]) -> int:
    """The number of cells of ``row`` up to its last non-empty one (a trailing separator
    adds none)."""
    n = len(row)
    while n and not row[n - 1].strip():
        n -= 1
    return n


def _with_decimal(table: CsvRows, decimal: str | None, error: ErrorFactory) -> CsvRows:
    """``table`` (separated by ``;`` or tabs) with its decimal mark found or checked and
    every decimal-comma number rewritten with a point."""
    comma = point = None                          # (line, column, cell) of the first one
    for row, line in zip(table.rows, table.lines, strict=True):
        for col, cell in enumerate(row):
            text = cell.strip()
            if comma is None and _COMMA_NUMBER.fullmatch(text):
                comma = (line, col, text)
            elif point is None and _POINT_NUMBER.fullmatch(text):
                point = (line, col, text)
        if comma and point:
            break
    if decimal is None:
        if comma and point:
            first, other = sorted((comma, point))
            mark = "comma" if first is comma else "point"
            raise error(f"{table.at(other[0], other[1] + 1)} {quoted(other[2])} is written "
                        f"with another decimal mark than {quoted(first[2])} on line "
                        f"{first[0]} (a decimal {mark}): the file mixes decimal commas and "
                        "points (use one, or --decimal)")
        decimal = "," if comma else "."
    if decimal == "." or comma is None and point is None:
        return dataclasses.replace(table, decimal=decimal)
    if point is not None:
        raise error(f"{table.at(point[0], point[1] + 1)} {quoted(point[2])} has a decimal "
                    "point in a file of decimal commas (a thousands separator? write "
                    f"{quoted(point[2].replace('.', ''))} or {quoted(point[2].replace('.', ','))})")
    rows = [[_pointed(c) for c in row] for row in table.rows]
    return dataclasses.replace(table, rows=rows, decimal=",")


def _pointed(cell: str) -> str:
    """A decimal-comma number with a point (``4,5`` -> ``4.5``); other cells unchanged."""
    text = cell.strip()
    return text.replace(",", ".") if _COMMA_NUMBER.fullmatch(text) else cell


def _parse(path: Path, fh: BinaryIO, error: ErrorFactory, separator: str = ",") -> CsvRows:
    numbered = _Lines(path, fh, error)
    reader = csv.reader(numbered, delimiter=separator,
                        skipinitialspace=True)   # '1, "2"': 2 quoted
    header: list[str] | None = None
    header_line = last = 0
    rows: list[list[str]] = []
    lines: list[int] = []
    try:
        for row in reader:
            first, last = last + 1, reader.line_num    # a quoted cell may span lines
            if not row or (len(row) == 1 and not row[0].strip()):
                continue
            if row[0].lstrip().startswith("#"):
                continue
            if header is None:
                header, header_line = [c.strip() for c in row], first
                continue
            if len(rows) == MAX_ROWS:
                total = numbered.count_rest()
                raise error(f"{path}: has {total} lines, more than the {MAX_ROWS} data rows "
                            "a table may hold (thin the sweep or split the file)")
            rows.append(row)
            lines.append(first)
    except csv.Error as exc:
        raise error(f"{path}:{numbered.line}: not valid CSV ({exc})") from None
    if header is None or not rows:
        raise error(f"{path} needs a header line and at least one data row")
    return CsvRows(path=path, header=header, header_line=header_line, rows=rows, lines=lines,
                   separator=separator)


class _Lines:
    """The text lines of a binary file, each at most :data:`MAX_LINE_CHARS` characters,
    decoded from UTF-8 (a leading byte-order mark dropped), numbered from 1."""

    def __init__(self, path: Path, fh: BinaryIO, error: ErrorFactory) -> None:
        self.path, self.fh, self.error = path, fh, error
        self.line = 0                    # number of the last line handed out

    def __iter__(self) -> Iterator[str]:
        return self

    def __next__(self) -> str:
        raw = self.fh.readline(4 * MAX_LINE_CHARS + 1)   # UTF-8: <= 4 bytes a character
        if not raw:
            raise StopIteration
        self.line += 1
        if self.line == 1 and raw.startswith(codecs.BOM_UTF8):
            raw = raw[len(codecs.BOM_UTF8):]
        if len(raw) > 4 * MAX_LINE_CHARS and not raw.endswith(b"\n"):
            raise self._too_long()
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise self.error(f"{self.path}:{self.line}: is not UTF-8 text (byte "
                             f"0x{raw[exc.start]:02x} at byte {exc.start + 1} of the "
                             "line)") from None
        if len(text) > MAX_LINE_CHARS and len(text.rstrip("\r\n")) > MAX_LINE_CHARS:
            raise self._too_long()
        return text

    def _too_long(self) -> TreadsimError:
        return self.error(f"{self.path}:{self.line}: line longer than {MAX_LINE_CHARS} "
                          "characters (is this a CSV file?)")

    def count_rest(self) -> int:
        """The total number of lines: those read so far and the rest, only counted."""
        n, last = self.line, b"\n"
        while chunk := self.fh.read(_CHUNK):
            n += chunk.count(b"\n")
            last = chunk[-1:]
        return n + (last != b"\n")


def parse_number(cell: str) -> float | None:
    """The value of a cell in the usual float syntax (``-1.5``, ``2e-3``, ``.5``), ``inf``
    or ``nan`` included; None for anything else (``1_000``, ``4,5``, ``0x10``, text)."""
    text = cell.strip()
    if _NUMBER.fullmatch(text) or _NON_FINITE.fullmatch(text):
        return float(text)
    return None


def not_a_number(cell: str) -> str:
    """``"(got '4,5': a decimal comma? use '4.5')"`` -- what a bad cell was, clipped."""
    text = cell.strip()
    hint = (f": a decimal comma? use {text.replace(',', '.')!r}"
            if _DECIMAL_COMMA.fullmatch(text) else "")
    return f"(got {quoted(text)}{hint})"
