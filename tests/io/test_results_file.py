"""The facts a results file carries for its readers, and files of older versions.

New files store the machine kind, the test order, the resolved scenario, per-point half
lengths and carcass stiffnesses, and the closed-form references; readers take them from
the result and never parse the scenario text. A file without them (the layout written
before, made here by deleting them from a new file) is upgraded on reading from its
scenario text. Expected values come from the scenario file and the brush formulas.
"""

import dataclasses
import logging
import math
from pathlib import Path

import h5py
import numpy as np
import pytest
from numpy.testing import assert_array_equal

import treadsim
from treadsim.cli import main
from treadsim.plots import files as plot_files
from treadsim.readers import modality_curve, read_results_file, slip_curves

SCENARIOS = Path(__file__).parents[2] / "scenarios"
COMPOUND_A = SCENARIOS / "lat100_compound_A.toml"
A_REF, FZ_REF = 3.7e-3, 65.0            # compound A: a = 3.7 mm at 65 N, a ~ sqrt(F_z)
NEW_FACTS = ("half_length", "carcass_stiffness_longitudinal", "carcass_stiffness_lateral",
             "carcass_stiffness_yaw")


def half_length_by_hand(load):
    return A_REF * np.sqrt(np.asarray(load, dtype=float) / FZ_REF)


@pytest.fixture(scope="module")
def solved_a():
    """Compound A, closed form, with the facts filled in by hand; its load sweep renamed
    so that the scenario order (alpha-sweep, a-load-sweep) is not the alphabetical one."""
    text = COMPOUND_A.read_text(encoding="utf-8").replace('"load-sweep"', '"a-load-sweep"')
    scenario = treadsim.loads_scenario(text, source=str(COMPOUND_A))
    result = treadsim.solve(scenario, method="closed-form")
    assert [t.name for t in result.tests] == ["alpha-sweep", "a-load-sweep"]
    tests = tuple(dataclasses.replace(t, half_length=half_length_by_hand(t.load),
                                      carcass_cx=np.full(t.n_points, 1.5e5),
                                      carcass_cy=np.full(t.n_points, 2.5e5),
                                      carcass_cpsi=np.full(t.n_points, 3.5))
                  for t in result.tests)
    references = {t.name: dataclasses.replace(t, method="closed-form", half_length=None,
                                              carcass_cx=None, carcass_cy=None,
                                              carcass_cpsi=None, fields=None)
                  for t in result.tests if t.kind == "steady"}
    resolved = {"machine.kind": "lat100", "tread.kb": 7.6e6, "grid.nx": 30,
                "friction.law": "coulomb", "carcass.elastic": False,
                "test[1].load[1]": 55.0}
    return dataclasses.replace(result, tests=tests, machine_kind="lat100", resolved=resolved,
                               references=references)


def strip_to_old_layout(path: Path) -> None:
    """Delete what files written before these facts did not have."""
    with h5py.File(path, "r+") as f:
        del f.attrs["machine_kind"], f.attrs["test_order"]
        del f["scenario_resolved"]
        if "references" in f:
            del f["references"]
        for g in f["tests"].values():
            for name in NEW_FACTS:
                if name in g:
                    del g[name]


def test_new_file_stores_the_facts_readers_need(tmp_path, solved_a):
    out = treadsim.write_result(solved_a, tmp_path / "A.h5")
    names = [t.name for t in solved_a.tests]
    with h5py.File(out, "r") as f:
        assert f.attrs["machine_kind"] == "lat100"
        assert list(f.attrs["test_order"]) == names
        res = f["scenario_resolved"]
        assert res.attrs["tread.kb"] == 7.6e6 and res.attrs["grid.nx"] == 30
        assert res.attrs["friction.law"] == "coulomb"
        assert not res.attrs["carcass.elastic"]
        assert res.attrs["test[1].load[1]"] == 55.0 and "SI" in res.attrs["units"]
        g = f["tests/a-load-sweep"]
        assert g["half_length"].attrs["units"] == "m"
        assert g["carcass_stiffness_yaw"].attrs["units"] == "N*m/rad"
        # format 3: a two-input sweep is on one "point" axis, its inputs coordinates
        assert set(g["half_length"].dims[0].keys()) == {"point"}
        assert set(g["half_length"].attrs["coordinates"].split()) == {"load", "slip_angle"}
        assert_array_equal(g["half_length"][()], half_length_by_hand(g["load"][()]))
        assert set(f["references"]) == set(solved_a.references)
        ref = f["references/alpha-sweep"]
        assert ref.attrs["method"] == "closed-form" and ref["Fy"].attrs["units"] == "N"
        assert set(ref["Fy"].dims[0].keys()) == {"slip_angle"}
    back = treadsim.read_result(out)
    assert back.machine_kind == "lat100"
    assert back.resolved == solved_a.resolved
    assert [type(v) for v in back.resolved.values()] == [str, float, int, str, bool, float]
    assert list(back.references) == [n for n in names if n in solved_a.references]
    for name, ref in solved_a.references.items():
        assert_array_equal(back.references[name].fy, ref.fy)
        assert back.references[name].half_length is None
    for got, want in zip(back.tests, solved_a.tests, strict=True):
        for attr in ("half_length", "carcass_cx", "carcass_cy", "carcass_cpsi"):
            assert_array_equal(getattr(got, attr), getattr(want, attr))


