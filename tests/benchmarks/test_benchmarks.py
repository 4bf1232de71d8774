"""The benchmark runner's JSON on a tiny grid: schema and the arithmetic of its figures.

A smoke test of ``python -m benchmarks`` (issue 6), not a timed test: nothing here
depends on how fast the machine is.
"""

import json
import statistics

import pytest

from benchmarks import runner

pytestmark = pytest.mark.slow   # runs the quick benchmark once (minutes on a busy machine)

KERNEL_KEYS = {"kernel", "nx", "ny", "threads", "updates_per_s", "numpy_updates_per_s",
               "repeats", "spread"}


@pytest.fixture(scope="module")
def bench_run(tmp_path_factory):
    """One quick run on a 16 x 4 grid (kernels only) for every test here: its JSON, the
    path it was written to and the stand-in for the committed latest.json."""
    folder = tmp_path_factory.mktemp("bench")
    path, latest = folder / "tiny.json", folder / "latest.json"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(runner, "LATEST_JSON", latest)
        runner.run(["--quick", "--grids", "16x4", "--sections", "kernels", "--json",
                    str(path)])
    return json.loads(path.read_text()), path, latest


@pytest.fixture(scope="module")
def results(bench_run):
    return bench_run[0]


def test_the_committed_results_are_written_only_on_request(bench_run):
    _, path, latest = bench_run
    assert path.exists() and not latest.exists()
    args = runner.parse_args([])
    assert args.json == runner.DEFAULT_JSON and args.json.name == "local.json"
    assert not args.save_latest and runner.parse_args(["--save-latest"]).save_latest


def test_new_slots_are_present(results):
    assert results["mode"] == "quick"
    assert results["contended"] is None                 # --contended not given
    assert {"c_updates_per_s", "kernel_over_c"} <= set(results)


def test_top_level_schema(results):
    assert results["schema"] == runner.SCHEMA
    assert {"machine", "kernels", "targets", "notes", "runtime_s"} <= set(results)
    machine = results["machine"]
    assert {"date_utc", "cpu", "logical_cpus", "python", "numpy", "numba",
            "git_commit"} <= set(machine)


def rigid(results):
    return [k for k in results["kernels"] if k["kernel"].startswith("rigid-")]


def test_one_entry_per_law_and_thread_count(results):
    seen = {(k["kernel"], k["threads"]) for k in results["kernels"]}
    threads = {k["threads"] for k in results["kernels"]}
    assert threads <= {1, 2} and 1 in threads
    assert seen == ({(f"rigid-{law}", t) for law in ("coulomb", "exponential") for t in threads}
                    | {("elastic-coulomb", t) for t in (1, 2)})
    for k in results["kernels"]:
        assert KERNEL_KEYS <= set(k)
        assert (k["nx"], k["ny"]) == (16, 4)


def test_updates_per_s_is_updates_over_median_time(results):
    for k in results["kernels"]:
        if k["kernel"].startswith("elastic-"):
            assert k["elastic_over_rigid_cost"] == pytest.approx(
                k["rigid_updates_per_s"] / k["updates_per_s"], rel=1e-12)
            continue
        assert k["steps"] == 2 * k["nx"]
        assert k["rows_timed"] == k["ny"]          # a tiny grid is timed whole
        assert k["repeats"] == len(k["times_s"]) >= 3
        assert k["median_s"] == statistics.median(k["times_s"])
        assert k["updates_per_s"] == pytest.approx(
            k["nx"] * k["ny"] * k["steps"] / k["median_s"], rel=1e-12)
        times = k["times_s"]
        assert k["spread"] == pytest.approx((max(times) - min(times)) / statistics.median(times),
                                            rel=1e-12)


def test_numpy_ratio_and_agreement(results):
    for k in rigid(results):
        twin = k["numpy"]
        assert k["numpy_updates_per_s"] == twin["updates_per_s"]
        assert k["numba_over_numpy"] == pytest.approx(
            k["updates_per_s"] / k["numpy_updates_per_s"], rel=1e-12)
        assert twin["method"] == "full"              # tiny: the whole 2 passes
        assert twin["updates_per_s"] == pytest.approx(
            k["nx"] * twin["rows_timed"] * k["steps"] / twin["estimated_time_s"], rel=1e-12)
        # the twin computes the same forces as the kernel
        assert twin["max_force_difference_of_mu_fz"] < 1e-12


def test_targets_follow_their_thresholds(results):
    # a 16 x 4 grid is below 200 x 50: only the Numba/NumPy ratios are checked
    assert {t["target"] for t in results["targets"]} == {"coulomb-numpy", "exponential-numpy"}
    for t in results["targets"]:
        assert t["threads"] == 1
        assert t["met"] == (t["value"] >= t["threshold"])


def test_the_kinds_compiled_first_are_those_the_sections_call():
    """--quick times the elastic kernel on 200 x 50 alone (10000 bristles, under the
    parallel loop's 20000); the full run's 400 x 100 (40000) calls the parallel loop on
    two threads, not on one."""
    quick = runner.parse_args(["--quick"])
    assert runner.kinds_timed(quick, 2) == ("rigid", "elastic", "thermal")
    full = runner.parse_args([])
    assert runner.kinds_timed(full, 2) == ("rigid", "elastic", "elastic-parallel", "thermal")
    assert runner.kinds_timed(full, 1) == ("rigid", "elastic", "thermal")
    assert runner.kinds_timed(runner.parse_args(["--sections", "closed-form"]), 2) == ()
