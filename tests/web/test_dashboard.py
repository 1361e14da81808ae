#!/usr/bin/python3
"""The dashboard (server/web) in a real browser against a real world (flocke_fixture.py):
pages load without a console error, charts show the stored frames, a live chart keeps up,
viewers get no admin control and cannot forge one, a logged-out cookie opens nothing.

    /usr/bin/python3 tests/web/test_dashboard.py --build build [-v] [unittest args]

Needs chromium, chromium-driver and python3-selenium (deploy/install-deps.sh); without
them every test fails (they are never skipped).
"""
import base64
import json
import math
import os
import struct
import sys
import time
import unittest
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import flocke_fixture as fx  # noqa: E402

BINS = None
WORLD = None

# Every chart of the session and live pages (server/web/README.md "For tests").
SERIES_CHARTS = ['competence', 'cpg_weight', 'actor_share', 'neuromodulators', 'firing_fraction', 'reward',
                 'correction', 'speed', 'joint_angles', 'commands', 'imu']
ALL_CHARTS = SERIES_CHARTS + ['trajectory']

# What only an admin may see: rollback, undo, tag (and the buttons filling their targets),
# job submit and cancel, session stop.
ADMIN_CONTROLS = ['#rollback-form', '#rollback-target', '#undo-form', '#tag-form', '#tag-name', '#job-form',
                  '[data-cancel]', '#stop-form', '#stop-session']
ADMIN_BUTTON_TEXTS = ['Use as rollback target', 'Use as tag target', 'Roll back', 'Undo last move', 'Tag',
                      'Submit job', 'Cancel', 'Stop session']


def setUpModule():
    global WORLD
    fx.require_browser()
    WORLD = fx.World(BINS).start()


def tearDownModule():
    if WORLD:
        WORLD.stop()


# ---------------------------------------------------------------- helpers

def f32(v):
    return struct.unpack('<f', struct.pack('<f', v))[0]


def num(v):
    """A protobuf-JSON number (int64 strings, "NaN", booleans) as a float."""
    if isinstance(v, bool):
        return 1.0 if v else 0.0
    if isinstance(v, str):
        return float(v.replace('Infinity', 'inf'))
    return float(v)


def frame_value(frame, column):
    """A Series column of a stored frame, as the chart holds it (NaN and ±inf -> None)."""
    if column.endswith(']'):
        name, _, idx = column[:-1].partition('[')
        v = num(frame[name][int(idx)])
    else:
        v = num(frame[column])
    return v if math.isfinite(v) else None


def console_problems(entries):
    # Nothing filtered, at any level: an error (a failed load, a 401 or 404 the browser
    # logs itself, a CSP refusal, an uncaught exception, a failed WebSocket), a warning or
    # a stray console.log is a failure. The dashboard logs nothing on expected conditions.
    return list(entries)


CHART_DATA_JS = '''
const out = {};
for (const id of arguments[0]) {
  const c = window.flockeCharts[id];
  if (!c) { out[id] = null; continue; }
  out[id] = c.data.datasets.map((ds) => ({label: ds.label, column: ds.flockeColumn || null, stat: ds.flockeStat || null,
    role: ds.flockeRole || null, session: ds.flockeSession || null,
    data: ds.data.map((p) => [p.x, p.y])}));
}
return out;'''

# Pixels inside a chart's plot area close to its first dataset's line colour: the chart
# drew (a canvas that only got its axes has none).
DRAWN_JS = '''
const c = window.flockeCharts[arguments[0]];
if (!c) return null;
const a = c.chartArea;
const ds = c.data.datasets.find((d) => d.data.length > 0);
if (!ds) return {area: a, colour: null, pixels: 0};
const hex = ds.borderColor;
const n = parseInt(hex.slice(1), 16);
const want = [(n >> 16) & 255, (n >> 8) & 255, n & 255];
const img = c.ctx.getImageData(Math.floor(a.left), Math.floor(a.top), Math.ceil(a.right - a.left), Math.ceil(a.bottom - a.top)).data;
let pixels = 0;
for (let i = 0; i < img.length; i += 4) {
  if (img[i + 3] < 128) continue;
  const d = Math.abs(img[i] - want[0]) + Math.abs(img[i + 1] - want[1]) + Math.abs(img[i + 2] - want[2]);
  if (d < 60) pixels++;
}
return {area: {w: a.right - a.left, h: a.bottom - a.top}, colour: hex, pixels,
  canvas: {w: c.canvas.clientWidth, h: c.canvas.clientHeight}};'''


