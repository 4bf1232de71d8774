"""The trial scenarios of a fit: the base scenario and its tests matched to the curves, the
scenario built and solved for each trial set of values (:class:`Evaluator`), and the
fitted scenario file."""

from __future__ import annotations

import copy
import logging
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...errors import ScenarioError, TreadsimError
from ...scenario_schema import Scenario
from ...solve import load_scenario, loads_scenario, solve
from ..measured import MeasuredCurve
from ..slip import FORCE_OF
from .parameters import ParameterSpec, set_key
from .results import Derived, FittedParameter, short
from .toml_writer import dumps_toml

__all__ = ["base_scenario", "check_machine", "match_test", "curve_test", "Rejected",
           "Evaluator", "fitted_text"]

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]


def base_scenario(scenario: Scenario | str | Path) -> tuple[Scenario, dict[str, Any]]:
    """The base scenario (loaded if a file) and its TOML data, a pressure map's path made
    absolute (the trial scenarios are read from text)."""
    base = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    try:
        data = tomllib.loads(base.source_text)
    except tomllib.TOMLDecodeError as exc:   # pragma: no cover - it validated
        raise ScenarioError(f"is not valid TOML: {exc}", file=base.source_path) from None
    pressure = data.get("contact", {}).get("pressure")
    if isinstance(pressure, dict) and "map" in pressure and base.source_path:
        p = Path(pressure["map"])
        if not p.is_absolute():
            pressure["map"] = str((Path(base.source_path).parent / p).resolve())
    return base, data


def check_machine(base: Scenario, curve: MeasuredCurve) -> str:
    """Refuse a curve measured on another machine than the scenario's ``machine.kind``.

    Returns a warning when the sidecar's ``machine`` is a spelling treadsim does not know
    (then it cannot be checked), else ``""``.

    Raises:
        ScenarioError: the sidecar's machine maps to another kind (e.g. ``"tire"`` data
            and a ``kind = "lat100"`` scenario).
    """
    want = base.machine.kind
    have = curve.machine_kind
    if have is None:
        return (f"{curve.sidecar.name}: machine {curve.machine!r} is not a known machine "
                f"('LAT100' or 'tire', see treadsim.analysis.measured); not checked against "
                f"the scenario's machine.kind {want!r}")
    if have != want:
        where = base.source_path or "the scenario"
        raise ScenarioError(f"= {curve.machine!r} (machine.kind {have!r}) but the scenario "
                            f"{where} has machine.kind {want!r}: fit {curve.source.name} "
                            f"with a {have!r} scenario", file=str(curve.sidecar),
                            key="machine")
    return ""


def match_test(base: Scenario, data: dict[str, Any], names: list[str],
               curve: MeasuredCurve) -> int:
    """Index of the test among ``names`` that sweeps the curve's slip kind.

    Raises:
        ScenarioError: a name is not a test of ``base``; no test, or more than one, sweeps
            the curve's slip.
    """
    index = {t.name: i for i, t in enumerate(base.test)}
    for n in names:
        if n not in index:
            known = ", ".join(repr(t.name) for t in base.test)
            raise ScenarioError(f"has no test {n!r} (tests: {known})",
                                file=base.source_path or None)
    kind = curve.slip_kind
    if len(names) == 1:
        swept = base.test[index[names[0]]].swept()
        if kind not in swept:
            raise ScenarioError(f"test {names[0]!r} sweeps {', '.join(swept) or 'nothing'} "
                                f"but {curve.source.name} is a {kind} curve: name a test "
                                f"that sweeps {kind}", file=base.source_path or None)
        return index[names[0]]
    fits = [n for n in names if kind in base.test[index[n]].swept()]
    if len(fits) != 1:
        raise ScenarioError(f"{curve.source}: {len(fits)} of the tests {', '.join(names)} "
                            f"sweep {kind}; name exactly one test per slip kind")
    return index[fits[0]]


class Rejected(TreadsimError):
    """The scenario refuses a trial set of values."""


