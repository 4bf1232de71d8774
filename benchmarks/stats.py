"""Timing helpers: repeats, median and spread, CPU share (a noise indicator)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass
class Timing:
    """Wall times of the repeats of one measurement [s].

    ``spread`` is the relative range ``(max - min) / median``; ``cpu_share`` the CPU time
    the process used during the repeats over (wall time x threads): well below 1 means
    the measurement was descheduled (the machine is shared)."""

    times: list[float]
    cpu_share: float
    thread_times: list[float] = field(default_factory=list)
    extra: dict = field(default_factory=dict)

    @property
    def median(self) -> float:
        return statistics.median(self.times)

    @property
    def spread(self) -> float:
        return relative_spread(self.times)

    @property
    def repeats(self) -> int:
        return len(self.times)


def relative_spread(times: list[float]) -> float:
    """``(max - min) / median`` of a list of times (0 for one time)."""
    med = statistics.median(times)
    return (max(times) - min(times)) / med if med > 0 else 0.0


def time_repeats(run: Callable[[], object], repeats: int, threads: int = 1,
                 setup: Callable[[], object] | None = None) -> Timing:
    """Time ``run()`` ``repeats`` times; ``setup()`` (untimed) before each repeat."""
    times: list[float] = []
    own: list[float] = []
    cpu = 0.0
    for _ in range(repeats):
        if setup is not None:
            setup()
        c0 = time.process_time()
        o0 = time.thread_time()
        t0 = time.perf_counter()
        run()
        t1 = time.perf_counter()
        own.append(time.thread_time() - o0)
        cpu += time.process_time() - c0
        times.append(t1 - t0)
    return Timing(times, cpu / (sum(times) * max(threads, 1)), own)


def repeats_for(estimate: float, budget: float, lo: int = 3, hi: int = 7) -> int:
    """Repeats that fit ``budget`` seconds at ``estimate`` seconds each, within [lo, hi]."""
    if estimate <= 0:
        return hi
    return int(max(lo, min(hi, budget // estimate)))
