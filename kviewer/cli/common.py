"""What every subcommand shares: the session options, the progress line, and the one
error boundary.

The boundary (:func:`guarded`) turns a user's mistake (ValueError, OverBudget, OSError
for a path, MemoryError, numpy's LinAlgError, RuntimeError from VTK or ffmpeg) into one
line on stderr and exit status 2, and a bug in kviewer (any other exception) into a
short report and exit status 1; the traceback only with ``--debug`` or KVIEWER_DEBUG=1.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time
import traceback
import warnings
from collections.abc import Callable, Iterator

import numpy as np

from ..core.presets import PRESET_NAMES
from ..core.progress import PROGRESS_ENV, progress_line
from ..core.session import Session, curve_changes, stages_text
from ..core.text import debug_enabled

__all__ = [
    "Parser",
    "UserError",
    "Progress",
    "debug_enabled",
    "domain_of",
    "domain_options",
    "guarded",
    "headless",
    "load_session",
    "one_line_warnings",
    "session_args",
    "session_overrides",
    "stage_of",
    "yes_option",
]

REPORT_URL = "the kviewer issue tracker"


class UserError(Exception):
    """A mistake in the command line or its input: reported without a traceback."""


class _Number:
    """What argparse takes for a negative number, a value and not an option: anything
    ``float`` reads that starts with "-" (-1e-300, -.5, -inf, -nan), not only argparse's
    own -1 and -1.5. Validation then refuses what makes no sense, with its reason."""

    @staticmethod
    def match(text: str) -> bool:
        if not text.startswith("-"):
            return False
        try:
            float(text)
        except ValueError:
            return False
        return True


class Parser(argparse.ArgumentParser):
    """The parser of every subcommand: a negative number after an option is its value
    (``--box -1e-300 1 -1 1``), never taken for an unknown option; ``--n`` takes one or
    two whole numbers (see :func:`domain_options`)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _Number()  # argparse's hook (-1, -1.5 only)

    def parse_known_args(self, args=None, namespace=None):
        # argparse has no "one or two" nargs: nargs="+" would take a session file after
        # `--n 64` for a second number, so the numbers after --n are joined first
        argv = sys.argv[1:] if args is None else list(args)
        return super().parse_known_args(_fuse_cells(argv), namespace)


def session_args(p: argparse.ArgumentParser, required: bool = True) -> None:
    """SESSION.json or --preset NAME (one of them when ``required``)."""
    g = p.add_mutually_exclusive_group(required=required)
    g.add_argument("session", nargs="?", help="a kviewer session file (.json)")
    g.add_argument("--preset", choices=PRESET_NAMES, help="a built-in scene")


def session_overrides(p: argparse.ArgumentParser) -> None:
    """Options that override the session's lambda, domain (--r, --box), cells (--n) and
    sampling."""
    p.add_argument("--lam", type=float, help="spectral parameter lambda")
    p.add_argument("--r", type=float, help="domain [0, r]^2")
    domain_options(p)
    p.add_argument("--sampling", choices=("midpoint", "vertex"))
    p.add_argument(
        "--backlund",
        nargs=2,
        type=float,
        action="append",
        metavar=("ALPHA", "THETA0"),
        help="add a Baecklund step (alpha > 0, theta0 = theta(0, 0)) after the session's "
        "chain; repeat it for more steps",
    )


def domain_options(p: argparse.ArgumentParser, n: bool = True) -> None:
    """``--box X0 X1 Y0 Y1`` (the domain [x0, x1] x [y0, y1] around the origin) and,
    with ``n``, ``--n N`` or ``--n NX NY`` (the cells), read by :func:`load_session`
    into ``args.box`` ((x0, x1), (y0, y1)) and ``args.n`` (N or (NX, NY)); both None when
    not given.

    ``--n`` takes one or two numbers: :class:`Parser` reads the whole numbers that
    follow it as its value, so that a session file after ``--n 64`` is still the
    session, not a second number."""
    p.add_argument(
        "--box",
        nargs=4,
        type=float,
        metavar=("X0", "X1", "Y0", "Y1"),
        help="domain [X0, X1] x [Y0, Y1]; it must contain the origin (X0 <= 0 <= X1, "
        "Y0 <= 0 <= Y1)",
    )
    if not n:
        return
    p.add_argument(
        "--n",
        type=_cells,
        metavar="N [NY]",
        help="cells a side, or NX NY along x and y; the origin must be a vertex",
    )


def _is_whole(text: str) -> bool:
    try:
        int(text)
    except ValueError:
        return False
    return True


