"""The VTK classes kviewer's scene draws with, each from its own ``vtkmodules`` module.

``import vtk`` loads every module of VTK (over a second of a picture's start-up); these
few are loaded by ``pyvista.plotting`` already. A module of the scene writes ``from . import
_vtk as vtk`` and keeps ``vtk.vtkTextActor``; a class not here is added here, from the
module its ``__module__`` names.
"""

from vtkmodules.vtkCommonCore import VTK_FONT_FILE, vtkDoubleArray, vtkObject, vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
from vtkmodules.vtkRenderingCore import (
    vtkActor2D,
    vtkBillboardTextActor3D,
    vtkCoordinate,
    vtkPolyDataMapper2D,
    vtkTextActor,
    vtkTextProperty,
)

__all__ = [
    "VTK_FONT_FILE",
    "vtkActor2D",
    "vtkBillboardTextActor3D",
    "vtkCellArray",
    "vtkCoordinate",
    "vtkDoubleArray",
    "vtkObject",
    "vtkPoints",
    "vtkPolyData",
    "vtkPolyDataMapper2D",
    "vtkTextActor",
    "vtkTextProperty",
]
