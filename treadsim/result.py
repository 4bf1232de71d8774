"""Result objects returned by :func:`treadsim.solve` and :func:`treadsim.read_result`.

A run gives a :class:`Result` holding one :class:`TestResult` per ``[[test]]`` of the
scenario. All arrays are SI, float64, 1-D of length ``n_points`` (steady: points of the
sweep, stored flat; transient: steps along the rolled distance). The HDF5 dataset name
and unit of every array are in :data:`SERIES`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

__all__ = ["Status", "TestKind", "ContactFields", "TestResult", "RunStats", "Result", "SERIES",
           "INPUTS", "worst_status", "CHATTER_ALTERNATIONS"]


class Status(StrEnum):
    """Outcome of a run or of one test; only SUCCESS is a success.

    When several apply, the most severe is the status (:func:`worst_status`):
    INTERRUPTED over FAILED over ILL_POSED over SUCCESS. An interrupted test is
    incomplete whatever its points say; a point that did not converge has no number at
    all, which is worse than numbers that depend on the grid; an ill-posed test has every
    point solved, but some of them are not the grid-independent answer.
    """

    SUCCESS = "success"
    FAILED = "failed"            # a numerical failure: some point did not converge
    INTERRUPTED = "interrupted"  # stopped by the user; completed points are kept
    ILL_POSED = "ill-posed"      # solved, but the bristles chatter: forces depend on the grid


_SEVERITY = (Status.SUCCESS, Status.ILL_POSED, Status.FAILED, Status.INTERRUPTED)


def worst_status(*statuses: Status) -> Status:
    """The most severe of ``statuses`` (SUCCESS when none is given), in the order
    SUCCESS < ILL_POSED < FAILED < INTERRUPTED."""
    return max(statuses, key=_SEVERITY.index, default=Status.SUCCESS)


CHATTER_ALTERNATIONS = 4
"""More stick/slip changes than this along one row of a solved state signal chatter (a
well-posed row sticks at the front and slides behind, possibly sticking again once)."""


class TestKind(StrEnum):
    STEADY = "steady"
    TRANSIENT = "transient"


INPUTS = ("slip_angle", "slip_ratio", "camber", "speed", "load")
"""Inputs that a steady test may sweep (attribute names of :class:`TestResult`)."""

# attribute name -> (HDF5 dataset name, unit, description)
SERIES: dict[str, tuple[str, str, str]] = {
    "slip_angle": ("slip_angle", "rad", "slip angle alpha"),
    "slip_ratio": ("slip_ratio", "1", "slip ratio kappa"),
    "camber": ("camber", "rad", "camber angle gamma"),
    "speed": ("speed", "m/s", "travel speed of the surface at the contact centre"),
    "load": ("load", "N", "vertical load"),
    "fx": ("Fx", "N", "longitudinal force"),
    "fy": ("Fy", "N", "lateral force"),
    "fz": ("Fz", "N", "vertical force"),
    "mz": ("Mz", "N*m", "aligning moment about the contact centre"),
    "pneumatic_trail": ("pneumatic_trail", "m", "-Mz/Fy, NaN where Fy = 0"),
    "stationary_fraction": ("stationary_fraction", "1", "stick share of the loaded area"),
    "frictional_power": ("frictional_power", "W", "power dissipated by sliding"),
    "distance": ("distance", "m", "rolled distance"),
    "time": ("time", "s", "time since the start of the test"),
    "passes": ("passes", "1", "contact passes used to reach steady state (0: closed form)"),
    "converged": ("converged", "1", "point reached steady state"),
    "chatter": ("chatter", "1",
                "most stick/slip changes along a row of the solved state "
                f"(above {CHATTER_ALTERNATIONS}: chatter)"),
    "carcass_u": ("carcass_longitudinal", "m", "longitudinal shift u of the carcass base line"),
    "carcass_v": ("carcass_lateral", "m", "lateral shift v of the carcass base line"),
    "carcass_psi": ("carcass_yaw", "rad", "yaw twist psi of the carcass base line"),
    "half_length": ("half_length", "m", "contact half length a at the point's load"),
    "flash_temperature_max": ("flash_temperature_max", "K",
                              "highest bristle-tip temperature over the loaded area"),
    "flash_temperature_mean": ("flash_temperature_mean", "K",
                               "area mean of the bristle-tip temperature over the loaded area"),
    "bulk_temperature": ("bulk_temperature", "K",
                         "tread surface temperature the bristles enter the contact at"),
    "heat_to_rubber": ("heat_to_rubber", "W", "frictional heat flow into the rubber"),
    "heat_to_surface": ("heat_to_surface", "W",
                        "frictional heat flow into the counter-surface (road or disk)"),
    "abrasion_rate": ("abrasion_rate", "m^3/m", "tread volume abraded per distance rolled"),
    "abrasion_mass_rate": ("abrasion_mass_rate", "kg/m",
                           "tread mass abraded per distance rolled (1 kg/m = 1e9 mg/km)"),
    "run_distance": ("run_distance", "m",
                     "distance rolled at the point in an abrasion programme (test distance)"),
    "abrasion_loss": ("abrasion_loss", "m^3",
                      "tread volume abraded over the point's run_distance"),
    "abrasion_mass_loss": ("abrasion_mass_loss", "kg",
                           "tread mass abraded over the point's run_distance (1 kg = 1e6 mg)"),
    "carcass_cx": ("carcass_stiffness_longitudinal", "N/m",
                   "longitudinal carcass stiffness c_x used at the point (elastic carcass)"),
    "carcass_cy": ("carcass_stiffness_lateral", "N/m",
                   "lateral carcass stiffness c_y used at the point (elastic carcass)"),
    "carcass_cpsi": ("carcass_stiffness_yaw", "N*m/rad",
                     "yaw carcass stiffness c_psi used at the point (elastic carcass)"),
}


@dataclass(frozen=True)
class ContactFields:
    """Contact-patch fields of every point of a test.

    Shapes: ``x`` (n_points, n_x), ``y`` (n_points, n_y) cell centres [m] (the patch
    changes size with load); the others ``(n_points, n_y, n_x)``: deflections ``ex``,
    ``ey`` [m], ``stick`` (bool),
    vertical pressure ``qz`` [Pa, force per unit area], slip velocities of the bristle
    bases ``vsx``, ``vsy`` [m/s], and ``limit`` [m], the friction bound of the deflection
    magnitude ``mu(0) q_z / k`` (the parabola of seed Fig. 8 under parabolic pressure);
    with ``[thermal]`` also ``temperature`` [K] of each bristle tip; for a steady test on
    a rigid carcass ``frictional_power_density`` [W/m^2] (mu q_z v of each cell, 0 where
    it sticks), ``tip_vx``, ``tip_vy`` [m/s] the bristle tips' sliding velocity on the
    road (every friction law; ~0 where a tip sticks), and with ``[wear]`` ``wear_rate``
    [m/s], the tread depth abraded per second (= m^3 per m^2 of tread per s).
    """

    x: FloatArray
    y: FloatArray
    ex: FloatArray
    ey: FloatArray
    stick: NDArray[np.bool_]
    qz: FloatArray
    vsx: FloatArray
    vsy: FloatArray
    limit: FloatArray
    temperature: FloatArray | None = None
    frictional_power_density: FloatArray | None = None
    wear_rate: FloatArray | None = None
    tip_vx: FloatArray | None = None
    tip_vy: FloatArray | None = None

    UNITS = {"x": "m", "y": "m", "ex": "m", "ey": "m", "stick": "1", "qz": "Pa",
             "vsx": "m/s", "vsy": "m/s", "limit": "m"}
    OPTIONAL_UNITS = {"temperature": "K", "frictional_power_density": "W/m^2",
                      "wear_rate": "m/s", "tip_vx": "m/s", "tip_vy": "m/s"}
    """Fields present only with some models: ``temperature``, the bristle-tip temperature
    [K] (``[thermal]``; the entry temperature where no bristle is loaded);
    ``frictional_power_density`` [W/m^2] (steady tests, rigid carcass: its integral over
    the patch is the point's frictional power); ``wear_rate`` [m/s] (with ``[wear]``: its
    integral is the point's abrasion rate [m^3/m] times the rolling speed); ``tip_vx``,
    ``tip_vy`` [m/s] (steady tests, rigid carcass: the tips' sliding velocity, from the
    kinematics of the step, ``docs/physics.md``)."""


@dataclass(frozen=True)
class TestResult:
    """Outputs of one test; every array has shape (n_points,)."""

    name: str
    kind: TestKind
    method: str
    swept: tuple[str, ...]   # names (from INPUTS) of the inputs swept, in sweep order
    slip_angle: FloatArray
    slip_ratio: FloatArray
    camber: FloatArray
    speed: FloatArray
    load: FloatArray
    fx: FloatArray
    fy: FloatArray
    fz: FloatArray
    mz: FloatArray
    pneumatic_trail: FloatArray
    stationary_fraction: FloatArray
    frictional_power: FloatArray
    passes: NDArray[np.int64]
    converged: NDArray[np.bool_]
    distance: FloatArray | None = None
    time: FloatArray | None = None
    fields: ContactFields | None = None
    carcass_u: FloatArray | None = None      # elastic carcass only
    carcass_v: FloatArray | None = None
    carcass_psi: FloatArray | None = None
    half_length: FloatArray | None = None    # contact half length a per point [m]
    flash_temperature_max: FloatArray | None = None   # [thermal] only, [K]
    flash_temperature_mean: FloatArray | None = None
    bulk_temperature: FloatArray | None = None
    heat_to_rubber: FloatArray | None = None          # [W]
    heat_to_surface: FloatArray | None = None
    abrasion_rate: FloatArray | None = None           # [wear] only, [m^3/m]
    abrasion_mass_rate: FloatArray | None = None      # [wear] with a density, [kg/m]
    run_distance: FloatArray | None = None            # steady test distance only, [m]
    abrasion_loss: FloatArray | None = None           # abrasion_rate x run_distance [m^3]
    abrasion_mass_loss: FloatArray | None = None      # abrasion_mass_rate x run_distance [kg]
    carcass_cx: FloatArray | None = None     # carcass stiffnesses per point (elastic only)
    carcass_cy: FloatArray | None = None
    carcass_cpsi: FloatArray | None = None
    chatter: NDArray[np.int64] | None = None
    """Per point, the most stick/slip changes along one row of the solved bristle state
    [1] (the bristle method's steady tests; a transient keeps no state per step, its
    verdict is in its status and message). Above :data:`CHATTER_ALTERNATIONS` the
    bristles chatter and the test's status is ``ill-posed``. A separate series rather
    than ``converged = False``: a chattering point did reach its steady state (the fixed
    point of one step), and the two facts need different cures (more passes vs. more
    damping), so ``converged`` keeps its one meaning and this count says whether that
    state is grid-independent."""
    status: Status = Status.SUCCESS
    message: str = ""

    @property
    def n_points(self) -> int:
        return int(self.fy.shape[0])

    def series(self) -> dict[str, np.ndarray]:
        """All arrays present, keyed by attribute name (see :data:`SERIES`)."""
        return {k: getattr(self, k) for k in SERIES if getattr(self, k) is not None}


@dataclass(frozen=True)
class RunStats:
    """Wall times of a run [s]; compilation (first calls of the kernels) kept apart."""

    compile_time: float = 0.0
    run_time: float = 0.0
    test_times: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Result:
    """Everything a run produced; what :func:`treadsim.write_result` stores."""

    success: bool
    status: Status
    message: str
    tests: tuple[TestResult, ...]
    stats: RunStats
    scenario_name: str
    scenario_text: str
    scenario_sha256: str
    treadsim_version: str
    created: str
    machine_kind: str = "flat"
    """``machine.kind`` of the scenario ("flat" or "lat100")."""
    resolved: dict[str, float | int | str | bool] = field(default_factory=dict)
    """The scenario as solved, flat dotted keys -> values in SI units (tables of lists
    flattened with ``[i]``), so that no reader parses ``scenario_text`` again."""
    references: dict[str, TestResult] = field(default_factory=dict)
    """Closed-form reference of each steady test it can honour (plot overlays), by name."""

    def test(self, name: str) -> TestResult:
        """The test called ``name``."""
        for t in self.tests:
            if t.name == name:
                return t
        known = ", ".join(repr(t.name) for t in self.tests)
        raise KeyError(f"no test named {name!r} in this result (tests: {known})")
