"""The bristle grid of a contact patch and its vertical pressure (``docs/physics.md`` Sect. 3).

``n_y`` rows at ``y_j = -b + (j + 1/2) dy``, ``n_x`` cells at ``x_i = -a + (i + 1/2) dx``
(``dx = 2a/n_x``, ``dy = 2b/n_y``). Row j touches the surface where ``|x| < a_j``:
``a_j = a`` for a rectangle, ``a sqrt(1 - (y_j/b)^2)`` for an ellipse. The pressure
``q_z`` [Pa] has the scenario's shape and is scaled so that ``sum q_z dA = F_z``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .errors import ScenarioError
from .pressure_map import read_pressure_map
from .scenario_schema import Contact

__all__ = ["BristleGrid", "build_grid"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class BristleGrid:
    """Cell geometry and pressure of one contact patch; arrays in the kernels' layout."""

    a: float                  # half length [m]
    b: float                  # half width [m]
    x: FloatArray             # (n_x,) cell centres [m]
    y: FloatArray             # (n_y,) row centres [m]
    row_half_length: FloatArray  # (n_y,) a_j [m]
    shape: FloatArray         # (n_y, n_x) pressure shape, 0 outside the contact [-]
    entry: NDArray[np.int64]  # (n_y,) cell where bristles enter (-1: row not in contact)
    entry_frac: FloatArray    # (n_y,) share of a step the entering bristle is in contact

    @property
    def n_x(self) -> int:
        return int(self.x.shape[0])

    @property
    def n_y(self) -> int:
        return int(self.y.shape[0])

    @property
    def dx(self) -> float:
        return 2.0 * self.a / self.n_x

    @property
    def dy(self) -> float:
        return 2.0 * self.b / self.n_y

    @property
    def cell_area(self) -> float:
        return self.dx * self.dy

    def pressure(self, fz: float) -> FloatArray:
        """``q_z`` [Pa], shape (n_y, n_x), with ``sum q_z dA = F_z`` (in row blocks)."""
        factor = fz / (float(self.shape.sum()) * self.cell_area)
        out = np.empty_like(self.shape)
        for rows in row_blocks(self.n_y, self.n_x):
            np.multiply(self.shape[rows], factor, out=out[rows])
        return out


CHUNK_CELLS = 1 << 20
"""Cells computed per NumPy call when building a grid (about 8 MB per float array, some
milliseconds): Python runs its signal handlers only between calls, so a signal is
honoured within a chunk, not after a whole 1e8-cell array (seconds)."""


def row_blocks(n_y: int, n_x: int) -> list[slice]:
    """Slices of whole rows of an (n_y, n_x) array, each of about :data:`CHUNK_CELLS`
    cells (at least one row)."""
    step = max(1, CHUNK_CELLS // max(n_x, 1))
    return [slice(j, min(j + step, n_y)) for j in range(0, n_y, step)]


def build_grid(contact: Contact, a: float, n_x: int, n_y: int,
               scenario_path: str = "") -> BristleGrid:
    """The grid of a patch of half length ``a`` [m] for the scenario's contact table."""
    b = contact.half_width
    dx, dy = 2.0 * a / n_x, 2.0 * b / n_y
    x = -a + (np.arange(n_x) + 0.5) * dx
    y = -b + (np.arange(n_y) + 0.5) * dy
    if contact.shape == "ellipse":
        a_rows = a * np.sqrt(np.clip(1.0 - (y / b) ** 2, 0.0, None))
    else:
        a_rows = np.full(n_y, a)
    kind = contact.pressure.kind
    if kind == "map":
        shape = _interpolate_map(contact.pressure.map or "", scenario_path, x, y)
    else:
        shape = np.empty((n_y, n_x))
    entry = np.full(n_y, -1, dtype=np.int64)
    frac = np.zeros(n_y)
    for rows in row_blocks(n_y, n_x):     # the same operations, a block of rows at a time
        a_block = a_rows[rows]
        inside = np.abs(x)[None, :] < a_block[:, None]
        shape[rows] = np.where(inside, np.clip(_shape(contact, kind, x, y[rows], a, b, a_block,
                                                      shape[rows]), 0.0, None), 0.0)
        for j, row in enumerate(inside, start=rows.start):
            cells = np.flatnonzero(row)
            if cells.size:
                entry[j] = cells[-1]
                frac[j] = (a_rows[j] - x[cells[-1]]) / dx
    if not shape.sum() > 0.0:
        raise ScenarioError(f"gives no pressure inside the contact on a {n_x} x {n_y} grid",
                            key="contact.pressure")
    return BristleGrid(a=a, b=b, x=x, y=y, row_half_length=a_rows, shape=shape, entry=entry,
                       entry_frac=frac)


def _shape(contact: Contact, kind: str, x: FloatArray, y: FloatArray, a: float, b: float,
           a_rows: FloatArray, mapped: FloatArray) -> FloatArray:
    """The pressure shape of rows at ``y`` (half lengths ``a_rows``), before it is
    clipped to the contact; ``mapped`` is the interpolated map's block (kind "map")."""
    xi = x[None, :] / np.where(a_rows > 0, a_rows, 1.0)[:, None]   # x / a_j
    if kind == "parabolic":
        return 1.0 - xi**2
    if kind == "uniform":
        return np.ones((y.size, x.size))
    if kind == "power":
        return 1.0 - np.abs(xi) ** float(contact.pressure.power)  # type: ignore[arg-type]
    if kind == "hertz":
        return np.sqrt(np.clip(1.0 - (x[None, :] / a) ** 2 - (y[:, None] / b) ** 2, 0, None))
    return mapped


def _interpolate_map(name: str, scenario_path: str, x: FloatArray, y: FloatArray) -> FloatArray:
    from scipy.interpolate import LinearNDInterpolator

    mx, my, mp = read_pressure_map(name, scenario_path)
    try:
        interp = LinearNDInterpolator(np.column_stack([mx, my]), mp, fill_value=0.0)
    except Exception as exc:  # scipy's Qhull errors: collinear or repeated points
        raise ScenarioError(f"points cannot be triangulated ({type(exc).__name__}); "
                            "give a 2-D cloud of distinct points",
                            key="contact.pressure.map") from None
    out = np.empty((y.size, x.size))
    for rows in row_blocks(y.size, x.size):
        xx, yy = np.meshgrid(x, y[rows])
        out[rows] = np.asarray(interp(xx, yy), dtype=np.float64)
    return out
