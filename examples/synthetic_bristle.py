"""The synthetic example data made with the bristle solver (``examples/data/bristle/``).

    python examples/make_synthetic_data.py --bristle [OUTDIR]   # default: examples/data/bristle

The same twelve curves as ``examples/data/`` (same compounds, slip points, loads,
speeds, noise and seed; see :mod:`make_synthetic_data`), but every curve is the bristle
solver (``solver = "bristle"``) of the shipped scenarios with the compound's values
written in:

* ``lat100_<c>_alpha``: ``scenarios/lat100_compound_A.toml`` (LAT100 disk kinematics:
  the wheel runs on a 100 mm track radius, so the bristles see the path curvature; grid
  100 x 10, parabolic pressure, Coulomb friction) with ``tread.kb``, ``friction.mu`` and
  the half length (``contact.half_length.reference`` at the 65 N reference load) of the
  compound;
* ``tire_<c>_alpha`` / ``tire_<c>_kappa``: ``scenarios/passenger_tire_flat.toml`` (flat
  road, grid 200 x 8) with ``tread.kb`` and ``friction.mu``.

Compound E's LAT100 curve again carries the constant +1.5 N offset. Noise as in
``examples/data``: Gaussian, sd 1 % of mu F_z on forces and 1 % of mu F_z a on moments,
from ``numpy.random.default_rng(SEED)`` in the order the files are written. The solver
runs on one thread, so the files are the same on every run of the same build.

On the disk the bristle model has a side force and an aligning moment at zero slip angle
(compound A: F_y(0) = -2.56 N, M_z(0) = -0.052 N m): the path-curvature (turn) slip of
the track. That offset is in these data, as it is in a real LAT100 measurement.
"""

from __future__ import annotations

import copy
import sys
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

if str(Path(__file__).resolve().parent) not in sys.path:
    sys.path.insert(0, str(Path(__file__).resolve().parent))

import make_synthetic_data as base  # noqa: E402

from treadsim.analysis.fit import dumps_toml  # noqa: E402
from treadsim.solve import loads_scenario, solve  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
LAT100_SCENARIO = ROOT / "scenarios" / "lat100_compound_A.toml"
TIRE_SCENARIO = ROOT / "scenarios" / "passenger_tire_flat.toml"

FloatArray = NDArray[np.float64]

__all__ = ["make_bristle", "bristle_sweep", "lat100_values", "tire_values",
           "LAT100_SCENARIO", "TIRE_SCENARIO"]


def lat100_values(c: dict[str, float]) -> dict[tuple[str, ...], Any]:
    """The scenario keys of compound ``c`` (a row of ``COMPOUNDS``) on the LAT100."""
    return {("tread", "kb"): f"{c['kb']} N/mm^2", ("friction", "mu"): c["mu"],
            ("contact", "half_length", "reference"): f"{c['a']} mm"}


def tire_values(c: dict[str, float]) -> dict[tuple[str, ...], Any]:
    """The scenario keys of compound ``c`` on the tire (its half length is the file's)."""
    return {("tread", "kb"): f"{c['tire_kb']} N/mm^2", ("friction", "mu"): c["tire_mu"]}


def bristle_sweep(scenario: Path, test: str, values: dict[tuple[str, ...], Any],
                  slip_kind: str, slip: FloatArray,
                  grid: tuple[int, int] | None = None) -> tuple[FloatArray, FloatArray,
                                                                FloatArray]:
    """Solve test ``test`` of ``scenario`` with the bristle solver, ``values`` written in.

    Args:
        scenario: the base scenario file.
        test: the name of its steady test to sweep (its load and speed are kept).
        values: TOML key path -> value (as written in a scenario file).
        slip_kind: ``"slip_angle"`` (``slip`` in deg) or ``"slip_ratio"`` (``slip`` in -).
        slip: the swept slip points, shape (n,).
        grid: ``(nx, ny)`` instead of the file's grid.

    Returns:
        F_x, F_y [N] and M_z [N m] of the sweep, each shape (n,).
    """
    data = tomllib.loads(scenario.read_text(encoding="utf-8"))
    for path, value in values.items():
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    t = copy.deepcopy(next(t for t in data["test"] if t["name"] == test))
    t["fields"] = False
    other = "slip_ratio" if slip_kind == "slip_angle" else "slip_angle"
    t[other] = 0.0 if other == "slip_ratio" else "0 deg"
    unit = " deg" if slip_kind == "slip_angle" else ""
    t[slip_kind] = [f"{float(s)!r}{unit}" if unit else float(s) for s in slip]
    data["test"] = [t]
    data["scenario"]["solver"] = "bristle"
    if grid is not None:
        data["grid"] = {**data.get("grid", {}), "nx": int(grid[0]), "ny": int(grid[1])}
    result = solve(loads_scenario(dumps_toml(data), source=str(scenario)), threads=1,
                   quiet=True)
    if not result.success:
        raise RuntimeError(f"bristle sweep of {scenario.name} failed: {result.message}")
    r = result.tests[0]
    return (np.asarray(r.fx, dtype=np.float64), np.asarray(r.fy, dtype=np.float64),
            np.asarray(r.mz, dtype=np.float64))


