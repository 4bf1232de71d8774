"""Designs of experiments: which factor levels each run of a study takes.

* ``grid``: the full factorial of every factor's ``values`` (n_1 x n_2 x ... runs, the
  last factor varying fastest);
* ``list``: run i takes the i-th value of every factor (all factors equally long);
* ``sobol`` with ``sensitivity = true``: Saltelli's layout of N = ``samples`` (rounded up
  to a power of 2) base points, N (d + 2) runs, for the Sobol' indices of
  :mod:`treadsim.study.sensitivity` (no constraints then: they would break the layout);
* ``lhs`` / ``sobol``: ``samples`` space-filling points of the unit cube from
  :mod:`scipy.stats.qmc` (Latin hypercube; scrambled Sobol', ``samples`` rounded up to a
  power of 2 as its balance needs), seeded with ``seed``, mapped to each factor's
  ``bounds`` linearly or, with ``scale = "log"``, linearly in the logarithm
  (``x = low (high/low)^u``). A sampled value is written back in the unit of the low
  bound (``"6.8312 N/mm^2"``), so the scenario's unit rules check it as any other value.

Constraints (``study.constraints``) are conditions on the factors' values in SI units,
with each factor named by its key (``tread.kb``) or its name (``tread_kb``); a run whose
condition is false is dropped and counted (:attr:`Design.dropped`). The conditions are
parsed with :mod:`ast` and evaluated on numbers only: + - * / ** and comparisons,
``and``/``or``/``not``, ``abs``, ``min``, ``max``, ``sqrt``, ``log``, ``exp``; nothing is
handed to ``eval``.
"""

from __future__ import annotations

import ast
import itertools
import math
import operator
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from ..errors import ScenarioError, quoted
from ..units import parse_quantity
from .study_file import Factor, StudySpec

__all__ = ["Level", "Design", "design_runs", "si_value", "evaluate_condition"]


@dataclass(frozen=True)
class Level:
    """One factor's level in one run: ``value`` as written into the scenario, its
    ``label`` (dataset coordinate of a table factor), its ``si`` value (NaN for a
    table) and its ``index`` among the factor's values (-1 when sampled)."""

    value: Any
    label: str
    si: float
    index: int = -1


@dataclass(frozen=True)
class Design:
    """The runs of a study, one tuple of :class:`Level` (in factor order) per run.

    ``dropped`` runs were removed by the constraints; ``shape`` is the full-factorial
    shape (grid design only, before constraints), else None; ``saltelli_n`` the base
    sample count N of a Saltelli layout (runs ``A``, ``B``, ``AB_1``, ..., ``AB_d``, N
    each; :func:`treadsim.study.sensitivity.saltelli_rows`), else 0."""

    runs: tuple[tuple[Level, ...], ...]
    dropped: int
    shape: tuple[int, ...] | None
    saltelli_n: int = 0


def si_value(value: Any) -> float:
    """A level's value in SI base units (a bare number as it is; a table: NaN).

    Raises:
        ValueError: a string that is not a quantity (the caller adds file and key).
    """
    if isinstance(value, bool):
        return float(value)
    if isinstance(value, int | float):
        return float(value)
    if isinstance(value, str):
        q = parse_quantity(value).pint()
        return float(q.to_base_units().magnitude)
    return math.nan


def design_runs(spec: StudySpec) -> Design:
    """The runs of ``spec`` (constraints applied).

    Raises:
        ScenarioError: a bound or a value that is not a number or quantity, bounds out
            of order (or not positive on a log scale), or a constraint that cannot be
            evaluated.
    """
    _check_run_count(spec)
    shape = None
    if spec.design == "grid":
        per_factor = [_levels(spec, f) for f in spec.factors]
        shape = tuple(len(p) for p in per_factor)
        runs = [tuple(r) for r in itertools.product(*per_factor)]
    elif spec.design == "list":
        per_factor = [_levels(spec, f) for f in spec.factors]
        runs = [tuple(r) for r in zip(*per_factor, strict=True)]
    else:
        runs = _sampled(spec)
    kept = [r for r in runs if _allowed(spec, r)]
    n = len(runs) // (len(spec.factors) + 2) if spec.sensitivity else 0
    return Design(runs=tuple(kept), dropped=len(runs) - len(kept), shape=shape,
                  saltelli_n=n)


