"""``kviewer web`` driven in headless chromium as a student would: the surface is drawn,
the lambda slider and the preset menu change it, a refused input says why, two browsers
have two scenes, the download is a kviewer PNG, SIGTERM stops the server."""

from __future__ import annotations

import http.cookiejar
import json
import os
import signal
import time
import urllib.error
import urllib.request

import numpy as np
import pytest

from kviewer.core.session import Session
from kviewer.web.front import COOKIE
from kviewer.web.upload import session_from_upload

from .conftest import (
    canvas_pixels,
    drawn_fraction,
    new_browser,
    open_page,
    picture_change,
    start_server,
    stop_server,
    wait_for,
)

pytestmark = pytest.mark.web


def _by():
    from selenium.webdriver.common.by import By

    return By


def drag_lambda(driver, dx: int) -> None:
    """Drag the thumb of the lambda slider ``dx`` pixels, as a mouse would."""
    from selenium.webdriver.common.action_chains import ActionChains

    thumb = driver.find_element(
        _by().XPATH,
        "//input[@id='lam']/ancestor::div[contains(@class, 'v-slider ')][1]"
        "//div[contains(@class, 'v-slider-thumb__surface')]",
    )
    ActionChains(driver).click_and_hold(thumb).move_by_offset(dx // 2, 0).move_by_offset(
        dx - dx // 2, 0
    ).release().perform()


def lam_shown(driver) -> str:
    return driver.find_element(_by().ID, "lam_value").text


def choose(driver, field_id: str, title: str) -> None:
    """Open the Vuetify select ``field_id`` and click its item ``title``."""
    field = driver.find_element(
        _by().XPATH, f"//input[@id='{field_id}']/ancestor::div[contains(@class, 'v-field')][1]"
    )
    field.click()
    item = wait_for(
        lambda: next(
            e
            for e in driver.find_elements(_by().CSS_SELECTOR, ".v-overlay .v-list-item")
            if e.text.strip() == title and e.is_displayed()
        ),
        what=f"the item {title!r}",
    )
    wait_for(lambda: item.click() or True, what=f"a click on {title!r}")  # menu still opening


def settled(driver):
    """The view once two screenshots half a second apart agree (no frame on its way)."""
    last = canvas_pixels(driver)
    for _ in range(40):
        time.sleep(0.5)
        now = canvas_pixels(driver)
        if picture_change(last, now) == 0.0:
            return now
        last = now
    return last


def error_text(driver) -> str:
    return wait_for(lambda: driver.find_element(_by().ID, "error").text.strip(), what="the refusal")


