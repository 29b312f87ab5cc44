"""The front server: one address for a class, one scene process per browser.

A trame server shares one state among all its clients, so every browser gets a process
of its own (:mod:`kviewer.web.child`, a trame server on a free port of 127.0.0.1). The
front server (aiohttp, which trame already uses) is the only thing a browser reaches:

* A browser without a scene that asks for the page is given one: a cookie names its
  scene, and every request and the websocket of that browser are proxied to it. One
  scene is kept started and waiting (it takes seconds to start), so a student does not
  wait for it; more than ``max_sessions`` scenes are refused with a page that says so.
* Only GET and HEAD requests and the page's websocket are passed on. Every message a
  browser sends on the websocket is read (wslink's chunks, msgpack) and passed on only
  if it calls a method of :data:`ALLOWED` (the page's state, its named triggers, the 3D
  view's arrays): nothing but the scene's own actions can be triggered from a page. A
  browser may send at most a few MiB in a burst (an upload is at most 1 MiB).
* A scene whose browser has been gone (no websocket) for ``idle`` seconds is ended; a
  browser that comes back later gets a new scene.
* SIGTERM or SIGINT (Ctrl+C) end every scene (their standard input is closed, which ends
  them at once; SIGKILL after two seconds) and then the server.
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import secrets
import signal
import socket
import sys
import time
from dataclasses import dataclass, field

import msgpack
from aiohttp import ClientSession, ClientTimeout, WSMsgType, web

from .child import READY
from .rules import TRIGGERS

__all__ = ["COOKIE", "Front", "serve"]

COOKIE = "kviewer-scene"
START_TIMEOUT = 180.0  # seconds a scene may take to start (a loaded 2-core machine)
BURST_BYTES = 4 * 2**20  # what a browser may send at once over its websocket
REFILL_BYTES = 256 * 2**10  # ... and per second after that
PAGES = ("/", "/index.html")
# what a page may call: wslink's greeting, trame's state and named triggers, the page's
# own life cycle, the local view's geometry; not the server's life cycle (on_server_*),
# nor the server-side rendering and camera of remote views
ALLOWED = {
    "wslink.hello",
    "trame.state.get",
    "trame.state.update",
    "trame.trigger",
    "trame.error.client",
    "trame.lifecycle.update",
    "viewport.geometry.array.get",
}
LIFE_CYCLE = ("client_connected", "client_unmounted", "client_exited")  # the page's own
HEADER = 12  # a wslink chunk: message id, offset, total size (uint32 each)
PASSED_HEADERS = ("Content-Type", "Content-Encoding", "Cache-Control", "ETag", "Last-Modified")


@dataclass
class Scene:
    """One browser's scene process."""

    proc: asyncio.subprocess.Process
    port: int
    sockets: int = 0
    last_seen: float = field(default_factory=time.monotonic)
    drain: asyncio.Task | None = None

    @property
    def alive(self) -> bool:
        return self.proc.returncode is None


