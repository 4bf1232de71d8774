"""The report as one self-contained HTML page (plain string templates, no Jinja2).

Figures are embedded as base64 PNG (``data:`` URLs), the style sheet and a small script
inline: the page needs no other file and no network. The script sets
``data-figures="N loaded"`` on ``<body>`` (and the text of ``#figures-status``) when every
``<img>`` is complete with a natural width > 0, else ``"missing"``: a headless browser's
``--dump-dom`` shows whether every figure loaded.
"""

from __future__ import annotations

import base64
import html
import platform
from collections.abc import Sequence
from datetime import UTC, datetime

import numpy as np

from ..analysis.fit import FitResult
from .pipeline import ReportData, RoadSweep

__all__ = ["render_page", "versions", "table"]

_STYLE = """
body { font-family: sans-serif; margin: 2em auto; padding: 0 1.5em; max-width: 70em; color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #aaa; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.6em 0; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.6em; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
pre { background: #f4f4f4; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
img { max-width: 100%; } .warn { color: #a40; } .muted { color: #666; }
"""

_SCRIPT = """
function treadsimFiguresCheck() {
  var imgs = document.images, ok = imgs.length > 0;
  for (var i = 0; i < imgs.length; i++) {
    if (!(imgs[i].complete && imgs[i].naturalWidth > 0)) { ok = false; }
  }
  var text = ok ? imgs.length + " loaded" : "missing";
  document.body.setAttribute("data-figures", text);
  document.getElementById("figures-status").textContent = "figures: " + text;
}
window.addEventListener("load", treadsimFiguresCheck);
"""


def versions() -> dict[str, str]:
    """Versions of treadsim, numpy, numba, scipy, matplotlib and Python."""
    import matplotlib
    import numba
    import scipy

    from .. import __version__

    return {"treadsim": __version__, "numpy": np.__version__, "numba": numba.__version__,
            "scipy": scipy.__version__, "matplotlib": matplotlib.__version__,
            "python": platform.python_version()}


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def table(header: Sequence[str], rows: Sequence[Sequence[object]], cls: str = "") -> str:
    """An HTML table; cells that are numbers (float, int) are right-aligned."""
    def cell(v: object) -> str:
        num = isinstance(v, (int, float)) and not isinstance(v, bool)
        return f'<td class="num">{_e(v)}</td>' if num else f"<td>{_e(v)}</td>"

    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(cell(v) for v in r) + "</tr>\n" for r in rows)
    c = f' class="{cls}"' if cls else ""
    return f"<table{c}><thead><tr>{head}</tr></thead><tbody>\n{body}</tbody></table>\n"


def _img(png: bytes, alt: str) -> str:
    data = base64.b64encode(png).decode("ascii")
    return f'<p><img alt="{_e(alt)}" src="data:image/png;base64,{data}"></p>\n'


def _fit_section(closed: FitResult | None, bristle: FitResult) -> str:
    rows = []
    for k, b in enumerate(bristle.params):
        c = closed.params[k].text() if closed is not None else "-"
        rows.append([b.name, c, b.text(), b.unit or "-"])
    for k, b in enumerate(bristle.derived):
        c = "-"
        if closed is not None and k < len(closed.derived):
            c = f"{closed.derived[k].value:.6g} +- {closed.derived[k].stderr:.2g}"
        rows.append([f"{b.name} at {b.load:g} N" if b.load is not None else b.name,
                     c, f"{b.value:.6g} +- {b.stderr:.2g}", b.unit])
    out = ['<table id="fitted-values"><thead><tr><th>value</th><th>closed form (start)</th>'
           '<th>bristle (fitted)</th><th>unit</th></tr></thead><tbody>']
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{_e(v)}</td>" for v in r) + "</tr>")
    out.append("</tbody></table>")
    quality = [[m.method, f"{m.residual_rms:.4g}", f"{m.residual_sd:.4g}", m.dof, m.nfev,
                "yes" if m.success else f"no ({m.message})"]
               for m in (closed, bristle) if m is not None]
    out.append(table(["fit", "residual RMS [N]", "s", "dof", "model evaluations",
                      "converged"], quality, "fit-quality"))
    names = list(bristle.names)
    corr = [[n, *(f"{v:+.3f}" for v in row)] for n, row in zip(names, bristle.correlation,
                                                                 strict=True)]
    out.append("<p>Correlation of the bristle fit's values:</p>")
    out.append(table(["", *names], corr, "correlation"))
    per_curve = [[c.curve.source.name, c.test, len(c.slip), f"{c.rms:.4g}"]
                 for c in bristle.curves]
    out.append(table(["curve", "test", "points", "bristle RMS [N]"], per_curve))
    warnings = [*(closed.warnings if closed is not None else ()), *bristle.warnings]
    if warnings:
        out.append("<ul>" + "".join(f'<li class="warn">{_e(w)}</li>' for w in warnings)
                   + "</ul>")
    return "\n".join(out)


