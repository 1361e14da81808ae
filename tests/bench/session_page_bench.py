#!/usr/bin/python3
"""The session page of a long session, in a real browser (issue 24's figure): time from
navigation to the first chart drawn and to the whole page loaded, and the bytes the page
fetched, with the series request alone (the server's thinning) beside it.

  tests/bench/session_page_bench.py --http 127.0.0.1:7434 --token-file DATA/admin.token \
      --session ID [--rounds 3]

Needs Debian's chromium, chromium-driver and python3-selenium (deploy/install-deps.sh).
The server must hold the session; make one of 1,000,000 frames with
  build/bin/flocke-robot --brain NAME --steps 1000000 --rate 0
"""
import argparse
import json
import statistics
import sys
import time
import urllib.request

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait


def api_series(base, token, session, buckets):
    request = urllib.request.Request(
        f"{base}/api/v1/sessions/{session}/series?buckets={buckets}",
        headers={"Authorization": "Bearer " + token})
    start = time.perf_counter()
    with urllib.request.urlopen(request, timeout=120) as reply:
        body = reply.read()
    return time.perf_counter() - start, len(body), json.loads(body)


def browser():
    options = webdriver.ChromeOptions()
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,900"):
        options.add_argument(flag)
    options.binary_location = "/usr/bin/chromium"
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"),
                            options=options)


def page_round(driver, base, session):
    driver.get(base + "/#/fleet")
    WebDriverWait(driver, 60).until(
        lambda d: d.find_element(By.ID, "main").get_attribute("data-loaded") == "true")
    driver.execute_script("performance.clearResourceTimings()")
    # The time a chart first holds data, polled from the page itself every frame.
    driver.execute_script("""
      window.__benchStart = performance.now(); window.__firstChart = null;
      (function poll() {
        const charts = Object.values(window.flockeCharts || {});
        const drawn = charts.some(c => c && c.data && c.data.datasets &&
                                       c.data.datasets.some(d => d.data && d.data.length > 0));
        if (drawn && window.__firstChart === null) window.__firstChart = performance.now();
        if (window.__firstChart === null) requestAnimationFrame(poll);
      })();
      location.hash = '#/session/%s';""" % session)
    WebDriverWait(driver, 120).until(
        lambda d: d.find_element(By.ID, "main").get_attribute("data-loaded") == "true"
        and d.find_element(By.ID, "main").get_attribute("data-page") == "session")
    loaded = driver.execute_script("return performance.now() - window.__benchStart")
    first = driver.execute_script(
        "return window.__firstChart === null ? null : window.__firstChart - window.__benchStart")
    resources = driver.execute_script(
        "return performance.getEntriesByType('resource').map(r => "
        "({name: r.name, bytes: r.encodedBodySize, ms: r.duration}))")
    return first, loaded, resources


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--http", default="127.0.0.1:7434")
    parser.add_argument("--token-file", required=True)
    parser.add_argument("--session", required=True)
    parser.add_argument("--rounds", type=int, default=3)
    a = parser.parse_args()
    base = "http://" + a.http
    token = open(a.token_file).read().split()[0]

    seconds, size, series = api_series(base, token, a.session, 600)
    print(f"session {a.session}: {int(series['frame_count']):,} frames, "
          f"{series['frames_per_bucket']} per bucket of 600")
    api = [api_series(base, token, a.session, 600)[:2] for _ in range(a.rounds)]
    print(f"GET series?buckets=600 alone: {statistics.median(s for s, _ in api):.3f} s median "
          f"of {a.rounds} ({', '.join(f'{s:.3f}' for s, _ in api)}), {api[0][1]:,} bytes")

    driver = browser()
    try:
        driver.get(base + "/")  # logged in through the form, as a person does
        WebDriverWait(driver, 30).until(
            lambda d: d.find_elements(By.CSS_SELECTOR, "input[type=password]"))
        driver.find_element(By.CSS_SELECTOR, "input[type=password]").send_keys(token)
        driver.find_element(By.CSS_SELECTOR, "form button").click()
        WebDriverWait(driver, 30).until(lambda d: d.get_cookies())
        rounds = [page_round(driver, base, a.session) for _ in range(a.rounds)]
    finally:
        driver.quit()
    firsts = [r[0] / 1000 for r in rounds if r[0] is not None]
    loads = [r[1] / 1000 for r in rounds]
    print(f"session page: first chart drawn {statistics.median(firsts):.3f} s median "
          f"({', '.join(f'{x:.3f}' for x in firsts)}); page loaded {statistics.median(loads):.3f} s")
    for name, bytes_, ms in ((r["name"], r["bytes"], r["ms"]) for r in rounds[-1][2]):
        print(f"  fetched {name.split('/', 3)[-1][:70]:70s} {bytes_:>10,} bytes {ms:8.1f} ms")
    print(f"  bytes fetched by the page: {sum(r['bytes'] for r in rounds[-1][2]):,} "
          "(its scripts are cached after the first visit)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
