#!/usr/bin/python3
"""The supervisor's web view in headless Chromium (issue 7, Build 9, Must show).

Scans industrial/corner_pipes, starts `s2g supervise scan.pcd --serve PORT`, clicks four seeds on
pipe_a with real mouse clicks (WebDriver actions), runs the cylinder operation and reads the modelled
radius off the page; then saves the seed file and checks that `s2g model --seeds` accepts it. Also:
bad command lines and a busy port exit 2, a failed operation is shown and not kept.
Usage: web_view_test.py PATH/TO/s2g (S2G_WEB_VIEW_SCREENSHOT=FILE.png saves the page after the
cylinder). Needs Debian's chromium, chromium-driver and python3-selenium (scripts/install-deps.sh
installs them): without them it fails.
"""
import json
import math
import os
import re
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.request

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select, WebDriverWait

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
# Ground truth of pipe_a (scenes/library/industrial/corner_pipes.yaml) and the sensor's view 0.
AXIS_XY, RADIUS, SENSOR = (0.45, 0.35), 0.100, (2.3, 2.1, 1.5)


def fail(message):
    print("web_view_test: FAILED: " + message)
    sys.exit(1)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def seed_targets():
    """Points on pipe_a facing the sensor: heights 0.3 and 1.2 on the side facing it, then two at
    mid-height 40 degrees either side (the cylinder's four seeds: two along the axis, two around)."""
    facing = math.atan2(SENSOR[1] - AXIS_XY[1], SENSOR[0] - AXIS_XY[0])
    on = lambda a, z: (AXIS_XY[0] + RADIUS * math.cos(a), AXIS_XY[1] + RADIUS * math.sin(a), z)
    return [on(facing, 0.3), on(facing, 1.2), on(facing - math.radians(40), 0.75), on(facing + math.radians(40), 0.75)]


def click(driver, canvas, p):
    """A real mouse click (WebDriver pointer actions) at the world point's pixel on the canvas."""
    x, y = driver.execute_script(
        "const p = window.s2g.project(arguments[0]), r = arguments[1].getBoundingClientRect();"
        "return [r.left + p[0], r.top + p[1]];", list(p), canvas)
    actions = ActionChains(driver)
    actions.w3c_actions.pointer_action.move_to_location(int(round(x)), int(round(y)))
    actions.w3c_actions.pointer_action.click()
    actions.perform()
    return x, y


