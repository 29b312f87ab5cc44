"""The interactive HTML scene (``kviewer export ... --out scene.html``): one self-contained
page that shows what the desktop's KScene shows, with its legend and the session inside,
and draws the surface in a real browser (Debian's headless chromium, WebGL through
SwiftShader) opened from file://."""

from __future__ import annotations

import base64
import io
import json
import os
import re
import time

import matplotlib
import numpy as np
import pytest

from kviewer.cli import main
from kviewer.core.pipeline import Pipeline
from kviewer.core.session import Session
from kviewer.scene.html import MOST, export_html, frames_html

from .browser import new_browser

SESSION = re.compile(r'<script type="application/json" id="kviewer-session">(.*?)</script>', re.S)
SCENE = re.compile(r'<script type="application/json" id="kviewer-scene">(.*?)</script>', re.S)


def page(s: Session) -> str:
    pipe = Pipeline()
    net = pipe.net_frame(s, stages=s.display.show_chain)
    smooth = pipe.smooth_frame(s, net=net) if s.display.show_smooth else None
    return frames_html(s, net, smooth)


def scene_of(text: str) -> dict:
    return json.loads(SCENE.search(text).group(1))


def floats(b64: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(b64), dtype="<f4")


@pytest.fixture(scope="module")
def vacuum_page() -> str:
    return page(Session.from_preset("vacuum").replace(n=16))


def test_the_page_fetches_nothing(vacuum_page):
    text = vacuum_page
    assert text.startswith("<!DOCTYPE html>")
    assert not re.search(r"<(script|img|iframe|link|source|video|audio)[^>]*\s(src|href)=", text)
    assert not re.search(r"https?://|//cdn|url\(|@import", text)
    for call in ("fetch(", "XMLHttpRequest", "import(", "WebSocket", "importScripts"):
        assert call not in text
    assert text.count("<script") == 3  # the session, the scene, the viewer


def test_the_session_inside_round_trips_through_the_parser_and_the_loader(tmp_path):
    # a preset name that would end a script element if it were written as it is
    s = Session.from_preset("pseudosphere").replace(n=12, preset="</script><b>&", lam=0.7)
    text = page(s)
    assert len(SESSION.findall(text)) == 1
    inside = SESSION.search(text).group(1)
    assert "<" not in inside and "&" not in inside
    assert Session.from_json(inside) == s
    assert text.index('id="kviewer-session"') < 200  # first in the head: the loader reads the top
    path = tmp_path / "scene.html"
    path.write_text(text, encoding="utf-8")
    assert Session.load(path) == s


def test_a_page_without_a_session_is_refused_with_the_reason(tmp_path):
    path = tmp_path / "other.html"
    path.write_text("<!DOCTYPE html><html><body>hello</body></html>")
    with pytest.raises(ValueError, match="without a kviewer session"):
        Session.load(path)


def test_the_page_holds_what_the_scene_shows(vacuum_page):
    data = scene_of(vacuum_page)
    meshes = {m["name"]: m for m in data["meshes"]}
    assert set(meshes) == {"net", "x_lines", "y_lines", "smooth"}
    net = meshes["net"]
    assert net["dims"] == [17, 17] and net["shading"] == "flat"
    s = Session.from_preset("vacuum").replace(n=16)
    frame = Pipeline().net_frame(s)
    P = floats(net["points"]).reshape(17, 17, 3).transpose(1, 0, 2)  # i fastest
    assert np.allclose(P, frame.F, atol=1e-6)
    # the colours: phi folded into [0, pi] through PuOr over [0, pi], as the window's legend
    colours = np.frombuffer(base64.b64decode(net["colors"]), np.uint8).reshape(-1, 3)
    folded = np.arccos(np.cos(frame.phi)).T.ravel()
    expected = 255 * matplotlib.colormaps["PuOr"](folded / np.pi)[:, :3]
    assert np.abs(colours - expected).max() < 8  # a table of 256 colours, not the map itself
    assert len(np.unique(colours, axis=0)) > 10
    assert meshes["smooth"]["opacity"] == pytest.approx(s.display.smooth_opacity)
    assert "colors" not in meshes["smooth"]
    assert meshes["x_lines"]["color"] != meshes["y_lines"]["color"]  # two families, two colours
    lines = meshes["x_lines"]
    assert sum(lines["lengths"]) * 3 == len(floats(lines["points"]))


def test_the_legend_is_html_with_the_scenes_ticks(vacuum_page):
    legend = re.search(r'<div id="kviewer-legend">(.*?)</div></div>', vacuum_page, re.S)
    assert legend is not None
    html = legend.group(1)
    assert "φ, angle of the asymptotic lines" in html
    ticks = re.findall(r'<span style="left: ([\d.]+)%">([^<]+)</span>', html)
    assert ticks == [("0.0", "0"), ("50.0", "π/2"), ("100.0", "π")]
    stops = re.findall(r"rgb\((\d+), (\d+), (\d+)\)", html)
    expected = 255 * matplotlib.colormaps["PuOr"](np.linspace(0, 1, len(stops)))[:, :3]
    assert len(stops) == 32 and np.abs(np.array(stops, int) - expected).max() < 8


def test_a_plain_net_has_no_legend():
    text = page(Session.from_preset("vacuum").replace(n=8, color_by="plain", show_smooth=False))
    assert 'id="kviewer-legend"' not in text
    assert "colors" not in scene_of(text)["meshes"][0]


