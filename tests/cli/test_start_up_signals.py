"""SIGINT at any moment of the ``treadsim`` command's start-up (issue 12, item 4): one
line on stderr, exit 130, never a traceback.

The command is the installed console script in a child process, sent a real SIGINT after
a delay counted from the moment its first module has run: the moment it catches SIGTERM
(read from ``/proc/PID/status``; the interpreter itself catches only SIGINT, and a signal
while the interpreter and its ``site`` start, before any line of treadsim, is Python's to
handle). The delays span the rest of the start-up: the imports (about 2 s on a loaded
machine), reading the scenario and the first kernel call.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
COMPOUND_A = ROOT / "scenarios" / "lat100_compound_A.toml"
TREADSIM = Path(sys.executable).with_name("treadsim")

pytestmark = [
    pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs /proc"),
    pytest.mark.skipif(not TREADSIM.exists(), reason="the console script is not installed"),
]


def catches(pid: int, signum: int) -> bool:
    """Whether process ``pid`` has a handler for ``signum`` (its bit in SigCgt)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("SigCgt:"):
                return bool(int(line.split()[1], 16) >> (signum - 1) & 1)
    except (OSError, ValueError):
        pass
    return False


@pytest.fixture(scope="module")
def scenario(tmp_path_factory) -> Path:
    """Compound A on the flat road, one slip angle on a 2400 x 400 grid, after one whole
    run of compound A as shipped.

    The run puts the rigid coulomb kernel the command calls in the cache (on a fresh cache
    the command compiles it in a child and says so on stderr first: that status line is
    not what these cases are about). The fine grid makes the point take seconds (2.3e9
    bristle updates: `treadsim run` solved it in 3.5 s on one thread here, 5.5 s in
    all), so that the latest delay still lands before it is solved; and
    stays under the run-time estimate's notice (10 s at the estimate's rates), which
    would be a second line on stderr. Three slip angles on 2000 x 200 (8e8 updates each)
    stopped being enough once the kernel passed 1 G/s: in a clean-clone run of
    2026-12-25 the first of them was solved before the 1.5 s signal.
    """
    from treadsim.validation.builders import scenario_text, steady_test

    folder = tmp_path_factory.mktemp("start-up")
    subprocess.run([str(TREADSIM), "run", str(COMPOUND_A), "-o", str(folder / "r.h5"),
                    "--no-plots", "--no-progress"], capture_output=True, check=True,
                   timeout=900)
    fine = folder / "fine.toml"
    fine.write_text(scenario_text(2400, steady_test(slip_angle='["5 deg"]'), ny=400),
                    encoding="utf-8")
    return fine


@pytest.mark.slow
@pytest.mark.parametrize("delay", [0.0, 0.05, 0.15, 0.3, 0.6, 1.0, 1.5])
def test_sigint_during_start_up_is_one_line_and_exit_130(delay, tmp_path, scenario):
    output = tmp_path / "r.h5"
    child = subprocess.Popen(
        [str(TREADSIM), "run", str(scenario), "-o", str(output), "--no-plots",
         "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "NUMBA_NUM_THREADS": "1"})
    deadline = time.monotonic() + 30.0
    while not catches(child.pid, signal.SIGTERM) and child.poll() is None:
        assert time.monotonic() < deadline, "treadsim never started"
        time.sleep(0.002)
    time.sleep(delay)
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=120)
    lines = err.strip().splitlines()
    assert child.returncode == 130, (child.returncode, err)
    assert len(lines) == 1 and lines[0].startswith("treadsim: interrupted"), err
    assert "SIGINT" in lines[0] and "nothing written" in lines[0]
    assert not output.exists()


def test_import_treadsim_loads_no_heavy_library():
    code = ("import sys, treadsim; print(sorted(m for m in ('numpy', 'pint', 'h5py', 'numba', "
            "'scipy', 'pydantic') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


def test_every_public_name_is_there_and_solve_stays_the_function():
    import importlib

    import treadsim

    for name in treadsim.__all__:
        assert getattr(treadsim, name) is not None, name
    module = importlib.import_module("treadsim.solve")    # the submodule of the same name
    assert treadsim.solve is module.solve and callable(treadsim.solve)
    assert treadsim.units is importlib.import_module("treadsim.units")
    with pytest.raises(AttributeError):
        treadsim.no_such_name  # noqa: B018


def _command_with_parser(monkeypatch, command) -> None:
    """Make ``treadsim.cli.main`` run ``command(args)`` whatever its arguments."""
    import argparse

    from treadsim import cli

    class Parser:
        def parse_args(self, argv):
            return argparse.Namespace(func=command, verbose=False)

    monkeypatch.setattr(cli, "_parser", Parser)


def test_a_signal_a_library_turned_into_another_error_is_still_an_interruption(
        monkeypatch, capsys):
    """numba's compiled import helpers report any exception raised during an import, the
    signal handler's ``Interrupted`` too, as ``ImportError: numba._devicearray failed to
    import`` (a clean-clone run of 2026-12-25: SIGINT 1.5 s into the start-up, exit 3 and
    "a bug in treadsim"). With a signal caught, the command still says it was
    interrupted, in one line, exit 130; the same error without a signal stays an internal
    error (exit 3)."""
    from treadsim import cli

    def interrupted_import(args) -> int:
        try:
            os.kill(os.getpid(), signal.SIGINT)     # the handler raises Interrupted here
            time.sleep(5.0)
        except KeyboardInterrupt:
            raise ImportError("numba._devicearray failed to import") from None
        return 0

    _command_with_parser(monkeypatch, interrupted_import)
    assert cli.main([]) == 130
    assert capsys.readouterr().err.strip().splitlines() == [
        "treadsim: interrupted by SIGINT; nothing written"]

    def failed_import(args) -> int:
        raise ImportError("numba._devicearray failed to import")

    _command_with_parser(monkeypatch, failed_import)
    assert cli.main([]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "internal error (ImportError" in err[0]


def test_a_signal_while_the_parser_imports_the_commands_is_an_interruption(monkeypatch, capsys):
    """Building the parser imports the commands' modules and with them pint and NumPy: a
    clean-clone stress run of 2026-12-25 sent SIGINT 0.43 s into a start-up, and NumPy's
    import turned the handler's ``Interrupted`` into ``TypeError: expected a message
    argument``, which escaped ``main`` as a traceback with exit 1 (1 of 150 random
    delays). With a signal caught it is the interruption (one line, exit 130); the same
    error without one is an internal error in one line (exit 3)."""
    from treadsim import cli

    def interrupted_imports():
        try:
            os.kill(os.getpid(), signal.SIGINT)     # the handler raises Interrupted here
            time.sleep(5.0)
        except KeyboardInterrupt:
            raise TypeError("expected a message argument") from None

    monkeypatch.setattr(cli, "_parser", interrupted_imports)
    assert cli.main(["run", "x.toml"]) == 130
    assert capsys.readouterr().err.strip().splitlines() == [
        "treadsim: interrupted by SIGINT; nothing written"]

    def failed_imports():
        raise TypeError("expected a message argument")

    monkeypatch.setattr(cli, "_parser", failed_imports)
    assert cli.main(["run", "x.toml"]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "internal error (TypeError: expected a message argument)" in err[0]
