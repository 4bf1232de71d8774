"""Output files and signals of ``treadsim run``, ``plot`` and ``overlay`` (issue 12, items
4 and 5).

Every expectation is a fact of the setup: which path was given, which signal was sent
after how many points, what the scenario file is called; none is copied from the code's
own output. Signals are real (``signal.raise_signal`` delivers them to this process
through the handlers the command installs); the full disk is a real ``EFBIG`` from a
file-size limit in a child process, and ``ENOSPC`` from ``os.write``.
"""

import errno
import importlib
import os
import signal
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

import treadsim
from treadsim import interrupts
from treadsim.cli import main
from treadsim.output_paths import publish_bytes

ROOT = Path(__file__).resolve().parents[2]
COMPOUND_A = ROOT / "scenarios" / "lat100_compound_A.toml"
SOLVE = importlib.import_module("treadsim.solve")   # the module (treadsim.solve is the function)


def closed_form_copy(folder: Path, name: str = "wet.toml", scenario_name: str | None = None
                     ) -> Path:
    """Compound A solved in closed form (fast), written to ``folder/name``."""
    text = COMPOUND_A.read_text(encoding="utf-8").replace('solver = "bristle"',
                                                          'solver = "closed-form"')
    if scenario_name is not None:
        text = text.replace('name = "lat100-compound-A"', f'name = "{scenario_name}"')
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def bristle_copy(folder: Path, points: int = 6) -> Path:
    """Compound A with the bristle solver on a small grid: one sweep of ``points``."""
    text = COMPOUND_A.read_text(encoding="utf-8")
    text = text.replace("nx = 100 ", "nx = 20 ").replace("ny = 10 ", "ny = 2 ")
    text = text.replace("num = 121 }", f"num = {points} }}").replace("fields = true",
                                                                     "fields = false")
    text = text.split("[[test]]")
    path = folder / "small.toml"
    path.write_text(text[0] + "[[test]]" + text[1], encoding="utf-8")
    return path


def one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith("treadsim: "), err
    assert "Traceback" not in err and "internal error" not in err
    return err


def leftovers(folder: Path) -> list[str]:
    """Temporary files left in ``folder`` (their names start with a dot)."""
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


@pytest.fixture
def no_solving(monkeypatch):
    """Make solving an error: a check that must come before it is seen to."""
    def boom(*args, **kwargs):
        raise AssertionError("solved although the output path was bad")

    monkeypatch.setattr(SOLVE, "solve", boom)


# --------------------------------------------------------------------------- names


def test_default_output_is_named_after_the_scenario_file(tmp_path, monkeypatch, capsys):
    """``wet.toml`` -> ``./wet.h5`` in the current folder, whatever ``[scenario] name``
    says; a name that is a path (``../elsewhere/victim``) is refused before solving."""
    work, elsewhere = tmp_path / "work", tmp_path / "elsewhere"
    work.mkdir()
    elsewhere.mkdir()
    scenario = closed_form_copy(tmp_path, "wet.toml", scenario_name="victim")
    monkeypatch.chdir(work)
    assert main(["run", str(scenario), "--no-plots"]) == 0
    assert sorted(p.name for p in work.iterdir()) == ["wet.h5"]
    assert "wrote wet.h5" in capsys.readouterr().out
    with h5py.File(work / "wet.h5") as f:
        assert f.attrs["scenario_name"] == "victim"    # kept as data only
    path_name = closed_form_copy(tmp_path, "dry.toml", scenario_name="../elsewhere/victim")
    assert main(["run", str(path_name), "--no-plots"]) == 2
    assert "scenario.name" in capsys.readouterr().err
    assert list(elsewhere.iterdir()) == [] and sorted(p.name for p in work.iterdir()) == [
        "wet.h5"]


# --------------------------------------------------------------------------- before solving


