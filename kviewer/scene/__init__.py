"""pyvista meshes built from core arrays, and exports. No Qt widgets: everything here
also works with an off-screen ``pyvista.Plotter``.

The names below are imported on first use, so that a light module of the package
(:mod:`.catalog`, the views' names for a command's ``--help``) imports no pyvista."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .meshes import grid_mesh, grid_surface, polylines, segments
    from .scene import KScene

__all__ = ["KScene", "grid_mesh", "grid_surface", "polylines", "segments"]


def __getattr__(name: str):
    if name == "KScene":
        from .scene import KScene

        return KScene
    if name in __all__:
        from . import meshes

        return getattr(meshes, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
