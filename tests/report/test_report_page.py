"""``treadsim report``: inputs checked before work, and the page rendered in headless
Chromium (content and every figure loaded). Small: 31 points, a 24 x 4 LAT100 grid, an
11-point road sweep on a 40 x 2 grid."""

import importlib.util
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from treadsim import cli
from treadsim.analysis.fit import dumps_toml

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def _small_inputs(folder: Path) -> dict[str, Path]:
    sys.path.insert(0, str(ROOT / "examples"))
    spec = importlib.util.spec_from_file_location("synthetic_bristle",
                                                  ROOT / "examples" / "synthetic_bristle.py")
    sb = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sb)
    data = sb.make_bristle(folder, compounds="A", grid_lat100=(24, 4), n_points=31,
                           tire=False)[0]
    base = tomllib.loads((ROOT / "scenarios" / "lat100_compound_A.toml").read_text())
    base["grid"], base["test"] = {"nx": 24, "ny": 4}, base["test"][:1]
    road = tomllib.loads((ROOT / "scenarios" / "passenger_tire_flat.toml").read_text())
    road["grid"] = {"nx": 40, "ny": 2}
    road["test"][0]["slip_angle"] = {"start": "-10 deg", "stop": "10 deg", "num": 11}
    road["test"][1]["slip_ratio"] = {"start": -0.2, "stop": 0.2, "num": 11}
    (folder / "base.toml").write_text(dumps_toml(base))
    (folder / "road.toml").write_text(dumps_toml(road))
    return {"data": data, "base": folder / "base.toml", "road": folder / "road.toml"}


def _args(p: dict[str, Path], out: Path, *extra: str) -> list[str]:
    return ["report", "--data", str(p["data"]), "--scenario", str(p["base"]), "--road",
            str(p["road"]), "-o", str(out), *extra]


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    p = _small_inputs(folder)
    out = folder / "report.html"
    assert cli.main(_args(p, out)) == 0
    return p, out


def test_existing_output_and_bad_input_are_refused_before_work(tmp_path, capsys):
    p = _small_inputs(tmp_path)
    out = tmp_path / "r.html"
    out.write_text("keep")
    assert cli.main(_args(p, out)) == 2
    assert "exists" in capsys.readouterr().err and out.read_text() == "keep"
    # a parameter not in the base file: refused at the check, no stage started
    assert cli.main(_args(p, tmp_path / "new.html", "--params", "tread.nope")) == 2
    err = capsys.readouterr().err
    assert "[1/3]" not in err and not (tmp_path / "new.html").exists()
    # a .pdf output without --pdf would get the HTML page
    assert cli.main(_args(p, tmp_path / "r.pdf")) == 2
    assert "the report page is HTML; give -o " in capsys.readouterr().err
    assert not (tmp_path / "r.pdf").exists()
    # a parameter given twice: refused at the check too, not after two fits
    assert cli.main(_args(p, tmp_path / "new.html", "--params", "tread.kb,tread.kb")) == 2
    err = capsys.readouterr().err
    assert "[1/3]" not in err and "parameters repeat: tread.kb" in err
    assert not (tmp_path / "new.html").exists()
    # a road scenario without a slip sweep
    road = tomllib.loads(p["road"].read_text())
    road["test"] = [{**road["test"][0], "slip_angle": "2 deg"}]
    (tmp_path / "bad_road.toml").write_text(dumps_toml(road))
    bad = {**p, "road": tmp_path / "bad_road.toml"}
    assert cli.main(_args(bad, tmp_path / "new.html")) == 2
    assert "no steady test sweeping" in capsys.readouterr().err
    # a road law without the fitted friction.mu: refused at the check, naming the road
    # file (not a line of the generated scenario) and the values carried, not after fits
    road = tomllib.loads(p["road"].read_text())
    road["friction"] = {"law": "grosch", "mu_0": 0.3, "mu_peak": 1.0, "v_peak": "1 m/s",
                        "width": 2.0}
    (tmp_path / "grosch_road.toml").write_text(dumps_toml(road))
    bad = {**p, "road": tmp_path / "grosch_road.toml"}
    assert cli.main(_args(bad, tmp_path / "new.html")) == 2
    err = capsys.readouterr().err
    assert "[1/3]" not in err and not (tmp_path / "new.html").exists()
    assert (f"treadsim: {bad['road']}: cannot take the fitted compound values (tread.kb, "
            "friction.mu) into its scenario: friction.mu is not a parameter of law 'grosch'"
            in err)
    # a grid the scenarios refuse: refused as the option, before the fits
    assert cli.main(_args(p, tmp_path / "new.html", "--grid", "1,1")) == 2
    assert "--grid needs NX >= 2 and NY >= 1" in capsys.readouterr().err


