"""Self-describing HDF5 results: ``write_result`` and ``read_result``.

Layout (the contract):

* root attributes ``format_version`` (:data:`FORMAT_VERSION`), ``treadsim_version``,
  ``scenario`` (the TOML text as read),
  ``scenario_sha256``, ``scenario_name``, ``created``, ``status``, ``message``,
  ``compile_time`` and ``run_time`` [s], ``machine_kind`` ("flat" or "lat100") and
  ``test_order`` (the test names in scenario order; HDF5 groups list alphabetically);
* ``/scenario_resolved``: the scenario as solved, one attribute per flat dotted key
  (``tread.kb``, ``test[0].load[1]``, ...) holding its value in SI units, in the order of
  :attr:`treadsim.result.Result.resolved`; its attribute ``units`` says so;
* ``/tests/<name>/`` with attributes ``kind``, ``method``, ``swept`` (comma-separated
  input names), ``status``, ``message``, ``run_time``, and the 1-D datasets of
  :data:`treadsim.result.SERIES` (among them ``half_length`` and, for an elastic carcass,
  the carcass stiffnesses per point), each with ``units``, ``description`` and
  ``long_name``. Every dataset lies on one axis, a dimension scale (a netCDF dimension):
  the swept input of a one-input sweep, the ``distance`` of a transient, else ``point``
  (the index of the operating point: no sweep, or a grid of two or more swept inputs,
  stored flat in C order of :data:`treadsim.points.SWEEPABLE`). The inputs that vary
  along ``point`` (and a transient's ``time``) are named in each other dataset's
  ``coordinates`` attribute, so that ``xarray.open_dataset(path, group="tests/<name>",
  engine="h5netcdf")`` has one dimension and those inputs as its coordinates;
* optional ``/tests/<name>/fields/``: ``x``, ``y`` and the patch fields of
  :class:`treadsim.result.ContactFields`, each with ``units`` and a ``long_name``, on
  dimension scales: the test's axis when there is a field per point (else ``snapshot``,
  an index), ``x_cell`` and ``y_cell`` (cell indices);
* optional ``/references/<name>/``: the closed-form reference of steady test ``<name>``
  (:attr:`treadsim.result.Result.references`), laid out as a ``/tests/<name>/`` group.

Files written before ``machine_kind`` existed (format 1) lack the last three facts and the half
lengths; :func:`read_result` derives them from the stored scenario text
(:func:`treadsim.hdf5_legacy.legacy_facts`), the only place that text is parsed.

Files are built in memory, then written to a unique temporary name beside the target
and renamed into place (:func:`treadsim.output_paths.publish_bytes`), so an interrupted
or failed write (a full disk, a signal) never leaves a truncated or a temporary file.
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import h5py
import numpy as np

from .errors import ResultsFileError
from .hdf5_checks import (
    MACHINE_KINDS,
    REQUIRED_SERIES,
    ResultsFile,
    damaged,
    describe,
    open_results_file,
)
from .interrupts import deferred
from .output_paths import publish_bytes
from .quoting import quoted
from .result import SERIES, ContactFields, Result, RunStats, Status, TestKind, TestResult

__all__ = ["FORMAT_VERSION", "write_result", "result_image", "read_result", "format_version"]

logger = logging.getLogger(__name__)

FORMAT_VERSION = 3
"""The root attribute ``format_version`` of files written now. 1: no ``machine_kind``
(the facts come from the scenario text); 2 (unmarked): ``machine_kind``, ``test_order``,
``/scenario_resolved``, ``half_length``, ``/references``, every swept input a dimension
scale of the one axis; 3: one dimension scale per test (``point`` for a sweep of two or
more inputs, the others coordinates), contact fields with dimension scales and labels.
Files of every version are read; a newer version is read as far as this treadsim knows
it (said at INFO level)."""

RESOLVED_UNITS = "SI (m, kg, s, N, Pa, rad, K and their products); angles in rad"
"""The ``units`` note of ``/scenario_resolved`` (every value there is in SI units)."""


def write_result(result: Result, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write ``result`` to ``path`` whole or not at all; the path.

    The file is built in memory (:func:`result_image`) and only then written to disk
    (:func:`treadsim.output_paths.publish_bytes`: a unique temporary name beside the
    target, ``fsync``, a rename), so a full disk, a failing device or a signal never
    leaves a truncated file or a temporary one, and HDF5 never sees a failing write.

    Raises:
        FileExistsError: ``path`` exists and ``overwrite`` is False.
        OSError: the file could not be written (nothing of it is left).
    """
    target = Path(path)
    if target.exists() and not overwrite:
        raise FileExistsError(f"{target} exists; pass overwrite=True (--overwrite) to replace it")
    with deferred():        # a signal now waits until the file is in place (or not)
        return publish_bytes(result_image(result), target, overwrite=overwrite)


