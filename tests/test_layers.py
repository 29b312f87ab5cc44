"""kviewer.core stays free of Qt, VTK and matplotlib; the scene, web and notebook layers free
of Qt, as loaded at run time.

The import-linter contracts in pyproject.toml (``make lint``) check every import statement
of every module; these tests import every module of a layer in a fresh interpreter and
look at what got loaded, which also catches an import that no statement shows (importlib,
a plugin, a third-party package that pulls Qt in)."""

import subprocess
import sys

QT = {"PySide6", "shiboken6", "pyvistaqt", "qtpy", "PyQt5", "PyQt6"}
VTK = {"vtk", "vtkmodules", "pyvista"}


def loaded_after_importing(*packages: str) -> set[str]:
    """Top-level names of the modules loaded after importing every module of ``packages``."""
    code = (
        "import importlib, pkgutil, sys\n"
        f"for name in {packages!r}:\n"
        "    package = importlib.import_module(name)\n"
        "    for info in pkgutil.walk_packages(getattr(package, '__path__', []), name + '.'):\n"
        "        importlib.import_module(info.name)\n"
        "print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def test_every_core_module_loads_no_qt_no_vtk_and_no_matplotlib():
    loaded = loaded_after_importing("kviewer.core")  # and kviewer itself, its parent
    assert "numpy" in loaded  # the walk imported the core
    assert not loaded & (QT | VTK | {"matplotlib"}), loaded & (QT | VTK | {"matplotlib"})


def test_every_scene_web_and_notebook_module_loads_no_qt():
    loaded = loaded_after_importing("kviewer.scene", "kviewer.web", "kviewer.notebook")
    assert not loaded & QT, loaded & QT
    assert "pyvista" in loaded  # the walk imported the scene, the layer that uses pyvista
