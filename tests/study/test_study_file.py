"""Study files: one-line errors with file, line, key, expected and found; the designs'
run counts; constraints with a count; canonical scenarios and their hashes."""

from __future__ import annotations

import hashlib
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from study_builders import KB_MU, study_text

from treadsim.errors import ScenarioError
from treadsim.study.design import evaluate_condition
from treadsim.study.expand import canonical_toml, expand
from treadsim.study.study_file import load_study, loads_study


def _plan(folder: Path, text: str):
    path = folder / "s.toml"
    path.write_text(text, encoding="utf-8")
    return expand(load_study(path))


def test_grid_is_the_full_factorial(study_dir: Path) -> None:
    plan = expand(load_study(study_dir / "kb_mu.toml"))
    assert len(plan.runs) == 2 * 4 and plan.design.shape == (2, 4)
    kb = [r.levels[0].si for r in plan.runs]
    mu = [r.levels[1].si for r in plan.runs]
    assert kb == [6e6] * 4 + [7.6e6] * 4            # N/mm^2 -> Pa, the last factor fastest
    assert mu == [0.8, 1.0, 1.2, 1.4] * 2


def test_run_text_is_canonical_and_named_by_its_sha256(study_dir: Path) -> None:
    plan = expand(load_study(study_dir / "kb_mu.toml"))
    run = plan.runs[5]
    assert run.hash == hashlib.sha256(run.text.encode("utf-8")).hexdigest()
    data = tomllib.loads(run.text)
    assert data["tread"]["kb"] == "7.6 N/mm^2" and data["friction"]["mu"] == 1.0
    assert canonical_toml(data) == run.text          # a fixed point: one text per scenario
    assert len({r.hash for r in plan.runs}) == 8


def test_canonical_text_does_not_depend_on_key_order() -> None:
    a = {"tread": {"kb": "6 N/mm^2", "loss_factor": 0.2}, "test": [{"name": "t", "n": 1}]}
    b = {"test": [{"n": 1, "name": "t"}], "tread": {"loss_factor": 0.2, "kb": "6 N/mm^2"}}
    assert canonical_toml(a) == canonical_toml(b)
    assert tomllib.loads(canonical_toml(a)) == a


def test_a_whole_friction_table_per_compound(study_dir: Path) -> None:
    body = ('[[factor]]\nkey = "friction"\nlabels = ["A", "B"]\nvalues = [\n'
            '  { law = "coulomb", mu = 1.2 },\n  { law = "coulomb", mu = 0.9 },\n]\n')
    plan = _plan(study_dir, study_text(body, design="list"))
    assert [tomllib.loads(r.text)["friction"] for r in plan.runs] == [
        {"law": "coulomb", "mu": 1.2}, {"law": "coulomb", "mu": 0.9}]
    assert [r.levels[0].label for r in plan.runs] == ["A", "B"]


def test_constraints_drop_runs_and_count_them(study_dir: Path) -> None:
    # kb * mu < 8e6 Pa: of 6e6 x {0.8, 1.0, 1.2, 1.4} and 7.6e6 x the same, the products
    # 4.8, 6, 7.2, 8.4 and 6.08, 7.6, 9.12, 10.64 (1e6) keep 3 + 2 = 5
    plan = _plan(study_dir, study_text(KB_MU, extra='constraints = ["tread.kb * '
                                                    'friction_mu < 8e6"]'))
    assert len(plan.runs) == 5 and plan.design.dropped == 3


def test_lhs_is_seeded_and_log_scaled_within_bounds(study_dir: Path) -> None:
    body = ('[[factor]]\nkey = "tread.kb"\nbounds = ["5 N/mm^2", "10 N/mm^2"]\n'
            'scale = "log"\n\n[[factor]]\nkey = "friction.mu"\nbounds = [0.8, 1.4]\n')
    text = study_text(body, design="lhs", extra="samples = 8\nseed = 3")
    a, b = _plan(study_dir, text), _plan(study_dir, text)
    assert [r.hash for r in a.runs] == [r.hash for r in b.runs]
    kb = np.array([r.levels[0].si for r in a.runs])
    mu = np.array([r.levels[1].si for r in a.runs])
    assert np.all((kb >= 5e6) & (kb <= 10e6)) and np.all((mu >= 0.8) & (mu <= 1.4))
    # Latin hypercube in log kb: one sample in each eighth of [log 5e6, log 1e7]
    strata = np.floor(8 * np.log(kb / 5e6) / math.log(2)).astype(int)
    assert sorted(strata) == list(range(8))


