"""The closed-form brush model as a solution method (``solver = "closed-form"``).

The formulas are :mod:`treadsim.closed_form` (the model); this module applies them to the
points of a scenario's tests, so that every output path serves the closed form too.

One row, rigid carcass, constant mu, parabolic or uniform pressure, steady state only.
Per point (SI): ``V_x = V cos(alpha)`` for the travel speed V of the surface at the
contact centre; slip ``V_sx = -kappa V_x``, ``V_sy = -V_x tan(alpha)``; theoretical slip
``sigma = |(sigma_x, sigma_y)|`` with the force along ``(sigma_x, sigma_y)/sigma``
(isotropic brush, :mod:`treadsim.closed_form`).

On the LAT100 the closed form uses the slip at the contact centre only (the seed's
approach): the disk curvature is ignored and a warning says so. A freely rolling wheel
has kappa = 0 here, since the isotropic brush gives F_x = 0 exactly there.

Frictional power [W] is the power fed in at the slipping bases minus the elastic energy
carried out at the trailing edge: ``P = -(F_x V_sx + F_y V_sy) - V_r k_b e(-a)^2 / 2``
with ``V_r = V_x (1 + kappa)``; ``e(-a) = 0`` under parabolic pressure.
"""

from __future__ import annotations

import math

import numpy as np

from .. import closed_form as cf
from ..errors import ScenarioError
from ..points import steady_points
from ..result import ContactFields, TestKind, TestResult
from ..scenario_schema import Scenario, SteadyTest, TransientTest
from . import Method, Progress, register
from .outputs import build_test_result


