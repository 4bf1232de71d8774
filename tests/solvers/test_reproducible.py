"""Bitwise reproducibility of every shipped scenario (issue 12 item 7).

Each scenario of ``scenarios/`` runs on a reduced sweep (5 points per swept input, a
shorter transient) twice in one process on one thread and once on two threads; every
array of every test of the three results must be bitwise equal. The slow test compares a
run that compiles the kernels (an empty ``NUMBA_CACHE_DIR``) with one that loads them
from that cache, in two child processes (the first is started with the session and runs
beside the other tests, see :func:`start_early`).

The cause this guards against (``docs/physics.md``, "Repeatability"): the vectorised row
loop of the elastic kernel took its scalar fallback, which sums in another order, when
the arrays happened to lie next to each other in memory; the kernel tests pin that
(``tests/kernels/test_kernel_repeatability.py``) for the kernels on their own.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from treadsim import loads_scenario, solve
from treadsim.result import Result
from treadsim.solvers.bristle import rigid_points

SCENARIOS = sorted((Path(__file__).resolve().parents[2] / "scenarios").glob("*.toml"))


SWEPT_LIST = re.compile(r"^(slip_angle|slip_ratio) = \[([^\]]*)\]", re.M)
"""A slip sweep given as a list of values (it may span lines)."""


def _five_of(match: re.Match) -> str:
    """The list of ``match`` cut to 5 values spread over it, both ends kept (an 11-value
    list symmetric about 0 keeps its ends, 0 and the values halfway)."""
    items = [v.strip() for v in match.group(2).split(",") if v.strip()]
    if len(items) <= 5:
        return match.group(0)
    keep = [items[round(i * (len(items) - 1) / 4)] for i in range(5)]
    return f"{match.group(1)} = [{', '.join(keep)}]"


def reduced(text: str) -> str:
    """The scenario text with 5 points per sweep (``num``, and lists of more than 5 slip
    angles or slip ratios cut to 5 of their values) and transients of at most 0.3 m (the
    LAT100 ones are 30 mm already); grids as shipped. What is checked, bitwise equality of
    repeated runs, is a property of every point, so fewer points check it as well."""
    text = re.sub(r"num\s*=\s*\d+", "num = 5", text)
    text = SWEPT_LIST.sub(_five_of, text)
    return re.sub(r'^distance = "3 m"', 'distance = "0.3 m"', text, flags=re.M)


def arrays(result: Result) -> dict[str, np.ndarray]:
    """Every array of every test of ``result`` (fields included), by a dotted name."""
    found: dict[str, np.ndarray] = {}

    def walk(prefix: str, obj: object) -> None:
        for f in dataclasses.fields(obj):
            value = getattr(obj, f.name)
            if isinstance(value, np.ndarray):
                found[f"{prefix}.{f.name}"] = value
            elif dataclasses.is_dataclass(value):
                walk(f"{prefix}.{f.name}", value)

    for test in result.tests:
        walk(test.name, test)
    return found


def assert_bitwise_equal(a: Result, b: Result, what: str) -> None:
    """Same status, same array names, every array equal byte for byte (NaN included)."""
    assert (a.status, a.message) == (b.status, b.message), what
    ours, theirs = arrays(a), arrays(b)
    assert ours.keys() == theirs.keys(), what
    differ = [k for k in ours if ours[k].dtype != theirs[k].dtype
              or ours[k].shape != theirs[k].shape
              or ours[k].tobytes() != theirs[k].tobytes()]
    assert not differ, f"{what}: {differ} differ"


def test_every_scenario_is_reduced_to_a_short_run() -> None:
    assert len(SCENARIOS) >= 11
    for path in SCENARIOS:
        text = reduced(path.read_text())
        assert not re.search(r"num\s*=\s*(?!5\b)\d+", text), path.name
        assert 'distance = "3 m"' not in text, path.name
        for test in tomllib.loads(text).get("test", []):
            for key in ("slip_angle", "slip_ratio"):
                assert not isinstance(test.get(key), list) or len(test[key]) <= 5, path.name


def test_a_list_sweep_is_cut_to_five_values_with_its_ends() -> None:
    text = 'slip_ratio = [-0.2, -0.1,\n   0.0, 0.1, 0.2, 0.3, 0.4]\nslip_angle = ["1 deg", "2 deg"]\n'
    # 7 values: indices round(0, 1.5, 3, 4.5, 6) = 0, 2, 3, 4, 6 (round half to even)
    assert reduced(text) == 'slip_ratio = [-0.2, 0.0, 0.1, 0.2, 0.4]\nslip_angle = ["1 deg", "2 deg"]\n'


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_scenario_repeats_bitwise_in_process_and_across_threads(path: Path,
                                                               monkeypatch) -> None:
    scenario = loads_scenario(reduced(path.read_text()), source=str(path))
    first = solve(scenario, threads=1, quiet=True)
    again = solve(scenario, threads=1, quiet=True)
    # the reduced runs are far below the size at which a call takes two threads: let every
    # call and batch that can run in parallel do so
    monkeypatch.setattr(rigid_points, "PARALLEL_MIN_UPDATES", 0)
    two = solve(scenario, threads=2, quiet=True)
    assert arrays(first), "no arrays compared"
    assert_bitwise_equal(first, again, f"{path.name}: second run")
    assert_bitwise_equal(first, two, f"{path.name}: two threads")


CHILD = """
import hashlib, json, sys
sys.path.insert(0, {tests!r})
from solvers.test_reproducible import SCENARIOS, arrays, reduced
from treadsim import loads_scenario, solve
out = {{}}
for path in SCENARIOS:
    if path.stem in {names!r}:
        result = solve(loads_scenario(reduced(path.read_text()), source=str(path)), threads=1,
                       quiet=True)
        for key, value in arrays(result).items():
            out[path.stem + ':' + key] = hashlib.sha256(value.tobytes()).hexdigest()
