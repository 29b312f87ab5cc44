"""The web page's parts without a browser: uploads read in memory and bounded, the HTML
legend from the scene's own lookup table, the curve edits and their refusals, and the
layer wall (no Qt in kviewer.web)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from kviewer.core.curves import Formula, Spline
from kviewer.core.session import Session
from kviewer.web.curves import add_knot, curve_plot, remove_knot, with_kind, with_knot, with_text
from kviewer.web.rules import MAX_UPLOAD_BYTES, check_size
from kviewer.web.upload import session_from_upload

pytestmark = pytest.mark.web


def test_an_uploaded_session_and_a_kviewer_png_open_as_their_scene():
    from kviewer.core.provenance import png_bytes

    s = Session.from_preset("breather").replace(lam=0.7)
    assert session_from_upload(s.to_json().encode()) == s
    picture = png_bytes(np.zeros((4, 4, 3), np.uint8), s)
    assert session_from_upload(picture) == s


@pytest.mark.parametrize(
    ("data", "reason"),
    [
        (b"", "empty"),
        (b"x" * (MAX_UPLOAD_BYTES + 1), "at most 1048576"),
        (b"{not json", "not valid JSON"),
        (b'{"format": "kviewer-session", "version": 99}', "unsupported session version"),
        (b"\x89PNG\r\n\x1a\n" + b"\0" * 40, "PNG"),
    ],
)
def test_a_bad_upload_is_refused_with_its_reason(data, reason):
    with pytest.raises(ValueError, match=reason):
        session_from_upload(data)


def test_a_net_too_large_for_a_shared_machine_is_refused():
    check_size(Session.from_preset("generic"))
    with pytest.raises(ValueError, match="too large for the web view"):
        check_size(Session.from_preset("generic").replace(n=4096))


def test_the_legend_is_the_scenes_lookup_table_over_its_range():

    from kviewer.core.pipeline import Pipeline
    from kviewer.scene.html import page_legend
    from kviewer.scene.offscreen import offscreen_plotter
    from kviewer.scene.render import show_frames
    from kviewer.scene.scene import KScene

    s = Session.from_preset("generic").replace(show_smooth=False)
    plotter = offscreen_plotter(300, 200)
    try:
        scene = KScene(plotter)
        show_frames(scene, s, Pipeline().net_frame(s, most=32), None)
        legend = page_legend(scene)
        lut = scene.actors["net"].mapper.lookup_table
        first = tuple(int(v) for v in np.asarray(lut.values)[0, :3])
        assert legend["gradient"].startswith(f"linear-gradient(to right, rgb{first} 0.0%")
        assert [t["text"] for t in legend["ticks"]] == ["0", "π/2", "π"]
        assert [t["at"] for t in legend["ticks"]] == [0.0, 50.0, 100.0]
        scene.set_color_by("plain")
        assert page_legend(scene) is None
    finally:
        plotter.close()


def test_curve_edits_are_the_editors_and_refuse_with_reasons():
    a0 = Session.from_preset("generic").a0
    assert isinstance(a0, Spline)
    moved = with_knot(a0, 1, "y", "2.5")
    assert moved.y[1] == 2.5 and moved.x == a0.x
    with pytest.raises(ValueError, match="strictly increasing"):
        with_knot(a0, 1, "x", "-3")
    with pytest.raises(ValueError, match="must be a number"):
        with_knot(a0, 1, "y", "two")
    # b0's knots lie in y, and its reasons say so (they said "x of knot 2": a trial)
    with pytest.raises(ValueError, match=r"knot 2: .*\(y of knot 2 must lie between"):
        with_knot(a0, 1, "x", "-3", "y")
    with pytest.raises(ValueError, match="knot 2: y must be a number"):
        with_knot(a0, 1, "x", "two", "y")
    assert len(add_knot(a0).x) == len(a0.x) + 1
    assert len(remove_knot(a0, 0).x) == len(a0.x) - 1
    f = with_kind(a0, "formula", 0.0, 4.0)
    assert isinstance(f, Formula) and float(f.expression) == pytest.approx(float(a0([0.0])[0]))
    assert with_text(f, "0.5 + 0.3*sin(2*x)", 0.0, 4.0) == Formula("0.5 + 0.3*sin(2*x)")
    with pytest.raises(ValueError):
        with_text(f, "1/(x - 1)", 0.0, 4.0)  # a pole inside the side
    with pytest.raises(ValueError, match="unknown kind"):
        with_kind(a0, "<script>", 0.0, 4.0)
    plot = curve_plot(a0, 0.0, 4.0)
    assert len(plot["knots"]) == len(a0.x) and plot["path"].startswith("M")


def test_the_web_package_imports_no_qt():
    code = (
        "import sys, kviewer.web.page, kviewer.web.front, kviewer.cli.web\n"
        "bad = [m for m in sys.modules if m.split('.')[0] in ('PySide6', 'pyvistaqt')]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=300)


def test_a_spare_scene_that_waited_long_is_not_ended_as_its_browser_comes():
    """A spare scene waited longer than ``--idle`` for a browser, and the reaper ended it
    while that browser's first page loaded ("the scene did not answer (Connection reset
    by peer)": a browser test, a quiet classroom server's next student)."""
    import asyncio

    from kviewer.web import front as F

    class Proc:  # a scene process, alive until ended
        returncode = None
        stdin = None

        def terminate(self):
            self.returncode = -15

        async def wait(self):
            return self.returncode

    async def run():
        front = F.Front("{}", idle=0.5)
        spare = F.Scene(Proc(), 1)
        spare.last_seen -= 10.0  # started 10 s ago as the spare
        front._spare = asyncio.get_running_loop().create_task(asyncio.sleep(0, spare))
        front._top_up = lambda: None  # no process for the next spare
        token = await front._assign()
        await front.reap()
        assert front.scenes.get(token) is spare and spare.alive
        front.scenes[token].last_seen -= 1.0  # its browser gone for longer than idle
        await front.reap()
        assert token not in front.scenes and not spare.alive

    asyncio.run(run())