class BrowserCase(unittest.TestCase):
    """One Chromium per test class, logged in as `login_as` ('admin', 'viewer' or None)."""
    login_as = 'admin'

    @classmethod
    def setUpClass(cls):
        cls.driver = fx.make_driver()
        cls.dash = fx.Dashboard(WORLD, cls.driver)
        try:
            if cls.login_as:
                cls.dash.login(WORLD.admin_token if cls.login_as == 'admin' else WORLD.viewer_token)
            cls.dash.logs()
        except BaseException:
            cls.driver.quit()
            raise

    @classmethod
    def tearDownClass(cls):
        cls.driver.quit()

    def js(self, script, *args):
        return self.driver.execute_script(script, *args)

    def assertNoConsoleProblem(self, what, settle=1.0):
        time.sleep(settle)  # late fetches, the socket connecting
        entries = self.dash.logs()
        bad = console_problems(entries)
        self.assertEqual(bad, [], f'{what}: console entries {entries}')

    def assertNoErrorBox(self, what):
        boxes = self.js('return Array.from(document.querySelectorAll("#main .error-box")).map((e) => e.textContent);')
        self.assertEqual(boxes, [], f'{what} shows an error')


# ---------------------------------------------------------------- pages

class PagesTest(BrowserCase):

    def page_list(self):
        return [
            ('fleet', 'fleet', f'#fleet-robots tr[data-robot="{WORLD.ROBOT}"], #fleet-robots tr[data-robot="{WORLD.IDLE_ROBOT}"], '
                               f'#fleet-recent tr[data-session="{WORLD.session_id}"], #fleet-brains tr[data-brain="demo"]', 4),
            ('brains', 'brains', 'tr[data-brain="demo"]', 1),
            ('brain/demo', 'brain', 'svg[data-graph="versions"] g.vg-row[data-version]', None),
            (f'session/{WORLD.session_id}', 'session', 'canvas[data-chart]', len(ALL_CHARTS)),
            (f'live/{WORLD.session_id}', 'live', 'canvas[data-chart]', len(ALL_CHARTS) + 1),
            ('ab/demo', 'ab', '#ab-table table.ab-table, canvas[data-chart="ab-competence"], canvas[data-chart="ab-distance"]', 3),
            ('jobs', 'jobs', f'#jobs-table tr[data-job="{WORLD.job["id"]}"]', 1),
        ]

    def test_every_page_loads_without_console_error(self):
        versions = len(WORLD.api('/api/v1/brains/demo/versions?limit=300')['versions'])
        for path, page, selector, count in self.page_list():
            with self.subTest(page=path):
                self.dash.logs()
                self.dash.open(path, page)  # a whole new document each time: boot, /me, route
                self.assertEqual(self.js('return document.getElementById("main").dataset.loaded;'), 'true')
                n = self.js('return document.querySelectorAll(arguments[0]).length;', selector)
                self.assertEqual(n, versions if count is None else count, f'{path}: {selector}')
                self.assertNoErrorBox(path)
                self.assertNoConsoleProblem(path)

    def test_login_page_has_no_console_error(self):
        # Logged out, the dashboard's /api/v1/me answers 200 {"logged_in": false}: no 401
        # in the console on a first visit.
        d = fx.make_driver()
        try:
            dash = fx.Dashboard(WORLD, d)
            d.get(WORLD.base)
            dash.wait_loaded('login')
            time.sleep(1.0)
            entries = dash.logs()
            self.assertEqual(console_problems(entries), [], entries)
            self.assertEqual(d.execute_script('return document.getElementById("topbar").hidden;'), True)
        finally:
            d.quit()


