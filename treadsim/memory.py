"""How much memory a run may plan to use: the memory still available to this process
(``/proc/meminfo``, a cgroup limit, RLIMIT_AS) or ``TREADSIM_MEMORY_LIMIT``, and sizes
written and read as text. Used by :mod:`treadsim.resources`, which re-exports the names."""

from __future__ import annotations

import os
import re

from .errors import TreadsimError

__all__ = ["MEMORY_FRACTION", "MEMORY_LIMIT_ENV", "parse_size", "available_memory",
           "memory_limit", "format_bytes"]

MEMORY_FRACTION = 0.8
"""Share of the machine's available memory a run may plan to use."""
MEMORY_LIMIT_ENV = "TREADSIM_MEMORY_LIMIT"
"""Environment variable that overrides the limit: bytes, or a number with kB/MB/GB/TB
(powers of 1000) or KiB/MiB/GiB/TiB, e.g. ``TREADSIM_MEMORY_LIMIT=2GiB``."""

_SIZE = re.compile(r"\s*([0-9]+(?:\.[0-9]*)?(?:[eE][+-]?[0-9]+)?)\s*([kKMGT]i?B|B)?\s*")
_FACTORS = {"B": 1, "kB": 10**3, "KB": 10**3, "MB": 10**6, "GB": 10**9, "TB": 10**12,
            "KiB": 2**10, "kiB": 2**10, "MiB": 2**20, "GiB": 2**30, "TiB": 2**40}


def parse_size(text: str) -> int:
    """Bytes of ``"2GiB"``, ``"500 MB"``, ``"1e9"`` (powers of 1000 for kB..TB, of 1024
    for KiB..TiB).

    Raises:
        ValueError: anything else.
    """
    m = _SIZE.fullmatch(text[:40])
    if not m or len(text) > 40:
        raise ValueError(f"not a size like '2GiB' or '500 MB' (got {text[:40]!r})")
    return int(float(m.group(1)) * _FACTORS.get(m.group(2) or "B", 1))


def available_memory() -> int | None:
    """Bytes this process may still allocate: MemAvailable of /proc/meminfo (else
    ``os.sysconf``), capped by a cgroup ``memory.max`` and by RLIMIT_AS less the
    process's current size; None when unknown."""
    found: list[int] = []
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    found.append(int(line.split()[1]) * 1024)
                    break
    except (OSError, ValueError, IndexError):
        pass
    if not found:
        try:
            found.append(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            pass
    try:
        with open("/sys/fs/cgroup/memory.max", encoding="ascii") as f:
            cap = f.read().strip()
        if cap != "max":
            with open("/sys/fs/cgroup/memory.current", encoding="ascii") as f:
                found.append(int(cap) - int(f.read().strip()))
    except (OSError, ValueError):
        pass
    try:
        import resource
        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft != resource.RLIM_INFINITY:
            with open("/proc/self/statm", encoding="ascii") as f:
                size = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
            found.append(soft - size)
    except (OSError, ValueError, ImportError):
        pass
    return max(0, min(found)) if found else None


def memory_limit() -> tuple[int | None, str]:
    """The bytes a run may plan to use and where that figure comes from:
    ``TREADSIM_MEMORY_LIMIT`` if set, else MEMORY_FRACTION of :func:`available_memory`
    (None: unknown, no limit).

    Raises:
        TreadsimError: TREADSIM_MEMORY_LIMIT is not a size.
    """
    text = os.environ.get(MEMORY_LIMIT_ENV)
    if text is not None and text.strip():
        try:
            return parse_size(text), f"{MEMORY_LIMIT_ENV}={text.strip()[:40]}"
        except ValueError as exc:
            raise TreadsimError(f"{MEMORY_LIMIT_ENV}: {exc}") from None
    avail = available_memory()
    if avail is None:
        return None, "available memory unknown"
    return int(avail * MEMORY_FRACTION), (f"{MEMORY_FRACTION:.0%} of the "
                                          f"{format_bytes(avail)} available")


def format_bytes(n: int | float) -> str:
    """``1536`` -> ``'1.5 KiB'``."""
    n = float(n)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"):
        if abs(n) < 1024.0 or unit == "EiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.3g} {unit}"
        n /= 1024.0
    return f"{n:.3g} EiB"  # pragma: no cover