def _truth_section(report: ReportData) -> str:
    rows = [[c.source.name, k, v] for c in report.curves for k, v in c.extra.items()]
    if not rows:
        return ""
    return ("<p>The sidecars' <code>[extra]</code> tables (for synthetic data: the true "
            "values):</p>\n" + table(["curve", "key", "value"], rows, "sidecar-extra"))


def _sweep_rows(sweeps: list[RoadSweep]) -> list[list[object]]:
    rows: list[list[object]] = []
    for s in sweeps:
        t = s.test
        x = np.asarray(getattr(t, s.slip_kind), dtype=float)
        force = np.asarray(t.fy if s.slip_kind == "slip_angle" else t.fx, dtype=float)
        i = int(np.argmax(np.abs(force)))
        order = np.argsort(np.abs(x))[:2]
        slope = float("nan")
        if x.size > 1 and x[order[0]] != x[order[1]]:
            slope = float((force[order[1]] - force[order[0]]) / (x[order[1]] - x[order[0]]))
        unit = "deg" if s.slip_kind == "slip_angle" else "-"
        f = 180.0 / np.pi if s.slip_kind == "slip_angle" else 1.0
        rows.append([t.name, s.slip_kind, f"{x.min() * f:.4g} .. {x.max() * f:.4g} {unit}",
                     x.size, f"{force[i]:.5g}", f"{x[i] * f:.4g} {unit}",
                     f"{slope:.5g}" if np.isfinite(slope) else "-"])
    return rows


def render_page(report: ReportData, figures: Sequence[tuple[str, bytes]],
                generated: datetime | None = None) -> str:
    """The whole page: inputs, fit, figures, road prediction, scenario files, versions.

    ``figures`` are (caption, PNG bytes) pairs, embedded in order.
    """
    assert report.bristle is not None
    i = report.inputs
    when = (generated or datetime.now(UTC)).strftime("%Y-%m-%d %H:%M UTC")
    compounds = sorted({c.compound for c in report.curves})
    title = f"treadsim report: compound {', '.join(compounds)}"
    parts = [f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
             f"<title>{_e(title)}</title><style>{_STYLE}</style></head>\n<body>",
             f"<h1>{_e(title)}</h1>",
             f'<p class="muted">generated {_e(when)} by <code>treadsim report</code>; '
             f'<span id="figures-status">figures: not checked</span></p>',
             "<h2>Inputs</h2>",
             table(["input", "file"], [["base scenario", str(i.scenario)],
                                       ["road scenario", str(i.road)],
                                       *(["measured curve", str(p)] for p in i.data)]),
             table(["curve", "compound", "machine", "load [N]", "speed [km/h]", "points",
                    "slip"],
                   [[c.source.name, c.compound, c.machine, c.load, f"{c.speed * 3.6:.4g}",
                     len(c), c.slip_kind] for c in report.curves], "curves"),
             "<h2>Fit</h2>",
             f"<p>Fitted: <code>{_e(', '.join(i.params))}</code>. The closed form (slip at "
             "the contact centre, no path curvature) gives the start values; the bristle "
             f"solver on the {_e(report.base.machine.kind)} kinematics of the base "
             "scenario gives the fitted values. Uncertainties are standard uncertainties "
             "(linearised, scaled by the observed scatter).</p>",
             "".join(f'<p class="warn">{_e(n)}</p>' for n in report.notes),
             _fit_section(report.closed_form, report.bristle),
             _truth_section(report)]
    for caption, png in figures[:1]:
        parts += [f"<h3>{_e(caption)}</h3>", _img(png, caption)]
    parts += ["<h2>Road prediction</h2>",
              f"<p>The road scenario <code>{_e(i.road)}</code> with the fitted compound "
              "values written in (" + _e(", ".join(f"{k} = {v}" for k, v in
                                                  report.carried.items()) or "none")
              + "), solved with its own solver and grid.</p>",
              table(["test", "swept", "range", "points", "peak force [N]", "at",
                     "slope at zero slip [N per rad or -]"], _sweep_rows(report.sweeps),
                    "road-sweeps")]
    for caption, png in figures[1:]:
        parts += [f"<h3>{_e(caption)}</h3>", _img(png, caption)]
    parts += ["<h2>Scenario files</h2>",
              f"<h3>Base: {_e(i.scenario)}</h3><pre>{_e(report.base.source_text)}</pre>",
              f"<h3>Fitted (bristle)</h3><pre id=\"fitted-scenario\">"
              f"{_e(report.bristle.scenario_text)}</pre>",
              f"<h3>Road: {_e(i.road)}</h3><pre>{_e(report.road.source_text)}</pre>",
              f"<h3>Road with the fitted compound</h3><pre>{_e(report.road_text)}</pre>",
              "<h2>Versions</h2>",
              table(["package", "version"], list(versions().items()), "versions"),
              f"<script>{_SCRIPT}</script>", "</body></html>\n"]
    return "\n".join(parts)
