"""The session: one plain, serialisable state object that the app edits and saves.

It holds everything a user sets (curves, domain, resolution, sampling, lambda, the
Baecklund chain, display options) and nothing derived. ``Session.validate`` raises
ValueError with a reason for a state that cannot be solved, so that the app can refuse
the edit and keep the last good state; ``from_json`` refuses foreign or malformed files.

Reading a file is one error boundary: :meth:`Session.load`, :meth:`Session.from_json`
and :meth:`Session.from_dict` give a valid Session or raise a one-line ValueError, for
any input. Types are strict (a number is a finite JSON number and a bool is not one; an
integer field takes no fraction), only regular files are read, at most
:data:`MAX_SESSION_BYTES` of them, and the sizes that make solves expensive are bounded
(:data:`~kviewer.core.curves.MAX_KNOTS`, :data:`~kviewer.core.net.MAX_CHAIN`, and the
budgets of the net and the smooth reference).
"""

from __future__ import annotations

import json
import math
import os
import stat
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

from .curves import (
    MAX_KNOTS,
    Curve,
    Spline,
    _short,
    curve_from_dict,
    extend_knots,
    fit_knots,
    real_number,
)
from .files import write_atomic
from .grid import Box, Grid, check_box, check_cells, origin_cells
from .net import SAMPLINGS, check_backlund, check_goursat, check_grid, check_integer, check_lam
from .presets import Preset, get_preset
from .provenance import (
    MAX_PNG_BYTES,
    PNG_SIGNATURE,
    html_session_text,
    is_html_page,
    png_session_text,
)

__all__ = [
    "COLOR_MODES",
    "MAX_SESSION_BYTES",
    "Display",
    "Session",
    "curve_changes",
    "domain_changes",
    "stages_text",
]

FORMAT = "kviewer-session"
VERSION = 2
"""Version 2 (issue 10) lets ``r`` be a domain (a number R, [Rx, Ry] or [[x0, x1], [y0, y1]])
and ``n`` a pair [nx, ny], the forms of the API; every version-1 file (a number r and an
integer n) opens unchanged."""
COLOR_MODES = ("phi", "distance", "plain")

MAX_SESSION_BYTES = 2**20
"""Largest session file read (1 MiB): a session the app writes has a few kilobytes, and
the size is checked before reading (``/dev/zero`` would otherwise be read for ever)."""

_MAX_NAME = 200  # longest preset name kept in a session


def stages_text(steps: int) -> str:
    """The stages a chain of ``steps`` Baecklund steps has, in words: "the session has
    stages 0..2 (0 the seed, 2 after 2 steps; -1 the last)", "stages 0..0 (the seed
    only)"."""
    if steps == 0:
        return "the session has stages 0..0 (the seed only)"
    after = "one step" if steps == 1 else f"{steps} steps"
    return f"the session has stages 0..{steps} (0 the seed, {steps} after {after}; -1 the last)"


def _number(d: dict, key: str, default: Any = None) -> float:
    """A finite real number (JSON number, not a bool) from d[key]."""
    if key not in d:
        if default is None:
            raise ValueError(f"malformed session: no {key!r}")
        return default
    v = real_number(d[key], key)
    if not math.isfinite(v):
        raise ValueError(f"{key} must be finite, got {v!r}")
    return v


def _integer(d: dict, key: str, default: int | None = None) -> int:
    if key not in d:
        if default is None:
            raise ValueError(f"malformed session: no {key!r}")
        return default
    return check_integer(d[key], key)


def _string(d: dict, key: str, default: str, limit: int = _MAX_NAME) -> str:
    v = d.get(key, default)
    if not isinstance(v, str):
        raise ValueError(f"{key} must be a string, got {_short(v)}")
    if len(v) > limit:
        raise ValueError(f"{key} is too long ({len(v)} characters, at most {limit})")
    return v


