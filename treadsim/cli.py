"""The ``treadsim`` command: run, check and plot scenario files.

This module parses the arguments and prints; the work is done by the library
(:func:`treadsim.solve`, :mod:`treadsim.hdf5`, :mod:`treadsim.plots`,
:mod:`treadsim.readers`). The analysis commands are in :mod:`treadsim.cli_analysis`.

Exit codes: 0 success, 1 numerical failure, an interrupted run whose completed points are
saved (SIGINT, SIGTERM and SIGHUP alike, :mod:`treadsim.interrupts`) or an OS error after
solving (a full disk: :class:`~treadsim.output_paths.ResultNotSaved`), 2 bad input
(output paths are checked before solving), 3 an internal error (a bug: one line, the
traceback with -v), 130 interrupted before anything was solved (nothing written), 141
stdout closed by its reader (as after SIGPIPE; files already written are kept). User
errors are one line on stderr, never a traceback.
"""

from __future__ import annotations

import sys

from . import interrupts

_PROGRAM = __name__ == "__main__" or sys.argv[0].rsplit("/", 1)[-1] == "treadsim"
"""This module is the program (the console script or ``python -m treadsim.cli``), not
imported by one (a test, a notebook)."""

_CHILD = "--multiprocessing-fork" in getattr(sys, "orig_argv", ())
"""This process was spawned by :mod:`multiprocessing` from the program and re-runs the
program's script as its ``__mp_main__`` (a local Dask worker of ``treadsim study run``;
the flag ends the command line of :func:`multiprocessing.spawn.get_command_line`): a
Ctrl-C reaches the whole process group, and the program alone answers it."""

if _PROGRAM and _CHILD:   # no line and no traceback of its own: the program's is enough
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _PROGRAM = False
elif _PROGRAM:   # a signal from here on is one line, exit 130, never a traceback
    interrupts.guard_startup("treadsim: interrupted by {signal}; nothing written", 130)

import argparse  # noqa: E402 - after the start-up guard, on purpose
import logging  # noqa: E402
import os  # noqa: E402
from collections.abc import Callable, Sequence  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

