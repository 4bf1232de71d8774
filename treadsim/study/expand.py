"""Expanding a study's runs into scenarios: each run's levels written into the base
scenario's TOML data, rendered as canonical TOML, and named by its hash.

* A dotted key sets one value (``tread.kb``, ``machine.track_radius``); ``test.X`` sets
  ``X`` in the study's test (``study.test``, default the base scenario's first test; the
  other tests are left out of every run). A key naming a table (``friction``) replaces
  the whole table by the level's table (one ``[friction]`` per compound).
* The ``[set]`` values of the study file are written first, the factors after them.
* The scenario text of a run is canonical: keys sorted, one form per value
  (:func:`canonical_toml`), so the same scenario always gives the same text, and its
  **scenario hash** is the SHA-256 of that text. It is also the ``scenario_sha256`` the
  run's HDF5 file carries (:func:`treadsim.solve`), which is how a resumed study
  recognises a finished run (:mod:`treadsim.study.run`).
* Every run is validated as a scenario (:func:`treadsim.solve.loads_scenario`, the
  method's checks included) before anything is solved; an invalid combination is one
  line naming the study file, the factor's line and the scenario's complaint.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import ScenarioError
from ..scenario import _SI_UNITS  # noqa: PLC2701 - the SI unit of each scenario key
from ..scenario_schema import Scenario
from ..scenario_thermal import SI_UNITS_BY_KEY
from .design import Design, Level, design_runs
from .study_file import StudySpec

__all__ = ["Run", "Plan", "expand", "canonical_toml", "si_unit", "set_key"]

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


@dataclass(frozen=True)
class Run:
    """One run of a study: its position, levels, canonical scenario text and hash."""

    index: int
    levels: tuple[Level, ...]
    text: str
    hash: str

    @property
    def file_name(self) -> str:
        """``<hash>.h5``, the run's file in ``DIR/runs``."""
        return f"{self.hash}.h5"


@dataclass(frozen=True)
class Plan:
    """A study expanded: its runs, the design's facts, the test and the base path."""

    spec: StudySpec
    design: Design
    runs: tuple[Run, ...]
    test: str
    source: str
    first: Scenario | None


def si_unit(key: str) -> str:
    """The SI unit of dotted scenario ``key`` ("" for a number or unknown key)."""
    plain = key.replace("test.", "", 1) if key.startswith("test.") else key
    return SI_UNITS_BY_KEY.get(key) or _SI_UNITS.get(plain.rsplit(".", 1)[-1], "")


def expand(spec: StudySpec, *, validate: bool | int = True,
           checked: Callable[[int, int], None] | None = None) -> Plan:
    """The runs of ``spec`` as scenarios.

    Args:
        validate: check every run as a scenario (True), only the first ``n`` (an int),
            or none (False; the runs are checked where they are solved).
        checked: ``checked(done, total)`` after each run checked (progress; a run takes
            ~2 ms to check).

    Raises:
        ScenarioError: the base scenario, a value or a combination is not valid.
    """
    from ..solve import load_scenario, loads_scenario

    source = str(spec.scenario)
    try:
        base_scenario = load_scenario(spec.scenario)
    except ScenarioError as err:
        raise ScenarioError(f"names a base scenario that is not valid: {err}",
                            file=spec.source, key="study.scenario",
                            line=spec.line_of("scenario")) from None
    base = tomllib.loads(base_scenario.source_text or "")
    tests = base.get("test", [])
    names = [t.get("name") for t in tests]
    test = spec.test or (names[0] if names else "")
    if test not in names:
        raise ScenarioError(f"must name a test of the base scenario (one of "
                            f"{', '.join(map(str, names))}; got {test!r})", file=spec.source,
                            key="study.test", line=spec.line_of("test"))
    base["test"] = [copy.deepcopy(tests[names.index(test)])]
    for key, value in spec.fixed.items():
        set_key(base, key, value)
    design = design_runs(spec)
    limit = len(design.runs) if validate is True else int(validate)
    runs, first = [], None
    for i, levels in enumerate(design.runs):
        data = copy.deepcopy(base)
        for f, level in zip(spec.factors, levels, strict=True):
            set_key(data, f.key, level.value)
        text = canonical_toml(data)
        if i < limit:
            try:
                scenario = loads_scenario(text, source=source)
            except ScenarioError as err:
                raise _combination_error(spec, levels, err) from None
            first = first or scenario
            if checked is not None:
                checked(i + 1, limit)
        runs.append(Run(index=i, levels=levels, text=text,
                        hash=hashlib.sha256(text.encode("utf-8")).hexdigest()))
    return Plan(spec=spec, design=design, runs=tuple(runs), test=test, source=source,
                first=first)


def _combination_error(spec: StudySpec, levels: tuple[Level, ...], err: ScenarioError
                       ) -> ScenarioError:
    which = ", ".join(f"{f.name} = {lv.label}" for f, lv in zip(spec.factors, levels,
                                                                 strict=True))
    line = None
    for f in spec.factors:
        if err.key and (err.key == f.key or err.key.startswith(f.key + ".")
                        or err.key.replace("test[0].", "test.") == f.key):
            line = f.line
    if line is None:    # a key the message names ("unknown key grid.nxx"): its factor or set
        named = err.what.replace("test[0].", "test.")
        for key, at in [*((f.key, f.line) for f in spec.factors), *((k, None) for k in spec.fixed)]:
            if re.search(rf"(?<![\w.]){re.escape(key)}(?![\w])", named):
                line = at or spec.line_of(key)
                break
    return ScenarioError(f"gives a scenario that is not valid at ({which}): "
                         f"{err.what}",
                         file=spec.source, key="factor", line=line)


def set_key(data: dict[str, Any], key: str, value: Any) -> None:
    """Set dotted ``key`` in TOML ``data`` (``test.X``: in every ``[[test]]``)."""
    parts = key.split(".")
    if parts[0] == "test":
        for t in data.get("test", []):
            _set_path(t, parts[1:], value)
        return
    _set_path(data, parts, value)


def _set_path(table: dict[str, Any], parts: list[str], value: Any) -> None:
    for p in parts[:-1]:
        nxt = table.get(p)
        if not isinstance(nxt, dict):
            nxt = table[p] = {}
        table = nxt
    table[parts[-1]] = copy.deepcopy(value)


def canonical_toml(data: dict[str, Any]) -> str:
    """``data`` (as from :func:`tomllib.loads`) as TOML text in one canonical form: keys
    sorted, top-level tables as ``[name]``, the list of tests as ``[[test]]``, nested
    tables inline; ``tomllib.loads(canonical_toml(d)) == d``."""
    lines: list[str] = []
    scalars = {k: v for k, v in data.items() if not isinstance(v, dict)
               and not _table_list(v)}
    for k in sorted(scalars):
        lines.append(f"{_key(k)} = {_value(scalars[k])}")
    for k in sorted(data):
        v = data[k]
        if isinstance(v, dict):
            lines.append(f"\n[{_key(k)}]")
            lines.extend(f"{_key(kk)} = {_value(v[kk])}" for kk in sorted(v))
        elif _table_list(v):
            for item in v:
                lines.append(f"\n[[{_key(k)}]]")
                lines.extend(f"{_key(kk)} = {_value(item[kk])}" for kk in sorted(item))
    return "\n".join(lines).lstrip("\n") + "\n"


def _table_list(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _key(k: str) -> str:
    return k if _BARE.match(k) else json.dumps(k, ensure_ascii=False)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(v[k])}" for k in sorted(v)) + " }"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")
