"""The export dialogs: a picture (PNG, SVG, PDF) and a movie (MP4, GIF) of the view.

Both are shown through the window's prompter (:meth:`Prompter.fill
<kviewer.app.prompter.Prompter.fill>`): the tests' prompter answers ``"export-picture"``
or ``"export-movie"`` with a dict of values put into the real dialog (``set_values``),
which is then accepted, so that what is remembered and what is written is what the
dialog does.

Each remembers its last folder and values in QSettings (``export/picture/*`` and
``export/movie/*``): the next opening starts where the last accepted one ended. The
dialogs only ask; :mod:`kviewer.app.exports` writes (a picture of the frames shown,
rendered off-screen on a worker thread at exactly the size asked for; a movie by
``kviewer movie`` in a separate process).
"""

from __future__ import annotations

import os

import numpy as np
from PySide6.QtCore import QSettings, Qt
from PySide6.QtGui import QColor, QImage, QPixmap
from PySide6.QtWidgets import (
    QCheckBox,
    QColorDialog,
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QDoubleSpinBox,
    QFileDialog,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QPushButton,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

from ..core.animation import ANIMATIONS, AnimationSettings
from ..core.budget import MAX_PICTURE_SIDE
from ..scene.scene import COLORS

__all__ = ["MovieDialog", "PictureDialog"]

PICTURE_FORMATS = {"PNG": "png", "SVG": "svg", "PDF": "pdf"}
MOVIE_FORMATS = {"MP4": "mp4", "GIF": "gif"}
PREVIEW_WIDTH = 320


def _value(settings: QSettings, key: str, default, kind=None):
    v = settings.value(key, default)
    kind = kind or type(default)
    try:
        if kind is bool:
            return v if isinstance(v, bool) else str(v).lower() in ("true", "1")
        return kind(v)
    except (TypeError, ValueError):
        return default


def _format_of(path: str | None, formats: dict[str, str]) -> str | None:
    ext = os.path.splitext(path or "")[1].lower().lstrip(".")
    return next((name for name, e in formats.items() if e == ext), None)


def _with_ext(path: str, ext: str) -> str:
    root, old = os.path.splitext(path)
    return path if old.lower() == "." + ext else root + "." + ext


class _FileRow(QWidget):
    """A file name and a Browse button."""

    def __init__(self, caption: str, filters: str) -> None:
        super().__init__()
        self.caption, self.filters = caption, filters
        self.edit = QLineEdit()
        browse = QPushButton("Browse...")
        browse.clicked.connect(self._browse)
        lay = QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addWidget(self.edit, 1)
        lay.addWidget(browse)

    def _browse(self) -> None:
        path, _ = QFileDialog.getSaveFileName(self, self.caption, self.edit.text(), self.filters)
        if path:
            self.edit.setText(path)


def _size_row(w: int, h: int, lo: int, hi: int) -> tuple[QWidget, QSpinBox, QSpinBox]:
    row = QWidget()
    lay = QHBoxLayout(row)
    lay.setContentsMargins(0, 0, 0, 0)
    ws, hs = QSpinBox(), QSpinBox()
    for s, v in ((ws, w), (hs, h)):
        s.setRange(lo, hi)
        s.setValue(v)
        s.setSuffix(" px")
    lay.addWidget(ws)
    lay.addWidget(QLabel("x"))
    lay.addWidget(hs)
    return row, ws, hs


class _ExportDialog(QDialog):
    KIND = ""

    def set_values(self, **values) -> None:  # pragma: no cover - overridden
        raise NotImplementedError

    def values(self) -> dict:  # pragma: no cover - overridden
        raise NotImplementedError

    def _lay_out(self, rows: list[tuple[str, QWidget]], above=(), below=()) -> None:
        """The dialog's form of (label, field) rows between ``above`` and ``below``
        widgets, and Save / Cancel."""
        form = QFormLayout()
        for label, field in rows:
            form.addRow(label, field)
        buttons = QDialogButtonBox(QDialogButtonBox.Save | QDialogButtonBox.Cancel)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        lay = QVBoxLayout(self)
        for w in above:
            lay.addWidget(w)
        lay.addLayout(form)
        for w in (*below, buttons):
            lay.addWidget(w)


class PictureDialog(_ExportDialog):
    """Size (default 1920 x 1080), scale, background colour, transparency, format (PNG,
    SVG, PDF) and file name, with a preview of the view in the aspect asked for.
    ``view_image``: the 3D view as an RGB(A) uint8 array (H, W, 3|4), or None."""

    GROUP = "export/picture"
    KIND = "export-picture"

    def __init__(self, parent=None, view_image: np.ndarray | None = None, name: str = "kviewer"):
        super().__init__(parent)
        self.setWindowTitle("Export picture")
        self.settings = QSettings("kviewer", "kviewer")
        g = self.GROUP
        st = self.settings
        folder = _value(st, f"{g}/folder", os.getcwd(), str)
        fmt = _value(st, f"{g}/format", "PNG", str)
        fmt = fmt if fmt in PICTURE_FORMATS else "PNG"
        size_row, self.width_box, self.height_box = _size_row(
            _value(st, f"{g}/width", 1920, int),
            _value(st, f"{g}/height", 1080, int),
            16,
            MAX_PICTURE_SIDE,
        )
        self.scale_box = QSpinBox()
        self.scale_box.setRange(1, 8)
        self.scale_box.setValue(_value(st, f"{g}/scale", 1, int))
        self.scale_box.setPrefix("x ")
        self.background = QColor(_value(st, f"{g}/background", COLORS["background"], str))
        if not self.background.isValid():
            self.background = QColor(COLORS["background"])
        self.color_button = QPushButton()
        self.color_button.clicked.connect(self._pick_color)
        self.transparent_box = QCheckBox("transparent background")
        self.transparent_box.setChecked(_value(st, f"{g}/transparent", False, bool))
        self.format_box = QComboBox()
        self.format_box.addItems(list(PICTURE_FORMATS))
        self.format_box.setCurrentText(fmt)
        self.file_row = _FileRow("Export picture", "Pictures (*.png *.svg *.pdf)")
        self.file_row.edit.setText(os.path.join(folder, f"{name}.{PICTURE_FORMATS[fmt]}"))
        self.preview = QLabel()
        self.preview.setAlignment(Qt.AlignCenter)
        self.preview.setMinimumSize(PREVIEW_WIDTH, PREVIEW_WIDTH * 9 // 16)
        self._view_image = view_image
        self.note = QLabel(
            "SVG and PDF: the asymptotic lines as vector paths over the surfaces as an image"
        )
        self.note.setWordWrap(True)

        self._lay_out(
            [
                ("size", size_row),
                ("scale", self.scale_box),
                ("background", self.color_button),
                ("", self.transparent_box),
                ("format", self.format_box),
                ("file", self.file_row),
            ],
            above=[self.preview],
            below=[self.note],
        )

        for w in (self.width_box, self.height_box):
            w.valueChanged.connect(self._update_preview)
        self.transparent_box.toggled.connect(self._update_preview)
        self.format_box.currentTextChanged.connect(self._on_format)
        self._update_color()
        self._update_preview()

    def _pick_color(self) -> None:
        c = QColorDialog.getColor(self.background, self, "Background")
        if c.isValid():
            self.background = c
            self._update_color()
            self._update_preview()

    def _update_color(self) -> None:
        self.color_button.setText(self.background.name())
        self.color_button.setStyleSheet(f"background: {self.background.name()};")

    def _on_format(self, text: str) -> None:
        self.file_row.edit.setText(_with_ext(self.file_row.edit.text(), PICTURE_FORMATS[text]))

    def _update_preview(self) -> None:
        """The view in a frame of the aspect asked for, padded with its background: the
        picture is written through the window's camera, widened the same way
        (:func:`kviewer.scene.camera.widen_view`), so that nothing the view shows is cut."""
        w, h = self.width_box.value(), self.height_box.value()
        pw, ph = PREVIEW_WIDTH, max(1, round(PREVIEW_WIDTH * h / w))
        if ph > PREVIEW_WIDTH:
            pw, ph = max(1, round(PREVIEW_WIDTH * w / h)), PREVIEW_WIDTH
        img = self._view_image
        if img is None:
            self.preview.setText(f"{w} x {h}")
            return
        H, W = img.shape[:2]
        if W / H > w / h:  # the view is wider: more above and below it
            cw, ch = W, round(W * h / w)
        else:  # more at its sides
            cw, ch = round(H * w / h), H
        x0, y0 = (cw - W) // 2, (ch - H) // 2
        frame = np.empty((ch, cw, 3), np.uint8)
        frame[:] = img[0, 0, :3]  # the view's background
        frame[y0 : y0 + H, x0 : x0 + W] = img[..., :3]
        q = QImage(frame.data, cw, ch, 3 * cw, QImage.Format_RGB888)
        self.preview.setPixmap(
            QPixmap.fromImage(q.copy()).scaled(
                pw, ph, Qt.IgnoreAspectRatio, Qt.SmoothTransformation
            )
        )

    def set_values(
        self, path=None, size=None, scale=None, transparent=None, background=None, format=None
    ) -> None:
        """Set the dialog's fields (None: unchanged); ``format``: "PNG", "SVG" or "PDF"
        (by default the path's, if it has one of them)."""
        format = format or _format_of(path, PICTURE_FORMATS)
        if format is not None:
            self.format_box.setCurrentText(format)
        if path is not None:
            self.file_row.edit.setText(path)
        if size is not None:
            self.width_box.setValue(size[0])
            self.height_box.setValue(size[1])
        if scale is not None:
            self.scale_box.setValue(scale)
        if transparent is not None:
            self.transparent_box.setChecked(transparent)
        if background is not None:
            self.background = QColor(background)
            self._update_color()

    def values(self) -> dict:
        """What ``MainWindow.export_picture`` takes: path, size, scale, transparent,
        background (#rrggbb)."""
        fmt = PICTURE_FORMATS[self.format_box.currentText()]
        return {
            "path": _with_ext(self.file_row.edit.text().strip(), fmt),
            "size": (self.width_box.value(), self.height_box.value()),
            "scale": self.scale_box.value(),
            "transparent": self.transparent_box.isChecked(),
            "background": self.background.name(),
        }

    def accept(self) -> None:
        v, g, st = self.values(), self.GROUP, self.settings
        st.setValue(f"{g}/folder", os.path.dirname(os.path.abspath(v["path"])))
        st.setValue(f"{g}/width", v["size"][0])
        st.setValue(f"{g}/height", v["size"][1])
        st.setValue(f"{g}/scale", v["scale"])
        st.setValue(f"{g}/transparent", v["transparent"])
        st.setValue(f"{g}/background", v["background"])
        st.setValue(f"{g}/format", self.format_box.currentText())
        st.sync()
        super().accept()


class MovieDialog(_ExportDialog):
    """Animation kind, size, fps, length, framing (follow / fixed / the kind's default),
    format (MP4, GIF) and file name; ``base``: the animation panel's settings (L, mode,
    ks are kept from it)."""

    GROUP = "export/movie"
    KIND = "export-movie"

    def __init__(self, parent=None, base: AnimationSettings | None = None):
        super().__init__(parent)
        self.setWindowTitle("Export movie")
        self.base = base or AnimationSettings()
        self.settings = QSettings("kviewer", "kviewer")
        g, st = self.GROUP, self.settings
        folder = _value(st, f"{g}/folder", os.getcwd(), str)
        fmt = _value(st, f"{g}/format", "MP4", str)
        fmt = fmt if fmt in MOVIE_FORMATS else "MP4"
        self.kind_box = QComboBox()
        self.kind_box.addItems(list(ANIMATIONS))
        self.kind_box.setCurrentText(self.base.kind)
        size_row, self.width_box, self.height_box = _size_row(
            _value(st, f"{g}/width", 1280, int), _value(st, f"{g}/height", 720, int), 16, 7680
        )
        self.height_box.setMaximum(4320)
        self.fps_box = QDoubleSpinBox()
        self.fps_box.setRange(1, 120)
        self.fps_box.setDecimals(1)
        self.fps_box.setValue(_value(st, f"{g}/fps", float(self.base.fps), float))
        self.seconds_box = QDoubleSpinBox()
        self.seconds_box.setRange(0.1, 600)
        self.seconds_box.setDecimals(1)
        self.seconds_box.setSuffix(" s")
        self.seconds_box.setValue(_value(st, f"{g}/seconds", float(self.base.seconds), float))
        self.framing_box = QComboBox()
        self.framing_box.addItems(["default for the animation", "follow", "fixed"])
        framing = _value(st, f"{g}/framing", "default for the animation", str)
        self.framing_box.setCurrentText(framing)
        self.format_box = QComboBox()
        self.format_box.addItems(list(MOVIE_FORMATS))
        self.format_box.setCurrentText(fmt)
        self.file_row = _FileRow("Export movie", "Movies (*.mp4 *.gif)")
        self.file_row.edit.setText(os.path.join(folder, f"{self.base.kind}.{MOVIE_FORMATS[fmt]}"))
        self.format_box.currentTextChanged.connect(
            lambda t: self.file_row.edit.setText(
                _with_ext(self.file_row.edit.text(), MOVIE_FORMATS[t])
            )
        )
        self._lay_out(
            [
                ("animation", self.kind_box),
                ("size", size_row),
                ("fps", self.fps_box),
                ("length", self.seconds_box),
                ("framing", self.framing_box),
                ("format", self.format_box),
                ("file", self.file_row),
            ]
        )

    def set_values(
        self, path=None, kind=None, size=None, fps=None, seconds=None, framing=None, format=None
    ) -> None:
        """Set the dialog's fields (None: unchanged); ``framing``: "follow", "fixed" or
        "default for the animation"; ``format``: "MP4" or "GIF" (by default the path's)."""
        format = format or _format_of(path, MOVIE_FORMATS)
        if format is not None:
            self.format_box.setCurrentText(format)
        if path is not None:
            self.file_row.edit.setText(path)
        if kind is not None:
            self.kind_box.setCurrentText(kind)
        if size is not None:
            self.width_box.setValue(size[0])
            self.height_box.setValue(size[1])
        if fps is not None:
            self.fps_box.setValue(fps)
        if seconds is not None:
            self.seconds_box.setValue(seconds)
        if framing is not None:
            self.framing_box.setCurrentText(framing)

    def values(self) -> dict:
        """What ``MainWindow.export_movie`` takes: path, settings, size."""
        framing = self.framing_box.currentText()
        settings = self.base.replace(
            kind=self.kind_box.currentText(),
            fps=float(self.fps_box.value()),
            seconds=float(self.seconds_box.value()),
            framing=framing if framing in ("follow", "fixed") else None,
        )
        fmt = MOVIE_FORMATS[self.format_box.currentText()]
        return {
            "path": _with_ext(self.file_row.edit.text().strip(), fmt),
            "settings": settings,
            "size": (self.width_box.value(), self.height_box.value()),
        }

    def accept(self) -> None:
        v, g, st = self.values(), self.GROUP, self.settings
        st.setValue(f"{g}/folder", os.path.dirname(os.path.abspath(v["path"])))
        st.setValue(f"{g}/width", v["size"][0])
        st.setValue(f"{g}/height", v["size"][1])
        st.setValue(f"{g}/fps", v["settings"].fps)
        st.setValue(f"{g}/seconds", v["settings"].seconds)
        st.setValue(f"{g}/framing", self.framing_box.currentText())
        st.setValue(f"{g}/format", self.format_box.currentText())
        st.sync()
        super().accept()