class Front:
    """The front server's state: scenes by cookie, the spare, the limits."""

    def __init__(self, session_json: str, max_sessions: int = 8, idle: float = 600.0) -> None:
        if max_sessions < 1:
            raise ValueError("--max-sessions must be at least 1")
        if not idle > 0:
            raise ValueError("--idle must be a positive number of seconds")
        self.session_json = session_json.replace("\n", " ")
        self.max_sessions = int(max_sessions)
        self.idle = float(idle)
        self.scenes: dict[str, Scene] = {}
        self._spare: asyncio.Task | None = None
        self._starting = 0
        self._stopping = False
        self._client: ClientSession | None = None

    # --- scene processes ---------------------------------------------------------------
    async def _spawn(self) -> Scene:
        proc = await asyncio.create_subprocess_exec(
            sys.executable,
            "-m",
            "kviewer.web.child",
            stdin=asyncio.subprocess.PIPE,
            stdout=asyncio.subprocess.PIPE,
            start_new_session=True,  # Ctrl+C in the terminal reaches the front only
        )
        proc.stdin.write(self.session_json.encode() + b"\n")
        await proc.stdin.drain()
        try:
            while True:
                line = await asyncio.wait_for(proc.stdout.readline(), START_TIMEOUT)
                if not line:
                    raise RuntimeError(f"a scene process ended while starting ({proc.returncode})")
                word, _, port = line.decode(errors="replace").strip().partition(" ")
                if word == READY:
                    break
        except BaseException:
            await _end(proc)
            raise
        scene = Scene(proc, int(port))
        scene.drain = asyncio.get_running_loop().create_task(_drain(proc))
        return scene

    def _top_up(self) -> None:
        """Keep one scene started and waiting, within the cap."""
        if self._stopping or self._spare is not None:
            return
        if len(self.scenes) + self._starting < self.max_sessions:
            self._spare = asyncio.get_running_loop().create_task(self._spawn())

    async def _assign(self) -> str | None:
        """A new scene for a new browser (its cookie), or None at the cap."""
        self._reap_dead()
        if len(self.scenes) + self._starting >= self.max_sessions:
            return None
        self._starting += 1
        try:
            task, self._spare = self._spare, None
            if task is None or (task.done() and task.exception() is not None):
                task = asyncio.get_running_loop().create_task(self._spawn())
            scene = await task
        finally:
            self._starting -= 1
        # its browser's idle time starts now: a spare that waited longer than ``idle``
        # was ended by the reaper while its first page was loading
        scene.last_seen = time.monotonic()
        token = secrets.token_urlsafe(24)
        self.scenes[token] = scene
        self._top_up()
        return token

    def _reap_dead(self) -> None:
        for token, scene in list(self.scenes.items()):
            if not scene.alive:
                del self.scenes[token]

    async def reaper(self) -> None:
        """End the scenes whose browsers have been gone for ``idle`` seconds."""
        while not self._stopping:
            await asyncio.sleep(min(5.0, self.idle / 4))
            await self.reap()

    async def reap(self) -> None:
        """End the scenes that died or whose browsers have been gone for ``idle``
        seconds, and start a spare."""
        now = time.monotonic()
        for token, scene in list(self.scenes.items()):
            if not scene.alive or (scene.sockets == 0 and now - scene.last_seen > self.idle):
                del self.scenes[token]
                await _end(scene.proc)
        self._top_up()

    async def stop(self) -> None:
        self._stopping = True
        procs = [s.proc for s in self.scenes.values()]
        self.scenes.clear()
        if self._spare is not None:
            self._spare.cancel()
            with contextlib.suppress(BaseException):
                procs.append((await self._spare).proc)
        await asyncio.gather(*(_end(p) for p in procs))
        if self._client is not None:
            await self._client.close()

    # --- requests ----------------------------------------------------------------------
    @property
    def client(self) -> ClientSession:
        if self._client is None:
            self._client = ClientSession(auto_decompress=False, timeout=ClientTimeout(total=120))
        return self._client

    async def handle(self, request: web.Request) -> web.StreamResponse:
        token = request.cookies.get(COOKIE, "")
        scene = self.scenes.get(token)
        if scene is not None and not scene.alive:
            del self.scenes[token]
            scene = None
        if request.method not in ("GET", "HEAD"):
            return web.Response(status=405, text="kviewer: not allowed\n")
        if request.path == "/ws":
            if scene is None:
                return web.Response(status=403, text="kviewer: no scene (reload the page)\n")
            return await self._proxy_ws(request, scene)
        set_cookie = None
        if scene is None:
            if request.path not in PAGES:
                raise web.HTTPSeeOther("/")
            try:
                set_cookie = await self._assign()
            except (TimeoutError, OSError, RuntimeError) as exc:
                print(f"kviewer web: a scene did not start: {exc}", file=sys.stderr, flush=True)
                return web.Response(status=500, text=f"kviewer: the scene did not start ({exc})\n")
            if set_cookie is None:
                return _full_page(self.max_sessions, self.idle)
            scene = self.scenes[set_cookie]
        response = await self._proxy_http(request, scene)
        if set_cookie is not None:
            response.set_cookie(COOKIE, set_cookie, httponly=True, samesite="Strict", path="/")
        return response

    async def _proxy_http(self, request: web.Request, scene: Scene) -> web.Response:
        # the page itself at "/" (the scene would redirect, and a client without cookies
        # would come back as a new browser)
        path = "/index.html" if request.path == "/" else request.rel_url
        url = f"http://127.0.0.1:{scene.port}{path}"
        headers = {}
        if "Accept-Encoding" in request.headers:
            headers["Accept-Encoding"] = request.headers["Accept-Encoding"]
        try:
            async with self.client.request(
                request.method, url, headers=headers, allow_redirects=False
            ) as r:
                body = await r.read()
                out = {k: r.headers[k] for k in PASSED_HEADERS if k in r.headers}
                if "Location" in r.headers:
                    out["Location"] = r.headers["Location"]
                if "Content-Disposition" in r.headers:
                    out["Content-Disposition"] = r.headers["Content-Disposition"]
                return web.Response(status=r.status, body=body, headers=out)
        except OSError as exc:
            return web.Response(status=502, text=f"kviewer: the scene did not answer ({exc})\n")

    async def _proxy_ws(self, request: web.Request, scene: Scene) -> web.WebSocketResponse:
        browser = web.WebSocketResponse(max_msg_size=BURST_BYTES, autoping=True, heartbeat=None)
        await browser.prepare(request)
        scene.sockets += 1
        try:
            async with self.client.ws_connect(
                f"http://127.0.0.1:{scene.port}/ws", max_msg_size=0, autoping=True
            ) as child:
                await _pipe_both(browser, child)
        except OSError:
            pass
        finally:
            scene.sockets -= 1
            scene.last_seen = time.monotonic()
            await browser.close()
        return browser


