"""``treadsim validate`` prints each row as soon as its case is done (issue 16, item 8),
and ``-v`` is accepted before or after the command."""

import pytest

import treadsim.cli as cli
import treadsim.validate as validate
import treadsim.validation.registry as registry
from treadsim.cli import main
from treadsim.validation import CaseResult


@pytest.fixture
def two_cases(monkeypatch, capsys):
    """Two cases; the second records what stdout held while it ran."""
    seen: dict[str, str] = {}

    def first(sizes):
        return CaseResult("first", 1e-3, 1.0, True, f"sizes {list(sizes)}")

    def second(sizes):
        seen["while second ran"] = capsys.readouterr().out
        return CaseResult("second-case", 2e-3, None, False, "fails on purpose")

    cases = {"first": first, "second-case": second}
    monkeypatch.setattr(registry, "CASES", cases)
    monkeypatch.setattr(validate, "CASES", cases)
    return seen


def test_each_row_is_printed_before_the_next_case_runs(two_cases, capsys):
    assert main(["validate", "--sizes", "10,20"]) == 1
    early = two_cases["while second ran"].splitlines()
    # the header and the first case's row, padded to the longest name (11 characters)
    assert early[0].split() == ["case", "max", "error", "order", "result", "detail"]
    assert early[1] == "first" + " " * 6 + "  " + " 1.00e-03" + "  " + " 1.00" + "  pass  " + \
        "  sizes [10, 20]"
    assert len(early) == 2
    captured = capsys.readouterr()
    rest = captured.out.splitlines()
    assert rest[0] == "second-case" + "  " + " 2.00e-03" + "  " + "    -" + "  FAIL  " + \
        "  fails on purpose"
    assert captured.err.strip() == "treadsim: 1 validation case(s) failed"


def test_the_streamed_table_is_the_table(two_cases, capsys):
    assert main(["validate", "--sizes", "10,20"]) == 1
    out = two_cases["while second ran"] + capsys.readouterr().out
    results = [CaseResult("first", 1e-3, 1.0, True, "sizes [10, 20]"),
               CaseResult("second-case", 2e-3, None, False, "fails on purpose")]
    assert out == validate.format_table(results) + "\n"


@pytest.mark.parametrize("argv", [["-v", "check", "S"], ["check", "S", "-v"],
                                  ["check", "S", "--verbose"]])
def test_verbose_before_or_after_the_command(argv, monkeypatch, compound_a_text, tmp_path):
    scenario = tmp_path / "s.toml"     # bristle: `check` of a closed-form file fails (exit 3)
    scenario.write_text(compound_a_text.replace('"closed-form"', '"bristle"'),
                        encoding="utf-8")
    seen = []
    real = cli._dispatch

    def dispatch(args):
        seen.append(args.verbose)
        return real(args)

    monkeypatch.setattr(cli, "_dispatch", dispatch)
    assert main([str(scenario) if a == "S" else a for a in argv]) == 0
    assert seen == [True]


def test_without_verbose_it_is_off(monkeypatch, compound_a_text, tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text(compound_a_text, encoding="utf-8")
    seen = []
    monkeypatch.setattr(cli, "_dispatch", lambda args: seen.append(args.verbose) or 0)
    assert main(["check", str(scenario)]) == 0 and seen == [False]


def test_run_with_verbose_after_the_command_solves(tmp_path, compound_a_text):
    scenario = tmp_path / "s.toml"
    scenario.write_text(compound_a_text, encoding="utf-8")
    out = tmp_path / "s.h5"
    assert main(["run", str(scenario), "-o", str(out), "--no-plots", "-v"]) == 0
    assert out.exists()


@pytest.mark.parametrize("sizes", ["50,50", "100,50", "50,100,100", "50,200,100"])
def test_sizes_that_do_not_increase_are_bad_input_before_any_case(sizes, capsys, monkeypatch):
    # an order of convergence from two equal grids is 0, from a coarser one negative:
    # refused (exit 2, one line) instead of run for a minute and reported as failures
    monkeypatch.setattr(validate, "run_validation", lambda *a, **k: pytest.fail("ran"))
    assert main(["validate", "--sizes", sizes]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"treadsim: --sizes must increase, each grid finer than the one before "
                   f"(got {sizes!r})"]