def test_the_3d_view_is_drawn_with_its_legend(server, browser):
    open_page(browser, server)
    img = canvas_pixels(browser)
    assert drawn_fraction(img) > 0.05  # the surface, not a blank canvas
    colours = {tuple(c) for c in img.reshape(-1, 3)[::97] // 32}
    assert len(colours) > 12  # shaded and coloured by phi, not one flat colour
    legend = browser.find_element(_by().ID, "legend").text
    assert "angle of the asymptotic lines" in legend and "π/2" in legend


def test_moving_lambda_changes_the_picture_and_the_lambda_shown(server, browser):
    open_page(browser, server)
    before, shown = canvas_pixels(browser), lam_shown(browser)
    assert shown == "λ = 1"
    drag_lambda(browser, 60)
    wait_for(lambda: lam_shown(browser) != shown, what="the new lambda")
    lam = float(lam_shown(browser).split("=")[1])
    assert lam > 1.2
    wait_for(lambda: picture_change(before, canvas_pixels(browser)) > 0.02, what="a new picture")


def test_choosing_a_preset_changes_the_scene(server, browser):
    open_page(browser, server)
    before = canvas_pixels(browser)
    choose(browser, "preset", "Amsler surface")
    wait_for(
        lambda: "Amsler" in browser.find_element(_by().ID, "scene_title").text,
        what="the preset's title",
    )
    wait_for(lambda: picture_change(before, canvas_pixels(browser)) > 0.1, what="the Amsler net")
    assert drawn_fraction(canvas_pixels(browser)) > 0.05


def test_a_refused_formula_shows_its_reason_and_keeps_the_surface(server, browser):
    from selenium.webdriver.common.keys import Keys

    open_page(browser, server)
    choose(browser, "a0_kind", "Formula")
    field = wait_for(lambda: browser.find_element(_by().ID, "a0_formula"), what="the formula")
    wait_for(lambda: field.get_attribute("value") != "", what="the formula's text")
    before = settled(browser)
    field.send_keys(Keys.CONTROL, "a")
    field.send_keys("1/(x - 1)", Keys.ENTER)  # a pole inside [0, 4]
    reason = error_text(browser)
    assert reason.startswith("a0:") and "1/(x - 1)" not in reason[:3]
    assert field.get_attribute("value") == "1/(x - 1)"  # kept for correction
    time.sleep(1.0)
    # the last good surface (below the alert, which lies over the top of the view)
    assert picture_change(before[160:], canvas_pixels(browser)[160:]) < 0.01


def test_a_refused_knot_and_a_refused_file_say_why(server, browser, tmp_path):
    from selenium.webdriver.common.keys import Keys

    open_page(browser, server)
    cell = browser.find_element(_by().ID, "a0_x_1")  # the second knot's x
    cell.send_keys(Keys.CONTROL, "a")
    cell.send_keys("-3", Keys.TAB)
    assert "strictly increasing" in error_text(browser)
    wait_for(lambda: cell.get_attribute("value") == "0.5", what="the knot's value back")
    # the cell says it was refused, and why (as the window's table; it went back unmarked)
    wait_for(lambda: "kv-bad" in cell.get_attribute("class"), what="the cell marked")
    assert "strictly increasing" in cell.get_attribute("title")
    other = browser.find_element(_by().ID, "a0_y_1")
    assert "kv-bad" not in (other.get_attribute("class") or "")
    other.send_keys(Keys.CONTROL, "a")
    other.send_keys("0.7", Keys.TAB)  # a good edit of the curve: no cell is marked
    wait_for(lambda: "kv-bad" not in cell.get_attribute("class"), what="the mark gone")
    bad = tmp_path / "notes.json"
    bad.write_text("this is not a session")
    browser.find_element(_by().ID, "upload").send_keys(str(bad))
    wait_for(lambda: "not valid JSON" in browser.find_element(_by().ID, "error").text)
    assert "notes.json" in browser.find_element(_by().ID, "error").text


def test_a_narrow_window_frames_the_surface_for_its_own_view():
    """In an 800 px window the 3D view is taller than wide, and the surface ran off both
    sides, also after Reset view: the page's view size never reached the camera (its
    width and height were read from the wrong keys; a usability trial)."""
    proc, url = start_server("--preset", "generic")
    driver = new_browser(size=(800, 700))
    try:
        open_page(driver, url)
        drawn = np.abs(settled(driver).astype(int) - [0xEE, 0xF0, 0xF2]).sum(axis=-1) > 24
        assert drawn.mean() > 0.05
        side = drawn[10:]  # below the app bar's shadow
        assert not side[:, :8].any() and not side[:, -8:].any()  # inside, left and right
    finally:
        driver.quit()
        stop_server(proc)


def test_all_stages_together_names_its_one_ghost_plainly(server, browser):
    """The vacuum preset's chain has one step: its note read "ghosted: F0 … F0" (a trial)."""
    open_page(browser, server)
    choose(browser, "preset", "Vacuum and its Baecklund transform")
    wait_for(lambda: "Vacuum" in browser.find_element(_by().ID, "scene_title").text)
    browser.find_element(_by().ID, "chain").click()
    note = browser.find_element(_by().ID, "note")
    wait_for(lambda: note.text == "ghosted: F0, solid: F1", timeout=30, what="the note")


def test_an_edited_curve_marks_the_title_edited(server, browser):
    """The title kept naming the preset over the student's own curves (a trial)."""
    from selenium.webdriver.common.keys import Keys

    open_page(browser, server)
    title = browser.find_element(_by().ID, "scene_title")
    assert "edited" not in title.text
    cell = browser.find_element(_by().ID, "a0_y_1")  # the second knot's value
    cell.send_keys(Keys.CONTROL, "a")
    cell.send_keys("1.1", Keys.TAB)
    wait_for(lambda: title.text.endswith("(edited)"), what="the edited title")


def test_a_session_file_opens_and_the_download_carries_the_session(server, browser, tmp_path):
    open_page(browser, server)
    s = Session.from_preset("vacuum").replace(lam=1.5)
    path = tmp_path / "mine.json"
    path.write_text(s.to_json())
    browser.find_element(_by().ID, "upload").send_keys(str(path))
    wait_for(lambda: lam_shown(browser) == "λ = 1.5", what="the opened session")
    stage = browser.find_element(
        _by().XPATH, "//input[@id='stage']/ancestor::div[contains(@class, 'v-field')][1]"
    )
    assert "F1" in stage.text
    jar = http.cookiejar.CookieJar()
    opener = urllib.request.build_opener(urllib.request.HTTPCookieProcessor(jar))
    cookie = browser.get_cookie(COOKIE)["value"]
    req = urllib.request.Request(server + "kviewer.png", headers={"Cookie": f"{COOKIE}={cookie}"})
    with opener.open(req, timeout=120) as r:
        assert r.headers["Content-Type"] == "image/png"
        data = r.read()
    assert session_from_upload(data) == s  # the picture opens as the scene it shows


def test_two_browsers_move_their_sliders_independently(server):
    a, b = new_browser(), new_browser()
    try:
        open_page(a, server)
        open_page(b, server)
        drag_lambda(a, 60)
        wait_for(lambda: lam_shown(a) != "λ = 1", what="browser A's lambda")
        time.sleep(1.0)
        assert lam_shown(b) == "λ = 1"
        drag_lambda(b, -60)
        wait_for(lambda: lam_shown(b) != "λ = 1", what="browser B's lambda")
        la, lb = (float(lam_shown(d).split("=")[1]) for d in (a, b))
        assert la > 1.2 and lb < 0.8
        assert a.get_cookie(COOKIE)["value"] != b.get_cookie(COOKIE)["value"]
    finally:
        a.quit()
        b.quit()


def _children(pid: int) -> list[int]:
    with open(f"/proc/{pid}/task/{pid}/children") as fh:
        return [int(p) for p in fh.read().split()]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_sigterm_or_ctrl_c_stops_the_server_and_its_scenes_within_seconds_quietly(sig):
    """Ctrl+C ended everything, but each scene process printed a "Fatal Python error:
    _enter_buffered_busy" block at its exit (a thread reading stdin), which alarms a
    teacher (a usability trial)."""
    proc, url = start_server("--preset", "two-soliton")
    try:
        driver = new_browser()
        try:
            open_page(driver, url)
            scenes = _children(proc.pid)
            assert len(scenes) >= 2  # the browser's scene and the one waiting for the next
            t0 = time.monotonic()
            proc.send_signal(sig)
            proc.wait(10)
            assert time.monotonic() - t0 < 5.0
            assert proc.returncode == 0
            time.sleep(0.5)
            assert not [p for p in scenes if os.path.exists(f"/proc/{p}")]
            said = proc.stderr.read()
            assert "Fatal Python error" not in said and "Traceback" not in said, said
        finally:
            driver.quit()
    finally:
        stop_server(proc)


def test_beyond_the_cap_a_new_browser_is_refused_politely():
    proc, url = start_server("--max-sessions", "1", "--idle", "600")
    try:
        with urllib.request.urlopen(url, timeout=180) as r:
            assert COOKIE in r.headers.get("Set-Cookie", "")
        with pytest.raises(urllib.error.HTTPError) as info:
            urllib.request.urlopen(url, timeout=60)
        assert info.value.code == 503
        assert "The class is full" in info.value.read().decode()
        req = urllib.request.Request(url, method="POST", data=json.dumps({}).encode())
        with pytest.raises(urllib.error.HTTPError) as info:
            urllib.request.urlopen(req, timeout=60)
        assert info.value.code == 405  # nothing but the page and its websocket
    finally:
        stop_server(proc)


def test_download_png_leaves_the_page_connected(server, tmp_path):
    """Clicking Download PNG got the file and then the page showed "Connection closed"
    (a usability trial): the page stays connected and answers the next edit."""
    from selenium.webdriver.common.by import By

    driver = new_browser()
    try:
        driver.execute_cdp_cmd(
            "Page.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(tmp_path)}
        )
        open_page(driver, server)
        driver.find_element(By.ID, "download").click()
        wait_for(lambda: list(tmp_path.glob("*.png")), what="the downloaded picture")
        time.sleep(2.0)
        assert "Connection closed" not in driver.find_element(By.TAG_NAME, "body").text
        before = lam_shown(driver)
        drag_lambda(driver, 60)
        wait_for(lambda: lam_shown(driver) != before, what="lambda after the download")
    finally:
        driver.quit()


def test_the_curve_headings_are_written_as_in_the_tables(server, browser):
    """The overline style's capitals made them "A0(X) = Φ_X(X, 0)" and "B0(Y) = Φ(0, Y)"
    (a usability trial); they read as the tables and the README write them."""
    from selenium.webdriver.common.by import By

    open_page(browser, server)
    for text in ("a0(x) = φ", "b0(y) = φ(0, y)"):
        (heading,) = browser.find_elements(
            By.XPATH, f"//div[starts-with(normalize-space(.), '{text}')][not(div)]"
        )
        shown = browser.execute_script(
            "const e = arguments[0]; e.scrollIntoView(); return e.innerText;", heading
        )
        assert shown.strip().replace("\n", "") in ("a0(x) = φx(x, 0)", "b0(y) = φ(0, y)"), shown
    sub = browser.find_element(By.XPATH, "//div[starts-with(normalize-space(.), 'a0(x)')]/sub")
    assert sub.get_attribute("textContent") == "x"


def play_for(driver, seconds: float) -> None:
    play = driver.find_element(_by().ID, "play")
    play.click()
    wait_for(lambda: "mdi-pause" in play.get_attribute("innerHTML"), what="playing")
    time.sleep(seconds)


def test_a_paused_family_shows_the_frame_a_fresh_page_shows(server, browser):
    """While the family played, the page's pause waited for ever (trame's page sends
    its state only when no call is in flight, and the frames kept it fetching), and
    what it showed once paused was not one frame: vtk.js applied the arrays of a frame
    it had cached (the family ping-pongs) before those of an earlier one still on the
    way (a usability trial). Paused, the page shows what a fresh load of it shows."""
    open_page(browser, server)
    play_for(browser, 4.0)
    browser.find_element(_by().ID, "play").click()
    wait_for(lambda: "paused" in browser.find_element(_by().TAG_NAME, "body").text, what="pause")
    shown = settled(browser)
    browser.refresh()
    open_page(browser, server)
    assert picture_change(shown, settled(browser)) < 0.01


def test_a_preset_chosen_while_the_family_plays_is_shown(server, browser):
    open_page(browser, server)
    play_for(browser, 2.0)
    choose(browser, "preset", "Amsler surface")
    wait_for(
        lambda: "Amsler" in browser.find_element(_by().ID, "scene_title").text,
        timeout=20,
        what="the preset's title while playing",
    )
    browser.find_element(_by().ID, "play").click()  # the next test's page starts still
