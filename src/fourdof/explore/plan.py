"""The plan of a setup-space exploration (``PLAN.toml``), read and checked before any work.

A plan names the parameters (dotted vehicle-file keys, as ``--set`` takes them), each
with ``levels`` (a list), a ``range`` ([min, max], continuous) or an ``inventory`` (the
parts actually available; strings with units allowed); the design of experiments; the
analysis run on every setup; and the metrics kept. The format is in ``docs/explore.md``.

Every mistake is refused with one sentence naming the plan file and line (``tomllib``
gives no line numbers, so the line of a key is found by scanning the text): an unknown
table or key, an empty design, an unknown design or analysis, and an impossible level
(every distinct level is applied through the vehicle loader's own validation, one load
per level, in :func:`validate_levels`).
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..conventions import G0
from ..errors import FourDofError, InputError, did_you_mean
from ..units import from_si, to_si, unit_of_key

#: designs of experiments (built in ``fourdof.explore.design``)
DESIGNS = ("full_factorial", "latin_hypercube", "sobol", "halton", "morris", "sobol_sa")
#: analyses run on each setup (evaluated in ``fourdof.explore.execute``)
ANALYSES = ("points", "sweep", "gradients", "envelope")

_TOP = ("design", "analysis", "parameter", "solver", "metrics", "optimise")
_DESIGN_KEYS = ("type", "samples", "seed", "levels", "morris_levels", "scramble")
_ANALYSIS_KEYS = ("type", "point", "radius_m", "speed_m_s", "steer_deg", "step_m_s2", "cap_g",
                  "up_to_g", "chunk_size", "directions", "braking_g")
_POINT_KEYS = ("name", "ay_g", "radius_m", "speed_m_s")
#: the [analysis] keys each analysis reads (a key of another analysis would be ignored)
_KIND_KEYS = {
    "points": ("type", "point", "chunk_size"),
    "sweep": ("type", "radius_m", "speed_m_s", "steer_deg", "step_m_s2", "cap_g", "chunk_size"),
    "gradients": ("type", "radius_m", "speed_m_s", "steer_deg", "step_m_s2", "up_to_g",
                  "chunk_size"),
    "envelope": ("type", "speed_m_s", "directions", "braking_g", "chunk_size"),
}
#: the envelope analysis's defaults: directions of the g-g (a multiple of 4, so that pure
#: braking, drive and cornering are among them) and the braking [g] of lateral_at_braking_g
ENVELOPE_DIRECTIONS = 24
ENVELOPE_BRAKING_G = 0.5
_PARAM_KEYS = ("key", "levels", "range", "inventory", "name")
_SOLVER_KEYS = ("method", "tolerance", "max_iterations", "relaxation", "freeze_motion_ratio",
                "aligning_moment", "drive")
_OPTIMISE_KEYS = ("target", "maximise", "minimise", "trials", "seed", "batch")
_DOTTED = re.compile(r"^[A-Za-z0-9_-]+(\.[A-Za-z0-9_-]+)+$")

#: the most setups one plan's design may hold: the design table is built in memory (a few
#: hundred bytes a setup) and a run of 10 million point-setups takes hours on a few cores
MAX_SETUPS = 10_000_000
#: the most levels (or inventory items) one parameter may list
MAX_LEVELS = 10_000
#: bounds of a sweep's ay step [m/s^2] and cap [g] (those of ``fourdof.analyses.sweep``)
SWEEP_STEP_M_S2 = (0.01, 0.5)
SWEEP_CAP_G = (0.05, 10.0)


@dataclass(frozen=True)
class Parameter:
    """One varied key: discrete ``values`` (levels/inventory) or a continuous ``low``..``high``."""

    key: str
    kind: str  # "levels", "inventory" or "range"
    values: tuple[Any, ...] | None = None
    low: float | None = None
    high: float | None = None
    line: int | None = None
    #: the plan's own text of each level given with units (``"350 lbf/in"``), else None
    labels: tuple[str | None, ...] | None = None

    @property
    def discrete(self) -> bool:
        return self.values is not None

    def label(self, value: Any) -> str | None:
        """The plan's text of ``value`` when it was given with units (None otherwise)."""
        if not self.labels or not self.values:
            return None
        for v, lab in zip(self.values, self.labels):
            if lab is not None and (v == value or (isinstance(v, float) and isinstance(
                    value, int | float) and math.isclose(v, float(value), rel_tol=1e-12))):
                return lab
        return None

    def show(self, value: Any, text: str) -> str:
        """``text`` (the SI value as written) with the plan's own unit text beside it."""
        lab = self.label(value)
        return f"{text} ({lab})" if lab else text

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"key": self.key, "kind": self.kind}
        if self.discrete:
            d["values"] = list(self.values or ())
            if self.labels and any(lab is not None for lab in self.labels):
                d["labels"] = list(self.labels)
        else:
            d["range"] = [self.low, self.high]
        return d


