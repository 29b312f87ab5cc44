"""Run a call under a time and a memory bound, so that a blow-up fails a test instead of
the machine. The bound is ``memory`` bytes of address space beyond what the process maps
when the call starts.

:func:`bounded` forks: the child sets ``RLIMIT_AS`` (address space) and runs the call, the
parent waits at most ``seconds`` and kills it otherwise. numpy, scipy and numba need
virtual memory beyond what they touch: a whole solve (net and smooth reference, n = 256,
one Baecklund step) peaks near 0.6 GiB of address space on this machine, and the smooth
reference may use up to its budget (SMOOTH_MAX_BYTES, 2 GiB) on top, so 3 GiB leaves
room for every solve kviewer accepts and none for one that allocates without asking.

:class:`Worker` runs many small calls under the same bounds in one forked child, one
after another (the property tests' hundreds of formulas: a fork a call cost 15 of the 16 ms
each took, the child copying the pages its refcounts touch).
"""

from __future__ import annotations

import os
import pickle
import resource
import select
import signal
import time
import traceback
from collections.abc import Callable
from typing import Any

MEMORY_LIMIT = 3 * 2**30


def _address_space() -> int:
    """Bytes of address space this process maps now (VmSize)."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    return 0


class Outcome:
    """What the bounded call gave: ``value`` or the ValueError's ``message``."""

    def __init__(self, kind: str, value: Any, seconds: float) -> None:
        self.kind, self.value, self.seconds = kind, value, seconds

    @property
    def refused(self) -> bool:
        return self.kind == "ValueError"

    def __repr__(self) -> str:
        return f"Outcome({self.kind}, {str(self.value)[:200]!r}, {self.seconds:.2f} s)"


def bounded(
    fn: Callable[..., Any],
    *args: Any,
    seconds: float = 20.0,
    memory: int = MEMORY_LIMIT,
    **kwargs: Any,
) -> Outcome:
    """``fn(*args, **kwargs)`` in a forked child under ``memory`` bytes of address space.

    Returns an :class:`Outcome` of kind "ok" (the value, pickled back) or "ValueError"
    (the message). Anything else fails the test: another exception (MemoryError
    included), a crash, or running past ``seconds``.
    """
    r, w = os.pipe()
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:  # the child: never returns into pytest
        status = 0
        try:
            os.close(r)
            # on top of what the process already maps: after the GUI tests a pytest process
            # holds Qt, VTK and thread arenas that have nothing to do with the call
            limit = _address_space() + memory
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
            _write(w, pickle.dumps(_run(fn, args, kwargs)))
        except BaseException:  # noqa: BLE001
            status = 3
        finally:
            os._exit(status)
    os.close(w)
    try:
        reply = _read(r, time.monotonic() + seconds)
    except TimeoutError:
        os.kill(pid, signal.SIGKILL)
        raise AssertionError(f"{_name(fn)}{_args(args)} ran past {seconds} s") from None
    finally:
        os.close(r)
        _, status = os.waitpid(pid, 0)
    if reply is None:
        raise AssertionError(f"{_name(fn)}{_args(args)} crashed (wait status {status})")
    return _outcome(fn, args, *pickle.loads(reply), time.perf_counter() - t0)


def _outcome(fn: Callable, args: tuple, kind: str, value: Any, elapsed: float) -> Outcome:
    if kind not in ("ok", "ValueError"):
        raise AssertionError(f"{_name(fn)}{_args(args)} raised {kind}: {value}")
    return Outcome(kind, value, elapsed)


def _run(fn: Callable, args: tuple, kwargs: dict) -> tuple[str, Any]:
    try:
        return "ok", fn(*args, **kwargs)
    except ValueError as exc:
        return "ValueError", str(exc)
    except BaseException as exc:  # noqa: BLE001 - reported to the parent
        return type(exc).__name__, f"{exc!r}\n{traceback.format_exc()}"


def _write(fd: int, data: bytes) -> None:
    view = memoryview(len(data).to_bytes(8, "little") + data)
    while view:
        view = view[os.write(fd, view) :]


def _read(fd: int, deadline: float | None = None) -> bytes | None:
    """One message written by :func:`_write`; None at the end of the pipe; TimeoutError
    past ``deadline`` (time.monotonic)."""
    data, want = b"", 8
    while len(data) < want:
        if deadline is not None:
            ready, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
            if not ready:
                raise TimeoutError
        chunk = os.read(fd, min(want - len(data), 1 << 20))
        if not chunk:
            return None
        data += chunk
        if want == 8 and len(data) == 8:
            data, want = b"", int.from_bytes(data, "little")
    return data


class Worker:
    """``worker(fn, *args, seconds=..)``: :func:`bounded`'s call and checks, in one child
    kept for the next call. A call past ``seconds`` or a crash kills it and fails the
    test; the next call forks a new child. ``close()`` ends it."""

    def __init__(self, memory: int = MEMORY_LIMIT) -> None:
        self.memory = memory
        self.pid: int | None = None

    def _start(self) -> None:
        req_r, req_w = os.pipe()
        res_r, res_w = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: serves calls until its pipe closes, never returns
            try:
                os.close(req_w)
                os.close(res_r)
                limit = _address_space() + self.memory
                resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
                while (request := _read(req_r)) is not None:
                    fn, args, kwargs = pickle.loads(request)
                    _write(res_w, pickle.dumps(_run(fn, args, kwargs)))
            finally:
                os._exit(0)
        os.close(req_r)
        os.close(res_w)
        self.pid, self._to, self._from = pid, req_w, res_r

    def __call__(self, fn: Callable, *args: Any, seconds: float = 20.0, **kwargs: Any) -> Outcome:
        if self.pid is None:
            self._start()
        t0 = time.perf_counter()
        _write(self._to, pickle.dumps((fn, args, kwargs)))
        try:
            reply = _read(self._from, time.monotonic() + seconds)
        except TimeoutError:
            self.close()
            raise AssertionError(f"{_name(fn)}{_args(args)} ran past {seconds} s") from None
        if reply is None:
            self.close()
            raise AssertionError(f"{_name(fn)}{_args(args)} crashed")
        return _outcome(fn, args, *pickle.loads(reply), time.perf_counter() - t0)

    def close(self) -> None:
        if self.pid is not None:
            os.close(self._to)
            os.close(self._from)
            os.kill(self.pid, signal.SIGKILL)
            os.waitpid(self.pid, 0)
            self.pid = None


def _name(fn: Callable) -> str:
    return getattr(fn, "__name__", repr(fn))


def _args(args: tuple) -> str:
    text = repr(args)
    return text if len(text) < 300 else text[:300] + "...)"
