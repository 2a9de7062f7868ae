"""One evaluation of the workbench: edited fields -> loader validation -> the balance audit.

The page sends the text of every edited field (dotted key -> text) and the
test. Each text is read exactly as ``--set`` reads it
(:func:`fourdof.vehicle.overrides.parse_value`: TOML literals, or the string
itself for ``"220 lbf/in"``; nothing is evaluated) and the car is rebuilt by
the vehicle loader with those overrides, so every value meets the loader's
validation. A rejected value comes back as the loader's one sentence, tied to
the field it names. A valid car is compared with the baseline (the base file,
a setup file of the car's folder, or the base with another variant's edits) by
:func:`fourdof.analyses.compare.compare` on the chosen test (the same call
``fourdof compare BASE --set ...`` makes), and the result is reduced to what
the page draws: the two sweeps (only converged points; the limit and its
cause), both reference points with their force path and convergence records,
the gradients, the limit, the verdict and both cars' ``fourdof check`` figures
(:func:`fourdof.vehicle.summary.vehicle_summary`).
"""

from __future__ import annotations

import math
import re
import threading
import time
from collections import OrderedDict
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..analyses.compare import CompareResult, compare, understeer_angle_deg
from ..analyses.envelope import Envelope, gg_envelope
from ..analyses.envelope_compare import EnvelopeComparison
from ..analyses.sweep import PointFailedError, SweepResult, SweepSpec
from ..analyses.ymd import ymd
from ..config import show_value
from ..conventions import AXLES, CORNERS
from ..envelope_ranges import SPEED_RANGE_M_S
from ..errors import FourDofError, InputError
from ..report import build_report
from ..vehicle.loader import load_vehicle, load_vehicle_data
from ..vehicle.model import Vehicle
from ..vehicle.overrides import parse_value
from ..vehicle.summary import vehicle_summary
from .inventory import INVENTORY_FILE, load_inventory
from .page_units import page_key, unit_table
from .save import target_path
from .setup_keys import SetupKey, grouped, setup_keys

#: the yaw moment diagram the page offers: slip x steer points, and the speed bounds [m/s]
YMD_POINTS = 15
YMD_SPEED_M_S = (1.0, 120.0)
#: the g-g envelope the page offers: directions by default, the largest count (a multiple of
#: 4 from 4 up to it: the page's selector offers 8, 24 and 72) and how many envelopes are kept
GG_DIRECTIONS = 24
GG_MAX_DIRECTIONS = 72
GG_CACHE_SIZE = 8
#: the tests the page offers and the held quantity of each
TESTS = {"constant_radius": "radius [m]", "constant_speed": "speed [m/s]"}
TEST_KEYS = ("mode", "value", "ay_g")
"""The keys of a request's ``test`` object (what the page sends)."""
MAX_TEXT = 200
MAX_KEY = 120
MAX_FIELDS = 400
#: names of the keys that name files the loader reads (tyres, tables, hardpoints): never set
#: from the page, at any depth (a part of the dotted key, or a key inside an inline-table value)
_FILE_NAME = re.compile(r"(file|file_left|file_right|hardpoints|[A-Za-z0-9_]*_file)")


def names_file(key: str, value: Any) -> bool:
    """Whether setting dotted ``key`` to ``value`` would name a file the loader reads: a part
    of ``key`` is a file key, or ``value`` holds one at any depth (``front.tire = {type =
    'tir', file = '/etc/passwd'}`` names a file through the parent key's inline table)."""
    if any(_FILE_NAME.fullmatch(part) for part in key.split(".")):
        return True
    todo = [value]
    while todo:
        v = todo.pop()
        if isinstance(v, Mapping):
            if any(_FILE_NAME.fullmatch(str(k)) for k in v):
                return True
            todo.extend(v.values())
        elif isinstance(v, list | tuple):
            todo.extend(v)
    return False
_FILE_REFUSAL = ("key '{key}': a file reference; the workbench edits the car's setup values "
                 "only, never which files it reads")
_DOTTED = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*(\.[A-Za-z0-9_-]+){0,7}$")
_CACHE_SIZE = 16