@dataclass(frozen=True)
class Point:
    """A named operating point (SI): two of lateral acceleration, speed and radius."""

    name: str
    ay_m_s2: float | None
    speed_m_s: float | None
    radius_m: float | None

    def kwargs(self) -> dict[str, float | None]:
        return {"ay": self.ay_m_s2, "speed": self.speed_m_s, "radius": self.radius_m}


@dataclass(frozen=True)
class Plan:
    """A checked plan. ``source`` names its file in messages; ``text`` is its text (for lines)."""

    parameters: tuple[Parameter, ...]
    design: dict[str, Any]
    analysis: dict[str, Any]
    points: tuple[Point, ...] = ()
    solver: dict[str, Any] = field(default_factory=dict)
    metrics: tuple[str, ...] = ()
    optimise: dict[str, Any] = field(default_factory=dict)
    source: str = "plan"
    text: str = ""

    @property
    def keys(self) -> list[str]:
        return [p.key for p in self.parameters]

    def to_dict(self) -> dict[str, Any]:
        """The plan as plain data (what the manifest stores and the hash is taken of)."""
        return {"parameters": [p.to_dict() for p in self.parameters], "design": dict(self.design),
                "analysis": dict(self.analysis),
                "points": [{"name": p.name, "ay_m_s2": p.ay_m_s2, "speed_m_s": p.speed_m_s,
                            "radius_m": p.radius_m} for p in self.points],
                "solver": dict(self.solver), "metrics": list(self.metrics)}

    def digest(self) -> str:
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()

    def error(self, message: str, *, table: str | None = None, key: str | None = None,
              index: int | None = None) -> InputError:
        """An InputError naming this plan's file and the line of ``table``/``key``."""
        return InputError(message, file=self.source, line=find_line(self.text, table, key, index))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], *, source: str = "manifest") -> Plan:
        """Rebuild a plan from :meth:`to_dict` (no checks: it was checked when it was made)."""
        params = tuple(Parameter(key=p["key"], kind=p["kind"],
                                 values=tuple(p["values"]) if "values" in p else None,
                                 low=p["range"][0] if "range" in p else None,
                                 high=p["range"][1] if "range" in p else None,
                                 labels=tuple(p["labels"]) if "labels" in p else None)
                       for p in d["parameters"])
        points = tuple(Point(p["name"], p["ay_m_s2"], p["speed_m_s"], p["radius_m"])
                       for p in d.get("points", ()))
        return cls(parameters=params, design=dict(d["design"]), analysis=dict(d["analysis"]),
                   points=points, solver=dict(d.get("solver", {})),
                   metrics=tuple(d.get("metrics", ())), source=source)


# -- line numbers -----------------------------------------------------------------------------
_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?")


