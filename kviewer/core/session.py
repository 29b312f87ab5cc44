"""The session: one plain, serialisable state object that the app edits and saves.

It holds everything a user sets (curves, domain, resolution, sampling, lambda, the
Baecklund chain, display options) and nothing derived. ``Session.validate`` raises
ValueError with a reason for a state that cannot be solved, so that the app can refuse
the edit and keep the last good state; ``from_json`` refuses foreign or malformed files.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

from .curves import Curve, curve_from_dict
from .files import write_atomic
from .net import SAMPLINGS, check_backlund, check_grid
from .presets import Preset, get_preset

__all__ = ["COLOR_MODES", "Display", "Session"]

FORMAT = "kviewer-session"
VERSION = 1
COLOR_MODES = ("phi", "distance", "plain")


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

    def validate(self) -> None:
        if self.color_by not in COLOR_MODES:
            raise ValueError(f"color_by must be one of {COLOR_MODES}, got {self.color_by!r}")
        if not 0.0 <= self.smooth_opacity <= 1.0:
            raise ValueError("smooth_opacity must lie in [0, 1]")


@dataclass(frozen=True)
class Session:
    """The whole editable state. ``chain`` is a tuple of (alpha, theta0) steps; ``stage``
    is the surface of the chain shown (0 = seed, -1 = last)."""

    a0: Curve
    b0: Curve
    r: float = 4.0
    n: int = 128
    sampling: str = "midpoint"
    lam: float = 1.0
    chain: tuple[tuple[float, float], ...] = ()
    stage: int = -1
    preset: str = ""
    display: Display = field(default_factory=Display)

    @classmethod
    def from_preset(cls, name: str | Preset) -> Session:
        p = get_preset(name) if isinstance(name, str) else name
        return cls(a0=p.a0, b0=p.b0, r=p.r, n=p.n, chain=tuple(p.chain), preset=p.name)

    @property
    def eps(self) -> float:
        return self.r / self.n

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
            changes["chain"] = tuple(tuple(map(float, s)) for s in changes["chain"])
        new = replace(self, **changes)
        new.validate()
        return new

    def validate(self) -> None:
        """Raise ValueError with the reason if this state cannot be solved or shown."""
        check_grid(self.r, self.n)
        if self.sampling not in SAMPLINGS:
            raise ValueError(f"sampling must be one of {SAMPLINGS}")
        if not (self.lam > 0 and self.lam < float("inf")):
            raise ValueError(f"lambda must be positive, got {self.lam!r}")
        check_backlund(self.chain, self.eps)
        if not -1 <= self.stage <= len(self.chain):
            raise ValueError(f"stage {self.stage} out of range")
        self.display.validate()

    # --- files ---------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        d = {
            "format": FORMAT,
            "version": VERSION,
            "a0": self.a0.to_dict(),
            "b0": self.b0.to_dict(),
            "r": self.r,
            "n": self.n,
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
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise ValueError('not a kviewer session (no "format": "kviewer-session")')
        if d.get("version") != VERSION:
            raise ValueError(f"unsupported session version {d.get('version')!r}")
        try:
            disp = d.get("display", {})
            if not isinstance(disp, dict) or set(disp) - _DISPLAY_FIELDS:
                raise ValueError("malformed display options")
            s = cls(
                a0=curve_from_dict(d["a0"]),
                b0=curve_from_dict(d["b0"]),
                r=float(d["r"]),
                n=int(d["n"]),
                sampling=str(d.get("sampling", "midpoint")),
                lam=float(d.get("lam", 1.0)),
                chain=tuple((float(a), float(t)) for a, t in d.get("chain", [])),
                stage=int(d.get("stage", -1)),
                preset=str(d.get("preset", "")),
                display=Display(**disp),
            )
        except (KeyError, TypeError) as exc:
            raise ValueError(f"malformed session: {exc}") from None
        s.validate()
        return s

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    @classmethod
    def from_json(cls, text: str) -> Session:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"not valid JSON: {exc}") from None
        return cls.from_dict(data)

    def save(self, path: str | os.PathLike) -> None:
        write_atomic(path, self.to_json().encode())

    @classmethod
    def load(cls, path: str | os.PathLike) -> Session:
        try:
            with open(path, encoding="utf-8") as fh:
                text = fh.read()
        except (OSError, UnicodeDecodeError) as exc:
            raise ValueError(f"cannot read {os.fspath(path)}: {exc}") from None
        return cls.from_json(text)


_DISPLAY_FIELDS = {f.name for f in fields(Display)}
