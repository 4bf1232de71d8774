"""Reading study files: TOML text -> a validated :class:`StudySpec`.

A study file names a base scenario, the factors to vary and how to combine them
(``docs/study.md``). Values follow the scenario file's unit rules: a dimensioned value is
a string with a unit (``"7.6 N/mm^2"``), checked by expanding it into the base scenario
and validating that (:mod:`treadsim.study.expand`), so every rule of
:mod:`treadsim.scenario` and :mod:`treadsim.units` applies unchanged. Every mistake is one
:class:`~treadsim.errors.ScenarioError` line: file, line, key, what was expected and what
was found (``treadsim`` exits 2).
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ScenarioError, did_you_mean, quoted, shorten

__all__ = ["Factor", "StudySpec", "load_study", "loads_study", "DESIGNS", "SCALES"]

DESIGNS = ("grid", "list", "lhs", "sobol")
SCALES = ("linear", "log")
_STUDY_KEYS = ("name", "scenario", "design", "test", "samples", "seed", "constraints",
               "description", "sensitivity")
_FACTOR_KEYS = ("key", "name", "values", "labels", "bounds", "scale")
_TOP_KEYS = ("study", "set", "factor")
_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


@dataclass(frozen=True)
class Factor:
    """One factor of a study.

    Attributes:
        key: dotted scenario key (``"tread.kb"``, ``"test.load"``, or a whole table
            ``"friction"``).
        name: the data set's dimension name (default: the key with "." -> "_").
        values: the levels as written (strings with units, numbers, or tables), for the
            grid and list designs; empty for sampled factors.
        labels: one label per level (tables must have them; default: the values as text).
        bounds: (low, high) as written, for the lhs and sobol designs.
        scale: "linear" or "log" sampling between the bounds.
        line: the line of the factor's ``[[factor]]`` header in the study file.
    """

    key: str
    name: str
    values: tuple[Any, ...] = ()
    labels: tuple[str, ...] = ()
    bounds: tuple[Any, Any] | None = None
    scale: str = "linear"
    line: int | None = None

    @property
    def is_table(self) -> bool:
        """Whether each level is a whole table (e.g. one ``[friction]`` per compound)."""
        return any(isinstance(v, dict) for v in self.values)


@dataclass(frozen=True)
class StudySpec:
    """A validated study file (its values still as written; expansion checks units)."""

    name: str
    scenario: Path
    design: str
    factors: tuple[Factor, ...]
    test: str | None = None
    samples: int = 0
    seed: int = 0
    constraints: tuple[str, ...] = ()
    fixed: dict[str, Any] = field(default_factory=dict)
    sensitivity: bool = False
    """``sobol`` design only: lay the runs out as Saltelli's matrices (``samples`` x
    (factors + 2) runs), so that Sobol' indices can be estimated from them."""
    source: str = "<string>"
    text: str = ""

    def line_of(self, key: str) -> int | None:
        """The line of ``key = `` in the study text (first match), if written there."""
        return _line_of(self.text, key)


def load_study(path: str | Path) -> StudySpec:
    """Read and check a study file.

    Raises:
        ScenarioError: missing, not TOML, or a value that is not valid (one line).
    """
    from ..scenario import read_input_text

    p = Path(path)
    return loads_study(read_input_text(p, "study"), source=str(p))