@pytest.mark.parametrize("case", ["folder", "dangling", "parent-file", "proc", "exists"])
def test_bad_output_is_refused_before_solving(case, tmp_path, capsys, no_solving):
    scenario = closed_form_copy(tmp_path)
    out = tmp_path / "out.h5"
    if case == "folder":
        out.mkdir()
    elif case == "dangling":
        out.symlink_to(tmp_path / "nowhere" / "x.h5")
    elif case == "parent-file":
        (tmp_path / "plain").write_text("a file")
        out = tmp_path / "plain" / "out.h5"
    elif case == "proc":
        out = Path("/proc/self/treadsim.h5")
    elif case == "exists":
        out.write_bytes(b"older results")
    assert main(["run", str(scenario), "-o", str(out), "--no-plots"]) == 2
    line = one_line(capsys)
    assert {"folder": "is a folder", "dangling": "dangling symbolic link",
            "parent-file": "plain is not a folder", "proc": "under /proc",
            "exists": "exists; use --overwrite"}[case] in line
    if case == "exists":
        assert out.read_bytes() == b"older results"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_folder_is_refused_before_solving(tmp_path, capsys, no_solving):
    scenario = closed_form_copy(tmp_path)
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o555)
    assert main(["run", str(scenario), "-o", str(locked / "out.h5"), "--no-plots"]) == 2
    assert "cannot create a file in" in one_line(capsys)


def test_plots_folder_that_is_a_file_is_refused_before_solving(tmp_path, capsys,
                                                               no_solving):
    scenario = closed_form_copy(tmp_path)
    (tmp_path / "pics").write_text("a file")
    assert main(["run", str(scenario), "-o", str(tmp_path / "o.h5"), "--plots",
                 str(tmp_path / "pics")]) == 2
    assert "pics exists and is not a folder" in one_line(capsys)
    assert not (tmp_path / "o.h5").exists()


def test_run_refuses_to_replace_plots_without_overwrite(tmp_path, capsys, no_solving):
    scenario = closed_form_copy(tmp_path)
    plots = tmp_path / "o_plots"
    plots.mkdir()
    (plots / "alpha-sweep_forces.png").write_bytes(b"an older figure")
    assert main(["run", str(scenario), "-o", str(tmp_path / "o.h5")]) == 2
    assert "alpha-sweep_forces.png exists" in one_line(capsys)
    assert (plots / "alpha-sweep_forces.png").read_bytes() == b"an older figure"


# --------------------------------------------------------------------------- plot, overlay


def test_plot_and_overlay_refuse_to_overwrite_without_the_flag(tmp_path, capsys):
    scenario = closed_form_copy(tmp_path)
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    assert main(["run", str(scenario), "-o", str(a), "--no-plots"]) == 0
    assert main(["run", str(scenario), "-o", str(b), "--no-plots"]) == 0
    pics = tmp_path / "pics"
    assert main(["plot", str(a), "-o", str(pics)]) == 0
    written = {p.name: p.stat().st_mtime_ns for p in pics.iterdir()}
    assert "alpha-sweep_forces.png" in written
    capsys.readouterr()
    assert main(["plot", str(a), "-o", str(pics)]) == 2
    line = one_line(capsys)
    assert "alpha-sweep_forces.png exists" in line and "--overwrite" in line
    assert {p.name: p.stat().st_mtime_ns for p in pics.iterdir()} == written
    assert main(["plot", str(a), "-o", str(pics), "--overwrite"]) == 0

    over = tmp_path / "over"
    assert main(["overlay", str(a), str(b), "-o", str(over)]) == 0
    capsys.readouterr()
    assert main(["overlay", str(a), str(b), "-o", str(over)]) == 2
    assert "overlay_alpha-sweep.png exists" in one_line(capsys)
    assert main(["overlay", str(a), str(b), "-o", str(over), "--overwrite"]) == 0


# --------------------------------------------------------------------------- after solving


def test_full_disk_is_exit_1_in_one_line_and_leaves_nothing(tmp_path, monkeypatch, capsys):
    """ENOSPC from the write: exit 1 (the run was solved), no file, no temporary file."""
    scenario = closed_form_copy(tmp_path)
    real_write = os.write

    def full(fd, data):
        if os.fstat(fd).st_size > 1000:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real_write(fd, data[:1000])

    monkeypatch.setattr(os, "write", full)
    out = tmp_path / "out" / "r.h5"
    assert main(["run", str(scenario), "-o", str(out), "--no-plots"]) == 1
    line = one_line(capsys)
    assert "results not saved" in line and "ENOSPC" in line and str(out) in line
    assert not out.exists() and leftovers(out.parent) == []


FILE_LIMIT_CHILD = """
import resource, signal, sys
from treadsim.cli import main
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)        # a write past the limit: EFBIG
resource.setrlimit(resource.RLIMIT_FSIZE, (20000, 20000))
sys.exit(main(sys.argv[1:]))
"""


