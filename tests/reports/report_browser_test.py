#!/usr/bin/python3
"""The report in headless Chromium (issue 9, Must show: the browser test).

Runs a small experiment (tabletop/box_can, seed 4, both methods) with `s2g run`, opens its report
(index.html, every trial page, the sensor page and the timings page) from the file system in Debian's headless
Chromium, scrolls every image into view and checks that each loaded (complete, with a natural
size), that every resource the pages asked for is a local file, and that the console holds no
errors; then takes a screenshot of the index and checks it is not blank.
Usage: report_browser_test.py PATH/TO/s2g (S2G_REPORT_SCREENSHOT=FILE.png keeps the screenshot).
Needs chromium, chromium-driver and python3-selenium (scripts/install-deps.sh): without them it fails.
"""
import os
import pathlib
import subprocess
import sys
import tempfile

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.support.ui import WebDriverWait

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
EXPERIMENT = """name: browser
scenes: [tabletop/box_can]
seeds: [4]
methods: [autonomous, supervised]
grasps_per_object: 1
metric_samples: 3000
sensor_page_scene: tabletop/box_can
"""


def fail(message):
    print("report_browser_test: FAILED: " + message)
    sys.exit(1)


def check_page(driver, url):
    """Loads the page, brings every image into view and returns (images, broken, foreign, errors)."""
    driver.get(url)
    WebDriverWait(driver, 30).until(lambda d: d.execute_script("return document.readyState") == "complete")
    count = driver.execute_script("return document.images.length")
    for i in range(count):
        driver.execute_script("document.images[arguments[0]].scrollIntoView()", i)
        WebDriverWait(driver, 30).until(lambda d: d.execute_script("return document.images[arguments[0]].complete", i))
    broken = driver.execute_script(
        "return Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src)")
    foreign = driver.execute_script(
        "return performance.getEntriesByType('resource').map(e => e.name).filter(n => !n.startsWith('file://'))")
    errors = [e for e in driver.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    return count, broken, foreign, errors


def main():
    s2g = os.path.abspath(sys.argv[1])
    with tempfile.TemporaryDirectory(prefix="s2g_report_browser_") as tmp:
        tmp = pathlib.Path(tmp)
        (tmp / "exp.yaml").write_text(EXPERIMENT)
        run = subprocess.run([s2g, "run", "exp.yaml", "-o", "out"], cwd=tmp, capture_output=True, text=True)
        if run.returncode != 0:
            fail("s2g run exited %d: %s" % (run.returncode, run.stderr))
        report = tmp / "out" / "report"
        pages = ["index.html", "sensors.html", "timings.html"] + sorted(p.name for p in report.glob("trial_*.html"))
        if len(pages) != 5:
            fail("expected the index, the sensor page, the timings page and two trial pages, found %s" % pages)

        options = webdriver.ChromeOptions()
        options.binary_location = CHROMIUM
        for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1280,900",
                    "--allow-file-access-from-files"):
            options.add_argument(arg)
        options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
        driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
        try:
            total = 0
            for page in pages:
                count, broken, foreign, errors = check_page(driver, (report / page).as_uri())
                print("%-14s %2d images, %d broken, %d non-local resources, %d console errors" %
                      (page, count, len(broken), len(foreign), len(errors)))
                if count == 0:
                    fail(page + " shows no image")
                if broken:
                    fail(page + ": images did not load: %s" % broken)
                if foreign:
                    fail(page + ": resources outside the report: %s" % foreign)
                if errors:
                    fail(page + ": console errors: %s" % errors)
                total += count
            # The index: its plots (two SVGs; the third, time per stage, is on the timings page) and each
            # trial's two views (linking to the trial pages).
            driver.get((report / "index.html").as_uri())
            svgs = driver.execute_script("return Array.from(document.images).filter(i => i.src.endsWith('.svg')).length")
            links = driver.execute_script(
                "return Array.from(document.querySelectorAll('figure a')).filter(a => /trial_\\d+\\.html$/.test(a.href)).length")
            if svgs != 2:
                fail("expected 2 plots on the index, found %d" % svgs)
            if links != 4:
                fail("expected 4 gallery images linking to the trial pages, found %d" % links)
            shot = os.environ.get("S2G_REPORT_SCREENSHOT") or str(tmp / "index.png")
            driver.save_screenshot(shot)
            png = pathlib.Path(shot).read_bytes()
            # A blank page compresses to a few kilobytes; the summary, the plots and tables do not.
            if len(png) < 40000:
                fail("the screenshot is %d bytes: the page looks blank" % len(png))
            print("report_browser_test: PASSED: %d pages, %d images loaded, no console errors; screenshot %d bytes" %
                  (len(pages), total, len(png)))
        finally:
            driver.quit()


if __name__ == "__main__":
    main()