import treadsim_kernels as tk
from treadsim_kernels import advance_points as ap, elastic
kernels = (tk.advance_rigid, elastic._advance_elastic, ap.advance_coulomb,
           ap.advance_isotropic, ap.advance_general)
out['compiled here'] = repr(sorted(set().union(*(k.stats.cache_misses for k in kernels))))
print(json.dumps(out))
"""


FRESH_NAMES = ["passenger_tire_elastic", "lat100_compound_A_elastic", "lat100_compound_A"]
"""The scenarios of the fresh-compile test: the elastic ones (steady and transient) and a
rigid one with contact fields (its replayed step runs the rigid kernel once more)."""


def _start_child(cache: Path, names: list[str], log: Path) -> subprocess.Popen:
    """A child process whose Numba cache is ``cache`` solving the scenarios ``names``; it
    prints (last line of ``log.with_suffix('.out')``) the digests of every result array."""
    code = CHILD.format(tests=str(Path(__file__).resolve().parents[1]), names=names)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    with open(log.with_suffix(".out"), "wb") as out, open(log.with_suffix(".err"), "wb") as err:
        return subprocess.Popen([sys.executable, "-c", code], env=env, stdout=out, stderr=err)


def _digests(child: subprocess.Popen, log: Path, timeout: float = 3000.0) -> dict[str, str]:
    """The digests the child started by :func:`_start_child` printed (it must succeed)."""
    child.wait(timeout=timeout)
    assert child.returncode == 0, log.with_suffix(".err").read_text()[-2000:]
    return json.loads(log.with_suffix(".out").read_text().strip().splitlines()[-1])


def _child_digests(cache: Path, names: list[str], log: Path) -> dict[str, str]:
    """Digests of every result array of the scenarios ``names``, from a child process
    whose Numba cache is ``cache`` (run to its end here)."""
    return _digests(_start_child(cache, names, log), log)


FRESH_TEST = "test_fresh_compile_and_cached_kernels_give_the_same_bits"

_EARLY: dict[str, tuple[Path, Path, subprocess.Popen]] = {}
"""The compiling child of the fresh-compile test once :func:`start_early` started it."""


def _fresh_selected(session: pytest.Session) -> bool:
    """Whether the fresh-compile test of this module is among the session's tests."""
    return any(getattr(item, "originalname", item.name) == FRESH_TEST
               and getattr(item, "module", None) is sys.modules[__name__]
               for item in session.items)


def _start_fresh(tmp_path_factory: pytest.TempPathFactory
                 ) -> tuple[Path, Path, subprocess.Popen]:
    """(cache, log, child): the compiling child of the fresh-compile test, on an empty
    cache folder."""
    folder = tmp_path_factory.mktemp("fresh-compile")
    cache, log = folder / "cache", folder / "compiled"
    cache.mkdir()
    return cache, log, _start_child(cache, FRESH_NAMES, log)


def _end(child: subprocess.Popen) -> None:
    if child.poll() is None:
        child.kill()
        child.wait(timeout=30)


def start_early(session: pytest.Session, tmp_path_factory: pytest.TempPathFactory) -> None:
    """Called when the session starts (``tests/conftest.py``): start the compiling child
    of the fresh-compile test if that test is selected.

    Only for the wall time: compiling into the empty cache takes most of that test (~100 s
    of one core) while ``pytest`` itself keeps one core busy, so on two cores the child
    runs beside the other tests; the test then waits for it. What it compares is
    unchanged (it starts from an empty cache of its own)."""
    if _fresh_selected(session) and "fresh" not in _EARLY:
        _EARLY["fresh"] = _start_fresh(tmp_path_factory)


def stop_early() -> None:
    """Called when the session ends: kill the early child if it is still running."""
    for _, _, child in _EARLY.values():
        _end(child)
    _EARLY.clear()


@pytest.fixture(scope="module")
def fresh_compile(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory):
    """(cache, log, child) of the compiling child of the fresh-compile test: the one
    :func:`start_early` started, else one started now."""
    cache, log, child = _EARLY.pop("fresh", None) or _start_fresh(tmp_path_factory)
    try:
        yield cache, log, child
    finally:
        _end(child)


@pytest.mark.slow
def test_fresh_compile_and_cached_kernels_give_the_same_bits(fresh_compile) -> None:
    """Compile into an empty cache, then load from it, in two children: the elastic
    scenarios (steady and transient) and a rigid one give the same digests. (The first
    child is the one :func:`start_early` started with the session, else the fixture's;
    the second starts once it has finished.)"""
    cache, log, child = fresh_compile
    compiled = _digests(child, log)
    assert any(p.suffix == ".nbi" for p in cache.rglob("*")), "nothing was cached"
    cached = _child_digests(cache, FRESH_NAMES, log.with_name("cached"))
    assert len(compiled) > 20
    assert compiled["compiled here"] == cached["compiled here"] == "[]", (
        "the solving process compiled a kernel itself (not in the child of "
        "treadsim_kernels.ensure_compiled)")
    assert compiled == cached, sorted(k for k in compiled if compiled[k] != cached.get(k))
    assert hashlib.sha256(json.dumps(compiled, sort_keys=True).encode()).hexdigest()
