"""Off-screen plotters that need no window system, for the front ends that only ever
render off-screen (the notebook's picture, the HTML page's scene)."""

from __future__ import annotations

import ctypes.util
import functools
import os
import sys

import pyvista as pv

__all__ = ["headless", "offscreen_plotter"]

_KEY = "VTK_DEFAULT_OPENGL_WINDOW"


@functools.cache
def _egl() -> bool:
    return sys.platform.startswith("linux") and ctypes.util.find_library("EGL") is not None


def offscreen_plotter(w: int, h: int, **kwargs) -> pv.Plotter:
    """An off-screen plotter of w x h pixels (``kwargs`` go to pyvista's Plotter); every
    off-screen picture kviewer makes comes from here. On Linux, where Mesa's libEGL is
    found, its render window is an EGL one, which needs no X server and shares nothing
    with the GLX contexts of a window's views (under Xvfb, a second X off-screen window in
    one process was seen to fail in GLX's MakeCurrent, BadAccess, which kills a kernel;
    and X off-screen pictures were seen to come out black after the GUI tests' hundreds
    of windows in one process). Elsewhere, or when the variable VTK reads
    (VTK_DEFAULT_OPENGL_WINDOW) is set, VTK's choice. Only this plotter's window is
    chosen so: the variable is put back at once."""
    if not _egl() or _KEY in os.environ:
        return pv.Plotter(off_screen=True, window_size=[int(w), int(h)], **kwargs)
    os.environ[_KEY] = "vtkEGLRenderWindow"
    try:
        return pv.Plotter(off_screen=True, window_size=[int(w), int(h)], **kwargs)
    finally:
        del os.environ[_KEY]


def headless(vtk_warnings: bool = False) -> None:
    """Off-screen rendering for the whole process, without an X server: where there is no
    DISPLAY, VTK's render windows are EGL ones; VTK's own error printing is off unless
    ``vtk_warnings`` (kviewer checks every writer's result and says what failed)."""
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault(_KEY, "vtkEGLRenderWindow")
    if not vtk_warnings:
        from vtkmodules.vtkCommonCore import vtkObject

        vtkObject.GlobalWarningDisplayOff()