def make_bristle(out: Path, compounds: str = "ABCE", grid_lat100: tuple[int, int] | None = None,
                 grid_tire: tuple[int, int] | None = None, n_points: int | None = None,
                 tire: bool = True) -> list[Path]:
    """Write the bristle-made data set into ``out``; return the files written.

    ``compounds``, the grids, ``n_points`` (slip points per sweep, default 121) and
    ``tire`` (write the tire curves) make a smaller set for tests; the defaults make the
    shipped files.
    """
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(base.SEED)
    written: list[Path] = []
    n = 121 if n_points is None else int(n_points)
    lat_alpha = np.linspace(0.0, 60.0, n)
    tire_alpha, tire_kappa = np.linspace(-15.0, 15.0, n), np.linspace(-0.3, 0.3, n)
    for name in compounds:
        c = base.COMPOUNDS[name]
        mu, fz, a = c["mu"], base.LAT100["load"], c["a"] * 1e-3
        grid = grid_lat100 or (100, 10)
        _, fy, mz = bristle_sweep(LAT100_SCENARIO, "alpha-sweep", lat100_values(c),
                                  "slip_angle", lat_alpha, grid)
        fy = fy + c["offset"] + rng.normal(0.0, base.NOISE * mu * fz, n)
        mz = mz + rng.normal(0.0, base.NOISE * mu * fz * a, n)
        extra = {"kb": f"{c['kb']} N/mm^2", "half_length": f"{c['a']} mm", "mu": mu,
                 "offset": f"{c['offset']} N", "noise_force": f"{base.NOISE * mu * fz:.6g} N",
                 "noise_moment": f"{base.NOISE * mu * fz * a:.6g} N*m", "seed": base.SEED,
                 "model": "bristle", "scenario": "scenarios/lat100_compound_A.toml",
                 "grid": f"{grid[0]}x{grid[1]}", "track_radius": "100 mm"}
        notes = (f"synthetic (bristle solver on the LAT100 disk, grid {grid[0]}x{grid[1]}, "
                 "+ 1 % noise)")
        written += _write(out, f"lat100_{name}_alpha", f"LAT100 compound {name}",
                          [(lat_alpha, "slip_angle [deg]"), (fy, "Fy [N]"), (mz, "Mz [N*m]")],
                          {"compound": name, "load": f"{fz:g} N", "speed": base.LAT100["speed"],
                           "machine": "LAT100", "test": "alpha-sweep", "notes": notes}, extra)
        if not tire:
            continue
        mu, fz, a = c["tire_mu"], base.TIRE["load"], base.TIRE["a"] * 1e-3
        grid = grid_tire or (200, 8)
        values = tire_values(c)
        _, fy, mz = bristle_sweep(TIRE_SCENARIO, "alpha-sweep", values, "slip_angle",
                                  tire_alpha, grid)
        fy = fy + rng.normal(0.0, base.NOISE * mu * fz, n)
        mz = mz + rng.normal(0.0, base.NOISE * mu * fz * a, n)
        extra = {"kb": f"{c['tire_kb']} N/mm^2", "half_length": f"{base.TIRE['a']} mm",
                 "mu": mu, "offset": "0 N", "noise_force": f"{base.NOISE * mu * fz:.6g} N",
                 "noise_moment": f"{base.NOISE * mu * fz * a:.6g} N*m", "seed": base.SEED,
                 "model": "bristle", "scenario": "scenarios/passenger_tire_flat.toml",
                 "grid": f"{grid[0]}x{grid[1]}"}
        notes = f"synthetic (bristle solver, flat road, grid {grid[0]}x{grid[1]}, + 1 % noise)"
        meta = {"compound": name, "load": f"{fz:g} N", "speed": base.TIRE["speed"],
                "machine": "tire", "notes": notes}
        written += _write(out, f"tire_{name}_alpha", f"tire compound {name}",
                          [(tire_alpha, "slip_angle [deg]"), (fy, "Fy [N]"), (mz, "Mz [N*m]")],
                          {**meta, "test": "alpha-sweep"}, extra)
        fx, _, _ = bristle_sweep(TIRE_SCENARIO, "kappa-sweep", values, "slip_ratio",
                                 tire_kappa, grid)
        fx = fx + rng.normal(0.0, base.NOISE * mu * fz, n)
        extra = {k: v for k, v in extra.items() if k != "noise_moment"}
        written += _write(out, f"tire_{name}_kappa", f"tire compound {name}",
                          [(tire_kappa, "slip_ratio [-]"), (fx, "Fx [N]")],
                          {**meta, "test": "kappa-sweep"}, extra)
    return written


def _write(out: Path, stem: str, header: str, columns: list[tuple[FloatArray, str]],
           meta: dict[str, str | float], extra: dict[str, str | float]) -> list[Path]:
    """:func:`make_synthetic_data._write` with this model's header line."""
    paths = base._write(out, stem, header, columns, meta, extra)
    csv = paths[0]
    text = csv.read_text(encoding="utf-8").replace(
        "treadsim closed-form brush model + seeded noise (examples/make_synthetic_data.py)",
        "treadsim bristle solver + seeded noise (examples/make_synthetic_data.py --bristle)", 1)
    csv.write_text(text, encoding="utf-8")
    return paths