def loads_study(text: str, source: str = "<string>") -> StudySpec:
    """Check study ``text``; ``source`` names it and resolves the base scenario's path."""
    text = text.removeprefix("\ufeff")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"\(at line (\d+), column \d+\)", str(exc))
        raise ScenarioError(f"is not valid TOML: {shorten(str(exc))}", file=source,
                            line=int(m.group(1)) if m else None) from None
    err = _Errors(text, source)
    _unknown(err, data, _TOP_KEYS, "", None)
    study = data.get("study")
    if not isinstance(study, dict):
        raise err("study", "a [study] table with name, scenario and design", study)
    _unknown(err, study, _STUDY_KEYS, "study.", None)
    name = _string(err, study, "name", "study.name", default="study")
    base = _string(err, study, "scenario", "study.scenario")
    design = _string(err, study, "design", "study.design", default="grid")
    if design not in DESIGNS:
        raise err("study.design", f"one of {', '.join(DESIGNS)}{did_you_mean(design, DESIGNS)}",
                  design)
    test = study.get("test")
    if test is not None and not isinstance(test, str):
        raise err("study.test", "the name of a test of the base scenario", test)
    samples = _integer(err, study, "samples", 0 if design in ("grid", "list") else None)
    seed = _integer(err, study, "seed", 0)
    if design in ("lhs", "sobol") and samples < 1:
        raise err("study.samples", f"an integer >= 1 (the {design} sample count)", samples)
    constraints = study.get("constraints", [])
    if isinstance(constraints, str):
        constraints = [constraints]
    if not isinstance(constraints, list) or not all(isinstance(c, str) for c in constraints):
        raise err("study.constraints", 'a list of conditions, e.g. ["test.load < 100"]',
                  constraints)
    sensitivity = study.get("sensitivity", False)
    if not isinstance(sensitivity, bool):
        raise err("study.sensitivity", "true or false", sensitivity)
    if sensitivity and design != "sobol":
        raise err("study.sensitivity", 'false unless design = "sobol" (a grid has its '
                  "sensitivity anyway)", sensitivity)
    if sensitivity and constraints:
        raise err("study.constraints", "absent with sensitivity = true (dropping runs "
                  "breaks the Saltelli layout)", constraints)
    fixed = data.get("set", {})
    if not isinstance(fixed, dict):
        raise err("set", 'a table of dotted keys, e.g. "grid.nx" = 40', fixed)
    fixed = dict(_flatten(fixed))
    raw = data.get("factor")
    if not isinstance(raw, list) or not raw:
        raise err("factor", "at least one [[factor]] table with a key", raw)
    headers = [i + 1 for i, ln in enumerate(text.splitlines())
               if ln.strip().startswith("[[factor]]")]
    factors = tuple(_factor(err, f, i, design, headers[i] if i < len(headers) else None)
                    for i, f in enumerate(raw))
    _check_factors(err, factors, design)
    folder = Path(source).parent if source != "<string>" else Path.cwd()
    return StudySpec(name=name, scenario=(folder / base), design=design, factors=factors,
                     test=test, samples=samples, seed=seed,
                     constraints=tuple(constraints), fixed=fixed, sensitivity=sensitivity,
                     source=source, text=text)


class _Errors:
    """Builds the one-line errors of one study file."""

    def __init__(self, text: str, source: str) -> None:
        self.text, self.source = text, source

    def __call__(self, key: str, expected: str, found: Any, line: int | None = None
                 ) -> ScenarioError:
        got = "nothing" if found is None else quoted(found)
        return ScenarioError(f"must be {expected} (got {got})", file=self.source, key=key,
                             line=line or _line_of(self.text, key))


def _line_of(text: str, key: str) -> int | None:
    """Line (1-based) of dotted ``key`` written whole and quoted (``"grid.nx" =``, as in
    ``[set]``), else of its last part written as ``part =``, or of its table header
    ``[key]``; None if none is written."""
    last = key.rsplit(".", 1)[-1].split("[")[0]
    header = re.compile(rf"^\s*\[+\s*{re.escape(key.split('[')[0])}\s*\]+")
    whole = re.compile(rf'^\s*"{re.escape(key)}"\s*=')
    assign = re.compile(rf'^\s*"?{re.escape(last)}"?\s*=')
    lines = text.splitlines()
    for pattern in (whole, assign):
        for i, ln in enumerate(lines):
            if pattern.match(ln):
                return i + 1
    for i, ln in enumerate(lines):
        if header.match(ln):
            return i + 1
    return None


def _unknown(err: _Errors, table: dict[str, Any], known: tuple[str, ...], prefix: str,
             line: int | None) -> None:
    for k in table:
        if k not in known:
            raise ScenarioError(f"is not a known key (known: {', '.join(known)})"
                                f"{did_you_mean(k, known)}", file=err.source,
                                key=f"{prefix}{k}", line=line or _line_of(err.text, k))


def _string(err: _Errors, table: dict[str, Any], key: str, dotted: str,
            default: str | None = None) -> str:
    value = table.get(key, default)
    if not isinstance(value, str) or not value:
        raise err(dotted, "a non-empty string", value)
    return value


