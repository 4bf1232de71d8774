"""One labelled data set of a study: ``DIR/study.nc`` (netCDF-4 via h5netcdf) and a
flat ``DIR/study.csv``, rebuilt from ``DIR/study.json`` and the run files.

The Dataset (:func:`study_dataset`):

* dimensions: for the ``grid`` design one per factor (its name, e.g. ``tread_kb``; the
  coordinate is the levels' SI value, or the labels of a table factor) and the sweep
  axis of the test (``slip_angle`` [rad] or ``slip_ratio``; ``point`` when the test
  sweeps several inputs or none); for the other designs ``run`` and the sweep axis, with
  each factor a coordinate along ``run``;
* per point: the test's series (``Fx``, ``Fy``, ``Mz``, ... named and with the units of
  the HDF5 layout, :data:`treadsim.result.SERIES`), NaN where a run is missing;
* per run: ``status`` (the run's status, ``"missing"`` when no finished file exists
  (a file of an interrupted run is not a finished one),
  ``"dropped"`` for a grid cell a constraint removed), ``run_hash``, and the
  characteristic values of the Fy curve (:func:`treadsim.analysis.characterize`):
  ``peak_Fy`` [N] (largest ``|F_y|``), ``cornering_stiffness`` [N/rad] (slope at zero
  slip angle; slip_angle sweeps only), ``abrasion_loss_total`` [m^3] (``abrasion_loss``
  summed over the points, when the scenario has ``[wear]`` and the test a ``distance``),
  and ``rank_peak_Fy`` (1 = the largest, :func:`treadsim.analysis.ranking.rank`);
* attributes: the study file's text (``study``), its name, design, base scenario, test,
  the constraint count ``dropped``, ``factors`` (the factor names, comma-separated),
  ``saltelli_n`` (the base count of a Saltelli layout, else 0); every variable has
  ``units`` and ``description``.
"""

from __future__ import annotations

import csv
import io
import json
import logging
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import TreadsimError
from ..log_context import about
from ..output_paths import publish_bytes
from ..result import SERIES, TestResult
from .run import MANIFEST, RUNS, finished

__all__ = ["study_dataset", "collect", "POINT_SERIES", "RUN_OUTPUTS"]

logger = logging.getLogger(__name__)

POINT_SERIES = ("fx", "fy", "fz", "mz", "pneumatic_trail", "stationary_fraction",
                "frictional_power", "half_length", "abrasion_rate", "abrasion_loss",
                "flash_temperature_max", "bulk_temperature")
"""Series of the test kept per point (those a run has)."""
RUN_OUTPUTS = {"peak_Fy": ("N", "largest |Fy| of the sweep"),
               "cornering_stiffness": ("N/rad", "dFy/dalpha at zero slip angle "
                                       "(treadsim.analysis.characterize)"),
               "abrasion_loss_total": ("m^3", "tread volume abraded over the test")}
"""Characteristic outputs per run: name -> (unit, description)."""


def read_manifest(folder: Path) -> dict[str, Any]:
    """``folder/study.json``.

    Raises:
        TreadsimError: missing or not a study manifest.
    """
    path = folder / MANIFEST
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise TreadsimError(f"{path}: not found; is {folder} a study folder "
                            "(`treadsim study run FILE -o DIR`)?") from None
    except (OSError, ValueError) as err:
        raise TreadsimError(f"{path}: cannot be read as a study manifest ({err})") from None
    if not isinstance(data, dict) or data.get("format") != "treadsim-study/1":
        raise TreadsimError(f"{path}: not a treadsim study manifest")
    return data


def _run_tests(folder: Path, manifest: dict[str, Any]) -> list[tuple[str, TestResult | None]]:
    """(status, test result or None) of every run in manifest order."""
    from ..hdf5 import read_result

    out: list[tuple[str, TestResult | None]] = []
    for r in manifest["runs"]:
        path = folder / RUNS / f"{r['hash']}.h5"
        if not finished(path, r["hash"]):
            out.append(("missing", None))
            continue
        result = read_result(path)
        out.append((str(result.status), result.test(manifest["test"])))
    return out