def result_image(result: Result) -> bytes:
    """The bytes of the HDF5 file of ``result`` (the layout above), built in memory."""
    with h5py.File(f"treadsim-result-{id(result)}.h5", "w", driver="core",
                   backing_store=False) as f:
        _write_root(f, result)
        _write_resolved(f.create_group("scenario_resolved", track_order=True),
                        result.resolved)
        tests = f.create_group("tests")
        for t in result.tests:
            _write_test(tests.create_group(t.name), t, result.stats.test_times.get(t.name))
        if result.references:
            refs = f.create_group("references")
            for name, ref in result.references.items():
                _write_test(refs.create_group(name), ref, None)
        f.flush()
        return bytes(f.id.get_file_image())


def _write_root(f: h5py.File, r: Result) -> None:
    """The root attributes: provenance, status, run times, machine kind, test order."""
    attrs = {"treadsim_version": r.treadsim_version, "scenario": r.scenario_text,
             "scenario_sha256": r.scenario_sha256, "scenario_name": r.scenario_name,
             "created": r.created, "status": str(r.status), "message": r.message,
             "compile_time": r.stats.compile_time, "run_time": r.stats.run_time,
             "machine_kind": r.machine_kind, "format_version": FORMAT_VERSION,
             "test_order": np.array([t.name for t in r.tests], dtype=h5py.string_dtype())}
    f.attrs.update(attrs)


def _write_resolved(g: h5py.Group, resolved: Mapping[str, float | int | str | bool]) -> None:
    """One attribute per dotted key; None (an optional value not given) is left out."""
    g.attrs["units"] = RESOLVED_UNITS
    for key, value in resolved.items():
        if value is None:
            continue
        if not isinstance(value, bool | int | float | str | np.generic):
            raise TypeError(f"resolved[{key!r}] is a {type(value).__name__}, not a "
                            "float, int, str or bool")
        g.attrs[key] = value


def _write_test(g: h5py.Group, t: TestResult, run_time: float | None) -> None:
    """Attributes, SERIES datasets on their one axis, and the fields of ``t``.

    Every series is 1-D on one axis, one dimension scale (netCDF: one dimension): the
    swept input of a one-input sweep, ``distance`` of a transient, else ``point`` (the
    index of the operating point). The other inputs that vary (a second swept input, a
    transient's ``time``) are named in each dataset's ``coordinates`` attribute, so that
    netCDF readers (xarray) take them as coordinates along that axis.
    """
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
        ds.attrs["long_name"] = description
        datasets[attr] = ds
    axis_key, coordinates = _axis_of(t)
    if axis_key is None:
        axis = g.create_dataset("point", data=np.arange(t.n_points))
        axis.attrs["units"] = "1"
        axis.attrs["description"] = axis.attrs["long_name"] = "index of the operating point"
    else:
        axis = datasets[axis_key]
    axis.make_scale(axis.name.rsplit("/", 1)[-1])
    coordinate_names = " ".join(SERIES[k][0] for k in coordinates if k in datasets)
    for attr, ds in datasets.items():
        if ds is axis:
            continue
        ds.dims[0].attach_scale(axis)
        if coordinate_names and attr not in coordinates:
            ds.attrs["coordinates"] = coordinate_names
    if t.fields is not None:
        _write_fields(g.create_group("fields"), t.fields, axis if
                      np.asarray(t.fields.x).shape[0] == t.n_points else None)


def _axis_of(t: TestResult) -> tuple[str | None, tuple[str, ...]]:
    """The attribute of the series that is the axis of ``t`` (None: a ``point`` index)
    and the attributes of the inputs that are coordinates along it."""
    if t.kind is TestKind.TRANSIENT:
        return "distance", ("time",) if t.time is not None else ()
    if len(t.swept) == 1:
        return t.swept[0], ()
    return None, tuple(t.swept)


FIELD_LABELS = {"x": "longitudinal position of the cell centre",
                "y": "lateral position of the cell centre",
                "ex": "longitudinal bristle deflection", "ey": "lateral bristle deflection",
                "stick": "cell sticks (1) or slides (0)", "qz": "vertical pressure",
                "vsx": "longitudinal slip velocity of the bristle base",
                "vsy": "lateral slip velocity of the bristle base",
                "limit": "friction bound of the deflection magnitude mu(0) q_z / k",
                "temperature": "bristle-tip temperature",
                "frictional_power_density": "frictional power per unit area",
                "wear_rate": "tread depth abraded per second",
                "tip_vx": "longitudinal sliding velocity of the bristle tip on the road",
                "tip_vy": "lateral sliding velocity of the bristle tip on the road"}
