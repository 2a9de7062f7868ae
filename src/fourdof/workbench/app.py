"""The workbench's ASGI app (Starlette): one page, its three scripts/styles and a JSON API.

Routes:

* ``GET /`` — the page (``static/index.html``);
* ``GET /static/{name}`` — only ``app.js``, ``style.css`` and ``plotly-basic.min.js``
  (plotly.js's basic partial bundle, MIT, vendored in this package: no CDN, works
  offline); any other name is 404, so no path can reach another file. Static files
  are sent gzip-compressed when the browser accepts it, with an ``ETag`` (a repeat
  request with ``If-None-Match`` gets 304) and ``Cache-Control`` (the plotting bundle
  for a day, the page's own files revalidated each time);
* ``GET /api/setup`` — the car's editable keys (label, unit choices, SI base), grouped by
  axle and block, the other setup files of the folder and the inventory of parts;
* ``POST /api/evaluate`` ``{fields: {key: text}, test: {mode, value, ay_g}, baseline}`` —
  the audit against the baseline (``null``: the base file; ``{file: NAME}``: a setup file
  in the car's folder; ``{fields: {...}}``: another variant) with both cars' ``check``
  figures;
* ``POST /api/report`` (same body) — the HTML report of ``fourdof report BASELINE
  --compare`` for the variant, as a download;
* ``POST /api/ymd`` ``{fields, speed_m_s}`` — the variant's yaw moment diagram (``fourdof ymd``);
* ``POST /api/save`` ``{name, fields, overwrite}`` — the edited setup as a TOML beside the base.

Requests that change or compute something must be ``application/json`` (so a
foreign web page cannot send them without a CORS preflight, which this app
never grants), with an ``Origin``, when the browser sends one, equal to the
page's own; the ``Host`` header must name the address served (no DNS
rebinding). Bodies are capped at 64 kB. Nothing from a request is executed or
evaluated: values are read as TOML literals and validated by the vehicle loader.
"""

from __future__ import annotations

import gzip
import hashlib
import json
import threading
from collections.abc import Iterable
from importlib import resources
from pathlib import Path
from typing import Any

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.middleware import Middleware
from starlette.requests import Request
from starlette.responses import JSONResponse, Response
from starlette.routing import Route

from ..config import show_value
from ..errors import FourDofError, InputError
from .evaluate import GG_DIRECTIONS, GG_MAX_DIRECTIONS, Workbench
from .save import save_setup

MAX_BODY = 64 * 1024
EVALUATE_KEYS = ("fields", "test", "baseline")
#: what the page sends for the yaw moment diagram
YMD_KEYS = ("fields", "speed_m_s")
#: what the page sends for the g-g envelopes of the baseline and the active variant
GG_KEYS = ("fields", "speed_m_s", "directions", "baseline")
"""The keys of an evaluate request (what the page sends)."""
SAVE_KEYS = ("name", "fields", "overwrite")
"""The keys of a save request."""
_TYPES = {".js": "text/javascript; charset=utf-8", ".css": "text/css; charset=utf-8",
          ".html": "text/html; charset=utf-8"}
#: security headers on every response: scripts only from this server, no framing
_HEADERS = {
    "Content-Security-Policy": "default-src 'self'; script-src 'self'; style-src 'self' "
                               "'unsafe-inline'; img-src 'self' data: blob:; connect-src 'self'; "
                               "frame-ancestors 'none'; base-uri 'none'; form-action 'none'",
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "Cache-Control": "no-store",
}


#: the plotting bundle: plotly.js basic partial bundle (npm plotly.js-basic-dist-min 4.1.1, MIT)
PLOTLY_JS = "plotly-basic.min.js"
#: how long a browser may keep each static file without asking again [s] (0: revalidate)
_MAX_AGE = {PLOTLY_JS: 86400}


def static_dir() -> Path:
    return Path(str(resources.files("fourdof.workbench") / "static"))


def static_files() -> dict[str, Path]:
    """The only files the app serves under /static/, by name."""
    here = static_dir()
    return {"app.js": here / "app.js", "style.css": here / "style.css",
            PLOTLY_JS: here / PLOTLY_JS}


