"""The analysis commands of ``treadsim``: ``fit``, ``characterize``, ``compare``, ``export``.

Registered on the main parser by :func:`add_commands` (see :mod:`treadsim.cli`); the
same from Python is :mod:`treadsim.analysis`. ``compare`` is in
:mod:`treadsim.cli_compare`. Bad input is a one-line
:class:`~treadsim.errors.TreadsimError` (exit 2); an existing output file is refused
without ``--overwrite``. The inputs are read by :mod:`treadsim.readers`, the tables
written by :mod:`treadsim.reports` and :mod:`treadsim.tables`: this module parses the
arguments and prints.

::

    treadsim fit --scenario BASE.toml --data DATA.csv [--data ...] --test NAME
                 --params tread.kb,friction.mu [--method closed-form|bristle]
                 -o FITTED.toml [--plots DIR] [--overwrite]
    treadsim characterize DATA.csv|RESULTS.h5 [...] [--test NAME] [-o OUT.csv] [--plots DIR]
    treadsim compare --alpha A --kappa K [-o OUT.csv|OUT.h5] [--plots DIR]
    treadsim compare --slip-speed "5.8 km/h" --lab-speed "6.5 km/h"
    treadsim compare --rank LAB.csv ROAD.csv --by stiffness [-o OUT.csv] [--plots DIR]
    treadsim export RESULTS.h5 --csv DIR [--sidecars] [--overwrite]

``A`` and ``K`` are measured curves (CSV with sidecar) or solved tests
(``RESULTS.h5:TEST``). ``--rank`` takes two tables with a ``compound`` column, such as
the output of ``treadsim characterize``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .cli_options import check_plots, floats, guard, refuse_existing, saving
from .cli_options import grid as grid_option
from .errors import TreadsimError

if TYPE_CHECKING:
    from .analysis import Characteristics, MagicFormulaFit
    from .readers import SlipCurve

EXIT_OK, EXIT_FAILED = 0, 1

__all__ = ["add_commands"]


def add_commands(sub: Any) -> None:
    """Add ``fit``, ``characterize``, ``compare`` and ``export`` to the subparsers ``sub``."""
    from .cli_compare import add_compare

    fit = sub.add_parser("fit", help="fit scenario parameters to measured curves")
    fit.add_argument("--scenario", type=Path, required=True, help="base scenario (TOML)")
    fit.add_argument("--data", type=Path, action="append", required=True, metavar="CSV",
                     help="measured curve (CSV with its sidecar TOML); repeat for several")
    fit.add_argument("--test", required=True, action="append",
                     help="test of the scenario to evaluate the curves with; several, "
                          "comma-separated or repeated: each curve takes the one sweeping "
                          "its slip")
    fit.add_argument("--params", required=True,
                     help="dotted keys to fit, comma-separated, e.g. tread.kb,friction.mu")
    fit.add_argument("--method", choices=("closed-form", "bristle"), default="closed-form")
    fit.add_argument("-o", "--output", type=Path, required=True,
                     help="fitted scenario file (TOML)")
    fit.add_argument("--plots", type=Path, metavar="DIR", help="folder for the fit plot")
    fit.add_argument("--overwrite", action="store_true", help="replace an existing output")
    fit.add_argument("--grid", metavar="NX,NY",
                     help="bristle grid for the fit evaluations (default: the scenario's)")
    fit.add_argument("--sigma", metavar="N[,N...]",
                     help="standard deviation of the data [N], one or one per curve: "
                          "weights the residuals")
    fit.add_argument("--threads", type=int, default=None)
    _decimal_option(fit)
    fit.set_defaults(func=_fit)

    ch = sub.add_parser("characterize",
                        help="characteristic values and a Magic Formula fit of curves")
    ch.add_argument("inputs", type=Path, nargs="+", metavar="DATA.csv|RESULTS.h5",
                    help="measured curves (CSV) or results files (HDF5)")
    ch.add_argument("--test", help="test of the results files (default: every test that "
                                   "sweeps slip_angle or slip_ratio only)")
    ch.add_argument("-o", "--output", type=Path, help="table of the values (CSV)")
    ch.add_argument("--plots", type=Path, metavar="DIR", help="folder for one plot per curve")
    ch.add_argument("--overwrite", action="store_true")
    ch.add_argument("--sliding-tolerance", type=float, default=0.01,
                    help="width of the near-peak band as a share of the force rise: the "
                         "'within 1 %% of peak from' slip (default 0.01; make it a few "
                         "times the scatter for noisy data)")
    ch.add_argument("--stiffness-fit", choices=("line", "curved"), default="curved",
                    help="zero-slip fit: line plus c2 s|s| (curved, default: no curvature "
                         "bias in the stiffness and offset) or a straight line")
    ch.add_argument("--no-magic-formula", action="store_true", help="skip the Magic Formula")
    ch.add_argument("--load-sweep", action="store_true",
                    help="also characterise load sweeps: results tests sweeping the load "
                         "and one slip, CSV curves of one compound at several loads; "
                         "fit the a(F_z) law (a --test that is a load sweep implies it)")
    ch.add_argument("--load-table", type=Path, metavar="OUT.csv",
                    help="table of the load sweeps' values per load (CSV)")
    _decimal_option(ch)
    ch.set_defaults(func=_characterize)
    add_compare(sub)

    ex = sub.add_parser("export", help="a results file as tidy CSV, one file per test")
    ex.add_argument("results", type=Path, help="results file (HDF5)")
    ex.add_argument("--csv", type=Path, required=True, metavar="DIR",
                    help="folder for the CSV files (<test>.csv, units in the header)")
    ex.add_argument("--sidecars", action="store_true",
                    help="also a metadata file <test>.toml beside each slip-angle or "
                         "slip-ratio sweep, so that the CSV reads back as a measured curve "
                         "(characterize, fit, overlay)")
    ex.add_argument("--overwrite", action="store_true", help="replace existing files")
    ex.set_defaults(func=_export)


def _decimal_option(parser: Any) -> None:
    """``--decimal .|,``: the decimal mark of the measured CSV files (default: detected)."""
    parser.add_argument("--decimal", choices=(".", ","), default=None,
                        help="decimal mark of the CSV files (default: detected; ',' needs "
                             "cells separated by ';' or tabs)")


def _export(args: argparse.Namespace) -> int:
    """``treadsim export``: one tidy CSV per test of a results file."""
    from .export import export_csv, export_paths
    from .output_paths import check_output_folder
    from .readers import read_results_file

    result = read_results_file(args.results)
    check_output_folder(args.csv, "CSV folder")
    export_paths(result, args.csv, args.overwrite, args.sidecars)   # one exists: exit 2
    for path in saving(lambda: export_csv(result, args.csv, args.overwrite, args.sidecars,
                                          str(args.results)), args.csv):
        print(f"wrote {path}")
    return EXIT_OK


# --------------------------------------------------------------------------- fit


def _fit(args: argparse.Namespace) -> int:
    """``treadsim fit``: fit scenario parameters to curves; write the fitted scenario."""
    from .analysis import read_curve
    from .analysis.fit import fit_scenario
    from .scenario import load_scenario
    from .tables import write_text

    refuse_existing(args.output, args.overwrite)
    check_plots(args.plots)
    plot = None if args.plots is None else args.plots / f"{args.output.stem}_fit.png"
    if plot is not None:
        _refuse_existing_plots([plot], args.overwrite)
    base = load_scenario(args.scenario)
    curves = [read_curve(p, decimal=args.decimal) for p in args.data]
    grid = grid_option(args.grid)
    sigma = floats(args.sigma, "--sigma") if args.sigma else None
    tests = [t.strip() for arg in args.test for t in arg.split(",") if t.strip()]
    result = guard(lambda: fit_scenario(base, curves, tests, args.params, args.method,
                                        sigma=sigma, grid=grid, threads=args.threads))
    # every file first, then the report: a closed stdout (`| head`) loses no result
    saving(lambda: write_text(args.output, result.scenario_text), args.output)
    wrote = [args.output]
    if plot is not None:
        from .analysis.figures import fit_figure, save_figure
        wrote.append(saving(lambda: save_figure(fit_figure(result), plot), plot))
    print(result.table())
    for path in wrote:
        print(f"wrote {path}")
    if not result.success:
        print(f"treadsim: the fit did not converge: {result.message}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


# --------------------------------------------------------------------------- characterize


def _characterize(args: argparse.Namespace) -> int:
    """``treadsim characterize``: characteristic values (and Magic Formula) per curve."""
    from .analysis import characterize, fit_magic_formula
    from .log_context import about
    from .readers import slip_curves
    from .reports import characteristics_line, characteristics_row, characteristics_table
    from .tables import write_text

    if args.output:
        refuse_existing(args.output, args.overwrite)
    check_plots(args.plots)
    if not args.sliding_tolerance > 0:
        raise TreadsimError(f"--sliding-tolerance must be > 0 (got {args.sliding_tolerance})")
    if args.load_table:
        refuse_existing(args.load_table, args.overwrite)
    load_report, load_wrote = _characterize_load_sweeps(args)
    curves = slip_curves(args.inputs, args.test, decimal=args.decimal,
                         skip_load_sweeps=bool(load_report))
    if args.plots:
        _refuse_existing_plots([_characteristics_path(c, args.plots) for c in curves],
                               args.overwrite)
    rows, report, wrote = [], [], []
    for curve in curves:
        with about(f"{curve.source} [{curve.test}]"):     # the curve its warnings are about
            ch = guard(lambda c=curve: characterize(c.slip, c.force,
                                                    sliding_tolerance=args.sliding_tolerance,
                                                    stiffness_fit=args.stiffness_fit,
                                                    slip_kind=c.slip_kind))
            mf = None
            if not args.no_magic_formula:
                mf = guard(lambda c=curve: fit_magic_formula(c.slip, c.force))
        rows.append(characteristics_row(curve, ch, mf))
        report.append(characteristics_line(curve, ch, mf, args.sliding_tolerance))
        if args.plots:
            wrote.append(str(saving(lambda c=curve, h=ch, m=mf:
                                    _characteristics_plot(c, h, m, args.plots), args.plots)))
    if args.output:
        table = characteristics_table(rows, args.sliding_tolerance, args.stiffness_fit)
        saving(lambda: write_text(args.output, table), args.output)
        wrote.append(f"{args.output} ({len(rows)} curve(s))")
    # the files are written: now the report (a closed stdout loses no result)
    for line in report + load_report:
        print(line)
    for path in wrote + load_wrote:
        print(f"wrote {path}")
    return EXIT_OK


def _characterize_load_sweeps(args: argparse.Namespace) -> tuple[list[str], list[str]]:
    """The report lines and files written of the load sweeps ``characterize`` is asked
    for (``--load-sweep``, or a ``--test`` that sweeps the load): nothing otherwise."""
    import numpy as np

    from .analysis.load_sweep import characterize_load_sweep
    from .readers import RESULTS_SUFFIXES, load_sweeps
    from .tables import write_columns

    if args.load_sweep:
        sweeps = load_sweeps(args.inputs, args.test, decimal=args.decimal)
    elif args.test:
        sweeps = load_sweeps([p for p in args.inputs if p.suffix.lower() in RESULTS_SUFFIXES],
                             args.test)
    else:
        sweeps = []
    if args.load_table and not sweeps:
        raise TreadsimError("--load-table: the inputs hold no load sweep (a test sweeping "
                            "the load and one slip, or CSV curves at several loads)")
    report: list[str] = []
    columns: dict[str, list[float]] = {}
    for sw in sweeps:
        ls = guard(lambda w=sw: characterize_load_sweep(
            w.load, w.slip, w.force, kb=w.kb, stiffness_fit=args.stiffness_fit,
            sliding_tolerance=args.sliding_tolerance, slip_kind=w.slip_kind))
        angle = sw.slip_kind == "slip_angle"
        unit = "N/rad" if angle else "N"
        report.append(f"{sw.source} [{sw.test}]: load sweep of {sw.compound}, "
                      f"{len(sw.load)} loads {min(sw.load):g}-{max(sw.load):g} N")
        for fz, ch, mu, ratio, sl in zip(ls.load, ls.per_load, ls.friction,
                                         ls.peak_over_load, ls.sliding_estimate, strict=True):
            slide = "-" if not np.isfinite(sl) else (f"{np.degrees(sl):.4g} deg" if angle
                                                     else f"{sl:.4g}")
            # mu = |F_peak - F_0| / F_z; where the offset matters, the peak over the load
            # too (the LAT100 disk's offset vanishes at full sliding: docs/analysis.md)
            both = (f" (F_peak/F_z {ratio:.4g})" if abs(ch.offset) > 0.005 * abs(ch.peak_force)
                    else "")
            report.append(f"  F_z {fz:g} N: C {ch.stiffness:.5g} {unit}, peak "
                          f"{ch.peak_force:.5g} N, mu {mu:.4g}{both}, full sliding {slide}")
        a_text = ("" if ls.half_length_reference is None else
                  f", a_ref = {ls.half_length_reference * 1e3:.4g} mm (k_b "
                  f"{ls.kb / 1e6:.4g} N/mm^2)")
        report.append(f"  a(F_z) law: C = {ls.stiffness_reference:.5g} {unit} (F_z / "
                      f"{ls.reference_load:.4g} N)^(2n), n = {ls.exponent:.4g} +- "
                      f"{ls.exponent_stderr:.2g}{a_text}")
        a_fit = ls.half_length(ls.load)
        values = {"load [N]": ls.load, f"stiffness [{unit}]": ls.stiffness,
                  "peak_force [N]": ls.peak_force, "friction [1]": ls.friction,
                  f"sliding_slip [{'rad' if angle else '1'}]": ls.sliding_estimate,
                  f"stiffness_law [{unit}]": ls.stiffness_law(ls.load),
                  "half_length_law [m]": (a_fit if a_fit is not None
                                          else np.full(ls.load.size, np.nan)),
                  "exponent [1]": np.full(ls.load.size, ls.exponent),
                  "peak_over_load [1]": ls.peak_over_load}     # last: columns keep places
        for name, v in values.items():
            columns.setdefault(name, []).extend(float(x) for x in v)
    wrote: list[str] = []
    if args.load_table and sweeps:
        table = {name.split(" [")[0]: (np.array(v), name.split(" [")[1].rstrip("]"))
                 for name, v in columns.items()}
        saving(lambda: write_columns(args.load_table, table,
                                     comment="treadsim characterize: load sweeps, a(F_z) = "
                                             "a_ref (F_z/F_ref)^n from C = 2 k_b a^2"),
               args.load_table)
        wrote.append(f"{args.load_table} ({len(sweeps)} load sweep(s))")
    return report, wrote


def _characteristics_plot(curve: SlipCurve, ch: Characteristics,
                          mf: MagicFormulaFit | None, folder: Path) -> Path:
    """Write the characteristics figure of ``curve`` to ``folder/<source>_<test>.png``."""
    from .analysis.figures import characteristics_figure, save_figure

    title = (f"{Path(curve.source).name} [{curve.test}]: compound {curve.compound}, "
             f"{curve.machine}, {curve.load:g} N, {curve.speed * 3.6:.3g} km/h")
    fig = characteristics_figure(curve.slip, curve.force, ch, mf=mf,
                                 slip_kind=curve.slip_kind, title=title)
    return save_figure(fig, _characteristics_path(curve, folder))


def _characteristics_path(curve: SlipCurve, folder: Path) -> Path:
    """``folder/<source stem>_<test>.png``: where the figure of ``curve`` goes."""
    from .plots.common import file_stem

    return folder / f"{file_stem(f'{Path(curve.source).stem}_{curve.test}', 'curve')}.png"


def _refuse_existing_plots(paths: list[Path], overwrite: bool) -> None:
    """Before any work: FileExistsError (exit 2, one line) when one of the figures
    ``paths`` exists and ``overwrite`` is not set (as ``treadsim plot`` does)."""
    if not overwrite:
        from .plots.files import refuse_existing_files

        refuse_existing_files(paths)
