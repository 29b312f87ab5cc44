"""Debian's headless chromium driven by selenium, for the tests that open pages (the HTML
scene from file://, `kviewer web`). `bash .ci/system-deps.sh browser` installs it; on CI a
missing browser fails the test, elsewhere it skips."""

from __future__ import annotations

import os
import shutil

import pytest

CHROMIUM, DRIVER = shutil.which("chromium"), shutil.which("chromedriver")


def new_browser(size: tuple[int, int] = (1400, 900), *, logs: bool = False):
    """A headless chromium window of ``size`` px with WebGL (SwiftShader); ``logs`` keeps
    the page's console messages (``driver.get_log("browser")``)."""
    if not (CHROMIUM and DRIVER):
        if os.environ.get("CI"):
            pytest.fail(
                "chromium and chromium-driver are missing (bash .ci/system-deps.sh browser)"
            )
        pytest.skip(
            "chromium and chromium-driver are not installed (bash .ci/system-deps.sh browser)"
        )
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for a in (
        "--headless=new",
        "--no-sandbox",
        "--disable-dev-shm-usage",
        "--enable-unsafe-swiftshader",  # WebGL without a GPU
        "--use-angle=swiftshader",
        f"--window-size={size[0]},{size[1]}",
    ):
        options.add_argument(a)
    if logs:
        options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(options=options, service=Service(DRIVER))
    driver.set_page_load_timeout(180)
    return driver
