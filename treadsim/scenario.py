"""Reading scenario files: TOML text -> validated :class:`Scenario` in SI units.

``load_scenario(path)`` is the only entry point that touches a file. Every mistake comes
back as one :class:`~treadsim.errors.ScenarioError` line naming the file, the line (where
it can be found), the dotted key, what was expected and what was found.

Reading checks the file against the schema and the tables against each other; it does
not ask a solution method. Whether the scenario's method can honour it is checked by
:func:`treadsim.solve.check_scenario` (and by :func:`treadsim.solve` before solving),
whose errors :func:`locate` attributes to the file and line of their key; the package's
front door :func:`treadsim.load_scenario` does both.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from .errors import ScenarioError, comma_hint, did_you_mean, quoted, shorten
from .scenario_fields import MAX_SIZE, MIN_SIZE
from .scenario_schema import Scenario, SteadyTest, TransientTest
from .scenario_thermal import SI_UNITS_BY_KEY

__all__ = ["Scenario", "load_scenario", "loads_scenario", "locate", "dotted", "read_input_text"]


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file.

    Raises:
        ScenarioError: the file is missing, is not TOML, or any value is invalid.
    """
    p = Path(path)
    return loads_scenario(read_input_text(p, "scenario"), source=str(p))


def read_input_text(path: Path, what: str) -> str:
    """The UTF-8 text of the input file ``path`` (a ``what`` file: "scenario", "study"),
    read within :data:`MAX_SCENARIO_BYTES`. A pipe is read (``<(sed ... base.toml)``);
    a device or socket is refused without opening it (/dev/zero took all memory).

    Raises:
        ScenarioError: missing, a folder, a device, too large, or not UTF-8 (one line).
    """
    import stat

    try:
        mode = path.stat().st_mode
        if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) or stat.S_ISSOCK(mode):
            raise ScenarioError(f"is not a regular file (a device or socket); a {what} file "
                                "is a TOML text file", file=str(path))
        with open(path, "rb") as fh:
            data = fh.read(MAX_SCENARIO_BYTES + 1)
    except FileNotFoundError:
        raise ScenarioError(f"{what} file not found", file=str(path)) from None
    except OSError as exc:
        raise ScenarioError(f"cannot be read ({exc.strerror or exc})", file=str(path)) from None
    if len(data) > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"is larger than {MAX_SCENARIO_BYTES // (1 << 20)} MiB; a {what} "
                            "file is a text file of a few kB (tables of friction or pressure "
                            "values in CSV files of their own)", file=str(path))
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        utf16 = data[:2] in (b"\xff\xfe", b"\xfe\xff")
        found = ("it is UTF-16: save it as UTF-8" if utf16
                 else f"byte 0x{data[exc.start]:02x} at line {line}")
        raise ScenarioError(f"is not UTF-8 text ({found})", file=str(path)) from None



MAX_SCENARIO_BYTES = 8 << 20
"""Largest scenario or study file read [bytes]: 8 MiB (the shipped ones are 1-3 kB;
reading /dev/zero or a 10 MB string had taken all memory or 125 times the file's
size)."""


def loads_scenario(text: str, source: str = "<string>") -> Scenario:
    """Validate scenario text; ``source`` names it in messages and resolves relative paths.

    A UTF-8 byte-order mark at the start is dropped (line numbers are unchanged).
    """
    text = text.removeprefix("\ufeff")
    data = _parse_toml(text, source)
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise _first_error(exc, text, source) from None
    except RecursionError:
        raise ScenarioError("nests values too deeply to be checked", file=source,
                            line=_too_deep(text, 0)) from None
    scenario = scenario.model_copy(update={"source_text": text, "source_path": source})
    try:
        _check_consistency(scenario)
    except ScenarioError as err:
        raise locate(err, scenario) from None
    return scenario


# --------------------------------------------------------------------------- TOML

_BARE_DECIMAL_COMMA = re.compile(r"=\s*([-+]?\d+,\d+)\s*$")
"""``mu = 0,5``: a number with a decimal comma, unquoted (not TOML), after the comment
is taken off."""


def _comma_hint(text: str, line: int | None) -> str:
    """``"; a decimal comma? use 0.5"`` when the line of a TOML error assigns a value
    written with a decimal comma, else ``""`` (:func:`treadsim.errors.comma_hint`)."""
    lines = text.splitlines()
    if line is None or not 1 <= line <= len(lines):
        return ""
    m = _BARE_DECIMAL_COMMA.search(lines[line - 1].split("#", 1)[0])
    return comma_hint(m.group(1), "; ") if m else ""