from .blas import one_thread_environment  # noqa: E402
from .errors import TreadsimError  # noqa: E402
from .output_paths import ResultNotSaved, os_error_text  # noqa: E402

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3
EXIT_INTERRUPTED = 130
EXIT_BROKEN_PIPE = 141


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``treadsim`` command with ``argv`` (default: the command line); the exit code."""
    one_thread_environment()        # before NumPy and SciPy load their BLAS (treadsim.blas)
    with interrupts.handling():
        args = argparse.Namespace(verbose=False)
        try:
            try:    # builds the parser: imports the commands' modules, pint and NumPy
                args = _parser().parse_args(argv)
            except Exception as err:  # noqa: BLE001 - the signal's interruption, or a bug
                # with a signal caught, what an import made of it (SIGINT 0.43 s into a
                # start-up surfaced from NumPy's import as "TypeError: expected a message
                # argument", a traceback and exit 1)
                _reraise_interruption(err)
                if {"-v", "--verbose"} & set(sys.argv[1:] if argv is None else argv):
                    raise
                print(_internal_error_line(err), file=sys.stderr)
                return EXIT_INTERNAL
            logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                                format="%(levelname)s: %(message)s", stream=sys.stderr)
            return _dispatch(args)
        except KeyboardInterrupt as err:
            return _interrupted(err, args)
        finally:
            if _PROGRAM:
                _quick_exit()


def _quick_exit() -> None:
    """Spare the program's exit the interpreter's last garbage collections over every
    object of NumPy, Numba, Pint and SciPy (2.6-3.4 s after a run on a loaded machine,
    0.4-0.7 s with this): ``gc.freeze`` exempts the objects alive now. The atexit
    handlers and the closing of files still run."""
    import gc

    gc.freeze()


def _dispatch(args: argparse.Namespace) -> int:
    """Run the command of ``args``; every error that is not a bug as one line."""
    try:
        try:
            return int(args.func(args))
        except Exception as err:  # noqa: BLE001 - re-raised, or the signal's interruption
            _reraise_interruption(err)
            raise
    except ResultNotSaved as err:    # an OS error after the work was done
        print(f"treadsim: {err}", file=sys.stderr)
        return EXIT_FAILED
    except TreadsimError as err:
        print(f"treadsim: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        # the reader of stdout went away (e.g. `| head`): files are already written;
        # silence the interpreter's own flush of stdout at exit
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    except OSError as err:   # before any work: a path that is missing, exists, unwritable
        print(f"treadsim: {_os_error_line(err)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except MemoryError:      # one not caught nearer (while solving: a failed result, exit 1)
        print("treadsim: out of memory; `treadsim check` estimates what the scenario needs "
              "(TREADSIM_MEMORY_LIMIT sets the limit)", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as err:  # noqa: BLE001 - one line, not a traceback, for the user
        if args.verbose:
            raise
        print(_internal_error_line(err), file=sys.stderr)
        return EXIT_INTERNAL


def _internal_error_line(err: Exception) -> str:
    """The one line of an exception that is a bug in treadsim."""
    return (f"treadsim: internal error ({type(err).__name__}: {err}); this is a bug in "
            "treadsim - rerun with -v for the traceback and report it")


def _reraise_interruption(err: Exception) -> None:
    """Raise the interruption again when a signal stopped the command and ``err`` is what
    the code it landed in made of it: the signal handler's ``Interrupted`` raised inside
    a library that turns exceptions into its own (numba's compiled import helpers report
    any exception during an import as ``ImportError: numba._devicearray failed to
    import``; seen when SIGINT arrived 1.5 s into a start-up). A result that could not
    be saved keeps its own message."""
    signum = interrupts.caught_signal()
    if signum is not None and not isinstance(err, ResultNotSaved):
        raise interrupts.Interrupted(signum) from err


def _interrupted(err: KeyboardInterrupt, args: argparse.Namespace) -> int:
    """One line for a signal that stopped a command: exit 1 when a results file with
    the completed work was written (``args.saved``), else 130."""
    from .interrupts import signal_name

    how = signal_name(getattr(err, "signum", 2))
    saved = getattr(args, "saved", None)
    try:
        if saved is not None:
            print(f"treadsim: interrupted by {how}; {saved} is complete, the plots are not",
                  file=sys.stderr)
        else:
            print(f"treadsim: interrupted by {how}; nothing written", file=sys.stderr)
    except OSError:          # the terminal went away with the hangup
        pass
    return EXIT_FAILED if saved is not None else EXIT_INTERRUPTED


def _os_error_line(err: OSError) -> str:
    """``path: reason`` of an OS error, in one line."""
    if err.filename is not None and err.strerror:
        return f"{err.filename}: {os_error_text(err)}"
    return str(err)


def _parser() -> argparse.ArgumentParser:
    """The argument parser of every command."""
    from . import __version__

    p = argparse.ArgumentParser(prog="treadsim", description=(
        "Contact-patch simulator of a rolling rubber wheel (brush model, LAT100 disk)."))
    p.add_argument("--version", action="version", version=f"treadsim {__version__}")
    p.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = p.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="solve every test of a scenario file")
    run.add_argument("scenario", type=Path, help="scenario file (TOML)")
    run.add_argument("-o", "--output", type=Path,
                     help="results file (HDF5); default: <scenario file stem>.h5 in the "
                          "current folder")
    plots = run.add_mutually_exclusive_group()
    plots.add_argument("--plots", type=Path, metavar="DIR",
                       help="folder for the plots; default: <output stem>_plots")
    plots.add_argument("--no-plots", action="store_true", help="write no plots")
    run.add_argument("--overwrite", action="store_true",
                     help="replace an existing output and its plots")
    run.add_argument("--threads", type=int, default=None,
                     help="threads for the numerical kernels (default: all cores; the "
                          "points of a steady sweep with a rigid carcass run in parallel, "
                          "a large single point its rows, and small kernel calls stay on "
                          "one thread, so the default is not slower than 1 on a busy "
                          "machine)")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.set_defaults(func=_run)

    check = sub.add_parser("check", help="validate a scenario; print it in SI units")
    check.add_argument("scenario", type=Path)
    check.set_defaults(func=_check)

    val = sub.add_parser("validate", help="bristle solver against the closed form and "
                                          "exact results; non-zero exit on any failure")
    val.add_argument("--sizes", default="50,100,200,400",
                     help="grid sizes n_x to run, comma-separated (default 50,100,200,400)")
    val.add_argument("--threads", type=int, default=None)
    val.set_defaults(func=_validate)

    over = sub.add_parser("overlay", help="overlay the same tests of several results files")
    over.add_argument("results", type=Path, nargs="+",
                      help="results files (HDF5) and measured curves (CSV with sidecar)")
    over.add_argument("--decimal", choices=(".", ","), help="decimal mark of the CSV files")
    over.add_argument("-o", "--output", type=Path, metavar="DIR", default=Path("overlay"),
                      help="folder for the plots (default: overlay)")
    over.add_argument("--overwrite", action="store_true", help="replace existing plots")
    over.set_defaults(func=_overlay)

    plot = sub.add_parser("plot", help="plots from a results file")
    plot.add_argument("results", type=Path, help="results file (HDF5)")
    plot.add_argument("-o", "--output", type=Path, metavar="DIR",
                      help="folder for the plots; default: <results stem>_plots")
    plot.add_argument("--overwrite", action="store_true", help="replace existing plots")
    plot.set_defaults(func=_plot)

    from . import cli_analysis, cli_report, cli_study
    cli_analysis.add_commands(sub)
    cli_report.add_report(sub)
    cli_study.add_commands(sub)
    for command in sub.choices.values():   # -v after the command too: `treadsim run X -v`
        command.add_argument("-v", "--verbose", action="store_true", default=argparse.SUPPRESS,
                             help="log progress details (as before the command)")
    return p


def _run(args: argparse.Namespace) -> int:
    """``treadsim run``: check the output paths, solve, write the results file, then the
    plots. A signal keeps the completed points (exit 1; 130 when none was solved)."""
    from .hdf5 import write_result
    from .output_paths import check_output_file, check_output_folder, default_output
    from .readers import RESULTS_SUFFIXES
    from .result import Status
    from .solve import load_scenario, solve
    from .thermal.programme import programme_lines

    scenario = load_scenario(args.scenario)
    out: Path = args.output or default_output(args.scenario)
    if out.exists() and os.path.samefile(out, args.scenario):     # links, case-folding too
        raise TreadsimError(f"output {out} is the scenario file itself; give another -o")
    check_output_file(out, args.overwrite, "output")
    if out.suffix.lower() not in RESULTS_SUFFIXES:      # e.g. -o results.csv
        logging.getLogger("treadsim").warning(
            "-o %s: the results file is HDF5 whatever its name (give it .h5); for CSV "
            "tables run `treadsim export %s --csv DIR` after it", out, out)
    folder = None if args.no_plots else args.plots or out.with_name(f"{out.stem}_plots")
    if folder is not None:
        from .plots.files import existing_figures, refuse_existing_files

        check_output_folder(folder)
        if not args.overwrite:
            refuse_existing_files(existing_figures(folder, [t.name for t in scenario.test]))
    if args.threads is not None and args.threads < 1:
        raise TreadsimError(f"--threads must be >= 1 (got {args.threads})")
    result = solve(scenario, threads=args.threads, reference=True,
                   progress=None if args.no_progress else _ProgressBars())
    interrupted = result.status is Status.INTERRUPTED
    if interrupted and not any(t.n_points for t in result.tests):
        print(f"treadsim: {result.message or 'interrupted'} before any point was solved; "
              "nothing written", file=sys.stderr)
        return EXIT_INTERRUPTED
    try:
        write_result(result, out, overwrite=args.overwrite)
    except OSError as err:
        raise ResultNotSaved(f"{out}: results not saved: {_reason(err)}") from None
    except KeyboardInterrupt:   # held back during the write: the file is in place
        args.saved = out
        raise
    args.saved = out
    print(f"wrote {out} ({len(result.tests)} test(s), status {result.status}, "
          f"run {result.stats.run_time:.3g} s, compile {result.stats.compile_time:.3g} s)")
    for line in programme_lines(result.tests):       # abrasion programmes: the total loss
        print(line)
    if folder is not None and interrupted:
        print(f"no plots of an interrupted run; `treadsim plot {out}` makes them")
    elif folder is not None:
        paths = _plots(lambda: _plot_result(result, folder, args.overwrite), folder)
        print(f"wrote {len(paths)} plot(s) to {folder}")
    if not result.success:
        print(f"treadsim: {result.message}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _plot_result(result: Any, folder: Path, overwrite: bool) -> list[Path]:
    from .plots import plot_result
    return plot_result(result, folder, overwrite=overwrite)


def _plots(write: Callable[[], list[Path]], folder: Path) -> list[Path]:
    """Run ``write()``; an existing file stays bad input (exit 2, nothing written), any
    other OS error (a full disk) is :class:`ResultNotSaved` (exit 1)."""
    try:
        return write()
    except FileExistsError:
        raise
    except OSError as err:
        raise ResultNotSaved(f"plots not written to {folder}: {_reason(err)}") from None


def _reason(err: OSError) -> str:
    """The reason of an OS error (with its file when it names one)."""
    if not err.strerror:
        return str(err)
    return _os_error_line(err) if err.filename is not None else os_error_text(err)


class _ProgressBars:
    """One tqdm bar per test, on stderr."""

    def __init__(self) -> None:
        self._bars: dict[str, object] = {}

    def __call__(self, test: str, done: int, total: int) -> None:
        from tqdm import tqdm
        bar = self._bars.get(test)
        if bar is None:
            bar = self._bars[test] = tqdm(total=total, desc=test, unit="pt", leave=True,
                                          file=sys.stderr, disable=None)
        bar.update(done)  # type: ignore[attr-defined]
        if bar.n >= total:  # type: ignore[attr-defined]
            bar.close()  # type: ignore[attr-defined]


def _check(args: argparse.Namespace) -> int:
    """``treadsim check``: print the validated scenario in SI units, then the resource
    estimates of its tests (a scenario too large for this machine is refused, exit 2)."""
    from .resources import estimate_scenario, format_estimates, out_of_memory_message
    from .scenario import describe, load_scenario
    from .solve import check_scenario

    scenario = None
    try:
        scenario = check_scenario(load_scenario(args.scenario))
        print(describe(scenario))
    except MemoryError:
        raise TreadsimError(out_of_memory_message(scenario, "while checking the scenario")
                            ) from None
    print(format_estimates(estimate_scenario(scenario)))
    return EXIT_OK


def _validate(args: argparse.Namespace) -> int:
    """``treadsim validate``: the validation cases, each row printed (and flushed) as soon
    as its case is done, the running case on a status bar on stderr; exit 1 when any
    fails."""
    from .validate import CASES, run_validation
    from .validation import table_header

    try:
        sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    except ValueError:
        raise TreadsimError(
            f"--sizes must be integers like 50,100,200 (got {args.sizes!r})") from None
    if len(sizes) < 2 or any(s < 4 for s in sizes):
        raise TreadsimError(f"--sizes needs at least two grids of n_x >= 4 (got {args.sizes!r})")
    if sizes != sorted(set(sizes)):         # an order of convergence needs finer grids
        raise TreadsimError(f"--sizes must increase, each grid finer than the one before "
                            f"(got {args.sizes!r})")
    if args.threads:
        import numba
        numba.set_num_threads(args.threads)
    width = max(len(name) for name in CASES)
    print(table_header(width), flush=True)
    status = _CaseStatus(len(CASES), width)
    try:
        results = run_validation(sizes, on_start=status.start, on_result=status.done)
    finally:
        status.close()
    failed = [r.name for r in results if not r.passed]
    if failed:
        print(f"treadsim: {len(failed)} validation case(s) failed", file=sys.stderr)
        return EXIT_FAILED
    print(f"all {len(results)} cases pass")
    return EXIT_OK


class _CaseStatus:
    """The case running, on a tqdm bar on stderr (none when stderr is not a terminal);
    each finished case's row on stdout, flushed at once (a pipe sees it too)."""

    def __init__(self, total: int, width: int) -> None:
        from tqdm import tqdm

        self._tqdm = tqdm
        self._width = width
        self._bar = tqdm(total=total, unit="case", file=sys.stderr, disable=None,
                         leave=False, bar_format="{desc} [{n_fmt}/{total_fmt}, {elapsed}]")

    def start(self, name: str) -> None:
        self._bar.set_description_str(f"running {name}")

    def done(self, result: Any) -> None:
        from .validation import table_row

        self._tqdm.write(table_row(result, self._width), file=sys.stdout)
        sys.stdout.flush()
        self._bar.update(1)

    def close(self) -> None:
        self._bar.close()


def _overlay(args: argparse.Namespace) -> int:
    """``treadsim overlay``: the tests shared by several results files, overlaid."""
    from .output_paths import check_output_folder
    from .overlay import plot_overlays
    from .readers import overlay_inputs

    results, curves = overlay_inputs(args.results, args.decimal)
    check_output_folder(args.output)
    paths = _plots(lambda: plot_overlays(results, args.output, overwrite=args.overwrite,
                                         measured=curves), args.output)
    if not paths:
        raise TreadsimError("the files share no test of the same kind: nothing to overlay")
    print(f"wrote {len(paths)} plot(s) to {args.output}")
    return EXIT_OK


def _plot(args: argparse.Namespace) -> int:
    """``treadsim plot``: the figures of a results file, with its closed-form overlay."""
    from .output_paths import check_output_folder
    from .readers import read_results_file

    result = read_results_file(args.results)
    folder = args.output or args.results.with_name(f"{args.results.stem}_plots")
    check_output_folder(folder)
    paths = _plots(lambda: _plot_result(result, folder, args.overwrite), folder)
    print(f"wrote {len(paths)} plot(s) to {folder}")
    return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