def test_sobol_rounds_up_to_a_power_of_two(study_dir: Path) -> None:
    body = '[[factor]]\nkey = "friction.mu"\nbounds = [0.8, 1.4]\n'
    plan = _plan(study_dir, study_text(body, design="sobol", extra="samples = 5"))
    assert len(plan.runs) == 8


@pytest.mark.parametrize(("text", "line", "words"), [
    ('[study]\nscenario = "base.toml"\ndesign = "grd"\n', 3, "did you mean 'grid'"),
    ('[study]\nscenario = "base.toml"\n[[factor]]\nkey = "tread.kb"\nvalues = []\n', 3,
     "factor[0].values must be a non-empty list"),
    ('[study]\nscenario = "base.toml"\ndesign = "list"\n[[factor]]\nkey = "tread.kb"\n'
     'values = ["6 N/mm^2"]\n[[factor]]\nkey = "friction.mu"\nvalues = [1.0, 1.2]\n', None,
     "the same number of values"),
    ('[study]\nscenario = "base.toml"\ndesgin = "grid"\n', 3, "study.desgin is not a known"),
    # a level given twice, without labels: said of the values (was of labels not given)
    ('[study]\nscenario = "base.toml"\n[[factor]]\nkey = "friction.mu"\nvalues = [1.0, 1.0]\n',
     3, "factor[0].values must be distinct levels (a level given twice is one run twice)"),
])
def test_study_file_errors_are_one_line_with_the_line(study_dir: Path, text: str,
                                                      line: int | None, words: str) -> None:
    path = study_dir / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        expand(load_study(path))
    msg = str(info.value)
    assert "\n" not in msg and words in msg
    assert msg.startswith(f"{path}:{line}: " if line else f"{path}")