def test_a_big_net_is_shown_at_most_MOST_cells_a_side(tmp_path):
    s = Session.from_preset("generic").replace(n=1024, show_smooth=False)
    path = tmp_path / "big.html"
    size = export_html(s, path)
    data = scene_of(path.read_text())
    (net,) = [m for m in data["meshes"] if m["name"] == "net"]
    assert max(net["dims"]) <= MOST + 1 and max(net["dims"]) > MOST // 2
    assert size == path.stat().st_size < 8 * 2**20
    assert Session.load(path).n == 1024  # the session keeps its own n


def test_kviewer_export_writes_the_page_and_refuses_mesh_options(tmp_path, capsys):
    out = tmp_path / "Scene.HTML"
    assert main(["export", "--preset", "vacuum", "--n", "16", "--out", str(out)]) == 0
    assert "MiB" in capsys.readouterr().out
    assert Session.load(out) == Session.from_preset("vacuum").replace(n=16)
    assert not [p for p in os.listdir(tmp_path) if p != "Scene.HTML"]  # no partial file left
    rc = main(["export", "--preset", "vacuum", "--lines", "--out", str(tmp_path / "x.html")])
    assert rc == 2
    assert "--lines" in capsys.readouterr().err
    assert not (tmp_path / "x.html").exists()


# --- in a real browser --------------------------------------------------------------
@pytest.fixture(scope="module")
def browser():
    driver = new_browser((1200, 800), logs=True)
    yield driver
    driver.quit()


def open_page(browser, path) -> str:
    browser.get(path.resolve().as_uri())
    state = None
    for _ in range(600):
        state = browser.execute_script("return document.body.dataset.kviewer || null")
        if state:
            break
        time.sleep(0.1)
    return state


def canvas_pixels(browser) -> np.ndarray:
    from PIL import Image

    img = Image.open(io.BytesIO(browser.get_screenshot_as_png())).convert("RGB")
    return np.asarray(img).astype(int)


def surface_mask(img: np.ndarray) -> np.ndarray:
    """Pixels away from the page's background (#eef0f2), in the band above the legend."""
    h = img.shape[0]
    band = img[int(0.12 * h) : int(0.8 * h)]
    return np.abs(band - np.array([0xEE, 0xF0, 0xF2])).sum(axis=-1) > 40


@pytest.mark.slow
def test_the_page_draws_the_surface_from_file_and_turns_with_the_mouse(browser, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    path = tmp_path / "scene.html"
    export_html(Session.from_preset("two-soliton").replace(n=64), path)
    assert open_page(browser, path) == "drawn"
    severe = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert not severe, severe
    img = canvas_pixels(browser)
    drawn = surface_mask(img)
    assert drawn.mean() > 0.1  # the surface covers the middle of the page
    colours = {tuple(c) for c in img[int(0.12 * len(img)) : int(0.8 * len(img))][drawn] // 16}
    assert len(colours) > 50  # shaded and coloured by phi, not a flat silhouette
    legend = browser.find_element(By.ID, "kviewer-legend").text
    assert "φ, angle of the asymptotic lines" in legend and "π/2" in legend
    assert "2-soliton" in browser.find_element(By.TAG_NAME, "header").text

    canvas = browser.find_element(By.ID, "kviewer-canvas")
    ActionChains(browser).move_to_element(canvas).click_and_hold().move_by_offset(
        150, 40
    ).release().perform()
    time.sleep(0.5)
    turned = surface_mask(canvas_pixels(browser))
    assert (turned != drawn).mean() > 0.02  # a drag turns the surface
    browser.find_element(By.ID, "kviewer-reset").click()
    time.sleep(0.5)
    back = surface_mask(canvas_pixels(browser))
    assert (back != drawn).mean() < 0.005  # and Reset view brings the first view back


@pytest.mark.slow
def test_the_smooth_surface_over_its_net_shows_no_speckled_highlight(browser, tmp_path):
    """The generic preset's page showed white specks where the headlight's highlight
    falls: the translucent smooth surface bulges a hair in front of the net's flat quads
    (by about 1e-4 of the surface's size, a fraction of a pixel), and there its highlight
    won the depth test cell by cell (a trial). Pixels of that bluish white: 250 before."""
    path = tmp_path / "scene.html"
    export_html(Session.from_preset("generic"), path)  # n = 128, the smooth surface on
    assert open_page(browser, path) == "drawn"
    img = canvas_pixels(browser)
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    speck = (b > 235) & (b - r > 20) & (g > 190)  # the background is a neutral grey
    assert surface_mask(img).mean() > 0.1 and speck.sum() < 20, speck.sum()


def test_a_session_opened_from_a_page_is_untitled(tmp_path):
    from kviewer.core.provenance import is_picture

    path = tmp_path / "scene.html"
    export_html(Session.from_preset("vacuum").replace(n=8, show_smooth=False), path)
    assert is_picture(path)  # the window and `kviewer scene.html` never save JSON over it
    json_path = tmp_path / "s.json"
    Session.from_preset("vacuum").save(json_path)
    assert not is_picture(json_path)


@pytest.mark.parametrize("width", [800, 1280])
def test_the_mouse_hint_keeps_clear_of_the_legend(tmp_path, width):
    """The hint at the bottom left ran under the legend below 1375 px (a trial)."""
    from selenium.webdriver.common.by import By

    path = tmp_path / "scene.html"
    export_html(Session.from_preset("generic").replace(n=16), path)
    driver = new_browser((width, 700))
    try:
        assert open_page(driver, path) == "drawn"
        hint = driver.find_element(By.ID, "kviewer-help").rect
        bar = driver.find_element(By.ID, "kviewer-legend").rect
        assert hint["width"] > 0
        assert hint["x"] + hint["width"] <= bar["x"] or hint["y"] + hint["height"] <= bar["y"]
    finally:
        driver.quit()