@dataclass(frozen=True)
class Display:
    """What is shown and how; none of it changes the mathematics."""

    show_net: bool = True
    show_lines: bool = True
    show_smooth: bool = True
    smooth_opacity: float = 0.35
    color_by: str = "phi"
    show_segments: bool = False
    show_axes: bool = False
    show_chain: bool = False  # all stages of the Baecklund chain, earlier ones ghosted
    highlight_axes: bool = False  # the two coordinate lines drawn thick (Amsler's lines)
    show_singular: bool = False  # the singular curves sin phi = 0 (cuspidal edges)

    def validate(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.type == "bool" and not isinstance(v, bool):
                raise ValueError(f"{f.name} must be true or false, got {_short(v)}")
        if not isinstance(self.color_by, str) or self.color_by not in COLOR_MODES:
            raise ValueError(f"color_by must be one of {COLOR_MODES}, got {_short(self.color_by)}")
        opacity = real_number(self.smooth_opacity, "smooth_opacity")
        if not 0.0 <= opacity <= 1.0:
            raise ValueError("smooth_opacity must lie in [0, 1]")


@dataclass(frozen=True)
class Session:
    """The whole editable state. ``chain`` is a tuple of (alpha, theta0) steps; ``stage``
    is the surface of the chain shown (0 = seed, -1 = last).

    ``r`` is the domain and ``n`` the cells, in the forms of the API (a number R or a pair
    (Rx, Ry) or a box ((x0, x1), (y0, y1)); an int or a pair (nx, ny)), kept in their
    shortest form (:func:`domain_spec`, :func:`cells_spec`) so that equal domains compare
    equal; :attr:`box` and :attr:`grid` read them."""

    a0: Curve
    b0: Curve
    r: float | tuple = 4.0
    n: int | tuple[int, int] = 128
    sampling: str = "midpoint"
    lam: float = 1.0
    chain: tuple[tuple[float, float], ...] = ()
    stage: int = -1
    preset: str = ""
    display: Display = field(default_factory=Display)

    def __post_init__(self) -> None:
        # the shortest form, so that equal domains and lattices compare (and key) equal;
        # what is not a domain is left for validate() to refuse with its reason
        for name, spec in (("r", domain_spec), ("n", cells_spec)):
            try:
                object.__setattr__(self, name, spec(getattr(self, name)))
            except ValueError:
                pass

    @classmethod
    def from_preset(cls, name: str | Preset) -> Session:
        p = get_preset(name) if isinstance(name, str) else name
        return cls(
            a0=p.a0,
            b0=p.b0,
            r=p.r,
            n=p.n,
            chain=tuple(p.chain),
            preset=p.name,
            display=Display(**dict(p.display)),
        )

    @property
    def box(self) -> Box:
        """The domain [x0, x1] x [y0, y1]."""
        return check_box(self.r)

    @property
    def grid(self) -> Grid:
        """The lattice (n cells on the box)."""
        return check_grid(self.r, self.n)

    @property
    def cells(self) -> tuple[int, int]:
        """(nx, ny)."""
        return check_cells(self.n)

    @property
    def shown_stage(self) -> int:
        """The stage index in 0..len(chain)."""
        return len(self.chain) if self.stage < 0 else min(self.stage, len(self.chain))

    def replace(self, **changes: Any) -> Session:
        """A copy with ``changes``; raises ValueError (nothing changes) if it is invalid."""
        if "display" not in changes:
            display_changes = {k: changes.pop(k) for k in list(changes) if k in _DISPLAY_FIELDS}
            if display_changes:
                changes["display"] = replace(self.display, **display_changes)
        if "chain" in changes:
            changes["chain"] = tuple(check_backlund(changes["chain"], None))
        new = replace(self, **changes)
        new.validate()
        return new

    def validate(self) -> None:
        """Raise ValueError with the reason if this state cannot be solved or shown.

        The curves are judged on all of the box's sides (a pole between the net's samples
        is refused too), through the check the solvers themselves make.
        """
        grid = check_grid(self.r, self.n)
        if not isinstance(self.sampling, str) or self.sampling not in SAMPLINGS:
            raise ValueError(f"sampling must be one of {SAMPLINGS}, got {_short(self.sampling)}")
        check_lam(self.lam)
        if not isinstance(self.chain, tuple):
            raise ValueError("the Baecklund chain must be a tuple of (alpha, theta0)")
        check_backlund(self.chain, grid.eps)
        stage = check_integer(self.stage, "stage")
        if not -1 <= stage <= len(self.chain):
            raise ValueError(
                f"stage {stage} is not one of the chain's: {stages_text(len(self.chain))}"
            )
        if not isinstance(self.preset, str):
            raise ValueError("preset must be a string")
        if not isinstance(self.display, Display):
            raise ValueError("display must be a Display")
        self.display.validate()
        for name, c in (("a0", self.a0), ("b0", self.b0)):
            if not isinstance(c, Curve):
                raise ValueError(f"{name} must be a curve, got {_short(c)}")
            if isinstance(c, Spline) and len(c.x) > MAX_KNOTS:
                raise ValueError(f"{name} has {len(c.x)} knots; at most {MAX_KNOTS}")
        check_goursat(self.a0, self.b0, grid.box)

    # --- files ---------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        d = {
            "format": FORMAT,
            "version": VERSION,
            "a0": self.a0.to_dict(),
            "b0": self.b0.to_dict(),
            "r": _json_form(self.r),
            "n": _json_form(self.n),
            "sampling": self.sampling,
            "lam": self.lam,
            "chain": [list(s) for s in self.chain],
            "stage": self.stage,
            "preset": self.preset,
            "display": asdict(self.display),
        }
        return d

    @classmethod
    def from_dict(cls, d: Any) -> Session:
        """The session stored in ``d`` (as written by :meth:`to_dict`); ValueError with a
        one-line reason for anything else, whatever ``d`` holds."""
        try:
            return cls._from_dict(d)
        except ValueError as exc:
            raise ValueError(
                str(exc).splitlines()[0] if str(exc) else "malformed session"
            ) from None
        except (RecursionError, MemoryError):
            raise ValueError("malformed session: nested too deeply or too large") from None
        except Exception as exc:  # a mistake in the file must never become a traceback
            raise ValueError(
                f"malformed session: {type(exc).__name__}: {_short(str(exc))}"
            ) from exc

    @classmethod
    def _from_dict(cls, d: Any) -> Session:
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise ValueError('not a kviewer session (no "format": "kviewer-session")')
        version = d.get("version")
        if isinstance(version, bool) or version not in (1, VERSION):
            raise ValueError(f"unsupported session version {_short(version)}")
        known = {"format", "version", *(f.name for f in fields(cls))}
        extra = set(d) - known
        if extra:
            raise ValueError(f"malformed session: unknown field {_short(sorted(extra)[0])}")
        disp = d.get("display", {})
        if not isinstance(disp, dict) or set(disp) - _DISPLAY_FIELDS:
            raise ValueError("malformed display options")
        chain = d.get("chain", [])
        if not isinstance(chain, list):
            raise ValueError("the Baecklund chain must be a list of [alpha, theta0]")
        for k, step in enumerate(chain):
            if not isinstance(step, list) or len(step) != 2:
                raise ValueError(f"Baecklund step {k + 1} must be a pair [alpha, theta0]")
        defaults = Display()
        display = Display(
            **{
                key: (
                    _number(disp, key, getattr(defaults, key))
                    if key == "smooth_opacity"
                    else _string(disp, key, defaults.color_by)
                    if key == "color_by"
                    else disp.get(key, getattr(defaults, key))
                )
                for key in _DISPLAY_FIELDS
            }
        )
        for name in ("a0", "b0"):
            if name not in d:
                raise ValueError(f"malformed session: no {name!r}")
        s = cls(
            a0=curve_from_dict(d["a0"]),
            b0=curve_from_dict(d["b0"]),
            r=_number(d, "r") if version == 1 else _domain(d),
            n=_integer(d, "n") if version == 1 else _cells(d),
            sampling=_string(d, "sampling", "midpoint"),
            lam=_number(d, "lam", 1.0),
            chain=tuple(check_backlund(chain, None)),
            stage=_integer(d, "stage", -1),
            preset=_string(d, "preset", ""),
            display=display,
        )
        s.validate()
        return s

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    @classmethod
    def from_json(cls, text: str | bytes) -> Session:
        """The session in the JSON ``text``; ValueError for anything else (not JSON, too
        large, nested too deeply, NaN or Infinity, not a valid session)."""
        if isinstance(text, (bytes, bytearray)):
            if len(text) > MAX_SESSION_BYTES:
                raise ValueError(_too_large(len(text)))
            try:
                text = bytes(text).decode("utf-8")
            except UnicodeDecodeError as exc:
                raise ValueError(f"not UTF-8 text: {exc.reason}") from None
        if not isinstance(text, str):
            raise ValueError(f"a session is JSON text, not {type(text).__name__}")
        if len(text) > MAX_SESSION_BYTES:
            raise ValueError(_too_large(len(text)))
        try:
            data = json.loads(text, parse_constant=_no_constant)
        except json.JSONDecodeError as exc:
            raise ValueError(f"not valid JSON: {exc}") from None
        except (RecursionError, MemoryError):
            raise ValueError("not a kviewer session: the JSON is nested too deeply") from None
        return cls.from_dict(data)

    def save(self, path: str | os.PathLike) -> None:
        write_atomic(path, self.to_json().encode())

    @classmethod
    def load(cls, path: str | os.PathLike) -> Session:
        """The session in the file ``path``. Only a regular file of at most
        :data:`MAX_SESSION_BYTES` is read (not a FIFO, a device or a folder); ValueError
        with the reason otherwise, or if it is not a valid session. A PNG that kviewer
        wrote (at most 64 MiB) gives the session it shows, read from its text chunk
        (:mod:`kviewer.core.provenance`); so does an HTML scene kviewer wrote (the session
        at the top of its head: only that part is read)."""
        try:
            name = os.fspath(path)
        except TypeError:
            raise ValueError(
                f"a session path must be a string, not {type(path).__name__}"
            ) from None
        if not name:
            raise ValueError("no session file given (the path is empty)")
        shown = _short(os.fsdecode(name))
        try:
            # O_NONBLOCK: opening a FIFO must not wait for a writer
            fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
        except (OSError, ValueError) as exc:
            raise ValueError(
                f"cannot read {shown}: {getattr(exc, 'strerror', None) or exc}"
            ) from None
        try:
            info = os.fstat(fd)
            if not stat.S_ISREG(info.st_mode):
                kind = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
                raise ValueError(f"cannot read {shown}: {kind}")
            head = os.read(fd, len(PNG_SIGNATURE))
            page = is_html_page(head)
            if page:  # an HTML scene kviewer wrote: the session at the top of its head
                try:
                    data = html_session_text(fd, MAX_SESSION_BYTES)
                except ValueError as exc:
                    raise ValueError(f"cannot read {shown}: {exc}") from None
                chunks, size = [data], len(data)
            elif head == PNG_SIGNATURE:  # a picture kviewer wrote: the session in its chunk
                if info.st_size > MAX_PNG_BYTES:
                    raise ValueError(
                        f"cannot read {shown}: a PNG of {info.st_size} bytes is too large "
                        f"(at most {MAX_PNG_BYTES})"
                    )
                try:
                    data = png_session_text(fd, MAX_SESSION_BYTES)
                except ValueError as exc:
                    raise ValueError(f"cannot read {shown}: {exc}") from None
                chunks, size = [data], len(data)
            elif info.st_size > MAX_SESSION_BYTES:
                raise ValueError(f"cannot read {shown}: {_too_large(info.st_size)}")
            else:
                chunks, size = [head], len(head)
            while size <= MAX_SESSION_BYTES and head != PNG_SIGNATURE and not page:
                chunk = os.read(fd, MAX_SESSION_BYTES + 1 - size)
                if not chunk:
                    break
                chunks.append(chunk)
                size += len(chunk)
        except OSError as exc:
            raise ValueError(f"cannot read {shown}: {exc.strerror or exc}") from None
        finally:
            os.close(fd)
        data = b"".join(chunks)
        if len(data) > MAX_SESSION_BYTES:
            raise ValueError(f"cannot read {shown}: {_too_large(len(data))}")
        try:
            return cls.from_json(data)
        except ValueError as exc:
            raise ValueError(f"{shown}: {exc}") from None


