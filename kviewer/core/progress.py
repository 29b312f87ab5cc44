"""How a kviewer command tells another program how far it is.

The window runs ``kviewer movie`` in a child process (:func:`kviewer.app.jobs.start_process`)
with the environment variable :data:`PROGRESS_ENV` set to ``1``. The command then prints,
on stdout and flushed, one line per step::

    kviewer-progress DONE TOTAL TEXT

DONE and TOTAL are whole numbers (DONE <= TOTAL), TEXT is free ("frame 3 of 96"). Every
other line is not progress. A command that fails exits non-zero and its last line is the
reason (``kviewer: error: ...``). Without the variable, a terminal gets the usual
self-overwriting line on stderr instead.
"""

from __future__ import annotations

__all__ = ["PREFIX", "PROGRESS_ENV", "progress_line", "read_progress"]

PROGRESS_ENV = "KVIEWER_PROGRESS"
PREFIX = "kviewer-progress"


def progress_line(done: int, total: int, text: str = "") -> str:
    """One line of the protocol (no newline); ``text`` is put on one line."""
    text = " ".join(str(text).split())
    return f"{PREFIX} {int(done)} {int(total)} {text}".rstrip()


def read_progress(line: str) -> tuple[float, str] | None:
    """(fraction done, text) of a protocol line, None for any other line."""
    parts = line.strip().split(" ", 3)
    if len(parts) < 3 or parts[0] != PREFIX:
        return None
    try:
        done, total = int(parts[1]), int(parts[2])
    except ValueError:
        return None
    if total <= 0 or not 0 <= done <= total:
        return None
    return done / total, parts[3] if len(parts) > 3 else ""