class StaticFile:
    """One static file held in memory with its gzip form and ETag (read once per app)."""

    def __init__(self, path: Path, max_age: int = 0) -> None:
        self.raw = path.read_bytes()
        self.gz = gzip.compress(self.raw, compresslevel=6, mtime=0)
        self.etag = '"' + hashlib.sha256(self.raw).hexdigest()[:32] + '"'
        self.media_type = _TYPES.get(path.suffix, "text/plain")
        self.cache = f"max-age={max_age}" if max_age else "no-cache"

    def response(self, request: Request) -> Response:
        headers = {**_HEADERS, "Cache-Control": self.cache, "ETag": self.etag,
                   "Vary": "Accept-Encoding"}
        if self.etag in request.headers.get("if-none-match", ""):
            return Response(status_code=304, headers=headers)
        if "gzip" in request.headers.get("accept-encoding", ""):
            headers["Content-Encoding"] = "gzip"
            return Response(self.gz, media_type=self.media_type, headers=headers)
        return Response(self.raw, media_type=self.media_type, headers=headers)


def _json(obj: Any, status: int = 200) -> JSONResponse:
    return JSONResponse(obj, status_code=status, headers=_HEADERS)


async def _body(request: Request) -> dict[str, Any] | JSONResponse:
    """The request's JSON object, or the error response that refuses it."""
    ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if ctype != "application/json":
        return _json({"ok": False, "message": "expected an application/json request"}, 415)
    origin = request.headers.get("origin")
    # exactly the page's own origin, as a browser sends it (scheme://host:port, no path)
    if origin is not None and origin != f"{request.url.scheme}://{request.url.netloc}":
        return _json({"ok": False, "message": f"requests from {origin[:80]!r} are refused"},
                     403)
    too_big = _json({"ok": False, "message": f"request larger than {MAX_BODY} bytes"}, 413)
    length = request.headers.get("content-length")
    if length is not None:
        if not (length.isascii() and length.isdigit() and len(length) <= 12):
            return _json({"ok": False, "message": "the request's Content-Length is not a "
                                                  "byte count"}, 400)
        if int(length) > MAX_BODY:
            return too_big  # refused before reading any of it
    chunks, size = [], 0
    async for chunk in request.stream():  # stops reading once past the limit
        size += len(chunk)
        if size > MAX_BODY:
            return too_big
        chunks.append(chunk)
    raw = b"".join(chunks)
    try:
        data = json.loads(raw)
    except (ValueError, UnicodeDecodeError):
        return _json({"ok": False, "message": "the request is not valid JSON"}, 400)
    except RecursionError:
        return _json({"ok": False, "message": "the request's JSON is nested too deeply, "
                                              "expected an object of fields and a test"}, 400)
    if not isinstance(data, dict):
        return _json({"ok": False, "message": "expected a JSON object"}, 400)
    return data


def request_shape_error(data: dict[str, Any]) -> str | None:
    """One sentence if an evaluate request is not shaped as the page sends it (``fields`` an
    object of strings, ``test`` an object whose ``mode`` is a string), else None. A value the
    page's user typed wrong is answered 200 with ok false; a wrong shape is a bad request."""
    unknown = _unknown_key(data, EVALUATE_KEYS)
    if unknown is not None:
        return unknown
    fields, test = data.get("fields", {}), data.get("test")
    if not isinstance(fields, dict) or not all(isinstance(v, str) for v in fields.values()):
        return "fields: expected an object of dotted key -> text (a string)"
    if not isinstance(test, dict) or not isinstance(test.get("mode"), str):
        return ("test: expected an object with mode (a string: constant_radius or "
                "constant_speed), value and ay_g")
    if not isinstance(data.get("baseline"), dict | None):
        return ("baseline: expected null (the base file), {file: NAME} or "
                "{fields: {key: text}}")
    return None


def ymd_shape_error(data: dict[str, Any]) -> str | None:
    """One sentence if a yaw-moment-diagram request has a key the page does not send or
    ``fields`` that are not an object of strings, else None."""
    unknown = _unknown_key(data, YMD_KEYS)
    if unknown is not None:
        return unknown
    fields = data.get("fields", {})
    if not isinstance(fields, dict) or not all(isinstance(v, str) for v in fields.values()):
        return "fields: expected an object of dotted key -> text (a string)"
    return None


