"""Self-describing HDF5 results: ``write_result`` and ``read_result``.

Layout (the contract):

* root attributes ``treadsim_version``, ``scenario`` (the TOML text as read),
  ``scenario_sha256``, ``scenario_name``, ``created``, ``status``, ``message``,
  ``compile_time`` and ``run_time`` [s];
* ``/tests/<name>/`` with attributes ``kind``, ``method``, ``swept`` (comma-separated
  input names), ``status``, ``message``, ``run_time``, and the 1-D datasets of
  :data:`treadsim.result.SERIES`, each with ``units`` and ``description``. The sweep
  axis (each swept input; ``point`` when nothing is swept) or, for transients, the
  ``distance`` (and ``time``) is attached to every dataset as a dimension scale;
* optional ``/tests/<name>/fields/``: ``x``, ``y`` and the patch fields of
  :class:`treadsim.result.ContactFields`.

Files are written to a temporary name beside the target and renamed into place, so
an interrupted or failed write never leaves a truncated file.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

import h5py
import numpy as np

from .result import SERIES, ContactFields, Result, RunStats, Status, TestKind, TestResult

__all__ = ["write_result", "read_result"]


def write_result(result: Result, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write ``result`` to ``path`` atomically.

    Raises:
        FileExistsError: ``path`` exists and ``overwrite`` is False.
    """
    target = Path(path)
    if target.exists() and not overwrite:
        raise FileExistsError(f"{target} exists; pass overwrite=True (--overwrite) to replace it")
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(f".{target.name}.tmp-{os.getpid()}")
    try:
        with h5py.File(tmp, "w-") as f:
            _write_root(f, result)
            tests = f.create_group("tests")
            for t in result.tests:
                _write_test(tests.create_group(t.name), t, result.stats.test_times.get(t.name))
        if overwrite:
            os.replace(tmp, target)
        else:
            _publish_new(tmp, target)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
    return target


def _publish_new(tmp: Path, target: Path) -> None:
    """Move the finished ``tmp`` to ``target`` only if ``target`` still does not exist.

    A hard link fails atomically on an existing name, so a file that another process
    created after the check above is never replaced; where the file system has no hard
    links the check and the rename are as close together as Python allows."""
    try:
        os.link(tmp, target)
    except FileExistsError:
        raise FileExistsError(
            f"{target} exists; pass overwrite=True (--overwrite) to replace it") from None
    except OSError:         # no hard links here (some network and FAT file systems)
        if target.exists():
            raise FileExistsError(
                f"{target} exists; pass overwrite=True (--overwrite) to replace it") from None
        os.replace(tmp, target)


def _write_root(f: h5py.File, r: Result) -> None:
    attrs = {"treadsim_version": r.treadsim_version, "scenario": r.scenario_text,
             "scenario_sha256": r.scenario_sha256, "scenario_name": r.scenario_name,
             "created": r.created, "status": str(r.status), "message": r.message,
             "compile_time": r.stats.compile_time, "run_time": r.stats.run_time}
    f.attrs.update(attrs)


def _write_test(g: h5py.Group, t: TestResult, run_time: float | None) -> None:
    g.attrs.update({"kind": str(t.kind), "method": t.method, "swept": ",".join(t.swept),
                    "status": str(t.status), "message": t.message,
                    "run_time": float(run_time or 0.0)})
    datasets = {}
    for attr, values in t.series().items():
        name, unit, description = SERIES[attr]
        data = np.asarray(values)
        if data.dtype == np.bool_:
            data = data.astype(np.uint8)
        ds = g.create_dataset(name, data=data)
        ds.attrs["units"] = unit
        ds.attrs["description"] = description
        datasets[attr] = ds
    if t.kind is TestKind.TRANSIENT:
        scales = [datasets[k] for k in ("distance", "time") if k in datasets]
    elif t.swept:
        scales = [datasets[k] for k in t.swept]
    else:
        point = g.create_dataset("point", data=np.arange(t.n_points))
        point.attrs["units"] = "1"
        point.attrs["description"] = "index of the operating point"
        scales = [point]
    for s in scales:
        s.make_scale(s.name.rsplit("/", 1)[-1])
    for ds in datasets.values():
        if ds not in scales:
            for s in scales:
                ds.dims[0].attach_scale(s)
    if t.fields is not None:
        fg = g.create_group("fields")
        for name, unit in ContactFields.UNITS.items():
            data = np.asarray(getattr(t.fields, name))
            ds = fg.create_dataset(name, data=data.astype(np.uint8) if data.dtype == np.bool_
                                   else data, compression="gzip" if data.size > 4096 else None)
            ds.attrs["units"] = unit


def read_result(path: str | Path) -> Result:
    """The :class:`Result` stored in a file written by :func:`write_result`."""
    with h5py.File(path, "r") as f:
        a = f.attrs
        tests, times = [], {}
        for name, g in f["tests"].items():
            tests.append(_read_test(name, g))
            times[name] = float(g.attrs["run_time"])
        return Result(
            success=str(a["status"]) == Status.SUCCESS, status=Status(str(a["status"])),
            message=str(a["message"]), tests=tuple(_ordered(tests, str(a["scenario"]))),
            stats=RunStats(compile_time=float(a["compile_time"]),
                           run_time=float(a["run_time"]), test_times=times),
            scenario_name=str(a["scenario_name"]), scenario_text=str(a["scenario"]),
            scenario_sha256=str(a["scenario_sha256"]),
            treadsim_version=str(a["treadsim_version"]), created=str(a["created"]))


def _read_test(name: str, g: h5py.Group) -> TestResult:
    values = {}
    for attr, (ds_name, _, _) in SERIES.items():
        if ds_name in g:
            values[attr] = g[ds_name][()]
    values["converged"] = values["converged"].astype(bool)
    fields = None
    if "fields" in g:
        fg = g["fields"]
        fields = ContactFields(**{k: (fg[k][()].astype(bool) if k == "stick" else fg[k][()])
                                  for k in ContactFields.UNITS})
    swept = tuple(s for s in str(g.attrs["swept"]).split(",") if s)
    return TestResult(name=name, kind=TestKind(str(g.attrs["kind"])),
                      method=str(g.attrs["method"]), swept=swept, fields=fields,
                      status=Status(str(g.attrs["status"])), message=str(g.attrs["message"]),
                      **values)


def _ordered(tests: list[TestResult], scenario_text: str) -> list[TestResult]:
    """Tests in the order of the scenario file (HDF5 groups iterate alphabetically)."""
    import tomllib
    try:
        order = [t.get("name") for t in tomllib.loads(scenario_text).get("test", [])]
    except tomllib.TOMLDecodeError:
        return tests
    rank = {n: i for i, n in enumerate(order)}
    return sorted(tests, key=lambda t: rank.get(t.name, len(rank)))
