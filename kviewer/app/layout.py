"""The main window's layout, fitted to the window's size.

The 3D view sits between the curve editors (left) and the panels (right, in tabs, so
that each page fits a 1024 x 768 screen without scrolling). Below :attr:`WindowLayout.WIDE`
pixels the curve editors become the first tab of the side panel, so the 3D view keeps
most of the width (issue 18: at 800 x 600 it was 130 px wide). The window only builds its
widgets and hands them over; :func:`default_size` fits a new window to its screen.
"""

from __future__ import annotations

from PySide6.QtCore import QEvent, QObject, QSize, Qt
from PySide6.QtGui import QScreen
from PySide6.QtWidgets import QScrollArea, QSplitter, QTabWidget, QVBoxLayout, QWidget

__all__ = ["WindowLayout", "default_size"]

DEFAULT = QSize(1600, 1000)  # a new window on a large screen
SCREEN_FRACTION = 0.95  # of the screen's available geometry, room for the frame


def default_size(screen: QScreen | None) -> QSize:
    """The size of a window with no saved geometry: :data:`DEFAULT`, made smaller to fit
    ``screen``'s available geometry (without the task bar) with its frame."""
    if screen is None:
        return QSize(DEFAULT)
    avail = screen.availableGeometry().size()
    return DEFAULT.boundedTo(
        QSize(int(avail.width() * SCREEN_FRACTION), int(avail.height() * SCREEN_FRACTION))
    )


class WindowLayout(QObject):
    """A horizontal splitter: the curve editors, the 3D view, the side tabs in a scroll
    area (``scroll``), re-arranged when the window crosses :attr:`WIDE` pixels wide.

    ``pages`` are (tab title, widgets stacked on that page).
    """

    WIDE = 1200  # narrower than this, the editors are a tab of the side panel
    EDITORS_TAB = "Curves"

    def __init__(
        self,
        window: QWidget,
        editors: QWidget,
        view: QWidget,
        pages: list[tuple[str, list[QWidget]]],
    ) -> None:
        super().__init__(window)
        self.window, self.editors = window, editors
        self.tabs = QTabWidget()
        for title, widgets in pages:
            page = QWidget()
            lay = QVBoxLayout(page)
            lay.setContentsMargins(4, 4, 4, 4)
            for w in widgets:
                lay.addWidget(w)
            lay.addStretch(1)
            self.tabs.addTab(page, title)
        self.scroll = QScrollArea()
        self.scroll.setWidget(self.tabs)
        self.scroll.setWidgetResizable(True)
        self.scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        bar = self.scroll.verticalScrollBar().sizeHint().width()
        self.scroll.setMinimumWidth(self.tabs.minimumSizeHint().width() + bar + 4)
        self.split = QSplitter(Qt.Horizontal)
        self.split.addWidget(editors)
        self.split.addWidget(view)
        self.split.addWidget(self.scroll)
        self.split.setCollapsible(1, False)
        for i, stretch in enumerate((0, 1, 0)):  # the 3D view takes what is left
            self.split.setStretchFactor(i, stretch)
        self.wide: bool | None = None
        window.installEventFilter(self)

    def eventFilter(self, obj, event) -> bool:  # noqa: N802 (Qt's name)
        if obj is self.window and event.type() == QEvent.Resize:
            self.fit(event.size().width())
        return False

    def fit(self, width: int) -> None:
        """Put the editors beside the 3D view (a wide window) or in the side tabs."""
        if getattr(self.window, "presenting", False):
            return  # presentation mode hides both; leaving it resizes the window again
        wide = width >= self.WIDE
        if wide == self.wide:
            return
        self.wide = wide
        if wide:
            if self.tabs.indexOf(self.editors) >= 0:
                self.tabs.removeTab(self.tabs.indexOf(self.editors))
            self.split.insertWidget(0, self.editors)
            self.editors.show()
            side = self.scroll.minimumWidth()
            left = max(self.editors.sizeHint().width(), int(0.26 * width))
            self.split.setSizes([left, width - left - side, side])
        else:
            self.tabs.insertTab(0, self.editors, self.EDITORS_TAB)
            self.tabs.setCurrentIndex(0)
            side = self.scroll.minimumWidth()
            self.split.setSizes([width - side, side])  # the view, the side tabs
