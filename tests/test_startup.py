"""What the command imports before it works: ``kviewer --help`` and every subcommand's
``--help`` load no pyvista, VTK, numba, scipy, Qt or pyqtgraph (seconds of imports), a
picture rendered from the command line loads no pyqtgraph (the window's plots), and the light
lists the help reads (the views' catalog, the presets' names) say what the registries
they stand for hold.

Each check runs in a fresh interpreter, where nothing was imported before."""

import subprocess
import sys

import pytest

from kviewer.cli import SUBCOMMANDS
from kviewer.core.presets import PRESET_NAMES, PRESETS
from kviewer.scene.catalog import VIEW_NAMES

HEAVY = ("pyvista", "vtk", "vtkmodules", "numba", "scipy", "matplotlib", "PySide6", "pyqtgraph")


def loaded_by(argv: list[str]) -> tuple[str, set[str]]:
    """The help text of ``kviewer ARGV`` and the heavy packages it loaded."""
    code = (
        "import contextlib, io, sys\n"
        "from kviewer.cli import main\n"
        "text = io.StringIO()\n"
        "with contextlib.redirect_stdout(text):\n"
        "    try:\n"
        f"        main({argv!r})\n"
        "    except SystemExit:\n"
        "        pass\n"
        f"print(' '.join(m for m in {HEAVY!r} if m in sys.modules))\n"
        "print(text.getvalue())\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    heavy, _, text = out.stdout.partition("\n")
    return text, set(heavy.split())


@pytest.mark.parametrize("argv", [["--help"]] + [[c, "--help"] for c in SUBCOMMANDS])
def test_help_imports_no_pyvista_vtk_numba_scipy_or_qt(argv):
    text, heavy = loaded_by(argv)
    assert "usage: kviewer" in text
    assert heavy == set()


def test_render_help_lists_every_view_and_preset():
    text, _ = loaded_by(["render", "--help"])
    flat = " ".join(text.split())
    for v in VIEW_NAMES:
        assert f"{v.name}: {' '.join(v.summary.split())}" in flat
    assert "{" + ",".join(PRESET_NAMES) + "}" in flat


def test_the_views_catalog_names_the_registry_in_its_order():
    from kviewer.scene.views import VIEWS

    assert [tuple(v) for v in VIEW_NAMES] == [(v.name, v.title, v.summary) for v in VIEWS.values()]


def test_the_presets_names_are_those_of_the_presets():
    assert PRESET_NAMES == tuple(PRESETS)
    assert all(PRESETS[name].name == name for name in PRESET_NAMES)


def after_a_picture(tmp_path, then: str) -> list[str]:
    """In a fresh interpreter: a small picture from the command line (``status``), then
    the code ``then``; the lines it printed."""
    out = tmp_path / "dini.png"
    argv = ["render", "--preset", "dini", "--n", "16", "--size", "64", "64", "--out", str(out)]
    code = f"import sys\nfrom kviewer.cli import main\nstatus = main({argv!r})\n{then}"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stat().st_size > 0
    return done.stdout.splitlines()


def test_a_picture_loads_neither_pyqtgraph_nor_all_of_vtk_and_the_window_not_vtk(tmp_path):
    """A picture from the command line needs pyvista, not the window's plots (pyqtgraph);
    and ``import vtk`` loads every VTK module (1.1 s against 0.27 s for the classes
    kviewer uses): the window's modules imported it through the views panel, the
    inspector and two teaching views."""
    picture, window = after_a_picture(
        tmp_path,
        "print(status, *(m in sys.modules for m in ('pyvista', 'pyqtgraph', 'vtk')))\n"
        "import kviewer.app.window, kviewer.scene.views\n"
        "print('vtk' in sys.modules, 'vtkmodules' in sys.modules)\n",
    )[-2:]
    assert picture.split() == ["0", "True", "False", "False"]  # rendered, without them
    assert window.split() == ["False", "True"]


def test_a_picture_runs_no_pyplot_and_pyplot_works_after_it(tmp_path):
    """pyvista's plotting imports matplotlib.pyplot at its top; running it took 0.35-0.65
    s of each start (kviewer.deferred). A picture from the command line leaves it
    unrun; code that uses pyplot afterwards gets the real module, through a new import
    and through the names bound to the stand-in alike."""
    picture, after = after_a_picture(
        tmp_path,
        "import pyvista.plotting.colors as colors\n"
        "print(status, type(sys.modules['matplotlib.pyplot']).__name__)\n"
        "import matplotlib\n"
        "matplotlib.use('Agg')\n"
        "import matplotlib.pyplot as plt\n"
        "fig, ax = plt.subplots()\n"
        "(line,) = ax.plot([0, 1], [1, 0])\n"
        "real = sys.modules['matplotlib.pyplot']\n"
        "print(type(real).__name__, matplotlib.pyplot is real, colors.plt.figure is real.figure,\n"
        "      len(colors.plt.rcParams['axes.prop_cycle']) > 0, len(line.get_xdata()))\n",
    )[-2:]
    assert picture.split() == ["0", "DeferredModule"]
    assert after.split() == ["module", "True", "True", "True", "2"]


def test_pyplot_imported_before_is_left_as_it_is():
    code = (
        "import sys\n"
        "import matplotlib.pyplot as plt\n"
        "from kviewer.deferred import defer_pyplot\n"
        "print(defer_pyplot(), sys.modules['matplotlib.pyplot'] is plt)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["False", "True"]


def test_the_window_and_a_picture_of_a_preset_load_no_numba_before_their_first_surface():
    """numba's import and first kernel load were 0.7 s of the window's 3.5 s start; the
    first surface is solved with numpy's kernels (kviewer.core._kernels_np), and the
    window's modules imported numba through the convergence study's kernels."""
    code = (
        "import sys\n"
        "import kviewer.app.window, kviewer.cli.render, kviewer.web.page\n"
        "print('numba' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["False"]
