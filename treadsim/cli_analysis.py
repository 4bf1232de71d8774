"""The analysis commands of ``treadsim``: ``fit``, ``characterize`` and ``compare``.

Registered on the main parser by :func:`add_commands` (see :mod:`treadsim.cli`); the
same from Python is :mod:`treadsim.analysis`. Bad input is a one-line
:class:`~treadsim.errors.TreadsimError` (exit 2); an existing output file is refused
without ``--overwrite``.

::

    treadsim fit --scenario BASE.toml --data DATA.csv [--data ...] --test NAME
                 --params tread.kb,friction.mu [--method closed-form|bristle]
                 -o FITTED.toml [--plots DIR] [--overwrite]
    treadsim characterize DATA.csv|RESULTS.h5 [...] [--test NAME] [-o OUT.csv] [--plots DIR]
    treadsim compare --alpha A --kappa K [-o OUT.csv|OUT.h5] [--plots DIR]
    treadsim compare --slip-speed "5.8 km/h" --lab-speed "6.5 km/h"
    treadsim compare --rank LAB.csv ROAD.csv --by stiffness [-o OUT.csv] [--plots DIR]

``A`` and ``K`` are measured curves (CSV with sidecar) or solved tests
(``RESULTS.h5:TEST``). ``--rank`` takes two tables with a ``compound`` column, such as
the output of ``treadsim characterize``.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from . import units as u
from .errors import TreadsimError

EXIT_OK, EXIT_FAILED = 0, 1

__all__ = ["add_commands"]


def add_commands(sub: Any) -> None:
    """Add ``fit``, ``characterize`` and ``compare`` to the subparsers ``sub``."""
    fit = sub.add_parser("fit", help="fit scenario parameters to measured curves")
    fit.add_argument("--scenario", type=Path, required=True, help="base scenario (TOML)")
    fit.add_argument("--data", type=Path, action="append", required=True, metavar="CSV",
                     help="measured curve (CSV with its sidecar TOML); repeat for several")
    fit.add_argument("--test", required=True,
                     help="test of the scenario to evaluate the curves with; several, "
                          "comma-separated: each curve takes the one sweeping its slip")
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
    ch.set_defaults(func=_characterize)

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


# --------------------------------------------------------------------------- fit


def _fit(args: argparse.Namespace) -> int:
    from .analysis import read_curve
    from .analysis.fit import fit_scenario
    from .scenario import load_scenario

    _refuse_existing(args.output, args.overwrite)
    base = load_scenario(args.scenario)
    curves = [read_curve(p) for p in args.data]
    grid = None
    if args.grid:
        try:
            nx, ny = (int(v) for v in args.grid.split(","))
        except ValueError:
            raise TreadsimError(f"--grid must be NX,NY like 30,1 (got {args.grid!r})") from None
        if nx < 1 or ny < 1:
            raise TreadsimError(f"--grid needs NX, NY >= 1 (got {args.grid!r})")
        grid = (nx, ny)
    sigma = _floats(args.sigma, "--sigma") if args.sigma else None
    tests = [t.strip() for t in args.test.split(",") if t.strip()]
    result = _guard(lambda: fit_scenario(base, curves, tests, args.params, args.method,
                                         sigma=sigma, grid=grid, threads=args.threads))
    # every file first, then the report: a closed stdout (`| head`) loses no result
    _write_text(args.output, result.scenario_text)
    wrote = [args.output]
    if args.plots:
        from .analysis.figures import fit_figure, save_figure
        wrote.append(save_figure(fit_figure(result), args.plots / f"{args.output.stem}_fit.png"))
    print(result.table())
    for path in wrote:
        print(f"wrote {path}")
    if not result.success:
        print(f"treadsim: the fit did not converge: {result.message}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


# --------------------------------------------------------------------------- characterize

_SLIP_UNIT = {"slip_angle": ("deg", 180.0 / math.pi), "slip_ratio": ("-", 1.0)}
_CH_COLUMNS = [
    ("source", ""), ("compound", ""), ("machine", ""), ("test", ""), ("slip", ""),
    ("load", "N"), ("speed", "km/h"), ("points", ""), ("stiffness", "N/rad|N"),
    ("stiffness_stderr", "N/rad|N"), ("stiffness_window", "deg|-"), ("offset", "N"),
    ("offset_stderr", "N"), ("peak_force", "N"), ("peak_slip", "deg|-"),
    ("peak_band_slip", "deg|-"), ("sliding_estimate", "deg|-"), ("slip_end", "deg|-"),
    ("linear_end", "deg|-"), ("final_force", "N"),
    ("mf_B", "1/rad|1"), ("mf_C", "1"), ("mf_D", "N"), ("mf_E", "1"), ("mf_Sh", "deg|-"),
    ("mf_Sv", "N"), ("mf_stiffness", "N/rad|N"), ("mf_rms", "N"),
]


def _characterize(args: argparse.Namespace) -> int:
    from .analysis import characterize, fit_magic_formula

    if args.output:
        _refuse_existing(args.output, args.overwrite)
    if not args.sliding_tolerance > 0:
        raise TreadsimError(f"--sliding-tolerance must be > 0 (got {args.sliding_tolerance})")
    rows, report, wrote = [], [], []
    for item in _curves_of(args.inputs, args.test):
        kind = item["slip_kind"]
        unit, factor = _SLIP_UNIT[kind]
        ch = _guard(lambda it=item: characterize(it["slip"], it["force"],
                                                 sliding_tolerance=args.sliding_tolerance,
                                                 stiffness_fit=args.stiffness_fit,
                                                 slip_kind=it["slip_kind"]))
        mf = None
        if not args.no_magic_formula:
            mf = _guard(lambda it=item: fit_magic_formula(it["slip"], it["force"]))
        row: dict[str, Any] = {
            "source": item["source"], "compound": item["compound"],
            "machine": item["machine"], "test": item["test"], "slip": kind,
            "load": item["load"], "speed": item["speed"] * 3.6, "points": len(item["slip"]),
            "stiffness": ch.stiffness, "stiffness_stderr": ch.stiffness_stderr,
            "stiffness_window": ch.stiffness_window * factor, "offset": ch.offset,
            "offset_stderr": ch.offset_stderr, "peak_force": ch.peak_force,
            "peak_slip": ch.peak_slip * factor,
            "peak_band_slip": _times(ch.peak_band_slip, factor),
            "sliding_estimate": _times(ch.sliding_estimate, factor),
            "slip_end": ch.sweep_end * factor,
            "linear_end": ch.linear_end * factor, "final_force": ch.final_force}
        if mf is not None:
            p = mf.params
            row.update({"mf_B": p.B, "mf_C": p.C, "mf_D": p.D, "mf_E": p.E,
                        "mf_Sh": p.Sh * factor, "mf_Sv": p.Sv, "mf_stiffness": p.stiffness,
                        "mf_rms": mf.residual_rms})
        rows.append(row)
        report.append(_characteristics_line(item, ch, mf, unit, factor, args.sliding_tolerance))
        if args.plots:
            from .analysis.figures import characteristics_figure, save_figure
            title = (f"{Path(item['source']).name} [{item['test']}]: compound "
                     f"{item['compound']}, {item['machine']}, {item['load']:g} N, "
                     f"{item['speed'] * 3.6:.3g} km/h")
            fig = characteristics_figure(item["slip"], item["force"], ch, mf=mf,
                                         slip_kind=kind, title=title)
            stem = _safe(f"{Path(item['source']).stem}_{item['test']}")
            wrote.append(str(save_figure(fig, args.plots / f"{stem}.png")))
    if args.output:
        lines = ["# characteristic values (treadsim characterize); slip columns [deg|-]: deg "
                 "for slip_angle rows, plain numbers for slip_ratio rows; stiffness [N/rad|N] "
                 "likewise; empty: not reached; peak_band_slip: the force is within "
                 f"{_pct(args.sliding_tolerance)} of its peak from there on; sliding_estimate: "
                 "full sliding of the brush, atan(3 |F_peak - F_0| / C) (may lie beyond "
                 f"slip_end); zero-slip fit: {args.stiffness_fit}",
                 ", ".join(f"{n} [{un}]" if un else n for n, un in _CH_COLUMNS)]
        with_mf = [n for n, _ in _CH_COLUMNS]
        for row in rows:
            lines.append(", ".join(_cell(row.get(n)) for n in with_mf))
        _write_text(args.output, "\n".join(lines) + "\n")
        wrote.append(f"{args.output} ({len(rows)} curve(s))")
    # the files are written: now the report (a closed stdout loses no result)
    for line in report:
        print(line)
    for path in wrote:
        print(f"wrote {path}")
    return EXIT_OK


def _characteristics_line(item: dict[str, Any], ch: Any, mf: Any, unit: str, factor: float,
                          tol: float) -> str:
    """One line of ``characterize``: stiffness, offset, peak, near-peak band, full sliding."""
    kind = item["slip_kind"]
    band = ("- (still rising at the end)" if ch.peak_band_slip is None
            else f"{ch.peak_band_slip * factor:.4g} {unit}")
    formula = ("atan(3 (F_peak - F_0)/C)" if kind == "slip_angle"
               else "s/(1 - s), s = 3 (F_peak - F_0)/C")
    if ch.sliding_estimate is None:
        sliding = f"not reached by any slip (brush estimate, {formula})"
    else:
        beyond = (f", beyond the sweep's {ch.sweep_end * factor:.4g} {unit}"
                  if ch.sliding_beyond_sweep else "")
        sliding = (f"{ch.sliding_estimate * factor:.4g} {unit} (brush estimate, "
                   f"{formula}{beyond})")
    text = (f"{item['source']} [{item['test']}]: {item['compound']}, stiffness "
            f"{ch.stiffness:.5g} +- {ch.stiffness_stderr:.2g} "
            f"{'N/rad' if kind == 'slip_angle' else 'N'}, offset {ch.offset:.3g} +- "
            f"{ch.offset_stderr:.2g} N, peak {ch.peak_force:.5g} N at "
            f"{ch.peak_slip * factor:.4g} {unit}, within {_pct(tol)} of peak from {band}, "
            f"full sliding {sliding}")
    if mf is not None:
        text += (f"; Magic Formula B {mf.params.B:.4g} C {mf.params.C:.4g} D "
                 f"{mf.params.D:.4g} E {mf.params.E:.4g} (RMS {mf.residual_rms:.3g} N)")
    return text


def _times(value: float | None, factor: float) -> float | None:
    return None if value is None else value * factor


def _pct(share: float) -> str:
    return f"{100 * share:g} %"


def _curves_of(paths: Sequence[Path], test: str | None) -> list[dict[str, Any]]:
    """Every curve of the inputs: measured CSVs, or the slip sweeps of results files."""
    from .analysis import read_curve

    out = []
    for path in paths:
        if path.suffix.lower() in (".h5", ".hdf5"):
            result = _read_result(path)
            tests = [result.test(test)] if test else list(result.tests)
            if test is None:
                tests = [t for t in tests if tuple(t.swept) in (("slip_angle",), ("slip_ratio",))]
            if not tests:
                raise TreadsimError(f"{path}: no test sweeps slip_angle or slip_ratio alone")
            machine = _machine_of(result.scenario_text)
            for t in tests:
                if tuple(t.swept) not in (("slip_angle",), ("slip_ratio",)):
                    raise TreadsimError(f"{path}: test {t.name!r} sweeps "
                                        f"{', '.join(t.swept) or 'nothing'}; need a sweep of "
                                        "slip_angle or slip_ratio alone")
                kind = t.swept[0]
                out.append({"source": str(path), "compound": result.scenario_name,
                            "machine": machine, "test": t.name, "slip_kind": kind,
                            "slip": getattr(t, kind), "force": t.fy if kind == "slip_angle"
                            else t.fx, "load": float(t.load[0]), "speed": float(t.speed[0])})
        else:
            if test:
                raise TreadsimError(f"--test applies to results files, not to {path}")
            c = read_curve(path)
            out.append({"source": str(path), "compound": c.compound, "machine": c.machine,
                        "test": c.test, "slip_kind": c.slip_kind, "slip": c.slip,
                        "force": c.force, "load": c.load, "speed": c.speed})
    return out


def _machine_of(text: str) -> str:
    try:
        return str(tomllib.loads(text).get("machine", {}).get("kind", "flat"))
    except tomllib.TOMLDecodeError:
        return ""


# --------------------------------------------------------------------------- compare


def _compare(args: argparse.Namespace) -> int:
    modes = [bool(args.alpha or args.kappa), bool(args.rank)]
    eq34 = bool(args.lab_speed or args.slip_speed)
    if sum(modes) > 1:
        raise TreadsimError("give either --alpha/--kappa or --rank, not both")
    if not any(modes) and not eq34:
        raise TreadsimError("nothing to compare: give --alpha and --kappa, --rank LAB ROAD, "
                            "or --lab-speed with --slip-speed (or with --tire-speed/--alpha)")
    if args.output:
        _refuse_existing(args.output, args.overwrite)
    if args.rank:
        return _compare_rank(args)
    alpha = _modality(args.alpha, "alpha") if args.alpha else None
    if args.alpha or args.kappa:
        if not (args.alpha and args.kappa):
            if not eq34 or args.kappa:
                raise TreadsimError("comparing modalities needs both --alpha and --kappa")
        else:
            _compare_modalities(args, alpha, _modality(args.kappa, "kappa"))
    if eq34:
        _equal_slip_speed(args, alpha)
    return EXIT_OK


def _modality(spec: str, kind: str):
    from .analysis import read_curve
    from .analysis.modalities import curve_from_measured, curve_from_result

    path = Path(spec)
    test = None
    if not path.exists() and ":" in spec:
        head, test = spec.rsplit(":", 1)
        path = Path(head)
    if path.suffix.lower() in (".h5", ".hdf5"):
        result = _read_result(path)
        if test is None:
            want = "slip_angle" if kind == "alpha" else "slip_ratio"
            cands = [t for t in result.tests if tuple(t.swept) == (want,)]
            if len(cands) != 1:
                raise TreadsimError(f"{path}: {len(cands)} tests sweep {want} alone; name one "
                                    f"as {path}:TEST")
            t = cands[0]
        else:
            try:
                t = result.test(test)
            except KeyError as exc:
                raise TreadsimError(f"{path}: {exc.args[0]}") from None
        curve = _guard(lambda: curve_from_result(t, label=f"{result.scenario_name} {t.name}"))
    else:
        if test is not None:
            raise TreadsimError(f"{spec}: no such file")
        curve = curve_from_measured(read_curve(path))
    if curve.kind != kind:
        raise TreadsimError(f"--{kind} {spec} is a {curve.kind} sweep")
    return curve


def _compare_modalities(args: argparse.Namespace, alpha, kappa) -> None:
    from .analysis.modalities import compare_modalities

    if args.points < 2:
        raise TreadsimError(f"--points must be >= 2 (got {args.points})")
    cmp = _guard(lambda: compare_modalities(alpha, kappa, branch=args.branch, num=args.points))
    rep = compare_modalities(alpha, kappa, branch=args.branch,
                             sigma=_report_sigmas(cmp.sigma))
    # every file first, then the table: a closed stdout (`| head`) loses no result
    wrote = []
    if args.output:
        _write_columns(args.output, cmp.columns(),
                       comment=f"alpha: {alpha.label} (shares: {alpha.shares_from}); kappa: "
                               f"{kappa.label} (shares: {kappa.shares_from})")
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
            wrote.append(save_figure(make(cmp), args.plots / f"{name}.png"))
    print(f"alpha: {alpha.label} (shares from {alpha.shares_from or '-'}); kappa: "
          f"{kappa.label} (shares from {kappa.shares_from or '-'})")
    print(f"common theoretical slip {_num(cmp.sigma[0], '.4g')} .. "
          f"{_num(cmp.sigma[-1], '.4g')} ({cmp.sigma.size} points)")
    header = (f"{'sigma':>8} {'Fy_alpha':>10} {'Fx_kappa':>10} {'stat_a':>7} {'stat_k':>7} "
              f"{'ratio':>7} {'Vs_a':>7} {'Vs_k':>7}")
    print(header + "   (forces N, shares -, slip speeds km/h)")
    for j in range(rep.sigma.size):
        vals = [rep.sigma[j], rep.force_alpha[j], rep.force_kappa[j]]
        shares = [None if v is None else v[j] for v in
                  (rep.stationary_alpha, rep.stationary_kappa, rep.stationary_ratio)]
        speeds = [None if v is None else v[j] * 3.6 for v in
                  (rep.slip_speed_alpha, rep.slip_speed_kappa)]
        print(f"{_num(vals[0], '>8.4f')} {_num(vals[1], '>10.4g')} {_num(vals[2], '>10.4g')} "
              + " ".join(_fmt(v, 7, ".3f") for v in shares) + " "
              + " ".join(_fmt(v, 7, ".3g") for v in speeds))
    for path in wrote:
        print(f"wrote {path}")


def _report_sigmas(sigma: np.ndarray) -> list[float]:
    """Round theoretical slips inside the compared range (and its end)."""
    hi = float(np.max(np.abs(sigma)))
    lo = float(np.min(np.abs(sigma)))
    sign = 1.0 if sigma[-1] > 0 or sigma[0] > 0 else -1.0
    steps = [0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0]
    return [sign * s for s in steps if lo <= s < hi] + [sign * hi]


def _equal_slip_speed(args: argparse.Namespace, alpha) -> None:
    from .analysis.modalities import equal_slip_speed, lab_slip_angle

    if not args.lab_speed:
        raise TreadsimError("--slip-speed needs --lab-speed (the LAT100 speed)")
    lab = _speed(args.lab_speed, "--lab-speed")
    if args.slip_speed:
        if args.tire_speed:
            raise TreadsimError("give --slip-speed or --tire-speed, not both")
        vs = _speed(args.slip_speed, "--slip-speed")
        fwd = float(lab_slip_angle(vs, lab))
        trv = float(lab_slip_angle(vs, lab, convention="travel"))
        print(f"slip speed {vs * 3.6:.4g} km/h: the Grosch wheel at {lab * 3.6:.4g} km/h needs "
              f"alpha = {math.degrees(fwd):.2f} deg (Eq. 34, atan(V_s/V)); with V the "
              f"travel speed, asin(V_s/V) = {_deg(trv)}")
        return
    if args.tire_speed:
        tire = _speed(args.tire_speed, "--tire-speed")
    elif alpha is not None and alpha.speed is not None:
        tire = alpha.speed
    else:
        raise TreadsimError("--lab-speed needs --tire-speed, --slip-speed or an --alpha curve")
    sigmas = _floats(args.at, "--at")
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
    from .analysis import compare_rankings

    labels = [s.strip() for s in args.labels.split(",")]
    if len(labels) != 2 or not all(labels):
        raise TreadsimError(f"--labels needs two names, e.g. LAT100,tire (got {args.labels!r})")
    lab_path, road_path = args.rank
    x, x_unit = _values_table(lab_path, args.by)
    y, y_unit = _values_table(road_path, args.by)
    x_se = _optional_column(lab_path, f"{args.by}_stderr", x)
    y_se = _optional_column(road_path, f"{args.by}_stderr", y)
    rc = _guard(lambda: compare_rankings(x, y, x_label=_label(labels[0], args.by, x_unit),
                                         y_label=_label(labels[1], args.by, y_unit),
                                         descending=not args.ascending))
    wrote = []
    if args.output:
        k = rc.correlation
        lines = [f"# ranking by {args.by}: Pearson r = {k.pearson_r:.4f} "
                 f"[{k.pearson_ci[0]:.4f}, {k.pearson_ci[1]:.4f}], Spearman rho = "
                 f"{k.spearman_rho:.4f} [{k.spearman_ci[0]:.4f}, {k.spearman_ci[1]:.4f}] "
                 f"({100 * k.confidence:g} % CI), n = {k.n}",
                 f"compound, {labels[0]}_{args.by}, {labels[0]}_rank, {labels[1]}_{args.by}, "
                 f"{labels[1]}_rank"]
        for row in zip(rc.compounds, rc.x, rc.rank_x, rc.y, rc.rank_y, strict=True):
            lines.append(", ".join(_cell(v) for v in row))
        _write_text(args.output, "\n".join(lines) + "\n")
        wrote.append(args.output)
    if args.plots:
        from .analysis.figures import ranking_figure, save_figure
        errs = {}
        if x_se is not None and y_se is not None:
            errs = {"x_err": [x_se[c] for c in rc.compounds],
                    "y_err": [y_se[c] for c in rc.compounds]}
        fig = ranking_figure(rc, title=f"compounds ranked by {args.by}: {labels[0]} vs "
                                       f"{labels[1]}", names=(labels[0], labels[1]), **errs)
        wrote.append(save_figure(fig, args.plots / f"ranking_{args.by}.png"))
    # the files are written: now the table (a closed stdout loses no result)
    print(rc.table())
    for path in wrote:
        print(f"wrote {path}")
    return EXIT_OK


def _optional_column(path: Path, column: str,
                     like: dict[str, float]) -> dict[str, float] | None:
    """``column`` of the table (e.g. ``stiffness_stderr``) for the compounds of ``like``,
    or None if the table has no such column or a cell is not a finite number."""
    try:
        values, _ = _values_table(path, column)
    except TreadsimError:
        return None
    return values if set(like) <= set(values) else None


def _label(name: str, column: str, unit: str) -> str:
    """``"LAT100 stiffness [N/rad]"`` (no brackets without a unit)."""
    return f"{name} {column} [{unit}]" if unit else f"{name} {column}"


def _values_table(path: Path, column: str) -> tuple[dict[str, float], str]:
    """compound -> value of ``column`` from a CSV file with a header (units in [...]), and
    the column's unit.

    A unit with alternatives, ``[N/rad|N]`` as ``characterize`` writes it (the first for
    slip_angle rows, the second for slip_ratio rows), is resolved by the table's ``slip``
    column when all rows have the same kind of slip.
    """
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    except FileNotFoundError:
        raise TreadsimError(f"{path}: file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TreadsimError(f"{path}: cannot read ({exc})") from None
    if len(rows) < 2:
        raise TreadsimError(f"{path}: needs a header line and data rows")
    names = [c.split("[", 1)[0].strip() for c in rows[0]]
    units = [c.split("[", 1)[1].rsplit("]", 1)[0].strip() if "[" in c else ""
             for c in rows[0]]
    for need in ("compound", column):
        if need not in names:
            raise TreadsimError(f"{path}: no column {need!r} (header: "
                                f"{', '.join(n for n in names if n)})")
    ic, iv = names.index("compound"), names.index(column)
    out: dict[str, float] = {}
    for lineno, row in enumerate(rows[1:], start=2):
        name = row[ic].strip() if ic < len(row) else ""
        cell = row[iv].strip() if iv < len(row) else ""
        try:
            value = float(cell)
        except ValueError:
            raise TreadsimError(f"{path}: row {lineno}, column {column!r} is not a number "
                                f"(got {cell!r})") from None
        if not math.isfinite(value):
            raise TreadsimError(f"{path}: row {lineno}, column {column!r} is not finite")
        if name in out:
            raise TreadsimError(f"{path}: compound {name!r} appears twice")
        out[name] = value
    unit = units[iv]
    if "|" in unit:
        isl = names.index("slip") if "slip" in names else -1
        kinds = {r[isl].strip() if 0 <= isl < len(r) else "" for r in rows[1:]}
        choices = unit.split("|")
        if kinds == {"slip_angle"}:
            unit = choices[0]
        elif kinds == {"slip_ratio"} and len(choices) > 1:
            unit = choices[1]
    return out, unit


# --------------------------------------------------------------------------- helpers


def _guard(call):
    """Run ``call``; a ValueError of the analysis becomes a one-line TreadsimError."""
    try:
        return call()
    except ValueError as exc:
        raise TreadsimError(str(exc)) from None


def _refuse_existing(path: Path, overwrite: bool) -> None:
    if path.exists() and not overwrite:
        raise FileExistsError(f"{path} exists; use --overwrite to replace it")


def _write_text(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)


def _write_columns(path: Path, columns: dict[str, tuple[np.ndarray, str]],
                   comment: str = "") -> None:
    if path.suffix.lower() in (".h5", ".hdf5"):
        import h5py

        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.tmp")
        with h5py.File(tmp, "w") as fh:
            fh.attrs["description"] = comment
            for name, (values, unit) in columns.items():
                ds = fh.create_dataset(name, data=np.asarray(values, dtype=np.float64))
                ds.attrs["units"] = unit
        tmp.replace(path)
        return
    names = list(columns)
    lines = [f"# {comment}"] if comment else []
    lines.append(", ".join(f"{n} [{columns[n][1]}]" for n in names))
    n = len(next(iter(columns.values()))[0])
    for i in range(n):
        lines.append(", ".join(_cell(float(columns[c][0][i])) for c in names))
    _write_text(path, "\n".join(lines) + "\n")


def _read_result(path: Path):
    from .hdf5 import read_result

    if not path.exists():
        raise FileNotFoundError(f"{path}: no such results file")
    try:
        return read_result(path)
    except (OSError, KeyError) as exc:
        raise TreadsimError(f"{path}: not a treadsim results file ({exc})") from None


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float | np.floating):
        return "nan" if not math.isfinite(v) else f"{float(v) + 0.0:.10g}"   # no "-0"
    return str(v).replace(",", ";")


def _num(v: float, spec: str) -> str:
    """``format(v, spec)`` without a negative zero (-0.0 and values rounding to it)."""
    text = format(float(v) + 0.0, spec)
    if text.lstrip().startswith("-") and not any(ch in "123456789" for ch in text):
        text = text.replace("-", " " if text.startswith(" ") else "", 1)
    return text


def _fmt(v: float | None, width: int, spec: str) -> str:
    if v is None or not math.isfinite(v):
        return f"{'-':>{width}}"
    return f"{v:>{width}{spec}}"


def _floats(text: str, option: str) -> list[float]:
    try:
        values = [float(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise TreadsimError(f"{option} must be numbers separated by commas (got {text!r})"
                            ) from None
    if not values or not all(math.isfinite(v) for v in values):
        raise TreadsimError(f"{option} must be finite numbers (got {text!r})")
    return values


def _speed(text: str, option: str) -> float:
    try:
        value = u.to_si(text, u.SPEED)
    except ValueError as exc:
        raise TreadsimError(f"{option} {exc}") from None
    if not value > 0:
        raise TreadsimError(f"{option} must be > 0 (got {text!r})")
    return value


def _deg(rad: float) -> str:
    return "unreachable (V_s > V)" if not math.isfinite(rad) else f"{math.degrees(rad):.2f} deg"


def _safe(name: str) -> str:
    import re

    return re.sub(r"[^\w.-]+", "_", name).strip("_") or "curve"