# ---------------------------------------------------------------- charts

class ChartsTest(BrowserCase):

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.frames = WORLD.frames(WORLD.session_id)
        assert len(cls.frames) == WORLD.SESSION_STEPS, len(cls.frames)
        cls.dash.open(f'session/{WORLD.session_id}', 'session')
        cls.charts = cls.driver.execute_script(CHART_DATA_JS, ALL_CHARTS)

    def test_session_charts_draw(self):
        for cid in ALL_CHARTS:
            with self.subTest(chart=cid):
                r = self.js(DRAWN_JS, cid)
                self.assertIsNotNone(r, f'window.flockeCharts.{cid} is missing')
                self.assertGreater(r['area']['w'], 100, r)
                self.assertGreater(r['area']['h'], 80, r)
                self.assertGreater(r['pixels'], 30, f'{cid}: nothing of colour {r["colour"]} in the plot area: {r}')

    def test_session_chart_points_are_the_stored_frames(self):
        # 300 frames and at least 100 buckets (one per pixel column, here ~600): a bucket is
        # one frame, so point i of every series dataset is frame i, x its time_s, y its
        # value (min = max = first), read back from /api/v1/sessions/ID/frames.
        n = len(self.frames)
        for cid in SERIES_CHARTS:
            datasets = self.charts[cid]
            self.assertTrue(datasets, cid)
            for ds in datasets:
                with self.subTest(chart=cid, dataset=ds['label']):
                    self.assertIn(ds['stat'], ('min', 'max', 'first'))
                    self.assertEqual(len(ds['data']), n)
                    for i, (x, y) in enumerate(ds['data']):
                        f = self.frames[i]
                        self.assertEqual(x, num(f['time_s']), f'point {i} x')
                        self.assertEqual(y, frame_value(f, ds['column']), f'point {i} y of {ds["column"]}')

    def test_session_chart_values_equal_the_cli_export(self):
        # The same values by another road: `flocke session export` (the wire, CSV at 9
        # significant digits, as float32 it is exact).
        rows = WORLD.export_csv(WORLD.session_id)
        self.assertEqual(len(rows), WORLD.SESSION_STEPS)
        checks = [('competence', 'competence', 'competence'), ('neuromodulators', 'dopamine', 'dopamine'),
                  ('joint_angles', 'joint_angle_rad[3]', 'joint_angle_rad_3'), ('commands', 'command[11]', 'command_11'),
                  ('imu', 'roll_rad', 'roll_rad')]
        for cid, column, csv_key in checks:
            with self.subTest(chart=cid, column=column):
                ds = next(d for d in self.charts[cid] if d['column'] == column)
                self.assertEqual(len(ds['data']), len(rows))
                for i, (x, y) in enumerate(ds['data']):
                    self.assertEqual(int(rows[i]['sequence']), i)
                    self.assertEqual(f32(y), f32(rows[i][csv_key]), f'frame {i}: chart {y}, CSV {rows[i][csv_key]}')

    def test_trajectory_is_the_stored_positions(self):
        roles = {ds['role']: ds for ds in self.charts['trajectory']}
        path = roles['path']['data']
        want = [[num(f['x_m']), num(f['y_m'])] for f in self.frames]
        self.assertEqual(path, want)
        self.assertEqual(roles['start']['data'], [want[0]])
        self.assertEqual(roles['end']['data'], [want[-1]])