MAX_NESTING = 16
"""Deepest nesting of arrays and inline tables read (a scenario needs 3: a list of sweep
tables in a [[test]]); deeper text is refused before tomllib, which recurses per level."""

_SCAN = re.compile(r'"""|\'\'\'|"|\'|#|[\[\]{}]|\n')
_BASIC_STRING_REST = re.compile(r'(?:[^"\\\n]|\\.)*"')
_LONG_INTEGER = re.compile(r"[0-9][0-9_]{4300,}")


def _parse_toml(text: str, source: str) -> dict[str, Any]:
    """``tomllib.loads(text)``, every failure a one-line ScenarioError with its line."""
    deep = _too_deep(text, MAX_NESTING)
    if deep is not None:
        raise ScenarioError(f"nests arrays or inline tables more than {MAX_NESTING} deep "
                            "(a scenario needs at most 3)", file=source, line=deep)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"\(at line (\d+), column \d+\)", str(exc))
        line = int(m.group(1)) if m else None
        raise ScenarioError(f"is not valid TOML: {shorten(str(exc))}{_comma_hint(text, line)}",
                            file=source, line=line) from None
    except RecursionError:
        raise ScenarioError("nests arrays or inline tables too deeply", file=source,
                            line=_too_deep(text, 0)) from None
    except ValueError as exc:     # an integer literal of more than 4300 digits
        m = _LONG_INTEGER.search(text)
        line = text.count("\n", 0, m.start()) + 1 if m else None
        raise ScenarioError(f"holds a number that cannot be read ({shorten(str(exc), 60)}); "
                            "numbers must be within the range of a float, about 1.8e308",
                            file=source, line=line) from None


def _too_deep(text: str, limit: int) -> int | None:
    """Line (1-based) where arrays and inline tables first nest more than ``limit`` deep
    (``limit = 0``: the line of the deepest point); None if they never do. Strings and
    comments are skipped; one pass over the text."""
    depth, line, deepest, at = 0, 1, 0, None
    i, n = 0, len(text)
    while i < n:
        m = _SCAN.search(text, i)
        if not m:
            break
        token, i = m.group(), m.end()
        if token == "\n":
            line += 1
        elif token in "[{":
            depth += 1
            if depth > deepest:
                deepest, at = depth, line
            if limit and depth > limit:
                return line
        elif token in "]}":
            depth = max(depth - 1, 0)
        elif token == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif token in ('"""', "\'\'\'"):
            j = text.find(token, i)
            j = n if j < 0 else j
            line += text.count("\n", i, j)
            i = j + 3
        elif token == '"':
            rest = _BASIC_STRING_REST.match(text, i)
            i = rest.end() if rest else i
        else:
            j = text.find("\'", i)
            i = n if j < 0 else j + 1
    return None if limit else at


def locate(err: ScenarioError, scenario: Scenario) -> ScenarioError:
    """``err`` attributed to the scenario's file and to the line of its key there (for
    an error found after reading, e.g. by a solution method's check)."""
    line = _find_line(scenario.source_text or "", _loc_of_key(err.key))
    return err.located(scenario.source_path, line)


# --------------------------------------------------------------------------- cross-table checks


def _check_consistency(scenario: Scenario) -> None:
    """Checks across tables (the schema checks each table alone)."""
    from .pressure_map import check_pressure_map

    contact = scenario.contact
    hl = contact.half_length
    if hl.mode == "table":
        lo, hi = hl.load[0], hl.load[-1]  # type: ignore[index]
        for i, test in enumerate(scenario.test):
            for load in _loads(test):
                if not lo <= load <= hi:
                    raise ScenarioError(
                        f"{load:.6g} N lies outside the measured range of "
                        f"contact.half_length.load [{lo:.6g}, {hi:.6g}] N; extend the table",
                        key=f"test[{i}].load")
    elif hl.mode != "fixed":
        kb = scenario.tread.stiffness_per_length(contact.half_width)
        for i, test in enumerate(scenario.test):
            for load in _loads(test):
                _check_half_length(hl, load, kb, f"test[{i}].load")
    if contact.pressure.kind == "map":
        check_pressure_map(contact.pressure.map or "", scenario.source_path)


