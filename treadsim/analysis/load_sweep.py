"""Characteristics of a load sweep: cornering stiffness, peak and sliding against load.

:func:`characterize_load_sweep` takes one pure-slip curve per vertical load, characterises
each (:func:`treadsim.analysis.characteristics.characterize`) and fits the closed-form
brush laws against load (``docs/physics.md``, Sect. 1): with the contact half length the
power law ``a(F_z) = a_ref (F_z / F_ref)^n`` (the scenario's ``contact.half_length`` of
the "power-law" form; n = 1/2 for the default), the brush's slip stiffness at zero slip
is

    C(F_z) = 2 k_b a(F_z)^2 = C_ref (F_z / F_ref)^(2 n),      C_ref = 2 k_b a_ref^2,

its peak ``mu F_z`` and its theoretical slip of full sliding ``sigma_sl = 3 mu F_z / C``.
``n`` and ``C_ref`` come from a weighted least-squares line through ``ln C`` against
``ln F_z`` (weights: the stiffness standard errors relative to C); with the bristle
stiffness ``k_b`` known (a results file's ``tread.kb``, or given), ``a_ref =
sqrt(C_ref / (2 k_b))``. The friction coefficient per load is ``|F_peak - F_0| / F_z``.
Units: loads and forces N, stiffness N per unit slip (N/rad for a slip angle), lengths m.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .characteristics import Characteristics, characterize

__all__ = ["LoadSweepCharacteristics", "characterize_load_sweep", "fit_stiffness_law"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class LoadSweepCharacteristics:
    """Per-load characteristics and the fitted a(F_z) law (see the module docstring).

    Attributes:
        load: vertical loads [N], increasing, shape (n_loads,).
        per_load: the :class:`Characteristics` of each load's curve, same order.
        exponent: n of ``a ~ F_z^n`` (half the slope of ln C against ln F_z) [-].
        exponent_stderr: its standard error [-] (NaN for two loads).
        reference_load: F_ref [N] the law is written at.
        stiffness_reference: C_ref, the fitted stiffness at F_ref [N per unit slip].
        kb: bristle stiffness per unit length k_b [N/m^2] used for ``half_length_reference``
            (None: not known).
        half_length_reference: a_ref = sqrt(C_ref / (2 k_b)) [m], None without k_b.
    """

    load: FloatArray
    per_load: tuple[Characteristics, ...]
    exponent: float
    exponent_stderr: float
    reference_load: float
    stiffness_reference: float
    kb: float | None
    half_length_reference: float | None

    @property
    def stiffness(self) -> FloatArray:
        """Slip stiffness C per load [N per unit slip], shape (n_loads,)."""
        return np.array([c.stiffness for c in self.per_load])

    @property
    def peak_force(self) -> FloatArray:
        """Peak force per load [N] (signed), shape (n_loads,)."""
        return np.array([c.peak_force for c in self.per_load])

    @property
    def friction(self) -> FloatArray:
        """Friction coefficient per load, ``|F_peak - F_0| / F_z`` [-]."""
        return np.array([abs(c.peak_force - c.offset) for c in self.per_load]) / self.load

    @property
    def peak_over_load(self) -> FloatArray:
        """``|F_peak| / F_z`` per load [-]: the friction coefficient when the zero-slip
        offset F_0 vanishes at full sliding, as the LAT100 disk's path curvature does
        (:attr:`friction` then is high by ``|F_0| / F_z``)."""
        return np.abs(self.peak_force) / self.load

    @property
    def sliding_estimate(self) -> FloatArray:
        """Slip of full sliding per load (brush estimate, slip units; NaN if none)."""
        return np.array([np.nan if c.sliding_estimate is None else c.sliding_estimate
                         for c in self.per_load])

    def stiffness_law(self, load: ArrayLike) -> FloatArray:
        """The fitted ``C_ref (F_z / F_ref)^(2 n)`` at ``load`` [N]."""
        ratio = np.asarray(load, dtype=np.float64) / self.reference_load
        return self.stiffness_reference * ratio ** (2.0 * self.exponent)

    def half_length(self, load: ArrayLike) -> FloatArray | None:
        """The fitted ``a_ref (F_z / F_ref)^n`` at ``load`` [m]; None without k_b."""
        if self.half_length_reference is None:
            return None
        ratio = np.asarray(load, dtype=np.float64) / self.reference_load
        return self.half_length_reference * ratio ** self.exponent


def fit_stiffness_law(load: ArrayLike, stiffness: ArrayLike,
                      stiffness_stderr: ArrayLike | None = None,
                      reference_load: float | None = None) -> tuple[float, float, float, float]:
    """``(n, stderr of n, F_ref, C_ref)`` of ``C = C_ref (F_z / F_ref)^(2 n)`` by weighted
    least squares of ``ln C`` on ``ln F_z``; ``F_ref`` defaults to the geometric mean of
    the loads (where C_ref and n are uncorrelated).

    Raises:
        ValueError: fewer than two distinct loads, a load or stiffness <= 0 or not finite.
    """
    fz = np.asarray(load, dtype=np.float64)
    c = np.asarray(stiffness, dtype=np.float64)
    if fz.shape != c.shape or fz.ndim != 1:
        raise ValueError(f"load and stiffness must be 1-D of one length (got {fz.shape} and "
                         f"{c.shape})")
    if not (np.all(np.isfinite(fz)) and np.all(fz > 0) and np.all(np.isfinite(c))
            and np.all(c > 0)):
        raise ValueError("loads and stiffnesses must be finite and > 0 for the a(F_z) law "
                         f"(loads {fz.tolist()}, stiffnesses {c.tolist()})")
    if np.unique(fz).size < 2:
        raise ValueError("the a(F_z) law needs curves at two or more different loads")
    ref = float(np.exp(np.mean(np.log(fz)))) if reference_load is None else float(
        reference_load)
    x, y = np.log(fz / ref), np.log(c)
    if stiffness_stderr is None:
        w = np.ones_like(x)
    else:
        rel = np.asarray(stiffness_stderr, dtype=np.float64) / c
        w = np.where(np.isfinite(rel) & (rel > 0), 1.0 / np.maximum(rel, 1e-12) ** 2, 1.0)
        w = w / w.max()
    design = np.column_stack([np.ones_like(x), x]) * np.sqrt(w)[:, None]
    coef, *_ = np.linalg.lstsq(design, y * np.sqrt(w), rcond=None)
    dof = x.size - 2
    if dof > 0:
        resid = (y - coef[0] - coef[1] * x) * np.sqrt(w)
        cov = np.linalg.inv(design.T @ design) * float(resid @ resid) / dof
        slope_se = math.sqrt(max(cov[1, 1], 0.0))
    else:
        slope_se = math.nan
    return float(coef[1] / 2.0), slope_se / 2.0, ref, float(np.exp(coef[0]))


def characterize_load_sweep(load: Sequence[float], slip: Sequence[ArrayLike],
                            force: Sequence[ArrayLike], *, kb: float | None = None,
                            reference_load: float | None = None,
                            **options: Any) -> LoadSweepCharacteristics:
    """Characterise one curve per load and fit the a(F_z) law (module docstring).

    Args:
        load: vertical load of each curve [N], shape (n_loads,).
        slip: slip of each curve (rad for a slip angle, - for a slip ratio), each (n_i,).
        force: force of each curve [N], each (n_i,).
        kb: bristle stiffness per unit length [N/m^2] for a_ref (None: not given).
        reference_load: F_ref [N] (default: the geometric mean of the loads).
        options: passed to :func:`~treadsim.analysis.characteristics.characterize`
            (``stiffness_fit``, ``slip_kind``, ``sliding_tolerance`` ...).

    Raises:
        ValueError: as :func:`characterize` for a curve, or :func:`fit_stiffness_law`.
    """
    if not (len(load) == len(slip) == len(force)):
        raise ValueError(f"one slip and force array per load (got {len(load)} loads, "
                         f"{len(slip)} slips, {len(force)} forces)")
    if kb is not None and not (math.isfinite(kb) and kb > 0):
        raise ValueError(f"kb must be > 0 N/m^2 (got {kb!r})")
    order = np.argsort(np.asarray(load, dtype=np.float64), kind="stable")
    loads = np.asarray(load, dtype=np.float64)[order]
    per_load = tuple(characterize(slip[i], force[i], **options) for i in order)
    c = np.array([abs(ch.stiffness) for ch in per_load])
    se = np.array([ch.stiffness_stderr for ch in per_load])
    n, n_se, ref, c_ref = fit_stiffness_law(loads, c, se, reference_load)
    a_ref = math.sqrt(c_ref / (2.0 * kb)) if kb is not None else None
    return LoadSweepCharacteristics(load=loads, per_load=per_load, exponent=n,
                                    exponent_stderr=n_se, reference_load=ref,
                                    stiffness_reference=c_ref, kb=kb,
                                    half_length_reference=a_ref)
