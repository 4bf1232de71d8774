"""Tread surface temperature the bristles enter at: 1-D conduction through the tread depth.

A surface element of the tread passes through the contact once per wheel revolution of
period P [s]. For the contact time t_c = 2a/V_r it receives the heat flux q(t) [W/m^2]
(the heat to rubber per unit contact area; constant, or piecewise constant over equal
parts of t_c following the element along the contact); for the rest of the revolution it
is cooled by convection h (T_surface - T_ambient). Through the depth z (0 = surface,
``depth`` = tread base) the rubber conducts,

    rho c dT/dt = k d2T/dz2,     -k dT/dz(0) = q(t) in contact,  = h (T_amb - T(0)) outside,

and the base is insulated (dT/dz = 0, the default: a tread on a belt or a solid wheel on
its hub loses little heat there) or held at ``base_temperature``. The time origin is the
element's entry into the contact, so the surface temperature at t = 0 is the temperature
the bristles enter at.

Space: vertex-centred finite volumes on a geometric grid in z (fine at the surface, where
the heat of one pass penetrates only sqrt(kappa t_c), ~30 um for rubber at t_c = 7 ms).
Time, two independent algorithms:

* :func:`periodic_state` ("equilibrium"): each phase of the revolution is propagated exactly
  (matrix exponential of the semi-discrete system, ``T(t) = E T(0) + Psi b``), giving the
  one-revolution map ``T(P) = Phi T(0) + c``; the periodic state solves
  ``(I - Phi) T0 = c`` directly.
* :func:`march_revolutions` ("history"): from a given profile, revolution after revolution,
  either with the exact one-revolution map (``method="exact"``, fast for long dwells) or by
  Crank-Nicolson time stepping with two backward-Euler half steps after every switch of the
  boundary condition (Rannacher's start, ``method="implicit"``), an algorithm independent
  of the matrix exponential.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm
from scipy.optimize import brentq

__all__ = [
    "TreadLayer",
    "Revolution",
    "TreadTemperature",
    "RevolutionHeat",
    "depth_grid",
    "default_grid",
    "periodic_state",
    "march_revolutions",
    "advance_revolutions",
    "revolutions_in",
    "revolution_heat",
    "RevolutionOperator",
    "revolution_operator",
]


@dataclass(frozen=True)
class TreadLayer:
    """The tread layer and its surroundings.

    conductivity [W/(m K)], density [kg/m^3], heat_capacity [J/(kg K)] of the rubber;
    depth [m] of the tread (surface to base); convection [W/(m^2 K)] at the free surface
    into ambient_temperature [K]; base_temperature [K] holds the base, None insulates it.
    """

    conductivity: float
    density: float
    heat_capacity: float
    depth: float
    convection: float
    ambient_temperature: float
    base_temperature: float | None = None

    def __post_init__(self) -> None:
        for name in ("conductivity", "density", "heat_capacity", "depth"):
            value = getattr(self, name)
            if not value > 0.0:
                raise ValueError(f"TreadLayer.{name} must be > 0 (got {value})")
        if not self.convection >= 0.0:
            raise ValueError(f"TreadLayer.convection must be >= 0 W/(m^2 K) "
                             f"(got {self.convection})")

    @property
    def diffusivity(self) -> float:
        """kappa = k/(rho c) [m^2/s]."""
        return self.conductivity / (self.density * self.heat_capacity)


@dataclass(frozen=True)
class Revolution:
    """One wheel revolution of a tread surface element.

    period [s] of the revolution; contact_time [s] spent in the contact (< period);
    flux [W/m^2] into the surface while in contact: a float, or an array of values for
    equal consecutive parts of the contact time.
    """

    period: float
    contact_time: float
    flux: float | NDArray[np.float64]

    def __post_init__(self) -> None:
        if not 0.0 < self.contact_time < self.period:
            raise ValueError(f"need 0 < contact_time < period (got contact_time = "
                             f"{self.contact_time} s, period = {self.period} s)")

    @property
    def fluxes(self) -> NDArray[np.float64]:
        """The flux of each part of the contact time, (n_parts,) [W/m^2]."""
        return np.atleast_1d(np.asarray(self.flux, dtype=float))

    @property
    def heat_in(self) -> float:
        """Heat entering per unit area in one revolution [J/m^2]."""
        return float(self.fluxes.mean() * self.contact_time)


@dataclass(frozen=True)
class TreadTemperature:
    """Temperatures through the tread at the moment a surface element enters the contact.

    z (n+1,) node depths [m] (0 = surface); profile (n+1,) temperatures [K];
    entry_temperature [K] = profile[0] (the bristles' entry temperature);
    exit_temperature [K]: the surface at the end of the contact, from this profile.
    """

    z: NDArray[np.float64]
    profile: NDArray[np.float64]
    entry_temperature: float
    exit_temperature: float


@dataclass(frozen=True)
class RevolutionHeat:
    """Heat per unit surface area over one revolution from a given profile [J/m^2]."""

    heat_in: float          # entering in the contact
    convected: float        # leaving by convection outside the contact
    to_base: float          # leaving through a held base (0 if insulated)
    stored: float           # increase of the heat content of the layer


# --------------------------------------------------------------------------- grid
def depth_grid(depth: float, first_spacing: float, n_cells: int) -> NDArray[np.float64]:
    """Node depths (n_cells + 1,) [m] from 0 to depth, spacings growing geometrically from
    first_spacing [m] (uniform when n_cells * first_spacing >= depth)."""
    if not (depth > 0.0 and first_spacing > 0.0 and n_cells >= 2):
        raise ValueError(f"need depth > 0, first_spacing > 0 and n_cells >= 2 (got "
                         f"{depth}, {first_spacing}, {n_cells})")
    if n_cells * first_spacing >= depth:
        return np.linspace(0.0, depth, n_cells + 1)
    ratio = brentq(lambda r: first_spacing * (r**n_cells - 1.0) / (r - 1.0) - depth,
                   1.0 + 1e-12, 2.0 ** (60.0 / n_cells) + 1.0, xtol=1e-15)
    z = np.concatenate(([0.0], np.cumsum(first_spacing * ratio ** np.arange(n_cells))))
    z[-1] = depth
    return z


def default_grid(layer: TreadLayer, contact_time: float, n_cells: int = 60
                 ) -> NDArray[np.float64]:
    """The grid used when none is given: first spacing sqrt(kappa t_c)/8, n_cells cells."""
    return depth_grid(layer.depth, math.sqrt(layer.diffusivity * contact_time) / 8.0, n_cells)


# --------------------------------------------------------------------------- semi-discrete system
@dataclass(frozen=True)
class _System:
    """C dT/dt = K T + s (+ boundary terms) on the free nodes; C diagonal."""

    capacity: NDArray[np.float64]      # (n,) rho c x control volume [J/(m^2 K)]
    conduction: NDArray[np.float64]    # (n, n) conductance matrix [W/(m^2 K)]
    source: NDArray[np.float64]        # (n,) held-base source [W/m^2]
    base_link: float                   # conductance to the held base node [W/(m^2 K)]


def _system(layer: TreadLayer, z: NDArray[np.float64]) -> _System:
    dz = np.diff(z)
    volume = np.zeros(z.shape[0])
    volume[:-1] += dz / 2.0
    volume[1:] += dz / 2.0
    g = layer.conductivity / dz                       # link conductances
    n_all = z.shape[0]
    k = np.zeros((n_all, n_all))
    idx = np.arange(n_all - 1)
    k[idx, idx] -= g
    k[idx + 1, idx + 1] -= g
    k[idx, idx + 1] += g
    k[idx + 1, idx] += g
    cap = layer.density * layer.heat_capacity * volume
    if layer.base_temperature is None:
        return _System(cap, k, np.zeros(n_all), 0.0)
    n = n_all - 1                                     # base node held: drop it
    source = np.zeros(n)
    source[-1] = g[-1] * layer.base_temperature
    return _System(cap[:n], k[:n, :n], source, float(g[-1]))


def _phase_matrices(system: _System, convection: float, ambient: float
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(A, b0) of dT/dt = A T + b0 (+ e_0 q / C_0 in contact); convection only outside."""
    k = system.conduction.copy()
    s = system.source.copy()
    k[0, 0] -= convection
    s[0] += convection * ambient
    return k / system.capacity[:, None], s / system.capacity


def _propagators(a: NDArray[np.float64], duration: float
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """E = exp(A t) and Psi = int_0^t exp(A s) ds (A may be singular), t = duration."""
    n = a.shape[0]
    aug = np.zeros((2 * n, 2 * n))
    aug[:n, :n] = a
    aug[:n, n:] = np.eye(n)
    big = expm(aug * duration)
    return big[:n, :n], big[:n, n:]


@dataclass(frozen=True)
class _RevolutionMap:
    """T(P) = phi T(0) + c, and the pieces to evaluate any time of the revolution."""

    phi: NDArray[np.float64]
    c: NDArray[np.float64]
    contact: tuple[NDArray[np.float64], NDArray[np.float64]]   # (E, Psi) of one part
    free: tuple[NDArray[np.float64], NDArray[np.float64]]
    b_parts: list[NDArray[np.float64]]                         # b of each contact part
    b_free: NDArray[np.float64]


def _revolution_map(layer: TreadLayer, z: NDArray[np.float64], rev: Revolution) -> _RevolutionMap:
    system = _system(layer, z)
    a_c, b_c = _phase_matrices(system, 0.0, 0.0)
    a_f, b_f = _phase_matrices(system, layer.convection, layer.ambient_temperature)
    fluxes = rev.fluxes
    e_c, psi_c = _propagators(a_c, rev.contact_time / fluxes.shape[0])
    e_f, psi_f = _propagators(a_f, rev.period - rev.contact_time)
    b_parts = []
    phi = np.eye(a_c.shape[0])
    c = np.zeros(a_c.shape[0])
    for q in fluxes:
        b = b_c.copy()
        b[0] += q / system.capacity[0]
        b_parts.append(b)
        phi = e_c @ phi
        c = e_c @ c + psi_c @ b
    phi = e_f @ phi
    c = e_f @ c + psi_f @ b_f
    return _RevolutionMap(phi, c, (e_c, psi_c), (e_f, psi_f), b_parts, b_f)


def _full_profile(layer: TreadLayer, t_free: NDArray[np.float64]) -> NDArray[np.float64]:
    if layer.base_temperature is None:
        return t_free
    return np.append(t_free, layer.base_temperature)


def _result(layer: TreadLayer, z: NDArray[np.float64], rmap: _RevolutionMap,
            t0: NDArray[np.float64]) -> TreadTemperature:
    t = t0
    e_c, psi_c = rmap.contact
    for b in rmap.b_parts:
        t = e_c @ t + psi_c @ b
    profile = _full_profile(layer, t0)
    return TreadTemperature(z=z, profile=profile, entry_temperature=float(profile[0]),
                            exit_temperature=float(t[0]))


def _check_profile(profile: ArrayLike, z: NDArray[np.float64]) -> NDArray[np.float64]:
    p = np.asarray(profile, dtype=float)
    if p.ndim == 0:
        return np.full(z.shape[0], float(p))
    if p.shape != z.shape:
        raise ValueError(f"initial profile must have one value per node ({z.shape[0]}), "
                         f"got shape {p.shape}")
    return p.copy()


def _free_nodes(layer: TreadLayer, p: NDArray[np.float64]) -> NDArray[np.float64]:
    return p if layer.base_temperature is None else p[:-1]


# --------------------------------------------------------------------------- equilibrium
def periodic_state(layer: TreadLayer, revolution: Revolution,
                   z: NDArray[np.float64] | None = None) -> TreadTemperature:
    """The periodic steady state T(z, 0) = T(z, P) of the tread ("equilibrium").

    z: node depths [m] (default :func:`default_grid`). Raises ValueError when no heat can
    leave the layer (no convection and an insulated base: there is no periodic state).
    """
    if layer.convection == 0.0 and layer.base_temperature is None:
        raise ValueError("the tread has no periodic state without convection and with an "
                         "insulated base: heat entering in the contact never leaves")
    z = default_grid(layer, revolution.contact_time) if z is None else np.asarray(z, float)
    rmap = _revolution_map(layer, z, revolution)
    t0 = np.linalg.solve(np.eye(rmap.phi.shape[0]) - rmap.phi, rmap.c)
    return _result(layer, z, rmap, t0)


# --------------------------------------------------------------------------- history
def revolutions_in(duration: float, period: float) -> int:
    """Whole revolutions in a dwell of ``duration`` [s] at ``period`` [s]: the nearest
    integer, at least 1 (the entry temperature is defined at revolution boundaries)."""
    if not (duration > 0.0 and period > 0.0):
        raise ValueError(f"need duration > 0 and period > 0 (got {duration}, {period})")
    return max(1, round(duration / period))


class _ImplicitRevolution:
    """One revolution by Crank-Nicolson steps with Rannacher's start: in each phase of
    constant boundary condition, two backward-Euler half steps, then n - 1 Crank-Nicolson
    steps of dt = duration/n. Both solve with C - (dt/2) K; the step operators are formed
    once (a dense inverse of the tridiagonal matrix), so a step is one matrix-vector product."""

    def __init__(self, system: _System, layer: TreadLayer, rev: Revolution,
                 steps_per_contact: int, steps_per_free: int) -> None:
        if steps_per_contact < 1 or steps_per_free < 1:
            raise ValueError("steps_per_contact and steps_per_free must be >= 1")
        fluxes = rev.fluxes
        steps_part = max(1, math.ceil(steps_per_contact / fluxes.shape[0]))
        k_free = system.conduction.copy()
        k_free[0, 0] -= layer.convection
        s_free = system.source.copy()
        s_free[0] += layer.convection * layer.ambient_temperature
        self.phases = []
        for q in fluxes:
            s = system.source.copy()
            s[0] += q
            self.phases.append(self._operators(system.capacity, system.conduction, s,
                                               rev.contact_time / fluxes.shape[0], steps_part))
        self.phases.append(self._operators(system.capacity, k_free, s_free,
                                           rev.period - rev.contact_time, steps_per_free))

    @staticmethod
    def _operators(capacity: NDArray[np.float64], k: NDArray[np.float64],
                   s: NDArray[np.float64], duration: float, n_steps: int):
        dt = duration / n_steps
        inverse = np.linalg.inv(np.diag(capacity) - (dt / 2.0) * k)
        half = (inverse * capacity, inverse @ ((dt / 2.0) * s))       # backward Euler dt/2
        full = (inverse @ (np.diag(capacity) + (dt / 2.0) * k), inverse @ (dt * s))
        return half, full, n_steps - 1

    def __call__(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        for (h_op, h_b), (f_op, f_b), n_cn in self.phases:
            t = h_op @ (h_op @ t + h_b) + h_b
            for _ in range(n_cn):
                t = f_op @ t + f_b
        return t


def march_revolutions(layer: TreadLayer, revolution: Revolution, initial: ArrayLike,
                      n_revolutions: int, z: NDArray[np.float64] | None = None,
                      method: str = "exact", steps_per_contact: int = 64,
                      steps_per_free: int = 256
                      ) -> tuple[NDArray[np.float64], TreadTemperature]:
    """March the tread through ``n_revolutions`` revolutions from ``initial`` ("history").

    initial: a temperature [K] (uniform) or a profile on z; z: node depths [m] (default
    :func:`default_grid`); method "exact" (the exact one-revolution map) or "implicit"
    (Crank-Nicolson, ``steps_per_contact`` steps in the contact, shared among its parts,
    and ``steps_per_free`` outside).
    Returns (entries, state): entries (n_revolutions + 1,) [K] the surface temperature at
    each entry into the contact, entries[0] the initial one; state the TreadTemperature
    after n_revolutions revolutions (its profile is the start of the next one, from which a
    sweep's next point continues).
    """
    if n_revolutions < 0:
        raise ValueError(f"n_revolutions must be >= 0 (got {n_revolutions})")
    if method not in ("exact", "implicit"):
        raise ValueError(f"method must be 'exact' or 'implicit' (got {method!r})")
    z, p0, t, rmap = _start(layer, revolution, initial, z)
    step = (_ImplicitRevolution(_system(layer, z), layer, revolution, steps_per_contact,
                                steps_per_free) if method == "implicit" else None)
    entries = [float(p0[0])]
    for _ in range(n_revolutions):
        t = rmap.phi @ t + rmap.c if step is None else step(t)
        entries.append(float(t[0]))
    return np.array(entries), _result(layer, z, rmap, t)


def _start(layer: TreadLayer, revolution: Revolution, initial: ArrayLike,
           z: NDArray[np.float64] | None
           ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                      _RevolutionMap]:
    """The node depths (default :func:`default_grid`), the initial profile on them (a
    held base at its temperature), its free nodes and the exact revolution map."""
    z = default_grid(layer, revolution.contact_time) if z is None else np.asarray(z, float)
    p0 = _check_profile(initial, z)
    if layer.base_temperature is not None:
        p0[-1] = layer.base_temperature
    return z, p0, _free_nodes(layer, p0), _revolution_map(layer, z, revolution)


SQUARING_FROM = 4096
"""Revolutions from which :func:`advance_revolutions` applies the exact one-revolution
map by repeated squaring (2 log2(n) products of the node matrices) instead of once per
revolution: a dwell of 1e9 s on the LAT100 is 1.2e10 revolutions, which the loop of
:func:`march_revolutions` took days and hundreds of GB to march (its list of entry
temperatures; a fuzz trial). Below it the loop is kept: bitwise the same as before."""


def advance_revolutions(layer: TreadLayer, revolution: Revolution, initial: ArrayLike,
                        n_revolutions: int, z: NDArray[np.float64] | None = None
                        ) -> TreadTemperature:
    """The tread after ``n_revolutions`` revolutions from ``initial`` ("history"): the
    state of :func:`march_revolutions` (exact map) without the entry temperature of each
    revolution, from :data:`SQUARING_FROM` revolutions on by repeated squaring of the
    affine map ``T -> phi T + c`` (the powers of one map commute; phi's eigenvalues lie in
    (0, 1], 1 only for an insulated tread, so the squares stay bounded and the offsets
    grow at most linearly in n; rounding differs from the loop's in the last bits)."""
    if n_revolutions < SQUARING_FROM:
        return march_revolutions(layer, revolution, initial, n_revolutions, z=z)[1]
    z, _, t, rmap = _start(layer, revolution, initial, z)
    power, offset = rmap.phi, rmap.c            # the map applied 2^k times
    n = int(n_revolutions)
    while n:
        if n & 1:
            t = power @ t + offset
        n >>= 1
        if n:
            offset = power @ offset + offset
            power = power @ power
    return _result(layer, z, rmap, t)


# --------------------------------------------------------------------------- energy
def revolution_heat(layer: TreadLayer, revolution: Revolution, profile: ArrayLike,
                    z: NDArray[np.float64]) -> RevolutionHeat:
    """Heat per unit area over one revolution starting from ``profile`` on z [J/m^2]:
    entering in the contact, convected (h int (T_s - T_amb) dt, integrated exactly in
    time), through a held base, and stored. heat_in = convected + to_base + stored."""
    system = _system(layer, z)
    rmap = _revolution_map(layer, z, revolution)
    t0 = _free_nodes(layer, _check_profile(profile, z))
    a_contact = _phase_matrices(system, 0.0, 0.0)[0]
    a_free = _phase_matrices(system, layer.convection, layer.ambient_temperature)[0]
    e_c, psi_c = rmap.contact
    dt_part = revolution.contact_time / len(rmap.b_parts)
    t = t0
    base_integral = 0.0
    for b in rmap.b_parts:
        base_integral += _time_integral(a_contact, b, t, dt_part)[-1]
        t = e_c @ t + psi_c @ b
    t_free = revolution.period - revolution.contact_time
    integral = _time_integral(a_free, rmap.b_free, t, t_free)
    base_integral += integral[-1]
    convected = layer.convection * (integral[0] - layer.ambient_temperature * t_free)
    to_base = 0.0
    if layer.base_temperature is not None:
        to_base = system.base_link * (base_integral
                                      - layer.base_temperature * revolution.period)
    t_end = rmap.phi @ t0 + rmap.c
    stored = float(system.capacity @ (t_end - t0))
    return RevolutionHeat(heat_in=revolution.heat_in, convected=float(convected),
                          to_base=float(to_base), stored=stored)


def _time_integral(a: NDArray[np.float64], b: NDArray[np.float64], t0: NDArray[np.float64],
                   duration: float) -> NDArray[np.float64]:
    """int_0^duration T dt [K s] for T' = A T + b from t0, exactly: the exponential of
    the augmented system [[A, 0, b], [I, 0, 0], [0, 0, 0]] acting on [t0, 0, 1]."""
    n = a.shape[0]
    aug = np.zeros((2 * n + 1, 2 * n + 1))
    aug[:n, :n] = a
    aug[:n, 2 * n] = b
    aug[n:2 * n, :n] = np.eye(n)
    y = expm(aug * duration) @ np.concatenate((t0, np.zeros(n), [1.0]))
    return y[n:2 * n]


# --------------------------------------------------------------------------- transients
@dataclass(frozen=True)
class RevolutionOperator:
    """The one-revolution map of the free nodes as a function of a constant contact flux:
    ``T(P) = phi T(0) + c + q c_flux`` (the system is linear in its sources, so the flux
    response ``c_flux`` is the map of the same layer with ambient and base at 0 K and a
    unit flux). For transients, whose flux changes from revolution to revolution."""

    layer: TreadLayer
    z: NDArray[np.float64]
    phi: NDArray[np.float64]
    c: NDArray[np.float64]
    c_flux: NDArray[np.float64]

    def step(self, profile: ArrayLike, flux: float) -> TreadTemperature:
        """The profile one revolution after ``profile`` (a temperature [K] or a profile on
        z) under the contact flux ``flux`` [W/m^2]."""
        p0 = _check_profile(profile, self.z)
        if self.layer.base_temperature is not None:
            p0[-1] = self.layer.base_temperature
        t = self.phi @ _free_nodes(self.layer, p0) + self.c + flux * self.c_flux
        out = _full_profile(self.layer, t)
        return TreadTemperature(z=self.z, profile=out, entry_temperature=float(out[0]),
                                exit_temperature=math.nan)


def revolution_operator(layer: TreadLayer, period: float, contact_time: float,
                        z: NDArray[np.float64] | None = None) -> RevolutionOperator:
    """:class:`RevolutionOperator` of ``layer`` for a revolution of ``period`` [s] with
    ``contact_time`` [s] in the contact, on node depths z [m] (default
    :func:`default_grid`). Two exact maps (:func:`march_revolutions`' "exact" method)."""
    z = default_grid(layer, contact_time) if z is None else np.asarray(z, float)
    ambient = _revolution_map(layer, z, Revolution(period, contact_time, 0.0))
    cold = replace(layer, ambient_temperature=0.0,
                   base_temperature=None if layer.base_temperature is None else 0.0)
    unit = _revolution_map(cold, z, Revolution(period, contact_time, 1.0))
    return RevolutionOperator(layer, z, ambient.phi, ambient.c, unit.c)