class AbChartsTest(BrowserCase):

    def test_ab_charts_are_the_arms_sessions(self):
        # The A/B page's charts: one dataset per arm and seed, each from the session its
        # ref's version names; 500 frames and at least 100 buckets (~650 here): a point a frame.
        self.dash.open('ab/demo', 'ab')
        charts = self.js(CHART_DATA_JS, ['ab-competence', 'ab-distance'])
        comp, dist = charts['ab-competence'], charts['ab-distance']
        self.assertEqual(len(comp), 3 * WORLD.AB_SEEDS, [d['label'] for d in comp])
        for ds_c, ds_d in zip(comp, dist):
            with self.subTest(dataset=ds_c['label']):
                self.assertEqual(ds_c['session'], ds_d['session'])
                frames = WORLD.frames(ds_c['session'])
                self.assertEqual(len(frames), WORLD.AB_STEPS)
                # one point per frame: x its sequence, y its competence
                self.assertEqual(ds_c['data'], [[num(f['sequence']), frame_value(f, 'competence')] for f in frames])
                # distance: the forward progress summed, y at sequence i the sum before it
                cum, want = 0.0, []
                for f in frames:
                    want.append([num(f['sequence']), cum])
                    v = num(f['forward_progress_m'])
                    if math.isfinite(v):
                        cum += v
                want.append([float(len(frames)), cum])
                self.assertEqual(len(ds_d['data']), len(want))
                for (x, y), (wx, wy) in zip(ds_d['data'], want):
                    self.assertEqual(x, wx)
                    self.assertAlmostEqual(y, wy, delta=1e-12)
        self.assertNoConsoleProblem('ab/demo')


# ---------------------------------------------------------------- live

# Records every draw of a chart: the wall-clock time (Date.now(), the same system clock as
# Python's time.time() on this machine) and the newest point the draw included.
PROBE_JS = '''
const c = window.flockeCharts[arguments[0]];
window.__draws = [];
const draw = c.draw;
c.draw = function () {
  const r = draw.apply(this, arguments);
  const d = this.data.datasets[0].data;
  if (d.length) window.__draws.push({at: Date.now() / 1000, x: d[d.length - 1].x, y: d[d.length - 1].y, n: d.length});
  return r;
};
return true;'''