def allowed(message: object) -> bool:
    """Whether a page's wslink message (an RPC) calls what a page may call."""
    if not isinstance(message, dict) or message.get("method") not in ALLOWED:
        return False
    names = {"trame.trigger": TRIGGERS, "trame.lifecycle.update": LIFE_CYCLE}.get(message["method"])
    if names is not None:
        args = message.get("args")
        return isinstance(args, list) and bool(args) and args[0] in names
    return True


class _Messages:
    """The page's chunks, held until their message is whole and judged."""

    def __init__(self) -> None:
        self.pending: dict[bytes, list[bytes]] = {}

    def add(self, chunk: bytes) -> tuple[list[bytes], object] | None:
        """The chunks of a whole message and the message, or None while it is partial."""
        if len(chunk) < HEADER:
            raise ValueError("not a wslink chunk")
        key = chunk[:4]
        total = int.from_bytes(chunk[8:12], "little")
        if total > BURST_BYTES:
            raise ValueError("message too large")
        parts = self.pending.setdefault(key, [])
        parts.append(chunk)
        if sum(len(c) - HEADER for c in parts) < total:
            return None
        del self.pending[key]
        parts.sort(key=lambda c: int.from_bytes(c[4:8], "little"))
        return parts, msgpack.unpackb(b"".join(c[HEADER:] for c in parts))


