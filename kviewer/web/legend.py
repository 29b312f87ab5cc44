"""The colour legend of the net, drawn in HTML.

vtk.js views show no VTK 2D actors (neither VTK's scalar bar nor kviewer's
:class:`~kviewer.scene.legend.ColorLegend`), so the page draws the legend itself: a CSS
gradient from the lookup table the scene's net mapper uses, over the range it uses, with
the same ticks and title as the desktop's legend (0, π/2, π for phi; scientific notation
for the distance).
"""

from __future__ import annotations

import math

import numpy as np

from ..scene.legend import sci
from ..scene.scene import KScene

__all__ = ["legend_of"]

STOPS = 16  # gradient stops: the maps (PuOr, viridis) are smooth between them

TITLES = {"phi": "φ, angle of the asymptotic lines", "distance": "distance to the smooth surface"}


def legend_of(scene: KScene) -> dict | None:
    """What the page's legend shows for the scene as drawn: ``{"title", "gradient"
    (a CSS linear-gradient), "ticks": [{"at": percent, "text"}]}``, or None when the net
    is hidden or plain."""
    actor = scene.actors.get("net")
    if actor is None or not scene.is_visible("net") or not actor.mapper.scalar_visibility:
        return None
    mode = scene.color_by
    if mode not in TITLES:
        return None
    lut = actor.mapper.lookup_table
    lo, hi = (float(v) for v in actor.mapper.scalar_range)
    rgb = np.asarray(lut.values)[:, :3]
    idx = np.linspace(0, len(rgb) - 1, STOPS).round().astype(int)
    stops = ", ".join(
        f"rgb({r}, {g}, {b}) {100 * k / (STOPS - 1):.1f}%"
        for k, (r, g, b) in enumerate(rgb[idx].astype(int))
    )
    if mode == "phi":
        ticks = [(0.0, "0"), (math.pi / 2, "π/2"), (math.pi, "π")]
    else:
        ticks = [(lo + (hi - lo) * t, sci(lo + (hi - lo) * t)) for t in (0.0, 0.5, 1.0)]
    span = hi - lo or 1.0
    return {
        "title": TITLES[mode],
        "gradient": f"linear-gradient(to right, {stops})",
        "ticks": [{"at": round(100 * (v - lo) / span, 2), "text": t} for v, t in ticks],
    }
