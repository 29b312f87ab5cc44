"""kviewer.notebook.show: the desktop's scene in an ipywidgets VBox, sliders for lambda and
the Baecklund stage, and a PNG beside the widget view for front ends without widgets."""

from __future__ import annotations

import base64
import io
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from kviewer.core.session import Session
from kviewer.scene.meshes import grid_points
from kviewer.scene.scene import COLORS

kn = pytest.importorskip("kviewer.notebook")  # the `notebook` extra


@pytest.fixture
def views():
    made = []

    def make(*args, **kwargs):
        v = kn.show(*args, **kwargs)
        made.append(v)
        return v

    yield make
    for v in made:
        v.close()


def pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def surface_fraction(img: np.ndarray) -> float:
    """The fraction of the picture that is not the scene's background colour."""
    bg = np.array([int(COLORS["background"][k : k + 2], 16) for k in (1, 3, 5)])
    return float((np.abs(img.astype(int) - bg).sum(axis=-1) > 30).mean())


def test_importing_the_notebook_module_imports_no_qt():
    code = (
        "import sys, kviewer.notebook; "
        "print(' '.join(m for m in ('PySide6', 'pyvistaqt', 'qtpy') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_show_draws_the_surface_with_its_legend_and_two_sliders(views):
    v = views("vacuum", n=16, size=(320, 240))
    img = pixels(v.png())
    assert img.shape == (240, 320, 3)
    assert surface_fraction(img) > 0.1  # the surface, not an empty view
    assert v.image.value == v.png()
    assert v.lam.value == pytest.approx(1.0)
    assert (v.stage.min, v.stage.max, v.stage.value) == (0, 1, 1)  # the vacuum's one step
    assert not v.stage.disabled
    assert "Vacuum" in v.caption.value and "stage 1 of 1" in v.caption.value


def test_the_lambda_slider_bends_the_surface_and_keeps_the_camera(views):
    v = views("two-soliton", n=16, size=(320, 240), show_smooth=False)
    before, camera = v.png(), v.scene.plotter.camera.position
    v.lam.value = 0.4
    assert v.session.lam == pytest.approx(0.4)
    assert v.png() != before and v.image.value == v.png()
    assert v.scene.plotter.camera.position == camera  # as in the window: lambda does not refit
    G = v.pipeline.net_frame(v.session).F  # the net of lambda = 0.4, every vertex
    assert np.allclose(v.scene.meshes["net"].points, grid_points(G))


def test_the_stage_slider_walks_the_chain(views):
    v = views("vacuum", n=16, size=(320, 240), chain=[(1.0, np.pi / 2), (0.6, 0.3)])
    assert (v.stage.max, v.stage.value) == (2, 2)
    shown = {}
    for k in (0, 1, 2):
        v.stage.value = k
        assert v.session.shown_stage == k
        shown[k] = np.asarray(v.scene.meshes["net"].points).copy()
    # each step moves every vertex by 2 alpha / (1 + alpha^2)
    for k, alpha in ((1, 1.0), (2, 0.6)):
        d = np.linalg.norm(shown[k] - shown[k - 1], axis=-1)
        assert np.allclose(d, 2 * alpha / (1 + alpha**2), atol=1e-9)


def test_a_session_without_a_chain_has_its_stage_slider_off(views):
    v = views("generic", n=16, size=(160, 120), show_smooth=False)
    assert v.stage.disabled


def test_the_display_carries_the_picture_beside_the_widget_view(views, tmp_path):
    v = views("pseudosphere", n=16, size=(200, 150), show_smooth=False)
    bundle = v._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle
    png = base64.b64decode(bundle["image/png"])
    assert png == v.png()
    path = tmp_path / "picture.png"
    path.write_bytes(png)
    assert Session.load(path) == v.session  # a saved picture opens as the scene


def test_show_takes_presets_sessions_and_files_and_refuses_the_rest(views, tmp_path):
    s = Session.from_preset("pseudosphere").replace(n=12, show_smooth=False)
    path = tmp_path / "s.json"
    s.save(path)
    assert kn.as_session(path) == s
    assert kn.as_session(s, lam=2.0).lam == 2.0
    with pytest.raises(ValueError, match="amsler"):  # names the presets
        kn.as_session("no-such-preset")
    with pytest.raises(ValueError, match="Session"):
        kn.as_session(42)
    with pytest.raises(ValueError):
        kn.show(s, size=(10, 10))
    with pytest.raises(ValueError):
        kn.show(s, n=0)
