"""How many students one machine serves: ``python -m kviewer.web.bench [N ...]``.

Starts ``kviewer web`` and N simulated students through its one address, each with a
scene of its own. A student speaks the page's own protocol (wslink over the websocket,
msgpack): it greets, reads the state, then drags the lambda slider (one value every
0.1 s for 2 s, as a browser sends them while the thumb moves), pauses 3 s, and again;
it fetches every array of each new scene as vtk.js does, so the server does all the
work a browser makes it do (only the drawing, which the students' own machines do, is
left out). Measured per drag: the time from the drag's first value to the first new
frame, and from its last value to the frame that shows it (the slider "answering").
A class of N is served when the 90th percentile of both is under 0.5 s.

Prints one line per N (median and 90th percentile, frames per student and second, CPU
of the machine) and the largest N served.
"""

from __future__ import annotations

import asyncio
import math
import os
import random
import signal
import statistics
import subprocess
import sys
import time

import msgpack
from aiohttp import ClientSession, CookieJar, WSMsgType

__all__ = ["main", "student"]

STEP_S, DRAG_S, PAUSE_S = 0.1, 2.0, 3.0
AIM_S = 0.5


class _Wire:
    """A minimal wslink client: calls, and the state the server publishes."""

    def __init__(self, ws) -> None:
        self.ws, self.n, self.calls = ws, 0, {}
        self.on_state = None

    async def call(self, method: str, *args, wait: bool = True):
        self.n += 1
        rid = f"{'system' if method == 'wslink.hello' else 'rpc'}:c0:{self.n}"
        data = msgpack.packb({"wslink": "1.0", "id": rid, "method": method, "args": list(args)})
        head = (
            int.from_bytes(os.urandom(4), "little").to_bytes(4, "little")
            + (0).to_bytes(4, "little")
            + len(data).to_bytes(4, "little")
        )
        fut = asyncio.get_running_loop().create_future()
        self.calls[rid] = fut
        await self.ws.send_bytes(head + data)
        return await fut if wait else None

    async def listen(self) -> None:
        parts: dict[bytes, list[bytes]] = {}
        async for msg in self.ws:
            if msg.type != WSMsgType.BINARY:
                break
            key, total = msg.data[:4], int.from_bytes(msg.data[8:12], "little")
            got = parts.setdefault(key, [])
            got.append(msg.data)
            if sum(len(c) - 12 for c in got) < total:
                continue
            del parts[key]
            got.sort(key=lambda c: int.from_bytes(c[4:8], "little"))
            m = msgpack.unpackb(b"".join(c[12:] for c in got))
            rid = str(m.get("id", ""))
            if rid in self.calls:
                fut = self.calls.pop(rid)
                if not fut.done():
                    fut.set_result(m.get("result"))
            elif rid.startswith("publish:trame.state.topic") and self.on_state:
                self.on_state(m.get("result") or {})


def _hashes(tree, out: set) -> set:
    if isinstance(tree, dict):
        for k, v in tree.items():
            if k == "hash" and isinstance(v, str):
                out.add(v)
            else:
                _hashes(v, out)
    elif isinstance(tree, list):
        for v in tree:
            _hashes(v, out)
    return out