class LiveTest(BrowserCase):

    @classmethod
    def setUpClass(cls):
        cls.live_id = WORLD.start_live(steps=3000, rate=50)
        try:
            super().setUpClass()
        except BaseException:
            WORLD.stop_live()
            raise

    @classmethod
    def tearDownClass(cls):
        super().tearDownClass()
        rc = WORLD.stop_live()
        if rc != 0:
            raise AssertionError(f'the live robot exited with {rc} after SIGINT')

    def open_live(self):
        self.dash.open(f'live/{self.live_id}', 'live')
        self.dash.wait_for(lambda: self.js('return /frames received live · last/.test(document.querySelector(".live-counter").textContent);'),
                           10, 'the first live frames on the page')

    def test_live_page_loads_without_console_error(self):
        self.dash.logs()
        self.open_live()
        self.assertNoErrorBox('live page')
        self.assertEqual(self.js('return document.querySelectorAll("#stop-form").length;'), 1)
        self.assertNoConsoleProblem('live page', settle=2.0)

    def test_live_chart_shows_a_new_frame_within_1s(self):
        # What is measured: from the moment the server has stored frame N to the moment the
        # competence chart has drawn a point at frame N's time_s.
        # - Stored: Python polls GET /frames?from=LAST+1 about every 15 ms. When a poll first
        #   returns frames, N is the newest of them; it was stored after the previous poll
        #   (which did not have it) started, and before this one ended. The previous poll's
        #   start is taken as the arrival: the latency found is never less than the true one.
        # - Drawn: the page's chart.draw is wrapped (PROBE_JS) to log Date.now() and the newest
        #   point of every draw. The first draw whose newest point has x >= time_s(N) (the
        #   socket thins to 20 frames/s but always ends a message with the batch's newest
        #   frame) is when N is on the chart; its y must be N's competence.
        # flocke-robot sends 50 frames a batch, at 50 Hz about one batch a second; over ~6 s
        # every batch seen must reach the chart within 1 s.
        self.open_live()
        self.js(PROBE_JS, 'competence')
        last = int(WORLD.api(f'/api/v1/sessions/{self.live_id}')['frame_count']) - 1
        arrivals = []  # (sequence, time_s, competence, stored_after, stored_by)
        prev_start = None
        end = time.time() + 6.0
        while time.time() < end or (arrivals and time.time() < end + 1.5 and len(arrivals) < 3):
            start = time.time()
            new = WORLD.api(f'/api/v1/sessions/{self.live_id}/frames?from={last + 1}&limit=1000').get('frames', [])
            done = time.time()
            if new:
                f = new[-1]
                if prev_start is not None:
                    arrivals.append((int(f['sequence']), num(f['time_s']), frame_value(f, 'competence'), prev_start, done))
                last = int(f['sequence'])
            prev_start = start
            time.sleep(0.015)
        time.sleep(1.2)  # the last arrival's draw, if it comes at all within 1 s
        draws = self.js('return window.__draws;')
        self.assertGreaterEqual(len(arrivals), 4, f'only {len(arrivals)} batches stored in ~6 s')
        report = []
        for seq, t, comp, after, by in arrivals:
            hit = next((d for d in draws if d['x'] >= t), None)
            with self.subTest(sequence=seq):
                self.assertIsNotNone(hit, f'frame {seq} (t={t}) never drawn; draws {draws[-5:]}')
                latency = hit['at'] - after
                report.append(f'#{seq}: {latency * 1000:.0f} ms (at least {(hit["at"] - by) * 1000:.0f} ms)')
                self.assertLessEqual(latency, 1.0, f'frame {seq} drawn {latency:.3f} s after it was stored')
                self.assertEqual(hit['x'], t, f'the first draw past frame {seq} is not frame {seq}')
                self.assertEqual(hit['y'], comp, f'frame {seq}: chart y {hit["y"]}, stored competence {comp}')
        print(f'\nlive chart latency (stored -> drawn, upper bound): {", ".join(report)}', file=sys.stderr)

    def test_network_view_is_every_neuron_of_the_stored_spikes(self):
        # The robot fills Frame.spikes once the server tells it somebody watches; the page's
        # network view then holds one cell per neuron (560 on the Freenove), and the last
        # frame it drew is a stored frame, its bits and its count of spiking neurons.
        self.open_live()
        self.dash.wait_for(lambda: (self.js('return window.flockeNetwork && window.flockeNetwork.frames;') or 0) > 5,
                           10, 'spikes on the network view')
        state = self.js('return window.flockeNetwork;')
        self.assertEqual(state['neurons'], 560)
        seq = int(state['lastSequence'])
        stored = WORLD.api(f'/api/v1/sessions/{self.live_id}/frames?from={seq}&limit=1')['frames'][0]
        self.assertEqual(int(stored['sequence']), seq)
        self.assertEqual(stored['spikes'], state['lastSpikes'])
        bits = base64.b64decode(stored['spikes'])
        self.assertEqual(len(bits), 70, '560 neurons, one bit each')
        self.assertEqual(sum(bin(b).count('1') for b in bits), state['lastFired'])
        self.assertTrue(self.js('return document.querySelector(".network-empty").hidden;'))

    def test_live_chart_points_are_stored_frames(self):
        # Every point the stream appended is a stored frame: same time_s, same competence.
        self.open_live()
        seeded = self.js('return window.flockeCharts.competence.data.datasets[0].data.length;')
        self.dash.wait_for(lambda: self.js('return window.flockeCharts.competence.data.datasets[0].data.length;') > seeded + 20,
                           10, '20 streamed points')
        time.sleep(0.3)
        data = self.js(CHART_DATA_JS, ['competence'])['competence']
        ds = next(d for d in data if d['stat'] == 'max')
        stored = {num(f['time_s']): frame_value(f, 'competence') for f in WORLD.frames(self.live_id)}
        streamed = ds['data'][seeded:]
        self.assertGreater(len(streamed), 20)
        for x, y in streamed:
            self.assertIn(x, stored, f'a streamed point at t={x} is no stored frame')
            self.assertEqual(y, stored[x])
        xs = [p[0] for p in ds['data']]
        self.assertEqual(xs, sorted(xs), 'the chart went back in time')