def gg_shape_error(data: dict[str, Any]) -> str | None:
    """One sentence if a g-g request is not shaped as the page sends it (a key it does not
    send, ``fields`` not an object of strings, ``directions`` not a whole number from the
    page's selector, ``baseline`` not null or an object), else None. A speed the user typed
    wrong is an answer (422 with ok false), as the yaw moment diagram's."""
    unknown = _unknown_key(data, GG_KEYS)
    if unknown is not None:
        return unknown
    fields = data.get("fields", {})
    if not isinstance(fields, dict) or not all(isinstance(v, str) for v in fields.values()):
        return "fields: expected an object of dotted key -> text (a string)"
    n = data.get("directions", GG_DIRECTIONS)
    if (isinstance(n, bool) or not isinstance(n, int) or not 4 <= n <= GG_MAX_DIRECTIONS
            or n % 4):
        return (f"directions: found {show_value(n, 40)}, expected a multiple of 4 from 4 to "
                f"{GG_MAX_DIRECTIONS} (the page offers 8, 24 and 72)")
    if not isinstance(data.get("baseline"), dict | None):
        return ("baseline: expected null (the base file), {file: NAME} or "
                "{fields: {key: text}}")
    return None


def save_shape_error(data: dict[str, Any]) -> str | None:
    """One sentence if a save request has a key the page does not send or an ``overwrite``
    that is not true/false (a string "yes" would otherwise read as "do not overwrite")."""
    unknown = _unknown_key(data, SAVE_KEYS)
    if unknown is not None:
        return unknown
    if "overwrite" in data and not isinstance(data["overwrite"], bool):
        return (f"overwrite: found {show_value(data['overwrite'], 40)}, expected true or "
                "false")
    return None


def _unknown_key(data: dict[str, Any], known: tuple[str, ...]) -> str | None:
    extra = sorted(set(data) - set(known))
    if not extra:
        return None
    return f"found the unknown key {show_value(extra[0], 40)}, expected only {', '.join(known)}"


class HostCheck:
    """ASGI middleware: a request whose ``Host`` header is not one of ``allowed`` (exact
    ``name:port`` when the port is known, case-insensitive; ``"*"`` allows any) gets 400.
    Starlette's ``TrustedHostMiddleware`` drops the port, so a DNS-rebound page on another
    port of the same name would pass it."""

    def __init__(self, app: Any, allowed: Iterable[str]) -> None:
        self.app = app
        self.allowed = {h.lower() for h in allowed}

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        if scope["type"] in ("http", "websocket") and "*" not in self.allowed:
            host = dict(scope.get("headers") or ()).get(b"host", b"").decode("latin-1")
            if host.lower() not in self.allowed:
                await _json({"ok": False, "message": "invalid Host header"}, 400)(
                    scope, receive, send)
                return
        await self.app(scope, receive, send)


def host_names(names: Iterable[str], port: int | None) -> list[str]:
    """The ``Host`` header values of ``names`` served on ``port`` (None: the bare names)."""
    if port is None:
        return list(names)
    # a browser leaves out the default port 80 of http
    return [f"{n}:{port}" for n in names] + (list(names) if port == 80 else [])