def test_test_order_comes_from_the_file_not_the_scenario_text(tmp_path, solved_a):
    """Names that sort the other way, and a scenario text that is not TOML at all."""
    t = solved_a.tests[0]
    tests = (dataclasses.replace(t, name="zeta"), dataclasses.replace(t, name="alpha"))
    result = dataclasses.replace(solved_a, tests=tests, scenario_text="not toml [",
                                 references={"alpha": t, "zeta": t})
    back = treadsim.read_result(treadsim.write_result(result, tmp_path / "o.h5"))
    assert [x.name for x in back.tests] == ["zeta", "alpha"]
    assert list(back.references) == ["zeta", "alpha"]
    assert back.machine_kind == "lat100"            # from the attribute, not the text


def test_older_file_is_upgraded_from_its_scenario_text(tmp_path, solved_a, caplog):
    plain = dataclasses.replace(solved_a, machine_kind="flat", resolved={}, references={},
                                tests=tuple(dataclasses.replace(
                                    t, half_length=None, carcass_cx=None, carcass_cy=None,
                                    carcass_cpsi=None) for t in solved_a.tests))
    out = treadsim.write_result(plain, tmp_path / "old.h5")
    strip_to_old_layout(out)
    with h5py.File(out, "r") as f:
        assert "machine_kind" not in f.attrs and "half_length" not in f["tests/alpha-sweep"]
    back = treadsim.read_result(out)
    assert back.machine_kind == "lat100"                       # machine.kind of the TOML
    assert [t.name for t in back.tests] == [t.name for t in solved_a.tests]
    assert [t.name for t in back.tests] != sorted(t.name for t in back.tests)
    for t in back.tests:
        np.testing.assert_allclose(t.half_length, half_length_by_hand(t.load), rtol=1e-12)
    sweep = back.test("a-load-sweep")
    assert sweep.half_length.min() == pytest.approx(A_REF * math.sqrt(35 / 65), rel=1e-12)
    # the closed form of compound A's steady tests is the closed-form result itself
    assert set(back.references) == {t.name for t in back.tests if t.kind == "steady"}
    for name, ref in back.references.items():
        np.testing.assert_allclose(ref.fy, back.test(name).fy, rtol=1e-12, atol=1e-12)
    assert back.resolved == {}
    # a text that is not TOML: defaults, said at INFO
    with h5py.File(out, "r+") as f:
        f.attrs["scenario"] = "not toml ["
    with caplog.at_level(logging.INFO, logger="treadsim"):
        back = treadsim.read_result(out)
    assert back.machine_kind == "flat" and back.references == {}
    assert all(t.half_length is None for t in back.tests)
    assert any("not TOML" in r.getMessage() and r.levelno == logging.INFO
               for r in caplog.records)
    assert sorted(t.name for t in back.tests) == [t.name for t in back.tests]   # file order


def test_readers_take_the_machine_from_the_result(tmp_path, solved_a):
    out = treadsim.write_result(solved_a, tmp_path / "A.h5")
    (curve,) = slip_curves([out], "alpha-sweep")
    assert curve.machine == "lat100" and curve.slip_kind == "slip_angle"
    assert curve.load == FZ_REF and curve.speed == pytest.approx(3.7 / 3.6)
    assert_array_equal(curve.force, solved_a.test("alpha-sweep").fy)
    old = treadsim.write_result(dataclasses.replace(solved_a, machine_kind="flat"),
                                tmp_path / "old.h5")
    strip_to_old_layout(old)
    assert slip_curves([old], "alpha-sweep")[0].machine == "lat100"
    assert modality_curve(f"{out}:alpha-sweep", "alpha").kind == "alpha"


def test_unknown_test_and_foreign_file_are_one_line_errors(tmp_path, solved_a, capsys):
    out = treadsim.write_result(solved_a, tmp_path / "A.h5")
    assert main(["characterize", str(out), "--test", "nope"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no test named 'nope'" in err[0] and str(out) in err[0]
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = np.zeros(3)
    with pytest.raises(treadsim.TreadsimError, match="not a treadsim results file"):
        read_results_file(foreign)
    assert main(["plot", str(foreign)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "foreign.h5: not a treadsim results file" in err[0]


def test_plot_of_an_older_file_keeps_the_closed_form_overlay(tmp_path, solved_a, monkeypatch):
    """`treadsim plot` of an old bristle-like file: the overlay comes from its text."""
    grid = dataclasses.replace(solved_a, machine_kind="flat", references={}, resolved={},
                               tests=tuple(dataclasses.replace(t, method="grid",
                                                               half_length=None)
                                           for t in solved_a.tests))
    out = treadsim.write_result(grid, tmp_path / "old.h5")
    strip_to_old_layout(out)
    figures = {}
    monkeypatch.setattr(plot_files, "save_figure",
                        lambda fig, path: figures.setdefault(path.name, fig) and path)
    plot_files.plot_result(read_results_file(out), tmp_path / "p")
    ax = figures["alpha-sweep_forces.png"].axes[0]
    labels = [ln.get_label() for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert labels == ["closed form (contact-centre slip, no disk curvature)"]