def test_file_size_limit_is_exit_1_not_a_crash(tmp_path):
    """A real OS refusal (RLIMIT_FSIZE: EFBIG) in a child process: exit 1, one line, no
    file and no temporary file (the HDF5 library never sees the failing write)."""
    scenario = closed_form_copy(tmp_path)
    out = tmp_path / "r.h5"
    run = subprocess.run([sys.executable, "-c", FILE_LIMIT_CHILD, "run", str(scenario),
                          "-o", str(out), "--no-plots"], capture_output=True, text=True,
                         timeout=600, cwd=tmp_path)
    err = [ln for ln in run.stderr.strip().splitlines() if "closed-form" not in ln]
    assert run.returncode == 1, run.stderr
    assert len(err) == 1 and "results not saved" in err[0] and "EFBIG" in err[0], err
    assert not out.exists() and leftovers(tmp_path) == []


def test_publish_bytes_leaves_the_old_file_when_the_write_fails(tmp_path, monkeypatch):
    target = tmp_path / "t.bin"
    target.write_bytes(b"old")

    def broken(fd, data):
        raise OSError(errno.EIO, os.strerror(errno.EIO))

    monkeypatch.setattr(os, "write", broken)
    with pytest.raises(OSError) as err:
        publish_bytes(b"new" * 1000, target, overwrite=True)
    assert err.value.errno == errno.EIO
    assert target.read_bytes() == b"old" and leftovers(tmp_path) == []


def test_full_disk_while_plotting_is_exit_1(tmp_path, monkeypatch, capsys):
    scenario = closed_form_copy(tmp_path)
    out = tmp_path / "r.h5"
    assert main(["run", str(scenario), "-o", str(out), "--no-plots"]) == 0
    capsys.readouterr()
    import matplotlib.figure

    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", full)
    assert main(["plot", str(out), "-o", str(tmp_path / "p")]) == 1
    line = one_line(capsys)
    assert "plots not written" in line and "ENOSPC" in line


# --------------------------------------------------------------------------- signals


def signal_at_point(monkeypatch, signum: int, at_call: int) -> list[int]:
    """Send ``signum`` to this process at the start of steady point ``at_call`` (1-based)."""
    import treadsim.solvers.bristle.steady as steady

    original, calls = steady.steady_state, []

    def sending(*args, **kwargs):
        calls.append(1)
        if len(calls) == at_call:
            signal.raise_signal(signum)
        return original(*args, **kwargs)

    monkeypatch.setattr(steady, "steady_state", sending)
    return calls


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_signal_mid_sweep_saves_the_completed_points(signum, tmp_path, monkeypatch, capsys):
    """A signal at the start of the fourth point: points 1-3 are saved, status
    "interrupted", exit 1, one line naming the signal; no plots of a partial run. On one
    thread, so that the points run one by one (on two, the freely rolling points run in
    batches, and a signal waits for its batch: ``tests/solvers/test_steady_points.py``)."""
    scenario = bristle_copy(tmp_path, points=6)
    signal_at_point(monkeypatch, signum, 4)
    out = tmp_path / "r.h5"
    assert main(["run", str(scenario), "-o", str(out), "--no-progress", "--threads",
                 "1"]) == 1
    with h5py.File(out) as f:
        assert f.attrs["status"] == "interrupted"
        assert f["tests/alpha-sweep"].attrs["status"] == "interrupted"
        assert f["tests/alpha-sweep/Fy"].shape == (3,)
    err = capsys.readouterr().err
    assert signal.Signals(signum).name in err and "Traceback" not in err
    assert not (tmp_path / "r_plots").exists()
    assert leftovers(tmp_path) == []
    assert signal.getsignal(signum) is not interrupts._handler     # handlers restored


def test_signal_before_any_point_is_exit_130_and_writes_nothing(tmp_path, monkeypatch,
                                                                 capsys):
    scenario = bristle_copy(tmp_path, points=3)
    signal_at_point(monkeypatch, signal.SIGTERM, 1)
    out = tmp_path / "r.h5"
    assert main(["run", str(scenario), "-o", str(out), "--no-progress", "--threads",
                 "1"]) == 130         # one thread: no batch of points (see above)
    line = one_line(capsys)
    assert "SIGTERM" in line and "nothing written" in line
    assert list(tmp_path.iterdir()) == [scenario]