def _axis(tests: list[TestResult | None]) -> tuple[str, np.ndarray, str]:
    """(name, values, unit) of the sweep axis shared by every run's test."""
    solved = [t for t in tests if t is not None]
    if not solved:
        return "point", np.zeros(0), "1"
    t0 = solved[0]
    name = t0.swept[0] if len(t0.swept) == 1 else "point"
    values = getattr(t0, name) if name != "point" else np.arange(t0.n_points, dtype=float)
    for t in solved[1:]:
        other = getattr(t, name) if name != "point" else np.arange(t.n_points, dtype=float)
        if other.shape != values.shape or not np.allclose(other, values, rtol=1e-12,
                                                          atol=0.0):
            raise TreadsimError(f"the runs sweep different {name} values: a study's factors "
                                "must not change the sweep of its test")
    unit = SERIES[name][1] if name in SERIES else "1"
    return name, np.asarray(values, dtype=float), unit


def _characteristics(t: TestResult) -> dict[str, float]:
    from ..analysis.characteristics import characterize

    out = {"peak_Fy": float(np.nanmax(np.abs(t.fy))) if t.n_points else math.nan,
           "cornering_stiffness": math.nan, "abrasion_loss_total": math.nan}
    if t.swept == ("slip_angle",) and t.n_points >= 4:
        try:
            out["cornering_stiffness"] = abs(characterize(t.slip_angle, t.fy).stiffness)
        except ValueError as err:
            logger.info("no cornering stiffness: %s", err)
    if t.abrasion_loss is not None:
        out["abrasion_loss_total"] = float(np.sum(t.abrasion_loss))
    return out


def study_dataset(folder: str | Path) -> Any:
    """The :class:`xarray.Dataset` of the study in ``folder`` (module docstring)."""
    import xarray as xr

    from ..analysis.ranking import rank

    folder = Path(folder)
    m = read_manifest(folder)
    runs = _run_tests(folder, m)
    tests = [t for _, t in runs]
    axis, axis_values, axis_unit = _axis(tests)
    npts = axis_values.size
    factors = m["factors"]
    grid = m["design"] == "grid" and m["shape"] is not None
    if grid:
        run_dims = [f["name"] for f in factors]
        shape = tuple(m["shape"])
        cells = [tuple(lv["index"] for lv in r["levels"]) for r in m["runs"]]
    else:
        run_dims, shape = ["run"], (len(m["runs"]),)
        cells = [(i,) for i in range(len(m["runs"]))]
    present = [k for k in POINT_SERIES if any(t is not None and getattr(t, k) is not None
                                              for t in tests)]
    point_data = {k: np.full(shape + (npts,), np.nan) for k in present}
    status = np.full(shape, "dropped" if grid else "missing", dtype=object)
    hashes = np.full(shape, "", dtype=object)
    outputs = {k: np.full(shape, np.nan) for k in RUN_OUTPUTS}
    for r, cell, (st, t) in zip(m["runs"], cells, runs, strict=True):
        status[cell], hashes[cell] = st, r["hash"]
        if t is None:
            continue
        for k in present:
            v = getattr(t, k)
            if v is not None:
                point_data[k][cell] = v
        with about(f"run {r['index']} ({r['hash'][:12]})"):   # its warnings name the run
            for k, v in _characteristics(t).items():
                outputs[k][cell] = v
    coords: dict[str, Any] = {axis: (axis, axis_values, {"units": axis_unit})}
    for i, f in enumerate(factors):
        attrs = {"units": f["unit"] or "1", "key": f["key"],
                 "labels": json.dumps(f["labels"])}
        if grid:
            values = (f["labels"] if f["table"]
                      else [_level_si(m, i, j) for j in range(len(f["labels"]))])
            coords[f["name"]] = (f["name"], np.array(values, dtype=object if f["table"]
                                                        else float), attrs)
        else:
            values = [r["levels"][i]["label" if f["table"] else "si"] for r in m["runs"]]
            coords[f["name"]] = ("run", np.array(values, dtype=object if f["table"]
                                                 else float), attrs)
    if not grid:
        coords["run"] = ("run", np.arange(len(m["runs"])), {"units": "1"})
    data_vars: dict[str, Any] = {}
    for k in present:
        name, unit, desc = SERIES[k]
        data_vars[name] = (run_dims + [axis], point_data[k],
                           {"units": unit, "description": desc})
    for k, (unit, desc) in RUN_OUTPUTS.items():
        if k == "abrasion_loss_total" and np.all(np.isnan(outputs[k])):
            continue
        data_vars[k] = (run_dims, outputs[k], {"units": unit, "description": desc})
    ok = np.isfinite(outputs["peak_Fy"])
    ranks = np.full(shape, np.nan)
    if ok.any():
        idx = [tuple(c) for c in np.argwhere(ok)]
        r = rank({str(i): float(outputs["peak_Fy"][c]) for i, c in enumerate(idx)})
        for i, c in enumerate(idx):
            ranks[c] = r[str(i)]
    data_vars["rank_peak_Fy"] = (run_dims, ranks, {"units": "1", "description":
                                 "rank of peak_Fy among the finished runs (1 = largest)"})
    data_vars["status"] = (run_dims, status.astype(str), {"description": (
        "run status: success, ill-posed, failed; missing (no finished file: not "
        "solved yet, raised, or interrupted); dropped (removed by a constraint)")})
    data_vars["run_hash"] = (run_dims, hashes.astype(str), {"description":
                             "scenario hash: the run's file is runs/<hash>.h5"})
    attrs = {"study": m["study_text"], "study_name": m["name"], "design": m["design"],
             "base_scenario": m["base_scenario"], "test": m["test"],
             "dropped": int(m["dropped"]), "saltelli_n": int(m.get("saltelli_n", 0)),
             "factors": ",".join(f["name"] for f in factors),
             "Conventions": "treadsim-study/1"}
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)