def domain_spec(r) -> float | tuple:
    """The shortest form of a domain (ValueError if it is none): R for [0, R]^2, (Rx, Ry)
    for a rectangle at the origin, else ((x0, x1), (y0, y1))."""
    return check_box(r).spec()


def cells_spec(n) -> int | tuple[int, int]:
    """n for n x n cells, else (nx, ny); ValueError if it is neither."""
    nx, ny = check_cells(n)
    return nx if nx == ny else (nx, ny)


def domain_changes(s: Session, r, same_n: bool = True) -> tuple[dict, str]:
    """The one edit that puts session ``s`` on the domain ``r`` (any domain form).

    The knots of a0 and b0 are kept inside the new intervals
    (:func:`~kviewer.core.curves.fit_knots`) and cover them
    (:func:`~kviewer.core.curves.extend_knots`: a spline is mirrored beyond its ends,
    never extrapolated; a formula keeps its own values); the cells stay
    unless the origin would leave the lattice, when the nearest counts that keep it a
    vertex are chosen (one n for both axes while ``same_n`` and nx = ny).
    Returns (changes, note): the session fields to replace and one line saying which
    cells were chosen and which curves were extended ("" if neither). ValueError with
    the reason if ``r`` is not a domain or no count keeps the origin a vertex.
    """
    box = check_box(r)
    nx, ny = s.cells
    try:
        check_grid(box.spec(), s.n)
        cells, note = s.n, ""
    except ValueError as exc:
        if "origin is not a vertex" not in str(exc):
            raise
        (x0, x1), (y0, y1) = box.ranges
        if same_n and nx == ny:
            m = origin_cells([(x0, x1), (y0, y1)], nx)
            if m is None:
                raise
            cells = m
        else:
            mx, my = origin_cells([(x0, x1)], nx), origin_cells([(y0, y1)], ny)
            if mx is None or my is None:
                raise
            cells = (mx, my)
        cells = cells_spec(cells)
        was = f"{nx}" if nx == ny else f"{nx} x {ny}"
        now = f"{cells}" if isinstance(cells, int) else f"{cells[0]} x {cells[1]}"
        note = f"n = {now} (not {was}): the origin stays a vertex"
    curves, mirrored = curve_changes(s, box.spec())
    if mirrored:
        note = f"{note}; {mirrored}" if note else mirrored
    return {"r": box.spec(), "n": cells, **curves}, note