def find_line(text: str, table: str | None, key: str | None, index: int | None = None
              ) -> int | None:
    """1-based line of ``key`` inside ``[table]`` (the ``index``-th ``[[table]]``), else of the header.

    ``table`` None is the top level; ``key`` None is the header itself. Returns None when
    nothing matches (e.g. a plan given as a dict).
    """
    if not text:
        return None
    current: str | None = None
    count: dict[str, int] = {}
    header_line = None
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0]
        m = _HEADER.match(line)
        if m:
            current = m.group(2).strip().strip('"')
            if m.group(1) == "[[":
                count[current] = count.get(current, -1) + 1
            if current == table and (index is None or count.get(current, 0) == index):
                header_line = header_line or n
            continue
        in_table = current == table and (index is None or count.get(current, 0) == index)
        if key is not None and in_table and re.match(rf"^\s*\"?{re.escape(key)}\"?\s*=", line):
            return n
        if key is not None and table is not None and current is None and re.match(
                rf"^\s*{re.escape(table)}\s*\.\s*{re.escape(key)}\s*=", line):
            return n
    if header_line is None and table is not None and key is None:
        return None
    return header_line


# -- reading ----------------------------------------------------------------------------------
def load_plan(path: str | Path) -> Plan:
    """Read and check the plan file ``path`` (InputError naming the file and line on a mistake)."""
    p = Path(path)
    if not p.is_file():
        raise InputError("plan file not found" if not p.exists() else "not a file", file=str(p))
    text = p.read_text(encoding="utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"\(at line (\d+)", str(exc))
        msg = re.sub(r" \(at line.*", "", str(exc))
        raise InputError(f"TOML syntax error: {msg}",
                         file=str(p), line=int(m.group(1)) if m else None) from None
    return parse_plan(data, source=str(p), text=text)


def parse_plan(data: Mapping[str, Any], *, source: str = "plan", text: str = "") -> Plan:
    """Check a plan given as a dict (the parsed TOML) and normalise it into a :class:`Plan`."""
    shell = Plan((), {}, {}, source=source, text=text)
    _known(shell, data, _TOP, None)
    raw_params = data.get("parameter", [])
    if not isinstance(raw_params, list) or not raw_params:
        raise shell.error("the plan has no [[parameter]] tables, so the design is empty; add at "
                          "least one parameter with levels, a range or an inventory",
                          table="parameter")
    params = tuple(_parameter(shell, i, p) for i, p in enumerate(raw_params))
    keys = [p.key for p in params]
    dup = next((k for k in keys if keys.count(k) > 1), None)
    if dup:
        raise shell.error(f"parameter '{dup}' is given twice", table="parameter", key="key",
                          index=keys.index(dup, keys.index(dup) + 1))
    design = _design(shell, data.get("design", {}), params)
    analysis, points = _analysis(shell, data.get("analysis", {}))
    _known(shell, data.get("solver", {}), _SOLVER_KEYS, "solver")
    solver = dict(data.get("solver", {}))
    try:
        from ..solver import SolveOptions

        SolveOptions(**solver)
    except (InputError, TypeError) as exc:
        raise shell.error(f"solver options: {exc}", table="solver") from None
    metrics = data.get("metrics", [])
    if not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics):
        raise shell.error(f"metrics: found {metrics!r}, expected a list of metric names",
                          table=None, key="metrics")
    from .metrics import METRICS

    dup_m = next((m for m in metrics if metrics.count(m) > 1), None)
    if dup_m is not None:
        raise shell.error(f"metrics: '{dup_m}' is listed twice; expected each metric once",
                          key="metrics")
    for m in metrics:
        if m not in METRICS[analysis["type"]]:
            raise shell.error(f"metric '{m}' is not produced by the '{analysis['type']}' analysis"
                              f"{did_you_mean(m, METRICS[analysis['type']])}; it gives: "
                              + ", ".join(METRICS[analysis["type"]]), key="metrics")
    _known(shell, data.get("optimise", {}), _OPTIMISE_KEYS, "optimise")
    optimise = dict(data.get("optimise", {}))
    return Plan(parameters=params, design=design, analysis=analysis, points=points,
                solver=solver, metrics=tuple(metrics), optimise=optimise, source=source,
                text=text)


def _known(plan: Plan, table: Any, keys: tuple[str, ...], name: str | None,
           index: int | None = None) -> None:
    where = f"[{name}]" if name else "the plan's top level"
    if not isinstance(table, Mapping):
        found = repr(table) if len(repr(table)) <= 40 else type(table).__name__
        if not name:
            raise plan.error(f"{where} must be a table")
        err = plan.error(f"{where}: found {found}, expected a table ([{name}] with keys)",
                         table=name, index=index)
        if err.line is None and "." not in name:  # ``solver = "x"`` at the top level
            err = plan.error(str(err.detail), table=None, key=name)
        raise err
    for k in table:
        if k not in keys:
            raise plan.error(f"unknown key '{k}' in {where}{did_you_mean(k, keys)}; expected one "
                             f"of {', '.join(keys)}", table=name, key=k, index=index)


def _number(plan: Plan, v: Any, key: str, where: str, line_args: dict) -> float:
    unit = unit_of_key(key.split(".")[-1])
    try:
        if isinstance(v, bool):
            raise ValueError
        if isinstance(v, int | float):
            x = float(v)
        elif isinstance(v, str) and unit is not None:
            x = from_si(to_si(v, unit), unit)
        else:
            raise ValueError
    except (ValueError, InputError) as exc:
        detail = exc.detail if isinstance(exc, InputError) else ""
        raise plan.error(f"{where}: found {v!r}, expected a number"
                         + (f" in {unit}" if unit else "") + (f" ({detail})" if detail else ""),
                         **line_args) from None
    if not math.isfinite(x):
        raise plan.error(f"{where}: found {v!r}, expected a finite number", **line_args)
    return x


def _level(plan: Plan, v: Any, key: str, where: str, line_args: dict) -> Any:
    """A level as the override takes it: numbers (unit strings converted), or the raw switch/name."""
    unit = unit_of_key(key.split(".")[-1])
    if (isinstance(v, int | float) and not isinstance(v, bool)) or (isinstance(v, str) and unit):
        return _number(plan, v, key, where, line_args)
    if isinstance(v, bool | str):
        return v
    raise plan.error(f"{where}: found {v!r}, expected a number, a quantity with units or a name",
                     **line_args)


def _parameter(plan: Plan, i: int, p: Any) -> Parameter:
    _known(plan, p, _PARAM_KEYS, "parameter", i)
    la = {"table": "parameter", "index": i}
    key = p.get("key")
    if not isinstance(key, str) or not _DOTTED.match(key):
        raise plan.error(f"parameter {i + 1}: key {key!r} is not a dotted vehicle-file key such as "
                         "front.bar.bench_rate_N_per_m", key="key", **la)
    kinds = [k for k in ("levels", "range", "inventory") if k in p]
    if len(kinds) != 1:
        raise plan.error(f"parameter '{key}': give exactly one of levels, range or inventory "
                         f"(found {', '.join(kinds) or 'none'})", key="key", **la)
    kind = kinds[0]
    v = p[kind]
    la_k = {**la, "key": kind}
    where = f"parameter '{key}' {kind}"
    if kind == "range":
        if not isinstance(v, list) or len(v) != 2:
            raise plan.error(f"{where}: found {v!r}, expected [min, max]", **la_k)
        lo, hi = (_number(plan, x, key, where, la_k) for x in v)
        if not lo < hi:
            raise plan.error(f"{where}: found [{lo:g}, {hi:g}], expected min < max", **la_k)
        return Parameter(key, kind, low=lo, high=hi, line=find_line(plan.text, **la_k))
    if not isinstance(v, list) or not v:
        raise plan.error(f"{where} is empty, so the design is empty; expected a non-empty list",
                         **la_k)
    if len(v) > MAX_LEVELS:
        raise plan.error(f"{where}: found {len(v)} items, expected at most {MAX_LEVELS:,}", **la_k)
    vals = tuple(_level(plan, x, key, where, la_k) for x in v)
    kinds = {type(x).__name__ for x in vals}
    if len(kinds) > 1:
        raise plan.error(f"{where}: {list(v)!r} mixes {' and '.join(sorted(kinds))} values; "
                         "expected all numbers (with or without units), all names or all switches",
                         **la_k)
    if len(set(map(repr, vals))) != len(vals):
        raise plan.error(f"{where}: {list(v)!r} repeats a value", **la_k)
    unit = unit_of_key(key.split(".")[-1])
    labels = tuple(x.strip() if isinstance(x, str) and unit else None for x in v)
    return Parameter(key, kind, values=vals, line=find_line(plan.text, **la_k),
                     labels=labels if any(lab is not None for lab in labels) else None)


def _int(plan: Plan, table: Mapping, key: str, default: int, lo: int, tname: str) -> int:
    v = table.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int) or v < lo:
        raise plan.error(f"[{tname}] {key}: found {v!r}, expected a whole number >= {lo}",
                         table=tname, key=key)
    return int(v)