async def student(
    url: str, seconds: float, results: list, seed: int, class_in: asyncio.Barrier
) -> None:
    """One student's session (see the module docstring); appends (first, last) latencies
    of each drag and the frame rate to ``results``. Starts dragging once the whole class
    (``class_in``) has its page."""
    rng = random.Random(seed)
    async with ClientSession(cookie_jar=CookieJar(unsafe=True)) as http:  # 127.0.0.1
        async with http.get(url) as r:
            await r.read()
        if r.status != 200:
            results.append(("refused", r.status))
            await class_in.wait()
            return
        async with http.ws_connect(url.rstrip("/") + "/ws", max_msg_size=0) as ws:
            wire = _Wire(ws)
            listener = asyncio.ensure_future(wire.listen())
            await wire.call("wslink.hello", {"secret": "wslink-secret"})
            await wire.call("trame.state.get")
            have: set = set()
            frames: list[tuple[float, str]] = []
            fetches: list[asyncio.Task] = []

            def on_state(changes: dict) -> None:
                if "lam_text" in changes:
                    frames.append((time.monotonic(), changes["lam_text"]))
                scene = changes.get("scene_kview")
                if scene is not None:
                    for h in _hashes(scene, set()) - have:
                        have.add(h)
                        call = wire.call("viewport.geometry.array.get", h, True)
                        fetches.append(asyncio.ensure_future(call))

            wire.on_state = on_state
            await class_in.wait()
            await asyncio.sleep(rng.uniform(0, DRAG_S + PAUSE_S))
            end = time.monotonic() + seconds
            t = 0.0
            while time.monotonic() < end:
                start, sent = time.monotonic(), []
                direction = 1 if t < 0.5 else -1
                for _ in range(int(DRAG_S / STEP_S)):
                    t = min(max(t + direction * rng.uniform(0.01, 0.03), -1.0), 1.0)
                    await wire.call(
                        "trame.state.update", [{"key": "lam_t", "value": t}], wait=False
                    )
                    sent.append((time.monotonic(), f"λ = {10**t:.3g}"))
                    await asyncio.sleep(STEP_S)
                last_at, last_text = sent[-1]
                deadline = time.monotonic() + 10.0
                while time.monotonic() < deadline:
                    if any(text == last_text and at >= last_at for at, text in frames):
                        break
                    await asyncio.sleep(0.01)
                first = next((at - start for at, _ in frames if at > start), math.inf)
                answer = next(
                    (at - last_at for at, text in frames if at >= last_at and text == last_text),
                    math.inf,
                )
                n_frames = sum(1 for at, _ in frames if at > start)
                results.append((first, answer, n_frames / (time.monotonic() - start)))
                await asyncio.sleep(PAUSE_S)
            for f in fetches:
                f.cancel()
            listener.cancel()


def _cpu() -> tuple[float, float]:
    with open("/proc/stat") as fh:
        v = [float(x) for x in fh.readline().split()[1:]]
    return sum(v) - v[3] - v[4], sum(v)


def _pct(values: list[float], q: float) -> float:
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))] if values else math.nan


async def run_class(url: str, n: int, seconds: float) -> dict:
    results: list = []
    class_in = asyncio.Barrier(n + 1)  # the class logs in first (scenes take seconds)
    # a student that fails still lets the class start (and its failure is raised below)
    students = [
        asyncio.ensure_future(student(url, seconds, results, k, class_in)) for k in range(n)
    ]
    await class_in.wait()
    busy0, all0 = _cpu()
    await asyncio.gather(*students)
    busy1, all1 = _cpu()
    drags = [r for r in results if r[0] != "refused"]
    first = [r[0] for r in drags]
    answer = [r[1] for r in drags]
    return {
        "n": n,
        "drags": len(drags),
        "refused": len(results) - len(drags),
        "first_p50": _pct(first, 0.5),
        "first_p90": _pct(first, 0.9),
        "answer_p50": _pct(answer, 0.5),
        "answer_p90": _pct(answer, 0.9),
        "fps": statistics.mean(r[2] for r in drags) if drags else 0.0,
        "cpu": (busy1 - busy0) / max(all1 - all0, 1.0),
    }


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    sizes = [int(a) for a in argv] or [1, 2, 4, 6, 8, 10, 12]
    served = 0
    print(
        f"{os.cpu_count()} cores; drag {DRAG_S:g} s at {1 / STEP_S:g} values/s, pause {PAUSE_S:g} s"
    )
    for n in sizes:
        proc = subprocess.Popen(
            [sys.executable, "-m", "kviewer", "web", "--port", "0", "--preset", "generic",
             "--max-sessions", str(n + 1)],
            stdout=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        try:
            url = proc.stdout.readline().strip()
            r = asyncio.run(
                run_class(url, n, seconds=float(os.environ.get("KVIEWER_BENCH_SECONDS", 30)))
            )
        finally:
            proc.send_signal(signal.SIGTERM)
            proc.wait(30)
        ok = r["first_p90"] < AIM_S and r["answer_p90"] < AIM_S and not r["refused"]
        served = n if ok else served
        print(
            f"students {n:3d}: first frame p50 {r['first_p50']:.2f} s p90 {r['first_p90']:.2f} s;"
            f" answer p50 {r['answer_p50']:.2f} s p90 {r['answer_p90']:.2f} s;"
            f" {r['fps']:.1f} frames/s each while dragging; CPU {100 * r['cpu']:.0f} %;"
            f" {r['drags']} drags {'ok' if ok else 'too slow'}",
            flush=True,
        )
        if not ok:
            break
    print(f"served with the slider answering within {AIM_S} s: {served} students")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
