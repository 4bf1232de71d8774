"""``treadsim study`` as a user meets it, without a cluster: the progress bar's counts from
its first drawing, a scheduler that cannot be used (one line, exit 2, the folder as it was,
within the connect timeout), and the line saying which designs give no sensitivity."""

from __future__ import annotations

import io
import re
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from study_builders import study_text

from treadsim.cli import main
from treadsim.cli_study import _Bar
from treadsim.study.sensitivity import sensitivity_plan


def _postfix(text: str) -> str:
    """The last drawing of a tqdm bar written to a file (drawings end in ``\\r``)."""
    return [d for d in re.split(r"[\r\n]", text) if d.strip()][-1]


def test_bar_shows_the_skipped_runs_before_any_run_ends() -> None:
    out = io.StringIO()
    bar = _Bar(8, "tiny", file=out, disable=False)
    bar(0, 0, 3)               # the call run_study makes first: 5 of 8 finished before
    first = _postfix(out.getvalue())
    assert "5/8" in first
    assert "done 0, failed 0, skipped 5, remaining 3" in first
    bar(1, 0, 2)
    bar(1, 1, 1)
    last = _postfix(out.getvalue())
    assert "7/8" in last and "done 1, failed 1, skipped 5, remaining 1" in last
    bar.close()


def test_bar_of_a_study_with_nothing_left() -> None:
    out = io.StringIO()
    bar = _Bar(4, "tiny", file=out, disable=False)
    bar(0, 0, 0)
    assert "4/4" in _postfix(out.getvalue())
    assert "done 0, failed 0, skipped 4, remaining 0" in _postfix(out.getvalue())
    bar.close()


def _free_port() -> int:
    """A loopback port nothing listens on (bound, then closed)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def http_port() -> Iterator[int]:
    """A loopback port where a server answers every connection with an HTTP 400 (as a
    dashboard or a proxy would), not as a Dask scheduler."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()
    server.settimeout(0.2)
    stop = threading.Event()

    def serve() -> None:
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except TimeoutError:
                continue
            with conn:
                conn.sendall(b"HTTP/1.1 400 Bad Request\r\nconnection: close\r\n"
                             b"content-length: 0\r\n\r\n")
    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    yield server.getsockname()[1]
    stop.set()
    thread.join(timeout=5)
    server.close()


def _run(study: Path, out: Path, address: str, capsys) -> tuple[int, str, float]:
    t0 = time.monotonic()
    code = main(["study", "run", str(study), "-o", str(out), "--scheduler", address,
                 "--connect-timeout", "1", "--no-progress"])
    seconds = time.monotonic() - t0
    captured = capsys.readouterr()
    assert captured.out == ""
    return code, captured.err, seconds


def _tree(folder: Path) -> dict[str, tuple[bytes, int]]:
    """Every file under ``folder``: its bytes and modification time [ns]."""
    return {str(p.relative_to(folder)): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_no_scheduler_there_is_one_line_exit_2_and_nothing_written(study_dir: Path,
                                                                   capsys) -> None:
    port = _free_port()
    out = study_dir / "out"
    code, err, seconds = _run(study_dir / "kb_mu.toml", out, f"tcp://127.0.0.1:{port}",
                              capsys)
    assert code == 2
    assert err.count("\n") == 1
    assert err.startswith(f"treadsim: --scheduler tcp://127.0.0.1:{port}: no Dask "
                          "scheduler answered within 1 s (OSError: ")
    assert err.rstrip().endswith("; nothing written")
    assert not out.exists()
    assert seconds < 1 + 10            # the timeout, and room for a loaded machine


def test_another_server_there_leaves_a_resumed_folder_as_it_was(study_dir: Path,
                                                                http_port: int,
                                                                capsys) -> None:
    out = study_dir / "out"
    (out / "runs").mkdir(parents=True)
    (out / "study.json").write_text("{}", encoding="utf-8")     # an earlier start's files
    (out / "failures.json").write_text("[]", encoding="utf-8")
    before = _tree(out)
    code, err, _ = _run(study_dir / "kb_mu.toml", out, f"tcp://127.0.0.1:{http_port}",
                        capsys)
    assert code == 2 and err.count("\n") == 1
    assert "something answered that is not a Dask scheduler" in err
    assert _tree(out) == before


def test_an_address_that_does_not_parse(study_dir: Path, capsys) -> None:
    code, err, _ = _run(study_dir / "kb_mu.toml", study_dir / "out", "nonsense://x", capsys)
    assert code == 2 and err.count("\n") == 1
    assert "not a scheduler address (unknown address scheme 'nonsense'" in err
    assert not (study_dir / "out").exists()


@pytest.mark.parametrize(("design", "extra", "none"), [
    ("grid", "", False), ("list", "", True), ("lhs", "samples = 4", True),
    ("sobol", "samples = 4", True), ("sobol", "samples = 4\nsensitivity = true", False)])
def test_check_says_which_designs_give_no_sensitivity(study_dir: Path, capsys, design: str,
                                                      extra: str, none: bool) -> None:
    factors = ('[[factor]]\nkey = "tread.kb"\nbounds = ["6 N/mm^2", "9 N/mm^2"]\n\n'
               '[[factor]]\nkey = "friction.mu"\nbounds = [0.8, 1.4]\n')
    if design in ("grid", "list"):
        factors = ('[[factor]]\nkey = "tread.kb"\nvalues = ["6 N/mm^2", "9 N/mm^2"]\n\n'
                   '[[factor]]\nkey = "friction.mu"\nvalues = [0.8, 1.4]\n')
    path = study_dir / "s.toml"
    path.write_text(study_text(factors, design=design, extra=extra), encoding="utf-8")
    assert main(["study", "check", str(path)]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines()
             if ln.startswith("sensitivity: ")]
    assert lines == [sensitivity_plan(design, "sensitivity = true" in extra)]
    assert lines[0].startswith("sensitivity: none: ") == none
    if none:
        assert lines[0].startswith(f"sensitivity: none: design {design} ")


def test_a_file_in_the_way_of_the_folder_fails_before_any_cluster(study_dir: Path, capsys,
                                                                  monkeypatch) -> None:
    from treadsim.study import run as run_module

    def no_cluster(*args, **kwargs):
        raise AssertionError("a cluster was started for a folder that cannot be made")
    monkeypatch.setattr(run_module, "open_client", no_cluster)
    in_the_way = study_dir / "out"
    in_the_way.write_text("not a folder", encoding="utf-8")
    for out in (in_the_way, in_the_way / "deeper"):
        code = main(["study", "run", str(study_dir / "kb_mu.toml"), "-o", str(out),
                     "--no-progress"])
        assert code == 2
        assert capsys.readouterr().err == f"treadsim: {in_the_way}: Not a directory (ENOTDIR)\n"
    assert in_the_way.read_text(encoding="utf-8") == "not a folder"


def test_an_address_that_does_not_parse_is_said_to_be_one(study_dir: Path, capsys) -> None:
    """'notanaddress' was 'no Dask scheduler answered within 5 s (ValueError: missing port
    number ...)': a parse error, not a timeout (new-user trial)."""
    out = study_dir / "out"
    code, err, _ = _run(study_dir / "kb_mu.toml", out, "notanaddress", capsys)
    assert code == 2 and err.count("\n") == 1
    assert err.startswith("treadsim: --scheduler notanaddress: not a scheduler address (")
    assert "tcp://HOST:8786; nothing written" in err and not out.exists()