@register
class ClosedForm(Method):
    """Exact brush-model formulas; every output path serves it like a numerical solver."""

    name = "closed-form"

    def check(self, scenario: Scenario) -> None:
        def refuse(key: str, found: str, need: str) -> None:
            """``found``: the offending value as it should be shown."""
            raise ScenarioError(f"= {found} cannot be honoured by solver 'closed-form' "
                                f"({need}); use solver = \"bristle\"", key=key)

        c = scenario.contact
        if c.pressure.kind not in ("parabolic", "uniform"):
            refuse("contact.pressure", repr(c.pressure.kind), "it needs 'parabolic' or 'uniform'")
        if c.shape != "rectangle":
            refuse("contact.shape", repr(c.shape), "it models one row of a rectangle")
        if scenario.friction.law != "coulomb":
            refuse("friction.law", repr(scenario.friction.law),
                   "it needs a constant mu, 'coulomb'")
        if scenario.carcass.model != "rigid":
            refuse("carcass.model", repr(scenario.carcass.model), "it has a rigid carcass")
        if scenario.thermal is not None:
            refuse("thermal.model", repr(scenario.thermal.model), "it has no temperature")
        if scenario.wear is not None:
            refuse("wear.abradability", f"{scenario.wear.abradability:.6g} m^3/(N*m)",
                   "it has no wear")
        if scenario.friction.pressure_exponent:
            refuse("friction.pressure_exponent", f"{scenario.friction.pressure_exponent:.6g}",
                   "it needs a constant mu")
        if scenario.tread.kx_over_ky != 1.0:
            refuse("tread.kx_over_ky", f"{scenario.tread.kx_over_ky:.6g}", "it is isotropic")
        damping = scenario.tread.damping_per_area(scenario.contact.half_width)
        if damping > 0.0:
            if scenario.tread.loss_factor:
                refuse("tread.loss_factor", f"{scenario.tread.loss_factor:.6g}",
                       "it has no bristle damping")
            refuse("tread.damping", f"{damping:.6g} N*s/m^3", "it has no bristle damping")
        for i, test in enumerate(scenario.test):
            if test.path_curvature != 0.0:
                refuse(f"test[{i}].path_curvature", f"{test.path_curvature:.6g} 1/m",
                       "it has no turn slip")
            if isinstance(test, TransientTest):
                refuse(f"test[{i}].kind", "'transient'", "it solves steady state only")
            cambers = [g for g in test.camber if g != 0.0]
            if cambers:
                refuse(f"test[{i}].camber", f"{math.degrees(cambers[0]):.6g} deg",
                       "it has no camber model")

    def advice(self, scenario: Scenario) -> list[str]:
        """On the LAT100: the slip is taken at the contact centre. What the file gives for
        the bristle solver alone (``grid.ny``, ``[steady_state]``) is not used (``grid.nx``
        is: the cells of the closed form's fields)."""
        where = scenario.source_path or scenario.name
        lines = []
        unused = (["grid.ny"] if "ny" in scenario.grid.model_fields_set else []) + (
            ["[steady_state]"] if "steady_state" in scenario.model_fields_set else [])
        if unused:
            lines.append(f"{where}: solver 'closed-form' does not use {' and '.join(unused)} "
                         "(the bristle solver's rows and steady-state iteration)")
        if scenario.machine.kind == "lat100":
            lines.append(f"{where}: solver 'closed-form' uses the slip at the contact centre "
                         "on the LAT100 and ignores the disk curvature")
        return lines

    def solve_test(self, scenario: Scenario, test: SteadyTest | TransientTest,
                   progress: Progress | None = None) -> TestResult:
        pts = steady_points(test, scenario)
        b = scenario.contact.half_width
        kb = scenario.tread.stiffness_per_length(b)
        mu = float(scenario.friction.mu)  # type: ignore[arg-type]
        fz = pts.load
        a = np.array([scenario.contact.half_length.at(f, kb) for f in fz])
        uniform = scenario.contact.pressure.kind == "uniform"

        alpha, kappa = pts.slip_angle, pts.slip_ratio
        sx, sy = cf.theoretical_slip(alpha, kappa)
        sigma = np.hypot(sx, sy)
        safe = np.where(sigma > 0, sigma, 1.0)
        cx, cy = sx / safe, sy / safe
        f, m, lam = cf.brush_outputs(sigma, kb, a, mu, fz, uniform)
        fx, fy, mz = f * cx, f * cy, m * cy

        vx = pts.speed * np.cos(alpha)
        vsx, vsy = -kappa * vx, -vx * np.tan(alpha)
        vr = vx * (1.0 + kappa)
        e_rear = self._rear_deflection(sigma, kb, a, mu, fz, uniform)
        power = -(fx * vsx + fy * vsy) - 0.5 * vr * kb * e_rear**2
        fields = None
        if test.fields:
            fields = self._fields(scenario, a, sigma, cx, cy, kb, mu, fz, vsx, vsy, uniform)
        if progress:
            progress(pts.n_points)
        n = pts.n_points
        return build_test_result(
            scenario, test, method=self.name, kind=TestKind.STEADY, swept=pts.swept,
            inputs={"slip_angle": alpha, "slip_ratio": kappa, "camber": pts.camber,
                    "speed": pts.speed, "load": fz},
            fx=fx, fy=fy, mz=mz, stationary_fraction=lam, frictional_power=power,
            passes=np.zeros(n, dtype=np.int64), converged=np.ones(n, dtype=bool),
            fields=fields, half_length=a)

    @staticmethod
    def _rear_deflection(sigma, kb, a, mu, fz, uniform):
        """Deflection magnitude with which bristles leave the trailing edge x = -a [m]."""
        if not uniform:
            return np.zeros_like(sigma)
        return np.minimum(2.0 * a * sigma, mu * fz / (2.0 * a) / kb)

    def _fields(self, scenario, a, sigma, cx, cy, kb, mu, fz, vsx, vsy, uniform):
        """Deflection along the row: ``min((a - x) sigma, mu q_z(x) / k_b)`` along sigma."""
        nx = scenario.grid.nx
        b = scenario.contact.half_width
        s = (np.arange(nx) + 0.5) / nx              # cell centres, 0 (rear) .. 1 (front)
        xi = 2.0 * s - 1.0                          # x / a
        x = xi[None, :] * a[:, None]                # (n_points, n_x)
        if uniform:
            qz = np.broadcast_to((fz / (2.0 * a))[:, None], x.shape)
        else:
            qz = 3.0 * fz[:, None] / (4.0 * a[:, None]) * (1.0 - xi[None, :] ** 2)
        trial = (a[:, None] - x) * sigma[:, None]
        limit = mu * qz / kb
        stick = trial <= limit
        e = np.minimum(trial, limit)
        shape = (len(a), 1, nx)
        return ContactFields(
            x=x, y=np.zeros((len(a), 1)),
            ex=(e * cx[:, None]).reshape(shape), ey=(e * cy[:, None]).reshape(shape),
            stick=stick.reshape(shape), qz=(qz / (2.0 * b)).reshape(shape),
            vsx=np.broadcast_to(vsx[:, None], (len(a), nx)).reshape(shape).copy(),
            vsy=np.broadcast_to(vsy[:, None], (len(a), nx)).reshape(shape).copy(),
            limit=limit.reshape(shape))
