"""view.html in a real browser: Debian's headless Chromium driven by selenium through chromedriver.

A fresh free-floating plan's view.html is loaded from disk and checked as a user would see it: no
console errors, a drawn (non-blank) 3-D canvas, the slider moved to its end redraws the arm and the
spacecraft, and the data the page carries matches path.json. Without a browser the test is skipped,
unless SPACEARM_REQUIRE_BROWSER is set (`.ci/run` sets it; `make test` installs the browser as root).
"""

from __future__ import annotations

import io
import json
import os
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from spacearm_cli.runner import run_plan, write_plan
from spacearm_cli.scenario import load_scenario, planner_options

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"
HAVE_BROWSER = Path(CHROMIUM).exists() and Path(CHROMEDRIVER).exists()

if not HAVE_BROWSER and os.environ.get("SPACEARM_REQUIRE_BROWSER"):
    pytest.fail(
        f"the browser test needs {CHROMIUM} and {CHROMEDRIVER} (apt-get install chromium chromium-driver)"
    )
pytestmark = pytest.mark.skipif(not HAVE_BROWSER, reason="no chromium + chromedriver (Debian packages)")


@pytest.fixture(scope="module")
def planned(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A fresh plan of the arm on the free-floating spacecraft bus (a body that moves), every figure."""
    loaded = load_scenario(ROOT / "scenarios" / "spacecraft_bus_free_floating.yaml")
    run = run_plan(loaded, planner_options(loaded.scenario), loaded.scenario.planner.seed)
    assert run.success
    out = tmp_path_factory.mktemp("view")
    write_plan(run, out)
    return out


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Any:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (
        "--headless=new",
        "--no-sandbox",  # CI runs as root
        "--disable-gpu",
        "--use-angle=swiftshader",  # software WebGL: there is no GPU
        "--enable-unsafe-swiftshader",
        "--window-size=1200,900",
        "--disable-dev-shm-usage",
        "--no-first-run",
        "--disable-background-networking",  # the machine's network is closed
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}",
    ):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_page_load_timeout(180)
    yield driver
    driver.quit()


def _wait(driver: Any, script: str, timeout: float = 120.0) -> Any:
    """Poll a JavaScript expression until it is truthy; its value."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = driver.execute_script(f"return ({script});")
        if value:
            return value
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {script}")


def _pixels(png: bytes) -> np.ndarray:
    import imageio.v3 as iio

    return np.asarray(iio.imread(io.BytesIO(png)))[..., :3].astype(np.int16)


def test_view_html_in_headless_chromium(planned: Path, browser: Any) -> None:
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    doc = json.loads((planned / "path.json").read_text())
    browser.get((planned / "view.html").as_uri())
    gd = "document.getElementById('spacearm-view')"
    frames = _wait(browser, f"{gd} && {gd}._transitionData && {gd}._transitionData._frames.length")
    _wait(browser, f"{gd}.querySelector('.gl-container canvas')")
    time.sleep(1.0)  # the first WebGL frame

    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert not errors, errors

    scene = browser.find_element(By.CSS_SELECTOR, "#spacearm-view .gl-container canvas")
    before = _pixels(scene.screenshot_as_png)
    drawn = np.any(np.abs(before - 255) > 24, axis=2).mean()  # the page's background is white
    assert drawn > 0.02, f"only {drawn:.1%} of the 3-D canvas differs from the background"
    (planned / "view_start.png").write_bytes(browser.get_screenshot_as_png())

    # Drag the time slider's grip to the end of its rail, as a user would.
    data = json.loads(browser.find_element(By.ID, "spacearm-data").get_attribute("textContent"))
    body = data["body_trace"]
    assert body in data["moving_traces"]
    body_start = browser.execute_script(f"return {gd}.data[{body}].x.slice(0, 8);")
    grip = browser.find_element(By.CSS_SELECTOR, "#spacearm-view .slider-grip-rect")
    rail = browser.find_element(By.CSS_SELECTOR, "#spacearm-view .slider-rail-rect")
    width = float(rail.get_attribute("width"))
    ActionChains(browser).click_and_hold(grip).move_to_element_with_offset(
        rail, int(width / 2) + 20, 0
    ).release().perform()
    last = str(frames - 1)
    _wait(browser, f"{gd}._fullLayout._currentFrame === '{last}'", timeout=60)
    time.sleep(1.0)
    after = _pixels(scene.screenshot_as_png)
    (planned / "view_end.png").write_bytes(browser.get_screenshot_as_png())
    changed = np.any(np.abs(after - before) > 24, axis=2).mean()
    assert changed > 0.002, f"moving the slider to the end changed only {changed:.2%} of the canvas"
    title = browser.execute_script(f"return {gd}._fullLayout.title.text;")
    nodes = len(doc["path"])
    assert f"node {nodes} of {nodes}" in title

    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert not errors, errors

    # What the page carries and draws matches path.json.
    last_ee = np.array(doc["path"][-1]["end_effector"])
    np.testing.assert_allclose(data["node_end_effector_m"][-1], last_ee, atol=1e-12)
    np.testing.assert_allclose(data["frame_end_effector_m"][-1], last_ee, atol=1e-9)
    ee = data["end_effector_trace"]
    shown = browser.execute_script(f"const t = {gd}.data[{ee}]; return [t.x[0], t.y[0], t.z[0]];")
    np.testing.assert_allclose(shown, last_ee, atol=1e-5)  # drawn to 10 µm
    base_end = np.array(doc["path"][-1]["base"]["position_m"])
    np.testing.assert_allclose(data["frame_base_pose"][-1][4:], base_end, atol=1e-9)

    # The spacecraft moved: its body is drawn elsewhere at the end.
    assert data["free_floating"]
    body_end = browser.execute_script(f"return {gd}.data[{body}].x.slice(0, 8);")
    assert np.max(np.abs(np.array(body_end) - np.array(body_start))) > 1e-4
