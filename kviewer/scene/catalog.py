"""The views' names, titles and summaries, without pyvista: what a command's ``--help``
and a chooser list before any view is drawn.

:data:`kviewer.scene.views.VIEWS` is the registry itself (importing it imports pyvista
and VTK, seconds); it is built from this list, the ``VIEW`` of each name's module, whose name,
title and summary are the ones given here (a test holds the two together). A new view is
its module and its line here.
"""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["VIEW_NAMES", "ViewName"]


class ViewName(NamedTuple):
    name: str
    title: str
    summary: str


VIEW_NAMES: tuple[ViewName, ...] = (
    ViewName("surface", "3D surface", "the 3D view (default)"),
    ViewName("gauss", "Gauss map", "the Gauss map on the unit sphere"),
    ViewName(
        "domain",
        "Parameter plane",
        "the parameter plane coloured by phi with the singular curves sin phi = 0 and the "
        "Goursat axes",
    ),
    ViewName(
        "bianchi",
        "Bianchi quadrilateral",
        "the Bianchi quadrilateral F, F1, F2, F12 of the chain's first two steps (or two "
        "default steps) with its closing error",
    ),
    ViewName(
        "cube",
        "Baecklund cube",
        "the cube F, F1, F2, F3, ..., F123 of three Baecklund steps at a vertex (the "
        "chain's first three or three default steps) with its closing error, and the "
        "lattice Z^2 x Z of the paper's Fig. 1",
    ),
)
"""Every view, in the order of :data:`kviewer.scene.views.VIEWS`."""