def main():
    s2g = os.path.abspath(sys.argv[1])
    for tool in (CHROMIUM, CHROMEDRIVER):
        if not os.access(tool, os.X_OK):
            fail(tool + " is missing: run scripts/install-deps.sh (chromium, chromium-driver)")
    work = tempfile.mkdtemp(prefix="s2g_web_view_")
    scan = os.path.join(work, "scan.pcd")
    subprocess.run([s2g, "scan", "industrial/corner_pipes", "--seed", "1", "-o", scan], check=True, stdout=subprocess.DEVNULL)
    # Bad command lines: exit 2 with a message that says what supervise takes.
    for args, says in ((["supervise", scan], "SCAN --serve"), (["supervise", "industrial/corner_pipes", scan, "--serve"], "one input"),
                       (["supervise", os.path.join(work, "none.pcd"), "--serve"], "none.pcd")):
        r = subprocess.run([s2g] + args, capture_output=True, text=True)
        if r.returncode != 2 or says not in r.stderr:
            fail("s2g %s: expected exit 2 and %r, got %d: %r" % (" ".join(args), says, r.returncode, r.stderr))
    port = free_port()
    url = "http://127.0.0.1:%d/" % port
    server = subprocess.Popen([s2g, "supervise", scan, "--serve", str(port)], stdout=subprocess.PIPE, text=True)
    driver = None
    try:
        line = server.stdout.readline()
        if url not in line:
            fail("the server did not print its URL %s, it printed: %r" % (url, line))
        busy = subprocess.run([s2g, "supervise", scan, "--serve", str(port)], capture_output=True, text=True)
        if busy.returncode != 2 or "cannot listen on 127.0.0.1:%d" % port not in busy.stderr:
            fail("a second server on the busy port: expected exit 2, got %d: %r" % (busy.returncode, busy.stderr))
        # The scan points the page shows (x, y, z, view as float32): the seeds must be visible in them.
        raw = urllib.request.urlopen(url + "points.bin").read()
        pts = [struct.unpack_from("<3f", raw, 16 * i) for i in range(len(raw) // 16)]
        targets = []
        for t in seed_targets():
            near = min(pts, key=lambda p: (p[0] - t[0]) ** 2 + (p[1] - t[1]) ** 2 + (p[2] - t[2]) ** 2)
            gap = math.dist(near, t)
            if gap > 0.01:
                fail("seed target %s is not visible in the scan: the nearest point is %.1f mm away" % (t, gap * 1e3))
            targets.append(near)

        options = webdriver.ChromeOptions()
        options.binary_location = CHROMIUM
        for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1400,900",
                    "--use-angle=swiftshader", "--enable-unsafe-swiftshader"):
            options.add_argument(arg)
        driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
        driver.get(url)
        WebDriverWait(driver, 30).until(lambda d: d.execute_script("return window.s2g && window.s2g.ready"))
        canvas = driver.find_element(By.TAG_NAME, "canvas")

        for k, t in enumerate(targets):
            x, y = click(driver, canvas, t)
            seeds = driver.execute_script("return window.s2g.seeds()")
            if len(seeds) != k + 1:
                fail("click %d at pixel (%d, %d) added no seed (seeds: %s)" % (k + 1, x, y, seeds))
            if math.dist(seeds[-1], t) > 0.015:
                fail("click %d picked %s, %.1f mm from the target %s" % (k + 1, seeds[-1], math.dist(seeds[-1], t) * 1e3, t))
        print("web_view_test: four seeds clicked on pipe_a:", ["(%.3f, %.3f, %.3f)" % tuple(s) for s in seeds])

        run = driver.find_element(By.ID, "run")
        status = driver.find_element(By.ID, "status")
        Select(driver.find_element(By.ID, "op")).select_by_value("cylinder")
        opid = driver.find_element(By.ID, "opid")
        opid.clear()
        opid.send_keys("pipe_a")
        run.click()
        WebDriverWait(driver, 30).until(lambda d: "running" not in status.text and status.text)
        page = driver.find_element(By.TAG_NAME, "body").text
        m = re.search(r"cylinder 'pipe_a': cylinder radius ([0-9.]+) mm", page)
        if not m:
            fail("no modelled radius on the page; status: %r" % status.text)
        radius_mm = float(m.group(1))
        print("web_view_test: the page shows pipe_a's radius %.1f mm (truth 100.0 mm)" % radius_mm)
        if abs(radius_mm - 100.0) > 3.0:
            fail("radius %.1f mm is more than 3 mm from 100 mm" % radius_mm)
        if os.environ.get("S2G_WEB_VIEW_SCREENSHOT"):  # a picture of the page, for people
            driver.save_screenshot(os.environ["S2G_WEB_VIEW_SCREENSHOT"])
        if driver.execute_script("return window.s2g.seeds().length") != 0:
            fail("the seeds were not cleared after a successful operation")

        # A failed operation shows its message and is not kept: two seeds make no plane.
        for t in targets[:2]:
            click(driver, canvas, t)
        Select(driver.find_element(By.ID, "op")).select_by_value("plane")
        run.click()
        WebDriverWait(driver, 30).until(lambda d: "failed" in status.text)
        print("web_view_test: a plane from two seeds fails on the page:", status.text)
        if len(driver.find_elements(By.CSS_SELECTOR, "#steps li")) != 1:
            fail("the failed operation was kept")

        driver.find_element(By.ID, "save").click()
        saved = driver.find_element(By.ID, "saved")
        WebDriverWait(driver, 10).until(lambda d: "saved" in saved.text)
        seeds_file = os.path.join(work, "seeds.yaml")
        if seeds_file not in saved.text or not os.path.exists(seeds_file):
            fail("save did not write %s; the page says %r" % (seeds_file, saved.text))
        print("web_view_test:", saved.text)
        model = os.path.join(work, "model")
        subprocess.run([s2g, "model", scan, "--seeds", seeds_file, "-o", model], check=True, stdout=subprocess.DEVNULL)
        with open(os.path.join(model, "world.json")) as f:
            objects = json.load(f)["objects"]
        if len(objects) != 1 or objects[0]["type"] != "cylinder" or abs(objects[0]["params"]["radius"] * 1e3 - radius_mm) > 0.06:
            fail("s2g model --seeds on the saved file gave %s" % [(o["type"], o["params"].get("radius")) for o in objects])
        urllib.request.urlopen(url + "quit").read()
        if server.wait(timeout=10) != 0:
            fail("the server exited with status %d after /quit" % server.returncode)
    finally:
        if driver:
            driver.quit()
        if server.poll() is None:
            server.terminate()
            server.wait(timeout=10)
        shutil.rmtree(work, ignore_errors=True)
    print("web_view_test: passed")


if __name__ == "__main__":
    main()
