"""Maps and profiles of the contact patch of one point (seed Figs. 8 and 25).

:func:`patch_figure` maps the deflection magnitude with the stick cells hatched,
:func:`profile_figure` draws the deflections along one row with the friction bound,
:func:`slip_speed_figure` maps a sliding speed (of the bristle tips, from
:func:`tip_sliding_velocity`, or the slip of the bases) with arrows and a key; a patch of a single
row (the closed form, uniform across the width) is drawn as a profile along x.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.figure import Figure
from matplotlib.patches import Patch, Rectangle
from numpy.typing import ArrayLike, NDArray

from treadsim.result import ContactFields

from .common import cell_edges, fitted_title, save_figure

__all__ = ["patch_figure", "row_patch_figure", "profile_figure", "slip_speed_figure",
           "plot_slip_speed_map", "stick_cells", "tip_sliding_velocity"]

def _map_figure(x: NDArray[np.float64], y: NDArray[np.float64],
                min_width: float = 0.0) -> Figure:
    """A figure sized for an equal-aspect map over the spans of x and y [any unit], at
    least ``min_width`` [in] wide (room for a long title)."""
    xs, ys = max(float(np.ptp(x)), 1e-12), max(float(np.ptp(y)), 1e-12)
    scale = min(6.0 / xs, 4.5 / ys)
    size = (max(xs * scale + 2.4, 1.5 + 2.4, min_width), max(ys * scale, 1.0) + 1.8)
    return Figure(figsize=size, layout="constrained")



def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """``(start, stop)`` index pairs of the runs of True in the 1-D ``mask``."""
    steps = np.diff(np.concatenate([[0], np.asarray(mask, dtype=np.int8), [0]]))
    return list(zip(np.flatnonzero(steps == 1).tolist(), np.flatnonzero(steps == -1).tolist(),
                    strict=True))


def stick_cells(xe: NDArray[np.float64], ye: NDArray[np.float64],
                stick: NDArray[np.bool_]) -> tuple[PatchCollection, LineCollection]:
    """Hatching and outline of the stick cells of a map with cell edges ``xe``, ``ye``.

    ``stick`` is (n_y, n_x). The hatching is one rectangle per run of stick cells along a
    row, from cell edge to cell edge (the edges of the colour map, so it reaches the
    patch boundary); the outline is the cell edges between stick and other cells.
    """
    rects = [Rectangle((xe[i0], ye[j]), xe[i1] - xe[i0], ye[j + 1] - ye[j])
             for j in range(stick.shape[0]) for i0, i1 in _runs(stick[j])]
    hatch = PatchCollection(rects, facecolor="none", edgecolor="white", hatch="///",
                            linewidth=0.0, label="stick (adhesion)")
    jj, ii = np.nonzero(stick[:, 1:] != stick[:, :-1])         # between columns i, i + 1
    segments = [((xe[i + 1], ye[j]), (xe[i + 1], ye[j + 1])) for j, i in zip(jj, ii, strict=True)]
    jj, ii = np.nonzero(stick[1:, :] != stick[:-1, :])         # between rows j, j + 1
    segments += [((xe[i], ye[j + 1]), (xe[i + 1], ye[j + 1])) for j, i in zip(jj, ii, strict=True)]
    return hatch, LineCollection(segments, colors="white", linewidths=1.0)


def patch_figure(fields: ContactFields, index: int = -1, title: str = "") -> Figure:
    """Map of the deflection magnitude sqrt(ex^2 + ey^2) [mm] of point ``index``.

    x [mm] horizontal with the leading edge (+a) on the right, y [mm] vertical; cells
    without pressure are blank, stick cells hatched and outlined in white, cell by cell
    on the edges of the colour map. A single row (the closed form, uniform across the
    width) gives :func:`row_patch_figure` instead.
    """
    if np.asarray(fields.y[index]).size == 1:
        return row_patch_figure(fields, index, title)
    x, y = np.asarray(fields.x[index]) * 1e3, np.asarray(fields.y[index]) * 1e3
    mag = np.hypot(fields.ex[index], fields.ey[index]) * 1e3
    contact = np.asarray(fields.qz[index]) > 0
    stick = np.asarray(fields.stick[index], dtype=bool) & (contact if contact.any() else True)
    data = np.ma.masked_where(~contact, mag) if contact.any() else np.ma.asarray(mag)
    width = float(np.ptp(x)) / 10 if x.size > 1 else 1.0   # of a single cell [mm]
    xe, ye = cell_edges(x, width), cell_edges(y, width)
    fig = _map_figure(xe, ye)
    ax = fig.subplots()
    mesh = ax.pcolormesh(xe, ye, data, cmap="viridis", shading="flat")
    fig.colorbar(mesh, ax=ax, label="deflection $|e|$ [mm]")
    if stick.any():
        hatch, outline = stick_cells(xe, ye, stick)
        ax.add_collection(hatch, autolim=False)
        ax.add_collection(outline, autolim=False)
        fig.legend(handles=[Patch(facecolor="0.4", edgecolor="white", hatch="///",
                                  label="stick (adhesion)")],
                   loc="outside lower center", fontsize="small")
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]  (rolling direction, leading edge +a on the right)")
    ax.set_ylabel("y [mm]")
    fig.suptitle(fitted_title(title or "contact patch", fig))   # centred on the figure
    return fig


def row_patch_figure(fields: ContactFields, index: int = -1, title: str = "") -> Figure:
    """Deflection magnitude |e| [mm] along x [mm] of a single-row patch (the closed form).

    The row stands for the whole width (the closed form is uniform across it), so the
    patch is drawn as a profile: |e| against x with the stick cells shaded (from cell
    edge to cell edge) and the friction bound mu q_z / k dotted.
    """
    x = np.asarray(fields.x[index]) * 1e3
    mag = np.hypot(fields.ex[index, 0], fields.ey[index, 0]) * 1e3
    stick = np.asarray(fields.stick[index, 0], dtype=bool)
    limit = np.asarray(fields.limit[index, 0], dtype=np.float64) * 1e3
    edges = cell_edges(x, float(np.ptp(x)) / 10 if x.size > 1 else 1.0)
    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    ax = fig.subplots()
    for k, (i0, i1) in enumerate(_runs(stick)):
        ax.axvspan(edges[i0], edges[i1], color="C2", alpha=0.15, lw=0,
                   label="_nolegend_" if k else "stick (adhesion)")
    ax.plot(x, limit, ":", color="C3", lw=1.5, label=r"friction limit $\mu q_z/k$")
    ax.plot(x, mag, "-", color="C0", lw=2.0, label="deflection $|e|$")
    ax.set_xlim(edges[0], edges[-1])
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("x [mm]  (rolling direction, leading edge +a on the right)")
    ax.set_ylabel("deflection $|e|$ [mm]")
    ax.grid(True, alpha=0.4)
    ax.legend(loc="best", fontsize="small")
    note = "contact patch: one row, the same across the width"
    ax.set_title(f"{title}\n{note}" if title else note)
    return fig


def profile_figure(fields: ContactFields, index: int = -1, row: int | None = None,
                   limit: ArrayLike | None = None, title: str = "") -> Figure:
    """Deflections ey, ex and |e| [mm] along x [mm] of one row (default ``n_y // 2``).

    ``limit`` (n_x,) [m] is the friction bound of |e|, mu q_z / k, drawn as +- limit
    when given. Stick cells of the row are shaded.
    """
    x = np.asarray(fields.x[index]) * 1e3
    y = np.asarray(fields.y[index])
    j = y.shape[0] // 2 if row is None else row
    ex, ey = fields.ex[index, j] * 1e3, fields.ey[index, j] * 1e3
    stick = np.asarray(fields.stick[index, j], dtype=bool)
    fig = Figure(figsize=(7.0, 4.5), layout="constrained")
    ax = fig.subplots()
    edges = cell_edges(x, 1.0)
    labelled = False
    runs = np.diff(np.concatenate([[0], stick.astype(np.int8), [0]]))
    for start, stop in zip(np.flatnonzero(runs == 1), np.flatnonzero(runs == -1), strict=True):
        ax.axvspan(edges[start], edges[stop], color="C2", alpha=0.15, lw=0,
                   label="_nolegend_" if labelled else "stick (adhesion)")
        labelled = True
    ax.plot(x, np.hypot(ex, ey), "-", color="0.6", lw=3.0, alpha=0.6, label="$|e|$")
    ax.plot(x, ey, "-", color="C0", label="$e_y$")
    ax.plot(x, ex, "-", color="C1", label="$e_x$")
    if limit is not None:
        lim = np.asarray(limit, dtype=np.float64) * 1e3
        if lim.shape != x.shape:
            raise ValueError(f"limit has shape {lim.shape}, expected {x.shape}")
        ax.plot(x, lim, ":", color="C3", lw=1.5, label=r"friction limit $\pm\mu q_z/k$")
        ax.plot(x, -lim, ":", color="C3", lw=1.5, label="_nolegend_")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("x [mm]  (leading edge +a on the right)")
    ax.set_ylabel("deflection [mm]")
    ax.grid(True, alpha=0.4)
    ax.legend(loc="best", fontsize="small")
    row_text = f"deflection profile of row {j} (y = {y[j] * 1e3:g} mm)"
    ax.set_title(f"{title}\n{row_text}" if title else row_text)
    return fig


def tip_sliding_velocity(fields: ContactFields, index: int, mu: float
                         ) -> NDArray[np.float64] | None:
    """The sliding velocity of the bristle tips on the road [m/s] of point ``index``,
    shape (n_y, n_x, 2), for a constant friction coefficient ``mu`` (Coulomb).

    Its magnitude is ``p / (mu q_z)`` from the frictional power density ``p = mu q_z v``
    the solver stores (0 where a bristle sticks or is unloaded); its direction is that of
    the friction force's reaction, ``-e / |e|`` (a sliding bristle's elastic force
    balances friction, so its tip slides along minus its deflection). None when the
    fields hold no power density.
    """
    power = getattr(fields, "frictional_power_density", None)
    if power is None or not mu > 0:
        return None
    p = np.nan_to_num(np.asarray(power[index], dtype=np.float64), nan=0.0)
    qz = np.asarray(fields.qz[index], dtype=np.float64)
    speed = np.where(qz > 0, p / (mu * np.where(qz > 0, qz, 1.0)), 0.0)
    e = np.stack([fields.ex[index], fields.ey[index]], axis=-1)
    norm = np.hypot(e[..., 0], e[..., 1])
    unit = -e / np.where(norm > 0, norm, 1.0)[..., None]
    return speed[..., None] * unit


def _nice(value: float) -> float:
    """``value`` rounded down to 1, 2 or 5 times a power of ten (> 0)."""
    exp = np.floor(np.log10(value))
    for m in (5.0, 2.0, 1.0):
        if m * 10**exp <= value:
            return float(m * 10**exp)
    return float(10**exp)


def slip_speed_figure(x: ArrayLike, y: ArrayLike, vs: ArrayLike, title: str = "",
                      contact: ArrayLike | None = None,
                      label: str = "slip speed $|v_s|$") -> Figure:
    """Map of a sliding speed |v| [km/h] over the patch, arrows giving its direction and
    size, with a key arrow of a round speed.

    ``x`` (n_x,), ``y`` (n_y,) cell centres [m]; ``vs`` (n_y, n_x, 2) velocity [m/s] (the
    bristle bases' slip, or the tips' sliding from :func:`tip_sliding_velocity`).
    ``contact`` (n_y, n_x) bool masks the map and the arrows to the loaded cells (an
    elliptic patch is drawn as the ellipse); ``label`` names the quantity.
    """
    xm, ym = np.asarray(x, dtype=np.float64) * 1e3, np.asarray(y, dtype=np.float64) * 1e3
    v = np.asarray(vs, dtype=np.float64)
    if v.shape != (ym.size, xm.size, 2):
        raise ValueError(f"vs has shape {v.shape}, expected {(ym.size, xm.size, 2)}")
    inside = (np.ones(v.shape[:2], dtype=bool) if contact is None
              else np.asarray(contact, dtype=bool))
    if inside.shape != v.shape[:2]:
        raise ValueError(f"contact has shape {inside.shape}, expected {v.shape[:2]}")
    speed = np.hypot(v[..., 0], v[..., 1])
    if ym.size == 1:
        return _slip_speed_profile(xm, v[0], speed[0], title)
    width = float(np.ptp(xm)) / 10 if xm.size > 1 else 1.0   # of a single cell [mm]
    xe, ye = cell_edges(xm, width), cell_edges(ym, width)
    fig = _map_figure(xe, ye)
    ax = fig.subplots()
    shown = np.ma.masked_where(~inside, speed * 3.6)
    mesh = ax.pcolormesh(xe, ye, shown, cmap="magma", shading="flat")
    fig.colorbar(mesh, ax=ax, label=f"{label} [km/h]")
    sx, sy = -(-xm.size // 15), -(-ym.size // 15)       # at most 15 arrows a side
    step = [np.ptp(c) / max(c.size - 1, 1) * k for c, k in ((xm, sx), (ym, sy)) if c.size > 1]
    length = 0.8 * min(step) if step else 1.0             # longest arrow [mm]
    vmax = float(np.max(np.where(inside, speed, 0.0)))
    if vmax > 0:
        sub = (slice(None, None, sy), slice(None, None, sx))
        still = (~inside | (speed == 0.0))[sub]            # no arrow: a dot would do
        u = np.ma.masked_where(still, np.where(inside, v[..., 0], 0.0)[sub])
        w = np.ma.masked_where(still, np.where(inside, v[..., 1], 0.0)[sub])
        # an arrow of vmax is `length` mm long: scale in (m/s) per mm
        q = ax.quiver(xm[::sx], ym[::sy], u, w, color="cyan", pivot="mid", angles="xy",
                      scale_units="xy", scale=vmax / length, width=0.004)
        key = _nice(vmax * 3.6)
        ax.quiverkey(q, 0.97, 0.03, key / 3.6, f"arrow: {key:g} km/h", labelpos="W",
                     coordinates="figure", color="k", fontproperties={"size": "small"})
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(title or label, fontsize="small")
    return fig


def _slip_speed_profile(xm: NDArray[np.float64], v: NDArray[np.float64],
                        speed: NDArray[np.float64], title: str) -> Figure:
    """One row (the same across the width): slip speed [km/h] and its direction
    ``atan2(v_y, v_x)`` [deg] along x [mm]; ``v`` (n_x, 2) [m/s], ``speed`` (n_x,)."""
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    ax_s, ax_d = fig.subplots(2, 1, sharex=True)
    ax_s.plot(xm, speed * 3.6, "-o", ms=3, color="C3")
    ax_s.set_ylabel("slip speed $|v_s|$ [km/h]")
    ax_s.set_ylim(bottom=0.0)
    moving = speed > 0
    ax_d.plot(xm[moving], np.degrees(np.arctan2(v[moving, 1], v[moving, 0])), "-o", ms=3,
              color="C0")
    ax_d.set_ylabel("direction of $v_s$ [deg]")
    ax_d.set_xlabel("x [mm]  (rolling direction, leading edge +a on the right)")
    for ax in (ax_s, ax_d):
        ax.grid(True, alpha=0.4)
    fig.suptitle(f"{title or 'slip speed'}\none row, the same across the width")
    return fig



def plot_slip_speed_map(x: ArrayLike, y: ArrayLike, vs: ArrayLike, path: Path | str,
                        title: str = "", contact: ArrayLike | None = None,
                        label: str = "slip speed $|v_s|$") -> Path:
    """Write :func:`slip_speed_figure` to the PNG ``path`` (parents created); returns it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return save_figure(slip_speed_figure(x, y, vs, title, contact, label), path)


