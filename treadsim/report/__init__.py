"""The engineer's report: from a measured LAT100 curve to a fitted scenario, a road
prediction and a self-contained HTML page.

* :mod:`.pipeline`: the inputs checked, the closed-form and bristle fits, the road
  prediction (:func:`check_inputs`, :func:`run_pipeline`);
* :mod:`.figures`: the figures (PNG bytes);
* :mod:`.html`: the page (plain string templates, figures embedded as base64 PNG);
* :mod:`.pdf`: printing it with headless Chromium.

:func:`build_page` is the pipeline's result as the page's text. The command is
``treadsim report`` (:mod:`treadsim.cli_report`).
"""

from __future__ import annotations

from .pipeline import ReportData, ReportInputs, RoadSweep, check_inputs, run_pipeline

__all__ = ["ReportInputs", "ReportData", "RoadSweep", "check_inputs", "run_pipeline",
           "build_page"]


def build_page(report: ReportData) -> str:
    """The HTML page of a finished pipeline (figures rendered and embedded)."""
    from .figures import fit_comparison_figure, png_bytes, road_figure
    from .html import render_page

    assert report.bristle is not None
    figures = [("Fit: data, closed form (start) and bristle solver, residuals",
                png_bytes(fit_comparison_figure(report.closed_form, report.bristle)))]
    if report.sweeps:
        figures.append((f"Road prediction: {report.inputs.road.name} with the fitted compound",
                        png_bytes(road_figure(report.sweeps, report.inputs.road.stem))))
    return render_page(report, figures)
