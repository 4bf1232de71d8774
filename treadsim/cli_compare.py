"""``treadsim compare``: alpha vs kappa at equal theoretical slip, the lab slip angle of
equal slip speed (Eq. 34), and the ranking of compounds in two tables.

Registered by :func:`treadsim.cli_analysis.add_commands`. The curves are read by
:func:`treadsim.readers.modality_curve`, the tables by
:func:`treadsim.tables.read_compound_column`; the report and the tables written come from
:mod:`treadsim.reports`. Bad input is a one-line :class:`~treadsim.errors.TreadsimError`.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .cli_options import floats, guard, refuse_existing, saving, speed
from .errors import TreadsimError

if TYPE_CHECKING:
    from .analysis import ModalityCurve, RankComparison

EXIT_OK = 0

__all__ = ["add_compare"]


def add_compare(sub: Any) -> None:
    """Add ``compare`` to the subparsers ``sub``."""
    cmp = sub.add_parser("compare", help="alpha vs kappa at theoretical slip, lab vs tire "
                                         "slip speed (Eq. 34), compound rankings")
    cmp.add_argument("--alpha", metavar="A", help="slip-angle sweep: CSV or RESULTS.h5:TEST")
    cmp.add_argument("--kappa", metavar="K", help="slip-ratio sweep: CSV or RESULTS.h5:TEST")
    cmp.add_argument("--branch", choices=("positive", "negative"), default="positive",
                     help="compare at sigma >= 0 (driving) or <= 0 (braking)")
    cmp.add_argument("--points", type=int, default=101, help="theoretical-slip grid size")
    cmp.add_argument("--lab-speed", metavar="SPEED",
                     help="LAT100 speed for the equal-slip-speed angle (Eq. 34)")
    cmp.add_argument("--tire-speed", metavar="SPEED",
                     help="tire speed for Eq. 34 (default: the --alpha curve's speed)")
    cmp.add_argument("--at", metavar="S[,S...]", default="0.1",
                     help="tire theoretical slips for Eq. 34 (default 0.1)")
    cmp.add_argument("--slip-speed", metavar="SPEED",
                     help="tire slip speed for Eq. 34, instead of --tire-speed and --at")
    cmp.add_argument("--rank", nargs=2, type=Path, metavar=("LAB.csv", "ROAD.csv"),
                     help="two tables with a compound column (e.g. from characterize)")
    cmp.add_argument("--by", default="stiffness", help="column to rank by (default stiffness)")
    cmp.add_argument("--labels", default="lab,road", help="names of the two tables")
    cmp.add_argument("--ascending", action="store_true", help="rank 1 for the smallest value")
    cmp.add_argument("-o", "--output", type=Path, help="output table (CSV, or HDF5 for .h5)")
    cmp.add_argument("--plots", type=Path, metavar="DIR", help="folder for the plots")
    cmp.add_argument("--overwrite", action="store_true")
    cmp.set_defaults(func=_compare)


def _compare(args: argparse.Namespace) -> int:
    """``treadsim compare``: pick the comparison the options ask for."""
    from .readers import modality_curve

    modes = [bool(args.alpha or args.kappa), bool(args.rank)]
    eq34 = bool(args.lab_speed or args.slip_speed)
    if sum(modes) > 1:
        raise TreadsimError("give either --alpha/--kappa or --rank, not both")
    if not any(modes) and not eq34:
        raise TreadsimError("nothing to compare: give --alpha and --kappa, --rank LAB ROAD, "
                            "or --lab-speed with --slip-speed (or with --tire-speed/--alpha)")
    if args.output:
        refuse_existing(args.output, args.overwrite)
    if args.rank:
        return _compare_rank(args)
    alpha = modality_curve(args.alpha, "alpha") if args.alpha else None
    if args.alpha or args.kappa:
        if not (args.alpha and args.kappa):
            if not eq34 or args.kappa:
                raise TreadsimError("comparing modalities needs both --alpha and --kappa")
        else:
            _compare_modalities(args, alpha, modality_curve(args.kappa, "kappa"))
    if eq34:
        _equal_slip_speed(args, alpha)
    return EXIT_OK


def _compare_modalities(args: argparse.Namespace, alpha: ModalityCurve,
                        kappa: ModalityCurve) -> None:
    """``--alpha`` with ``--kappa``: the two sweeps at equal theoretical slip (with the
    flash and tread entry temperatures when both results carry them: printed in degC,
    written in K; the forces figure gets a temperature panel)."""
    from .analysis.modalities import compare_modalities
    from .reports import modality_report, report_sigmas
    from .tables import write_columns

    if args.points < 2:
        raise TreadsimError(f"--points must be >= 2 (got {args.points})")
    cmp = guard(lambda: compare_modalities(alpha, kappa, branch=args.branch, num=args.points))
    rep = compare_modalities(alpha, kappa, branch=args.branch, sigma=report_sigmas(cmp.sigma))
    # every file first, then the table: a closed stdout (`| head`) loses no result
    wrote = []
    if args.output:
        saving(lambda: write_columns(
            args.output, cmp.columns(),
            comment=f"alpha: {alpha.label} (shares: {alpha.shares_from}); kappa: "
                    f"{kappa.label} (shares: {kappa.shares_from})"), args.output)
        wrote.append(args.output)
    if args.plots:
        from .analysis.figures import (
            modality_forces_figure,
            modality_ratio_figure,
            modality_shares_figure,
            save_figure,
        )
        for name, make in (("modality_forces", modality_forces_figure),
                           ("modality_shares", modality_shares_figure),
                           ("modality_ratio", modality_ratio_figure)):
            path = args.plots / f"{name}.png"
            post = _measured_as_points if name == "modality_forces" else _unchanged
            wrote.append(saving(lambda m=make, p=path, f=post: save_figure(f(m(cmp), args), p),
                                path))
    for line in modality_report(alpha, kappa, cmp, rep):
        print(line)
    for path in wrote:
        print(f"wrote {path}")


def _unchanged(fig: Any, args: argparse.Namespace) -> Any:
    return fig


def _measured_as_points(fig: Any, args: argparse.Namespace) -> Any:
    """The forces figure with each measured sweep (a CSV ``--alpha`` or ``--kappa``) drawn
    as points with its +-1 sigma noise band (:func:`treadsim.plots.measured.curve_noise`)
    instead of a line, in its two force panels (line 0: alpha, line 1: kappa)."""
    from .analysis import read_curve
    from .plots.measured import MEASURED_STYLE, curve_noise
    from .readers import RESULTS_SUFFIXES

    for index, spec in enumerate((args.alpha, args.kappa)):
        path = Path(spec)
        if path.suffix.lower() in RESULTS_SUFFIXES or not path.is_file():
            continue
        sigma, estimated = curve_noise(read_curve(path), "force")
        band = f"noise +-{sigma:.3g} N{' est.' if estimated else ''}"
        for ax in fig.axes[:2]:
            line = ax.get_lines()[index]
            line.set(linestyle="none", **{k: v for k, v in MEASURED_STYLE.items()
                                         if k != "linestyle"})
            line.set_label(f"{line.get_label()} (measured, {band})")
            x, y = line.get_xdata(), line.get_ydata()
            ax.fill_between(x, y - sigma, y + sigma, color=line.get_color(), alpha=0.18,
                            linewidth=0)
            ax.legend(fontsize=8)
    return fig


def _equal_slip_speed(args: argparse.Namespace, alpha: ModalityCurve | None) -> None:
    """``--lab-speed``: the LAT100 slip angle of equal slip speed (Eq. 34)."""
    from .analysis.modalities import equal_slip_speed, lab_slip_angle

    if not args.lab_speed:
        raise TreadsimError("--slip-speed needs --lab-speed (the LAT100 speed)")
    lab = speed(args.lab_speed, "--lab-speed")
    if args.slip_speed:
        if args.tire_speed:
            raise TreadsimError("give --slip-speed or --tire-speed, not both")
        vs = speed(args.slip_speed, "--slip-speed")
        fwd = float(lab_slip_angle(vs, lab))
        trv = float(lab_slip_angle(vs, lab, convention="travel"))
        print(f"slip speed {vs * 3.6:.4g} km/h: the Grosch wheel at {lab * 3.6:.4g} km/h needs "
              f"alpha = {math.degrees(fwd):.2f} deg (Eq. 34, atan(V_s/V)); with V the "
              f"travel speed, asin(V_s/V) = {_deg(trv)}")
        return
    if args.tire_speed:
        tire = speed(args.tire_speed, "--tire-speed")
    elif alpha is not None and alpha.speed is not None:
        tire = alpha.speed
    else:
        raise TreadsimError("--lab-speed needs --tire-speed, --slip-speed or an --alpha curve")
    sigmas = floats(args.at, "--at")
    fwd = equal_slip_speed(tire, lab, tire_sigma=sigmas)
    trv = equal_slip_speed(tire, lab, tire_sigma=sigmas, convention="travel")
    for k, s in enumerate(sigmas):
        print(f"tire at {tire * 3.6:.4g} km/h, theoretical slip {s:g} (alpha "
              f"{math.degrees(math.atan(s)):.3g} deg): slip speed {fwd.slip_speed[k] * 3.6:.4g} "
              f"km/h -> the Grosch wheel at {lab * 3.6:.4g} km/h needs alpha = "
              f"{math.degrees(fwd.lab_slip_angle[k]):.2f} deg (Eq. 34); with V the travel "
              f"speed: {trv.slip_speed[k] * 3.6:.4g} km/h, alpha = "
              f"{_deg(float(trv.lab_slip_angle[k]))}")


def _compare_rank(args: argparse.Namespace) -> int:
    """``--rank``: the compounds of two tables ranked by ``--by``, and their correlation."""
    from .analysis import compare_rankings
    from .reports import ranking_table
    from .tables import read_compound_column, read_optional_compound_column, write_text

    labels = [s.strip() for s in args.labels.split(",")]
    if len(labels) != 2 or not all(labels):
        raise TreadsimError(f"--labels needs two names, e.g. LAT100,tire (got {args.labels!r})")
    lab_path, road_path = args.rank
    x, x_unit = read_compound_column(lab_path, args.by)
    y, y_unit = read_compound_column(road_path, args.by)
    x_se = read_optional_compound_column(lab_path, f"{args.by}_stderr", x)
    y_se = read_optional_compound_column(road_path, f"{args.by}_stderr", y)
    rc = guard(lambda: compare_rankings(x, y, x_label=_label(labels[0], args.by, x_unit),
                                        y_label=_label(labels[1], args.by, y_unit),
                                        descending=not args.ascending))
    wrote = []
    if args.output:
        saving(lambda: write_text(args.output, ranking_table(rc, args.by, labels)), args.output)
        wrote.append(args.output)
    if args.plots:
        wrote.append(saving(lambda: _ranking_plot(rc, args.by, labels, x_se, y_se, args.plots),
                            args.plots))
    # the files are written: now the table (a closed stdout loses no result)
    print(rc.table())
    for path in wrote:
        print(f"wrote {path}")
    return EXIT_OK


def _ranking_plot(rc: RankComparison, by: str, labels: list[str], x_se: dict[str, float] | None,
                  y_se: dict[str, float] | None, folder: Path) -> Path:
    """Write the ranking figure to ``folder/ranking_<by>.png``, with error bars when both
    tables have ``<by>_stderr``."""
    from .analysis.figures import ranking_figure, save_figure

    errs = {}
    if x_se is not None and y_se is not None:
        errs = {"x_err": [x_se[c] for c in rc.compounds],
                "y_err": [y_se[c] for c in rc.compounds]}
    fig = ranking_figure(rc, title=f"compounds ranked by {by}: {labels[0]} vs {labels[1]}",
                         names=(labels[0], labels[1]), **errs)
    return save_figure(fig, folder / f"ranking_{by}.png")


def _label(name: str, column: str, unit: str) -> str:
    """``"LAT100 stiffness [N/rad]"`` (no brackets without a unit)."""
    return f"{name} {column} [{unit}]" if unit else f"{name} {column}"


def _deg(rad: float) -> str:
    """An angle [rad] in deg, or that it cannot be reached (NaN)."""
    return "unreachable (V_s > V)" if not math.isfinite(rad) else f"{math.degrees(rad):.2f} deg"
