"""Every figure of a :class:`~treadsim.result.Result`, written as PNG files."""

from __future__ import annotations

import glob
import logging
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from treadsim.interrupts import deferred
from treadsim.result import ContactFields, Result, TestResult

from .common import DEG, closed_form_label, figure_title, file_stem, machine_kind, save_figure
from .curves import stationary_figure, steady_figure, transient_figure
from .heat import MAP_SUFFIX, PATCH_MAPS, has_heat, heat_figure
from .patch import patch_figure, plot_slip_speed_map, profile_figure, tip_sliding_velocity

__all__ = ["plot_result", "refuse_existing_files", "existing_figures"]

logger = logging.getLogger(__name__)


def _field_limit(fields: ContactFields, index: int, row: int) -> NDArray[np.float64]:
    """The friction bound ``mu(0) q_z / k`` [m] of one row of point ``index``, (n_x,)."""
    return np.asarray(fields.limit[index, row], dtype=np.float64)


def plot_result(result: Result, out_dir: Path | str,
                reference: dict[str, TestResult] | None = None,
                field_index: int | None = None, *, overwrite: bool = True) -> list[Path]:
    """Write the PNG figures (dpi 150) of every test of ``result`` into ``out_dir``.

    Per steady test ``<test>_forces.png`` and ``<test>_stationary.png`` (and
    ``<test>_heat.png`` with temperatures or abrasion); per transient
    test ``<test>_transient.png`` (and ``<test>_heat.png`` against rolled distance);
    with contact fields also ``<test>_patch.png`` and
    ``<test>_profile.png`` and the slip-speed map ``<test>_slip_speed.png`` (seed
    Fig. 25: the sliding speed of the bristle tips, from the fields ``tip_vx``, ``tip_vy``
    or, in older files, for Coulomb friction from the power density; the slip of the
    bristle bases otherwise; masked to the loaded cells, with an arrow key) of point
    ``field_index`` (default: the point whose stationary share is
    nearest one half, where stick and slip both show). ``reference`` (default:
    ``result.references``) maps test names to closed-form results of the same points,
    overlaid dashed black on tests not themselves closed-form, labelled by
    :func:`closed_form_label` of ``result.machine_kind`` (on the LAT100 it says that the
    disk curvature is left out). The zero floor of each panel uses the test's
    ``half_length`` (see :func:`length_scale`). Tests without points are skipped with a
    warning. Each file is written whole: a signal is held back until it is
    (:func:`treadsim.interrupts.deferred`).

    Returns:
        The paths written, in test order.

    Raises:
        FileExistsError: ``overwrite`` is False and a file to be written exists (checked
            before any is written).
        OSError: a file could not be written (e.g. a full disk).
    """
    out = Path(out_dir)
    jobs = _figure_jobs(result, out, reference, field_index)
    if not overwrite:
        refuse_existing_files([path for path, _ in jobs])
    out.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    for _, write in jobs:
        with deferred():
            paths.append(write())
    return paths


def refuse_existing_files(paths: Iterable[Path]) -> None:
    """Raise FileExistsError naming the first of ``paths`` that exists (and how many)."""
    existing = [p for p in paths if p.exists() or p.is_symlink()]
    if existing:
        more = f" (and {len(existing) - 1} more)" if len(existing) > 1 else ""
        raise FileExistsError(f"{existing[0]} exists{more}; use --overwrite to replace it")


def existing_figures(folder: Path, test_names: Iterable[str]) -> list[Path]:
    """PNG files in ``folder`` that the plots of tests ``test_names`` may replace
    (``<test stem>_*.png``), for a check before a run."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    found: list[Path] = []
    for name in test_names:
        found += sorted(folder.glob(f"{glob.escape(file_stem(name))}_*.png"))
    return found


def _figure_jobs(result: Result, out: Path, reference: dict[str, TestResult] | None,
                 field_index: int | None) -> list[tuple[Path, Callable[[], Path]]]:
    """(path, write) of every figure of ``result``: ``write()`` draws and saves it."""
    jobs: list[tuple[Path, Callable[[], Path]]] = []
    label = closed_form_label(machine_kind(result))
    references = result.references if reference is None else reference
    name = result.scenario_name
    for test in result.tests:
        if test.n_points == 0:
            logger.warning("test %r has no points: no figures", test.name)
            continue
        ref = references.get(test.name) if test.method != "closed-form" else None
        stem = file_stem(test.name)
        if test.kind == "steady":
            jobs.append(_job(out / f"{stem}_forces.png",
                             lambda t=test, r=ref: steady_figure(t, name, r, label)))
            jobs.append(_job(out / f"{stem}_stationary.png",
                             lambda t=test, r=ref: stationary_figure(t, name, r, label)))
            if has_heat(test):
                jobs.append(_job(out / f"{stem}_heat.png",
                                 lambda t=test: heat_figure(t, name)))
        elif test.kind == "transient" and test.distance is not None:
            jobs.append(_job(out / f"{stem}_transient.png",
                             lambda t=test, r=ref: transient_figure(t, name, r, label)))
            if has_heat(test):
                jobs.append(_job(out / f"{stem}_heat.png",
                                 lambda t=test: heat_figure(t, name)))
        else:
            logger.warning("test %r (kind %s) has no rolled distance: no force figure",
                           test.name, test.kind)
        if test.fields is not None:
            jobs += _patch_files(test, test.fields, name, field_index, out, stem,
                                 coulomb_mu(result))
    return jobs


def coulomb_mu(result: Result) -> float | None:
    """The constant friction coefficient of ``result``'s scenario (``friction.law =
    "coulomb"``), or None for another law: for files without the tips' velocity fields
    (``tip_vx``, ``tip_vy``, written since issue 16) the tips' sliding speed of a Coulomb
    law is had from the power density; for another law the slip-speed map then shows the
    bristle bases' slip."""
    resolved = result.resolved or {}
    mu = resolved.get("friction.mu")
    if resolved.get("friction.law") == "coulomb" and isinstance(mu, (int, float)):
        return float(mu)
    return None


def _job(path: Path, figure: Callable[[], Figure]) -> tuple[Path, Callable[[], Path]]:
    """The job that draws ``figure()`` and saves it to ``path``."""
    return path, lambda: save_figure(figure(), path)


def _patch_files(test: TestResult, f: ContactFields, scenario_name: str,
                 field_index: int | None, out: Path, stem: str, mu: float | None = None
                 ) -> list[tuple[Path, Callable[[], Path]]]:
    """The jobs of the patch map, deflection profile and slip-speed map of one point of
    ``test`` (``field_index``, default the point nearest half stick), as
    ``out/<stem>_*.png``."""
    index = field_index
    if index is None:
        index = (-1 if f.ex.shape[0] != test.n_points else
                 int(np.nanargmin(np.abs(test.stationary_fraction - 0.5))))
    point = range(test.n_points)[index]
    at = index if f.ex.shape[0] == test.n_points else -1
    head = figure_title(scenario_name, test,
                        f"point {point}: alpha = {test.slip_angle[point] * DEG:.3g}"
                        f" deg, kappa = {test.slip_ratio[point]:.3g}")
    row = f.y.shape[-1] // 2
    contact = np.asarray(f.qz[at]) > 0
    tips = (np.stack([f.tip_vx[at], f.tip_vy[at]], axis=-1)
            if f.tip_vx is not None and f.tip_vy is not None and np.isfinite(f.tip_vx[at]).all()
            else tip_sliding_velocity(f, at, mu) if mu is not None else None)
    if tips is not None:
        vs, what, label = tips, "sliding speed of the bristle tips", "tip sliding speed $|v_t|$"
    else:
        vs = np.stack([f.vsx[at], f.vsy[at]], axis=-1)
        what, label = "slip speed of the bristle bases", "slip speed $|v_s|$"
    if not contact.any():
        contact = None
    slip_path = out / f"{stem}_slip_speed.png"
    jobs = [_job(out / f"{stem}_patch.png", lambda: patch_figure(f, at, head)),
            _job(out / f"{stem}_profile.png",
                 lambda: profile_figure(f, at, row, _field_limit(f, at, row), head)),
            (slip_path, lambda: plot_slip_speed_map(f.x[at], f.y[at], vs, slip_path,
                                                    f"{head}\n{what}", contact, label))]
    for field, draw in PATCH_MAPS:      # temperature, power density, wear rate
        if getattr(f, field, None) is not None:
            jobs.append(_job(out / f"{stem}_{MAP_SUFFIX[field]}.png",
                             lambda d=draw: d(f, at, head)))
    return jobs
