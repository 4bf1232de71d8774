"""Carcass compliance: the stiffnesses the elastic kernel uses, given or estimated.

``carcass_parameters(scenario, a)`` packs the ``[carcass]`` table for
:func:`treadsim_kernels.elastic.advance_elastic` (``treadsim_kernels.layout``, C_*).

Estimate for the Grosch wheel (``estimate = "grosch-wheel"``): a solid rubber annulus
of shear modulus G between the hub (radius r_hub, 17.5 mm for the LAT100's 35 mm bore)
and the tread (radius r_w). Under the contact the body acts as a block of rubber of
height ``h = r_w - r_hub`` sheared between the contact and the hub; the load spreads at
about 45 degrees, so its effective length is ``L = 2a + h`` and its width the wheel
width W:

    c_y = c_x = G W L / h                        [N/m]     (shear of the block)
    c_psi = G (W L^3 + L W^3) / (12 h)           [N m/rad] (torsion: polar moment of W x L)

This is an order-of-magnitude estimate (factor ~2): it ignores the curvature of the
annulus and the constraint of the hub, and holds while h is not small against 2a and W
(for the Grosch wheel h = 23.5 mm, 2a = 7.4 mm, W = 19 mm). G is ``carcass.shear_modulus``
or, failing that, ``tread.shear_modulus``, or the seed's identification of k_b with G'
(its value in N/m^2 read as Pa). No bending mode is estimated: a solid wheel has no belt.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from treadsim_kernels import layout as L

from .scenario_schema import GROSCH_HUB_RADIUS, Scenario

__all__ = ["GROSCH_HUB_RADIUS", "grosch_wheel_estimate", "carcass_parameters"]

TOLERANCE = 1e-12
"""Carcass iteration tolerance [m] (the bristle deflections are ~1e-4 m)."""
MAX_ITER = 50


def grosch_wheel_estimate(shear_modulus: float, wheel_radius: float, wheel_width: float,
                          a: float, hub_radius: float = GROSCH_HUB_RADIUS
                          ) -> tuple[float, float, float]:
    """``(c_x, c_y, c_psi)`` [N/m, N/m, N m/rad] of a solid rubber wheel (module docstring)."""
    h = wheel_radius - hub_radius
    if not h > 0.0:
        raise ValueError(f"wheel radius {wheel_radius} m must exceed the hub radius {hub_radius} m")
    length = 2.0 * a + h
    c_shear = shear_modulus * wheel_width * length / h
    c_yaw = shear_modulus * (wheel_width * length**3 + length * wheel_width**3) / (12.0 * h)
    return c_shear, c_shear, c_yaw


def carcass_parameters(scenario: Scenario, a: float) -> NDArray[np.float64] | None:
    """The packed carcass array for half length ``a`` [m], or None for a rigid carcass."""
    c = scenario.carcass
    if c.model == "rigid":
        return None
    out = np.zeros(L.N_CARCASS)
    if c.estimate == "grosch-wheel":
        g = c.shear_modulus or scenario.tread.shear_modulus
        if g is None:
            g = scenario.tread.stiffness_per_length(scenario.contact.half_width)
        hub = GROSCH_HUB_RADIUS if c.hub_radius is None else c.hub_radius
        cx, cy, cpsi = grosch_wheel_estimate(g, scenario.wheel.radius, scenario.wheel.width,
                                             a, hub)
        out[L.C_KX], out[L.C_KY], out[L.C_KPSI] = cx, cy, cpsi
    for key, index in (("longitudinal_stiffness", L.C_KX), ("lateral_stiffness", L.C_KY),
                       ("yaw_stiffness", L.C_KPSI), ("longitudinal_damping", L.C_DX),
                       ("lateral_damping", L.C_DY), ("yaw_damping", L.C_DPSI),
                       ("string_tension", L.C_TENSION),
                       ("string_foundation", L.C_FOUNDATION)):
        value = getattr(c, key)
        if value is not None:
            out[index] = value
    out[L.C_TOL] = TOLERANCE
    out[L.C_MAX_ITER] = MAX_ITER
    return out
