#!/usr/bin/python3
"""How fast `pcube view` answers: frames per second and input-to-image latency.

    /usr/bin/python3 bench/view_latency.py [VOLUME] [render options ...]
    (default: the CT head face, ../shared/data/unc-cthead-paperlike, iso 40, front view, 512²)

Starts `pcube view` (PCUBE_BIN, default build/release/bin/pcube) on a free loopback port, then
1. over HTTP, one request at a time as the page sends them, alternating full and preview
   requests of views 1° apart (so that every frame is new): the median time from request to
   the whole PNG received, the server's frame and encode times, and full frames per second;
2. in headless Chromium (when python3-selenium is there): a key press that turns the view by
   5°, repeated; the page's own input-to-image time for the preview that follows the input and
   for the full image that follows once the input rests (150 ms later by design), and the
   images per second while a drag moves.
Prints a Markdown table; nothing is written.
"""
import http.client
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

PCUBE = os.environ.get("PCUBE_BIN", "build/release/bin/pcube")
HEAD = "../shared/data/unc-cthead-paperlike/unc-cthead-paperlike.nrrd"


def start(args):
    proc = subprocess.Popen([PCUBE, "view", *args, "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    line = proc.stdout.readline()
    m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
    if not m:
        proc.kill()
        sys.exit("pcube view did not start: " + line + proc.stdout.read())
    return proc, int(m.group(1))


def http_figures(port, rounds=20):
    conn = http.client.HTTPConnection("127.0.0.1", port)
    full, preview, frame_ms, encode_ms = [], [], {True: [], False: []}, {True: [], False: []}
    t_full = 0.0
    for i in range(2 * rounds + 2):
        is_preview = i % 2 == 1
        t0 = time.perf_counter()
        conn.request("GET", f"/api/frame?azimuth={i}&preview={int(is_preview)}")
        res = conn.getresponse()
        res.read()
        dt = (time.perf_counter() - t0) * 1000
        assert res.status == 200
        if i < 2:
            continue  # warm-up: the first frame builds the octree
        stats = json.loads(res.getheader("X-Pcube-Stats"))
        (preview if is_preview else full).append(dt)
        frame_ms[is_preview].append(stats["frame_ms"])
        encode_ms[is_preview].append(stats["encode_ms"])
        if not is_preview:
            t_full += dt
            size = f"{stats['width']}²"
        else:
            small = f"{stats['width']}²"
    med = statistics.median
    return [
        (f"full image {size}: request to PNG received", med(full), med(frame_ms[False]), med(encode_ms[False])),
        (f"preview {small}: request to PNG received", med(preview), med(frame_ms[True]), med(encode_ms[True])),
    ], 1000 * len(full) / t_full


def browser_figures(port, rounds=12):
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
        from selenium.webdriver.common.action_chains import ActionChains
        from selenium.webdriver.common.by import By
        from selenium.webdriver.common.keys import Keys
        from selenium.webdriver.support.ui import WebDriverWait
    except ImportError:
        return None
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    profile = tempfile.TemporaryDirectory(prefix="pcube-view-bench-")
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--window-size=1280,1000", "--user-data-dir=" + profile.name):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    v = lambda f: driver.execute_script("return window.pcubeViewer && window.pcubeViewer." + f)
    wait = lambda cond: WebDriverWait(driver, 60, poll_frequency=0.005).until(lambda d: cond())
    try:
        driver.get(f"http://127.0.0.1:{port}/")
        wait(lambda: v("lastStats") and v("idle()"))
        stage = driver.find_element(By.ID, "stage")
        previews, fulls = [], []
        for _ in range(rounds):
            shown, full = v("framesShown"), v("fullFramesShown")
            stage.send_keys(Keys.ARROW_LEFT)
            wait(lambda: v("framesShown") > shown)
            if v("lastStats")["preview"]:
                previews.append(v("lastLatencyMs"))
            wait(lambda: v("fullFramesShown") > full and v("idle()"))
            fulls.append(v("lastLatencyMs"))
        shown = v("framesShown")
        t0 = time.perf_counter()
        drag = ActionChains(driver, duration=0).move_to_element(driver.find_element(By.ID, "frame")).click_and_hold()
        for _ in range(150):
            drag.move_by_offset(2, 0).pause(0.02)
        drag.release().perform()
        rate = (v("framesShown") - shown) / (time.perf_counter() - t0)
    finally:
        driver.quit()
        profile.cleanup()
    med = statistics.median
    return med(previews) if previews else float("nan"), med(fulls), rate


def main():
    args = sys.argv[1:] or [HEAD, "--iso", "40", "--dir", "0,1,0", "--up", "0,0,-1", "--size", "512"]
    proc, port = start(args)
    try:
        rows, fps = http_figures(port)
        browser = browser_figures(port)
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print(f"`pcube view {' '.join(args)}` on {os.cpu_count()} cores of {cpu}; medians\n")
    print("| what | ms | server frame ms | PNG encode ms |\n|---|---|---|---|")
    for name, total, frame, encode in rows:
        print(f"| {name} | {total:.1f} | {frame:.1f} | {encode:.1f} |")
    print(f"\nfull frames per second, one request at a time: {fps:.1f}")
    if browser:
        p, f, rate = browser
        print(f"\nin Chromium: input to preview on screen {p:.0f} ms; input to full image on screen {f:.0f} ms "
              f"(after the 150 ms rest); images per second while dragging {rate:.1f}")
    else:
        print("\n(python3-selenium missing: no browser figures)")


if __name__ == "__main__":
    main()