def _check_half_length(hl: Any, load: float, kb: float, key: str) -> None:
    """The power-law or dynamic half length at ``load`` [N] makes a brush (MIN_SIZE to
    MAX_SIZE)."""
    try:
        a = hl.at(load, kb)
    except (OverflowError, ZeroDivisionError, ValueError):
        a = math.inf
    if not MIN_SIZE <= a <= MAX_SIZE:
        raise ScenarioError(f"{load:.6g} N gives a contact half length a = {a:.6g} m "
                            f"({hl.mode} contact.half_length); it must be from 1 um to 10 m",
                            key=key)


def _loads(test: SteadyTest | TransientTest) -> Sequence[float]:
    loads = list(test.load)
    if isinstance(test, TransientTest) and test.program and test.program.load:
        loads += list(test.program.load)
    return loads


# --------------------------------------------------------------------------- messages


_BARE_KEY = re.compile(r"[A-Za-z0-9_\-]{1,60}")


def dotted(loc: Sequence[str | int]) -> str:
    """``('test', 0, 'slip_angle')`` -> ``'test[0].slip_angle'``; a key that is not a
    short bare TOML key is shown quoted and cut (``'a\\x00b'``), so a message stays one
    short line."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
            continue
        name = str(part) if _BARE_KEY.fullmatch(str(part)) else quoted(str(part), 40)
        out += f".{name}" if out else name
    return out


def _loc_of_key(key: str | None) -> tuple[str | int, ...]:
    if not key:
        return ()
    loc: list[str | int] = []
    for part in key.split("."):
        m = re.fullmatch(r"([^\[]+)((?:\[\d+\])*)", part)
        if not m:
            return tuple(loc)
        loc.append(m.group(1))
        loc.extend(int(i) for i in re.findall(r"\[(\d+)\]", m.group(2)))
    return tuple(loc)


_TAGS = {"steady", "transient"}


def _clean_loc(loc: Sequence[str | int]) -> tuple[str | int, ...]:
    """Drop pydantic's union tags and validator names from an error location."""
    out: list[str | int] = []
    for i, part in enumerate(loc):
        if isinstance(part, str) and i > 0 and isinstance(loc[i - 1], int) and part in _TAGS:
            continue
        if isinstance(part, str) and ("[" in part or "function-" in part):
            continue
        if part == "value" and out and out[-1] == "half_length":
            continue   # a plain half_length is stored as {value = ...}
        out.append(part)
    return tuple(out)


def _model_at(loc: Sequence[str | int]) -> list[type[BaseModel]]:
    """Models whose fields are the valid keys of the table at ``loc``."""
    models: list[type[BaseModel]] = [Scenario]
    for part in loc:
        if isinstance(part, int):
            continue
        nxt: list[type[BaseModel]] = []
        for m in models:
            field = m.model_fields.get(part)
            if field is None:
                continue
            nxt.extend(_models_in(field.annotation))
        models = nxt
    return models


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    found: list[type[BaseModel]] = []
    for arg in getattr(annotation, "__args__", ()) or ():
        found.extend(_models_in(arg))
    for meta in getattr(annotation, "__metadata__", ()) or ():
        found.extend(_models_in(meta))
    return found


_HIDDEN_KEYS = {"source_text", "source_path", "kind"}


def _first_error(exc: ValidationError, text: str, source: str) -> ScenarioError:
    errors = exc.errors(include_url=False)
    # a misspelt key also makes the right one "missing": report the misspelling first
    err = min(errors, key=lambda e: e["type"] != "extra_forbidden")
    loc = _clean_loc(err["loc"])
    kind = err["type"]
    line = _find_line(text, loc) or _line_of_named_key(text, err)
    if kind == "extra_forbidden":
        table, key = loc[:-1], str(loc[-1])
        if (len(table) == 2 and table[0] == "test" and key in TransientTest.model_fields
                and key not in SteadyTest.model_fields):
            return ScenarioError("applies only to transient tests (kind = \"transient\")",
                                 file=source, key=dotted(loc), line=line)
        keys = {k for m in _model_at(table) for k in m.model_fields} - _HIDDEN_KEYS
        if table in ((), ("scenario",)) or "kind" not in keys:
            keys |= {"kind"} if table and table[0] in ("test", "machine") else set()
        return ScenarioError(f"unknown key {dotted(loc)}{did_you_mean(key, keys)}",
                             file=source, line=line)
    if kind == "missing" and tuple(loc) == ("test",):
        return ScenarioError("no tests: at least one [[test]] table is required",
                             file=source, line=line)
    if kind == "missing":
        return ScenarioError("is required but missing", file=source, key=dotted(loc), line=line)
    if kind in ("value_error", "assertion_error"):
        detail = str(err["ctx"]["error"]) if "ctx" in err else err["msg"]
        named = _named_in_table(text, loc, detail)
        if named is not None:           # a check of a table across its keys
            loc, detail, line = named
    elif kind == "literal_error":
        detail = f"must be {err['ctx']['expected']} (got {quoted(err['input'])})"
    elif kind == "union_tag_invalid":
        detail = (f"kind must be 'steady' or 'transient' (got {quoted(err['ctx']['tag'])})")
    elif kind == "string_pattern_mismatch":
        detail = ("must be a name without '/' that does not start with '.' or a space "
                  f"(got {quoted(err['input'])})")
    elif kind == "too_short":
        detail = "must not be empty"
    elif kind in ("model_type", "dict_type", "model_attributes_type"):
        table = dotted(loc)
        got = ("an array of tables [[" + table + "]]" if isinstance(err["input"], list)
               else quoted(err["input"]))
        detail = f"must be a table [{table}] of keys (got {got})"
        if line is None:
            line = _first_header_line(text, table)
    else:
        msg = err["msg"].replace("Input should be", "must be")
        detail = f"{msg[0].lower()}{msg[1:]} (got {quoted(err['input'])})"
    return ScenarioError(detail, file=source, key=dotted(loc) or None, line=line)


