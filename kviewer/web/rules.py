"""What a page may send and open: the bounds the front server and the scenes share.

* :data:`TRIGGERS`: the page's named actions (every other trame trigger is refused);
* :data:`MAX_UPLOAD_BYTES`: the largest file taken from a browser;
* :func:`check_size`: a net too large for a machine a class shares is refused (the
  desktop app asks first instead).

Light on purpose: the front server imports it without VTK or trame.
"""

from __future__ import annotations

from ..core.pipeline import estimate_net
from ..core.session import Session

__all__ = ["MAX_NET_BYTES", "MAX_NET_SECONDS", "MAX_UPLOAD_BYTES", "TRIGGERS", "check_size"]

TRIGGERS = ("play", "curve_kind", "curve_text", "knot", "knot_add", "knot_remove", "reset_camera")
MAX_UPLOAD_BYTES = 2**20
"""Largest file taken from a browser (1 MiB): a session has a few kilobytes, a kviewer
PNG of the default size a few hundred."""
MAX_NET_SECONDS = 2.0  # a net estimated above this is refused: the machine is shared
MAX_NET_BYTES = 512 * 2**20


def check_size(s: Session) -> None:
    """ValueError with the estimate for a net too large for the web view."""
    seconds, nbytes = estimate_net(s.n, len(s.chain) + 1)
    if seconds > MAX_NET_SECONDS or nbytes > MAX_NET_BYTES:
        nx, ny = s.cells
        raise ValueError(
            f"a net of {nx} x {ny} cells is too large for the web view (about "
            f"{seconds:.1f} s and {nbytes / 2**20:.0f} MiB; at most {MAX_NET_SECONDS:g} s "
            f"and {MAX_NET_BYTES // 2**20} MiB): open it in the desktop app"
        )
