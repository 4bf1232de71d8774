"""The status line's estimate of a first run's compile (``treadsim_kernels._warm``)."""

import json

import numba
import pytest
from treadsim_kernels import _warm
from treadsim_kernels._warm import EXPECTED_S, expected_seconds


def test_a_kind_compiled_before_from_the_same_source_is_estimated_by_its_last_time():
    records = {"elastic": {"seconds": 41.0, "expected": 35.0, "digest": "abc"}}
    assert expected_seconds(["elastic"], records, "abc") == 41.0


def test_a_kind_of_another_source_gets_its_table_estimate_at_this_machines_speed():
    # the old source's elastic kernel took 90 s where 45 s were expected: this machine
    # compiles at 2x the table's seconds, and the new source's elastic kernel (35 s in the
    # table) is estimated at 70 s, not at the 90 s of the old kernel
    records = {"elastic": {"seconds": 90.0, "expected": 45.0, "digest": "old"}}
    assert expected_seconds(["elastic"], records, "new") == pytest.approx(
        2.0 * EXPECTED_S["elastic"])


def test_the_machines_speed_is_the_median_over_the_records():
    records = {"rigid-coulomb": {"seconds": 4.0, "expected": 8.0, "digest": "new"},
               "thermal": {"seconds": 33.0, "expected": 22.0, "digest": "old"},
               "elastic": {"seconds": 70.0, "expected": 35.0, "digest": "old"}}
    # ratios 0.5, 1.5, 2.0: median 1.5; rigid-coulomb is of this source (its 4 s)
    assert expected_seconds(["rigid-coulomb", "elastic-string"], records, "new") == \
        pytest.approx(4.0 + 1.5 * EXPECTED_S["elastic-string"])
    # an even count: the mean of the middle two (1.5 and 2.0)
    del records["rigid-coulomb"]
    assert expected_seconds(["rigid"], records, "new") == pytest.approx(
        1.75 * EXPECTED_S["rigid"])


def test_without_records_the_table_alone():
    assert expected_seconds(["rigid-coulomb", "thermal"], {}, "x") == pytest.approx(
        EXPECTED_S["rigid-coulomb"] + EXPECTED_S["thermal"])


def test_a_file_of_the_older_form_or_broken_is_not_used(tmp_path, monkeypatch):
    cache = tmp_path / "cache" / "treadsim-0123"
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(cache))
    path = tmp_path / "cache" / _warm.TIMES_FILE
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps({"elastic": 88.9, "thermal": {"seconds": "x"}}))
    assert _warm._load_times() == {}
    path.write_text("not json")
    assert _warm._load_times() == {}


def test_a_recorded_time_is_read_back_with_this_source_and_the_table_estimate(
        tmp_path, monkeypatch):
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "c" / "treadsim-x"))
    monkeypatch.setattr(_warm, "source_digest", lambda: "d1")
    _warm._record_time("thermal", 12.345)
    assert _warm._load_times() == {
        "thermal": {"seconds": 12.35, "expected": EXPECTED_S["thermal"], "digest": "d1"}}
    assert expected_seconds(["thermal"], _warm._load_times(), "d1") == 12.35


def test_the_speed_factor_is_bounded_by_two_either_way():
    """A compile timed beside other work, 4.5x its estimate, had made the next kind's
    estimate 4.5x the table's (95 s for a compile of 25 s; new-user trial)."""
    slow = {"rigid-isotropic": {"seconds": 54.0, "expected": 12.0, "digest": "old"}}
    assert expected_seconds(["thermal"], slow, "new") == pytest.approx(
        _warm.SPEED_FACTOR_BOUND * EXPECTED_S["thermal"])
    fast = {"rigid-isotropic": {"seconds": 1.2, "expected": 12.0, "digest": "old"}}
    assert expected_seconds(["thermal"], fast, "new") == pytest.approx(
        EXPECTED_S["thermal"] / _warm.SPEED_FACTOR_BOUND)