MAX_RUNS = 100_000
"""Most runs a study may have (before its constraints): at 0.1-1 s a run, hours to days on
a desktop; a design beyond it is refused before any run is built or checked."""


def run_count(spec: StudySpec) -> int:
    """The runs of ``spec``'s design before its constraints, counted without building them:
    the product of the level counts (``grid``), the levels (``list``), ``samples``
    (``lhs``), ``samples`` rounded up to a power of two (``sobol``), times (factors + 2)
    with ``sensitivity``."""
    if spec.design == "grid":
        return math.prod(len(f.values) for f in spec.factors)
    if spec.design == "list":
        return len(spec.factors[0].values) if spec.factors else 0
    if spec.design == "lhs":
        return spec.samples
    n = 2 ** max(0, math.ceil(math.log2(max(spec.samples, 1))))
    return n * (len(spec.factors) + 2) if spec.sensitivity else n


def _check_run_count(spec: StudySpec) -> None:
    n = run_count(spec)
    if n > MAX_RUNS:
        key = "study.design" if spec.design in ("grid", "list") else "study.samples"
        raise ScenarioError(f"makes {n:,} runs, more than the {MAX_RUNS:,} a study may have "
                            "(fewer levels or samples, or several studies)", file=spec.source,
                            key=key, line=spec.line_of(key.split(".", 1)[1]))


def _levels(spec: StudySpec, f: Factor) -> list[Level]:
    out = []
    for i, (v, label) in enumerate(zip(f.values, f.labels, strict=True)):
        try:
            si = si_value(v)
        except ValueError as exc:
            raise ScenarioError(f"must be a number or a quantity with a unit (got "
                                f"{quoted(v)}: {exc})", file=spec.source,
                                key=f"{f.key} (factor {f.name!r})", line=f.line) from None
        out.append(Level(value=v, label=label, si=si, index=i))
    return out


def _bound(spec: StudySpec, f: Factor) -> tuple[float, float, str]:
    """(low, high, unit text): both bounds as magnitudes in the low bound's unit."""
    low, high = f.bounds  # type: ignore[misc]
    where = {"file": spec.source, "key": f"{f.key} (factor {f.name!r}) bounds", "line": f.line}
    try:
        if isinstance(low, str) != isinstance(high, str):
            raise ValueError("both with a unit or neither")
        if isinstance(low, str):
            ql, qh = parse_quantity(low), parse_quantity(high)
            unit = low[len(low) - len(low.lstrip()):].lstrip()
            unit = unit[_number_length(unit):].strip()
            lo, hi = ql.magnitude, float(qh.pint().to(ql.unit).magnitude)
        else:
            lo, hi, unit = float(low), float(high), ""
    except Exception as exc:  # noqa: BLE001 - pint's errors are many; one line for the user
        raise ScenarioError(f"must be two numbers or quantities of one dimension (got "
                            f"{quoted(list(f.bounds or ()))}: {exc})", **where) from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ScenarioError(f"must be finite with low < high (got {quoted(list(f.bounds))})",
                            **where)
    if f.scale == "log" and lo <= 0:
        raise ScenarioError(f"must be > 0 on a log scale (got {quoted(list(f.bounds))})",
                            **where)
    return lo, hi, unit


