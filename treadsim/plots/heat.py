"""Temperatures and abrasion of a steady test against its swept input (``[thermal]``,
``[wear]``): flash temperature (highest and mean over the loaded area) and the tread
surface temperature the bristles enter at, in degrees Celsius; the heat flows into the
rubber and into the counter-surface; abrasion per distance rolled in the LAT100's mg/km
(mm^3/km without a rubber density); and maps over the contact patch of the tip
temperature, the frictional power density and the wear rate (``fields = true``).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from treadsim.result import TestResult

from .common import DISPLAY, figure_title, place_legend, sweep_groups, swept_inputs

__all__ = ["heat_figure", "has_heat", "temperature_map_figure", "power_map_figure",
           "wear_map_figure", "patch_heat_figures"]

KELVIN_AT_0C = 273.15
MG_PER_KM_PER_KG_PER_M = 1e9
MM3_PER_KM_PER_M3_PER_M = 1e12


def has_heat(test: TestResult) -> bool:
    """True when the test carries temperatures or abrasion."""
    return test.flash_temperature_max is not None or test.abrasion_rate is not None


def _x(test: TestResult) -> tuple[np.ndarray, str, list[tuple[str, np.ndarray]]]:
    """The x values in display units (a transient's rolled distance in mm, else the last
    swept input), the axis label, and one ``(label, point indices in x order)`` per curve:
    one for a single sweep or a transient, one per value of the other inputs of a
    multi-input sweep (a speed x slip-angle programme: one curve per speed)."""
    if test.kind == "transient" and test.distance is not None:
        x = np.asarray(test.distance) * 1e3
        return x, "rolled distance [mm]", [("", np.arange(x.shape[0]))]
    swept = swept_inputs(test)
    factor, unit, label, _ = DISPLAY[swept[-1]]
    x = np.asarray(getattr(test, swept[-1])) * factor
    return x, label + ("" if unit == "-" else f" [{unit}]"), sweep_groups(test, swept)


def heat_figure(test: TestResult, scenario_name: str) -> Figure:
    """Temperatures, heat flows and abrasion of ``test`` (the panels it has data for)
    against its x input (:func:`_x`); with several curves, colour tells the curve (the
    values of the other swept inputs) and the line style the series."""
    x, xlabel, groups = _x(test)
    dot = "." if x.shape[0] <= 200 else None      # a transient's steps: lines only
    panels = []
    if test.flash_temperature_max is not None:
        panels += ["temperature", "heat"]
    if test.abrasion_rate is not None:
        panels.append("abrasion")
    fig = Figure(figsize=(7.0, 2.6 * len(panels) + 0.6), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, panel in zip(axes, panels, strict=True):
        series, ylabel = _panel_series(test, panel)
        for j, (_, idx) in enumerate(groups):
            for k, (values, label, style) in enumerate(series):
                colour = f"C{j % 10}" if len(groups) > 1 else (
                    "C3" if panel == "abrasion" else f"C{k}")
                ax.plot(x[idx], np.asarray(values)[idx], style, marker=dot, color=colour,
                        label=label if len(groups) == 1 else None)
        if len(groups) > 1:     # the curves by colour, the series by line style
            handles = [Line2D([], [], color=f"C{j % 10}", marker=dot, label=glabel)
                       for j, (glabel, _) in enumerate(groups)]
            if len(series) > 1:
                handles += [Line2D([], [], color="0.3", linestyle=style, label=label)
                            for _, label, style in series]
            ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                      fontsize="small")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        if len(groups) == 1:
            place_legend(ax)
    axes[-1].set_xlabel(xlabel)
    fig.suptitle(figure_title(scenario_name, test), fontsize="medium")
    return fig


def _panel_series(test: TestResult, panel: str) -> tuple[list[tuple[np.ndarray, str, str]], str]:
    """The series of one panel of :func:`heat_figure` as ``(values in display units,
    label, line style)``, and the panel's y label."""
    if panel == "temperature":
        return [(np.asarray(test.flash_temperature_max) - KELVIN_AT_0C, "flash, highest", "-"),
                (np.asarray(test.flash_temperature_mean) - KELVIN_AT_0C,
                 "flash, mean over the patch", "--"),
                (np.asarray(test.bulk_temperature) - KELVIN_AT_0C, "tread surface at entry",
                 ":")], "temperature [°C]"
    if panel == "heat":
        return [(np.asarray(test.heat_to_rubber), "into the rubber", "-"),
                (np.asarray(test.heat_to_surface), "into the counter-surface", "--")], \
            "heat flow [W]"
    if test.abrasion_mass_rate is not None and np.isfinite(test.abrasion_mass_rate).any():
        y, unit = np.asarray(test.abrasion_mass_rate) * MG_PER_KM_PER_KG_PER_M, "mg/km"
    else:
        y, unit = np.asarray(test.abrasion_rate) * MM3_PER_KM_PER_M3_PER_M, "mm³/km"
    return [(y, "abrasion per distance rolled", "-")], f"abrasion [{unit}]"