_WORD = re.compile(r"[a-z_][a-z0-9_]*")


def _first_header_line(text: str, table: str) -> int | None:
    """The line of the first ``[table]`` or ``[[table]]`` header of ``text``."""
    header = re.compile(rf"^\s*\[\[?\s*{re.escape(table)}\s*\]\]?")
    return next((i for i, line in enumerate(text.splitlines(), 1) if header.match(line)), None)


def _named_in_table(text: str, loc: tuple[str | int, ...], detail: str
                    ) -> tuple[tuple[str | int, ...], str, int | None] | None:
    """For an error of a whole table whose message starts with one of its keys (``mu
    must be a single number for law 'coulomb'`` of ``[friction]``): that key as the
    error's key, the rest as its detail, and the line of the first key of the table the
    message names that is written in the file (else the table's line); None otherwise.
    Gives ``friction.mu must be ...`` at the line of ``mu``, not ``friction mu must be
    ...`` at the line of ``[friction]``."""
    keys = {k for m in _model_at(loc) for k in m.model_fields} - {"source_text", "source_path"}
    first = _WORD.match(detail)
    if not loc or first is None or first.group(0) not in keys:
        return None
    key = (*loc, first.group(0))
    lines = text.splitlines()
    line = None
    for word in [first.group(0), *_WORD.findall(detail[first.end():])]:
        found = _find_line(text, (*loc, word)) if word in keys else None
        k = _KEY.match(lines[found - 1]) if found else None
        if k and k.group(1) == word:
            line = found
            break
    return key, detail[first.end():].lstrip(), line or _find_line(text, loc)


_NAMED_KEY = re.compile(r"\b([a-z_][a-z0-9_]*(?:\[\d+\])?(?:\.[a-z_][a-z0-9_]*(?:\[\d+\])?)+)")


def _line_of_named_key(text: str, err: Any) -> int | None:
    """For a check across tables (an error at the top of the file): the line of the
    first dotted key its message names that is written in the file
    (``machine.track_radius (...) must exceed ...``), else of the first one's table."""
    if err["type"] not in ("value_error", "assertion_error") or "ctx" not in err:
        return None
    lines = text.splitlines()
    fallback = None
    for m in _NAMED_KEY.finditer(str(err["ctx"]["error"])[:400]):
        loc = _loc_of_key(m.group(1))
        line = _find_line(text, loc)
        if line is None:
            continue
        if _KEY.match(lines[line - 1]) and _KEY.match(lines[line - 1]).group(1) == loc[-1]:
            return line
        fallback = fallback or line
    return fallback


_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\-\" ]+?)\s*\]\]?")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-]+)\s*=")


def _find_line(text: str, loc: Sequence[str | int]) -> int | None:
    """Line (1-based) of the key at ``loc``, or of its table's header; None if unknown."""
    if not loc:
        return None
    target = tuple(loc)
    counts: dict[str, int] = {}
    table: tuple[str | int, ...] = ()
    best: tuple[int, int] | None = None   # (matched length, line)

    def consider(path: tuple[str | int, ...], lineno: int) -> None:
        nonlocal best
        n = len(path)
        if n and target[:n] == path and (best is None or n > best[0]):
            best = (n, lineno)

    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0]
        h = _HEADER.match(line)
        if h:
            parts = [p.strip().strip('"') for p in h.group(2).split(".")]
            if h.group(1) == "[[":
                counts[parts[0]] = counts.get(parts[0], -1) + 1
                table = (parts[0], counts[parts[0]], *parts[1:])
            elif parts[0] in counts and len(parts) > 1:
                table = (parts[0], counts[parts[0]], *parts[1:])
            else:
                table = tuple(parts)
            consider(table, lineno)
            continue
        k = _KEY.match(line)
        if k:
            consider((*table, k.group(1)), lineno)
    return best[1] if best else None