def test_signal_during_start_up_is_exit_130(tmp_path, monkeypatch, capsys):
    """A signal while the scenario is being read (start-up): exit 130, one line."""
    scenario = closed_form_copy(tmp_path)
    real = SOLVE.load_scenario

    def reading(path):
        signal.raise_signal(signal.SIGINT)
        return real(path)

    monkeypatch.setattr(SOLVE, "load_scenario", reading)
    assert main(["run", str(scenario), "-o", str(tmp_path / "r.h5")]) == 130
    assert "interrupted by SIGINT; nothing written" in one_line(capsys)
    assert not (tmp_path / "r.h5").exists()


def test_signal_during_the_write_leaves_the_complete_file(tmp_path, monkeypatch, capsys):
    """SIGINT while the file is being built: held back until it is in place; the file
    is whole (every test, status success), exit 1 (the plots were not made)."""
    import treadsim.hdf5 as hdf5

    scenario = closed_form_copy(tmp_path)
    real = hdf5._write_test

    def writing(*args):
        signal.raise_signal(signal.SIGINT)
        return real(*args)

    monkeypatch.setattr(hdf5, "_write_test", writing)
    out = tmp_path / "r.h5"
    assert main(["run", str(scenario), "-o", str(out)]) == 1
    assert "is complete, the plots are not" in one_line(capsys)
    back = treadsim.read_result(out)
    assert back.status == "success" and [t.name for t in back.tests] == ["alpha-sweep",
                                                                         "load-sweep"]
    assert leftovers(tmp_path) == [] and not (tmp_path / "r_plots").exists()


def test_signal_during_validate_is_one_line_exit_130(monkeypatch, capsys):
    import treadsim.validate as validate

    def running(sizes, **callbacks):
        signal.raise_signal(signal.SIGHUP)
        raise AssertionError("not stopped")

    monkeypatch.setattr(validate, "run_validation", running)
    assert main(["validate", "--sizes", "10,20"]) == 130
    assert "interrupted by SIGHUP" in one_line(capsys)


def test_transient_keeps_its_completed_part(tmp_path, monkeypatch):
    """A signal during the third kernel chunk of a transient: the steps of the chunks
    completed before it are saved (status "interrupted") and equal those of the
    uninterrupted run."""
    from treadsim.solvers.bristle import binding

    text = (ROOT / "scenarios" / "lat100_compound_A_step.toml").read_text(encoding="utf-8")
    scenario = treadsim.loads_scenario(text, source="step.toml")
    transient = [t for t in scenario.test if t.kind == "transient"][0]
    scenario = scenario.model_copy(update={"test": [transient]})
    full = treadsim.solve(scenario).tests[0]
    cells = scenario.grid.nx * scenario.grid.ny
    monkeypatch.setattr(binding, "CHUNK_UPDATES", 5 * cells)
    real, calls = binding._run_chunk, []

    def chunk(*args):
        calls.append(1)
        if len(calls) == 3:
            signal.raise_signal(signal.SIGTERM)
        real(*args)

    monkeypatch.setattr(binding, "_run_chunk", chunk)
    part = treadsim.solve(scenario)
    assert part.status == "interrupted"
    t = part.tests[0]
    assert t.status == "interrupted" and "SIGTERM" in t.message
    assert t.n_points == 15 < full.n_points
    assert t.fy.tobytes() == full.fy[:15].tobytes()
    assert t.distance.tobytes() == full.distance[:15].tobytes()


def test_a_signal_swallowed_by_other_code_still_stops_the_run(tmp_path, monkeypatch, capsys):
    """Code that catches everything (as some libraries do while importing) can swallow
    the Interrupted a SIGINT raises: the run still stops before its next unit of work,
    exit 130 and one line, nothing written (interrupts.check)."""
    from treadsim.solvers.bristle.method import Bristle

    prepare = Bristle.prepare

    def swallowing(self, scenario):
        try:
            signal.raise_signal(signal.SIGINT)
        except BaseException:     # the swallowing code
            pass
        return prepare(self, scenario)

    monkeypatch.setattr(Bristle, "prepare", swallowing)
    scenario = bristle_copy(tmp_path, points=3)
    out = tmp_path / "r.h5"
    assert main(["run", str(scenario), "-o", str(out), "--no-progress"]) == 130
    line = one_line(capsys)
    assert "SIGINT" in line and "nothing written" in line
    assert not out.exists()