# ---------------------------------------------------------------- roles

class RolesTest(BrowserCase):
    """Admin controls for the admin only; a viewer's forged POST fails either way."""
    login_as = None

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        # Something for every control to act on: a live session (stop), a running job
        # (cancel; ten million steps, cancelled at the end), versions (rollback, undo, tag).
        status, cls.big_job = WORLD.request('/api/v1/jobs', method='POST',
                                            body={'brain': 'demo', 'scene': 'flat', 'steps': '10000000', 'seed': '7'})
        assert status == 200, (status, cls.big_job)
        try:
            # 10 minutes at 50 Hz: live for the whole class however slow the machine (stopped
            # with SIGINT at the end)
            cls.live_id = WORLD.start_live(steps=30000, rate=50)
        except BaseException:
            WORLD.request(f'/api/v1/jobs/{cls.big_job["id"]}/cancel', method='POST', body={})
            raise

    @classmethod
    def tearDownClass(cls):
        super().tearDownClass()
        WORLD.request(f'/api/v1/jobs/{cls.big_job["id"]}/cancel', method='POST', body={})
        WORLD.stop_live()

    def control_pages(self):
        return [('fleet', 'fleet'), ('brains', 'brains'), ('brain/demo', 'brain'), ('ab/demo', 'ab'), ('jobs', 'jobs'), (f'session/{self.live_id}', 'session'),
                (f'live/{self.live_id}', 'live')]

    def controls_on_page(self):
        return self.js('''
            const found = [];
            for (const s of arguments[0]) for (const e of document.querySelectorAll(s)) found.push(s);
            for (const b of document.querySelectorAll('#main button')) if (arguments[1].includes(b.textContent.trim())) found.push('button: ' + b.textContent.trim());
            return found;''', ADMIN_CONTROLS, ADMIN_BUTTON_TEXTS)

    def controls_by_page(self, token):
        self.dash.login(token)
        try:
            out = {}
            for path, page in self.control_pages():
                self.dash.open(path, page)
                if page == 'jobs':  # the job list arrives with the page; the cancel button with it
                    self.dash.wait_for(lambda: self.js('return document.querySelector(arguments[0]) !== null;',
                                                       f'tr[data-job="{self.big_job["id"]}"]'), 10, 'the running job')
                out[path] = set(self.controls_on_page())
            return out
        finally:
            self.dash.logout()

    def test_admin_sees_every_admin_control(self):
        # The selectors below are the ones the viewer test expects to be absent: here they
        # are all present, so their absence there means something.
        found = set().union(*self.controls_by_page(WORLD.admin_token).values())
        for s in ADMIN_CONTROLS:
            self.assertIn(s, found)
        for t in ADMIN_BUTTON_TEXTS:
            self.assertIn('button: ' + t, found)

    def test_viewer_sees_no_admin_control(self):
        by_page = self.controls_by_page(WORLD.viewer_token)
        for path, found in by_page.items():
            with self.subTest(page=path):
                self.assertEqual(found, set(), f'a viewer sees {sorted(found)} on {path}')

    def forge(self, csrf):
        headers = {'X-CSRF-Token': csrf} if csrf else {}
        return self.dash.fetch('POST', '/api/v1/brains/demo/tag', {'tag': 'forged', 'target': 'head'}, headers)

    def test_viewer_forged_post_is_refused(self):
        self.dash.login(WORLD.viewer_token)
        try:
            me = self.dash.fetch('GET', '/api/v1/me')
            self.assertEqual(me['status'], 200)
            me = json.loads(me['body'])
            self.assertEqual(me['role'], 'viewer')
            self.assertTrue(me.get('csrf'))
            without = self.forge(None)
            self.assertEqual(without['status'], 403, without)
            with_csrf = self.forge(me['csrf'])
            self.assertEqual(with_csrf['status'], 403, with_csrf)
            self.assertNotIn('forged', WORLD.api('/api/v1/brains/demo')['refs'])
        finally:
            self.dash.logout()

    def test_admin_post_needs_the_csrf(self):
        # The same request from an admin's page: refused without the CSRF token, done with
        # it (so the viewer's 403 with the token is the role, not a malformed request).
        self.dash.login(WORLD.admin_token)
        try:
            me = json.loads(self.dash.fetch('GET', '/api/v1/me')['body'])
            without = self.dash.fetch('POST', '/api/v1/brains/demo/tag', {'tag': 'csrf-check', 'target': 'head'})
            self.assertEqual(without['status'], 403, without)
            self.assertNotIn('csrf-check', WORLD.api('/api/v1/brains/demo')['refs'])
            ok = self.dash.fetch('POST', '/api/v1/brains/demo/tag', {'tag': 'csrf-check', 'target': 'head'},
                                 {'X-CSRF-Token': me['csrf']})
            self.assertEqual(ok['status'], 200, ok)
            self.assertIn('csrf-check', WORLD.api('/api/v1/brains/demo')['refs'])
        finally:
            self.dash.logout()