def _number_length(text: str) -> int:
    m = re.match(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", text)
    return m.end() if m else 0


def _sampled(spec: StudySpec) -> list[tuple[Level, ...]]:
    from scipy.stats import qmc

    d = len(spec.factors)
    bounds = [_bound(spec, f) for f in spec.factors]
    if spec.design == "lhs":
        u = qmc.LatinHypercube(d=d, seed=spec.seed).random(spec.samples)
    elif spec.sensitivity:
        from .sensitivity import saltelli_rows, saltelli_samples

        n = 2 ** max(0, math.ceil(math.log2(spec.samples)))
        u = saltelli_rows(*saltelli_samples(n, d, seed=spec.seed))
    else:
        m = max(0, math.ceil(math.log2(spec.samples)))
        u = qmc.Sobol(d=d, scramble=True, seed=spec.seed).random_base2(m)
    runs = []
    for row in u:
        levels = []
        for f, (lo, hi, unit), x in zip(spec.factors, bounds, row, strict=True):
            v = lo * (hi / lo) ** x if f.scale == "log" else lo + (hi - lo) * x
            value: Any = f"{v:.10g} {unit}" if unit else float(f"{v:.10g}")
            levels.append(Level(value=value, label=f"{v:.6g}{' ' + unit if unit else ''}",
                                si=si_value(value)))
        runs.append(tuple(levels))
    return runs


def _allowed(spec: StudySpec, run: tuple[Level, ...]) -> bool:
    names: dict[str, float] = {}
    for f, level in zip(spec.factors, run, strict=True):
        names[f.key] = names[f.name] = level.si
    for text in spec.constraints:
        try:
            ok = evaluate_condition(text, names)
        except ValueError as exc:
            raise ScenarioError(f"must be a condition on the factors (got {quoted(text)}: "
                                f"{exc})", file=spec.source, key="study.constraints",
                                line=spec.line_of("constraints")) from None
        if not ok:
            return False
    return True


_BINARY: dict[type, Callable[[Any, Any], Any]] = {
    ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
    ast.Div: operator.truediv, ast.Pow: operator.pow, ast.Mod: operator.mod}
_COMPARE: dict[type, Callable[[Any, Any], bool]] = {
    ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
    ast.Eq: operator.eq, ast.NotEq: operator.ne}
_FUNCTIONS: dict[str, Callable[..., float]] = {
    "abs": abs, "min": min, "max": max, "sqrt": math.sqrt, "log": math.log, "exp": math.exp}


def evaluate_condition(text: str, names: Mapping[str, float]) -> bool:
    """Evaluate condition ``text`` with ``names`` (dotted keys allowed: ``tread.kb``).

    Raises:
        ValueError: not a condition, an unknown name or an operation not allowed.
    """
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"not an expression ({exc.msg})") from None
    try:
        return bool(_eval(tree.body, names))
    except (ArithmeticError, TypeError) as exc:
        raise ValueError(str(exc)) from None


def _eval(node: ast.AST, names: Mapping[str, float]) -> Any:
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
        return node.value
    if isinstance(node, ast.Name | ast.Attribute):
        name = _dotted(node)
        if name not in names:
            raise ValueError(f"unknown name {name!r} (factors: {', '.join(sorted(names))})")
        return names[name]
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        return _BINARY[type(node.op)](_eval(node.left, names), _eval(node.right, names))
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd | ast.Not):
        v = _eval(node.operand, names)
        return -v if isinstance(node.op, ast.USub) else (v if isinstance(node.op, ast.UAdd)
                                                         else not v)
    if isinstance(node, ast.BoolOp):
        vals = [_eval(v, names) for v in node.values]
        return all(vals) if isinstance(node.op, ast.And) else any(vals)
    if isinstance(node, ast.Compare) and all(type(o) in _COMPARE for o in node.ops):
        left = _eval(node.left, names)
        for op, comp in zip(node.ops, node.comparators, strict=True):
            right = _eval(comp, names)
            if not _COMPARE[type(op)](left, right):
                return False
            left = right
        return True
    if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
            and node.func.id in _FUNCTIONS and not node.keywords):
        return _FUNCTIONS[node.func.id](*(_eval(a, names) for a in node.args))
    raise ValueError(f"{type(node).__name__} is not allowed")


def _dotted(node: ast.AST) -> str:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        return f"{_dotted(node.value)}.{node.attr}"
    raise ValueError(f"{type(node).__name__} is not allowed")