class Evaluator:
    """Builds and solves the trial scenario for normalised parameters x.

    The trial scenario is the base data with solver ``method``, one test per curve
    (:func:`curve_test` of its matched test) and, if given, the ``grid``. Counters:
    ``evaluations`` (solver runs), ``rejected`` (trials the scenario refused, counted by
    the caller); ``note`` is a warning for the fit result (or ``""``).

    The curves' slip sweeps (hundreds of values, each a quantity to parse) are read
    once, with the first trial scenario (:meth:`scenario_from_text`, the whole text);
    later trials parse a text whose sweeps are only their ends (so that every range
    check still sees them) and take the sweeps read the first time. The scenario is the
    same, value for value (a 500-row curve took 0.25 s per trial to parse).
    """

    def __init__(self, base: Scenario, data: dict[str, Any], curves: list[MeasuredCurve],
                 matched: list[int], specs: list[ParameterSpec], method: str,
                 grid: tuple[int, int] | None, threads: int | None) -> None:
        self.base = base
        self.specs = specs
        self.method = method
        self.threads = threads
        self.curves = curves
        self.evaluations = 0
        self.rejected = 0
        self.note = ""
        template = copy.deepcopy(data)
        template.setdefault("scenario", {})["solver"] = method
        template["test"] = [curve_test(data["test"][t], c, i)
                            for i, (c, t) in enumerate(zip(curves, matched, strict=True))]
        if grid is not None:
            nx, ny = grid
            template["grid"] = {**template.get("grid", {}), "nx": int(nx), "ny": int(ny)}
        self.template = template
        self.kinds = [c.slip_kind for c in curves]
        self._ends = copy.deepcopy(template)     # the template, each sweep only its ends
        for t, c in zip(self._ends["test"], curves, strict=True):
            t[c.slip_kind] = _ends_of(c.slip, "rad" if c.slip_kind == "slip_angle" else None)
        self._sweeps: list[tuple[float, ...]] | None = None   # read by the first trial
        if method == "closed-form" and data.get("machine", {}).get("kind") == "lat100":
            self.note = ("the closed form uses the slip at the contact centre on the LAT100 "
                         "(disk curvature ignored)")

    def scenario_at(self, x: FloatArray) -> Scenario:
        """The trial scenario at ``x``, shape (p,); :class:`Rejected` if it does not
        validate. The first one is read whole; later ones take its slip sweeps."""
        if self._sweeps is None:
            scenario = self.scenario_from_text(x)
            self._sweeps = [getattr(t, k) for t, k in zip(scenario.test, self.kinds,
                                                           strict=True)]
            return scenario
        scenario = self._validated(self._ends, x)
        tests = [t.model_copy(update={k: sweep}) for t, k, sweep in
                 zip(scenario.test, self.kinds, self._sweeps, strict=True)]
        return scenario.model_copy(update={"test": tests})

    def scenario_from_text(self, x: FloatArray) -> Scenario:
        """The trial scenario at ``x`` read from its whole text (every sweep parsed)."""
        return self._validated(self.template, x)

    def _validated(self, template: dict[str, Any], x: FloatArray) -> Scenario:
        """``template`` with the values at ``x`` written in, read as scenario text."""
        d = copy.deepcopy(template)
        for s, xi in zip(self.specs, x, strict=True):
            set_key(d, s.path, s.text(s.value(float(xi))))
        text = dumps_toml(d)
        try:
            return loads_scenario(text, source=self.base.source_path or "<fit>")
        except ScenarioError as err:
            trial = ", ".join(f"{s.name} = {short(s.value(float(xi)))} {s.unit}".rstrip()
                              for s, xi in zip(self.specs, x, strict=True))
            raise Rejected(f"trial values rejected by the scenario ({trial}): "
                           f"{err.what}") from None

    def model(self, x: FloatArray) -> FloatArray:
        """The model forces [N] of every curve at ``x``, concatenated, shape (n,)."""
        self.evaluations += 1
        scenario = self.scenario_at(x)
        # quiet: a warning of the method would repeat at every evaluation; the fit reports
        # what applies to it in FitResult.warnings (``note``)
        result = solve(scenario, threads=self.threads, quiet=True)
        if not result.success:
            raise TreadsimError(f"model evaluation failed ({self.method}): {result.message}")
        out = [getattr(t, FORCE_OF[k]) for t, k in zip(result.tests, self.kinds, strict=True)]
        return np.concatenate(out).astype(np.float64)


