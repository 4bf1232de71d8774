"""Description of the machine, the software and the state of the working tree."""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def _cpuinfo() -> dict:
    info: dict = {}
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return info
    for line in text.splitlines():
        if ":" not in line:
            continue
        key, value = (s.strip() for s in line.split(":", 1))
        if key == "model name" and "model_name" not in info:
            info["model_name"] = value
        elif key == "cpu MHz" and "cpu_mhz" not in info:
            info["cpu_mhz"] = float(value)
        elif key == "flags" and "simd" not in info:
            flags = set(value.split())
            info["simd"] = [f for f in ("sse4_2", "avx", "avx2", "fma", "avx512f") if f in flags]
            info["hypervisor"] = "hypervisor" in flags
    return info


def _lscpu() -> dict:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return {}
    keep = ("Model name", "CPU(s)", "Thread(s) per core", "Core(s) per socket", "Socket(s)",
            "L1d cache", "L2 cache", "L3 cache", "Hypervisor vendor")
    res = {}
    for line in out.splitlines():
        if ":" in line:
            k, v = (s.strip() for s in line.split(":", 1))
            if k in keep:
                res[k] = v
    return res


def _git(*args: str) -> str:
    try:
        return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True,
                              timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def kernels_sha256(folder: Path | None = None) -> str:
    """sha256 over the kernel sources (``kernels/*.py`` or a given folder), sorted by name."""
    import hashlib

    folder = folder or REPO / "kernels"
    h = hashlib.sha256()
    for f in sorted(folder.glob("*.py")):
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def describe() -> dict:
    import llvmlite
    import numba
    import numpy

    try:
        import treadsim

        treadsim_version = treadsim.__version__
    except Exception as exc:  # the package is being edited by others: record, go on
        treadsim_version = f"import failed: {type(exc).__name__}: {exc}"
    status = _git("status", "--porcelain", "--", "kernels", "treadsim")
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {
        "date_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "cpu": _cpuinfo(),
        "lscpu": _lscpu(),
        "logical_cpus": os.cpu_count(),
        "usable_cpus": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
        else None,
        "platform": platform.platform(),
        "python": sys.version.split()[0],
        "numpy": numpy.__version__,
        "numba": numba.__version__,
        "llvmlite": llvmlite.__version__,
        "treadsim": treadsim_version,
        "numba_num_threads": numba.config.NUMBA_NUM_THREADS,
        "git_commit": _git("rev-parse", "HEAD"),
        "git_uncommitted_in_kernels_and_treadsim": status.splitlines() if status else [],
        "load_average_at_start": load,
        "working_tree_kernels_sha256_at_start": kernels_sha256(),
    }


def threading_layer() -> str | None:
    import numba

    try:
        return numba.threading_layer()
    except ValueError:
        return None


def busy_cores(interval: float = 1.0) -> float | None:
    """CPU in use over ``interval`` seconds, in cores, from /proc/stat (this process idle)."""
    def sample():
        with open("/proc/stat") as f:
            fields = [float(v) for v in f.readline().split()[1:]]
        idle = fields[3] + (fields[4] if len(fields) > 4 else 0.0)
        return sum(fields), idle

    try:
        t0, i0 = sample()
        time.sleep(interval)
        t1, i1 = sample()
    except OSError:
        return None
    total = t1 - t0
    return (os.cpu_count() or 1) * (1.0 - (i1 - i0) / total) if total > 0 else None


def wait_idle(limit_s: float, threshold: float = 0.3) -> dict:
    """Wait up to ``limit_s`` s for other work to use less than ``threshold`` cores."""
    t0 = time.perf_counter()
    load = busy_cores()
    while load is not None and load > threshold and time.perf_counter() - t0 < limit_s:
        load = busy_cores()
    return {"waited_s": time.perf_counter() - t0, "busy_cores_before_start": load,
            "threshold_cores": threshold}