class ReplayTest(BrowserCase):
    """The session page's Replay (viewers may): the server replays the stored session."""
    login_as = 'viewer'

    def test_replay_from_the_session_page_is_bit_exact(self):
        from selenium.webdriver.common.by import By
        self.dash.open(f'session/{WORLD.session_id}', 'session')
        self.driver.find_element(By.ID, 'replay').click()
        self.dash.wait_for(lambda: self.js('return document.querySelector("#replay-verdict .ok-box, #replay-verdict .error-box") !== null;'),
                           60, 'the replay verdict')
        text = self.js('return document.getElementById("replay-verdict").textContent;')
        self.assertEqual(self.js('return document.getElementById("replay-verdict").dataset.bitExact;'), 'true', text)
        self.assertIn(f'{WORLD.SESSION_STEPS} frames replayed', text)
        self.assertNoConsoleProblem('replay')


# ---------------------------------------------------------------- logout

def cookie_get(path, cookie):
    req = urllib.request.Request(WORLD.url(path), headers={'Cookie': cookie, 'Accept': 'application/json'})
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status
    except urllib.error.HTTPError as e:
        return e.code


class LogoutTest(BrowserCase):
    login_as = None

    def test_cookie_opens_nothing_after_logout(self):
        self.dash.login(WORLD.viewer_token)
        cookies = self.driver.get_cookies()
        session = [c for c in cookies if c.get('httpOnly')]
        self.assertEqual(len(session), 1, cookies)
        cookie = f'{session[0]["name"]}={session[0]["value"]}'
        self.assertEqual(cookie_get('/api/v1/brains', cookie), 200, 'the cookie works before the logout')
        self.dash.logout()
        self.assertEqual(cookie_get('/api/v1/brains', cookie), 401)
        self.assertEqual(cookie_get('/api/v1/sessions', cookie), 401)
        # and the browser itself is logged out: a reload shows the login
        self.dash.open('fleet', 'login')
        self.assertNoConsoleProblem('the login page after logout')


def main():
    global BINS
    BINS, argv = fx.binaries_from_args(sys.argv)
    try:
        fx.require_browser()
    except fx.FixtureError as e:
        print(f'test_dashboard: FAILED: {e}', file=sys.stderr)
        return 1
    prog = unittest.main(argv=argv, exit=False, verbosity=2)
    return 0 if prog.result.wasSuccessful() else 1


if __name__ == '__main__':
    sys.exit(main())
