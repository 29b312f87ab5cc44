"""pyvista meshes built from core arrays, and exports. No Qt widgets: everything here
also works with an off-screen ``pyvista.Plotter``."""

from .meshes import grid_mesh, polylines, segments
from .scene import KScene

__all__ = ["KScene", "grid_mesh", "polylines", "segments"]
