"""Run a call under a time and a memory bound, so that a blow-up fails a test instead of
the machine. The bound is ``memory`` bytes of address space beyond what the process maps
when the call starts.

:func:`bounded` forks: the child sets ``RLIMIT_AS`` (address space) and runs the call, the
parent waits at most ``seconds`` and kills it otherwise. numpy, scipy and numba need
virtual memory beyond what they touch: a whole solve (net and smooth reference, n = 256,
one Baecklund step) peaks near 0.6 GiB of address space on this machine, and the smooth
reference may use up to its budget (SMOOTH_MAX_BYTES, 2 GiB) on top, so 3 GiB leaves
room for every solve kviewer accepts and none for one that allocates without asking.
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
            try:
                result = ("ok", fn(*args, **kwargs))
            except ValueError as exc:
                result = ("ValueError", str(exc))
            except BaseException as exc:  # noqa: BLE001 - reported to the parent
                result = (type(exc).__name__, f"{exc!r}\n{traceback.format_exc()}")
            data = pickle.dumps(result)
            view = memoryview(data)
            while view:
                view = view[os.write(w, view) :]
        except BaseException:  # noqa: BLE001
            status = 3
        finally:
            os._exit(status)
    os.close(w)
    chunks = []
    try:
        deadline = time.monotonic() + seconds
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                os.kill(pid, signal.SIGKILL)
                raise AssertionError(f"{_name(fn)}{_args(args)} ran past {seconds} s")
            ready, _, _ = select.select([r], [], [], left)
            if ready:
                chunk = os.read(r, 1 << 20)
                if not chunk:
                    break
                chunks.append(chunk)
    finally:
        os.close(r)
        _, status = os.waitpid(pid, 0)
    elapsed = time.perf_counter() - t0
    if not chunks:
        raise AssertionError(f"{_name(fn)}{_args(args)} crashed (wait status {status})")
    kind, value = pickle.loads(b"".join(chunks))
    if kind not in ("ok", "ValueError"):
        raise AssertionError(f"{_name(fn)}{_args(args)} raised {kind}: {value}")
    return Outcome(kind, value, elapsed)


def _name(fn: Callable) -> str:
    return getattr(fn, "__name__", repr(fn))


def _args(args: tuple) -> str:
    text = repr(args)
    return text if len(text) < 300 else text[:300] + "...)"
