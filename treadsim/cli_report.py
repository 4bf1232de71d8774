"""The command ``treadsim report``: LAT100 curve -> fitted compound -> road -> HTML page.

::

    treadsim report --data LAT100.csv [--data ...] --scenario BASE.toml --road ROAD.toml
                    -o REPORT.html [--params tread.kb,friction.mu] [--test alpha-sweep]
                    [--grid NX,NY] [--sigma N] [--threads N] [--pdf] [--overwrite]

Every input is read and checked, and every output path checked (an existing one refused
without ``--overwrite``), before any work; each stage prints a line on stderr. The work
is :mod:`treadsim.report`. ``--pdf`` also prints the page to ``REPORT.pdf`` with headless
Chromium (bad input, exit 2, when none is installed).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from .cli_options import floats, guard, refuse_existing, saving
from .cli_options import grid as grid_option
from .errors import TreadsimError

EXIT_OK, EXIT_FAILED = 0, 1

__all__ = ["add_report"]


def add_report(sub: Any) -> None:
    """Add ``report`` to the subparsers ``sub``."""
    rep = sub.add_parser("report", help="fit a LAT100 curve, predict the road, write an "
                                        "HTML report")
    rep.add_argument("--data", type=Path, action="append", required=True, metavar="CSV",
                     help="measured curve (CSV with its sidecar TOML); repeat for several")
    rep.add_argument("--scenario", type=Path, required=True,
                     help="base scenario of the lab machine (TOML)")
    rep.add_argument("--road", type=Path, required=True,
                     help="road scenario: its steady slip-angle / slip-ratio sweeps are "
                          "predicted with the fitted compound")
    rep.add_argument("-o", "--output", type=Path, required=True, help="report page (HTML)")
    rep.add_argument("--params", default="tread.kb,friction.mu",
                     help="dotted keys to fit, comma-separated (default tread.kb,friction.mu)")
    rep.add_argument("--test", default="alpha-sweep",
                     help="test of the base scenario the curves are evaluated with; "
                          "several comma-separated (default alpha-sweep)")
    rep.add_argument("--grid", metavar="NX,NY",
                     help="bristle grid for the fit evaluations (default: the scenario's)")
    rep.add_argument("--sigma", metavar="N[,N...]",
                     help="standard deviation of the data [N], one or one per curve")
    rep.add_argument("--threads", type=int, default=None)
    rep.add_argument("--pdf", action="store_true",
                     help="also print the page to <output stem>.pdf with headless Chromium")
    rep.add_argument("--overwrite", action="store_true", help="replace existing outputs")
    rep.set_defaults(func=_report)


def _report(args: argparse.Namespace) -> int:
    """``treadsim report``: check, fit, predict, write the page (and the PDF)."""
    from .output_paths import publish_bytes
    from .report import ReportInputs, build_page, check_inputs, run_pipeline

    refuse_existing(args.output, args.overwrite)
    if args.output.suffix.lower() == ".pdf" and not args.pdf:    # the page is HTML
        raise TreadsimError(f"-o {args.output}: the report page is HTML; give -o "
                            f"{args.output.with_suffix('.html')} (and --pdf for a PDF beside "
                            "it)")
    pdf = args.output.with_suffix(".pdf") if args.pdf else None
    if pdf is not None:
        from .report.pdf import find_chromium
        if pdf == args.output:
            raise TreadsimError(f"--pdf: the output {args.output} already ends in .pdf")
        refuse_existing(pdf, args.overwrite)
        if find_chromium() is None:
            raise TreadsimError("--pdf needs chromium (or google-chrome) on PATH; none found")
    inputs = ReportInputs(
        data=tuple(args.data), scenario=args.scenario, road=args.road,
        params=tuple(p.strip() for p in args.params.split(",") if p.strip()),
        tests=tuple(t.strip() for t in args.test.split(",") if t.strip()),
        grid=grid_option(args.grid),
        sigma=tuple(floats(args.sigma, "--sigma")) if args.sigma else None,
        threads=args.threads)
    start = time.perf_counter()

    def progress(line: str) -> None:
        print(f"treadsim report: {line} ({time.perf_counter() - start:.0f} s)",
              file=sys.stderr, flush=True)

    progress("reading and checking the inputs")
    report = guard(lambda: check_inputs(inputs))
    report = guard(lambda: run_pipeline(report, progress))
    progress("writing the page")
    page = build_page(report)
    saving(lambda: publish_bytes(page.encode("utf-8"), args.output,
                                 overwrite=args.overwrite), args.output)
    wrote = [args.output]
    if pdf is not None:
        from .report.pdf import print_pdf
        progress("printing the PDF")
        saving(lambda: print_pdf(args.output, pdf), pdf)
        wrote.append(pdf)
    assert report.bristle is not None
    print(report.bristle.table())
    for path in wrote:
        print(f"wrote {path}")
    if not report.bristle.success:
        print(f"treadsim: the bristle fit did not converge: {report.bristle.message}",
              file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK
