"""kviewer in Jupyter: :func:`show` gives the 3D view of a session with sliders for
lambda (the associated family) and the stage of the Baecklund chain.

The view is the desktop's own scene code, not a second renderer of the net: the session
goes through :class:`~kviewer.core.pipeline.Pipeline` (the window's display budget of
:data:`~kviewer.core.pipeline.DISPLAY_MAX` cells a side), into a
:class:`~kviewer.scene.scene.KScene` on an off-screen pyvista plotter, updated in place
by :func:`~kviewer.scene.render.show_frames`, and its picture (a PNG carrying the
session, as every PNG kviewer writes) goes into an ``ipywidgets.Image``.

Why a picture and not a 3D widget in the page: it works in every front end and without
any network. In JupyterLab the sliders re-render through the kernel; in a plain
``jupyter execute`` run, on nbviewer or GitHub, or after nbconvert (no widget manager:
nbconvert's HTML would load the widgets from a CDN) the output still shows the scene,
because the widget's display carries the PNG of its current picture beside the widget
view. trame's Jupyter integration would rotate in 3D but needs a server and, for
vtk.js, assets that are not all offline; for a rotatable scene,
:meth:`SceneView.save_html` writes the self-contained page of :mod:`kviewer.scene.html`.

No Qt: importing this module imports neither PySide6 nor pyvistaqt
(tests/notebook checks it in a fresh interpreter).
"""

from __future__ import annotations

import base64
import os

import ipywidgets as widgets
import numpy as np

from .core.pipeline import DISPLAY_MAX, Pipeline, needs_smooth
from .core.presets import PRESETS, Preset, get_preset
from .core.session import Session

__all__ = ["SceneView", "as_session", "show"]

LAM_RANGE = (0.1, 10.0)  # lambda on a log slider, as in the window


def as_session(what: Session | Preset | str | os.PathLike, **changes) -> Session:
    """A Session from a Session, a Preset, a preset's name or a file kviewer opens (a
    session .json, or a PNG or HTML page kviewer wrote), with ``changes`` applied through
    :meth:`Session.replace` (``n=64``, ``lam=0.5``, ``chain=[(1.0, 0.0)]``, or a display
    option such as ``show_smooth=False``). ValueError with the reason otherwise."""
    if isinstance(what, Session):
        s = what
    elif isinstance(what, Preset):
        s = Session.from_preset(what)
    elif isinstance(what, str) and what in PRESETS:
        s = Session.from_preset(what)
    elif isinstance(what, (str, os.PathLike)) and os.path.exists(what):
        s = Session.load(what)
    elif isinstance(what, str):
        get_preset(what)  # raises, naming the presets
        raise AssertionError("unreachable")
    else:
        raise ValueError(
            f"show a Session, a Preset, a preset's name or a session file, not "
            f"{type(what).__name__}"
        )
    return s.replace(**changes) if changes else s


def show(
    session_or_preset: Session | Preset | str | os.PathLike = "generic",
    *,
    size: tuple[int, int] = (720, 540),
    lam_range: tuple[float, float] = LAM_RANGE,
    **changes,
) -> SceneView:
    """The 3D view of a session (or a preset, by name or object, or a session file) with
    a log slider for lambda and a slider for the Baecklund stage; ``changes`` go to
    :meth:`Session.replace` (``show("vacuum", n=48)``). ``size`` is the picture's size
    in pixels. The last expression of a cell displays it; ``view.session`` is the
    session as the sliders left it."""
    return SceneView(as_session(session_or_preset, **changes), size=size, lam_range=lam_range)