def _design(plan: Plan, d: Any, params: tuple[Parameter, ...]) -> dict[str, Any]:
    _known(plan, d, _DESIGN_KEYS, "design")
    kind = d.get("type", "full_factorial")
    if kind not in DESIGNS:
        raise plan.error(f"unknown design '{kind}'{did_you_mean(str(kind), DESIGNS)}; expected one "
                         f"of {', '.join(DESIGNS)}", table="design", key="type")
    out: dict[str, Any] = {"type": kind, "seed": _int(plan, d, "seed", 0, 0, "design")}
    if kind == "full_factorial":
        out["levels"] = _int(plan, d, "levels", 3, 2, "design")
    else:
        default = {"morris": 10, "sobol_sa": 64}.get(kind, 64)
        out["samples"] = _int(plan, d, "samples", default, 1, "design")
        if "samples" in d and d["samples"] < 2 and kind != "morris":
            raise plan.error(f"[design] samples: found {d['samples']}, expected at least 2",
                             table="design", key="samples")
        if kind in ("sobol", "sobol_sa") and out["samples"] & (out["samples"] - 1):
            raise plan.error(f"[design] samples: found {out['samples']}, expected a power of 2 "
                             "(the balance of Sobol' points needs it)", table="design",
                             key="samples")
    if kind == "morris":
        out["morris_levels"] = _int(plan, d, "morris_levels", 4, 2, "design")
    if kind in ("sobol", "halton", "latin_hypercube"):
        out["scramble"] = bool(d.get("scramble", True))
    if kind in ("morris", "sobol_sa") and len(params) < 2:
        raise plan.error(f"design '{kind}' needs at least two parameters (found {len(params)})",
                         table="design", key="type")
    n = design_size(out, params)
    if n > MAX_SETUPS:
        what = "levels" if kind == "full_factorial" else "samples"
        if kind == "full_factorial" and all(p.discrete for p in params):
            what = "type"  # the parameters' own levels make it so large
        raise plan.error(f"[design] {what}: the '{kind}' design would have {n:,} setups, expected "
                         f"at most {MAX_SETUPS:,}", table="design",
                         key=what if what in d else "type")
    return out


