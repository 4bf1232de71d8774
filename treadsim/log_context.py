"""Warnings that name the input they are about: ``with about("lat100_B_alpha.csv"):``.

The analysis functions take arrays and log what they notice (``Magic Formula fit: C at a
bound``) without knowing which file or run the arrays came from; a command that
handles several inputs wraps each one's work in :func:`about`, and every record logged
inside the block reaches the root logger's handlers as ``"<name>: <message>"`` (three
bare warnings for four curves had to be traced by running the files one by one).
Outside a command (no handler on the root logger) the records are left as they are.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["about"]


@contextmanager
def about(name: str) -> Iterator[None]:
    """Prefix ``name: `` to every log record that reaches the root logger's handlers
    while the block runs (each record once, however many handlers it passes)."""
    def prefix(record: logging.LogRecord) -> bool:
        if getattr(record, "treadsim_about", None) != name:
            record.msg = f"{name}: {record.msg}"
            record.treadsim_about = name
        return True

    handlers = list(logging.getLogger().handlers)
    for handler in handlers:
        handler.addFilter(prefix)
    try:
        yield
    finally:
        for handler in handlers:
            handler.removeFilter(prefix)