def curve_test(test: dict[str, Any], curve: MeasuredCurve, i: int) -> dict[str, Any]:
    """A copy of ``test`` sweeping the curve's slip points at its load and speed."""
    t = copy.deepcopy(test)
    name = test.get("name", "test")
    if t.get("kind", "steady") != "steady":
        raise ScenarioError(f"test {name!r} is {t.get('kind')!r}; fit curves need a steady "
                            "test")
    t["name"] = f"fit{i}-{name}"
    t["fields"] = False
    t["load"] = f"{curve.load!r} N"
    t["speed"] = f"{curve.speed!r} m/s"
    kind = curve.slip_kind
    other = "slip_ratio" if kind == "slip_angle" else "slip_angle"
    if _n_values(t.get(other)) > 1:
        log.info("test %r: %s set to 0 for the pure-slip curve %s", name, other, curve.source)
        t[other] = 0.0 if other == "slip_ratio" else "0 deg"
    if _n_values(t.get("camber")) > 1:
        raise ScenarioError(f"test {name!r} sweeps camber; a fit curve needs one camber")
    t[kind] = _sweep_of(curve.slip, "rad" if kind == "slip_angle" else None)
    return t


def _sweep_of(values: FloatArray, unit: str | None) -> Any:
    """A ``{start, stop, num}`` table for evenly spaced values, else a list."""
    v = np.asarray(values, dtype=np.float64)

    def q(x: float) -> Any:
        return f"{float(x)!r} {unit}" if unit else float(x)

    if v.size >= 3:
        even = np.linspace(v[0], v[-1], v.size)
        if np.allclose(even, v, rtol=0.0, atol=1e-12 * max(1.0, float(np.abs(v).max()))):
            return {"start": q(v[0]), "stop": q(v[-1]), "num": int(v.size)}
    return [q(x) for x in v]


def _ends_of(values: FloatArray, unit: str | None) -> Any:
    """The smallest and largest of ``values`` as a sweep list (one value if equal), as
    :func:`_sweep_of` writes them: what a range check of the whole sweep looks at."""
    v = np.asarray(values, dtype=np.float64)
    ends = [float(v.min()), float(v.max())] if v.min() != v.max() else [float(v[0])]
    return [f"{x!r} {unit}" if unit else x for x in ends]


def _n_values(v: Any) -> int:
    """How many values a test input has (a list, a sweep table, one value or none)."""
    if isinstance(v, list):
        return len(v)
    if isinstance(v, dict):
        return int(v.get("num", 1))
    return 0 if v is None else 1


def fitted_text(base: Scenario, data: dict[str, Any], specs: list[ParameterSpec],
                x: FloatArray, method: str, fitted: list[FittedParameter],
                derived: tuple[Derived, ...]) -> str:
    """The fitted scenario file: the base data with the values at ``x`` written in (6
    significant digits), solver ``method`` (the base's if the fitted file does not validate
    with it), name ``<base name>-fitted`` and a header comment of the fit."""
    d = copy.deepcopy(data)
    for s, xi in zip(specs, x, strict=True):
        set_key(d, s.path, s.text(s.value(float(xi)), digits=6))
    base_solver = d.setdefault("scenario", {}).get("solver", "bristle")
    d["scenario"]["solver"] = method
    # its own name, so `treadsim run` of the fitted file does not collide with the base
    # run's default output <name>.h5
    d["scenario"]["name"] = f"{base.scenario.name}-fitted"
    head = [f"# fitted by treadsim fit ({method}) from {base.source_path or 'a scenario'}",
            *(f"#   {p.name} = {p.text()}" for p in fitted),
            *(f"#   {q.text()}" for q in derived)]
    text = "\n".join(head) + "\n" + dumps_toml(d)
    try:
        loads_scenario(text, source="<fitted scenario>")
    except ScenarioError as err:
        if base_solver == method:
            raise
        log.warning("the fitted scenario does not validate with solver %r (%s); keeping "
                    "solver %r", method, err.what, base_solver)
        d["scenario"]["solver"] = base_solver
        text = "\n".join(head) + "\n" + dumps_toml(d)
    return text