def design_size(design: Mapping[str, Any], params: tuple[Parameter, ...]) -> int:
    """How many setups a design gives (without building it): the product of the axes of a
    full factorial, ``samples`` of a sampled design, N (D + 1) for Morris, N (D + 2) for
    Saltelli (first and total order)."""
    kind, d = design["type"], len(params)
    if kind == "full_factorial":
        return math.prod(len(p.values or ()) if p.discrete else design["levels"] for p in params)
    n = int(design["samples"])
    return {"morris": n * (d + 1), "sobol_sa": n * (d + 2)}.get(kind, n)


def _analysis(plan: Plan, a: Any) -> tuple[dict[str, Any], tuple[Point, ...]]:
    _known(plan, a, _ANALYSIS_KEYS, "analysis")
    kind = a.get("type", "points")
    if kind not in ANALYSES:
        raise plan.error(f"unknown analysis '{kind}'{did_you_mean(str(kind), ANALYSES)}; expected "
                         f"one of {', '.join(ANALYSES)}", table="analysis", key="type")
    unused = [k for k in a if k not in _KIND_KEYS[kind]]
    if unused:
        raise plan.error(f"[analysis] {unused[0]}: not read by the {kind} analysis (it would be "
                         f"ignored); expected only {', '.join(_KIND_KEYS[kind])}",
                         table="analysis", key=unused[0])
    out: dict[str, Any] = {"type": kind}
    if "chunk_size" in a:
        out["chunk_size"] = _int(plan, a, "chunk_size", 1, 1, "analysis")
    points: list[Point] = []
    if kind == "points":
        raw = a.get("point", [])
        if not isinstance(raw, list) or not raw:
            raise plan.error("the points analysis needs at least one [[analysis.point]] table "
                             "(name, and two of ay_g, speed_m_s, radius_m)", table="analysis",
                             key="type")
        for i, pt in enumerate(raw):
            _known(plan, pt, _POINT_KEYS, "analysis.point", i)
            la = {"table": "analysis.point", "index": i}
            name = str(pt.get("name", f"p{i + 1}"))
            vals = {k: _number(plan, pt[k], k, f"point '{name}' {k}", {**la, "key": k})
                    for k in ("ay_g", "radius_m", "speed_m_s") if k in pt}
            ay = vals["ay_g"] * G0 if "ay_g" in vals else None
            try:
                from ..solver import OperatingPoint

                OperatingPoint.from_any(ay, vals.get("speed_m_s"), vals.get("radius_m"))
            except InputError as exc:
                raise plan.error(f"point '{name}': {exc.detail}", **la) from None
            if any(q.name == name for q in points):
                raise plan.error(f"point name '{name}' is used twice", key="name", **la)
            points.append(Point(name, ay, vals.get("speed_m_s"), vals.get("radius_m")))
        return out, tuple(points)
    if kind == "envelope":
        return _envelope_analysis(plan, a, out), ()
    tests = [k for k in ("radius_m", "speed_m_s", "steer_deg") if k in a]
    if len(tests) > 1:
        raise plan.error(f"the {kind} analysis takes one of radius_m, speed_m_s, steer_deg "
                         f"(found {', '.join(tests)})", table="analysis", key=tests[1])
    test = tests[0] if tests else "radius_m"
    out["test"] = test
    out["value"] = _number(plan, a.get(test, 50.0), test, f"[analysis] {test}",
                           {"table": "analysis", "key": test})
    for k, default in (("step_m_s2", 0.5), ("cap_g", 5.0)):
        out[k] = _number(plan, a.get(k, default), k, f"[analysis] {k}", {"table": "analysis",
                                                                           "key": k})
    lo, hi = SWEEP_STEP_M_S2
    if not lo <= out["step_m_s2"] <= hi:
        raise plan.error(f"[analysis] step_m_s2: found {out['step_m_s2']:g}, expected {lo:g} to "
                         f"{hi:g} m/s^2", table="analysis", key="step_m_s2")
    lo, hi = SWEEP_CAP_G
    if not lo <= out["cap_g"] <= hi:
        raise plan.error(f"[analysis] cap_g: found {out['cap_g']:g}, expected {lo:g} to {hi:g} g",
                         table="analysis", key="cap_g")
    if kind == "gradients":
        out["up_to_g"] = _number(plan, a.get("up_to_g", 0.5), "up_to_g", "[analysis] up_to_g",
                                 {"table": "analysis", "key": "up_to_g"})
        if not 0.05 <= out["up_to_g"] <= 3:
            raise plan.error(f"[analysis] up_to_g: found {out['up_to_g']:g}, expected 0.05 to 3 g",
                             table="analysis", key="up_to_g")
    return out, ()