def curve_changes(s: Session, r) -> tuple[dict, str]:
    """The curves of session ``s`` on the domain ``r``: knots kept inside its intervals
    (:func:`~kviewer.core.curves.fit_knots`) and covering them
    (:func:`~kviewer.core.curves.extend_knots`: a spline mirrored beyond its ends, never
    extrapolated; a formula keeps its own values). Returns (changes, note): the curves
    that change ({"a0": ..., "b0": ...}) and one line saying which got knots where ("" if
    none)."""
    box = check_box(r)
    changes, extended = {}, []
    for name, curve, (lo, hi) in (("a0", s.a0, box.ranges[0]), ("b0", s.b0, box.ranges[1])):
        fitted = extend_knots(fit_knots(curve, lo, hi), lo, hi)
        if fitted != curve:
            changes[name] = fitted
        spans = _new_spans(curve, fitted)
        if spans:
            extended.append(f"{name} on {' and '.join(spans)}")
    if not extended:
        return changes, ""
    return changes, f"new knots for {', '.join(extended)}: mirrored at the ends, not extrapolated"


def _new_spans(old: Curve, new: Curve) -> list[str]:
    """The intervals beyond the old knots that the new curve's knots cover ("[-4, 0]")."""
    if not (isinstance(old, Spline) and isinstance(new, Spline)):
        return []
    spans = []
    if new.x[0] < old.x[0]:
        spans.append(f"[{new.x[0]:g}, {old.x[0]:g}]")
    if new.x[-1] > old.x[-1]:
        spans.append(f"[{old.x[-1]:g}, {new.x[-1]:g}]")
    return spans


