#!/usr/bin/python3
"""A PNG of every dashboard page, 1400 px wide and the page's full height, on the same real
world the browser tests use (flocke_fixture.py):

    /usr/bin/python3 tests/web/screenshots.py --build build --out DIR

Writes DIR/login.png, fleet.png, brains.png, brain.png, brain-diff.png (two versions
compared), session.png, live.png (a session streaming at 50 Hz), ab.png, jobs.png and
jobs-viewer.png, fleet-viewer.png (the same pages as a viewer), and prints any console
entry a page logged. Needs what the tests need (deploy/install-deps.sh).
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import flocke_fixture as fx  # noqa: E402


def full_page_png(driver, path, width=fx.WINDOW[0], min_height=fx.WINDOW[1]):
    """The whole page at `width`: the viewport is made as tall as the document (so the
    charts lay out and draw at that size), captured, and set back."""
    height = driver.execute_script(
        'return Math.max(document.documentElement.scrollHeight, document.body.scrollHeight);')
    height = max(min_height, min(int(height), 12000))
    driver.execute_cdp_cmd('Emulation.setDeviceMetricsOverride',
                           {'width': width, 'height': height, 'deviceScaleFactor': 1, 'mobile': False})
    try:
        time.sleep(0.6)  # resize observers, chart redraws
        # the layout may have grown (a chart card reflowing): measure once more
        h2 = driver.execute_script('return document.documentElement.scrollHeight;')
        if h2 > height:
            height = min(int(h2), 12000)
            driver.execute_cdp_cmd('Emulation.setDeviceMetricsOverride',
                                   {'width': width, 'height': height, 'deviceScaleFactor': 1, 'mobile': False})
            time.sleep(0.4)
        shot = driver.execute_cdp_cmd('Page.captureScreenshot', {'format': 'png', 'captureBeyondViewport': False})
    finally:
        driver.execute_cdp_cmd('Emulation.clearDeviceMetricsOverride', {})
    import base64
    with open(path, 'wb') as f:
        f.write(base64.b64decode(shot['data']))
    return height


def main():
    bins, argv = fx.binaries_from_args(sys.argv)
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--out', required=True, help='folder for the PNGs (made if missing)')
    args = ap.parse_args(argv[1:])
    os.makedirs(args.out, exist_ok=True)
    fx.require_browser()

    world = fx.World(bins).start()
    driver = None
    problems = []
    try:
        driver = fx.make_driver()
        dash = fx.Dashboard(world, driver)

        def shot(name, settle=0.8):
            time.sleep(settle)
            path = os.path.join(args.out, name + '.png')
            h = full_page_png(driver, path)
            logs = dash.logs()  # every console entry, at any level
            for e in logs:
                problems.append(f'{name}: {e["level"]} {e["message"]}')
            print(f'screenshots: {path} (1400x{h})', file=sys.stderr)

        driver.get(world.base)
        dash.wait_loaded('login')
        shot('login')
        dash.login(world.admin_token)

        live_id = world.start_live(steps=3000, rate=50)
        dash.open('fleet', 'fleet')
        shot('fleet', settle=1.5)
        dash.open('brains', 'brains')
        shot('brains')
        dash.open('brain/demo', 'brain')
        shot('brain')

        # A and B: click the head's parent, shift-click the head (the UI's own way)
        from selenium.webdriver.common.action_chains import ActionChains
        from selenium.webdriver.common.by import By
        from selenium.webdriver.common.keys import Keys
        brain = world.api('/api/v1/brains/demo')
        head = brain['head']['id']
        parent = brain['head']['parents'][0]
        from selenium.common.exceptions import StaleElementReferenceException

        def click_version(vid, shift):
            # the graph is redrawn on a resize (as the screenshot's viewport is set back):
            # find the row afresh, and again if it was replaced meanwhile
            for _ in range(10):
                try:
                    row = driver.find_element(By.CSS_SELECTOR, f'g.vg-row[data-version="{vid}"]')
                    chain = ActionChains(driver)
                    if shift:
                        chain.key_down(Keys.SHIFT).click(row).key_up(Keys.SHIFT)
                    else:
                        chain.click(row)
                    chain.perform()
                    return
                except StaleElementReferenceException:
                    time.sleep(0.3)
            raise RuntimeError(f'the version row {vid} kept being redrawn')

        time.sleep(0.5)  # the redraw after the last screenshot's resize
        click_version(parent, False)
        dash.wait_for(lambda: driver.execute_script('return document.querySelector("#version-detail table.kv").dataset.version;') == parent,
                      10, 'version A selected')
        click_version(head, True)
        dash.wait_for(lambda: driver.execute_script('return document.querySelector("#diff .diff") !== null;'), 10, 'the diff')
        shot('brain-diff')

        dash.open(f'session/{world.session_id}', 'session')
        shot('session', settle=1.0)
        dash.open(f'live/{live_id}', 'live')
        time.sleep(4)  # a few batches streamed onto the charts
        shot('live', settle=0.5)
        dash.open('ab/demo', 'ab')
        shot('ab')
        dash.open('jobs', 'jobs')
        shot('jobs')

        dash.logout()
        dash.login(world.viewer_token)
        dash.open('fleet', 'fleet')
        shot('fleet-viewer', settle=1.0)
        dash.open('jobs', 'jobs')
        shot('jobs-viewer')
        dash.logout()
    finally:
        if driver:
            driver.quit()
        world.stop()
    for p in problems:
        print('screenshots: console: ' + p, file=sys.stderr)
    print(f'screenshots: {len(os.listdir(args.out))} files in {os.path.abspath(args.out)}', file=sys.stderr)
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