def _patch_map(fields, values: np.ndarray, index: int, label: str, cmap: str,
               title: str) -> Figure:
    """A map of ``values`` (n_y, n_x) of point ``index`` over the patch: x [mm] with the
    leading edge (+a) on the right, y [mm] up; cells without pressure blank."""
    from .common import cell_edges

    x, y = np.asarray(fields.x[index]) * 1e3, np.asarray(fields.y[index]) * 1e3
    contact = np.asarray(fields.qz[index]) > 0
    fig = Figure(figsize=(7.0, 3.6), layout="constrained")
    ax = fig.subplots()
    mesh = ax.pcolormesh(cell_edges(x), cell_edges(y), np.where(contact, values, np.nan),
                         cmap=cmap, shading="flat")
    fig.colorbar(mesh, ax=ax, label=label)
    ax.set_xlabel("x [mm] (leading edge right)")
    ax.set_ylabel("y [mm]")
    ax.set_title(title, fontsize="medium")
    return fig


def temperature_map_figure(fields, index: int = -1, title: str = "") -> Figure:
    """Map of the bristle-tip temperature [degC] of point ``index`` over the patch (the
    rear of the patch is where the sliding bristles have heated longest)."""
    t = np.asarray(fields.temperature[index]) - KELVIN_AT_0C
    return _patch_map(fields, t, index, "tip temperature [°C]", "inferno", title)


def power_map_figure(fields, index: int = -1, title: str = "") -> Figure:
    """Map of the frictional power density mu q_z v [kW/m^2] of point ``index`` (0 where
    the bristles stick)."""
    p = np.asarray(fields.frictional_power_density[index]) * 1e-3
    return _patch_map(fields, p, index, "frictional power density [kW/m²]", "magma", title)


def wear_map_figure(fields, index: int = -1, title: str = "") -> Figure:
    """Map of the wear rate, the tread depth abraded per second [um/s] = [mm^3/(mm^2 s)]
    x 1e-3, of point ``index``."""
    w = np.asarray(fields.wear_rate[index]) * 1e6
    return _patch_map(fields, w, index, "wear rate [µm/s]", "viridis", title)


PATCH_MAPS = (("temperature", temperature_map_figure),
              ("frictional_power_density", power_map_figure),
              ("wear_rate", wear_map_figure))
"""Optional field -> its map figure; ``patch_heat_figures`` draws those present."""

MAP_SUFFIX = {"temperature": "temperature", "frictional_power_density": "power",
              "wear_rate": "wear"}
"""File name suffix of each map, ``<test>_<suffix>.png``."""


def patch_heat_figures(fields, index: int = -1, title: str = "") -> list[tuple[str, Figure]]:
    """(file suffix, figure) of each heat map the fields carry: the tip temperature
    (``[thermal]``), the frictional power density and the wear rate (``[wear]``)."""
    return [(MAP_SUFFIX[name], draw(fields, index, title)) for name, draw in PATCH_MAPS
            if getattr(fields, name, None) is not None]
