"""The viewer's page in a real headless browser (Debian's chromium, chromium-driver and
python3-selenium): load it, move the isovalue slider, drag to rotate, and check that new images
arrive and the statistics follow.

Run by ctest (view_page) with PCUBE_BIN set to the pcube program; PCUBE_VIEW_VOLUME names the
volume (default: the built-in Marschner-Lobb) and PCUBE_VIEW_ARGS adds render options;
PCUBE_VIEW_SCREENSHOT, a PNG path, saves a screenshot of the page after the drag (README).
"""
import os
import re
import shlex
import subprocess
import tempfile
import time

import pytest
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait

PCUBE = os.environ.get("PCUBE_BIN", "build/release/bin/pcube")
VOLUME = os.environ.get("PCUBE_VIEW_VOLUME", "ml")
ARGS = shlex.split(os.environ.get("PCUBE_VIEW_ARGS", "--size 384"))


@pytest.fixture(scope="module")
def server():
    proc = subprocess.Popen([PCUBE, "view", VOLUME, "--port", "0", *ARGS], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    line = proc.stdout.readline()
    match = re.search(r"http://127\.0\.0\.1:\d+/", line)
    if not match:
        proc.kill()
        pytest.fail("pcube view did not print its URL: " + line + proc.stdout.read())
    yield match.group(0)
    proc.terminate()  # SIGTERM: a clean stop
    assert proc.wait(timeout=20) == 0
    assert "stopped" in proc.stdout.read()


@pytest.fixture(scope="module")
def browser():
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    profile = tempfile.TemporaryDirectory(prefix="pcube-view-chromium-")
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage", "--window-size=1280,1100", "--user-data-dir=" + profile.name):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    yield driver
    driver.quit()
    profile.cleanup()


def viewer(driver, field):
    return driver.execute_script("return window.pcubeViewer && window.pcubeViewer." + field)


def wait_for(driver, what, timeout=60):
    WebDriverWait(driver, timeout, poll_frequency=0.05).until(lambda d: what(d))


def settle(driver):
    """Waits until the full image of the current state is on screen (nothing in flight)."""
    wait_for(driver, lambda d: d.execute_script(
        "const v = window.pcubeViewer; return v && v.lastStats && !v.lastStats.preview && v.idle();"))


def test_page_follows_the_slider_and_the_drag(server, browser):
    browser.get(server)
    settle(browser)
    assert viewer(browser, "errors") == 0
    first = viewer(browser, "lastStats")
    assert f"{first['width']}" == viewer(browser, "state")["size"].split("x")[0] and not first["preview"]
    assert browser.find_element(By.ID, "save").get_attribute("href").startswith("blob:")
    assert browser.find_element(By.ID, "command").text == first["command"]
    assert browser.find_element(By.ID, "stat-rays").text == f"{first['relevant_rays']:,}"
    histogram_drawn = browser.execute_script(
        "const c = document.getElementById('histogram'); const d = c.getContext('2d')"
        ".getImageData(0, 0, c.width, c.height).data; let n = 0; for (let i = 3; i < d.length; i += 4) n += d[i] > 0; return n;")
    assert histogram_drawn > 100, "no histogram behind the slider"

    # The isovalue slider: a click on it (at 35% of its width; Selenium's offsets are from the
    # centre) moves the isovalue, and a new image with new statistics arrives.
    full = viewer(browser, "fullFramesShown")
    slider = browser.find_element(By.ID, "iso-slider")
    ActionChains(browser).move_to_element_with_offset(slider, -int(slider.size["width"] * 0.15), 0).click().perform()
    wait_for(browser, lambda d: viewer(d, "fullFramesShown") > full)
    settle(browser)
    moved = viewer(browser, "lastStats")
    assert moved["iso"] != first["iso"]
    assert float(browser.find_element(By.ID, "iso-number").get_attribute("value")) == pytest.approx(moved["iso"], abs=1e-6)
    assert moved["relevant_rays"] != first["relevant_rays"]
    assert browser.find_element(By.ID, "stat-rays").text == f"{moved['relevant_rays']:,}"
    assert "--iso " in moved["command"]

    # Drag to rotate: previews while the pointer moves, then the full image of the new view.
    previews = viewer(browser, "previewsShown")
    stage = browser.find_element(By.ID, "frame")
    drag = ActionChains(browser, duration=20).move_to_element(stage).click_and_hold()
    for _ in range(12):
        drag.move_by_offset(12, 3).pause(0.06)
    drag.release().perform()
    settle(browser)
    turned = viewer(browser, "lastStats")
    state = viewer(browser, "state")
    assert state["azimuth"] != 0 and state["elevation"] != 0
    assert "--azimuth" in turned["command"] and "--elevation" in turned["command"]
    assert turned["relevant_rays"] != moved["relevant_rays"] or turned["ray_cube_pairs"] != moved["ray_cube_pairs"]
    assert viewer(browser, "previewsShown") > previews, "no reduced image while dragging"
    assert "azimuth" in browser.find_element(By.ID, "view-readout").text
    shot = os.environ.get("PCUBE_VIEW_SCREENSHOT")
    if shot:
        browser.get_screenshot_as_file(shot)

    # A setting: the trilinear filter, then a reset brings the starting view back.
    browser.find_element(By.CSS_SELECTOR, "#filter option[value=trilinear]").click()
    settle(browser)
    assert "--filter trilinear" in viewer(browser, "lastStats")["command"]
    browser.find_element(By.ID, "reset").click()
    settle(browser)
    assert viewer(browser, "lastStats")["relevant_rays"] == first["relevant_rays"]
    assert viewer(browser, "errors") == 0



def test_a_refused_setting_shows_the_servers_reason(server, browser):
    browser.get(server)
    settle(browser)
    reason = browser.execute_script(
        "return fetch('/api/frame?zoom=-1').then(r => r.status + ' ' + r.statusText).catch(e => e.message);")
    assert reason.startswith("400")
    # Typing an isovalue outside the data's range keeps it inside the range.
    number = browser.find_element(By.ID, "iso-number")
    number.clear()
    number.send_keys("1e9\n")
    settle(browser)
    info_max = browser.execute_script("return fetch('/api/info').then(r => r.json()).then(j => j.max);")
    assert viewer(browser, "lastStats")["iso"] == pytest.approx(info_max)
    assert browser.find_element(By.ID, "error").text == ""