def _fuse_cells(argv: list[str]) -> list[str]:
    """``--n NX NY`` as one argument ``--n=NX,NY`` (every whole number after --n goes
    with it, so that --n 1 2 3 is refused, not read as a session file "3")."""
    out, k = [], 0
    while k < len(argv):
        a = str(argv[k])
        k += 1
        if a == "--n":
            nums = []
            while k < len(argv) and _is_whole(str(argv[k])):
                nums.append(str(argv[k]).strip())
                k += 1
            out.append("--n=" + ",".join(nums) if nums else a)
        else:
            out.append(a)
    return out


def _cells(text: str) -> int | tuple[int, int]:
    """--n's value: "N" or "NX,NY" (see :func:`_fuse_cells`)."""
    parts = text.split(",")
    if len(parts) not in (1, 2) or not all(_is_whole(v) for v in parts):
        raise argparse.ArgumentTypeError(f"--n takes N or NX NY (whole numbers), got {text!r}")
    nums = [int(v) for v in parts]
    return nums[0] if len(nums) == 1 else (nums[0], nums[1])


def domain_of(args: argparse.Namespace):
    """The domain the command line asks for: ((x0, x1), (y0, y1)) from --box, R from
    --r, or None; UserError for both at once."""
    box, r = getattr(args, "box", None), getattr(args, "r", None)
    if box is not None and r is not None:
        raise UserError("--box and --r both give the domain: use one of them")
    if box is not None:
        x0, x1, y0, y1 = box
        return (x0, x1), (y0, y1)
    return r


def yes_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--yes",
        action="store_true",
        help="go ahead with a job over the time or memory budget (the estimate is printed)",
    )


LONG_JOB_S = 10.0  # a job estimated longer says so before it starts


def announce(est) -> None:
    """Say on stderr what a job costs before it starts, when it is over the budget (it
    was confirmed with --yes) or longer than LONG_JOB_S: a study of two minutes started
    without a word (a usability trial)."""
    if est.over:
        print(f"kviewer: going ahead (--yes): {est}", file=sys.stderr)
    elif est.seconds > LONG_JOB_S:
        print(f"kviewer: {est}", file=sys.stderr)


def load_session(args: argparse.Namespace) -> Session:
    """The session of --preset, SESSION.json or the default, with the overrides."""
    try:
        if getattr(args, "preset", None):
            s = Session.from_preset(args.preset)
        elif getattr(args, "session", None) is not None:
            if not args.session.strip():
                raise UserError("the session file name is empty")
            s = Session.load(args.session)
        else:
            s = Session.from_preset("generic")
        changes = {
            k: getattr(args, k)
            for k in ("lam", "n", "sampling")
            if getattr(args, k, None) is not None
        }
        domain = domain_of(args)
        if domain is not None:
            changes["r"] = domain  # with the session's n, unless --n is given too
            curves, note = curve_changes(s, domain)  # splines mirrored, not extrapolated
            changes.update(curves)
            if note:
                print(f"kviewer: {note}", file=sys.stderr)
        if getattr(args, "backlund", None):
            changes["chain"] = s.chain + tuple(tuple(step) for step in args.backlund)
        return s.replace(**changes) if changes else s
    except ValueError as exc:
        raise UserError(str(exc)) from None


def stage_of(s: Session, stage: int | None) -> Session:
    """The session at ``--stage STAGE`` (None: as it is); UserError naming the stages it
    has otherwise."""
    if stage is None:
        return s
    steps = len(s.chain)
    if not -1 <= stage <= steps:
        hint = "; add Baecklund steps with --backlund ALPHA THETA0" if steps == 0 else ""
        text = stages_text(steps)
        raise UserError(f"--stage {stage}: {text[:-1]}{hint})")
    return s.replace(stage=stage)


def headless() -> None:
    """Off-screen rendering without an X server (:func:`kviewer.scene.offscreen.headless`),
    VTK's own warnings only with KVIEWER_DEBUG."""
    from ..scene.offscreen import headless as offscreen_headless

    offscreen_headless(vtk_warnings=debug_enabled())


_progress_open = False  # a Progress line is on stderr, not yet ended by a newline


