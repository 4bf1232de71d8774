"""The bristle grid is built a block of rows at a time (so that a signal is honoured
between NumPy calls): the same arrays, bit for bit, as one call over the whole grid.

The reference below is the whole-array construction written out again (the formulas of
``docs/physics.md`` Sect. 3), evaluated with blocks of one row, a few rows and all rows.
"""

import numpy as np
import pytest

import treadsim.grid as grid_module
from treadsim import loads_scenario
from treadsim.grid import build_grid, row_blocks


def whole(contact, a, n_x, n_y):
    """shape, entry cells and entry fractions in whole-array NumPy calls."""
    b = contact.half_width
    dx, dy = 2.0 * a / n_x, 2.0 * b / n_y
    x = -a + (np.arange(n_x) + 0.5) * dx
    y = -b + (np.arange(n_y) + 0.5) * dy
    a_rows = (a * np.sqrt(np.clip(1.0 - (y / b) ** 2, 0.0, None))
              if contact.shape == "ellipse" else np.full(n_y, a))
    inside = np.abs(x)[None, :] < a_rows[:, None]
    xi = x[None, :] / np.where(a_rows > 0, a_rows, 1.0)[:, None]
    kind = contact.pressure.kind
    shape = {"parabolic": lambda: 1.0 - xi**2, "uniform": lambda: np.ones((n_y, n_x)),
             "power": lambda: 1.0 - np.abs(xi) ** float(contact.pressure.power),
             "hertz": lambda: np.sqrt(np.clip(1.0 - (x[None, :] / a) ** 2
                                              - (y[:, None] / b) ** 2, 0, None))}[kind]()
    shape = np.where(inside, np.clip(shape, 0.0, None), 0.0)
    entry = np.array([np.flatnonzero(r)[-1] if r.any() else -1 for r in inside])
    frac = np.array([(a_rows[j] - x[e]) / dx if e >= 0 else 0.0 for j, e in enumerate(entry)])
    return shape, entry, frac


@pytest.mark.parametrize("pressure", ['"parabolic"', '"uniform"', '"hertz"', "{ power = 3.5 }"])
@pytest.mark.parametrize("shape", ["rectangle", "ellipse"])
@pytest.mark.parametrize("chunk", [1, 90, 10**9])
def test_blocks_give_the_whole_grid_bit_for_bit(compound_a_text, monkeypatch, pressure,
                                                shape, chunk):
    text = compound_a_text.replace('"closed-form"', '"bristle"').replace(
        'pressure = "parabolic"', f'pressure = {pressure}\nshape = "{shape}"')
    contact = loads_scenario(text).contact
    monkeypatch.setattr(grid_module, "CHUNK_CELLS", chunk)
    n_x, n_y = 40, 7
    g = build_grid(contact, 3.7e-3, n_x, n_y)
    want_shape, want_entry, want_frac = whole(contact, 3.7e-3, n_x, n_y)
    assert np.array_equal(g.shape, want_shape)
    assert np.array_equal(g.entry, want_entry) and np.array_equal(g.entry_frac, want_frac)
    fz = 65.0
    assert np.array_equal(g.pressure(fz),
                          g.shape * (fz / (float(g.shape.sum()) * g.cell_area)))


def test_row_blocks_cover_every_row_once(monkeypatch):
    monkeypatch.setattr(grid_module, "CHUNK_CELLS", 100)
    blocks = row_blocks(7, 30)       # 100 // 30 = 3 rows per block
    assert [(s.start, s.stop) for s in blocks] == [(0, 3), (3, 6), (6, 7)]
    assert [(s.start, s.stop) for s in row_blocks(2, 1000)] == [(0, 1), (1, 2)]
