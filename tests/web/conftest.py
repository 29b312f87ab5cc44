"""Fixtures of the browser tests: ``kviewer web`` as a subprocess on a free port, and
Debian's headless chromium driven by selenium (WebGL through SwiftShader)."""

from __future__ import annotations

import io
import selectors
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from ..browser import new_browser


def start_server(*args: str, timeout: float = 120.0) -> tuple[subprocess.Popen, str]:
    """``kviewer web --port 0 ARGS`` and the URL it prints as its first line."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "kviewer", "web", "--port", "0", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    if not sel.select(timeout):
        proc.kill()
        pytest.fail("kviewer web printed no URL")
    url = proc.stdout.readline().strip()
    if not url.startswith("http://"):
        proc.kill()
        pytest.fail(f"kviewer web printed {url!r} first; stderr: {proc.stderr.read()[-2000:]}")
    return proc, url


def stop_server(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture(scope="module")
def server():
    # every test's browser gets a scene of its own and a closed one ends after 20 s: the
    # cap leaves room for the scenes of the tests of the last 20 s (6 was reached on CI)
    proc, url = start_server("--preset", "generic", "--max-sessions", "12", "--idle", "20")
    yield url
    stop_server(proc)


@pytest.fixture
def browser():
    driver = new_browser()
    yield driver
    driver.quit()


def wait_for(predicate, timeout: float = 90.0, what: str = "the page", driver=None):
    """``predicate()`` once true; a failure past ``timeout`` seconds, with the text the
    page shows if ``driver`` is given (a refusal, a scene that did not start)."""
    t0 = time.monotonic()
    while True:
        try:
            value = predicate()
        except Exception:  # noqa: BLE001 - elements come and go while the page renders
            value = None
        if value:
            return value
        if time.monotonic() - t0 > timeout:
            shown = ""
            if driver is not None:
                try:
                    shown = driver.execute_script("return document.body.innerText")[:600]
                except Exception as exc:  # noqa: BLE001 - the page may be gone
                    shown = f"(unreadable: {exc!r})"
                shown = f"; the page at {driver.current_url} shows: {shown!r}"
            pytest.fail(f"timed out waiting for {what}{shown}")
        time.sleep(0.25)


def open_page(driver, url: str) -> None:
    """Load the page and wait until its 3D view shows the scene."""
    from selenium.webdriver.common.by import By

    driver.get(url)
    wait_for(
        lambda: driver.find_element(By.ID, "lam_value").text.startswith("λ ="),
        what="λ",
        driver=driver,
    )
    wait_for(
        lambda: drawn_fraction(canvas_pixels(driver)) > 0.05, what="the surface", driver=driver
    )


def canvas_pixels(driver) -> np.ndarray:
    """The 3D view as the browser shows it (a screenshot of its canvas), uint8 RGB."""
    from PIL import Image
    from selenium.webdriver.common.by import By

    png = driver.find_element(By.TAG_NAME, "canvas").screenshot_as_png
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def drawn_fraction(img: np.ndarray) -> float:
    """The fraction of pixels that are not the view's background colour."""
    bg = np.array([0xEE, 0xF0, 0xF2])
    return float(np.mean(np.abs(img.astype(int) - bg).sum(axis=-1) > 24))


def picture_change(a: np.ndarray, b: np.ndarray) -> float:
    """The fraction of pixels that differ between two views."""
    if a.shape != b.shape:
        return 1.0
    return float(np.mean(np.abs(a.astype(int) - b.astype(int)).sum(axis=-1) > 24))