@pytest.mark.slow
def test_page_holds_tables_values_and_scenarios(made):
    p, out = made
    page = out.read_text(encoding="utf-8")
    assert 'id="fitted-values"' in page and "closed form (start)" in page
    for key in ("tread.kb", "friction.mu", "N/mm^2"):
        assert key in page
    # self-contained: no external resource
    assert not re.search(r'(src|href)="(?!data:)', page)
    assert page.count("data:image/png;base64,") == 2
    # the scenario files as text, the versions
    assert p["base"].read_text().splitlines()[0].replace('"', "&quot;") in page
    for name in ("treadsim", "numpy", "numba", "python"):
        assert f"<td>{name}</td>" in page
    # the fitted friction is carried to the road with a caveat (new-user trial)
    assert ('<p class="warn">friction.mu fitted on the LAT100 disk is carried to the road '
            "unchanged") in page


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="no chromium on PATH for the browser test")
def test_every_figure_loads_in_headless_chromium(made, tmp_path):
    _, out = made
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
           "--virtual-time-budget=5000", "--dump-dom", out.resolve().as_uri()]
    dom = subprocess.run(cmd, capture_output=True, text=True, timeout=120).stdout
    assert 'data-figures="2 loaded"' in dom
    # the fitted value the page states is the one the bristle fit wrote into its scenario
    fitted = re.search(r'kb = "([0-9.]+) N/mm\^2"', dom.split('id="fitted-scenario"')[1])
    assert fitted and 6.5 < float(fitted.group(1)) < 8.5
    assert f"{float(fitted.group(1)):.4g}" in dom.split('id="fitted-values"')[1][:2000]
    shot = tmp_path / "shot.png"
    subprocess.run([*cmd[:-2], "--window-size=1000,1400", f"--screenshot={shot}",
                    out.resolve().as_uri()], capture_output=True, timeout=120)
    assert shot.stat().st_size > 10_000


def test_pdf_without_chromium_is_refused_before_work(tmp_path, capsys, monkeypatch):
    from treadsim.report import pdf

    p = _small_inputs(tmp_path)
    monkeypatch.setattr(pdf, "find_chromium", lambda: None)
    assert cli.main(_args(p, tmp_path / "r.html", "--pdf")) == 2
    err = capsys.readouterr().err
    assert "needs chromium" in err and "[1/3]" not in err
    assert not (tmp_path / "r.html").exists()


@pytest.mark.slow
def test_without_a_closed_form_start_the_bristle_fit_starts_from_the_base(tmp_path,
                                                                         monkeypatch):
    """A base scenario the closed form cannot honour (e.g. an elastic carcass): the page
    says so and shows the bristle fit alone."""
    from treadsim.errors import TreadsimError
    from treadsim.report import pipeline

    real = pipeline.fit_scenario

    def no_closed_form(*args, **kwargs):
        if args[4] == "closed-form":
            raise TreadsimError("closed-form cannot honour this scenario")
        return real(*args, **kwargs)

    monkeypatch.setattr(pipeline, "fit_scenario", no_closed_form)
    p = _small_inputs(tmp_path)
    out = tmp_path / "r.html"
    assert cli.main(_args(p, out)) == 0
    page = out.read_text(encoding="utf-8")
    assert "no closed-form start" in page and page.count("data:image/png;base64,") == 2


def test_the_road_files_warnings_are_given_once(tmp_path, caplog):
    """The report reads the road file, then twice the road scenario with the compound
    written in (the check and the prediction): a coarse grid's warning had come three
    times (review)."""
    import logging

    p = _small_inputs(tmp_path)
    road = tomllib.loads(p["road"].read_text())
    road["grid"] = {"nx": 10, "ny": 2}
    (tmp_path / "coarse.toml").write_text(dumps_toml(road))
    with caplog.at_level(logging.WARNING):
        assert cli.main(_args({**p, "road": tmp_path / "coarse.toml"},
                              tmp_path / "r.html")) == 0
    assert sum("grid.nx = 10 is coarse" in r.getMessage() for r in caplog.records) == 1