async def _pipe_both(browser: web.WebSocketResponse, child) -> None:
    budget = [float(BURST_BYTES), time.monotonic()]
    messages = _Messages()

    async def up() -> None:  # browser -> scene, within the byte budget
        async for msg in browser:
            if msg.type not in (WSMsgType.BINARY, WSMsgType.TEXT):
                break
            now = time.monotonic()
            budget[0] = min(BURST_BYTES, budget[0] + (now - budget[1]) * REFILL_BYTES)
            budget[1] = now
            budget[0] -= len(msg.data)
            if budget[0] < 0 or msg.type != WSMsgType.BINARY:
                await browser.close(code=1008, message=b"not allowed")
                break
            try:
                whole = messages.add(msg.data)
            except (ValueError, msgpack.UnpackException):
                await browser.close(code=1008, message=b"not allowed")
                break
            if whole is None:
                continue
            chunks, message = whole
            if not allowed(message):
                method = message.get("method") if isinstance(message, dict) else None
                print(f"kviewer web: refused a call of {str(method)[:60]!r}", file=sys.stderr)
                continue
            for c in chunks:
                await child.send_bytes(c)

    async def down() -> None:  # scene -> browser
        async for msg in child:
            if msg.type == WSMsgType.BINARY:
                await browser.send_bytes(msg.data)
            elif msg.type == WSMsgType.TEXT:
                await browser.send_str(msg.data)
            else:
                break

    tasks = [asyncio.ensure_future(up()), asyncio.ensure_future(down())]
    try:
        await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
    finally:
        for t in tasks:
            t.cancel()
        with contextlib.suppress(BaseException):
            await asyncio.gather(*tasks, return_exceptions=True)
        await child.close()


async def _drain(proc: asyncio.subprocess.Process) -> None:
    """Read what a scene writes on stdout (a full pipe would stop it)."""
    with contextlib.suppress(Exception):
        while await proc.stdout.read(65536):
            pass


async def _end(proc: asyncio.subprocess.Process) -> None:
    """End a scene process: its stdin closed (it exits at once), SIGTERM, then SIGKILL."""
    if proc.returncode is not None:
        return
    with contextlib.suppress(Exception):
        proc.stdin.close()
    with contextlib.suppress(ProcessLookupError):
        proc.terminate()
    try:
        await asyncio.wait_for(proc.wait(), 2.0)
    except TimeoutError:
        with contextlib.suppress(ProcessLookupError):
            proc.kill()
        await proc.wait()


def _full_page(cap: int, idle: float) -> web.Response:
    minutes = max(1, round(idle / 60))
    text = (
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>"
        "<title>kviewer: the class is full</title></head>"
        "<body style='font-family: sans-serif; max-width: 38em; margin: 4em auto;'>"
        "<h1>The class is full</h1>"
        f"<p>This kviewer serves {cap} students at a time, and all places are taken.</p>"
        f"<p>A place frees up {minutes} minute{'s' if minutes > 1 else ''} after a student "
        "closes their page. Please try again in a few minutes, or ask your teacher.</p>"
        "</body></html>"
    )
    return web.Response(
        status=503, text=text, content_type="text/html", headers={"Retry-After": "60"}
    )


def _url(host: str, port: int) -> str:
    shown = socket.gethostname() if host in ("0.0.0.0", "::", "") else host
    if ":" in shown:
        shown = f"[{shown}]"
    return f"http://{shown}:{port}/"


def serve(
    session_json: str,
    host: str = "127.0.0.1",
    port: int = 8080,
    max_sessions: int = 8,
    idle: float = 600.0,
) -> int:
    """Run the front server until SIGTERM or SIGINT; prints its URL first (flushed)."""
    front = Front(session_json, max_sessions, idle)

    async def main() -> None:
        loop = asyncio.get_running_loop()
        stop = asyncio.Event()
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(sig, stop.set)
        app = web.Application(client_max_size=2**16)
        app.router.add_route("*", "/{tail:.*}", front.handle)
        runner = web.AppRunner(app, handle_signals=False, access_log=None, shutdown_timeout=1.0)
        await runner.setup()
        site = web.TCPSite(runner, host, port, reuse_address=True)
        try:
            await site.start()
        except OSError as exc:
            await runner.cleanup()
            raise OSError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None
        bound = runner.addresses[0][1]  # the port chosen for --port 0
        print(_url(host, bound), flush=True)
        if host not in ("127.0.0.1", "localhost", "::1"):
            print(
                f"kviewer web: listening on {host}: anyone who can reach this machine can "
                "open it (there is no login)",
                file=sys.stderr,
                flush=True,
            )
        front._top_up()
        reaper = loop.create_task(front.reaper())
        await stop.wait()
        reaper.cancel()
        await front.stop()
        await runner.cleanup()

    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    asyncio.run(main())
    return 0