def _level_si(m: dict[str, Any], factor: int, level: int) -> float:
    for r in m["runs"]:
        lv = r["levels"][factor]
        if lv["index"] == level:
            return float(lv["si"])
    return math.nan      # every run at this level was dropped


def collect(folder: str | Path) -> tuple[Path, Path, Any]:
    """Write ``folder/study.nc`` and ``folder/study.csv``; ``(nc, csv, dataset)``."""
    folder = Path(folder)
    ds = study_dataset(folder)
    nc = folder / "study.nc"
    image = _netcdf_image(ds)
    publish_bytes(bytes(image), nc, overwrite=True)
    out = folder / "study.csv"
    publish_bytes(flat_csv(ds).encode("utf-8"), out, overwrite=True)
    return nc, out, ds


def _netcdf_image(ds: Any) -> bytes:
    """The netCDF-4 bytes of ``ds`` (h5netcdf), built in memory. Dask's local
    scheduler is forced for the call: with a ``distributed`` client alive, xarray would
    take a cluster-wide lock named after the in-memory file, which the scheduler refuses."""
    import dask

    with dask.config.set(scheduler="synchronous"):
        return bytes(ds.to_netcdf(path=None, engine="h5netcdf"))


def flat_csv(ds: Any) -> str:
    """One row per run and sweep point: run dims, status, hash, the axis, the series."""
    axis = [d for d in ds["status"].dims]
    sweep = [d for d in ds.dims if d not in axis][0] if len(ds.dims) > len(axis) else None
    per_point = [v for v in ds.data_vars if sweep in ds[v].dims]
    per_run = [v for v in ds.data_vars if ds[v].dims == tuple(axis)
               and v not in ("status", "run_hash")]
    coord_names = [c for c in ds.coords if ds[c].dims and ds[c].dims[0] in axis
                   and c != sweep]

    def head(name: str) -> str:
        unit = ds[name].attrs.get("units", "")
        return f"{name} [{unit}]" if unit and unit != "1" else name

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([head(c) for c in coord_names] + ["status", "run_hash"]
               + [head(v) for v in per_run] + ([head(sweep)] if sweep else [])
               + [head(v) for v in per_point])
    stacked = ds.stack(_run=axis)
    for j in range(stacked.sizes["_run"]):
        one = stacked.isel(_run=j)
        fixed = ([_cell(one[c].values) for c in coord_names]
                 + [str(one["status"].values), str(one["run_hash"].values)]
                 + [_cell(one[v].values) for v in per_run])
        if sweep is None:
            w.writerow(fixed)
            continue
        for k in range(ds.sizes[sweep]):
            w.writerow(fixed + [_cell(ds[sweep].values[k])]
                       + [_cell(one[v].values[k]) for v in per_point])
    return buf.getvalue()


def _cell(v: Any) -> str:
    v = v.item() if hasattr(v, "item") else v
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)