def _envelope_analysis(plan: Plan, a: dict[str, Any], out: dict[str, Any]) -> dict[str, Any]:
    """The envelope analysis's keys: ``speed_m_s`` (required) [m/s], ``directions`` (a
    multiple of 4, 8 to 360) and ``braking_g`` [g] (0 to 5)."""
    from ..envelope_ranges import check_speed

    if "speed_m_s" not in a:
        raise plan.error("the envelope analysis needs speed_m_s, the speed of its g-g [m/s]",
                         table="analysis", key="speed_m_s")
    out["speed_m_s"] = _number(plan, a["speed_m_s"], "speed_m_s", "[analysis] speed_m_s",
                               {"table": "analysis", "key": "speed_m_s"})
    try:
        check_speed(out["speed_m_s"], "speed_m_s")
    except InputError as exc:
        raise plan.error(f"[analysis] {exc.detail}", table="analysis", key="speed_m_s") from None
    out["directions"] = _int(plan, a, "directions", ENVELOPE_DIRECTIONS, 8, "analysis")
    if out["directions"] % 4 or out["directions"] > 360:
        raise plan.error(f"[analysis] directions: found {out['directions']}, expected a multiple "
                         "of 4 from 8 to 360 (so that pure braking, drive and cornering are "
                         "among them)", table="analysis", key="directions")
    out["braking_g"] = _number(plan, a.get("braking_g", ENVELOPE_BRAKING_G), "braking_g",
                               "[analysis] braking_g", {"table": "analysis", "key": "braking_g"})
    if not 0.0 < out["braking_g"] <= 5.0:
        raise plan.error(f"[analysis] braking_g: found {out['braking_g']:g}, expected more than 0 "
                         "and at most 5 g", table="analysis", key="braking_g")
    return out