def test_a_value_with_the_wrong_unit_names_the_factor_line(study_dir: Path) -> None:
    body = '[[factor]]\nkey = "tread.kb"\nvalues = ["6 N/mm^2", "7 N/mm"]\n'
    path = study_dir / "bad.toml"
    path.write_text(study_text(body), encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        expand(load_study(path))
    msg = str(info.value)
    assert msg.startswith(f"{path}:6: ") and "tread_kb = 7 N/mm" in msg
    assert "N/mm^2" in msg and "'7 N/mm'" in msg and "\n" not in msg


def test_conditions_allow_arithmetic_only() -> None:
    names = {"tread.kb": 6e6, "mu": 1.2}
    assert evaluate_condition("tread.kb * mu < 8e6", names)
    assert not evaluate_condition("1 < mu < 1.1 or abs(-mu) > 2", names)
    for bad in ("__import__('os')", "mu.__class__", "[mu]", "nope > 1"):
        with pytest.raises(ValueError):
            evaluate_condition(bad, names)


def test_the_shipped_study_expands() -> None:
    path = Path(__file__).resolve().parents[2] / "scenarios/studies/lat100_kb_mu.toml"
    plan = expand(loads_study(path.read_text(encoding="utf-8"), source=str(path)))
    assert len(plan.runs) == 9 and plan.test == "alpha-sweep"


def test_sobol_sensitivity_lays_out_saltelli_matrices(study_dir: Path) -> None:
    body = ('[[factor]]\nkey = "tread.kb"\nbounds = ["5 N/mm^2", "10 N/mm^2"]\n\n'
            '[[factor]]\nkey = "friction.mu"\nbounds = [0.8, 1.4]\n')
    plan = _plan(study_dir, study_text(body, design="sobol",
                                       extra="samples = 4\nsensitivity = true"))
    n, d = 4, 2
    assert plan.design.saltelli_n == n and len(plan.runs) == n * (d + 2)
    x = np.array([[lv.si for lv in r.levels] for r in plan.runs])
    a, b = x[:n], x[n:2 * n]
    for i in range(d):                      # AB_i: A with column i from B
        ab = x[(2 + i) * n:(3 + i) * n]
        np.testing.assert_array_equal(ab[:, i], b[:, i])
        others = [j for j in range(d) if j != i]
        np.testing.assert_array_equal(ab[:, others], a[:, others])


def test_sensitivity_needs_the_sobol_design_and_no_constraints(study_dir: Path) -> None:
    body = '[[factor]]\nkey = "friction.mu"\nbounds = [0.8, 1.4]\n'
    for design, extra, words in (
            ("lhs", "samples = 4\nsensitivity = true", 'unless design = "sobol"'),
            ("sobol", 'samples = 4\nsensitivity = true\nconstraints = ["friction.mu < 1"]',
             "breaks the Saltelli layout")):
        path = study_dir / "bad.toml"
        path.write_text(study_text(body, design=design, extra=extra), encoding="utf-8")
        with pytest.raises(ScenarioError, match=words):
            load_study(path)


@pytest.mark.parametrize("table, what", [
    ('{ law = "static-kinetic", mu_static = 0.8, mu_kinetic = 1.2 }',
     "friction.mu_kinetic (1.2) must not exceed mu_static (0.8)"),
    ('{ kind = "flat", track_radius = "100 mm" }',
     'machine.track_radius, disk_radius and disk_centre apply only to kind "lat100"')])
def test_an_invalid_combination_quotes_the_scenarios_error_with_its_key(
        study_dir: Path, table: str, what: str) -> None:
    key = what.split(".", 1)[0]
    body = f'[[factor]]\nkey = "{key}"\nvalues = [{table}]\nlabels = ["x"]\n'
    with pytest.raises(ScenarioError) as info:
        _plan(study_dir, study_text(body))
    assert str(info.value).endswith(f"): {what}")


@pytest.mark.parametrize("design, extra, body, runs, key_line", [
    # a 400 x 400 grid: 160,000 runs, refused at the design line (line 4)
    ("grid", "", '[[factor]]\nkey = "tread.kb"\nvalues = [{kb}]\n\n[[factor]]\n'
     'key = "friction.mu"\nvalues = [{mu}]\n', 160_000, 4),
    # sobol of 10^6 samples: 2^20 = 1,048,576 runs, at the samples line (line 5)
    ("sobol", "samples = 1000000\n", '[[factor]]\nkey = "friction.mu"\n'
     'bounds = [0.8, 1.4]\n', 1_048_576, 5)])
def test_a_design_of_more_than_max_runs_is_refused_before_any_run(
        study_dir: Path, design, extra, body, runs, key_line, monkeypatch) -> None:
    from treadsim.study import design as design_module

    monkeypatch.setattr(design_module, "_levels", lambda *a: pytest.fail("levels built"))
    kb = ", ".join(f'"{6 + i / 1000:.3f} N/mm^2"' for i in range(400))
    mu = ", ".join(f"{0.8 + i / 1000:.3f}" for i in range(400))
    text = study_text(body.format(kb=kb, mu=mu), design=design, extra=extra)
    with pytest.raises(ScenarioError) as info:
        _plan(study_dir, text)
    key = "study.design" if design == "grid" else "study.samples"
    assert str(info.value).endswith(
        f"s.toml:{key_line}: {key} makes {runs:,} runs, more than the 100,000 a study may "
        "have (fewer levels or samples, or several studies)")


@pytest.mark.parametrize("where, body, line", [
    # an unknown key set for every run: at its line in [set] (line 7, below [set])
    ("set", '[set]\n"grid.nxx" = 100\n\n[[factor]]\nkey = "friction.mu"\nvalues = [1.0]\n', 7),
    # an unknown factor key: at its factor's line (the [[factor]] header, line 6)
    ("factor", '[[factor]]\nkey = "tread.kbb"\nvalues = ["7 N/mm^2"]\n', 6)])
def test_an_unknown_key_of_the_study_is_reported_at_its_line(study_dir: Path, where, body,
                                                              line) -> None:
    with pytest.raises(ScenarioError) as info:
        _plan(study_dir, study_text(body))
    msg = str(info.value)
    assert msg.startswith(f"{study_dir / 's.toml'}:{line}: factor gives a scenario that is "
                          "not valid at (") and "unknown key" in msg, msg