"""The ``long_name`` of each contact field."""


def _write_fields(fg: h5py.Group, fields: ContactFields, axis: h5py.Dataset | None) -> None:
    """The contact fields, each with units, a label and dimension scales.

    Dimensions: the points (the test's axis when there is a field per point, else a
    ``snapshot`` index), ``x_cell`` and ``y_cell`` (cell indices along x and y); ``x``
    is (point, x_cell), ``y`` (point, y_cell), the others (point, y_cell, x_cell).
    """
    x = np.asarray(fields.x)
    y = np.asarray(fields.y)
    scales = {}
    for name, size, label in (("snapshot", x.shape[0], "index of the stored state"),
                              ("x_cell", x.shape[1], "index of the cell along x"),
                              ("y_cell", y.shape[1], "index of the cell along y")):
        if name == "snapshot" and axis is not None:
            scales[name] = axis
            continue
        s = fg.create_dataset(name, data=np.arange(size))
        s.attrs["units"] = "1"
        s.attrs["description"] = s.attrs["long_name"] = label
        s.make_scale(name)
        scales[name] = s
    for name, unit in (ContactFields.UNITS | ContactFields.OPTIONAL_UNITS).items():
        if getattr(fields, name) is None:
            continue
        data = np.asarray(getattr(fields, name))
        ds = fg.create_dataset(name, data=data.astype(np.uint8) if data.dtype == np.bool_
                               else data, compression="gzip" if data.size > 4096 else None)
        ds.attrs["units"] = unit
        ds.attrs["description"] = ds.attrs["long_name"] = FIELD_LABELS.get(name, name)
        dims = {"x": ("snapshot", "x_cell"), "y": ("snapshot", "y_cell")}.get(
            name, ("snapshot", "y_cell", "x_cell"))
        if data.ndim != len(dims):
            continue
        for i, dim in enumerate(dims):
            ds.dims[i].attach_scale(scales[dim])


def read_result(path: str | Path) -> Result:
    """The :class:`Result` stored in a file written by :func:`write_result`.

    What is read is checked first (:mod:`treadsim.hdf5_checks`): a file that is not
    HDF5, truncated or damaged, or HDF5 but not a well-formed results file (an unknown
    status or kind, a dataset of the wrong type, shape or length, a required series or
    attribute missing, a NaN input) is refused in one line naming the file and the
    dataset or attribute.

    A file of an older treadsim (no ``machine_kind`` attribute) gets the machine kind,
    test order, half lengths and closed-form references derived from its scenario text
    (:func:`treadsim.hdf5_legacy.legacy_facts`); what cannot be derived is left at its
    default and said at INFO level.

    Raises:
        FileNotFoundError: ``path`` does not exist.
        ResultsFileError: the file is not a well-formed treadsim results file.
    """
    source = str(path)
    f = open_results_file(path)
    try:
        with f:
            return _read_file(ResultsFile(f, source))
    except (OSError, KeyError, RuntimeError, ValueError, TypeError) as exc:
        # h5py on a damaged file (a flipped bit in a datatype message gives ValueError:
        # "Insufficient precision in available types to represent ...")
        raise damaged(source, exc) from None