def clean(obj: Any) -> Any:
    """A JSON-safe copy: non-finite floats -> None, numpy scalars -> float, tuples -> lists."""
    if isinstance(obj, Mapping):
        return {str(k): clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [clean(v) for v in obj]
    if isinstance(obj, bool) or obj is None or isinstance(obj, str | int):
        return obj
    try:
        f = float(obj)
    except (TypeError, ValueError):
        return str(obj)
    return f if math.isfinite(f) else None


def _curve(sw: SweepResult) -> dict[str, Any]:
    """What the plots need of one sweep (every point in it converged: the sweep keeps no other)."""
    pts = [p for p in sw.points if p.converged]
    out: dict[str, Any] = {
        "ay_g": [p.operating_point["lateral_acceleration_g"] for p in pts],
        "steer_deg": [p.body["steer_deg"] for p in pts],
        "understeer_angle_deg": [understeer_angle_deg(p, sw.wheelbase_m) for p in pts],
        "roll_front_deg": [p.body["roll_front_deg"] for p in pts],
        "roll_rear_deg": [p.body["roll_rear_deg"] for p in pts],
        "front_share": [p.balance["lateral_load_transfer_front_share"] for p in pts],
    }
    for c in CORNERS:
        out[f"load_{c}_N"] = [p.corners[c]["normal_load_N"] for p in pts]
    for a in AXLES:
        for part in ("geometric", "elastic", "unsprung"):
            out[f"{a}_{part}_N"] = [p.axles[a]["load_transfer_N"][part] for p in pts]
    conv = [p.convergence for p in pts]
    out["convergence"] = {
        "points": len(pts), "all_converged": all(p.converged for p in pts),
        "max_iterations": max((c.iterations for c in conv), default=0),
        "worst_scaled_residual": max((c.max_scaled_residual for c in conv), default=0.0),
        "tolerance": conv[0].tolerance if conv else None, "solves": sw.solves,
    }
    out["limit"] = dict(sw.limit)
    out["events"] = list(sw.events)
    out["gradients"] = dict(sw.gradients)
    return out


def shape(res: CompareResult, base_car: Vehicle | None = None,
          changed_car: Vehicle | None = None) -> dict[str, Any]:
    """The page's view of a compare result (with both cars' ``check`` figures when given)."""
    d = res.to_dict()
    derived = None
    if base_car is not None and changed_car is not None:
        # the same function as `fourdof check --json`
        derived = {"base": vehicle_summary(base_car), "changed": vehicle_summary(changed_car)}
    return {
        "derived": derived,
        "verdict": res.verdict, "direction": res.direction,
        "balance_verdict": d["balance_verdict"],
        "reference_ay_g": res.reference_ay_g, "reference_note": res.reference_note,
        "test": res.base.spec.describe(),
        "metrics": d["at_reference"], "gradients": d["gradients"], "limit": d["limit"],
        "base_point": d["base_point"], "edited_point": d["changed_point"],
        "base_curve": _curve(res.base), "edited_curve": _curve(res.changed),
        "changes": {k: str(v) for k, v in res.changes.items()},
    }


class Workbench:
    """The base car of one ``fourdof serve`` session and its evaluations (thread-safe)."""

    def __init__(self, vehicle_path: str | Path) -> None:
        self.path = Path(vehicle_path).resolve()
        self.source = str(vehicle_path)  # the file as the user named it, for messages
        self.folder = self.path.parent
        self._lock = threading.Lock()
        self._cache: OrderedDict[Any, dict[str, Any]] = OrderedDict()
        # the g-g envelopes computed (by car, speed and directions): one computation at a time
        # (each takes seconds), apart from the evaluation's lock, so edits are not held up
        self._gg_lock = threading.Lock()
        self._gg_cache: OrderedDict[Any, Envelope] = OrderedDict()
        self.reload()

    def reload(self) -> None:
        """(Re)read the base file: after it was replaced by a confirmed save, it is the new base."""
        base = load_vehicle(self.source)
        with self._lock:
            self.base = base
            self.raw = dict(base.source_data or {})
            self.keys: list[SetupKey] = setup_keys(self.raw)
            self._by_key = {k.key: k for k in self.keys}
            self.inventory = load_inventory(self.folder, self.keys)
            self._cache.clear()
        with self._gg_lock:
            self._gg_cache.clear()

    def setup_files(self) -> list[str]:
        """The other setup files in the car's folder (each may be taken as the baseline)."""
        return sorted(p.name for p in self.folder.glob("*.toml")
                      if p.is_file() and p.name != INVENTORY_FILE and not p.name.startswith("."))

    def baseline(self, spec: Any) -> tuple[Vehicle | None, str | None, Any]:
        """(baseline car, refusal message, cache key) of the page's baseline choice.

        ``None`` or ``{}``: the base file; ``{"file": NAME}``: a setup file in the car's
        folder; ``{"fields": {key: text}}``: the base file with a variant's edits.
        """
        if spec is None or spec == {}:
            return self.base, None, None
        if not isinstance(spec, Mapping) or len(spec) != 1 or not ({"file", "fields"} & set(spec)):
            return None, "baseline: expected {file: NAME} or {fields: {key: text}}", None
        if "file" in spec:
            name = spec["file"]
            try:
                path = target_path(self.path, name)
            except InputError:
                return None, (f"baseline file {str(name)[:MAX_KEY]!r}: expected the plain name of "
                              "a .toml file in the car's folder"), None
            if path == self.path:
                return self.base, None, None
            if not path.is_file():
                return None, f"baseline file '{name}': not found in the car's folder", None
            try:
                car = load_vehicle(str(path))
            except InputError as exc:  # never another file's content in an answer to the page
                return None, f"baseline file '{name}': {self._without_content(exc)}", None
            except FourDofError as exc:
                return None, f"baseline file '{name}': {exc}", None
            return car, None, ("file", name, path.stat().st_mtime_ns)
        try:
            overrides, errors = self.overrides(spec["fields"])
        except InputError as exc:
            return None, f"baseline variant: {exc}", None
        if errors:
            return None, "baseline variant: " + "; ".join(errors.values()), None
        if not overrides:
            return self.base, None, None
        car, errors, message = self.validate(overrides)
        if car is None:
            return None, "baseline variant: " + (message or "; ".join(errors.values())), None
        return car, None, ("fields", tuple(sorted((k, repr(v)) for k, v in overrides.items())))

    # -- what the page shows first --------------------------------------------------------
    def setup(self) -> dict[str, Any]:
        groups = grouped(self.keys)
        for g in groups:
            g["keys"] = [page_key(self._by_key[k["key"]], self.inventory.get(k["key"]))
                         for k in g["keys"]]
        return {"name": self.base.name, "file": self.path.name,
                "groups": groups, "tests": TESTS, "units": unit_table(),
                "files": self.setup_files(), "inventory": self.inventory,
                "default_test": {"mode": "constant_radius", "value": 50.0, "ay_g": 1.0}}

    # -- edits ------------------------------------------------------------------------------
    def overrides(self, fields: Any) -> tuple[dict[str, Any], dict[str, str]]:
        """(overrides, errors per key) from the page's ``{dotted key: text}``."""
        if not isinstance(fields, Mapping):
            raise InputError("edits: expected an object of dotted key -> text")
        if len(fields) > MAX_FIELDS:
            raise InputError(f"edits: {len(fields)} keys, expected at most {MAX_FIELDS}")
        out: dict[str, Any] = {}
        errors: dict[str, str] = {}
        for key, text in fields.items():
            if not (isinstance(key, str) and len(key) <= MAX_KEY and _DOTTED.match(key)):
                k = str(key)[:MAX_KEY]
                errors[k] = (f"'{k}' is not a dotted key such as front.bar.bench_rate_N_per_m "
                             f"(at most {MAX_KEY} characters)")
                continue
            if not isinstance(text, str) or not text.strip() or len(text) > MAX_TEXT:
                if names_file(key, None):
                    errors[key] = _FILE_REFUSAL.format(key=key)
                    continue
                errors[key] = f"key '{key}': expected a value (at most {MAX_TEXT} characters)"
                continue
            value = parse_value(text)
            if names_file(key, value):
                errors[key] = _FILE_REFUSAL.format(key=key)
                continue
            known = self._by_key.get(key)
            if known is not None and value == known.base and type(value) is type(known.base):
                continue
            # a key the file does not have (a rear bar on a car without one) is set like --set
            # sets it; the loader refuses it when it is not a key of the vehicle format
            out[key] = value
        return out, errors

    def _field_of(self, exc: InputError, overrides: Mapping[str, Any]) -> str | None:
        """The edited key a loader error belongs to (its key, or the one edit that fails alone)."""
        k = exc.key
        if k in overrides:
            return k
        near = [o for o in overrides if k and (o.startswith(k + ".") or k.startswith(o + "."))]
        if len(near) == 1:
            return near[0]
        for o in overrides:
            try:
                load_vehicle_data(self.raw, source=self.source, base_dir=self.folder,
                                  overrides={o: overrides[o]})
            except FourDofError:
                return o
        return None

    def validate(self, overrides: Mapping[str, Any]
                 ) -> tuple[Vehicle | None, dict[str, str], str | None]:
        """(edited vehicle or None, errors per key, message not tied to one key or None)."""
        try:
            car = load_vehicle_data(self.raw, source=self.source, base_dir=self.folder,
                                    overrides=dict(overrides) or None)
        except InputError as exc:
            field = self._field_of(exc, overrides)
            text = self._without_content(exc)
            return None, ({field: text} if field else {}), (None if field else text)
        except FourDofError as exc:
            field = self._field_of(InputError(str(exc)), overrides)
            return None, ({field: str(exc)} if field else {}), (None if field else str(exc))
        return car, {}, None

    def _without_content(self, exc: InputError) -> str:
        """``exc``'s sentence, unless it quotes a line of a file other than the car's own (a
        tyre or table file's reader names its lines): then only that file's name and line, so
        that no answer to the page carries another file's content."""
        if exc.file is None or exc.line is None:
            return str(exc)
        try:
            own = Path(exc.file).resolve() == self.path
        except (OSError, ValueError):
            own = False
        if own:
            return str(exc)
        return (f"{Path(exc.file).name}, line {exc.line}: refused by its reader with these "
                "edits (the page does not show other files' content; 'fourdof check' on the "
                "saved setup gives the whole message)")

    # -- one evaluation ---------------------------------------------------------------------
    @staticmethod
    def test_spec(test: Any) -> tuple[SweepSpec, float]:
        if not isinstance(test, Mapping):
            raise InputError("test: expected an object with mode, value and ay_g")
        unknown = sorted(set(test) - set(TEST_KEYS), key=str)
        if unknown:
            raise InputError(f"test: found the unknown key {show_value(unknown[0], 40)}, "
                             f"expected only {', '.join(TEST_KEYS)}", key="test")
        mode = test.get("mode")
        if not isinstance(mode, str) or mode not in TESTS:
            raise InputError(f"test mode {show_value(mode, 40)}: expected one of "
                             f"{', '.join(TESTS)}", key="mode")
        for name in ("value", "ay_g"):
            given = test.get(name)
            # a JSON number only: true/false or a string such as "50" is not one
            if isinstance(given, bool) or not isinstance(given, (int, float)):
                raise InputError(f"test {name}: found {show_value(given, 40)}, expected a "
                                 f"number", key=name)
        try:
            value, ay = float(test["value"]), float(test["ay_g"])
        except OverflowError:
            raise InputError("test value and reference a_y: expected numbers", key="test") from None
        if not math.isfinite(value):
            raise InputError(f"test value: found {value:g}, expected a finite number",
                             key="value")
        if not (math.isfinite(ay) and 0.0 < ay <= 5.0):
            raise InputError(f"reference a_y: found {ay:g} g, expected a value in (0, 5] g",
                             key="ay_g")
        return SweepSpec(mode, value), ay

    def evaluate(self, fields: Any, test: Any, baseline: Any = None) -> dict[str, Any]:
        """The page's answer to one edit set against the baseline (never raises for user input)."""
        t0 = time.perf_counter()
        try:
            overrides, errors = self.overrides(fields)
        except InputError as exc:
            return {"ok": False, "errors": {}, "message": str(exc)}
        try:
            spec, ay = self.test_spec(test)
        except InputError as exc:
            return {"ok": False, "errors": {}, "message": str(exc), "test_error": True}
        if errors:
            return {"ok": False, "errors": errors, "message": None}
        car, errors, message = self.validate(overrides)
        if car is None:
            return {"ok": False, "errors": errors, "message": message}
        base, refused, base_key = self.baseline(baseline)
        if base is None:
            return {"ok": False, "errors": {}, "message": refused, "baseline_error": True}
        key = (tuple(sorted((k, repr(v)) for k, v in overrides.items())), spec, ay, base_key)
        with self._lock:
            if key in self._cache:
                self._cache.move_to_end(key)
                hit = dict(self._cache[key])
                hit["compute_s"] = time.perf_counter() - t0
                hit["cached"] = True
                return hit
            try:
                res = compare(base, car, spec, ay_ref_g=ay, changes=overrides)
            except PointFailedError as exc:
                cause = exc.cause
                return {"ok": False, "errors": {}, "failed": {"cause": cause.text, "kind": cause.kind,
                                                              "detail": exc.detail},
                        "message": f"no converged point at the reference a_y: "
                                   f"{cause.text} ({exc.detail})"}
            except FourDofError as exc:
                return {"ok": False, "errors": {}, "failed": {"cause": type(exc).__name__,
                                                              "detail": str(exc)},
                        "message": str(exc)}
            except Exception as exc:  # a bug, but the page must keep its last good results
                return {"ok": False, "errors": {}, "failed": {"cause": "internal error",
                                                              "detail": repr(exc)},
                        "message": f"internal error: {exc!r}"}
            out = clean({"ok": True, "overrides": {k: str(v) for k, v in overrides.items()},
                         **shape(res, base, car)})
            self._cache[key] = out
            if len(self._cache) > _CACHE_SIZE:
                self._cache.popitem(last=False)
        out = dict(out)
        out["compute_s"] = time.perf_counter() - t0
        out["cached"] = False
        return out

    def report(self, fields: Any, test: Any, baseline: Any = None) -> tuple[str | None, str]:
        """(HTML of ``fourdof report BASELINE --compare`` for the variant, or None; message)."""
        try:
            overrides, errors = self.overrides(fields)
            spec, ay = self.test_spec(test)
        except InputError as exc:
            return None, str(exc)
        if errors:
            return None, "; ".join(errors.values())
        car, errors, message = self.validate(overrides)
        if car is None:
            return None, message or "; ".join(errors.values())
        base, refused, _ = self.baseline(baseline)
        if base is None:
            return None, refused or "baseline refused"
        try:
            rep = build_report(base, ay_g=ay, spec=spec, changed=car, changes=overrides)
        except FourDofError as exc:
            return None, str(exc)
        return rep.html, f"report of {car.name} against {base.name}"

    def yaw_moment_diagram(self, fields: Any, speed: Any) -> dict[str, Any]:
        """The yaw moment diagram of the variant at ``speed`` [m/s] (``fourdof ymd``'s call,
        on a 15 x 15 slip x steer grid); ``{"ok": False, "message"}`` for a refused input."""
        lo, hi = YMD_SPEED_M_S
        if (isinstance(speed, bool) or not isinstance(speed, int | float)
                or not math.isfinite(speed) or not lo <= speed <= hi):
            return {"ok": False, "message": f"yaw moment diagram speed: found {speed!r}, "
                                            f"expected a number of m/s in [{lo:g}, {hi:g}]"}
        car, _, message = self._variant(fields)
        if car is None:
            return {"ok": False, "message": message}
        try:
            res = ymd(car, float(speed), n=YMD_POINTS)
        except FourDofError as exc:
            return {"ok": False, "message": str(exc)}
        return clean({"ok": True, **res.to_dict()})

    def _variant(self, fields: Any) -> tuple[Vehicle | None, dict[str, Any], str]:
        """(the variant's car, its overrides, "") for the page's ``fields``, or (None, {},
        the one sentence that refuses them)."""
        try:
            overrides, errors = self.overrides(fields)
        except InputError as exc:
            return None, {}, str(exc)
        if errors:
            return None, {}, "; ".join(errors.values())
        car, errors, message = self.validate(overrides)
        if car is None:
            return None, {}, message or "; ".join(errors.values())
        return car, overrides, ""

    def _envelope(self, key: Any, car: Vehicle, speed_m_s: float, directions: int
                  ) -> tuple[Envelope, bool]:
        """(the g-g envelope of ``car`` [cache key ``key``], whether it was cached); call with
        ``self._gg_lock`` held."""
        k = (key, speed_m_s, directions)
        if k in self._gg_cache:
            self._gg_cache.move_to_end(k)
            return self._gg_cache[k], True
        env = gg_envelope(car, speed_m_s, directions)
        self._gg_cache[k] = env
        if len(self._gg_cache) > GG_CACHE_SIZE:
            self._gg_cache.popitem(last=False)
        return env, False

    def gg(self, fields: Any, speed: Any, directions: Any = GG_DIRECTIONS,
           baseline: Any = None) -> dict[str, Any]:
        """The g-g envelopes at ``speed`` [m/s] of the baseline and of the variant ``fields``
        over the same ``directions`` (``fourdof compare BASELINE --gg SPEED``'s comparison:
        both envelopes, each direction's limit and cause, the figures of merit and the
        verdict); ``{"ok": False, "message"}`` for a refused input or a failed computation.
        An envelope already computed for the same car, speed and directions is reused (the
        baseline's, when only the variant changed)."""
        t0 = time.perf_counter()
        lo, hi = SPEED_RANGE_M_S
        if (isinstance(speed, bool) or not isinstance(speed, int | float)
                or not math.isfinite(speed) or not lo <= speed <= hi):
            return {"ok": False, "message": f"g-g speed: found {show_value(speed, 40)}, "
                                            f"expected a number of m/s in [{lo:g}, {hi:g}]"}
        if (isinstance(directions, bool) or not isinstance(directions, int)
                or not 4 <= directions <= GG_MAX_DIRECTIONS or directions % 4):
            return {"ok": False, "message": f"g-g directions: found {show_value(directions, 40)}"
                                            f", expected a multiple of 4 from 4 to "
                                            f"{GG_MAX_DIRECTIONS}"}
        car, overrides, message = self._variant(fields)
        if car is None:
            return {"ok": False, "message": message}
        base, refused, base_key = self.baseline(baseline)
        if base is None:
            return {"ok": False, "message": refused or "baseline refused"}
        car_key = (("fields", tuple(sorted((k, repr(v)) for k, v in overrides.items())))
                   if overrides else None)
        speed = float(speed)
        try:
            with self._gg_lock:
                eb, hit_b = self._envelope(base_key, base, speed, directions)
                ec, hit_c = self._envelope(car_key, car, speed, directions)
        except FourDofError as exc:
            return {"ok": False, "message": f"g-g at {speed:g} m/s not computed: {exc}"}
        except Exception as exc:  # a bug, but the page must keep its other results
            return {"ok": False, "message": f"g-g at {speed:g} m/s not computed: internal "
                                            f"error {exc!r}"}
        cmp = EnvelopeComparison(eb, ec, changes={k: str(v) for k, v in overrides.items()})
        d = cmp.to_dict()
        out = {"ok": True, "speed_m_s": speed, "directions": directions,
               "base_name": base.name, "edited_name": car.name,
               "overrides": {k: str(v) for k, v in overrides.items()},
               "verdict": d["verdict"], "metrics": d["metrics"], "rows": d["directions"],
               "base": _gg_points(eb), "edited": _gg_points(ec),
               "solves": (0 if hit_b else eb.solves) + (0 if hit_c else ec.solves),
               "cached": hit_b and hit_c, "compute_s": time.perf_counter() - t0}
        return clean(out)


def _gg_points(env: Envelope) -> dict[str, Any]:
    """What the page draws of one envelope: per direction θ [deg], a_y and a_x [g] and the
    cause (kind and sentence), with the solves and the time it took [s]."""
    return {"theta_deg": [d.theta_deg for d in env.limits],
            "ay_g": [d.ay_g for d in env.limits], "ax_g": [d.ax_g for d in env.limits],
            "rho_g": [d.rho_g for d in env.limits],
            "cause": [d.cause.kind for d in env.limits],
            "cause_text": [d.cause.text for d in env.limits],
            "solves": env.solves, "wall_time_s": env.wall_time_s}
