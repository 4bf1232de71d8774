"""Warnings that name the input they are about: ``with about("lat100_B_alpha.csv"):``.

The analysis functions take arrays and log what they notice (``Magic Formula fit: C at a
bound``) without knowing which file or run the arrays came from; a command that
handles several inputs wraps each one's work in :func:`about`, and every record logged
inside the block reaches the root logger's handlers as ``"<name>: <message>"`` (three
bare warnings for four curves had to be traced by running the files one by one). Blocks
nest outermost first (``"run 3: B.csv: ..."``). Outside a command (no handler on the
root logger) the records are left as they are.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["about"]

_names: list[str] = []
"""The names of the blocks open now, outermost first."""


def _prefix(record: logging.LogRecord) -> bool:
    """Handler filter: the record's message, formatted, after the open blocks' names
    (once, however many handlers or blocks it passes)."""
    if _names and not getattr(record, "treadsim_about", False):
        record.msg = ": ".join([*_names, record.getMessage()])
        record.args = ()            # formatted already: a '%' in a name stays as it is
        record.treadsim_about = True
    return True


@contextmanager
def about(name: str) -> Iterator[None]:
    """Prefix ``name: `` to every log record that reaches the root logger's handlers
    while the block runs."""
    handlers = list(logging.getLogger().handlers)
    for handler in handlers:
        handler.addFilter(_prefix)
    _names.append(name)
    try:
        yield
    finally:
        _names.pop()
        for handler in handlers:
            handler.removeFilter(_prefix)