def _json_form(v):
    return [_json_form(x) for x in v] if isinstance(v, tuple) else v


def _domain(d: dict) -> float | tuple:
    """A version-2 domain: a number, [Rx, Ry] or [[x0, x1], [y0, y1]] of JSON numbers."""
    if "r" not in d:
        raise ValueError("malformed session: no 'r'")
    v = d["r"]

    def number(x, what):
        return _number({what: x}, what)

    if isinstance(v, list) and len(v) == 2:
        if all(isinstance(side, list) and len(side) == 2 for side in v):
            return domain_spec(tuple(tuple(number(x, "r") for x in side) for side in v))
        return domain_spec(tuple(number(x, "r") for x in v))
    if isinstance(v, list):
        raise ValueError("r must be a number, [Rx, Ry] or [[x0, x1], [y0, y1]]")
    return domain_spec(number(v, "r"))


def _cells(d: dict) -> int | tuple[int, int]:
    if "n" not in d:
        raise ValueError("malformed session: no 'n'")
    v = d["n"]
    if isinstance(v, list):
        if len(v) != 2:
            raise ValueError("n must be an integer or [nx, ny]")
        return cells_spec(tuple(check_integer(x, "n") for x in v))
    return cells_spec(check_integer(v, "n"))


def _too_large(size: int) -> str:
    return f"{size} bytes is too large for a session (at most {MAX_SESSION_BYTES})"


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a finite number")


_DISPLAY_FIELDS = {f.name for f in fields(Display)}
