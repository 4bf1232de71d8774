"""Long kernel calls are split into chunks (so that a signal is honoured between them):
the results must be bitwise those of one call, for the rigid, thermal and elastic kernels.

The reference is the same ``run_kernel`` with chunking switched off (one kernel call over
every step), so the comparison is between two independent call patterns of the kernels.
"""

from pathlib import Path

import numpy as np
import pytest

import treadsim
from treadsim.carcass import carcass_parameters
from treadsim.solvers.bristle import binding
from treadsim.solvers.bristle.binding import (
    BristleState,
    drive_steps,
    modes_table,
    pack_thermal,
    point_setup,
    run_kernel,
)

SCENARIOS = Path(__file__).parents[2] / "scenarios"


def _setup(name: str, thermal: bool = False):
    scenario = treadsim.load_scenario(SCENARIOS / name)
    fz = 65.0
    b = scenario.contact.half_width
    a = scenario.contact.half_length.at(fz, scenario.tread.stiffness_per_length(b))
    th = None
    if thermal:
        th = pack_thermal(scenario.friction, 0.6,
                          modes_table(np.array([1e-4, 1e-3, 1e-2]),
                                      np.array([2e-4, 5e-4, 1e-3])), 320.0)
    return point_setup(scenario, fz, {}, carcass_parameters(scenario, a), th)


def _drive(setup, n_steps: int):
    """A slip angle ramp with a load step: every step differs from the last."""
    ramp = np.linspace(-0.05, 0.12, n_steps)
    v = 1.0
    return drive_steps(v * 0.01 * np.ones(n_steps), -v * ramp, 0.3 * ramp,
                       setup.grid.dx / v, np.where(np.arange(n_steps) < n_steps // 2, 1.0, 1.3))


def _run(setup, drive, chunk_updates: int, monkeypatch):
    monkeypatch.setattr(binding, "CHUNK_UPDATES", chunk_updates)
    state = BristleState(setup.grid.n_y, setup.grid.n_x)
    out = run_kernel(state, setup, drive[:5])          # a first call moves the phase
    out = np.concatenate([out, run_kernel(state, setup, drive[5:])])
    return state, out


@pytest.mark.parametrize("name, thermal", [("lat100_compound_A.toml", False),
                                           ("lat100_compound_E_dynamic.toml", False),
                                           ("lat100_compound_A_thermal.toml", True),
                                           ("lat100_compound_A_elastic.toml", False)])
def test_chunked_kernel_calls_are_bitwise_one_call(name, thermal, monkeypatch):
    setup = _setup(name, thermal)
    cells = setup.grid.n_x * setup.grid.n_y
    drive = _drive(setup, 3 * setup.grid.n_x + 11)
    one_state, one = _run(setup, drive, 10**18, monkeypatch)
    # 7 steps per call: chunk edges fall everywhere in the ring buffer
    many_state, many = _run(setup, drive, 7 * cells, monkeypatch)
    assert binding.chunk_steps(setup, len(drive)) == 7
    assert one.tobytes() == many.tobytes()
    for attr in ("ex", "ey", "sliding", "carcass", "z", "tout", "eout", "row_power"):
        a, b = getattr(one_state, attr), getattr(many_state, attr)
        assert (a is None) == (b is None), attr
        if a is not None:
            assert np.asarray(a).tobytes() == np.asarray(b).tobytes(), attr
    assert one_state.phase == many_state.phase == len(drive) % setup.grid.n_x
    assert np.all(np.isfinite(one)) and np.any(one[:, 1] != 0.0)


def test_interrupt_between_chunks_keeps_the_completed_steps(monkeypatch):
    """A signal during the third chunk: the two chunks before it and that chunk itself
    are complete (the signal is held back until the chunk ends); their totals are those
    of an uninterrupted run, and the state's phase counts exactly those steps."""
    import signal

    from treadsim import interrupts

    setup = _setup("lat100_compound_A.toml")
    cells = setup.grid.n_x * setup.grid.n_y
    drive = _drive(setup, 40)
    _, full = _run(setup, drive, 10**18, monkeypatch)
    monkeypatch.setattr(binding, "CHUNK_UPDATES", 4 * cells)
    real = binding._run_chunk
    calls = []

    def chunk(*args):
        calls.append(1)
        if len(calls) == 3:
            signal.raise_signal(signal.SIGTERM)      # arrives inside the kernel call
        real(*args)

    monkeypatch.setattr(binding, "_run_chunk", chunk)
    state = BristleState(setup.grid.n_y, setup.grid.n_x)
    with interrupts.handling(), pytest.raises(binding.KernelInterrupted) as stop:
        run_kernel(state, setup, drive)
    assert stop.value.signum == signal.SIGTERM
    assert stop.value.n_done == 12
    assert stop.value.out.tobytes() == full[:12].tobytes()
    assert state.phase == 12 % setup.grid.n_x


def test_interrupted_elastic_call_keeps_the_steps_and_carcass_outputs(monkeypatch):
    """The elastic kernel is chunked too: a signal during the third chunk keeps three
    chunks; their totals and carcass outputs (``state.eout``) are those of an
    uninterrupted run, bitwise (the predictor is carried from chunk to chunk)."""
    import signal

    from treadsim import interrupts

    setup = _setup("lat100_compound_A_elastic.toml")
    cells = setup.grid.n_x * setup.grid.n_y
    drive = _drive(setup, 40)
    monkeypatch.setattr(binding, "CHUNK_UPDATES", 10**18)
    full_state = BristleState(setup.grid.n_y, setup.grid.n_x)
    full = run_kernel(full_state, setup, drive)
    monkeypatch.setattr(binding, "CHUNK_UPDATES", 4 * cells)
    real = binding._run_chunk
    calls = []

    def chunk(*args):
        calls.append(1)
        if len(calls) == 3:
            signal.raise_signal(signal.SIGINT)       # arrives inside the kernel call
        real(*args)

    monkeypatch.setattr(binding, "_run_chunk", chunk)
    state = BristleState(setup.grid.n_y, setup.grid.n_x)
    with interrupts.handling(), pytest.raises(binding.KernelInterrupted) as stop:
        run_kernel(state, setup, drive)
    assert stop.value.signum == signal.SIGINT
    assert stop.value.n_done == 12
    assert stop.value.out.tobytes() == full[:12].tobytes()
    assert state.eout.tobytes() == full_state.eout[:12].tobytes()
    assert state.phase == 12 % setup.grid.n_x