def _read_file(rf: ResultsFile) -> Result:
    """The result of the open file of ``rf``, every part checked."""
    f = rf.f
    if "tests" not in f and "treadsim_version" not in f.attrs:
        found = ", ".join(list(f)[:5]) or "nothing"
        raise ResultsFileError(rf.source, "not a treadsim results file (no /tests group and "
                               f"no treadsim_version attribute; found {quoted(found)})")
    version = _format_version(rf)
    if version > FORMAT_VERSION:
        logger.info("%s: format version %d is newer than this treadsim's (%d): read as far "
                    "as known", rf.source, version, FORMAT_VERSION)
    text = {k: rf.text(f, k) or "" for k in _ROOT_TEXT}
    status = rf.choice(f, "status", Status)
    compile_time, run_time = rf.number(f, "compile_time"), rf.number(f, "run_time")
    tests, times = [], {}
    for name, g in rf.groups(rf.group(f, "tests")):
        tests.append(_read_test(rf, name, g))
        times[name] = rf.number(g, "run_time")
    references: dict[str, TestResult] = {}
    if "machine_kind" in f.attrs:
        kind = rf.text(f, "machine_kind") or ""
        if kind not in MACHINE_KINDS:
            raise rf.error("/", f"attribute 'machine_kind': expected one of "
                           f"{', '.join(map(repr, MACHINE_KINDS))}, found {quoted(kind)}")
        order = list(rf.names(f, "test_order"))
        resolved_group = rf.group(f, "scenario_resolved", required=False)
        resolved = _read_resolved(rf, resolved_group) if resolved_group is not None else {}
        ref_group = rf.group(f, "references", required=False)
        if ref_group is not None:
            references = {n: _read_test(rf, n, g) for n, g in rf.groups(ref_group)}
    else:
        from .hdf5_legacy import legacy_facts

        facts = legacy_facts(text["scenario"], tests, source=rf.source)
        kind, order, resolved, references = (facts.machine_kind, list(facts.test_order),
                                             {}, facts.references)
        tests = [t if t.half_length is not None or t.name not in facts.half_lengths
                 else dataclasses.replace(t, half_length=facts.half_lengths[t.name])
                 for t in tests]
    by_name = {t.name: t for t in tests}
    return Result(
        success=status == Status.SUCCESS, status=status, message=text["message"],
        tests=tuple(by_name[n] for n in _in_order(by_name, order)),
        stats=RunStats(compile_time=compile_time, run_time=run_time, test_times=times),
        scenario_name=text["scenario_name"], scenario_text=text["scenario"],
        scenario_sha256=text["scenario_sha256"], treadsim_version=text["treadsim_version"],
        created=text["created"], machine_kind=kind, resolved=resolved,
        references={n: references[n] for n in _in_order(references, order)})


def _format_version(rf: ResultsFile) -> int:
    """The root attribute ``format_version``, or 2 / 1 for an unmarked file with / without
    ``machine_kind`` (see :data:`FORMAT_VERSION`)."""
    if "format_version" not in rf.f.attrs:
        return 2 if "machine_kind" in rf.f.attrs else 1
    value = rf.attr(rf.f, "format_version")
    if (isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer)
            or int(value) < 1):
        raise rf.error("/", "attribute 'format_version': expected an integer >= 1, found "
                       f"{describe(value)}")
    return int(value)


def format_version(path: str | Path) -> int:
    """The format version of the results file at ``path`` (see :data:`FORMAT_VERSION`)."""
    source = str(path)
    with open_results_file(path) as f:
        return _format_version(ResultsFile(f, source))


_ROOT_TEXT = ("treadsim_version", "scenario", "scenario_sha256", "scenario_name", "created",
              "message")
"""Root attributes that hold text (all required)."""


def _read_resolved(rf: ResultsFile, g: h5py.Group) -> dict[str, float | int | str | bool]:
    """The attributes of ``/scenario_resolved`` as Python scalars, in stored order."""
    out: dict[str, float | int | str | bool] = {}
    for key in g.attrs:
        if key == "units":
            continue
        value = rf.attr(g, key)
        if isinstance(value, bytes | np.bytes_):
            value = rf.text(g, key)
        elif isinstance(value, np.bool_ | np.integer | np.floating):
            value = value.item()
        elif not isinstance(value, str | bool | int | float):
            raise rf.error(g.name, f"attribute {key!r}: expected a number, text or "
                           f"true/false, found {describe(value)}")
        out[key] = value
    return out


def _read_test(rf: ResultsFile, name: str, g: h5py.Group) -> TestResult:
    """The :class:`TestResult` stored in group ``g`` (a test or a reference)."""
    kind = rf.choice(g, "kind", TestKind)
    n_points = rf.n_points(g)
    values = {}
    for attr in SERIES:
        required = attr in REQUIRED_SERIES or (attr == "distance" and kind is TestKind.TRANSIENT)
        series = rf.series(g, attr, n_points, required)
        if series is not None:
            values[attr] = series
    fg = rf.group(g, "fields", required=False)
    return TestResult(name=name, kind=kind, method=rf.text(g, "method") or "",
                      swept=rf.swept(g), fields=rf.fields(fg) if fg is not None else None,
                      status=rf.choice(g, "status", Status),
                      message=rf.text(g, "message") or "", **values)


def _in_order(names: Iterable[str], order: Sequence[str]) -> list[str]:
    """``names`` sorted by their place in ``order``; names not in it last, as found."""
    rank = {n: i for i, n in enumerate(order)}
    return sorted(names, key=lambda n: rank.get(n, len(rank)))
