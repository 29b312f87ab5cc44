"""kviewer.core stays free of Qt and VTK; the scene layer free of Qt."""

import subprocess
import sys


def imported_after(statement: str) -> set[str]:
    code = f"import sys; {statement}; print(' '.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def test_core_imports_no_qt_and_no_vtk():
    mods = imported_after("import kviewer, kviewer.core")
    bad = {
        m
        for m in mods
        if m.split(".")[0] in {"PySide6", "pyvista", "pyvistaqt", "vtk", "vtkmodules", "qtpy"}
    }
    assert not bad, bad


def test_scene_imports_no_qt():
    mods = imported_after("import kviewer.scene, kviewer.scene.movie, kviewer.scene.export")
    bad = {m for m in mods if m.split(".")[0] in {"PySide6", "pyvistaqt", "qtpy", "PyQt5", "PyQt6"}}
    assert not bad, bad
    assert "pyvista" in mods  # and it is the layer that uses pyvista