# -- validation against the car ---------------------------------------------------------------
def validate_levels(plan: Plan, vehicle_path: str | Path,
                    base_overrides: Mapping[str, Any] | None = None) -> None:
    """Apply the levels through the vehicle loader, one load each: every name or switch, the
    smallest and largest of numeric levels and a range's ends.

    Raises InputError naming the plan file and the parameter's line, with the loader's
    own sentence, for the first level the car refuses (an unknown key, an impossible value).
    """
    from ..vehicle.loader import reusing_builds

    # each level's car rebuilds only the sections its key touches (every value still read
    # and checked as --set reads it)
    with reusing_builds():
        _validate_levels(plan, Path(vehicle_path), dict(base_overrides or {}))


def _validate_levels(plan: Plan, path: Path, base: dict[str, Any]) -> None:
    from ..vehicle.loader import load_vehicle_data

    data = tomllib.loads(path.read_text(encoding="utf-8"))
    try:
        load_vehicle_data(data, source=str(path), base_dir=path.parent, overrides=base)
    except FourDofError as exc:
        raise InputError(f"the base car (with --set {', '.join(base) or 'nothing'}) is refused: "
                         f"{exc}") from None
    for p in plan.parameters:
        levels = p.values if p.discrete else (p.low, p.high)
        if p.discrete and all(isinstance(v, float) for v in levels):
            # numbers: the loader's checks of one value are bounds, so the smallest and the
            # largest stand for all (an interior level it still refuses is a failed row)
            levels = (min(levels), max(levels)) if len(levels) > 1 else levels
        for v in levels:
            try:
                load_vehicle_data(data, source=str(path), base_dir=path.parent,
                                  overrides={**base, p.key: v})
            except FourDofError as exc:
                raise InputError(f"parameter '{p.key}' level {v!r} is refused by the car: {exc}",
                                 file=plan.source, line=p.line) from None