class Progress:
    """One self-overwriting line on stderr; where stderr is no terminal (a log, a pipe),
    a plain line every 5 s instead (a long study wrote hundreds of carriage-return joined
    lines into a log); for a program that runs the command (the window), the lines of
    :mod:`kviewer.core.progress` on stdout instead."""

    def __init__(self, what: str) -> None:
        self.what, self.t0, self.last, self.finished = what, time.perf_counter(), 0.0, False
        self.protocol = os.environ.get(PROGRESS_ENV) == "1"
        self.terminal = sys.stderr.isatty()

    def __call__(self, done: float, total: float = 1.0, note: str = "") -> None:
        now = time.perf_counter()
        every = 0.2 if self.terminal or self.protocol else 5.0
        if self.finished or (self.last and now - self.last < every and done < total):
            return
        self.last = now
        frac = done / total if total else 1.0
        if self.protocol:
            whole = float(done).is_integer() and float(total).is_integer() and total > 0
            step = (done, total) if whole else (round(1000 * frac), 1000)
            print(progress_line(*step, note or self.what), flush=True)
            self.finished = done >= total
            return
        global _progress_open
        line = f"{self.what}: {100 * frac:5.1f}%  {now - self.t0:6.1f} s  {note[:60]:60}"
        if not self.terminal:
            self.finished = done >= total
            sys.stderr.write(line.rstrip() + "\n")
            sys.stderr.flush()
            return
        sys.stderr.write("\r" + line)
        sys.stderr.flush()
        _progress_open = True
        if done >= total:
            self.finished = True
            sys.stderr.write("\n")
            _progress_open = False

    def end(self) -> None:
        """Leave the line (a failure mid-way must start its message on a new line)."""
        global _progress_open
        if self.last and not self.finished and self.terminal:
            self.finished = True
            sys.stderr.write("\n")
            _progress_open = False


def one_line(exc: BaseException) -> str:
    """The first non-empty line of an exception's message, at most 300 characters."""
    if isinstance(exc, OSError) and exc.strerror and exc.filename:
        text = f"{exc.strerror}: {exc.filename}"
    else:
        text = str(exc)
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    text = lines[0] if lines else type(exc).__name__
    return text if len(text) <= 300 else text[:297] + "..."


@contextlib.contextmanager
def one_line_warnings(debug: bool) -> Iterator[None]:
    """Within: every Python warning shown as one line on stderr, ``kviewer: warning:
    MESSAGE``, without the file, line and source line Python prints (with ``debug``,
    Python's own format). Installed by :func:`kviewer.cli.main` only, and put back
    after, so that importing kviewer changes nothing."""
    if debug:
        yield
        return
    saved = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        stream = sys.stderr if file is None else file
        if stream is None:  # no console (pythonw)
            return
        global _progress_open
        text = one_line(message) if isinstance(message, BaseException) else str(message)
        try:
            # on a line of its own, not after a progress line's percentage
            stream.write("\n" * _progress_open + f"kviewer: warning: {text}\n")
        except (OSError, ValueError):  # a closed stream, as Python's own
            pass
        _progress_open = False

    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = saved


def guarded(command: str, run: Callable[[list[str]], int], argv: list[str], debug: bool) -> int:
    """Run one subcommand inside the error boundary; returns its exit status."""
    try:
        status = run(argv)
    except SystemExit:
        raise  # argparse (status 2 for a usage error, 0 for --help) and the signal handlers
    except KeyboardInterrupt:
        print("\nkviewer: interrupted", file=sys.stderr)
        return 130
    except np.linalg.LinAlgError as exc:  # a ValueError: before it
        return _mistake(f"cannot place the camera ({one_line(exc)})", exc, debug)
    except (UserError, ValueError) as exc:  # OverBudget is a ValueError
        return _mistake(one_line(exc), exc, debug)
    except MemoryError as exc:
        return _mistake(f"not enough memory: {one_line(exc)}", exc, debug)
    except OSError as exc:
        return _mistake(one_line(exc), exc, debug)
    except (RecursionError, NotImplementedError) as exc:
        return _bug(command, exc, debug)
    except RuntimeError as exc:  # VTK, ffmpeg, the renderer
        return _mistake(one_line(exc), exc, debug)
    except Exception as exc:  # a bug in kviewer
        return _bug(command, exc, debug)
    if not isinstance(status, int):
        return _bug(command, TypeError(f"{command} returned {status!r}"), debug)
    return status


def _mistake(message: str, exc: BaseException, debug: bool) -> int:
    if debug:
        traceback.print_exception(exc)
    print(f"kviewer: {message}", file=sys.stderr)
    return 2


def _bug(command: str, exc: BaseException, debug: bool) -> int:
    if debug:
        traceback.print_exception(exc)
    print(
        f"kviewer {command}: internal error: {type(exc).__name__}: {one_line(exc)}\n"
        f"This is a bug in kviewer; please report it at {REPORT_URL} with the command line"
        + ("" if debug else " and the output of the same command with --debug")
        + ".",
        file=sys.stderr,
    )
    return 1
