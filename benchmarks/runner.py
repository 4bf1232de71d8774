"""``python -m benchmarks``: measure, print the table, write the JSON.

Sections: compile (first call in fresh processes), kernels (rigid coulomb and
exponential, Numba at 1 and 2 threads and the NumPy twin), thermal (the thermal rigid
kernel against the exponential rigid kernel at 200 x 50, issue 13), hardware (operation count and
this machine's rates), closed-form, end-to-end (``treadsim run``), memory.
``--quick`` runs kernels at 200x50 and 400x100, hardware and closed-form, with smaller
time budgets. The machine is shared: every figure is a median over repeats with its
spread (max - min) / median, and each kernel entry has ``cpu_share`` (CPU time over
wall time x threads; well below 1 = descheduled by other work).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

FULL_GRIDS = [(100, 10), (200, 50), (400, 100), (1000, 200)]
QUICK_GRIDS = [(200, 50), (400, 100)]
LAWS = ("coulomb", "exponential")
SECTIONS = ("compile", "kernels", "thermal", "hardware", "closed-form", "end-to-end", "memory",
            "study")
QUICK_SECTIONS = ("kernels", "thermal", "hardware", "closed-form")
RESULTS = Path(__file__).resolve().parent / "results"
DEFAULT_JSON = RESULTS / "local.json"
"""Where a run writes its JSON unless ``--json`` says otherwise (untracked, .gitignore)."""
LATEST_JSON = RESULTS / "latest.json"
"""The committed results file: written only with ``--save-latest``."""
BUDGETS = {  # seconds: one Numba call at 1 thread, one Numba measurement, one twin grid
    "full": {"call": 2.5, "measure": 6.0, "twin": 5.0},
    "quick": {"call": 0.6, "measure": 1.5, "twin": 1.0},
}
SCHEMA = "treadsim-benchmarks/1"


def _grid(text: str) -> tuple[int, int]:
    nx, ny = text.lower().split("x")
    return int(nx), int(ny)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="reduced set in under a minute")
    p.add_argument("--json", type=Path, default=DEFAULT_JSON, metavar="PATH",
                   help="results file (default benchmarks/results/local.json, untracked)")
    p.add_argument("--save-latest", action="store_true",
                   help="also write the committed benchmarks/results/latest.json")
    p.add_argument("--contended", action="store_true",
                   help="run the 91-point sweep of the issue (200 x 20) with the default "
                        "threads and with --threads 1, idle and beside a bounded busy "
                        "process (JSON key 'contended')")
    p.add_argument("--grids", type=lambda s: [_grid(g) for g in s.split(",")],
                   help="kernel grids, e.g. 200x50,400x100 (default: 4 grids; quick: 2)")
    p.add_argument("--laws", type=lambda s: s.split(","), default=list(LAWS),
                   help="friction laws: coulomb,exponential")
    p.add_argument("--sections", type=lambda s: s.split(","),
                   help=f"comma list of {', '.join(SECTIONS)} (default: all; quick: "
                        f"{', '.join(QUICK_SECTIONS)})")
    p.add_argument("--no-numpy", action="store_true", help="skip the NumPy twin")
    p.add_argument("--kernels-rev", metavar="REV",
                   help="benchmark the kernels of git revision REV (exported to a temporary "
                        "package that shadows the working tree's kernels/; treadsim itself "
                        "is the working tree's) instead of the working tree's kernels/")
    p.add_argument("--wait-idle", type=float, default=0.0, metavar="S",
                   help="wait up to S seconds in all (half of it at the start, up to 20 s "
                        "before each kernel grid) for other processes to use < 0.3 cores "
                        "(the machine is shared); the load found is recorded")
    args = p.parse_args(argv)
    mode = "quick" if args.quick else "full"
    args.mode = mode
    args.grids = args.grids or (QUICK_GRIDS if args.quick else FULL_GRIDS)
    args.sections = args.sections or list(QUICK_SECTIONS if args.quick else SECTIONS)
    bad = set(args.sections) - set(SECTIONS)
    if bad:
        p.error(f"unknown sections {sorted(bad)}; choose from {', '.join(SECTIONS)}")
    bad = set(args.laws) - set(LAWS)
    if bad:
        p.error(f"unknown laws {sorted(bad)}; choose from {', '.join(LAWS)}")
    return args


def _elastic_grids(args: argparse.Namespace) -> list[tuple[int, int]]:
    """The grids of the elastic section: the rigid grids of this run from 200 x 50 on, at
    most 400 cells long (all of them when none is that big); the first alone in --quick."""
    grids = [g for g in args.grids if g[0] * g[1] >= 10_000 and g[0] <= 400] or args.grids
    return grids[:1] if args.quick else grids


def kinds_timed(args: argparse.Namespace, threads: int) -> tuple[str, ...]:
    """The warm-up kinds (``treadsim_kernels._warm.KINDS``) of the kernels the in-process
    sections of this run call, with up to ``threads`` threads: ``advance_rigid`` for the
    kernel table and the thermal section's reference, the elastic kernel's plain loop
    (and its parallel loop where an elastic grid has enough bristles for it on more than
    one thread), the thermal kernel."""
    from treadsim_kernels.elastic import rows_in_parallel

    kinds = ["rigid"] if {"kernels", "thermal"} & set(args.sections) else []
    if "kernels" in args.sections:
        kinds.append("elastic")
        if any(rows_in_parallel(nx * ny, threads) for nx, ny in _elastic_grids(args)):
            kinds.append("elastic-parallel")
    if "thermal" in args.sections:
        kinds.append("thermal")
    return tuple(kinds)


def _compile_first(args: argparse.Namespace) -> float:
    """Have treadsim's warm-up compile the kernels this run times (:func:`kinds_timed`)
    into their own cache, in a child process, unless the cache holds them
    (``treadsim_kernels.ensure_compiled``): the run then times the cached code every
    ``treadsim run`` executes, and a first run after a kernel edit shows the warm-up's
    status line with the expected time instead of sitting silent at its first call (143 s
    of a ``--quick`` once). Returns the seconds spent."""
    import logging

    import numba
    from treadsim_kernels import ensure_compiled

    kinds = kinds_timed(args, numba.config.NUMBA_NUM_THREADS)
    status = logging.getLogger("treadsim_kernels.compile")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(message)s"))
    status.addHandler(handler)
    try:
        return ensure_compiled(kinds) if kinds else 0.0
    finally:
        status.removeHandler(handler)


def run(argv: list[str] | None = None) -> dict:
    args = parse_args(argv)
    t_start = time.perf_counter()
    tmp_obj = tempfile.TemporaryDirectory(prefix="treadsim-bench-")
    tmp = Path(tmp_obj.name)
    results: dict = {"schema": SCHEMA, "mode": args.mode, "json_path": str(args.json),
                     "contended": None,
                     "sections": args.sections, "budgets_s": BUDGETS[args.mode], "notes": []}
    from . import end_to_end, machine

    if args.kernels_rev:
        if "treadsim_kernels" in sys.modules:
            raise SystemExit("--kernels-rev needs a fresh process (treadsim_kernels imported)")
        src = _export_kernels(args.kernels_rev, tmp / "src")
        sys.path.insert(0, str(src))
        os.environ["PYTHONPATH"] = os.pathsep.join(
            [str(src), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)
        results["kernels_rev"] = args.kernels_rev
    wait_left = [args.wait_idle]

    def settle(cap: float) -> dict | None:
        """Wait (within what is left of --wait-idle) for other work to calm down."""
        if args.wait_idle <= 0:
            return None
        info = machine.wait_idle(min(cap, wait_left[0]))
        wait_left[0] = max(0.0, wait_left[0] - info["waited_s"])
        return info

    results["background"] = settle(args.wait_idle / 2) or machine.wait_idle(0.0)
    # compile time in fresh processes first: the cache they write is then used here

    fresh = "numba" not in sys.modules      # else: called from a process that uses numba
    kind = "compile into an empty NUMBA_CACHE_DIR"
    if "compile" in args.sections:
        print("compile: first call in fresh processes ...", file=sys.stderr, flush=True)
        results["compile"] = end_to_end.compile_times(tmp)
        cache = tmp / "cache-compile"
        kind = "load from the cache the compile section wrote"
    else:   # the kernels' own cache, kept between runs: --quick does not compile again
        cache = None
        kind = ("the kernels' own cache (kept between runs; the kinds timed compiled into it "
                "first, in a child, when missing)")
    saved = os.environ.get("NUMBA_CACHE_DIR")
    if not fresh:
        kind = "numba was already imported: its cache settings as they were"
    elif cache is not None:
        os.environ["NUMBA_CACHE_DIR"] = str(cache)
    # numba is imported from here on, with that cache directory
    from . import closed_form_bench, hardware, kernel_bench, targets
    from .problem import make_problem, well_posedness_margin

    results["machine"] = machine.describe()
    import treadsim_kernels

    kdir = Path(treadsim_kernels.__file__).resolve().parent
    results["kernels_source"] = {"path": str(kdir), "sha256": machine.kernels_sha256(kdir),
                                 "revision": args.kernels_rev or "working tree"}
    if cache is None and fresh and not args.kernels_rev:
        results["compiled_first_in_child_s"] = _compile_first(args)
    results["first_call_in_process_s"] = kernel_bench.warm_up()
    results["first_call_in_process_kind"] = kind
    results["threading_layer"] = machine.threading_layer()
    b = BUDGETS[args.mode]
    results["problem"] = {
        "description": ("compound A Grosch wheel on the LAT100 (scenarios/lat100_compound_A"
                        ".toml): k = 4.22e8 N/m^3, a = 3.7 mm, b = 9 mm, parabolic pressure "
                        "normalised to 65 N, 3.7 km/h, track radius 100 mm, slip angle 10 "
                        "deg, slip ratio 0; steps = 2 contact passes from undeformed "
                        "bristles"),
        "coulomb": {"mu": 1.2},
        "exponential": {"mu_static": 1.2, "mu_kinetic": 0.6, "v_c_m_per_s": 0.5,
                        "exponent": 1.0, "loss_factor": 0.3, "loss_frequency_Hz": 10.0,
                        "damping_N_s_per_m3": float(make_problem("exponential", 8, 2)
                                                    .params[2]),
                        "well_posedness_margin_200x50": well_posedness_margin(
                            make_problem("exponential", 200, 50))},
    }
    kernels: list[dict] = []
    if "kernels" in args.sections:
        for law in args.laws:
            for nx, ny in args.grids:
                print(f"kernels: rigid-{law} {nx}x{ny} ...", file=sys.stderr, flush=True)
                bg = settle(20.0)
                entries = kernel_bench.measure(law, nx, ny, b["call"], b["measure"], b["twin"],
                                               with_twin=not args.no_numpy)
                for e in entries:
                    if bg is not None:
                        e["busy_cores_before"] = bg["busy_cores_before_start"]
                kernels += entries
    if "kernels" in args.sections:
        from . import elastic_bench
        print("kernels: elastic-coulomb vs rigid-coulomb ...", file=sys.stderr, flush=True)
        kernels += elastic_bench.measure(_elastic_grids(args))
    results["kernels"] = kernels
    if "thermal" in args.sections:
        from . import thermal_bench
        print("thermal: rigid-thermal vs rigid-exponential ...", file=sys.stderr, flush=True)
        settle(20.0)
        results["thermal"] = thermal_bench.measure()
    if "hardware" in args.sections:
        print("hardware: operation rates ...", file=sys.stderr, flush=True)
        rates = hardware.measure_rates(scale=0.5 if args.quick else 1.0)
        import treadsim_kernels.advance as kadvance

        fast_path = hasattr(kadvance, "_advance_row_coulomb")
        per_grid = []
        for k in kernels:
            if k["kernel"] == "rigid-coulomb" and k["threads"] == 1:
                lim = hardware.limit(rates, k["stick_fraction"], k["updates_per_s"], fast_path)
                k["fraction_of_scalar_limit"] = lim["fraction_of_scalar_limit"]
                per_grid.append({"nx": k["nx"], "ny": k["ny"], "limit": lim})
        results["hardware_limit"] = {
            "rates": rates, "per_grid": per_grid,
            "counts": {"fast_stick": hardware.FAST_STICK, "fast_slide": hardware.FAST_SLIDE,
                       "stick_as_compiled": hardware.STICK_AS_COMPILED,
                       "slide_as_compiled": hardware.SLIDE_AS_COMPILED,
                       "stick_minimal": hardware.STICK_MINIMAL,
                       "slide_minimal": hardware.SLIDE_MINIMAL,
                       "reasoning": "benchmarks/hardware.py (module docstring)"},
        }
    results.setdefault("c_updates_per_s", None)   # filled by the compiled-C peer
    results.setdefault("kernel_over_c", None)
    if "kernels" in args.sections:          # the compiled-C peer (benchmarks/c_peer.py)
        from .c_peer import add_to_results
        add_to_results(results, args.quick, args.grids)
    if "closed-form" in args.sections:
        print("closed form ...", file=sys.stderr, flush=True)
        results["closed_form"] = closed_form_bench.measure(
            points=1_000_000, repeats=3 if args.quick else 5)
    if "end-to-end" in args.sections:
        print("end to end: treadsim run ...", file=sys.stderr, flush=True)
        results["end_to_end"] = end_to_end.measure(tmp)
    if "memory" in args.sections:
        print("memory: 1000 x 200 in a subprocess ...", file=sys.stderr, flush=True)
        results["memory"] = end_to_end.memory(tmp)
    if "study" in args.sections:
        from .study_bench import study_section
        results["study"] = study_section(args.quick)
    if args.contended:
        from . import contended
        print("contended: 91-point sweep, default vs --threads 1, idle and beside a busy "
              "process ...", file=sys.stderr, flush=True)
        results["contended"] = contended.measure(tmp, quick=args.quick)
    results["targets"] = targets.evaluate(kernels)
    results["target_definitions"] = dict(targets.TARGETS)
    try:
        results["machine"]["load_average_at_end"] = os.getloadavg()
    except OSError:
        pass
    end_sha = machine.kernels_sha256(kdir)
    results["kernels_source"]["sha256_at_end"] = end_sha
    if end_sha != results["kernels_source"]["sha256"]:
        results["notes"].append(
            f"the kernel sources in {kdir} changed during the run: subprocesses started "
            "after the change (end-to-end, memory) ran the new code")
    results["notes"] += [
        "updates_per_s = updates_timed / median_s with updates_timed = nx * rows_timed * "
        "steps; rows_timed < ny means a subset of the rows (spread evenly) was advanced "
        "to keep the run short (rows are independent with a rigid carcass)",
        "spread = (max - min) / median of the repeat times",
        "numpy_updates_per_s is the single-threaded NumPy twin on the same problem; "
        "numpy.method 'windows' = timed on 3 windows of steps and scaled to the 2 passes "
        "(kernel_bench.py); numba_over_numpy uses the Numba rate of the entry's thread count",
        "cpu_share = CPU time / (wall time x threads) over the repeats: below ~0.9 the "
        "measurement shared its cores with other work",
    ]
    if fresh:
        if saved is None:
            os.environ.pop("NUMBA_CACHE_DIR", None)
        else:
            os.environ["NUMBA_CACHE_DIR"] = saved
    results["runtime_s"] = time.perf_counter() - t_start
    text = json.dumps(results, indent=1, default=_default) + "\n"
    for path in {args.json, *((LATEST_JSON,) if args.save_latest else ())}:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    tmp_obj.cleanup()
    return results


def _export_kernels(rev: str, dest: Path) -> Path:
    """``kernels/`` of git revision ``rev`` as the package ``treadsim_kernels`` in ``dest``."""
    import io
    import subprocess
    import tarfile

    repo = Path(__file__).resolve().parent.parent
    data = subprocess.run(["git", "archive", "--format=tar", rev, "kernels"], cwd=repo,
                          capture_output=True, check=True).stdout
    pkg = dest / "treadsim_kernels"
    pkg.mkdir(parents=True)
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        for member in tar.getmembers():
            if member.isfile() and member.name.startswith("kernels/"):
                rel = member.name[len("kernels/"):]
                if "/" in rel:
                    continue
                (pkg / rel).write_bytes(tar.extractfile(member).read())
    return dest


def _default(obj):
    import numpy as np

    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, tuple):
        return list(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def main(argv: list[str] | None = None) -> int:
    results = run(argv)
    from .report import summary

    print(summary(results))
    return 0