# --------------------------------------------------------------------------- describe

_SI_UNITS = {
    "radius": "m", "width": "m", "half_width": "m", "value": "m", "length": "m",
    "reference": "m", "thickness": "m", "track_radius": "m", "disk_radius": "m",
    "distance": "m", "load": "N", "reference_load": "N", "speed": "m/s", "v_c": "m/s",
    "slip_angle": "rad", "camber": "rad", "kb": "N/m^2", "k_area": "N/m^3",
    "shear_modulus": "Pa", "cornering_stiffness": "N/rad", "a_mu": "s/m",
    "loss_frequency": "Hz", "damping": "N*s/m^3", "path_curvature": "1/m",
    "lateral_stiffness": "N/m", "longitudinal_stiffness": "N/m", "yaw_stiffness": "N*m/rad",
    "lateral_damping": "N*s/m", "longitudinal_damping": "N*s/m", "yaw_damping": "N*m*s/rad",
    "string_tension": "N", "string_foundation": "N/m^2", "hub_radius": "m",
}


def describe(scenario: Scenario) -> str:
    """The resolved scenario in SI units, one ``key = value unit`` per line."""
    from .points import free_rolling, steady_points

    lines = [f"# {scenario.source_path or scenario.name}: valid; all values in SI units"]

    def walk(prefix: str, value: Any) -> None:
        if isinstance(value, dict):
            for k, v in value.items():
                if v is not None:
                    walk(f"{prefix}.{k}" if prefix else k, v)
            return
        unit = SI_UNITS_BY_KEY.get(prefix) or _SI_UNITS.get(prefix.rsplit(".", 1)[-1], "")
        if isinstance(value, list | tuple) and len(value) > 6:
            text = f"{len(value)} values from {value[0]:.6g} to {value[-1]:.6g}"
        elif isinstance(value, list | tuple):
            shown = ", ".join(f"{v:.6g}" if isinstance(v, float) else repr(v) for v in value)
            text = f"[{shown}]"
        else:
            text = f"{value:.6g}" if isinstance(value, float) else repr(value)
        lines.append(f"{prefix} = {text}{' ' + unit if unit else ''}")

    data = scenario.model_dump(exclude={"source_text", "source_path", "test"})
    walk("", data)
    b = scenario.contact.half_width
    kb = scenario.tread.stiffness_per_length(b)
    lines.append(f"# resolved: kb = {kb:.6g} N/m^2 (per unit length), "
                 f"k_area = {scenario.tread.stiffness_per_area(b):.6g} N/m^3")
    for i, test in enumerate(scenario.test):
        walk(f"test[{i}]", test.model_dump())
        pts = steady_points(test, scenario)
        loads = sorted(set(pts.load.tolist()))
        a = ", ".join(f"{scenario.contact.half_length.at(f, kb):.6g}" for f in loads)
        free = " (free rolling: F_x = 0)" if free_rolling(test, scenario) else ""
        lines.append(f"# test[{i}] {test.name!r}: {pts.n_points} point(s){free}; "
                     f"half length a = [{a}] m at load [{', '.join(f'{f:.6g}' for f in loads)}] N")
        if scenario.carcass.model == "elastic":
            lines += _carcass_lines(scenario, [scenario.contact.half_length.at(f, kb)
                                               for f in loads])
    return "\n".join(lines)


def _carcass_lines(scenario: Scenario, half_lengths: list[float]) -> list[str]:
    """The carcass stiffnesses the solver uses, per distinct half length a [m] (the
    Grosch-wheel estimate depends on a)."""
    from .carcass import carcass_parameters

    out = []
    for a in sorted(set(half_lengths)):
        p = carcass_parameters(scenario, a)
        assert p is not None
        modes = [f"{name} = {value:.6g} {unit}" for name, value, unit in p.modes()]
        out.append(f"#   carcass at a = {a:.6g} m: " + ", ".join(modes)
                   + " (others rigid)")
    return out
