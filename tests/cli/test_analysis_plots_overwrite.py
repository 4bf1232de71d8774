"""``fit --plots`` and ``characterize --plots`` refuse to replace an existing figure
without ``--overwrite`` (as ``plot`` does), checked before any work: exit 2, one line,
the existing file untouched and nothing else written."""

from pathlib import Path

import pytest

from treadsim.cli import main

ROOT = Path(__file__).resolve().parents[2]
CURVE = ROOT / "examples" / "data" / "lat100_A_alpha.csv"
SCENARIO = ROOT / "scenarios" / "lat100_compound_A.toml"
OLD = b"an older figure"


def one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith("treadsim: ") and "Traceback" not in err
    return err


@pytest.fixture
def no_work(monkeypatch):
    """The analysis itself fails loudly if it is reached."""
    import treadsim.analysis as analysis
    import treadsim.analysis.fit as fit

    def boom(*args, **kwargs):
        raise AssertionError("the work started before the plots were checked")

    monkeypatch.setattr(fit, "fit_scenario", boom)
    monkeypatch.setattr(analysis, "characterize", boom)


def test_fit_refuses_an_existing_plot_before_fitting(tmp_path, capsys, no_work):
    plot = tmp_path / "plots" / "fitted_fit.png"
    plot.parent.mkdir()
    plot.write_bytes(OLD)
    argv = ["fit", "--scenario", str(SCENARIO), "--data", str(CURVE), "--test", "alpha-sweep",
            "--params", "friction.mu", "-o", str(tmp_path / "fitted.toml"),
            "--plots", str(plot.parent)]
    assert main(argv) == 2
    line = one_line(capsys)
    assert str(plot) in line and "--overwrite" in line
    assert plot.read_bytes() == OLD and not (tmp_path / "fitted.toml").exists()


def test_characterize_twice_refuses_then_replaces_with_overwrite(tmp_path, capsys):
    folder = tmp_path / "p"
    argv = ["characterize", str(CURVE), "--plots", str(folder), "--no-magic-formula"]
    assert main(argv) == 0
    (png,) = folder.glob("*.png")
    png.write_bytes(OLD)
    capsys.readouterr()
    assert main([*argv, "-o", str(tmp_path / "t.csv")]) == 2
    assert str(png) in one_line(capsys) and png.read_bytes() == OLD
    assert not (tmp_path / "t.csv").exists()
    assert main([*argv, "--overwrite"]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