def create_app(vehicle_path: str | Path, *,
               allowed_hosts: Iterable[str] = ("127.0.0.1", "localhost"),
               port: int | None = None, warm: bool = False) -> Starlette:
    """The workbench app for the car in ``vehicle_path`` (loads it; raises its InputError).

    ``allowed_hosts`` are the names a request's ``Host`` may give; with ``port`` (the port
    served) each must come with that port, as a browser sends it. ``warm``: start computing
    the base car's audit on the page's default test at once, in a background thread, so the
    page's first request finds it done (or waits for it, not for a second computation)."""
    wb = Workbench(vehicle_path)
    warming = None
    early: dict[str, Any] = {}  # the base's audit on the default test, once computed

    def warm_up() -> None:
        out = wb.evaluate({}, wb.setup()["default_test"])
        if out.get("ok"):
            early["evaluate"] = out

    if warm:
        warming = threading.Thread(target=warm_up, name="fourdof-workbench-warm", daemon=True)
        warming.start()
    files = {name: StaticFile(path, _MAX_AGE.get(name, 0))
             for name, path in static_files().items() if path.is_file()}
    page = StaticFile(static_dir() / "index.html")

    async def index(request: Request) -> Response:
        # the page with what it asks first already in it (the setup, and the base's audit when
        # the warm-up has it): a JSON data block, never run as a script
        data = {"setup": wb.setup(), "evaluate": early.get("evaluate")}
        text = json.dumps(data, separators=(",", ":")).replace("<", "\\u003c")
        html = page.raw.replace(b"<!--early-data-->", text.encode("utf-8"))
        headers = dict(_HEADERS)
        if "gzip" in request.headers.get("accept-encoding", ""):
            headers["Content-Encoding"] = "gzip"
            html = gzip.compress(html, compresslevel=6, mtime=0)
        return Response(html, media_type=_TYPES[".html"], headers=headers)

    async def static(request: Request) -> Response:
        f = files.get(request.path_params["name"])
        if f is None:
            return _json({"ok": False, "message": "not found"}, 404)
        return f.response(request)

    async def setup(request: Request) -> Response:
        return _json(wb.setup())

    async def evaluate(request: Request) -> Response:
        data = await _body(request)
        if isinstance(data, Response):
            return data
        shape = request_shape_error(data)
        if shape is not None:  # not what the page sends: a malformed request
            return _json({"ok": False, "errors": {}, "message": shape}, 400)
        out = await run_in_threadpool(wb.evaluate, data.get("fields", {}), data.get("test"),
                                      data.get("baseline"))
        # a refused value or a failed point is an answer, not a failed request: 200 with ok false
        return _json(out)

    async def save(request: Request) -> Response:
        data = await _body(request)
        if isinstance(data, Response):
            return data
        shape = save_shape_error(data)
        if shape is not None:
            return _json({"ok": False, "errors": {}, "message": shape}, 400)
        try:
            overrides, errors = wb.overrides(data.get("fields", {}))
        except InputError as exc:
            return _json({"ok": False, "errors": {}, "message": str(exc)}, 422)
        if not errors:
            car, errors, message = wb.validate(overrides)
            if car is None:
                return _json({"ok": False, "errors": errors, "message": message}, 422)
        if errors:
            return _json({"ok": False, "errors": errors, "message": None}, 422)
        try:
            path = await run_in_threadpool(save_setup, wb.path, data.get("name"), overrides,
                                           overwrite=data.get("overwrite") is True)
        except FourDofError as exc:
            exists = "confirm to overwrite" in str(exc)
            return _json({"ok": False, "message": str(exc), "exists": exists},
                         409 if exists else 422)
        replaced = path == wb.path
        if replaced:  # the base itself was replaced (confirmed): it is the new base
            await run_in_threadpool(wb.reload)
        return _json({"ok": True, "name": path.name, "edits": len(overrides),
                      "base_replaced": replaced})

    async def report(request: Request) -> Response:
        data = await _body(request)
        if isinstance(data, Response):
            return data
        shape = request_shape_error(data)
        if shape is not None:  # the same body as an evaluation
            return _json({"ok": False, "errors": {}, "message": shape}, 400)
        html, message = await run_in_threadpool(wb.report, data.get("fields", {}),
                                                data.get("test"), data.get("baseline"))
        if html is None:
            return _json({"ok": False, "message": message}, 422)
        return Response(html, media_type="text/html; charset=utf-8",
                        headers={**_HEADERS, "Content-Disposition":
                                 'attachment; filename="fourdof_report.html"'})

    async def analysis(request: Request, shape_error, call) -> Response:
        """An on-request analysis of the variant (the diagram, the g-g): the body's shape
        checked (400), then ``call(body)`` in a worker thread (its refusal a 422)."""
        data = await _body(request)
        if isinstance(data, Response):
            return data
        shape = shape_error(data)
        if shape is not None:
            return _json({"ok": False, "message": shape}, 400)
        out = await run_in_threadpool(call, data)
        return _json(out, 200 if out["ok"] else 422)

    async def yaw_moment(request: Request) -> Response:
        return await analysis(request, ymd_shape_error, lambda d: wb.yaw_moment_diagram(
            d.get("fields", {}), d.get("speed_m_s")))

    async def gg(request: Request) -> Response:
        return await analysis(request, gg_shape_error, lambda d: wb.gg(
            d.get("fields", {}), d.get("speed_m_s"), d.get("directions", GG_DIRECTIONS),
            d.get("baseline")))

    routes = [Route("/", index), Route("/static/{name}", static), Route("/api/setup", setup),
              Route("/api/evaluate", evaluate, methods=["POST"]),
              Route("/api/save", save, methods=["POST"]),
              Route("/api/report", report, methods=["POST"]),
              Route("/api/ymd", yaw_moment, methods=["POST"]),
              Route("/api/gg", gg, methods=["POST"])]
    app = Starlette(routes=routes,
                    middleware=[Middleware(HostCheck, allowed=host_names(allowed_hosts, port))])
    app.state.workbench = wb
    app.state.warming = warming  # the warm-up thread (join it to wait for the base's audit)
    return app