def _integer(err: _Errors, table: dict[str, Any], key: str, default: int | None) -> int:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise err(f"study.{key}", "an integer >= 0", value)
    return value


def _flatten(table: dict[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """``{"grid": {"nx": 40}}`` and ``{"grid.nx": 40}`` alike -> ``[("grid.nx", 40)]``;
    a value that is an inline table stays one value only under a quoted dotted key."""
    out: list[tuple[str, Any]] = []
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and "." not in k and not prefix:
            out.extend(_flatten(v, f"{key}."))
        else:
            out.append((key, v))
    return out


def _factor(err: _Errors, raw: Any, index: int, design: str, line: int | None) -> Factor:
    where = f"factor[{index}]"
    if not isinstance(raw, dict):
        raise err(where, "a table with key and values (or bounds)", raw, line)
    _unknown(err, raw, _FACTOR_KEYS, f"{where}.", line)
    key = raw.get("key")
    if not isinstance(key, str) or not _KEY.match(key):
        raise err(f"{where}.key", 'a dotted scenario key such as "tread.kb"', key, line)
    name = raw.get("name", key.replace(".", "_"))
    if not isinstance(name, str) or not re.match(r"^[A-Za-z_][A-Za-z0-9_]*$", name):
        raise err(f"{where}.name", "a name of letters, digits and _", name, line)
    scale = raw.get("scale", "linear")
    if scale not in SCALES:
        raise err(f"{where}.scale", f"one of {', '.join(SCALES)}", scale, line)
    sampled = design in ("lhs", "sobol")
    if sampled:
        bounds = raw.get("bounds")
        if not isinstance(bounds, list) or len(bounds) != 2 or any(
                isinstance(b, dict | list | bool) for b in bounds):
            raise err(f"{where}.bounds", f"[low, high] for the {design} design "
                      '(e.g. ["5 N/mm^2", "9 N/mm^2"])', bounds, line)
        if "values" in raw:
            raise err(f"{where}.values", f"absent in the {design} design (give bounds)",
                      raw["values"], line)
        return Factor(key=key, name=name, bounds=(bounds[0], bounds[1]), scale=scale,
                      line=line)
    values = raw.get("values")
    if not isinstance(values, list) or not values:
        raise err(f"{where}.values", f"a non-empty list of levels for the {design} design",
                  values, line)
    tables = [isinstance(v, dict) for v in values]
    if any(tables) and not all(tables):
        raise err(f"{where}.values", "all tables or no table", values, line)
    labels = raw.get("labels")
    if labels is None:
        if all(tables):
            raise err(f"{where}.labels", "one label per table (e.g. the compound names)",
                      None, line)
        labels = [v if isinstance(v, str) else repr(v) for v in values]
        if len(set(labels)) != len(labels):     # the labels are the values themselves
            raise err(f"{where}.values", "distinct levels (a level given twice is one run "
                      "twice)", values, line)
    if (not isinstance(labels, list) or len(labels) != len(values)
            or not all(isinstance(s, str) for s in labels) or len(set(labels)) != len(labels)):
        raise err(f"{where}.labels", f"{len(values)} distinct strings, one per value",
                  labels, line)
    if "bounds" in raw:
        raise err(f"{where}.bounds", f"absent in the {design} design (give values)",
                  raw["bounds"], line)
    return Factor(key=key, name=name, values=tuple(values), labels=tuple(labels),
                  scale=scale, line=line)


def _check_factors(err: _Errors, factors: tuple[Factor, ...], design: str) -> None:
    seen: dict[str, int] = {}
    for i, f in enumerate(factors):
        for other, j in seen.items():
            if f.key == other or f.key.startswith(other + ".") or other.startswith(f.key + "."):
                raise err(f"factor[{i}].key", f"a key not set by factor[{j}] ({other!r})",
                          f.key, f.line)
        seen[f.key] = i
    names = [f.name for f in factors]
    if len(set(names)) != len(names):
        raise err("factor", "distinct factor names", names)
    if design == "list":
        n = {len(f.values) for f in factors}
        if len(n) > 1:
            raise err("factor", "the same number of values in every factor of the list "
                      "design", [len(f.values) for f in factors])
