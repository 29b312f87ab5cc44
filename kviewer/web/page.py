"""One browser's scene: the session, its frames and the trame page that shows them.

:class:`WebScene` holds a validated :class:`Session` (the one state, as in the window),
a :class:`Pipeline` and a :class:`KScene` on an off-screen pyvista plotter, the desktop's
own scene code: ``show_frames`` puts the frames into it, and trame-vtk's
``VtkLocalView`` ships its actors to vtk.js, which draws them in the browser. Every edit
from the page goes through :meth:`Session.replace`, so a refusal is the core's
ValueError with its reason, shown on the page; the widget goes back to the value in use
(a refused formula stays in its field for correction, as in the window).

Frames are computed latest-wins: an edit starts a solve at once when none is in flight,
otherwise the latest edit is solved right after the one in flight, so a slider dragged
on a busy machine never queues frames. The solve runs in a worker thread (numba and
numpy release the GIL); the scene and the page are touched only from the event loop.

What a page can trigger is listed here and nothing else: the controls' state keys
(each value checked by the session) and the triggers of
:data:`~kviewer.web.rules.TRIGGERS`.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import os
import tempfile
import time

import numpy as np

from ..core.animation import AnimationSettings, family_lambdas
from ..core.curves import formula_text, kind_of
from ..core.pipeline import Pipeline, needs_smooth
from ..core.presets import PRESETS
from ..core.session import COLOR_MODES, Session
from ..scene.html import page_legend
from ..scene.offscreen import offscreen_plotter
from ..scene.render import render_session, show_frames
from ..scene.scene import KScene
from .curves import (
    KINDS,
    add_knot,
    curve_plot,
    remove_knot,
    with_kind,
    with_knot,
    with_text,
)
from .rules import MAX_UPLOAD_BYTES, TRIGGERS, check_size
from .upload import session_from_upload

__all__ = ["LAM_RANGE", "VIEW_MOST", "WebScene"]

LAM_RANGE = (0.1, 10.0)  # the window's log slider
VIEW_MOST = 128  # cells a side the browser is sent (every k-th vertex beyond): bandwidth
SHOWN_WAIT_S = 2.0  # the longest the family waits for the page to show a frame
PICTURE_SIZE = (1920, 1080)  # the download, as the window's picture export
DISPLAY_KEYS = (
    "show_net",
    "show_lines",
    "show_smooth",
    "smooth_opacity",
    "color_by",
    "show_chain",
    "show_segments",
    "highlight_axes",
    "show_singular",
)
CURVES = ("a0", "b0")
_VAR = {"a0": "x", "b0": "y"}  # each curve's argument, as the reasons name it


def _side(s: Session, name: str) -> tuple[float, float]:
    """The interval a curve lives on: a0 on [x0, x1], b0 on [y0, y1]."""
    box = s.box
    return (box.x0, box.x1) if name == "a0" else (box.y0, box.y1)


class WebScene:
    """The scene of one browser (see the module docstring). ``server`` is a trame server
    (``client_type="vue3"``) that this object lays out and answers."""

    def __init__(self, server, session: Session) -> None:
        self.server = server
        self.state, self.ctrl = server.state, server.controller
        session.validate()
        check_size(session)
        self.session = session
        self._good = session  # the session of the frames on screen
        self.pipeline = Pipeline()
        self.plotter = offscreen_plotter(1200, 800)
        self.scene = KScene(self.plotter)
        self.family = AnimationSettings(kind="family")
        self._mine: dict[str, object] = {}  # state values the server set (not edits)
        self._busy = self._dirty = False
        self._refit = True
        self._anim_lam: float | None = None
        self._anim: asyncio.Task | None = None
        self.last_frame_ms = 0.0
        self._helper = None
        self._shown = asyncio.Event()  # the page has shown the last scene sent
        self._build_layout()
        self._connect()
        self._sync_widgets()

    # --- the page ----------------------------------------------------------------------
    def _build_layout(self) -> None:
        from trame.ui.vuetify3 import SinglePageWithDrawerLayout
        from trame.widgets import client, html
        from trame.widgets import vuetify3 as v
        from trame_vtk.modules import vtk as vtk_module
        from trame_vtk.widgets import vtk as vtkw

        state = self.state
        state.trame__title = "kviewer"
        state.error = ""
        state.preset_items = [{"title": p.title, "value": name} for name, p in PRESETS.items()]
        state.kind_items = [{"title": t, "value": k} for k, t in KINDS.items()]
        state.color_items = [{"title": m, "value": m} for m in COLOR_MODES]
        state.lam_lo, state.lam_hi = (math.log10(v) for v in LAM_RANGE)
        state.legend = None
        state.caption = ""
        state.note = ""
        state.playing = False
        state.scene_shown = 0
        state.upload = None
        state.busy_text = ""

        with SinglePageWithDrawerLayout(self.server, width=380) as layout:
            layout.title.set_text("kviewer")
            with layout.toolbar:
                html.Span("{{ scene_title }}", classes="text-subtitle-1 ml-2", id="scene_title")
                v.VSpacer()
                v.VBtn(
                    "Reset view",
                    prepend_icon="mdi-camera-retake",
                    variant="text",
                    id="reset_camera",
                    click="trigger('reset_camera')",
                )
                v.VBtn(
                    "Download PNG",
                    prepend_icon="mdi-download",
                    variant="tonal",
                    href="kviewer.png",
                    # a download, not a navigation: following the link closed the page's
                    # websocket ("Connection closed" once the file had come)
                    download="kviewer.png",
                    __properties=["download"],
                    id="download",
                    classes="mr-2",
                )
            with layout.drawer as drawer:
                drawer.classes = "pa-3"
                self._controls(v, html)
            with layout.content:
                with html.Div(style="position: relative; width: 100%; height: 100%;"):
                    client.SizeObserver("view_size")
                    self.view = vtkw.VtkLocalView(
                        self.plotter.ren_win,
                        ref="kview",
                        after_scene_loaded="scene_shown = scene_shown + 1",
                        style="position: absolute; inset: 0;",
                    )
                    self._helper = vtk_module.get_helper(self.server)
                    self._overlays(v, html)
            layout.footer.hide()

    def _controls(self, v, html) -> None:
        h = "text-overline mt-2"
        html.Div("Scene", classes=h)
        v.VSelect(
            id="preset",
            label="Preset",
            v_model=("preset", ""),
            items=("preset_items",),
            density="compact",
            hide_details=True,
        )
        v.VFileInput(
            id="upload",
            label="Open a session (.json) or a kviewer PNG",
            accept=".json,.png,application/json,image/png",
            density="compact",
            hide_details=True,
            prepend_icon="mdi-folder-open",
            classes="mt-2",
            model_value=("upload_shown", None),
            # checked here too, so that a large file is not even sent
            update_modelValue=(
                "(f) => { const one = Array.isArray(f) ? f[0] : f; if (!one) return;"
                f" if (one.size > {MAX_UPLOAD_BYTES}) {{ error = one.name + ': the file has '"
                " + one.size + ' bytes; at most 1048576 (1 MiB) are taken'; }"
                " else { upload = one; } }"
            ),
        )
        html.Div("Spectral parameter", classes=h)
        with html.Div(classes="d-flex align-center"):
            v.VBtn(
                icon=("playing ? 'mdi-pause' : 'mdi-play'",),
                id="play",
                size="small",
                variant="tonal",
                click="trigger('play')",
                title="Play / pause the associated family (lambda from 1/3 to 3)",
                classes="mr-3",
            )
            v.VSlider(
                id="lam",
                v_model=("lam_t", 0.0),
                min=("lam_lo",),
                max=("lam_hi",),
                step=0.005,
                hide_details=True,
                density="compact",
                color="primary",
            )
            html.Span(
                "{{ lam_text }}",
                id="lam_value",
                classes="ml-3 text-body-2",
                style="min-width: 5.5em;",
            )
        html.Div("Baecklund chain", classes=h)
        v.VSelect(
            id="stage",
            label="Stage shown",
            v_model=("stage", 0),
            items=("stage_items", []),
            disabled=("stage_items.length < 2",),
            density="compact",
            hide_details=True,
        )
        for key, model, text in (
            ("chain", "show_chain", "All stages together"),
            ("show_segments", "show_segments", "Segments F → F~"),
        ):
            v.VCheckbox(
                id=key,
                label=text,
                v_model=(model, False),
                disabled=("stage_items.length < 2",),
                density="compact",
                hide_details=True,
            )
        html.Div("Display", classes=h)
        with html.Div(classes="d-flex flex-wrap"):
            for key, text in (
                ("show_net", "Net"),
                ("show_lines", "Asymptotic lines"),
                ("show_smooth", "Smooth surface"),
                ("highlight_axes", "Axis curves x\u00a0=\u00a00, y\u00a0=\u00a00"),
                ("show_singular", "Singular curves"),
            ):
                v.VCheckbox(
                    id=key,
                    label=text,
                    v_model=(key, False),
                    density="compact",
                    hide_details=True,
                    style="flex: 0 0 50%;",
                )
        with html.Div(classes="d-flex align-center"):
            v.VSelect(
                id="color_by",
                label="Colour by",
                v_model=("color_by", "phi"),
                items=("color_items",),
                density="compact",
                hide_details=True,
                style="max-width: 9em;",
                classes="mr-3",
            )
            v.VSlider(
                id="smooth_opacity",
                label="Opacity",
                v_model=("smooth_opacity", 0.35),
                min=0,
                max=1,
                step=0.05,
                thumb_label=True,  # the value, while it is moved
                hide_details=True,
                density="compact",
            )
        for name, var in _VAR.items():
            self._curve_editor(v, html, name, var)

    def _curve_editor(self, v, html, name: str, var: str) -> None:
        # as the README and the tables write them: the overline style's capitals read
        # "A0(X) = Φ_X(X, 0)" (a usability trial)
        title = "a0(x) = φ<sub>x</sub>(x, 0)" if name == "a0" else "b0(y) = φ(0, y)"
        html.Div(title, classes="text-body-2 font-weight-medium mt-3")
        with html.Div(classes="d-flex align-center"):
            v.VSelect(
                id=f"{name}_kind",
                v_model=(f"{name}_kind", "cubic"),
                items=("kind_items",),
                density="compact",
                hide_details=True,
                # a fixed width: a refused formula's message beside it squeezed it to "Form…"
                style="flex: 0 0 11em; max-width: 11em;",
                update_modelValue=f"(k) => trigger('curve_kind', ['{name}', k])",
            )
            v.VTextField(
                id=f"{name}_formula",
                v_if=f"{name}_kind === 'formula' || {name}_kind === 'constant'",
                v_model=(f"{name}_text", ""),
                error_messages=(f"{name}_error", ""),
                density="compact",
                hide_details="auto",
                classes="ml-2",
                hint="Enter applies",
                __events=[("keydown_enter", "keydown.enter")],
                keydown_enter=f"trigger('curve_text', ['{name}', {name}_text])",
            )
        html.Div(
            v_html=(f"{name}_svg", ""),
            id=f"{name}_plot",
            classes="kv-plot",
        )
        with html.Div(v_if=f"{name}_knots.length", classes="kv-knots"):
            with html.Table():
                with html.Tr():
                    html.Th(var)
                    html.Th(f"{name}({var})")
                    html.Th()
                with html.Tr(v_for=f"(row, k) in {name}_knots", key="k"):
                    for coord in ("x", "y"):
                        bad = f"{name}_bad === k + ':{coord}'"  # the cell refused last
                        with html.Td():
                            html.Input(
                                id=(f"'{name}_{coord}_' + k",),
                                value=(f"row.{coord}",),
                                classes=(f"{bad} ? 'kv-bad' : ''",),
                                title=(f"{bad} ? {name}_error : ''",),
                                change=(
                                    f"trigger('knot', ['{name}', k, '{coord}', "
                                    "$event.target.value])"
                                ),
                            )
                    with html.Td():
                        v.VBtn(
                            icon="mdi-close",
                            size="x-small",
                            variant="text",
                            title="Remove this knot",
                            click=f"trigger('knot_remove', ['{name}', k])",
                        )
            v.VBtn(
                "Add knot",
                size="small",
                variant="text",
                prepend_icon="mdi-plus",
                id=f"{name}_add",
                click=f"trigger('knot_add', ['{name}'])",
            )
        self.state[f"{name}_knots"] = []
        self.state[f"{name}_error"] = ""
        self.state[f"{name}_bad"] = ""  # "k:x" or "k:y": a refused cell, marked with the
        # curve's reason ({name}_error)

    def _overlays(self, v, html) -> None:
        from trame.widgets import client

        client.Style(
            ".kv-plot svg { width: 100%; height: auto; display: block; }"
            ".kv-knots table { width: 100%; border-collapse: collapse; font-size: 0.85em; }"
            ".kv-knots input { width: 100%; border: 1px solid #ccc; border-radius: 3px;"
            " padding: 1px 4px; }"
            ".kv-knots th { text-align: left; font-weight: 500; }"
            ".kv-knots input.kv-bad { border-color: #b00020; background: #fdecee; }"
            ".kv-legend { position: absolute; left: 50%; bottom: 14px; width: 44%;"
            " transform: translateX(-50%); pointer-events: none; font-size: 18px;"
            " color: #333; text-align: center; }"
            ".kv-bar { height: 18px; border: 1px solid #555; }"
            ".kv-ticks { position: relative; height: 1.6em; }"
            ".kv-tick { position: absolute; top: 0; transform: translateX(-50%); }"
            ".kv-tick::before { content: ''; position: absolute; left: 50%; top: -5px;"
            " height: 5px; border-left: 1px solid #555; }"
            ".kv-caption { position: absolute; left: 16px; top: 10px; font-size: 20px;"
            " color: #333; pointer-events: none; }"
            ".kv-note { position: absolute; right: 16px; top: 10px; font-size: 16px;"
            " color: #555; pointer-events: none; text-align: right; }"
        )
        html.Div("{{ caption }}", classes="kv-caption", id="caption")
        html.Div("{{ note }}", classes="kv-note", id="note")
        with html.Div(v_if="legend", classes="kv-legend", id="legend"):
            html.Div("{{ legend.title }}", style="margin-bottom: 4px;")
            html.Div(classes="kv-bar", style=("{ background: legend.gradient }",))
            with html.Div(classes="kv-ticks"):
                html.Span(
                    "{{ t.text }}",
                    v_for="t in legend.ticks",
                    key="t.text",
                    classes="kv-tick",
                    style=("{ left: t.at + '%' }",),
                )
        v.VAlert(
            v_if="error",
            id="error",
            type="warning",
            variant="elevated",
            closable=True,
            text=("error",),
            style="position: absolute; left: 16px; right: 16px; top: 48px; z-index: 10;",
            click_close="error = ''",
        )

    # --- what the page may do ----------------------------------------------------------
    def _connect(self) -> None:
        st, ctrl = self.state, self.ctrl
        st.change("preset")(self._on_preset_change)
        st.change("lam_t")(self._on_lam_change)
        st.change("stage")(self._on_stage_change)
        st.change("upload")(self._on_upload_change)
        st.change("scene_shown")(lambda **_: self._shown.set())
        st.change("view_size")(self._on_view_size_change)
        for key in DISPLAY_KEYS:
            st.change(key)(lambda key=key, **kw: self._on_display_change(key, kw.get(key)))
        for name in TRIGGERS:  # the only triggers the front server lets through
            ctrl.trigger(name)(getattr(self, f"_{name}"))
        ctrl.on_server_bind.add(self._bind_routes)
        ctrl.on_client_connected.add(lambda **_: self._push_scene(camera=True))

    def _bind_routes(self, wslink_server) -> None:
        from aiohttp import web

        async def picture(_request):
            s = self.session
            try:
                data = await asyncio.to_thread(self.picture, s)
            except (ValueError, OSError, RuntimeError) as exc:
                return web.Response(status=422, text=f"no picture: {exc}")
            name = (s.preset or "scene").replace('"', "")
            return web.Response(
                body=data,
                content_type="image/png",
                headers={"Content-Disposition": f'attachment; filename="kviewer-{name}.png"'},
            )

        wslink_server.app.router.add_get("/kviewer.png", picture)

    def _is_mine(self, key: str, value) -> bool:
        """Whether a state change is the server's own write (not an edit); the first edit
        of a key forgets what the server wrote there."""
        if key in self._mine and self._mine[key] == value:
            return True
        self._mine.pop(key, None)
        return False

    def _set(self, **values) -> None:
        self._mine.update(values)
        self.state.update(values)

    def _on_preset_change(self, preset=None, **_) -> None:
        if self._is_mine("preset", preset) or not preset:
            return
        try:
            self._open(Session.from_preset(str(preset)))
        except ValueError as exc:
            self.refuse(str(exc))

    def _on_lam_change(self, lam_t=None, **_) -> None:
        if self._is_mine("lam_t", lam_t):
            return
        try:
            t = float(lam_t)
        except (TypeError, ValueError):
            return self.refuse(f"lambda must be a number, got {str(lam_t)[:40]!r}")
        if not math.isfinite(t):
            return self.refuse("lambda must be finite")
        self.edit(lam=float(10.0**t))

    def _on_stage_change(self, stage=None, **_) -> None:
        if not self._is_mine("stage", stage):
            self.edit(stage=stage)

    def _on_display_change(self, key: str, value) -> None:
        if not self._is_mine(key, value):
            self.edit(**{key: value})

    def _on_view_size_change(self, view_size=None, **_) -> None:
        try:  # the SizeObserver's {"size": {"width", "height", "x", "y"}, ...}
            w, h = int(view_size["size"]["width"]), int(view_size["size"]["height"])
        except (TypeError, KeyError, ValueError):
            return
        w, h = min(max(w, 100), 4096), min(max(h, 100), 4096)
        if tuple(self.plotter.window_size) != (w, h):
            self.plotter.window_size = (w, h)
            self._request(refit=True)

    def _on_upload_change(self, upload=None, **_) -> None:
        if upload is None or self._is_mine("upload", upload):
            return
        self._set(upload=None, upload_shown=None)
        name = str(upload.get("name", "the file"))[:80] if isinstance(upload, dict) else "?"
        content = upload.get("content") if isinstance(upload, dict) else None
        if isinstance(content, list):
            content = b"".join(bytes(c) for c in content)
        try:
            s = session_from_upload(content)
            check_size(s)
        except ValueError as exc:
            return self.refuse(f"{name}: {exc}")
        self._open(s)

    def _play(self) -> None:
        """Play or pause the family. A trigger, not a state change: trame's page sends its
        state only after 50 ms with no call in flight, and while frames came its pause
        waited for ever (a usability trial); a trigger is sent at once."""
        if self._anim is None:
            self._anim = asyncio.get_running_loop().create_task(self._animate())
        else:
            self._anim.cancel()
            self._anim = None
            self._caption()  # the paused frame stays, and says so
        self._set(playing=self._anim is not None)

    # --- curve edits -------------------------------------------------------------------
    def _curve_edit(self, name, make, cell: str = "") -> None:
        """Apply ``make(curve, lo, hi)`` to curve ``name``; ``cell``: the knot table's
        cell typed in ("k:x"), which a refusal marks with its reason (the value goes
        back to the curve's, as in the window's table)."""
        if name not in CURVES:
            return self.refuse(f"no curve {str(name)[:20]!r}")
        s = self.session
        curve = getattr(s, name)
        try:
            new = make(curve, *_side(s, name))
        except ValueError as exc:
            self._set(**{f"{name}_error": str(exc)})
            self.refuse(f"{name}: {exc}", keep=(f"{name}_text",))
            if cell:
                self._set(**{f"{name}_bad": cell})
            return
        except (ArithmeticError, RecursionError, TypeError, MemoryError) as exc:
            return self.refuse(f"{name}: refused ({type(exc).__name__})")
        if self.edit(**{name: new}, prefix=f"{name}: ", keep=(f"{name}_text",)):
            self._set(**{f"{name}_error": ""})

    def _curve_kind(self, name=None, kind=None) -> None:
        self._curve_edit(name, lambda c, lo, hi: with_kind(c, str(kind), lo, hi))

    def _curve_text(self, name=None, text=None) -> None:
        var = _VAR.get(name, "x")
        self._curve_edit(name, lambda c, lo, hi: with_text(c, text, lo, hi, var))

    def _knot(self, name=None, k=None, coord=None, text=None) -> None:
        var = _VAR.get(name, "x")
        self._curve_edit(
            name, lambda c, lo, hi: with_knot(c, k, coord, text, var), cell=f"{k}:{coord}"
        )

    def _knot_add(self, name=None) -> None:
        self._curve_edit(name, lambda c, lo, hi: add_knot(c))

    def _knot_remove(self, name=None, k=None) -> None:
        self._curve_edit(name, lambda c, lo, hi: remove_knot(c, k))

    def _reset_camera(self) -> None:
        self._request(refit=True)

    # --- the session -------------------------------------------------------------------
    def edit(self, prefix: str = "", keep: tuple[str, ...] = (), **changes) -> bool:
        """Apply ``changes`` to the session (True), or refuse them with the session's
        reason and show the session's values again, but for the state keys ``keep``
        (False)."""
        try:
            new = self.session.replace(**changes)
            if "n" in changes or "chain" in changes:
                check_size(new)
        except ValueError as exc:
            self.refuse(prefix + str(exc), keep=keep)
            return False
        self._anim_lam = None if self._anim is None else self._anim_lam
        if new == self.session:
            return True
        self.session = new
        self._set(error="")
        self._sync_widgets()
        self._request(refit=_refits(changes))
        return True

    def _open(self, s: Session) -> None:
        """Show another session (a preset, an uploaded file), framed anew."""
        self.session = s
        self._anim_lam = None
        self._set(error="")
        self._sync_widgets()
        self._request(refit=True)

    def refuse(self, reason: str, keep: tuple[str, ...] = ()) -> None:
        """Show why an input was refused; the widgets show the session in use again."""
        self._set(error=reason)
        self._sync_widgets(keep=keep)

    def _sync_widgets(self, keep: tuple[str, ...] = ()) -> None:
        """Every control shows the session (a refused value goes back); ``keep``: state
        keys left as typed (a refused formula)."""
        s = self.session
        d = s.display
        lo, hi = LAM_RANGE
        values = {
            "preset": s.preset if s.preset in PRESETS else "",
            "scene_title": _title(s),
            "lam_t": round(math.log10(min(max(s.lam, lo), hi)), 6),
            "stage": s.shown_stage,
            "stage_items": [
                {"title": f"F{k}" + (" (seed)" if k == 0 else ""), "value": k}
                for k in range(len(s.chain) + 1)
            ],
            **{key: getattr(d, key) for key in DISPLAY_KEYS},
        }
        for name in CURVES:
            curve = getattr(s, name)
            values[f"{name}_kind"] = kind_of(curve)
            values[f"{name}_text"] = formula_text(curve)
            values[f"{name}_knots"] = (
                [{"x": f"{x:.6g}", "y": f"{y:.6g}"} for x, y in zip(curve.x, curve.y)]
                if hasattr(curve, "x")
                else []
            )
            values[f"{name}_svg"] = _svg(curve_plot(curve, *_side(s, name)))
            values[f"{name}_bad"] = ""  # the cells show the curve's values: none refused
        for key in keep:
            values.pop(key, None)
        # a value equal to the state's is not sent again and would never come back: the
        # client must see its refused value replaced, so the server's write is forced
        self._set(**values)
        if self.server.protocol:
            self.server.force_state_push(*values)
        self._lam_text()

    # --- frames ------------------------------------------------------------------------
    def _request(self, refit: bool = False) -> None:
        self._refit = self._refit or refit
        self._dirty = True
        if not self._busy:
            self._busy = True
            asyncio.get_running_loop().create_task(self._frames())

    async def _frames(self) -> None:
        try:
            while self._dirty:
                self._dirty = False
                s, lam = self.session, self._anim_lam
                t0 = time.perf_counter()
                try:
                    net, smooth = await asyncio.to_thread(self.compute, s, lam)
                except (ValueError, FloatingPointError, MemoryError, np.linalg.LinAlgError) as exc:
                    if s is self.session:  # the last good scene comes back, and why
                        self.session = self._good
                        with self.state:
                            self.refuse(str(exc))
                    continue
                with self.state:  # a task, not a handler: the state is flushed here
                    self.draw(s, net, smooth)
                self.last_frame_ms = (time.perf_counter() - t0) * 1e3
                await asyncio.sleep(0)  # let the page's next messages in
        finally:
            self._busy = False

    def compute(self, s: Session, lam: float | None = None):
        """The net and (when shown) the smooth frame of ``s`` at ``lam`` (default the
        session's), at the web view's display budget. The smooth surface is the window's
        drag preview (degree 8, within 1e-8 of the full surface on the presets; the full
        degree re-marches the frame for seconds at each new lambda); the downloaded
        picture has the full one. Any thread; one at a time."""
        net = self.pipeline.net_frame(s, lam=lam, most=VIEW_MOST, stages=s.display.show_chain)
        smooth = None
        if needs_smooth(s):  # the preview degree: the full one costs seconds a lambda
            smooth = self.pipeline.smooth_frame(s, lam=lam, net=net, most=VIEW_MOST, preview=True)
        return net, smooth

    def draw(self, s: Session, net, smooth) -> None:
        """Put the frames into the scene and send it to the browser (event loop only)."""
        show_frames(self.scene, s, net, smooth)
        camera = self._refit
        if camera:
            self.scene.reset_camera()
            self._refit = False
        self._good = s
        self._shown_lam = net.lam
        self._push_scene(camera=camera)
        self._set(legend=page_legend(self.scene))
        self._lam_text()
        self._caption()

    def _push_scene(self, camera: bool = False) -> None:
        """The scene's actors to vtk.js (the local view's delta, which the browser draws,
        and its full state for a reload), and the server's camera when the view was
        framed anew."""
        if self._helper is None or not self.server.protocol:
            return
        self.view.update()
        if camera:
            cam = self.plotter.camera
            self.server.js_call(
                "kview",
                "setCamera",
                {
                    "position": cam.GetPosition(),
                    "focalPoint": cam.GetFocalPoint(),
                    "viewUp": cam.GetViewUp(),
                    "viewAngle": cam.GetViewAngle(),
                },
            )

    def _lam_text(self) -> None:
        lam = getattr(self, "_shown_lam", self.session.lam)
        self._set(lam_text=f"λ = {lam:.3g}")

    def _caption(self) -> None:
        s = self.session
        lam = getattr(self, "_shown_lam", s.lam)
        parts = [f"λ = {lam:.3g}"]
        if s.chain:
            parts.append(f"stage F{s.shown_stage}")
        if self._anim_lam is not None and self._anim is None:
            parts.append("(paused animation)")
        note = ""
        if s.chain and s.display.show_chain and s.shown_stage > 0:
            k = s.shown_stage  # "F0 … F0" for one ghost read as a typo (a trial)
            note = f"ghosted: {'F0' if k == 1 else f'F0 … F{k - 1}'}, solid: F{k}"
        self._set(caption="   ·   ".join(parts), note=note)

    async def _animate(self) -> None:
        """The associated family, lambda = exp(t) over [1/L, L] (ping-pong), at most at the
        settings' frame rate and at the page's pace: the next frame is solved once the
        page has shown the last one (its ``scene_shown``, which trame's page sends only
        after 50 ms with no call in flight, with the page's own edits). Frames sent
        faster than the page fetched them kept it busy, so a pause or a preset never
        reached the server, and vtk.js applied the arrays of a frame it had cached
        before those of an earlier one still on the way: the net and the smooth surface
        stood at other lambdas than the caption (a usability trial). The session is not
        changed; pausing keeps the frame."""
        a = self.family
        lams = family_lambdas(a.L, a.count, a.sweep_mode)
        loop = asyncio.get_running_loop()
        t0 = loop.time()
        try:
            while True:
                t = loop.time()
                self._anim_lam = float(lams[int((t - t0) * a.fps) % len(lams)])
                self._shown.clear()
                self._request()
                with contextlib.suppress(TimeoutError):  # a page gone, or hidden
                    await asyncio.wait_for(self._shown.wait(), SHOWN_WAIT_S)
                await asyncio.sleep(max(0.0, 1.0 / a.fps - (loop.time() - t)))
        except asyncio.CancelledError:
            pass

    # --- the download --------------------------------------------------------------------
    def picture(self, s: Session) -> bytes:
        """A PNG of the session (the window's export size, carrying the session, as every
        kviewer picture), rendered off-screen; any thread."""
        with tempfile.TemporaryDirectory(prefix="kviewer-web-") as folder:
            path = os.path.join(folder, "kviewer.png")
            render_session(s, path, size=PICTURE_SIZE, pipeline=Pipeline())
            with open(path, "rb") as fh:
                return fh.read()

    # --- start ---------------------------------------------------------------------------
    def warm_up(self) -> None:
        """Load numba's kernels (a class's frames cost less CPU with them) and solve the
        first frame, and one at another lambda, before the first browser comes."""
        from ..core.warm import warm

        warm()
        net, smooth = self.compute(self.session)
        self.compute(self.session, lam=self.session.lam * 1.01)
        net, smooth = self.compute(self.session)
        self.draw(self.session, net, smooth)


def _title(s: Session) -> str:
    """The preset's title, "(edited)" once the surface's data differ from it (the page
    kept saying "Generic K-surface" over curves of the student's own: a trial)."""
    if s.preset not in PRESETS:
        return "(own scene)"
    p = Session.from_preset(s.preset)
    same = all(getattr(s, k) == getattr(p, k) for k in ("a0", "b0", "r", "n", "sampling", "chain"))
    return PRESETS[s.preset].title + ("" if same else " (edited)")


def _refits(changes: dict) -> bool:
    """Edits after which the camera frames the surface anew (as in the window: a preset,
    a file, the domain, the chain or the stage; not lambda, n or the curves)."""
    return bool({"r", "chain", "stage", "show_chain"} & set(changes))


def _svg(plot: dict) -> str:
    """The curve's plot as an SVG string (numbers and tick texts made here only)."""
    from .curves import HEIGHT, WIDTH

    parts = [
        f'<svg viewBox="0 0 {WIDTH:g} {HEIGHT + 16:g}" xmlns="http://www.w3.org/2000/svg">',
        f'<rect x="0" y="0" width="{WIDTH:g}" height="{HEIGHT:g}" fill="#fafafa" stroke="#ccc"/>',
    ]
    for t in plot["xticks"]:
        parts.append(
            f'<line x1="{t["at"]}" x2="{t["at"]}" y1="0" y2="{HEIGHT:g}" stroke="#eee"/>'
            f'<text x="{t["at"]}" y="{HEIGHT + 12:g}" font-size="10" text-anchor="middle" '
            f'fill="#555">{t["text"]}</text>'
        )
    for t in plot["yticks"]:
        parts.append(
            f'<line x1="0" x2="{WIDTH:g}" y1="{t["at"]}" y2="{t["at"]}" stroke="#eee"/>'
            f'<text x="3" y="{t["at"] - 2}" font-size="10" fill="#555">{t["text"]}</text>'
        )
    if 0 <= plot["zero"] <= HEIGHT:
        z = plot["zero"]
        parts.append(f'<line x1="0" x2="{WIDTH:g}" y1="{z}" y2="{z}" stroke="#999"/>')
    parts.append(f'<path d="{plot["path"]}" fill="none" stroke="#0a4c86" stroke-width="2"/>')
    for p in plot["knots"]:
        parts.append(f'<circle cx="{p["x"]}" cy="{p["y"]}" r="4" fill="#9b2226"/>')
    parts.append("</svg>")
    return "".join(parts)