class SceneView(widgets.VBox):
    """The scene's picture and its two sliders (lambda, stage) in an ipywidgets VBox.

    The sliders change the session (``view.session``); each change is solved by the
    view's own :class:`Pipeline` (a lambda change costs only the frame and the Sym
    formula) and shown in the same :class:`KScene`, its meshes updated in place. As in
    the window, a new stage refits the camera and lambda does not.
    """

    def __init__(
        self,
        session: Session,
        *,
        size: tuple[int, int] = (720, 540),
        lam_range: tuple[float, float] = LAM_RANGE,
    ) -> None:
        from .scene.offscreen import offscreen_plotter
        from .scene.scene import KScene

        session.validate()
        w, h = (int(v) for v in size)
        if min(w, h) < 64 or max(w, h) > 4096:
            raise ValueError(f"size must be between 64 and 4096 pixels a side, got {w} x {h}")
        lo, hi = (float(v) for v in lam_range)
        if not 0 < lo < hi:
            raise ValueError(f"lam_range must be 0 < lo < hi, got {lam_range!r}")
        self._session = session
        self.pipeline = Pipeline()
        self._plotter = offscreen_plotter(w, h)
        self.scene = KScene(self._plotter)
        self.scene.set_quality(export=True)  # anti-aliased lines, depth-peeled smooth surface
        self._png = b""

        self.image = widgets.Image(format="png", width=w, height=h)
        steps = len(session.chain)
        self.lam = widgets.FloatLogSlider(
            value=min(max(session.lam, lo), hi),
            base=10,
            min=float(np.log10(lo)),
            max=float(np.log10(hi)),
            step=0.01,
            description="λ",
            continuous_update=False,  # solve on release: a render costs a few 100 ms
            readout_format=".3g",
        )
        self.stage = widgets.IntSlider(
            value=session.shown_stage,
            min=0,
            max=max(steps, 1),
            description="stage",
            disabled=steps == 0,
            continuous_update=False,
            tooltip="the surface of the Baecklund chain shown (0: the seed)",
        )
        self.caption = widgets.HTML()
        self.lam.observe(self._on_lam_change, names="value")
        self.stage.observe(self._on_stage_change, names="value")
        controls = widgets.HBox([self.lam, self.stage])
        super().__init__([self.caption, self.image, controls])
        self._show(refit=True)

    # --- the session ------------------------------------------------------------------
    @property
    def session(self) -> Session:
        return self._session

    def _on_lam_change(self, change) -> None:
        self._session = self._session.replace(lam=float(change["new"]))
        self._show(refit=False)

    def _on_stage_change(self, change) -> None:
        self._session = self._session.replace(stage=int(change["new"]))
        self._show(refit=True)

    def _show(self, refit: bool) -> None:
        from .core.provenance import png_bytes
        from .scene.render import show_frames

        s = self._session
        net = self.pipeline.net_frame(s, most=DISPLAY_MAX, stages=s.display.show_chain)
        smooth = (
            self.pipeline.smooth_frame(s, net=net, most=DISPLAY_MAX) if needs_smooth(s) else None
        )
        show_frames(self.scene, s, net, smooth)
        if refit:
            self.scene.reset_camera()
        self._png = png_bytes(self.scene.screenshot(), s)
        self.image.value = self._png
        self.caption.value = _caption(s)

    # --- pictures and pages -----------------------------------------------------------
    def png(self) -> bytes:
        """The picture shown, as PNG bytes (with the session in it)."""
        return self._png

    def save_html(self, path: str | os.PathLike) -> int:
        """Write the session as it is now as a self-contained, rotatable HTML page
        (:mod:`kviewer.scene.html`); returns its size in bytes."""
        from .scene.html import export_html

        return export_html(self._session, path, pipeline=self.pipeline)

    def _repr_mimebundle_(self, **kwargs):
        """The widget view and, beside it, the picture: a front end without widgets
        (nbconvert, nbviewer, a plain ``jupyter execute``) shows the PNG."""
        bundle = super()._repr_mimebundle_(**kwargs)
        if bundle is None or not self._png:
            return bundle
        bundle = dict(bundle)
        bundle["image/png"] = base64.b64encode(self._png).decode("ascii")
        return bundle

    def close(self) -> None:
        """Close the widgets and the off-screen plotter."""
        plotter, self._plotter = getattr(self, "_plotter", None), None
        if plotter is not None:
            plotter.close()
        super().close()


def _caption(s: Session) -> str:
    import html

    from .scene.html import caption

    title, line = caption(s)
    return f"<b>{html.escape(title)}</b> &nbsp; <small>{html.escape(line)}</small>"
