"""Errors that reach the user as one line: file, dotted key, what was expected, what was found."""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable

from .quoting import QUOTE_LIMIT, quoted, shorten

__all__ = ["TreadsimError", "ScenarioError", "ResultsFileError", "did_you_mean", "shorten",
           "quoted", "QUOTE_LIMIT"]



class TreadsimError(Exception):
    """Base class of the errors treadsim reports to users without a traceback."""


class ScenarioError(TreadsimError):
    """A mistake in a scenario file (or in a scenario built from Python).

    ``str(err)`` is the one line the command prints, for example
    ``scenarios/wet.toml:17: tread.kb must be > 0 N/m^2 (got -1.2e+05 N/m^2)``.
    """

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None,
                 line: int | None = None) -> None:
        self.file = file
        self.key = key
        self.line = line
        self.detail = message
        super().__init__(self._format())

    @property
    def what(self) -> str:
        """The key and the detail, without file and line: ``"friction.mu must be in (0, 5]
        (got 7.0)"`` (no space before a comma: ``"machine.track_radius, disk_radius and
        ..."``). For a message that quotes this error in another."""
        if not self.key:
            return self.detail
        return f"{self.key}{'' if self.detail[:1] in ',;' else ' '}{self.detail}"

    def _format(self) -> str:
        where = ""
        if self.file:
            where = f"{self.file}:{self.line}: " if self.line else f"{self.file}: "
        return f"{where}{self.what}"

    def located(self, file: str | None, line: int | None = None) -> ScenarioError:
        """The same error attributed to ``file`` (and ``line``, if not already known)."""
        return ScenarioError(self.detail, file=file or self.file, key=self.key,
                             line=self.line or line)


class ResultsFileError(TreadsimError):
    """A file given as a treadsim results file that is not a well-formed one.

    ``str(err)`` is the one line the command prints: the file, the HDF5 path of the
    attribute or dataset (``/tests/sweep/Fy``, ``/tests/sweep@kind``), what was expected
    and what was found, e.g. ``out.h5: /tests/sweep/Fy: expected 1-D numbers of length 4
    (the points of the test), found shape (2, 4)``.
    """

    def __init__(self, file: str, detail: str, *, where: str | None = None) -> None:
        self.file = file
        self.where = where
        self.detail = detail
        super().__init__(f"{file}: {where}: {detail}" if where else f"{file}: {detail}")


_COMMA_NUMBER = re.compile(r"\s*([-+]?\d+),(\d+)\s*")


def comma_hint(value: object, sep: str = ": ") -> str:
    """``": a decimal comma? use 1.2"`` for a string that is a number written with a
    decimal comma (``"1,2"``), else ``""``; three digits after the comma may be a
    thousands separator: ``": a decimal comma? use 1.234 (or 1234)"``."""
    m = _COMMA_NUMBER.fullmatch(value) if isinstance(value, str) else None
    if m is None:
        return ""
    whole, part = m.groups()
    grouped = f" (or {whole}{part})" if len(part) == 3 else ""
    return f"{sep}a decimal comma? use {whole}.{part}{grouped}"


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """``"; did you mean 'x'?"`` for the closest of ``choices``, or ``""``."""
    match = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f"; did you mean {match[0]!r}?" if match else ""


